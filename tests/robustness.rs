//! The default filter holds on real camera motion (issue 10, point 2), on the repository's copy
//! of three recorded EuRoC paths (`tests/data/motions/`, 600 frames each) and on the example
//! scenes without their tuned `"filter"` sections: with only the camera, the frame rate and the
//! pixel noise given, for noise seeds 1 and 2, started from the truth and from rest, every run's
//! Sim(3) ATE is under 1 % of the path's length and the median under 0.5 %.
#![cfg(not(target_arch = "wasm32"))]

use monoslam::ekf::Config;
use monoslam::formats::tum::parse_tum;
use monoslam::run::{self, RunOptions, Truth};
use monoslam::scene::{Scene, TrajectoryScene, scene_from_trajectory, simulate};
use serde_json::{Value, json};

const EUROC_CAMERA: &str =
    r#"{"width": 752, "height": 480, "fx": 458.654, "fy": 457.296, "cx": 367.215, "cy": 248.375}"#;

/// Sim(3) ATE as % of the path length, and whether the run was trusted, of the default filter
/// (the scene has no "filter" section) over `scene` with noise seed `seed`.
fn run_defaults(scene: &Value, seed: u64, from_truth: bool) -> (f64, bool) {
    let m = run_with(scene, seed, from_truth, None);
    (m.0, m.1)
}

/// [`run_defaults`] with the filter's `linearization` set, and the run's mean position NEES and
/// share of frames with the true scale within the filter's 2σ.
fn run_with(scene: &Value, seed: u64, from_truth: bool, linearization: Option<&str>) -> (f64, bool, f64, f64) {
    let mut scene = scene.clone();
    scene.as_object_mut().unwrap().remove("filter");
    if let Some(l) = linearization {
        scene["filter"] = json!({"linearization": l});
    }
    let out = run_scene(&scene, seed, from_truth);
    let m = &out.report.metrics;
    assert!(out.failure.is_none(), "{:?}", out.failure);
    (
        100.0 * m.ate_rmse_sim3.unwrap() / m.trajectory_length.unwrap(),
        out.report.health.trusted,
        m.mean_nees.unwrap_or(f64::NAN),
        m.scale_in_2sigma.unwrap_or(f64::NAN),
    )
}

/// The scene simulated with σ = 1 px noise seeded `seed`, filtered with its config.
fn run_scene(scene: &Value, seed: u64, from_truth: bool) -> run::RunOutput {
    let mut scene = scene.clone();
    scene["noise"] = json!({"pixel_std": 1.0, "seed": seed});
    let text = scene.to_string();
    let sim = simulate(&Scene::from_json(&text).unwrap());
    let config = Config::from_json(&text).unwrap();
    let truth = Truth::from_frames(&sim.truth);
    let options = RunOptions { truth: Some(&truth), truth_points: None, init_from_truth: from_truth };
    run::run(&sim.tracks, &config, options, &mut || 0.0, &mut |_, _| {}).unwrap()
}

fn motion(name: &str) -> Value {
    stretch(&format!("{name}-200-800"))
}

/// Points around the poses of `tests/data/motions/{file}.tum`, seeded 1 (as `monoslam scene`).
fn stretch(file: &str) -> Value {
    let path = format!("{}/tests/data/motions/{file}.tum", env!("CARGO_MANIFEST_DIR"));
    let poses = parse_tum(&std::fs::read_to_string(path).unwrap()).unwrap();
    let camera_json: Value = serde_json::from_str(EUROC_CAMERA).unwrap();
    let spec: monoslam::spec::CameraSpec = serde_json::from_value(camera_json.clone()).unwrap();
    let camera = spec.build("camera").unwrap();
    let options = TrajectoryScene { seed: 1, ..TrajectoryScene::default() };
    scene_from_trajectory(&poses, &camera, &camera_json, &options).unwrap().0
}

/// A built-in scene (`data/builtin/`).
fn example(name: &str) -> Value {
    serde_json::from_str(monoslam::scene::builtin_scene(name).expect("a built-in scene")).unwrap()
}

fn check(scenes: &[(&str, Value)]) {
    let mut results = Vec::new();
    for (name, scene) in scenes {
        for seed in [1, 2] {
            for from_truth in [true, false] {
                let (ate, trusted) = run_defaults(scene, seed, from_truth);
                results.push((
                    format!("{name} seed {seed} from {}", if from_truth { "truth" } else { "rest" }),
                    ate,
                    trusted,
                ));
            }
        }
    }
    let table: Vec<String> =
        results.iter().map(|(n, a, t)| format!("{n}: {a:.3} %{}", if *t { "" } else { " (not trusted)" })).collect();
    for (name, ate, trusted) in &results {
        assert!(*ate < 1.0, "{name}: Sim(3) ATE {ate:.3} % of the path\n{}", table.join("\n"));
        // A run that holds raises no warning: the health check gives no false alarm here.
        assert!(*trusted, "{name} is not trusted\n{}", table.join("\n"));
    }
    let mut ates: Vec<f64> = results.iter().map(|r| r.1).collect();
    ates.sort_by(f64::total_cmp);
    let median = (ates[(ates.len() - 1) / 2] + ates[ates.len() / 2]) / 2.0;
    assert!(median < 0.5, "median Sim(3) ATE {median:.3} %\n{}", table.join("\n"));
}

