//! Properties of the filter over random scenes: whatever it reports as a result is finite, P
//! stays symmetric positive semi-definite, and a failure is an error naming its frame.
#![cfg(not(target_arch = "wasm32"))]

use monoslam::ekf::{Config, Slam};
use monoslam::run::{self, RunOptions, Truth, init_from_truth};
use monoslam::scene::{Scene, simulate};
use proptest::prelude::*;

/// A small random scene: points in a box in front of a camera that moves and turns.
fn scene_json(seed: u64, noise: f64, outliers: f64, speed: f64, turn: f64, ransac: bool, gate: bool) -> String {
    serde_json::json!({
        "camera": {"width": 320, "height": 240, "fx": 250, "fy": 250, "cx": 160, "cy": 120},
        "random_points": {"count": 120, "min": [2, -3, -2], "max": [8, 3, 2], "seed": seed},
        "trajectory": {"frames": 40, "interpolation": "smooth", "keyframes": [
            {"frame": 0, "position": [0, 0, 0], "look_at": [5, 0, 0]},
            {"frame": 20, "position": [0, speed, 0.1], "look_at": [5, turn, 0]},
            {"frame": 39, "position": [0.2, 2.0 * speed, 0], "look_at": [5, 2.0 * turn, 0.2]}]},
        "noise": {"pixel_std": noise, "seed": seed + 1},
        "outliers": {"fraction": outliers, "seed": seed + 2},
        "filter": {"gate_chi2": if gate { serde_json::json!(5.9915) } else { serde_json::Value::Null },
                   "ransac": if ransac { serde_json::json!({}) } else { serde_json::Value::Null },
                   "max_features": 40}
    })
    .to_string()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn reported_results_are_finite_and_p_stays_symmetric_psd(
        seed in 0u64..1000,
        noise in 0.0f64..3.0,
        outliers in prop_oneof![Just(0.0), 0.0f64..0.5],
        speed in -1.0f64..1.0,
        turn in -3.0f64..3.0,
        ransac in any::<bool>(),
        gate in any::<bool>(),
    ) {
        let text = scene_json(seed, noise, outliers, speed, turn, ransac, gate);
        let scene = Scene::from_json(&text).unwrap();
        let sim = simulate(&scene);
        prop_assume!(!sim.tracks.is_empty());
        let mut config = Config::from_json(&text).unwrap();
        let truth = Truth::from_frames(&sim.truth);
        let options = RunOptions { truth: Some(&truth), truth_points: Some(&sim.points), init_from_truth: true };
        let out = run::run(&sim.tracks, &config, options, &mut || 0.0, &mut |_, _| {}).unwrap();
        prop_assert!(out.report.is_finite(), "a reported value is not finite");
        if let Some(e) = &out.failure {
            // A failure names the frame; the frames before it are all reported.
            prop_assert!(e.to_string().contains("frame"));
            prop_assert!(out.report.error.is_some());
        }
        // The covariance along the way.
        init_from_truth(&mut config, &truth, sim.tracks.frame_range().unwrap().0).unwrap();
        let mut slam = Slam::new(config.camera, config.filter);
        for f in sim.tracks.frames() {
            if slam.step(f.frame, f.observations).is_err() {
                break;
            }
            let p = &slam.state().p;
            prop_assert!(p == &p.transpose(), "frame {}: P not symmetric", f.frame);
            prop_assert!(p.iter().all(|v| v.is_finite()));
        }
        let p = slam.state().p.clone();
        let eig = p.symmetric_eigenvalues();
        let (min, max) = eig.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
        prop_assert!(min >= -1e-9 * max.max(1e-12), "eigenvalue {min} (largest {max})");
    }
}
