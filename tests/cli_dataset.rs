//! `monoslam track DIR` on dataset folders: TUM RGB-D and EuRoC ASL layouts made here from the
//! repository's s3 frames (with a dropped image and a made-up truth), their timestamps, calibration
//! and truth through `--truth-out` and `--run`; and their bad input refused with status 2, nothing
//! written.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{monoslam, s, scratch, stderr};
use std::path::{Path, PathBuf};

/// The s3 frames' images; image 4 of the 13 frame times is dropped.
const FRAMES: [u32; 12] = [0, 1, 2, 3, 5, 6, 7, 8, 9, 10, 11, 12];
const TUM_T0: f64 = 1305031102.175304;
const EUROC_NS0: u64 = 1403636579763555584;

fn s3_frame(i: usize) -> PathBuf {
    PathBuf::from(format!("{}/data/s3/frames/{i:05}.jpg", env!("CARGO_MANIFEST_DIR")))
}

fn s3_camera() -> String {
    format!("{}/data/s3/camera.json", env!("CARGO_MANIFEST_DIR"))
}

/// The timestamps `rgb.txt` lists, as it writes them.
fn tum_times() -> Vec<String> {
    FRAMES.iter().map(|&k| format!("{:.6}", TUM_T0 + f64::from(k) / 30.0)).collect()
}

/// A TUM RGB-D folder: `rgb.txt`, `rgb/`, and a truth at 100 Hz moving along x at 0.5 m/s.
fn tum_folder(dir: &Path) -> PathBuf {
    let root = dir.join("tum");
    std::fs::create_dir_all(root.join("rgb")).unwrap();
    let mut list = String::from("# color images\n# timestamp filename\n");
    for (i, t) in tum_times().iter().enumerate() {
        std::fs::copy(s3_frame(i), root.join(format!("rgb/{t}.jpg"))).unwrap();
        list += &format!("{t} rgb/{t}.jpg\n");
    }
    std::fs::write(root.join("rgb.txt"), list).unwrap();
    let mut truth = String::from("# ground truth trajectory\n");
    for j in 0..50 {
        let dt = -0.05 + f64::from(j) * 0.01;
        truth += &format!("{:.6} {} 0 0 0 0 0 1\n", TUM_T0 + dt, 0.5 * dt);
    }
    std::fs::write(root.join("groundtruth.txt"), truth).unwrap();
    root
}

const T_BS: &str = "T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]
";

/// EuRoC's cam0 sensor.yaml with the s3 camera's intrinsics (no distortion) and EuRoC's `T_BS`.
fn sensor_yaml() -> String {
    format!(
        "sensor_type: camera\n{T_BS}rate_hz: 30\nresolution: [640, 480]\ncamera_model: pinhole\nintrinsics: [525.06, 524.25, 308.65, 236.54]\ndistortion_model: radial-tangential\ndistortion_coefficients: [0, 0, 0, 0]\n"
    )
}

/// An EuRoC ASL folder: `mav0/cam0/{data.csv, data/, sensor.yaml}` and the body's truth at
/// 200 Hz, at rest orientation, moving along x at 0.5 m/s.
fn euroc_folder(dir: &Path) -> PathBuf {
    let root = dir.join("euroc");
    let cam0 = root.join("mav0/cam0");
    std::fs::create_dir_all(cam0.join("data")).unwrap();
    let mut list = String::from("#timestamp [ns],filename\n");
    for (i, &k) in FRAMES.iter().enumerate() {
        let ns = EUROC_NS0 + u64::from(k) * 33_333_333;
        std::fs::copy(s3_frame(i), cam0.join(format!("data/{ns}.jpg"))).unwrap();
        list += &format!("{ns},{ns}.jpg\n");
    }
    std::fs::write(cam0.join("data.csv"), list).unwrap();
    std::fs::write(cam0.join("sensor.yaml"), sensor_yaml()).unwrap();
    let gt = root.join("mav0/state_groundtruth_estimate0");
    std::fs::create_dir_all(&gt).unwrap();
    let mut truth = String::from(
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n",
    );
    for j in 0..100u64 {
        let ns = EUROC_NS0 - 20_000_000 + j * 5_000_000;
        truth += &format!("{ns},{},0,0,1,0,0,0\n", 0.5 * (ns as f64 - EUROC_NS0 as f64) * 1e-9);
    }
    std::fs::write(gt.join("data.csv"), truth).unwrap();
    root
}

/// The non-comment lines of a text file, split into fields.
fn rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(String::from).collect())
        .collect()
}

