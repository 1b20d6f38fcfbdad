//! The filter against ground truth and its own invariants.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use monoslam::ekf::inverse_depth::{NewFeature, from_xyz};
use monoslam::ekf::motion::{CameraState, MotionJacobian};
use monoslam::ekf::state::{Fate, State};
use monoslam::ekf::update::{self, Measurement, Workspace};
use monoslam::ekf::{Config, Parametrization, Slam, SlamError, measurement};
use monoslam::metrics::{self, chi2::mean_band_95};
use monoslam::run::{self, RunOptions, RunOutput, Truth};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::{Observation, parse_tracks};
use nalgebra::{DMatrix, SMatrix, Vector2, Vector3};

/// A built-in scene (`data/builtin/`) or one of `examples/scenes/`.
fn example(name: &str) -> String {
    monoslam::scene::builtin_scene(name).map(str::to_string).unwrap_or_else(|| {
        std::fs::read_to_string(format!("{}/examples/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"))).unwrap()
    })
}

/// Simulates a scene file and runs the filter on it from the truth, with the file as config.
fn run_scene(text: &str) -> (Scene, RunOutput) {
    let scene = Scene::from_json(text).unwrap();
    let config = Config::from_json(text).unwrap();
    let sim = simulate(&scene);
    let truth = Truth::from_frames(&sim.truth);
    let options = RunOptions { truth: Some(&truth), truth_points: Some(&sim.points), init_from_truth: true };
    let out = run::run(&sim.tracks, &config, options, &mut || 0.0, &mut |_, _| {}).unwrap();
    (scene, out)
}

#[test]
fn both_example_scenes_meet_the_accuracy_targets() {
    for name in ["room", "corridor"] {
        let (scene, out) = run_scene(&example(name));
        let m = &out.report.metrics;
        assert!(out.failure.is_none(), "{name}: {:?}", out.failure);
        let length = m.trajectory_length.unwrap();
        let ate = m.ate_rmse_sim3.unwrap();
        assert!(ate < 0.01 * length, "{name}: Sim(3) ATE {ate} m over a {length} m trajectory");
        let reprojection = m.reprojection_rms_settled.unwrap();
        assert!(
            (reprojection - scene.pixel_std).abs() <= 0.25 * scene.pixel_std,
            "{name}: reprojection RMS {reprojection} px for σ = {} px",
            scene.pixel_std
        );
        // The innovations are as large as the filter expects (NIS / dof ≈ 1).
        let nis = m.mean_nis_settled.unwrap();
        assert!((0.8..1.2).contains(&nis), "{name}: NIS/dof {nis}");
        // Converged points are where they should be, after the same alignment (within 2 % of the
        // trajectory's length).
        let map = m.map_rmse_sim3.unwrap();
        assert!(m.map_points >= 20 && map < 0.02 * length, "{name}: map RMSE {map} m over {} points", m.map_points);
    }
}

#[test]
fn a_radial_tangential_camera_meets_the_accuracy_target() {
    // The room through EuRoC MAV's cam0 (752×480, Kalibr's radtan): barrel distortion that moves
    // the corners by about 90 px. The simulator distorts, the filter undistorts.
    let euroc = serde_json::json!({"width": 752, "height": 480, "fx": 458.654, "fy": 457.296, "cx": 367.215,
        "cy": 248.375, "distortion": {"model": "radtan", "k1": -0.28340811, "k2": 0.07395907, "p1": 0.00019359,
        "p2": 1.76187114e-05}});
    let mut scene: serde_json::Value = serde_json::from_str(&example("room")).unwrap();
    scene["camera"] = euroc;
    let (scene, out) = run_scene(&scene.to_string());
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let m = &out.report.metrics;
    let (ate, length) = (m.ate_rmse_sim3.unwrap(), m.trajectory_length.unwrap());
    assert!(ate < 0.01 * length, "Sim(3) ATE {ate} m over a {length} m trajectory");
    let reprojection = m.reprojection_rms_settled.unwrap();
    assert!(
        (reprojection - scene.pixel_std).abs() <= 0.25 * scene.pixel_std,
        "reprojection RMS {reprojection} px for σ = {} px",
        scene.pixel_std
    );
    assert!(out.report.health.trusted, "{:?}", out.report.health);
    // The lens matters: the same tracks read through a pinhole give a path more than ten times
    // worse (11 % of its length when this was written, against 0.1 %).
    let sim = simulate(&scene);
    let mut pinhole = scene.camera;
    pinhole.distortion = monoslam::geometry::Distortion::None;
    let config = Config { camera: pinhole, ..Config::from_json(&example("room")).unwrap() };
    let truth = Truth::from_frames(&sim.truth);
    let options = RunOptions { truth: Some(&truth), truth_points: Some(&sim.points), init_from_truth: true };
    let blind = run::run(&sim.tracks, &config, options, &mut || 0.0, &mut |_, _| {}).unwrap();
    let blind_ate = blind.report.metrics.ate_rmse_sim3.unwrap_or(f64::INFINITY);
    assert!(blind_ate > 10.0 * ate, "without the lens model: Sim(3) ATE {blind_ate} m, with it {ate} m");
}