#[test]
fn the_default_filter_holds_on_recorded_motion() {
    check(&[("MH01", motion("MH01")), ("V101", motion("V101")), ("V102", motion("V102"))]);
}

#[test]
fn the_default_filter_holds_on_the_example_scenes_without_their_tuning() {
    check(&[("room", example("room")), ("corridor", example("corridor"))]);
}

/// 600 poses at 20 Hz of `scripts/paths`' helix from time `start_s`: once round a 1.2 m circle
/// every 20 s, climbing 5 cm/s, looking outward and ahead — a constant turn in which every
/// feature leaves the view within a few seconds — with points around it seeded `points_seed`.
fn helix(start_s: f64, points_seed: u64) -> Value {
    use monoslam::formats::tum::StampedPose;
    use monoslam::geometry::{Pose, Quat, look_at};
    use nalgebra::Vector3;
    let poses: Vec<StampedPose> = (0..600)
        .map(|i| {
            let t = start_s + i as f64 / 20.0;
            let a = 2.0 * std::f64::consts::PI * t / 20.0;
            let z = 1.0 + 0.05 * t;
            let position = Vector3::new(1.2 * a.cos(), 1.2 * a.sin(), z);
            let target = Vector3::new(3.0 * (a + 0.6).cos(), 3.0 * (a + 0.6).sin(), z);
            let r = look_at(&position, &target, &Vector3::z()).unwrap();
            StampedPose { timestamp: t, pose: Pose { position, world_from_camera: Quat::from_rotation_matrix(&r) } }
        })
        .collect();
    let camera_json: Value = serde_json::from_str(EUROC_CAMERA).unwrap();
    let spec: monoslam::spec::CameraSpec = serde_json::from_value(camera_json.clone()).unwrap();
    let camera = spec.build("camera").unwrap();
    let options = TrajectoryScene { seed: points_seed, ..TrajectoryScene::default() };
    scene_from_trajectory(&poses, &camera, &camera_json, &options).unwrap().0
}

/// Where features come and go fast the map's scale holds (issue 21): on the helix, the default
/// filter's new features take their inverse depth relative to the map's, and every run — seeds 1
/// and 2, from the truth and from rest, two stretches — stays under 1 % Sim(3) ATE and is trusted
/// (measured 0.30–0.61 %, median 0.38 %). With each feature's own fixed `ρ₀ ± σ_ρ`
/// (`relative_inverse_depth: null`) those priors pull the scale from where it started to where
/// they agree within seconds: 0.41–8.97 %, three runs over 1 %.
#[test]
fn the_scale_holds_on_a_turning_camera() {
    check(&[("helix from 17.5 s", helix(17.5, 1)), ("helix from 30 s", helix(30.0, 1))]);
}

/// The verdict catches a failure that the run-wide checks miss (issue 21, point 4): on a held-out
/// stretch of MH_01 (poses 1100–1699, not among the study's), noise seed 1, from rest, the
/// default filter loses itself in frames 38–67 (33 % of the observations rejected, the accepted
/// innovations' NIS/dof 1.97 against a bound of 1.10) and ends at 2.9 % Sim(3) ATE, with 7.8 % of
/// the observations rejected over the run and a mean NIS/dof of 1.25 — the windowed innovation
/// test reports it not trusted, naming those frames. The runs of `check` above, all under 1 %,
/// are trusted: no false alarm there. (The V1_01 stretch 1350–1949 that this test used before
/// no longer fails: 0.19 % since new features' depths are relative to the map's.)
#[test]
fn the_verdict_reports_a_run_that_lost_itself() {
    let out = run_scene(&stretch("MH01-1100-1700"), 1, false);
    let (m, h) = (&out.report.metrics, &out.report.health);
    let ate = 100.0 * m.ate_rmse_sim3.unwrap() / m.trajectory_length.unwrap();
    assert!(ate >= 1.0, "a failure to catch: Sim(3) ATE {ate:.2} %");
    assert!(h.rejected_share.unwrap() < monoslam::run::health::REJECTED_SHARE_HIGH, "{h:?}");
    assert!(m.mean_nis_settled.unwrap() < monoslam::run::health::NIS_PER_DOF_HIGH, "{m:?}");
    assert!(!h.trusted, "ATE {ate:.2} % reported trusted: {h:?}");
    let w = h.warnings.iter().find(|w| w.kind == monoslam::run::health::WarningKind::Lost).expect("{h:?}");
    assert!(w.message.contains("the innovations are larger than the filter's covariance allows"), "{}", w.message);
    assert!(w.frames[0] < 100, "the loss is early in the run: {:?}", w.frames);
}

