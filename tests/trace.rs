//! A step in stages (`Slam::step_traced`, `Runner::step_traced`): the same estimate as a plain
//! step, bit for bit, and stages that say what the step did — the constant-velocity prediction,
//! the predictions and the gate the report gives, updates whose NIS sums to the report's, a map
//! stage whose deletions, conversions and new features are the report's counts, and new features
//! whose rays pass through their pixels.
#![cfg(not(target_arch = "wasm32"))]

use monoslam::ekf::trace::{Stage, StageDetail, StepTrace};
use monoslam::ekf::{Config, FrameEstimate, Slam};
use monoslam::geometry::{Pose, Quat};
use monoslam::scene::{Scene, simulate};
use nalgebra::Vector3;

/// The room (`data/builtin/room.json`) with `filter` fields and scene fields over it.
fn room(filter: serde_json::Value, scene: serde_json::Value) -> (Scene, Config) {
    let mut json: serde_json::Value = serde_json::from_str(monoslam::scene::builtin_scene("room").unwrap()).unwrap();
    for (k, v) in filter.as_object().unwrap() {
        json["filter"][k] = v.clone();
    }
    for (k, v) in scene.as_object().unwrap() {
        json[k] = v.clone();
    }
    let text = json.to_string();
    (Scene::from_json(&text).unwrap(), Config::from_json(&text).unwrap())
}

fn names(trace: &StepTrace) -> Vec<&'static str> {
    trace
        .stages
        .iter()
        .map(|s| match &s.detail {
            StageDetail::Prediction { .. } => "prediction",
            StageDetail::Predicted { .. } => "predicted",
            StageDetail::Gate { .. } => "gate",
            StageDetail::Ransac { .. } => "ransac",
            StageDetail::Update { low_innovation: false, .. } => "update",
            StageDetail::Update { low_innovation: true, .. } => "low-innovation update",
            StageDetail::Rescue { .. } => "rescue",
            StageDetail::Map { .. } => "map",
        })
        .collect()
}

/// Steps the first `frames` frames plainly and traced, checks each traced step against the plain
/// one and returns the traces.
fn traced(scene: &Scene, config: &Config, frames: usize) -> Vec<(FrameEstimate, StepTrace)> {
    let sim = simulate(scene);
    let mut plain = Slam::new(config.camera, config.filter.clone());
    let mut tracing = Slam::new(config.camera, config.filter.clone());
    let mut out = Vec::new();
    for f in sim.tracks.frames().take(frames) {
        let e = plain.step(f.frame, f.observations).unwrap();
        let (t, trace) = tracing.step_traced(f.frame, f.observations).unwrap();
        assert_eq!(e, t, "frame {}: the traced step differs from the plain one", f.frame);
        assert_eq!(trace.frame, f.frame);
        out.push((e, trace));
    }
    assert_eq!(plain.state().p, tracing.state().p, "the covariances part");
    out
}

fn stage(trace: &StepTrace, pick: impl Fn(&StageDetail) -> bool) -> Option<&Stage> {
    trace.stages.iter().find(|s| pick(&s.detail))
}

