//! Outliers against rejection: `cargo run --release --example outlier_study [SEEDS]`.
//!
//! The room and the corridor with 0, 10, 30 and 50 % of the observations replaced by uniform
//! pixels (`"outliers"` in the scene), filtered from the truth with no rejection, the χ² gate
//! (5.9915), the gate followed by 1-point RANSAC in every frame (`"joint_test": null`; all three
//! over the scene's tuned `"filter"` section), and the default filter (the scene's section removed). For each: the mean Sim(3) ATE over the seeds
//! (as a percentage of the trajectory length), the share of the outliers (of features in the state)
//! that the update used, the share of the inliers it rejected, and the median time per step.

use monoslam::ekf::config::parse_filter_spec;
use monoslam::ekf::{Config, MeasurementStatus, Slam};
use monoslam::metrics;
use monoslam::run::{Truth, init_from_truth};
use monoslam::scene::{Scene, simulate};
use nalgebra::Vector3;
use std::collections::HashSet;
use std::time::Instant;

/// The method that runs the default filter: the scene's `"filter"` section is removed.
const DEFAULTS: &str = "defaults";

struct Cell {
    ate_pct: Vec<f64>,
    outliers_used: usize,
    outliers_seen: usize,
    inliers_rejected: usize,
    inliers_seen: usize,
    step_ms: Vec<f64>,
    failed: usize,
}

fn run(text: &str, filter: &str, fraction: f64, seed: u64, cell: &mut Cell) {
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    if filter == DEFAULTS {
        v.as_object_mut().unwrap().remove("filter");
    }
    v["noise"]["seed"] = seed.into();
    v["outliers"] = serde_json::json!({"fraction": fraction, "seed": 1000 + seed});
    let scene = Scene::from_json(&v.to_string()).unwrap();
    let overrides = if filter == DEFAULTS { "{}" } else { filter };
    let mut config = Config::from_json_with(&v.to_string(), &parse_filter_spec(overrides).unwrap()).unwrap();
    let sim = simulate(&scene);
    init_from_truth(&mut config, &Truth::from_frames(&sim.truth), 0).unwrap();
    let bad: HashSet<(u32, u32)> = sim.outliers.iter().copied().collect();
    let mut slam = Slam::new(config.camera, config.filter);
    let (mut est, mut truth) = (Vec::new(), Vec::new());
    for f in sim.tracks.frames() {
        let t0 = Instant::now();
        let Ok(e) = slam.step(f.frame, f.observations) else {
            cell.failed += 1;
            return;
        };
        cell.step_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        for m in &e.measurements {
            let used = m.status == MeasurementStatus::Accepted;
            let judged = matches!(
                m.status,
                MeasurementStatus::Accepted | MeasurementStatus::RejectedByGate | MeasurementStatus::RejectedByRansac
            );
            if !judged {
                continue;
            }
            if bad.contains(&(f.frame, m.feature)) {
                cell.outliers_seen += 1;
                cell.outliers_used += usize::from(used);
            } else {
                cell.inliers_seen += 1;
                cell.inliers_rejected += usize::from(!used);
            }
        }
        est.push(Vector3::from(e.position));
        truth.push(sim.truth[f.frame as usize].position);
    }
    let (ate, _) = metrics::ate_sim3(&est, &truth).unwrap();
    cell.ate_pct.push(100.0 * ate / metrics::path_length(&truth));
}

fn main() {
    let seeds: u64 = std::env::args().nth(1).map_or(10, |s| s.parse().expect("SEEDS is a number"));
    let methods = [
        ("no rejection", r#"{"gate_chi2": null}"#),
        ("χ² gate", r#"{"gate_chi2": 5.9915}"#),
        ("1-point RANSAC", r#"{"gate_chi2": 5.9915, "ransac": {"joint_test": null}}"#),
        ("defaults", DEFAULTS),
    ];
    println!("{seeds} seeds per line (noise seeds 0..{seeds}, outlier seeds 1000..)\n");
    println!(
        "| scene | outliers | method | Sim(3) ATE / length, mean (max) | outliers used | inliers rejected | step (median) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for monoslam::scene::builtin::BuiltinScene { name, text, .. } in monoslam::scene::BUILTIN_SCENES {
        for fraction in [0.0, 0.1, 0.3, 0.5] {
            for (label, filter) in methods {
                let mut cell = Cell {
                    ate_pct: Vec::new(),
                    outliers_used: 0,
                    outliers_seen: 0,
                    inliers_rejected: 0,
                    inliers_seen: 0,
                    step_ms: Vec::new(),
                    failed: 0,
                };
                for seed in 0..seeds {
                    run(text, filter, fraction, seed, &mut cell);
                }
                cell.step_ms.sort_by(f64::total_cmp);
                let n = cell.ate_pct.len().max(1) as f64;
                let mean = cell.ate_pct.iter().sum::<f64>() / n;
                let max = cell.ate_pct.iter().cloned().fold(0.0, f64::max);
                let pct = |a: usize, b: usize| {
                    if b == 0 { "—".to_string() } else { format!("{:.1} %", 100.0 * a as f64 / b as f64) }
                };
                let failed = if cell.failed > 0 { format!(", {} diverged", cell.failed) } else { String::new() };
                println!(
                    "| {name} | {:.0} % | {label} | {mean:.3} % ({max:.3} %){failed} | {} | {} | {:.2} ms |",
                    fraction * 100.0,
                    pct(cell.outliers_used, cell.outliers_seen),
                    pct(cell.inliers_rejected, cell.inliers_seen),
                    cell.step_ms[cell.step_ms.len() / 2]
                );
            }
        }
    }
}