/// The observability-constrained filter's covariance tells the truth about the scale on recorded
/// motion (issue 21; docs/consistency.md): started from the truth, on the three EuRoC
/// paths with noise seeds 1 and 2, the true scale lies within its 2σ on at least 90 % of every
/// run's frames (the standard EKF: 0–3 %), the median over runs of the mean position NEES is at
/// most 9 and no run's above 50, issue 21's targets (measured 4.5, at most 20.2; the standard EKF's
/// median 572), and every run stays under 1 % Sim(3) ATE.
#[test]
fn the_observability_constrained_filter_is_honest_about_its_scale() {
    let mut nees = Vec::new();
    let mut table = Vec::new();
    for name in ["MH01", "V101", "V102"] {
        let scene = motion(name);
        for seed in [1, 2] {
            let (ate, _, n, inside) = run_with(&scene, seed, true, Some("observability_constrained"));
            table.push(format!(
                "{name} seed {seed}: ATE {ate:.3} %, NEES {n:.1}, scale within 2σ on {:.0} %",
                100.0 * inside
            ));
            assert!(ate < 1.0 && inside >= 0.9, "{}", table.join("\n"));
            nees.push(n);
        }
    }
    nees.sort_by(f64::total_cmp);
    let median = (nees[2] + nees[3]) / 2.0;
    assert!(median <= 9.0, "median NEES {median:.1}\n{}", table.join("\n"));
    assert!(nees[5] <= 50.0, "a run's mean NEES is {:.1}\n{}", nees[5], table.join("\n"));
}

/// The verdict catches a failure whose innovations fit the gate (issue 21, point 4): the helix
/// from 30 s with points seeded 5 and noise seed 6 (a stretch of "our own paths" in
/// docs/consistency.md), started from rest, has its scale fall from 3.3 to 0.67 of the truth's in
/// the first 120 frames and ends at 8.1 % Sim(3) ATE, with 3.5 % of the observations rejected,
/// no lost window and a mean NIS/dof of 1.14 from frame 30 — but in frames 20–49 the innovations are 63
/// standard deviations above what its covariance allows, and the overconfidence test says so.
#[test]
fn the_verdict_reports_a_run_that_was_overconfident() {
    use monoslam::run::health::{self, WarningKind};
    let out = run_scene(&helix(30.0, 5), 6, false);
    let (m, h) = (&out.report.metrics, &out.report.health);
    let ate = 100.0 * m.ate_rmse_sim3.unwrap() / m.trajectory_length.unwrap();
    assert!(ate >= 1.0, "a failure to catch: Sim(3) ATE {ate:.2} %");
    assert!(h.rejected_share.unwrap() < health::REJECTED_SHARE_HIGH, "{h:?}");
    assert!(m.mean_nis_settled.unwrap() < health::NIS_PER_DOF_HIGH, "{m:?}");
    assert!(health::worst_window(&out.report.per_frame).is_none(), "{h:?}");
    assert!(!h.trusted, "ATE {ate:.2} % reported trusted: {h:?}");
    let w = h.warnings.iter().find(|w| w.kind == WarningKind::Overconfident).expect("{h:?}");
    assert!(w.message.contains("far larger than the filter's covariance allows"), "{}", w.message);
    assert!(w.frames[0] < 60, "the overconfidence is at the start: {:?}", w.frames);
}

/// At a take-off the verdict tells a mild mismatch from a failure (issue 21, point 4): on V1_01's
/// first 600 poses (the quadrotor rests, then climbs away), noise seed 1, the run from rest ends
/// at 0.16 % and is trusted — its innovations at the take-off (frames 85–114) are 11 standard
/// deviations above a consistent window's, NIS/dof 1.27, but under the overconfidence test's 1.4
/// — while the run from the truth loses its scale (0.11 of the truth's) and ends at 1.17 %, its
/// NIS/dof 1.52 in frames 124–153, and is reported.
#[test]
fn the_verdict_tells_a_take_off_from_a_failure() {
    use monoslam::run::health::{self, WarningKind};
    let scene = stretch("V101-0-600");
    let ate = |out: &run::RunOutput| {
        let m = &out.report.metrics;
        100.0 * m.ate_rmse_sim3.unwrap() / m.trajectory_length.unwrap()
    };
    let rest = run_scene(&scene, 1, false);
    let h = &rest.report.health;
    assert!(ate(&rest) < 1.0 && h.trusted, "from rest: {:.2} %, {h:?}", ate(&rest));
    // The take-off's window: past ten standard deviations, short of the ratio.
    let z = |nis_per_dof: f64, dof: usize| (nis_per_dof - 1.0) / (2.0 / dof as f64).sqrt();
    let worst =
        rest.report.per_frame[85..115].iter().fold((0.0, 0), |(n, d), f| (n + f.nis.unwrap_or(0.0), d + f.nis_dof));
    let ratio = worst.0 / worst.1 as f64;
    assert!(z(ratio, worst.1) > health::NIS_OVERCONFIDENT_Z && ratio < health::NIS_OVERCONFIDENT_RATIO, "{ratio}");
    let truth = run_scene(&scene, 1, true);
    let h = &truth.report.health;
    assert!(ate(&truth) >= 1.0 && !h.trusted, "from the truth: {:.2} %, {h:?}", ate(&truth));
    assert!(h.warnings.iter().any(|w| w.kind == WarningKind::Overconfident), "{h:?}");
}