#[test]
fn features_at_infinity_neither_break_the_update_nor_drag_the_camera() {
    let base = example("room");
    let mut with_far: serde_json::Value = serde_json::from_str(&base).unwrap();
    // Stars: 40 points a million metres away in the directions the camera looks (azimuth 0–90°),
    // given first so that they have the lowest ids and are initialised first.
    let stars: Vec<serde_json::Value> = (0..40)
        .map(|i| {
            let az = (i as f64 / 40.0) * std::f64::consts::FRAC_PI_2;
            let el = ((i % 5) as f64 - 3.0) * 0.06;
            serde_json::json!([1e6 * az.cos() * el.cos(), 1e6 * az.sin() * el.cos(), 1e6 * el.sin()])
        })
        .collect();
    with_far["points"] = stars.into();
    let (_, far) = run_scene(&with_far.to_string());
    let (_, near) = run_scene(&base);
    assert!(far.failure.is_none(), "{:?}", far.failure);
    let (a, b) = (far.report.metrics.ate_rmse_sim3.unwrap(), near.report.metrics.ate_rmse_sim3.unwrap());
    assert!(a < 1.5 * b + 0.005, "ATE with points at infinity {a} m, without {b} m");
    // The far points were used, and their inverse depth stays near zero.
    let far_points: Vec<_> = far.map.iter().chain(&far.retired).filter(|p| p.id < 40).collect();
    assert!(far_points.len() >= 10, "only {} far points entered the state", far_points.len());
    for p in far_points {
        if let Some(rho) = p.inverse_depth {
            assert!(rho.abs() < 0.05, "feature {} at 1e6 m has ρ = {rho}", p.id);
        }
    }
}

#[test]
fn no_inverse_depth_is_left_negative_after_an_update() {
    // Points a million metres away: their ρ̂ scatter about 0 under the pixel noise. With
    // `nonnegative_inverse_depth` (the default) no step leaves one below 0; without, some do.
    let mut scene: serde_json::Value = serde_json::from_str(&example("room")).unwrap();
    let stars: Vec<serde_json::Value> = (0..40)
        .map(|i| {
            let az = (i as f64 / 40.0) * std::f64::consts::FRAC_PI_2;
            serde_json::json!([1e6 * az.cos(), 1e6 * az.sin(), 1e5 * ((i % 5) as f64 - 2.0) * 0.06])
        })
        .collect();
    scene["points"] = stars.into();
    let text = scene.to_string();
    let sim = simulate(&Scene::from_json(&text).unwrap());
    let lowest = |on: bool| {
        let mut config = Config::from_json(&text).unwrap();
        config.filter.nonnegative_inverse_depth = on;
        let mut slam = Slam::new(config.camera, config.filter);
        let mut lowest = f64::INFINITY;
        for f in sim.tracks.frames().take(200) {
            slam.step(f.frame, f.observations).unwrap();
            let s = slam.state();
            for (i, feature) in s.features().iter().enumerate() {
                if feature.kind == Parametrization::InverseDepth {
                    lowest = lowest.min(s.feature_mean(i)[5]);
                }
            }
        }
        lowest
    };
    assert!(lowest(true) >= 0.0, "a ρ of {} after an update", lowest(true));
    assert!(lowest(false) < 0.0, "without the projection no ρ went negative: the test shows nothing");
}

