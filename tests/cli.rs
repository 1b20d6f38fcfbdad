//! The command-line contract: outputs, exit statuses, messages, atomic writes — of `simulate`,
//! `tracks info`, `run` and `demo`, and of outputs in general (`tests/cli_sweep.rs` and
//! `tests/cli_track.rs` hold `sweep`'s and `track`'s).
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{example, monoslam, s, scratch, simulated_room, stderr};
use std::path::Path;

#[test]
fn simulate_writes_tracks_truth_and_points() {
    let dir = scratch("simulate");
    let (tracks, truth, points) = (dir.join("t.txt"), dir.join("truth.tum"), dir.join("pts.txt"));
    let o = monoslam(&[
        "simulate",
        &example("room"),
        "--tracks",
        s(&tracks),
        "--truth",
        s(&truth),
        "--truth-points",
        s(&points),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("300 frames"), "{stdout}");

    let t = monoslam::tracks::parse_tracks(&std::fs::read_to_string(&tracks).unwrap()).unwrap();
    assert_eq!(t.frame_range(), Some((0, 299)));
    let tum = monoslam::formats::tum::parse_tum(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    assert_eq!(tum.len(), 300);
    assert!((tum[30].timestamp - 1.0).abs() < 1e-12, "timestamp = frame / fps");
    // The TUM line order is tx ty tz qx qy qz qw; the first pose is keyframe 0 of room.json.
    assert!((tum[0].pose.position - nalgebra::Vector3::new(-2.0, -1.0, 1.2)).norm() < 1e-12);
    let pts = monoslam::formats::points::parse_points(&std::fs::read_to_string(&points).unwrap()).unwrap();
    assert_eq!(pts.len(), 1000);
    assert!(t.observations().iter().all(|o| (o.feature as usize) < pts.len()));
    // No temporaries left behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 3);
}

#[test]
fn bad_scenes_exit_2_naming_file_and_key_and_leave_outputs_untouched() {
    let dir = scratch("bad-scene");
    let out = dir.join("t.txt");
    std::fs::write(&out, "previous contents\n").unwrap();
    let cases = [
        (r#"{"camera": {}}"#, "camera: missing field `width`"),
        (
            &std::fs::read_to_string(example("room")).unwrap().replace("\"fx\": 500.0", "\"fx\": -5"),
            "camera.fx: must be a positive number",
        ),
        ("{ not json", "key must be a string"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let scene = dir.join(format!("scene{i}.json"));
        std::fs::write(&scene, text).unwrap();
        let o = monoslam(&["simulate", s(&scene), "--tracks", s(&out)]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let msg = stderr(&o);
        assert!(msg.contains(&format!("{}: ", scene.display())) && msg.contains(needle), "{msg}");
        assert_eq!(msg.lines().count(), 1, "one message: {msg}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous contents\n");
    }
    let o = monoslam(&["simulate", s(&dir.join("missing.json")), "--tracks", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.json: cannot read"), "{}", stderr(&o));
}

#[test]
fn an_unwritable_output_fails_without_partial_files() {
    let dir = scratch("unwritable");
    let tracks = dir.join("t.txt");
    let o =
        monoslam(&["simulate", &example("room"), "--tracks", s(&tracks), "--truth", s(&dir.join("no/such/dir/x.tum"))]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("x.tum: cannot create"), "{}", stderr(&o));
    assert!(!tracks.exists(), "the tracks must not be written when another output fails");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "temporaries are removed");
}

#[test]
fn tracks_info_reports_counts_of_the_real_tracks() {
    let o = monoslam(&["tracks", "info", s(&common::s3_dir().join("tracks.txt"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    // data/s3/README.md: 720 frames, 273 feature tracks, 67,575 observations, median track 240.
    assert!(out.contains("observations  67575"), "{out}");
    assert!(out.contains("features      273"), "{out}");
    assert!(out.contains("720 with observations"), "{out}");
    assert!(out.contains("median 240"), "{out}");
}

#[test]
fn tracks_info_on_a_malformed_file_names_the_line() {
    let dir = scratch("malformed");
    let f = dir.join("tracks.txt");
    std::fs::write(&f, "# ok\n0 1 0 5\n0 1 1 6\n0 2 0 1 9\n").unwrap();
    let o = monoslam(&["tracks", "info", s(&f)]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).trim(),
        format!("monoslam: {}:4: expected 4 fields (frame feature dim value), found 5", f.display())
    );
}

#[test]
fn bad_arguments_exit_2_without_panicking() {
    let o = monoslam(&["simulate"]);
    assert_eq!(o.status.code(), Some(2));
    let o = monoslam(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn run_writes_the_report_trajectory_and_map() {
    let dir = scratch("run");
    let (t, tum, pts) = simulated_room(&dir);
    let (report, est, map) = (dir.join("r.json"), dir.join("est.tum"), dir.join("map.txt"));
    let o = monoslam(&[
        "run",
        s(&t),
        "--config",
        &example("room"),
        "--truth",
        s(&tum),
        "--truth-points",
        s(&pts),
        "--init-from-truth",
        "--report",
        s(&report),
        "--trajectory",
        s(&est),
        "--map",
        s(&map),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("ATE RMSE Sim(3)"), "{stdout}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for key in ["ate_rmse", "ate_rmse_sim3", "sim3_scale", "map_rmse_sim3", "reprojection_rms", "mean_nis", "mean_nees"]
    {
        assert!(r["metrics"][key].is_number(), "metrics.{key} = {}", r["metrics"][key]);
    }
    let frames = r["per_frame"].as_array().unwrap();
    assert_eq!(frames.len(), 300);
    for key in [
        "frame",
        "position",
        "rotation",
        "features_in_state",
        "measured",
        "rejected",
        "reprojection_rms",
        "nis",
        "position_error",
        "nees",
    ] {
        assert!(frames[10].get(key).is_some(), "per_frame[10].{key} missing");
    }
    for key in ["total_ms", "step_ms_median", "step_ms_max"] {
        assert!(r["timing"][key].as_f64().unwrap() >= 0.0);
    }
    let traj = monoslam::formats::tum::parse_tum(&std::fs::read_to_string(&est).unwrap()).unwrap();
    assert_eq!(traj.len(), 300);
    assert!((traj[299].timestamp - 299.0 / 30.0).abs() < 1e-12);
    let points = monoslam::formats::points::parse_points(&std::fs::read_to_string(&map).unwrap()).unwrap();
    assert!(points.len() >= 20);
}

#[test]
fn map_all_lists_every_feature_once() {
    // On the real tracks features are deleted and tracks come back: each id once, parseable.
    let dir = scratch("map-all");
    let all = dir.join("all.txt");
    let s3 = common::s3_dir();
    let filter = format!("{}/examples/filters/s3.json", env!("CARGO_MANIFEST_DIR"));
    let o = monoslam(&[
        "run",
        s(&s3.join("tracks.txt")),
        "--config",
        s(&s3.join("camera.json")),
        "--filter",
        &filter,
        "--map-all",
        s(&all),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let points = monoslam::formats::points::parse_points(&std::fs::read_to_string(&all).unwrap()).unwrap();
    assert!(points.len() > 80, "{} points", points.len());
}

#[test]
fn kernel_chooses_the_update_kernels_and_refuses_a_wrong_name() {
    // `--kernel scalar` (before or after the subcommand) runs; the scalar and the detected
    // kernels sum in the same order, so the two trajectories agree to rounding, not beyond.
    let dir = scratch("kernel");
    let (t, _, _) = simulated_room(&dir);
    let trajectory = |args: &[&str], name: &str| {
        let out = dir.join(name);
        let mut all = args.to_vec();
        all.extend(["run", s(&t), "--config"]);
        let config = example("room");
        all.push(&config);
        all.extend(["--trajectory", s(&out)]);
        let o = monoslam(&all);
        assert!(o.status.success(), "{}", stderr(&o));
        monoslam::formats::tum::parse_tum(&std::fs::read_to_string(&out).unwrap()).unwrap()
    };
    let fast = trajectory(&[], "fast.tum");
    let scalar = trajectory(&["--kernel", "scalar"], "scalar.tum");
    assert_eq!(fast.len(), scalar.len());
    for (a, b) in fast.iter().zip(&scalar) {
        let d = (a.pose.position - b.pose.position).norm();
        assert!(d <= 1e-9 * a.pose.position.norm().max(1.0), "frame at {}: {d} m apart", a.timestamp);
    }
    let o = monoslam(&["run", s(&t), "--config", &example("room"), "--kernel", "sse9"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--kernel: expected scalar, avx2+fma or avx512f, found \"sse9\""), "{}", stderr(&o));
}

#[test]
fn run_without_truth_reports_nulls() {
    let dir = scratch("run-no-truth");
    let (t, _, _) = simulated_room(&dir);
    let report = dir.join("r.json");
    let o = monoslam(&["run", s(&t), "--config", &example("room"), "--report", s(&report)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(r["metrics"]["ate_rmse"].is_null() && r["metrics"]["mean_nees"].is_null());
    assert!(r["metrics"]["reprojection_rms"].is_number());
    assert!(r["per_frame"][5]["position_error"].is_null());
}

#[test]
fn run_refuses_bad_inputs_with_exit_2() {
    let dir = scratch("run-bad");
    let (t, tum, _) = simulated_room(&dir);
    let bad_filter = dir.join("filter.json");
    std::fs::write(&bad_filter, r#"{"pixel_std": -1}"#).unwrap();
    let wrong_fps = dir.join("wrong.tum");
    std::fs::write(&wrong_fps, "0.01 0 0 0 0 0 0 1\n").unwrap();
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            vec!["run".into(), s(&t).into(), "--config".into(), example("room"), "--init-from-truth".into()],
            "--init-from-truth needs --truth".into(),
        ),
        (
            vec![
                "run".into(),
                s(&t).into(),
                "--config".into(),
                example("room"),
                "--filter".into(),
                s(&bad_filter).into(),
            ],
            format!("{} with {}: filter.pixel_std: must be a positive number", example("room"), bad_filter.display()),
        ),
        (
            vec![
                "run".into(),
                s(&t).into(),
                "--config".into(),
                example("room"),
                "--truth".into(),
                s(&wrong_fps).into(),
            ],
            "is not at a frame time of 30 fps".into(),
        ),
        (
            vec!["run".into(), s(&tum).into(), "--config".into(), example("room")],
            "truth.tum:2: expected 4 fields".into(),
        ),
    ];
    for (args, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = monoslam(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(&needle), "{args:?}: `{}` lacks `{needle}`", stderr(&o));
    }
}

#[test]
fn demo_simulates_filters_and_writes_everything() {
    let dir = scratch("demo");
    let out = dir.join("demo");
    let o = monoslam(&["demo", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("ATE RMSE Sim(3)") && stdout.contains(&out.display().to_string()), "{stdout}");
    for f in [
        "scene.json",
        "tracks.txt",
        "truth.tum",
        "truth-points.txt",
        "estimate.tum",
        "map.txt",
        "map-all.txt",
        "report.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
}

#[test]
fn two_outputs_on_one_path_are_refused_and_nothing_is_written() {
    let dir = scratch("same-path");
    let (tracks, _, _) = simulated_room(&dir);
    let both = dir.join("both.txt");
    let o = monoslam(&["run", s(&tracks), "--config", &example("room"), "--trajectory", s(&both), "--map", s(&both)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is given for two outputs"), "{}", stderr(&o));
    assert!(!both.exists());
}

/// The names in `dir` that start with a dot: temporaries (`.NAME.tmp-PID`) or backups.
fn hidden_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

#[test]
fn a_directory_as_an_output_is_refused_before_anything_is_written() {
    let dir = scratch("directory-output");
    let tracks = dir.join("t.txt");
    std::fs::write(&tracks, "previous contents\n").unwrap();
    let sub = dir.join("some_dir");
    std::fs::create_dir(&sub).unwrap();
    for target in [format!("{}/", sub.display()), sub.display().to_string()] {
        let o = monoslam(&["simulate", &example("room"), "--tracks", s(&tracks), "--truth-points", &target]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert_eq!(
            stderr(&o).trim(),
            format!("monoslam: {target}: is a directory; an output must be a file (nothing was written)")
        );
        assert_eq!(std::fs::read_to_string(&tracks).unwrap(), "previous contents\n", "the first output is untouched");
        assert!(hidden_files(&dir).is_empty(), "temporaries left: {:?}", hidden_files(&dir));
        assert_eq!(std::fs::read_dir(&sub).unwrap().count(), 0);
    }
    // A directory that does not exist yet, named with a slash, is not a file either.
    let o = monoslam(&["simulate", &example("room"), "--tracks", s(&tracks), "--truth", s(&dir.join("new/"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("new/: names a directory"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&tracks).unwrap(), "previous contents\n");
    // And when all is well, the outputs replace the previous files and nothing else is left.
    let o = monoslam(&["simulate", &example("room"), "--tracks", s(&tracks), "--truth", s(&dir.join("truth.tum"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(std::fs::read_to_string(&tracks).unwrap(), "previous contents\n");
    assert!(hidden_files(&dir).is_empty(), "temporaries or backups left: {:?}", hidden_files(&dir));
}

#[test]
fn an_endless_config_is_refused_not_read_until_memory_runs_out() {
    if !Path::new("/dev/zero").exists() {
        return;
    }
    let dir = scratch("endless");
    let (tracks, _, _) = simulated_room(&dir);
    let o = monoslam(&["run", s(&tracks), "--config", "/dev/zero"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/dev/zero: larger than 256 MB"), "{}", stderr(&o));
}

#[test]
fn an_empty_track_file_is_named_in_the_message() {
    let dir = scratch("empty-tracks");
    let empty = dir.join("empty.txt");
    std::fs::write(&empty, "# nothing yet\n").unwrap();
    let o = monoslam(&["run", s(&empty), "--config", &example("room")]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim(), format!("monoslam: {}: the tracks have no observations", empty.display()));
}

#[test]
fn a_closed_or_full_stdout_is_not_a_panic() {
    // A pipe whose reader is already gone (`monoslam tracks info T | head -1`, with `head` done):
    // the first write fails with EPIPE, whatever the timing.
    let tracks = format!("{}/tests/golden/small-tracks.txt", env!("CARGO_MANIFEST_DIR"));
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_monoslam"))
        .args(["tracks", "info", &tracks])
        .stdout(writer)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && !err.contains("panicked"), "{:?}: {err}", out.status);
    // A full device: a message and status 1.
    if std::path::Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_monoslam"))
            .args(["tracks", "info", &tracks])
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains("cannot write to stdout") && !err.contains("panicked"), "{err}");
    }
}