/// What every traced step must say, whatever the configuration.
fn check_step(config: &Config, estimate: &FrameEstimate, trace: &StepTrace) {
    let frame = trace.frame;
    let n = names(trace);
    assert_eq!(&n[..3], ["prediction", "predicted", "gate"], "frame {frame}: {n:?}");
    assert_eq!(n.last(), Some(&"map"), "frame {frame}: {n:?}");
    // The prediction: r⁻ = r + v Δt, v and ω kept (the accelerations have zero mean).
    let (pred, detail) = (&trace.stages[0], &trace.stages[0].detail);
    let StageDetail::Prediction { dt, before, .. } = detail else { unreachable!() };
    for i in 0..3 {
        let r = before.position[i] + before.velocity[i] * dt;
        assert!((pred.camera.position[i] - r).abs() < 1e-12, "frame {frame}: r⁻ {:?}", pred.camera.position);
        assert_eq!(pred.camera.velocity[i], before.velocity[i]);
    }
    // The predictions are the report's, and the gate's verdicts follow the χ² values.
    let StageDetail::Predicted { measurements } = &trace.stages[1].detail else { unreachable!() };
    assert_eq!(measurements.len(), estimate.measurements.len());
    for (m, r) in measurements.iter().zip(&estimate.measurements) {
        assert_eq!(
            (m.feature, m.predicted, m.innovation_covariance, m.chi2),
            (r.feature, r.predicted, r.innovation_covariance, r.chi2)
        );
    }
    let StageDetail::Gate { threshold, passed, rejected } = &trace.stages[2].detail else { unreachable!() };
    for m in measurements.iter().filter(|m| m.chi2.is_some()) {
        let pass = threshold.is_none_or(|g| m.chi2.unwrap() <= g);
        assert_eq!(passed.contains(&m.feature), pass, "frame {frame}: feature {} χ² {:?}", m.feature, m.chi2);
        assert_eq!(rejected.contains(&m.feature), !pass);
    }
    assert_eq!(rejected.len(), estimate.rejected_by_gate);
    // The updates: their measurements are the report's, their NIS its NIS.
    let mut nis = 0.0;
    let mut features = Vec::new();
    for (k, s) in trace.stages.iter().enumerate() {
        let (used, n, reprojected) = match &s.detail {
            StageDetail::Update { features, nis, dof, reprojected, .. } => {
                assert_eq!(*dof, 2 * features.len());
                (features, *nis, reprojected)
            }
            StageDetail::Rescue { rescued, nis, reprojected, .. } => (rescued, *nis, reprojected),
            _ => continue,
        };
        // Reprojected from the state after the update: nearer their observations than predicted.
        let ids: Vec<u32> = reprojected.iter().map(|r| r.feature).collect();
        assert_eq!(&ids, used);
        let residual =
            |px: [f64; 2], m: &monoslam::ekf::MeasurementInfo| (px[0] - m.observed[0]).hypot(px[1] - m.observed[1]);
        let (mut before_sq, mut after_sq) = (0.0, 0.0);
        for r in reprojected {
            let m = estimate.measurements.iter().find(|m| m.feature == r.feature).unwrap();
            before_sq += residual(m.predicted.unwrap(), m).powi(2);
            after_sq += residual(r.pixel.unwrap(), m).powi(2);
        }
        assert!(
            after_sq <= before_sq,
            "frame {frame}: an update moved its features' pixels away ({before_sq} → {after_sq} px²)"
        );
        // With one update in the frame, those are the pixels of the report's reprojection RMS.
        if matches!(s.detail, StageDetail::Update { low_innovation: false, .. }) && !reprojected.is_empty() {
            let rms = (after_sq / (2 * reprojected.len()) as f64).sqrt();
            let report = estimate.reprojection_rms.unwrap();
            assert!((rms - report).abs() < 1e-9, "frame {frame}: reprojection RMS {rms}, the report's {report}");
        }
        nis += n;
        features.extend(used.iter().copied());
        // The first update of the frame shrinks P_rr (P − W Wᵀ). RANSAC's rescue may not: with
        // the observability-constrained filter its update first carries P onto the unobservable
        // directions at the mean the first one moved to.
        let before = &trace.stages[k - 1].camera;
        let first = !matches!(trace.stages[k - 1].detail, StageDetail::Update { .. });
        for i in (0..3).filter(|_| first) {
            let (a, b) = (s.camera.position_covariance[i][i], before.position_covariance[i][i]);
            assert!(a <= b * (1.0 + 1e-9) + 1e-15, "frame {frame}: an update grew σ_r{i}² from {b} to {a}");
        }
    }
    assert_eq!(features.len(), estimate.measured, "frame {frame}");
    if let Some(report) = estimate.nis {
        assert!(
            (nis - report).abs() <= 1e-9 * report.max(1.0),
            "frame {frame}: the stages' NIS {nis}, the report's {report}"
        );
    }
    // The map stage: the report's counts; conversions where the index is under the threshold.
    let last = trace.stages.last().unwrap();
    let StageDetail::Map { deleted, linearity, linearity_threshold, initialised } = &last.detail else {
        unreachable!()
    };
    assert_eq!(*linearity_threshold, config.filter.linearity_threshold);
    assert_eq!((deleted.len(), initialised.len()), (estimate.deleted, estimate.initialised), "frame {frame}");
    assert_eq!(linearity.iter().filter(|l| l.converted).count(), estimate.converted);
    assert!(linearity.iter().all(|l| l.converted == (l.index < *linearity_threshold)));
    // The estimate's inverse-depth features carry the linearity index the conversion tested.
    for l in linearity.iter().filter(|l| !l.converted) {
        let Some(state) = estimate.inverse_depth_states.iter().find(|d| d.id == l.feature) else {
            assert!(deleted.contains(&l.feature), "frame {frame}: feature {} neither kept nor deleted", l.feature);
            continue;
        };
        assert!(
            state.linearity_index == l.index || (state.linearity_index - l.index).abs() <= 1e-12 * l.index,
            "frame {frame}: feature {}: L {} in the estimate, {} tested",
            l.feature,
            state.linearity_index,
            l.index
        );
    }
    assert_eq!(estimate.inverse_depth_states.len(), estimate.inverse_depth_features);
    // After the last stage the filter is the report's.
    assert_eq!(last.camera.position, estimate.position);
    assert_eq!(last.map, estimate.map);
    // A new feature's ray, from the camera, through its pixel; ρ and σ_ρ are its prior's.
    let pose = Pose::new(Vector3::from(estimate.position), Quat::from_array(estimate.rotation));
    for f in initialised {
        assert_eq!(f.anchor, estimate.position, "frame {frame}: anchored at the camera");
        let at = Vector3::from(f.anchor) + Vector3::from(f.direction) / f.inverse_depth;
        // Unbounded: an outlier's pixel may lie just outside the image.
        let px = config.camera.project_unbounded(&pose.camera_from_world(&at)).unwrap();
        let seen = estimate.measurements.iter().find(|m| m.feature == f.feature).unwrap().observed;
        assert!(
            (px.x - seen[0]).hypot(px.y - seen[1]) < 1e-6,
            "frame {frame}: feature {}'s ray misses its pixel",
            f.feature
        );
        assert!(f.inverse_depth_std > 0.0);
        let (near, far) = f.depth_interval;
        assert!((near - 1.0 / (f.inverse_depth + 2.0 * f.inverse_depth_std)).abs() < 1e-12);
        assert!(far.is_none_or(|far| far > 1.0 / f.inverse_depth && far > near));
    }
}

