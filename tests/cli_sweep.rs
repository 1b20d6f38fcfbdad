//! `monoslam sweep` from the command line: the tidy CSV, plots and resuming, experiments refused
//! naming the key, the shipped experiments valid, damaged saved rows run again, the thread cap.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{monoslam, s, scratch, stderr};
use std::path::{Path, PathBuf};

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
