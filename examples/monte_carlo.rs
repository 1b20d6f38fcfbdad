//! Monte Carlo consistency of the filter on a scene: `cargo run --release --example monte_carlo --
//! SCENE.json [SEEDS] [PIXEL_STD] [FILTER_JSON]`, where FILTER_JSON overrides fields of the scene's
//! "filter" section (e.g. '{"update_iterations": 3}'). Each seed re-draws the pixel noise; the filter starts from the
//! truth (`--init-from-truth`) with the scene's "filter" section as its config.
//!
//! Prints, over the seeds: the Sim(3) ATE as a fraction of the trajectory length, the reprojection
//! RMS and NIS after the first 30 frames, and the position NEES averaged over seeds frame by frame,
//! with the 95 % band of such an average for a consistent filter.

use monoslam::ekf::Config;
use monoslam::metrics::chi2::mean_band_95;
use monoslam::run::{self, RunOptions, SETTLE_FRAMES, Truth};
use monoslam::scene::{Scene, simulate};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: monte_carlo SCENE.json [SEEDS] [PIXEL_STD]");
    let seeds: u64 = args.get(2).map_or(20, |s| s.parse().expect("SEEDS is a number"));
    let text = std::fs::read_to_string(path).expect("the scene file is readable");
    let mut scene = Scene::from_json(&text).expect("a valid scene");
    if let Some(s) = args.get(3) {
        scene.pixel_std = s.parse().expect("PIXEL_STD is a number");
    }
    let overrides = match args.get(4) {
        Some(j) => monoslam::ekf::config::parse_filter_spec(j).expect("FILTER_JSON is a filter section"),
        None => Default::default(),
    };
    let config = Config::from_json_with(&text, &overrides).expect("a valid config");
    let results: Vec<run::RunOutput> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2)
            .map(|t| {
                let (scene, config) = (&scene, &config);
                scope.spawn(move || {
                    (0..seeds)
                        .filter(|s| s % 2 == t)
                        .map(|seed| {
                            let mut sc = scene.clone();
                            sc.noise_seed = seed;
                            let sim = simulate(&sc);
                            let truth = Truth::from_frames(&sim.truth);
                            let options = RunOptions {
                                truth: Some(&truth),
                                truth_points: Some(&sim.points),
                                init_from_truth: true,
                            };
                            (seed, run::run(&sim.tracks, config, options, &mut || 0.0, &mut |_, _| {}).unwrap())
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<(u64, run::RunOutput)> = handles.into_iter().flat_map(|h| h.join().unwrap()).collect();
        all.sort_by_key(|(s, _)| *s);
        all.into_iter().map(|(_, r)| r).collect()
    });
    let failures = results.iter().filter(|r| r.failure.is_some()).count();
    let ate_pct: Vec<f64> = results
        .iter()
        .filter_map(|r| Some(100.0 * r.report.metrics.ate_rmse_sim3? / r.report.metrics.trajectory_length?))
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let reproj: Vec<f64> = results.iter().filter_map(|r| r.report.metrics.reprojection_rms_settled).collect();
    let nis: Vec<f64> = results.iter().filter_map(|r| r.report.metrics.mean_nis_settled).collect();
    let map: Vec<f64> = results.iter().filter_map(|r| r.report.metrics.map_rmse_sim3).collect();
    let scale: Vec<f64> = results.iter().filter_map(|r| r.report.metrics.sim3_scale).collect();
    // NEES averaged over seeds, frame by frame.
    let frames = results.iter().map(|r| r.report.per_frame.len()).min().unwrap_or(0);
    let (lo, hi) = mean_band_95(3.0, results.len());
    let mut per_frame = Vec::new();
    for k in SETTLE_FRAMES as usize..frames {
        let v: Vec<f64> = results.iter().filter_map(|r| r.report.per_frame[k].nees).collect();
        if v.len() == results.len() {
            per_frame.push(mean(&v));
        }
    }
    let inside = per_frame.iter().filter(|v| (lo..=hi).contains(*v)).count();
    let max = |v: &[f64]| v.iter().cloned().fold(f64::NAN, f64::max);
    println!("{path}: {} seeds, pixel σ = {} px, {frames} frames, {failures} failed", results.len(), scene.pixel_std);
    println!("  Sim(3) ATE / length     mean {:.3} %, max {:.3} %", mean(&ate_pct), max(&ate_pct));
    println!(
        "  Sim(3) scale            mean {:.4}, range {:.4}..{:.4}",
        mean(&scale),
        scale.iter().cloned().fold(f64::NAN, f64::min),
        max(&scale)
    );
    if map.is_empty() {
        println!("  map RMSE (Sim(3))       n/a (no converged points)");
    } else {
        println!(
            "  map RMSE (Sim(3))       mean {:.4} m over {} runs (min {:.4}, max {:.4})",
            mean(&map),
            map.len(),
            map.iter().cloned().fold(f64::NAN, f64::min),
            max(&map)
        );
    }
    let of_sigma = if scene.pixel_std > 0.0 {
        format!(" ({:.1} % of σ)", 100.0 * mean(&reproj) / scene.pixel_std)
    } else {
        String::new()
    };
    println!("  reprojection RMS 30+    mean {:.3} px{of_sigma}", mean(&reproj));
    println!("  NIS / dof 30+           mean {:.3}", mean(&nis));
    println!(
        "  NEES (position) 30+     mean over seeds and frames {:.2}; 95 % band of a {}-seed mean [{lo:.2}, {hi:.2}]; {:.0} % of frames inside",
        mean(&per_frame),
        results.len(),
        100.0 * inside as f64 / per_frame.len().max(1) as f64
    );
}