#[test]
fn a_tum_folder_gives_timestamps_truth_and_a_scored_run() {
    let dir = scratch("dataset-tum");
    let root = tum_folder(&dir);
    let (t, g, e, r) = (dir.join("T.txt"), dir.join("G.tum"), dir.join("E.tum"), dir.join("R.json"));
    // The call, with the camera from a config file.
    let o = monoslam(&[
        "track",
        s(&root),
        "--config",
        &s3_camera(),
        "--out",
        s(&t),
        "--truth-out",
        s(&g),
        "--run",
        "--trajectory",
        s(&e),
        "--report",
        s(&r),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("TUM RGB-D           12 images"), "{stdout}");
    assert!(stdout.contains("30.000 frames/s from their timestamps") && stdout.contains("(1 skipped)"), "{stdout}");
    assert!(stdout.contains("12 of 12 images have a pose"), "{stdout}");
    // Frame ids follow time: the dropped image is a gap.
    let mut frames: Vec<u32> = rows(&t).iter().map(|r| r[0].parse().unwrap()).collect();
    frames.dedup();
    assert_eq!(frames, FRAMES);
    // Truth and estimate carry the images' own timestamps, line for line (evo associates them).
    let truth = rows(&g);
    let estimate = rows(&e);
    let times: Vec<&String> = truth.iter().map(|r| &r[0]).collect();
    assert_eq!(
        times.iter().map(|t| t.parse::<f64>().unwrap()).collect::<Vec<_>>(),
        tum_times().iter().map(|t| t.parse::<f64>().unwrap()).collect::<Vec<_>>()
    );
    assert_eq!(estimate.iter().map(|r| &r[0]).collect::<Vec<_>>(), times);
    // The truth is interpolated at each image's time: x = 0.5 m/s × (t − t0).
    for row in &truth {
        let (t, x): (f64, f64) = (row[0].parse().unwrap(), row[1].parse().unwrap());
        assert!((x - 0.5 * (t - TUM_T0)).abs() < 1e-6, "{row:?}");
    }
    // The filter starts at the truth's first pose (its world frame) and is scored against it.
    assert_eq!(estimate[0][1..4], truth[0][1..4]);
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
    assert_eq!(report["metrics"]["frames"], 12);
    assert!(report["metrics"]["ate_rmse_sim3"].as_f64().is_some(), "{}", report["metrics"]);
    assert!((report["metrics"]["trajectory_length"].as_f64().unwrap() - 0.2).abs() < 1e-6, "{}", report["metrics"]);
}

#[test]
fn a_euroc_folder_gives_its_own_calibration_and_the_truth_through_t_bs() {
    let dir = scratch("dataset-euroc");
    let root = euroc_folder(&dir);
    let (t, g, e) = (dir.join("T.txt"), dir.join("G.tum"), dir.join("E.tum"));
    // No --config: cam0/sensor.yaml is the camera; the folder may be given as mav0's parent or mav0.
    for folder in [root.clone(), root.join("mav0")] {
        let o = monoslam(&["track", s(&folder), "--out", s(&t), "--truth-out", s(&g), "--run", "--trajectory", s(&e)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let stdout = String::from_utf8(o.stdout).unwrap();
        assert!(stdout.contains("EuRoC ASL") && stdout.contains("cam0/sensor.yaml"), "{stdout}");
    }
    let truth = rows(&g);
    assert_eq!(truth.len(), 12);
    let first: Vec<f64> = truth[0].iter().map(|v| v.parse().unwrap()).collect();
    // Nanoseconds to seconds.
    assert!((first[0] - EUROC_NS0 as f64 * 1e-9).abs() < 1e-6, "{first:?}");
    // The body at the origin, unrotated: the camera is at T_BS's translation, turned by its rotation
    // (its quaternion's z and w components about 0.70 and 0.71).
    assert!((first[1] + 0.0216401454975).abs() < 1e-9 && (first[2] + 0.064676986768).abs() < 1e-9, "{first:?}");
    assert!((first[6] - 0.70175).abs() < 1e-4 && (first[7] - 0.71230).abs() < 1e-4, "{first:?}");
    // Later images: the body has moved along x by 0.5 m/s.
    let last: Vec<f64> = truth[11].iter().map(|v| v.parse().unwrap()).collect();
    assert!((last[1] + 0.0216401454975 - 0.5 * 12.0 * 0.033333333).abs() < 1e-6, "{last:?}");
    assert_eq!(
        rows(&e).iter().map(|r| r[0].clone()).collect::<Vec<_>>(),
        truth.iter().map(|r| r[0].clone()).collect::<Vec<_>>()
    );
    // A YAML calibration serves as --config too.
    let yaml = root.join("mav0/cam0/sensor.yaml");
    let o = monoslam(&["track", s(&tum_folder(&dir)), "--config", s(&yaml), "--out", s(&t), "--run"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bad_dataset_folders_are_refused_with_status_2_and_nothing_written() {
    let dir = scratch("dataset-hostile");
    let out = dir.join("T.txt");
    let truth_out = dir.join("G.tum");
    type Spoil = fn(&Path);
    let cases: Vec<(&str, Spoil, &str)> = vec![
        ("tum", |r| edit(&r.join("rgb.txt"), |t| swap_lines(t, 3, 4)), "rgb.txt:4: timestamp"),
        (
            "tum",
            |r| edit(&r.join("rgb.txt"), |t| t.replacen(".jpg\n", ".jpg extra\n", 1)),
            "rgb.txt:3: expected 2 fields",
        ),
        (
            "tum",
            |r| edit(&r.join("rgb.txt"), |t| t.replace("1305031102.241971 ", "1305031102.215 ")),
            "less than half a frame apart",
        ),
        ("tum", |r| std::fs::remove_file(r.join(format!("rgb/{}.jpg", tum_times()[2]))).unwrap(), "image 3 ("),
        (
            "tum",
            |r| edit(&r.join("groundtruth.txt"), |t| t.replace("1305031102.", "1305039999.")),
            "cover none of the 12 images",
        ),
        ("tum", |r| edit(&r.join("groundtruth.txt"), |t| swap_lines(t, 2, 3)), "groundtruth.txt: pose 2"),
        (
            "tum",
            |r| edit(&r.join("groundtruth.txt"), |t| t.replacen(" 0 0 0 0 0 1\n", " 0 0 0 0 0\n", 1)),
            "groundtruth.txt:2: expected 8 fields",
        ),
        (
            "euroc",
            |r| std::fs::write(r.join("mav0/cam0/sensor.yaml"), "name: a recipe\n").unwrap(),
            "sensor.yaml: not a camera calibration",
        ),
        (
            "euroc",
            |r| std::fs::write(r.join("mav0/cam0/sensor.yaml"), "intrinsics: [1, 2\n").unwrap(),
            "sensor.yaml:2: not YAML",
        ),
        ("euroc", |r| edit(&r.join("mav0/cam0/sensor.yaml"), |t| t.replace(T_BS, "")), "gives no T_BS"),
        (
            "euroc",
            |r| edit(&r.join("mav0/cam0/data.csv"), |t| t.replacen(",", ";", 2)),
            "data.csv:2: expected 2 fields",
        ),
        (
            "euroc",
            |r| {
                edit(&r.join("mav0/state_groundtruth_estimate0/data.csv"), |t| {
                    t.replacen(",1,0,0,0\n", ",2,0,0,0\n", 1)
                })
            },
            "data.csv:2: the quaternion has norm 2",
        ),
    ];
    for (layout, spoil, expected) in cases {
        let case = scratch(&format!("dataset-hostile-{layout}"));
        let root = if layout == "tum" { tum_folder(&case) } else { euroc_folder(&case) };
        spoil(&root);
        let config = s3_camera();
        let mut args = vec!["track", s(&root), "--out", s(&out), "--truth-out", s(&truth_out), "--run"];
        if layout == "tum" {
            args.extend(["--config", &config]);
        }
        let o = monoslam(&args);
        assert_eq!(o.status.code(), Some(2), "{expected}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{expected}: {}", stderr(&o));
        assert!(!out.exists() && !truth_out.exists(), "{expected}: an output was written");
    }
    // --truth-out needs a dataset's truth; --run a camera.
    let plain = dir.join("plain");
    std::fs::create_dir_all(&plain).unwrap();
    std::fs::copy(s3_frame(0), plain.join("0.jpg")).unwrap();
    let o = monoslam(&["track", s(&plain), "--out", s(&out), "--truth-out", s(&truth_out)]);
    assert!(stderr(&o).contains("--truth-out needs a dataset folder"), "{}", stderr(&o));
    let tum = tum_folder(&dir);
    let o = monoslam(&["track", s(&tum), "--out", s(&out), "--run"]);
    assert!(stderr(&o).contains("--run needs the camera"), "{}", stderr(&o));
    assert!(!out.exists() && !truth_out.exists());
}

fn edit(path: &Path, f: impl Fn(&str) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(&text)).unwrap();
}

/// The text with its 1-based lines `a` and `b` swapped.
fn swap_lines(text: &str, a: usize, b: usize) -> String {
    let mut lines: Vec<&str> = text.lines().collect();
    lines.swap(a - 1, b - 1);
    lines.join("\n") + "\n"
}