#[test]
fn the_joint_test_skips_ransac_on_clean_tracks_but_not_on_mismatches() {
    // The room with 1-point RANSAC and no gate, so that RANSAC alone faces the mismatches.
    let run = |outliers: bool, joint_test: Option<f64>| {
        let mut scene: serde_json::Value = serde_json::from_str(&example("room")).unwrap();
        scene["filter"]["ransac"] = serde_json::json!({ "joint_test": joint_test });
        scene["filter"]["gate_chi2"] = serde_json::Value::Null;
        if outliers {
            scene["outliers"] = serde_json::json!({"fraction": 0.1, "seed": 3});
        }
        let (_, out) = run_scene(&scene.to_string());
        assert!(out.failure.is_none(), "{:?}", out.failure);
        let m = &out.report.metrics;
        (m.rejected_by_ransac, 100.0 * m.ate_rmse_sim3.unwrap() / m.trajectory_length.unwrap())
    };
    // Clean tracks: RANSAC's threshold drops good measurements that the joint test keeps.
    let (always, _) = run(false, None);
    let (tested, ate) = run(false, Some(0.99));
    assert!(always > 0 && tested < always / 4, "RANSAC rejected {always} always, {tested} after the joint test");
    assert!(ate < 1.0, "clean, joint test: Sim(3) ATE {ate:.2} %");
    // One observation in ten a mismatch: the joint test fails, RANSAC runs and keeps them out.
    let (rejected, ate) = run(true, Some(0.99));
    let (rejected_always, _) = run(true, None);
    assert!(rejected > rejected_always / 2, "mismatches: RANSAC rejected {rejected} (always: {rejected_always})");
    assert!(ate < 1.0, "mismatches, joint test: Sim(3) ATE {ate:.2} %");
}

/// `examples/scenes/room-loop.json`: 1,000 frames once round the room.
fn long_scene() -> String {
    example("room-loop")
}

#[test]
fn the_covariance_stays_symmetric_positive_semidefinite_over_1000_frames() {
    let text = long_scene();
    let scene = Scene::from_json(&text).unwrap();
    let mut config = Config::from_json(&text).unwrap();
    let sim = simulate(&scene);
    run::init_from_truth(&mut config, &Truth::from_frames(&sim.truth), 0).unwrap();
    let mut slam = Slam::new(config.camera, config.filter);
    for frame in 0..1000u32 {
        let e = slam.step(frame, sim.tracks.frame(frame)).unwrap_or_else(|err| panic!("{err}"));
        let p = &slam.state().p;
        assert_eq!(p, &p.transpose(), "frame {frame}: P is not exactly symmetric");
        assert!((0..p.nrows()).all(|i| p[(i, i)] >= 0.0), "frame {frame}: a negative variance");
        if frame % 50 == 49 {
            // Positive semi-definite: a new feature's anchor starts as an exact copy of the camera
            // position, so P is singular in those directions until the camera moves on; rounding
            // may leave eigenvalues a hair below zero, never more.
            let eig = p.clone().symmetric_eigenvalues();
            let (min, max) = eig.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
            assert!(min >= -1e-12 * max, "frame {frame}: eigenvalue {min} (largest {max})");
            assert!(e.features_in_state > 10);
        }
    }
    let truth = Truth::from_frames(&sim.truth);
    assert!(truth.poses.len() == 1000);
}

