//! Streaming use (examples/streaming.rs, docs/streaming.md): the filter fed one frame at a time
//! gives, after each step, the pose the batch run (`run::run`, what `monoslam run` calls) reports
//! for that frame, to the bit; its covariance is symmetric, positive definite once the camera has
//! moved, and gives the report's σ of the scale and its NEES against the truth.
#![cfg(not(target_arch = "wasm32"))]

use monoslam::ekf::{Config, FrameEstimate, Slam};
use monoslam::run::{self, RunOptions, RunOutput, Truth};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::{Tracks, parse_tracks};
use nalgebra::{DMatrix, SMatrix, Vector3};

/// The example's loop: each frame's observations into the filter, the estimate read after it.
fn stream(tracks: &Tracks, config: &Config) -> Vec<FrameEstimate> {
    let mut slam = Slam::new(config.camera, config.filter.clone());
    let mut estimates = Vec::new();
    for f in tracks.frames() {
        let observations = f.observations.to_vec(); // as a tracker hands them over
        estimates.push(slam.step(f.frame, &observations).expect("the step"));
    }
    estimates
}

/// The batch run, as `monoslam run` does it.
fn batch(tracks: &Tracks, config: &Config, truth: Option<&Truth>, init_from_truth: bool) -> RunOutput {
    let options = RunOptions { truth, truth_points: None, init_from_truth };
    run::run(tracks, config, options, &mut || 0.0, &mut |_, _| {}).expect("the run")
}

/// Every frame's pose is the report's and the trajectory's, bit for bit.
fn assert_same_poses(streamed: &[FrameEstimate], out: &RunOutput) {
    let report = &out.report;
    assert!(report.error.is_none(), "{:?}", report.error);
    assert_eq!(streamed.len(), report.per_frame.len());
    assert_eq!(streamed.len(), out.trajectory.len());
    for ((e, f), t) in streamed.iter().zip(&report.per_frame).zip(&out.trajectory) {
        assert_eq!(e.frame, f.frame);
        assert_eq!(e.position, f.position, "frame {}: position", e.frame);
        assert_eq!(e.rotation, f.rotation, "frame {}: rotation", e.frame);
        assert_eq!(e.pose(), t.pose, "frame {}: the trajectory's pose", e.frame);
    }
}

/// The (r, q) covariance is symmetric; the position's is positive definite from the first frame
/// after the start (where r is known exactly: it fixes the world frame, so P_rr = 0), and so is the
/// pose's as (position, rotation vector).
fn assert_covariances_are_spd(streamed: &[FrameEstimate]) {
    let first = &streamed[0];
    assert!(first.position_covariance().iter().all(|&v| v == 0.0), "the start's P_rr: {}", first.position_covariance());
    for e in streamed {
        let p = SMatrix::<f64, 7, 7>::from_fn(|i, j| e.pose_covariance[i][j]);
        let asymmetry = (p - p.transpose()).amax();
        assert!(asymmetry <= 1e-12 * p.amax(), "frame {}: P(r, q) asymmetric by {asymmetry}", e.frame);
        if e.frame == first.frame {
            continue;
        }
        assert!(e.position_covariance().cholesky().is_some(), "frame {}: P_rr not positive definite", e.frame);
        let (_, pose) = e.orientation_error(e.pose().world_from_camera);
        let eigen = DMatrix::from_fn(6, 6, |i, j| 0.5 * (pose[(i, j)] + pose[(j, i)])).symmetric_eigenvalues();
        assert!(eigen.min() > 0.0, "frame {}: the pose's covariance has eigenvalues {eigen}", e.frame);
    }
}

/// The report's σ of the scale, from the streamed P_rr: `√(uᵀ P_rr u) / d` with `d = |r − r⁰|`.
fn assert_scale_sigma_is_the_reports(streamed: &[FrameEstimate], out: &RunOutput) {
    let r0 = Vector3::from(streamed[0].position);
    let mut compared = 0;
    for (e, f) in streamed.iter().zip(&out.report.per_frame) {
        let d = Vector3::from(e.position) - r0;
        if d.norm() == 0.0 {
            assert_eq!(f.scale_std, None);
            continue;
        }
        let u = d / d.norm();
        let sigma = u.dot(&(e.position_covariance() * u)).sqrt() / d.norm();
        let reported = f.scale_std.expect("the report's scale σ");
        assert!((sigma - reported).abs() <= 1e-12 * reported, "frame {}: σ {sigma} against {reported}", e.frame);
        compared += 1;
    }
    assert!(compared + 1 >= streamed.len(), "only {compared} frames compared");
    // The report's summary gives it at the last frame (with the truth: without, it is null).
    if let Some(sigma) = out.report.metrics.scale_std {
        assert_eq!(Some(sigma), streamed.last().unwrap().scale_std);
    }
}

#[test]
fn the_room_streamed_gives_the_batch_runs_poses_and_sigmas() {
    let text = monoslam::scene::builtin_scene("room").unwrap();
    let sim = simulate(&Scene::from_json(text).unwrap());
    let truth = Truth::from_frames(&sim.truth);
    for init_from_truth in [false, true] {
        let mut config = Config::from_json(text).unwrap();
        let out = batch(&sim.tracks, &config, Some(&truth), init_from_truth);
        if init_from_truth {
            // What the batch run does first: the initial pose and velocities from the truth.
            run::init_from_truth(&mut config, &truth, sim.tracks.frame_range().unwrap().0).unwrap();
        }
        let streamed = stream(&sim.tracks, &config);
        assert_eq!(streamed.len(), 300);
        assert_same_poses(&streamed, &out);
        assert_covariances_are_spd(&streamed);
        assert_scale_sigma_is_the_reports(&streamed, &out);
        // The position NEES against the truth, eᵀ P_rr⁻¹ e, from the streamed covariance.
        let mut compared = 0;
        for (e, f) in streamed.iter().zip(&out.report.per_frame).skip(1) {
            let error = Vector3::from(e.position) - truth.poses[&e.frame].position;
            let nees = error.dot(&e.position_covariance().cholesky().unwrap().solve(&error));
            let reported = f.nees.expect("the report's NEES");
            assert!((nees - reported).abs() <= 1e-12 * reported, "frame {}: NEES {nees} against {reported}", e.frame);
            compared += 1;
        }
        assert_eq!(compared, 299);
    }
}

#[test]
fn the_s3_robots_tracks_streamed_give_the_batch_runs_poses() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/s3");
    let tracks = parse_tracks(&std::fs::read_to_string(dir.join("tracks.txt")).unwrap()).unwrap();
    let config = Config::from_json(&std::fs::read_to_string(dir.join("camera.json")).unwrap()).unwrap();
    let out = batch(&tracks, &config, None, false);
    let streamed = stream(&tracks, &config);
    assert_eq!(streamed.len(), 720);
    assert_same_poses(&streamed, &out);
    assert_covariances_are_spd(&streamed);
    assert_scale_sigma_is_the_reports(&streamed, &out);
}