#[test]
fn a_traced_step_is_the_plain_step_and_its_stages_say_what_it_did() {
    let (scene, config) = room(serde_json::json!({}), serde_json::json!({}));
    let steps = traced(&scene, &config, 90);
    for (e, t) in &steps {
        check_step(&config, e, t);
        assert_eq!(names(t), ["prediction", "predicted", "gate", "update", "map"], "frame {}", t.frame);
    }
    // The first frame: nothing predicted (Δt 0), every feature new; later, conversions happen.
    let StageDetail::Prediction { dt, .. } = &steps[0].1.stages[0].detail else { unreachable!() };
    assert_eq!(*dt, 0.0);
    assert!(steps[0].0.initialised > 10);
    assert!(steps.iter().any(|(e, _)| e.converted > 0), "no conversion in 90 frames");
}

#[test]
fn with_ransac_and_outliers_the_stages_show_the_hypotheses_the_low_innovation_update_and_the_rescue() {
    let (scene, config) = room(
        serde_json::json!({"gate_chi2": null, "ransac": {"joint_test": null}}),
        serde_json::json!({"outliers": {"fraction": 0.1, "seed": 9}}),
    );
    let steps = traced(&scene, &config, 60);
    let mut rejected = 0;
    for (e, t) in &steps[1..] {
        check_step(&config, e, t);
        let n = names(t);
        assert_eq!(&n[3..], ["ransac", "low-innovation update", "rescue", "map"], "frame {}", t.frame);
        let ransac = stage(t, |d| matches!(d, StageDetail::Ransac { .. })).unwrap();
        let StageDetail::Ransac { hypotheses, best, support, .. } = &ransac.detail else { unreachable!() };
        let best = &hypotheses[best.unwrap()];
        assert_eq!(best.support, support.len());
        assert!(hypotheses.iter().all(|h| h.support <= best.support));
        let rescue = stage(t, |d| matches!(d, StageDetail::Rescue { .. })).unwrap();
        let StageDetail::Rescue { rejected: r, .. } = &rescue.detail else { unreachable!() };
        assert_eq!(r.len(), e.rejected_by_ransac, "frame {}", t.frame);
        rejected += r.len();
    }
    assert!(rejected > 50, "RANSAC rejected {rejected} of the outliers in 60 frames");
}

/// The rows' position σ and scale error, against the truth computed here: `√(tr P_rr)` of the
/// estimate and `|d̂ − d|`, the estimated and the true distance from the start.
#[test]
fn the_rows_position_sigma_and_scale_error_are_what_they_say() {
    use monoslam::run::{RunOptions, Runner, Truth};
    let (scene, config) = room(serde_json::json!({}), serde_json::json!({}));
    let sim = simulate(&scene);
    let truth = Truth::from_frames(&sim.truth);
    let options = RunOptions { truth: Some(&truth), truth_points: None, init_from_truth: true };
    let first = sim.tracks.frame_range().unwrap().0;
    let mut runner = Runner::new(&config, options, first).unwrap();
    let (mut start, mut checked) = (None, 0);
    for f in sim.tracks.frames().take(120) {
        let step = runner.step(f.frame, f.observations).unwrap();
        let p = step.estimate.pose_covariance;
        assert!((step.row.position_std - (p[0][0] + p[1][1] + p[2][2]).sqrt()).abs() < 1e-15);
        let r = Vector3::from(step.estimate.position);
        let t = truth.poses.get(&f.frame).unwrap().position;
        let (r0, t0) = *start.get_or_insert((r, t));
        let expected = ((r - r0).norm() - (t - t0).norm()).abs();
        match step.row.scale_error {
            Some(e) => {
                assert!((e - expected).abs() < 1e-9, "frame {}: scale error {e}, expected {expected}", f.frame);
                checked += 1;
            }
            None => assert_eq!(f.frame, first, "no scale error at frame {}", f.frame),
        }
    }
    assert!(checked > 100);
}
