//! The filter's report on a small scene, pinned: the wasm build must give the same (tests/wasm.rs).
#![cfg(not(target_arch = "wasm32"))]

mod common;

use monoslam::ekf::Config;
use monoslam::run::{self, RunOptions, Truth};
use monoslam::scene::{Scene, simulate};

#[test]
fn the_golden_run_matches_its_report() {
    let scene = Scene::from_json(common::RUN_SCENE).unwrap();
    let config = Config::from_json(common::RUN_SCENE).unwrap();
    let sim = simulate(&scene);
    let truth = Truth::from_frames(&sim.truth);
    let options = RunOptions { truth: Some(&truth), truth_points: Some(&sim.points), init_from_truth: true };
    let out = run::run(&sim.tracks, &config, options, &mut || 0.0, &mut |_, _| {}).unwrap();
    let report = serde_json::to_value(&out.report).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/run-report.json");
    if std::env::var_os("MONOSLAM_BLESS").is_some() {
        std::fs::write(path, serde_json::to_string_pretty(&report).unwrap() + "\n").unwrap();
    }
    let golden: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    // Floating-point differences between machines (FMA, SIMD width in the GEMM) stay far below
    // 1e-9 over these 60 frames; the timing section is the clock's, not the filter's.
    common::assert_json_close(&report, &golden, 1e-9, &["timing"], "report");
    assert!(out.report.metrics.ate_rmse_sim3.is_some());
}

#[test]
fn the_golden_sweep_matches_its_summary() {
    let mut no_files = |_: &str| Err("no files".to_string());
    let e = monoslam::experiment::Experiment::from_json(common::SWEEP_EXPERIMENT, &mut no_files).unwrap();
    let mut csv = e.summary_header() + "\n";
    for run in e.plan().unwrap() {
        let r = e.run(&run, &mut || 0.0).unwrap();
        csv.push_str(&r.summary.join(","));
        csv.push_str(",0\n");
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/sweep-summary.csv");
    if std::env::var_os("MONOSLAM_BLESS").is_some() {
        std::fs::write(path, &csv).unwrap();
    }
    let golden = std::fs::read_to_string(path).unwrap();
    // Numbers are rounded to 6 digits so that machines (and wasm) agree exactly.
    assert_eq!(common::without_time(&csv), common::without_time(&golden));
}

#[test]
fn the_runners_live_sim3_ate_is_the_reports_at_the_end_of_a_run() {
    let scene = Scene::from_json(common::RUN_SCENE).unwrap();
    let config = Config::from_json(common::RUN_SCENE).unwrap();
    let sim = simulate(&scene);
    let truth = Truth::from_frames(&sim.truth);
    let options = RunOptions { truth: Some(&truth), truth_points: Some(&sim.points), init_from_truth: true };
    let (first, _) = sim.tracks.frame_range().unwrap();
    let mut runner = run::Runner::new(&config, options, first).unwrap();
    let mut seen = 0;
    for (i, f) in sim.tracks.frames().enumerate() {
        runner.step(f.frame, f.observations).unwrap();
        let s = runner.summary();
        // Every frame, the live numbers are the report's over the frames so far (a run cut there).
        if i % 7 == 2 {
            let cut = runner.clone().finish(run::Timing::default()).report.metrics;
            let close = |a: Option<f64>, b: Option<f64>, what: &str| match (a, b) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "frame {i}: {what} {a} vs {b}"),
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "frame {i}: {what}"),
            };
            close(s.ate_sim3, cut.ate_rmse_sim3, "Sim(3) ATE");
            close(s.sim3_scale, cut.sim3_scale, "scale");
            close(s.trajectory_length, cut.trajectory_length, "path length");
            seen += 1;
        }
    }
    let s = runner.summary();
    let m = runner.finish(run::Timing::default()).report.metrics;
    let (a, b) = (s.ate_sim3.unwrap(), m.ate_rmse_sim3.unwrap());
    assert!((a - b).abs() <= 1e-9 * b.max(1.0), "Sim(3) ATE {a} vs the report's {b}");
    assert!((s.sim3_scale.unwrap() - m.sim3_scale.unwrap()).abs() <= 1e-9, "scale");
    assert!((s.trajectory_length.unwrap() - m.trajectory_length.unwrap()).abs() <= 1e-9, "path length");
    assert!((s.ate_sim3_of_path.unwrap() - b / m.trajectory_length.unwrap()).abs() <= 1e-12, "share of the path");
    assert!(s.ate_sim3.unwrap() <= s.ate_raw.unwrap() + 1e-12, "the aligned error is at most the raw");
    assert!(seen > 5);
}