#[test]
fn the_real_s3_tracks_give_a_straight_path_and_a_map_in_front() {
    let dir = common::s3_dir();
    let tracks = parse_tracks(&std::fs::read_to_string(dir.join("tracks.txt")).unwrap()).unwrap();
    let filter_file = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/filters/s3.json");
    let overrides = monoslam::ekf::config::parse_filter_spec(&std::fs::read_to_string(filter_file).unwrap()).unwrap();
    let config =
        Config::from_json_with(&std::fs::read_to_string(dir.join("camera.json")).unwrap(), &overrides).unwrap();
    let out = run::run(&tracks, &config, RunOptions::default(), &mut || 0.0, &mut |_, _| {}).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    assert_eq!(out.report.per_frame.len(), 720);
    let rms = out.report.metrics.reprojection_rms_settled.unwrap();
    assert!(rms < 2.0, "reprojection RMS {rms} px");
    // Straight: close to its principal axis, and never going back along it.
    let path: Vec<Vector3<f64>> = out.trajectory.iter().map(|p| p.pose.position).collect();
    let (off_axis, _) = metrics::straightness(&path).unwrap();
    let extent = (path[path.len() - 1] - path[0]).norm();
    assert!(off_axis < 0.03 * extent, "{off_axis} m off a straight line over {extent} m");
    let dir_of_travel = (path[path.len() - 1] - path[0]).normalize();
    let backwards: f64 = path.windows(2).map(|w| (-(w[1] - w[0]).dot(&dir_of_travel)).max(0.0)).sum();
    assert!(backwards < 0.02 * extent, "the path goes back {backwards} m over {extent} m");
    // The map: points in front of the camera that saw them, at distances of a room.
    let first = out.trajectory[0].pose;
    let points: Vec<Vector3<f64>> =
        out.map.iter().chain(&out.retired).filter_map(|p| p.position.map(Vector3::from)).collect();
    assert!(points.len() > 80, "{} map points", points.len());
    let in_front = points.iter().filter(|p| first.camera_from_world(p).z > 0.0).count();
    assert!(in_front as f64 > 0.95 * points.len() as f64, "{in_front} of {} points in front", points.len());
}

#[test]
fn localisation_against_known_points_is_consistent() {
    // With the map known exactly, the EKF is a well-posed localiser: the position NEES averaged
    // over seeds must lie in its χ² band. (Monocular SLAM is another matter: see docs/consistency.md.)
    let text = example("room");
    let mut scene = Scene::from_json(&text).unwrap();
    let config = Config::from_json(&text).unwrap().filter;
    let seeds = 20;
    let mut per_frame = vec![0.0; 300];
    for seed in 0..seeds {
        scene.noise_seed = seed;
        let sim = simulate(&scene);
        let dt = 1.0 / scene.fps;
        let (p0, p1) = (sim.truth[0], sim.truth[1]);
        let c = CameraState {
            position: p0.position,
            rotation: p0.world_from_camera,
            velocity: (p1.position - p0.position) / dt,
            angular_velocity: (p0.world_from_camera.conjugate() * p1.world_from_camera).to_rotation_vector() / dt,
        };
        let mut p_cc = MotionJacobian::zeros();
        for i in 7..13 {
            p_cc[(i, i)] = config.velocity_std.powi(2);
        }
        let mut s = State::new(&c, &p_cc);
        // The 30 lowest-id observations of each frame are measured; only those points are known.
        let used: std::collections::BTreeSet<u32> =
            sim.tracks.frames().flat_map(|f| f.observations.iter().take(30).map(|o| o.feature)).collect();
        let known: Vec<(u32, NewFeature)> = sim
            .points
            .iter()
            .filter(|p| used.contains(&p.id))
            .map(|p| {
                let y = from_xyz(&p0.position, &p.position);
                (p.id, NewFeature { y, d_camera: SMatrix::zeros(), d_measurement: SMatrix::zeros() })
            })
            .collect();
        s.add_features(&known, 0.0, &monoslam::ekf::state::DepthPrior::Independent { variance: 0.0 }, 0);
        s.restructure(&vec![Fate::Convert; known.len()]);
        let mut ws = Workspace::default();
        for frame in 1..300u32 {
            s.predict(dt, config.linear_accel_std, config.angular_accel_std);
            let cam = s.camera();
            let ms: Vec<Measurement> = sim
                .tracks
                .frame(frame)
                .iter()
                .take(30)
                .filter_map(|o| {
                    let i = s.index_of(o.feature)?;
                    let f = s.features()[i];
                    let pr =
                        measurement::predict(&scene.camera, f.kind, s.feature_mean(i), &cam.position, cam.rotation)
                            .ok()?;
                    Some(Measurement {
                        feature_id: o.feature,
                        offset: f.offset,
                        kind: f.kind,
                        z: Vector2::new(o.u, o.v),
                        h: pr.pixel,
                        d_camera: pr.d_camera,
                        d_feature: pr.d_feature,
                        extra_noise: nalgebra::Matrix2::zeros(),
                    })
                })
                .collect();
            update::update(&mut s, &ms, config.pixel_std.powi(2), &mut ws, false).unwrap();
            s.normalize_quaternion();
            let e = s.camera().position - sim.truth[frame as usize].position;
            let cov = s.p.fixed_view::<3, 3>(0, 0).into_owned();
            per_frame[frame as usize] += metrics::nees(&e, &cov).unwrap() / seeds as f64;
        }
    }
    let (lo, hi) = mean_band_95(3.0, seeds as usize);
    let settled = &per_frame[30..];
    let mean = settled.iter().sum::<f64>() / settled.len() as f64;
    let inside = settled.iter().filter(|v| (lo..=hi).contains(*v)).count() as f64 / settled.len() as f64;
    assert!((lo..=hi).contains(&mean), "mean NEES {mean} outside [{lo}, {hi}]");
    println!(
        "localisation-only NEES over {seeds} seeds, frames 30+: mean {mean:.3}, band [{lo:.2}, {hi:.2}], {:.0} % of frames inside",
        inside * 100.0
    );
    assert!(inside > 0.8, "only {:.0} % of frames inside the band", inside * 100.0);
}

