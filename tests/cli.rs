//! The command-line contract: outputs, exit statuses, messages, atomic writes.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{monoslam, s, scratch};
use std::path::{Path, PathBuf};
use std::process::Output;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The path of a built-in scene's file (`data/builtin/`).
fn example(name: &str) -> String {
    format!("{}/data/builtin/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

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

/// Simulates the room into `dir` and returns (tracks, truth, points) paths.
fn simulated_room(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let (t, tum, pts) = (dir.join("t.txt"), dir.join("truth.tum"), dir.join("pts.txt"));
    let o = monoslam(&["simulate", &example("room"), "--tracks", s(&t), "--truth", s(&tum), "--truth-points", s(&pts)]);
    assert!(o.status.success(), "{}", stderr(&o));
    (t, tum, pts)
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

/// A small experiment: 2 noise levels × 3 seeds on a 40-frame room.
const SMALL_EXPERIMENT: &str = r#"{
  "name": "small", "description": "two noise levels", "scene": "room", "seeds": 3,
  "set": {"trajectory.frames": 40, "trajectory.keyframes": [
      {"frame": 0, "position": [-2, -1, 1.2], "look_at": [0.8, 0, 0.75]},
      {"frame": 39, "position": [-1.5, -0.6, 1.25], "look_at": [1.0, 0.4, 0.8]}]},
  "grid": {"noise.pixel_std": [0.5, 2]}
}"#;

#[test]
fn sweep_writes_a_tidy_csv_and_plots_and_resumes() {
    let dir = scratch("sweep");
    let exp = dir.join("small.json");
    std::fs::write(&exp, SMALL_EXPERIMENT).unwrap();
    let out = dir.join("out");
    let o = monoslam(&["sweep", s(&exp), "--out", s(&out), "--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("6 runs (2 points × 3 seeds); 0 already in"), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0].starts_with("noise.pixel_std,seed,ate_rmse,ate_rmse_sim3,"), "{}", lines[0]);
    assert!(lines[0].ends_with(",diverged,trusted,time_ms"), "{}", lines[0]);
    assert!(lines[1].starts_with("0.5,0,") && lines[4].starts_with("2,0,"), "{csv}");
    for f in [
        "position_error.svg",
        "reprojection.svg",
        "nees.svg",
        "nis.svg",
        "ate_vs_parameter.svg",
        "trajectory_top_0.svg",
    ] {
        let svg = std::fs::read_to_string(out.join("plots").join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(svg.starts_with("<svg"), "{f}");
    }
    // Again: nothing to run, the same numbers (all but the time).
    let o = monoslam(&["sweep", s(&exp), "--out", s(&out)]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("6 already in") && stderr(&o).contains("0 to run"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(out.join("summary.csv")).unwrap(), csv);
    // A changed point runs anew; the others are kept.
    std::fs::write(&exp, SMALL_EXPERIMENT.replace("[0.5, 2]", "[0.5, 3]")).unwrap();
    let o = monoslam(&["sweep", s(&exp), "--out", s(&out)]);
    assert!(stderr(&o).contains("3 already in") && stderr(&o).contains("3 to run"), "{}", stderr(&o));
}

#[test]
fn sweep_refuses_bad_experiments_naming_the_key() {
    let dir = scratch("sweep-bad");
    let cases = [
        (
            r#"{"scene": "room", "grid": {"camera.fx": [500, -1]}}"#,
            "camera.fx: must be a positive number, found -1 (in run camera.fx=-1",
        ),
        (r#"{"scene": "room", "seeds": "many"}"#, "seeds: expected a count or a list of seeds"),
        (r#"{"scene": {"file": "nowhere.json"}}"#, "scene.file: "),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let exp = dir.join(format!("e{i}.json"));
        std::fs::write(&exp, text).unwrap();
        let o = monoslam(&["sweep", s(&exp), "--out", s(&dir.join("out"))]);
        assert_eq!(o.status.code(), Some(2), "{text}");
        assert!(stderr(&o).contains(needle), "`{}` lacks `{needle}`", stderr(&o));
    }
}

#[test]
fn the_shipped_experiments_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/experiments");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let base = path.parent().unwrap().to_path_buf();
        let mut load = |p: &str| std::fs::read_to_string(base.join(p)).map_err(|e| e.to_string());
        let e = monoslam::experiment::Experiment::from_json(&text, &mut load)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!e.description.is_empty(), "{} has no description", path.display());
        n += 1;
    }
    assert!(n >= 7);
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

/// An experiment of `seeds` runs on a 20-frame room, quick to run.
fn tiny_experiment(seeds: usize) -> String {
    format!(
        r#"{{"name": "tiny", "description": "a few frames", "scene": "room", "seeds": {seeds},
  "set": {{"trajectory.frames": 20, "trajectory.keyframes": [
      {{"frame": 0, "position": [-2, -1, 1.2], "look_at": [0.8, 0, 0.75]}},
      {{"frame": 19, "position": [-1.8, -0.8, 1.2], "look_at": [0.9, 0.2, 0.8]}}]}}}}"#
    )
}

#[test]
fn sweep_runs_a_damaged_saved_row_again_instead_of_copying_it() {
    let dir = scratch("sweep-damaged");
    let exp = dir.join("tiny.json");
    std::fs::write(&exp, tiny_experiment(5)).unwrap();
    let out = dir.join("out");
    let o = monoslam(&["sweep", s(&exp), "--out", s(&out), "--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 6);
    let mut rows: Vec<PathBuf> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "row"))
        .collect();
    rows.sort();
    assert_eq!(rows.len(), 5);
    let row = std::fs::read_to_string(&rows[0]).unwrap();
    let fields: Vec<&str> = row.trim_end().split(',').collect();
    // Too few fields, a word for a number, bytes that are not UTF-8, nothing.
    std::fs::write(&rows[0], fields[..fields.len() - 1].join(",") + "\n").unwrap();
    let mut word =
        std::fs::read_to_string(&rows[1]).unwrap().trim_end().split(',').map(str::to_string).collect::<Vec<_>>();
    word[1] = "abc".to_string();
    std::fs::write(&rows[1], word.join(",") + "\n").unwrap();
    std::fs::write(&rows[2], b"0,\xff\xfe\n").unwrap();
    std::fs::write(&rows[3], "").unwrap();
    let o = monoslam(&["sweep", s(&exp), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    for (row, why) in [
        (&rows[0], "18 fields, the header has 19".to_string()),
        (&rows[1], "ate_rmse is \"abc\", expected a number or nothing".to_string()),
        (&rows[2], "not UTF-8 text".to_string()),
        (&rows[3], "empty".to_string()),
    ] {
        let needle = format!("its saved row is damaged ({}: {why}); running it again", row.display());
        assert!(err.contains(&needle), "`{err}` lacks `{needle}`");
    }
    assert_eq!(err.matches("monoslam: run seed=").count(), 4, "{err}");
    assert!(err.contains("1 already in") && err.contains("4 to run"), "{err}");
    let again = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(common::without_time(&again), common::without_time(&csv), "the rows are the runs' again");
}

#[test]
fn sweep_refuses_an_experiment_without_runs() {
    let dir = scratch("sweep-no-runs");
    let tiny = tiny_experiment(1);
    let cases = [
        (tiny.replace(r#""seeds": 1"#, r#""seeds": []"#), "seeds: expected at least one seed"),
        (tiny.replace(r#""seeds": 1"#, r#""list": []"#), "list: expected at least one point"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let exp = dir.join(format!("e{i}.json"));
        std::fs::write(&exp, text).unwrap();
        let out = dir.join("out");
        let o = monoslam(&["sweep", s(&exp), "--out", s(&out)]);
        assert_eq!(o.status.code(), Some(2), "{text}: {}", stderr(&o));
        assert_eq!(stderr(&o).trim(), format!("monoslam: {}: {needle}, found an empty list", exp.display()));
        assert!(!out.exists(), "nothing is written");
    }
}

#[test]
fn sweep_caps_the_worker_threads() {
    let dir = scratch("sweep-jobs");
    let exp = dir.join("tiny.json");
    std::fs::write(&exp, tiny_experiment(1)).unwrap();
    let o = monoslam(&["sweep", s(&exp), "--out", s(&dir.join("out")), "--jobs", "100000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cores = std::thread::available_parallelism().unwrap().get();
    let needle = format!("--jobs 100000 is more than 4 × the {cores} cores: using {} threads", 4 * cores);
    assert!(stderr(&o).contains(&needle), "`{}` lacks `{needle}`", stderr(&o));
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

/// data/s3/frames: frames 0–11 of the real drive.
fn s3_frames() -> String {
    format!("{}/data/s3/frames", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn track_writes_the_golden_tracks_from_a_folder_or_from_files() {
    let dir = scratch("track-golden");
    let out = dir.join("t.txt");
    let o = monoslam(&["track", &s3_frames(), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("12 frames of 640×480") && stdout.contains("track length"), "{stdout}");
    assert!(std::fs::read_to_string(&out).unwrap() == common::S3_TRACK_GOLDEN, "not the golden tracks");
    // The same frames listed one by one, in order.
    let files: Vec<String> = (0..12).map(|k| format!("{}/{k:05}.jpg", s3_frames())).collect();
    let out2 = dir.join("t2.txt");
    let mut args = vec!["track"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--out", s(&out2)]);
    let o = monoslam(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out2).unwrap(), common::S3_TRACK_GOLDEN);
}

#[test]
fn track_run_goes_on_to_the_filter() {
    let dir = scratch("track-run");
    let (out, report) = (dir.join("t.txt"), dir.join("report.json"));
    let camera = format!("{}/data/s3/camera.json", env!("CARGO_MANIFEST_DIR"));
    let o = monoslam(&["track", &s3_frames(), "--config", &camera, "--out", s(&out), "--run", "--report", s(&report)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("reprojection RMS") && stdout.contains("health"), "{stdout}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["metrics"]["frames"], 12);
    assert!(r["metrics"]["reprojection_rms"].as_f64().unwrap() < 1.5, "{}", r["metrics"]);
    // --run needs the camera.
    let o = monoslam(&["track", &s3_frames(), "--out", s(&dir.join("x.txt")), "--run"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// A PNG's bytes with its header's width and height replaced (and the header's CRC redone), so
/// that any size can be claimed without the pixels.
fn png_claiming(width: u32, height: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    image::GrayImage::new(4, 4).write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
    // Signature (8), length (4), "IHDR" (4), then width and height; the CRC covers "IHDR" + 13 bytes.
    bytes[16..20].copy_from_slice(&width.to_be_bytes());
    bytes[20..24].copy_from_slice(&height.to_be_bytes());
    let crc = crc32(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    bytes
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn track_refuses_bad_frames_with_status_2_and_writes_nothing() {
    let dir = scratch("track-hostile");
    let out = dir.join("t.txt");
    let write_png = |name: &str, w: u32, h: u32| {
        let p = dir.join(name);
        image::GrayImage::from_fn(w, h, |x, y| image::Luma([((x * 7 + y * 13) % 256) as u8])).save(&p).unwrap();
        p
    };
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let notes = empty.join("notes.txt");
    std::fs::write(&notes, "not a frame").unwrap();
    let text_as_jpeg = dir.join("text.jpg");
    std::fs::write(&text_as_jpeg, "this is not a JPEG").unwrap();
    let (a, b) = (write_png("a.png", 32, 24), write_png("b.png", 24, 32));
    let huge = dir.join("huge.png");
    std::fs::write(&huge, png_claiming(100_000, 100_000)).unwrap();
    let zero = dir.join("zero.png");
    std::fs::write(&zero, png_claiming(0, 0)).unwrap();
    let camera = format!("{}/data/s3/camera.json", env!("CARGO_MANIFEST_DIR"));
    let missing = dir.join("no-such-folder");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![s(&missing)], "no-such-folder: cannot read"),
        (vec![s(&empty)], "no PNG or JPEG files"),
        (vec![s(&text_as_jpeg)], "text.jpg: cannot read as PNG or JPEG"),
        (vec![s(&notes)], "notes.txt: cannot read as PNG or JPEG"),
        (vec![s(&a), s(&b)], "b.png: a 24×32 image, but the first frame"),
        (vec![s(&a), s(&huge)], "huge.png: a 100000×100000 image: at most 8192 pixels wide and tall"),
        (vec![s(&zero)], "zero.png: cannot read as PNG or JPEG"),
        (vec![s(&a), s(&empty)], "a folder among files"),
        (vec![s(&a), "--config", &camera], "a 32×24 image, but the camera"),
    ];
    for (args, expected) in cases {
        let mut all = vec!["track"];
        all.extend(&args);
        all.extend(["--out", s(&out)]);
        let o = monoslam(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?}: an output was written");
    }
    // Good small frames pass: the same size, any content.
    let c = write_png("c.png", 32, 24);
    let o = monoslam(&["track", s(&a), s(&c), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
}