/// The full SLAM with the default (observability-constrained) filter is consistent on the example
/// scenes (issue 21; docs/filter.md, "Results on the example scenes"): started from the truth, over 20
/// noise seeds, the position NEES averaged over the seeds frame by frame lies in its 95 % band on
/// more than 80 % of the frames from 30 on, and its mean over those frames in the band (measured:
/// room 2.85 and 99 %, corridor 2.78 and 94 %; with the fixed depth prior 3.08 and 90 %, 3.23 and
/// 86 %; the standard EKF's 15.2 and 0 %, 5.3 and 9 %).
#[test]
fn the_default_filter_is_consistent_on_the_example_scenes() {
    let seeds = 20u64;
    let (lo, hi) = mean_band_95(3.0, seeds as usize);
    for name in ["room", "corridor"] {
        let text = example(name);
        let config = Config::from_json(&text).unwrap();
        let mut per_frame: Vec<f64> = Vec::new();
        for seed in 0..seeds {
            let mut scene = Scene::from_json(&text).unwrap();
            scene.noise_seed = seed;
            let sim = simulate(&scene);
            let truth = Truth::from_frames(&sim.truth);
            let options = RunOptions { truth: Some(&truth), truth_points: Some(&sim.points), init_from_truth: true };
            let out = run::run(&sim.tracks, &config, options, &mut || 0.0, &mut |_, _| {}).unwrap();
            assert!(out.failure.is_none(), "{name} seed {seed}: {:?}", out.failure);
            let nees: Vec<f64> = out.report.per_frame.iter().skip(30).map(|f| f.nees.unwrap()).collect();
            per_frame.resize(nees.len(), 0.0);
            for (sum, n) in per_frame.iter_mut().zip(&nees) {
                *sum += n / seeds as f64;
            }
        }
        let mean = per_frame.iter().sum::<f64>() / per_frame.len() as f64;
        let inside = per_frame.iter().filter(|v| (lo..=hi).contains(*v)).count() as f64 / per_frame.len() as f64;
        let what = format!(
            "{name}: 20-seed NEES, frames 30+: mean {mean:.2} (band [{lo:.2}, {hi:.2}]), {:.0} % of frames inside",
            100.0 * inside
        );
        assert!((lo..=hi).contains(&mean) && inside > 0.8, "{what}");
    }
}

#[test]
fn bad_input_to_step_is_an_error_not_a_panic() {
    let text = example("room");
    let config = Config::from_json(&text).unwrap();
    let mut slam = Slam::new(config.camera, config.filter.clone());
    let o = |frame, feature, u: f64| Observation { frame, feature, u, v: 100.0 };
    slam.step(3, &[o(3, 1, 10.0)]).unwrap();
    assert_eq!(slam.step(3, &[]), Err(SlamError::FrameOutOfOrder { frame: 3, previous: 3 }));
    assert_eq!(slam.step(4, &[o(5, 1, 10.0)]), Err(SlamError::WrongFrame { frame: 4, found: 5 }));
    assert_eq!(
        slam.step(4, &[o(4, 1, 10.0), o(4, 1, 12.0)]),
        Err(SlamError::DuplicateFeature { frame: 4, feature: 1 })
    );
    assert_eq!(slam.step(4, &[o(4, 2, f64::NAN)]), Err(SlamError::NonFiniteObservation { frame: 4, feature: 2 }));
    // Input errors do not end the filter; frames may skip.
    assert!(slam.step(9, &[o(9, 1, 11.0)]).is_ok());
}

/// A config whose prediction overflows: 1e308 m/s over a gap of 4·10⁹ frames.
fn overflowing_config() -> Config {
    let mut config = Config::from_json(&example("room")).unwrap();
    config.filter.initial_velocity = Vector3::new(1e308, 1e308, 0.0);
    config
}

#[test]
fn a_numerical_failure_names_its_frame_and_ends_the_filter() {
    let config = overflowing_config();
    let mut slam = Slam::new(config.camera, config.filter);
    slam.step(0, &[Observation { frame: 0, feature: 1, u: 10.0, v: 20.0 }]).unwrap();
    let frame = 4_000_000_000;
    let err = slam.step(frame, &[]).unwrap_err();
    assert_eq!(err, SlamError::NonFinite { frame });
    assert!(err.to_string().contains("frame 4000000000"), "{err}");
    assert_eq!(slam.step(frame + 1, &[]), Err(SlamError::Failed { frame: frame + 1, failed_at: frame }));
}

#[test]
fn the_pipeline_reports_a_failure_with_the_frames_before_it() {
    let config = overflowing_config();
    let o = |frame, feature| Observation { frame, feature, u: 100.0 + feature as f64, v: 50.0 };
    let tracks = monoslam::tracks::Tracks::new(vec![o(0, 1), o(0, 2), o(1, 1), o(4_000_000_000, 1)]).unwrap();
    let out = run::run(&tracks, &config, RunOptions::default(), &mut || 0.0, &mut |_, _| {}).unwrap();
    let failed_at = match out.failure {
        Some(SlamError::NonFinite { frame } | SlamError::InnovationNotPositiveDefinite { frame }) => frame,
        other => panic!("expected a numerical failure, got {other:?}"),
    };
    assert_eq!(out.report.per_frame.len() as u32, failed_at, "every frame before the failure is reported");
    assert!(out.report.error.as_deref().unwrap().contains(&format!("frame {failed_at}")));
    assert!(out.report.is_finite(), "nothing non-finite is reported");
}

#[test]
fn the_map_converts_features_and_keeps_every_map_point_finite() {
    let (_, out) = run_scene(&example("corridor"));
    let converted = out.map.iter().chain(&out.retired).filter(|p| p.kind == Parametrization::Xyz).count();
    assert!(converted > 20, "{converted} features reached XYZ");
    for p in out.map.iter().chain(&out.retired) {
        if let (Some(x), Some(c)) = (p.position, p.covariance) {
            assert!(x.iter().all(|v| v.is_finite()));
            let c = DMatrix::from_fn(3, 3, |i, j| c[i][j]);
            assert!((0..3).all(|i| c[(i, i)] >= 0.0));
        }
    }
}

/// The inverse-depth paper's point (Civera, Davison & Montiel 2008): the same prior taken straight
/// into XYZ (`initialization: xyz`) is a Gaussian the projection is far from linear over; on the
/// corridor, whose points reach far down it, the map and the path go wrong and the filter does
/// not know it (measured: map RMSE 13.9 m against 0.04 m, position NEES 453 against 2.5).
#[test]
fn xyz_initialisation_fails_where_inverse_depth_does_not() {
    let text = example("corridor");
    let (_, inverse) = run_scene(&text);
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["filter"]["initialization"] = "xyz".into();
    let (_, xyz) = run_scene(&json.to_string());
    let (a, b) = (&inverse.report.metrics, &xyz.report.metrics);
    let (map_a, map_b) = (a.map_rmse_sim3.unwrap(), b.map_rmse_sim3.unwrap());
    let (nees_a, nees_b) = (a.mean_nees.unwrap(), b.mean_nees.unwrap());
    assert!(map_a < 0.1 && map_b > 100.0 * map_a, "map RMSE: inverse depth {map_a} m, XYZ {map_b} m");
    assert!(nees_a < 5.0 && nees_b > 50.0 * nees_a, "mean NEES: inverse depth {nees_a}, XYZ {nees_b}");
}
