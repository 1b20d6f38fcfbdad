//! A whole run: the filter over every frame of a track file, compared with the truth when there
//! is one, summarised as the report that `monoslam run --report` writes and the page shows.
//!
//! Pure: the caller passes a clock (milliseconds) for the timing section and receives progress.

use crate::ekf::{Config, FrameEstimate, MapPoint, Parametrization, Slam, SlamError};
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::geometry::Pose;
use crate::metrics::{self, Sim3};
use crate::tracks::Tracks;
use nalgebra::Vector3;
use serde::Serialize;
use std::collections::BTreeMap;

/// Frames at the start of a run that the "settled" metrics leave out (the filter's transient).
pub const SETTLE_FRAMES: u32 = 30;

/// Ground-truth camera poses by frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Truth {
    /// world_from_camera of each frame that has one.
    pub poses: BTreeMap<u32, Pose>,
}

impl Truth {
    /// From a TUM trajectory: frame = round(timestamp · fps). Fails if a timestamp is not within
    /// 1 % of a frame time, or two poses fall on one frame.
    pub fn from_tum(poses: &[StampedPose], fps: f64) -> Result<Truth, String> {
        let mut map = BTreeMap::new();
        for (i, p) in poses.iter().enumerate() {
            let f = p.timestamp * fps;
            let frame = f.round();
            if !(frame >= 0.0 && frame <= u32::MAX as f64) || (f - frame).abs() > 0.01 {
                return Err(format!("pose {} (timestamp {}) is not at a frame time of {fps} fps", i + 1, p.timestamp));
            }
            if map.insert(frame as u32, p.pose).is_some() {
                return Err(format!("two poses fall on frame {frame} (timestamp {})", p.timestamp));
            }
        }
        Ok(Truth { poses: map })
    }

    /// From per-frame poses starting at frame 0 (the simulator's truth).
    pub fn from_frames(poses: &[Pose]) -> Truth {
        Truth { poses: poses.iter().enumerate().map(|(i, p)| (i as u32, *p)).collect() }
    }
}

/// What a run needs besides the tracks and the config.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions<'a> {
    /// Ground-truth trajectory, for errors and NEES.
    pub truth: Option<&'a Truth>,
    /// Ground-truth points, for the map error.
    pub truth_points: Option<&'a [IdPoint]>,
    /// Take the initial pose and velocities from the first two truth poses.
    pub init_from_truth: bool,
}

/// A run that could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The track file has no observations.
    #[error("the tracks have no observations")]
    NoObservations,
    /// `init_from_truth` without the truth of the first two frames.
    #[error("--init-from-truth needs truth poses for frames {0} and {1}")]
    NoTruthToInitFrom(u32, u32),
}

/// One line of the report's `per_frame`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameReport {
    /// Frame number.
    pub frame: u32,
    /// Estimated camera position.
    pub position: [f64; 3],
    /// Estimated orientation `[w, x, y, z]`, world_from_camera.
    pub rotation: [f64; 4],
    /// Features in the state after the frame.
    pub features_in_state: usize,
    /// Observations used in the update.
    pub measured: usize,
    /// Observations of state features not used: gate + RANSAC + unpredictable.
    pub rejected: usize,
    /// Rejected by the χ² gate.
    pub rejected_by_gate: usize,
    /// Rejected by 1-point RANSAC.
    pub rejected_by_ransac: usize,
    /// RMS over u and v of the measured features after the update, pixels.
    pub reprojection_rms: Option<f64>,
    /// NIS of the update.
    pub nis: Option<f64>,
    /// Its degrees of freedom (2 × measured).
    pub nis_dof: usize,
    /// ‖r̂ − r‖ against the truth (no alignment).
    pub position_error: Option<f64>,
    /// NEES of the position, `eᵀ P_rr⁻¹ e` (3 dof).
    pub nees: Option<f64>,
}

/// Summary numbers of a run; those that need the truth are `null` without it.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Frames processed.
    pub frames: usize,
    /// Length of the true trajectory over the frames with truth.
    pub trajectory_length: Option<f64>,
    /// RMS position error without alignment.
    pub ate_rmse: Option<f64>,
    /// RMS position error after the Umeyama Sim(3) alignment of the estimate onto the truth.
    pub ate_rmse_sim3: Option<f64>,
    /// The scale of that alignment.
    pub sim3_scale: Option<f64>,
    /// RMS error of the converged (XYZ) map points, after the same alignment.
    pub map_rmse_sim3: Option<f64>,
    /// How many points that is.
    pub map_points: usize,
    /// RMS over all measured coordinates of all frames, pixels.
    pub reprojection_rms: Option<f64>,
    /// Mean over frames of NIS / dof (1 for a consistent filter).
    pub mean_nis: Option<f64>,
    /// Mean over frames of the position NEES (3 for a consistent filter).
    pub mean_nees: Option<f64>,
    /// Frames left out of the `_settled` values.
    pub settle_frames: u32,
    /// `reprojection_rms` from frame `first + settle_frames` on.
    pub reprojection_rms_settled: Option<f64>,
    /// `mean_nis` from frame `first + settle_frames` on.
    pub mean_nis_settled: Option<f64>,
    /// `mean_nees` from frame `first + settle_frames` on.
    pub mean_nees_settled: Option<f64>,
    /// Observations rejected over the run.
    pub rejected: usize,
    /// Of which by the χ² gate.
    pub rejected_by_gate: usize,
    /// Of which by 1-point RANSAC.
    pub rejected_by_ransac: usize,
}

/// Wall-clock time of the run, as measured by the caller's clock.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    /// The whole run, ms.
    pub total_ms: f64,
    /// Median time of one `step`, ms.
    pub step_ms_median: f64,
    /// Slowest `step`, ms.
    pub step_ms_max: f64,
}

/// The report of a run (`monoslam run --report`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Summary numbers.
    pub metrics: Metrics,
    /// One entry per processed frame.
    pub per_frame: Vec<FrameReport>,
    /// Time.
    pub timing: Timing,
    /// The numerical failure that ended the run early, if any.
    pub error: Option<String>,
}

impl Report {
    /// Whether every number in the report is finite (serde_json would write NaN as `null`, so
    /// this is checked on the values themselves).
    pub fn is_finite(&self) -> bool {
        let ok = |v: &Option<f64>| v.is_none_or(f64::is_finite);
        let m = &self.metrics;
        let metrics_ok = [
            m.trajectory_length,
            m.ate_rmse,
            m.ate_rmse_sim3,
            m.sim3_scale,
            m.map_rmse_sim3,
            m.reprojection_rms,
            m.mean_nis,
            m.mean_nees,
            m.reprojection_rms_settled,
            m.mean_nis_settled,
            m.mean_nees_settled,
        ]
        .iter()
        .all(ok);
        let frames_ok = self.per_frame.iter().all(|f| {
            f.position.iter().chain(&f.rotation).all(|v| v.is_finite())
                && [f.reprojection_rms, f.nis, f.position_error, f.nees].iter().all(ok)
        });
        let t = &self.timing;
        metrics_ok && frames_ok && [t.total_ms, t.step_ms_median, t.step_ms_max].iter().all(|v| v.is_finite())
    }
}

/// Everything a run produces.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The report.
    pub report: Report,
    /// The estimated trajectory, one pose per processed frame.
    pub trajectory: Vec<StampedPose>,
    /// The map in the final state.
    pub map: Vec<MapPoint>,
    /// Features deleted along the way, at their last estimate.
    pub retired: Vec<MapPoint>,
    /// The Sim(3) alignment of the estimate onto the truth, if there was truth.
    pub alignment: Option<Sim3>,
    /// The failure that ended the run early; the outputs cover the frames before it.
    pub failure: Option<SlamError>,
}

/// Every feature the run estimated, once: the map of the final state, then the features deleted
/// along the way that are not in it (a track's feature may be deleted and initialised again; its
/// latest estimate is kept).
pub fn every_feature<'a>(map: &'a [MapPoint], retired: &'a [MapPoint]) -> Vec<&'a MapPoint> {
    let mut seen: std::collections::HashSet<u32> = map.iter().map(|p| p.id).collect();
    let mut all: Vec<&MapPoint> = map.iter().collect();
    for p in retired.iter().rev() {
        if seen.insert(p.id) {
            all.push(p);
        }
    }
    all
}

impl RunOutput {
    /// [`every_feature`] of this run.
    pub fn every_feature(&self) -> Vec<&MapPoint> {
        every_feature(&self.map, &self.retired)
    }
}

/// Initial pose and velocities from the truth of the first two frames: `v = Δr·fps/Δframe`,
/// `ω = log(q₀* ⊗ q₁)·fps/Δframe` (camera frame, as the motion model's `q' = q ⊗ q(ωΔt)`).
pub fn init_from_truth(config: &mut Config, truth: &Truth, first_frame: u32) -> Result<(), RunError> {
    let mut it = truth.poses.range(first_frame..);
    let (f0, p0) = it
        .next()
        .filter(|(f, _)| **f == first_frame)
        .ok_or(RunError::NoTruthToInitFrom(first_frame, first_frame + 1))?;
    let (f1, p1) = it.next().ok_or(RunError::NoTruthToInitFrom(first_frame, first_frame + 1))?;
    let dt = f64::from(f1 - f0) / config.filter.fps;
    let c = &mut config.filter;
    c.initial_position = p0.position;
    c.initial_rotation = p0.world_from_camera;
    c.initial_velocity = (p1.position - p0.position) / dt;
    c.initial_angular_velocity = (p0.world_from_camera.conjugate() * p1.world_from_camera).to_rotation_vector() / dt;
    Ok(())
}

/// Runs the filter over every frame of `tracks` that has observations, in order.
///
/// `clock` returns milliseconds (any origin); `progress(done, total)` is called after each frame.
/// A numerical failure ends the run early: the output then covers the frames before it and
/// carries the error.
pub fn run(
    tracks: &Tracks,
    config: &Config,
    options: RunOptions,
    clock: &mut dyn FnMut() -> f64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunOutput, RunError> {
    let (first, _) = tracks.frame_range().ok_or(RunError::NoObservations)?;
    let mut config = config.clone();
    if options.init_from_truth {
        let truth = options.truth.ok_or(RunError::NoTruthToInitFrom(first, first + 1))?;
        init_from_truth(&mut config, truth, first)?;
    }
    let fps = config.filter.fps;
    let mut slam = Slam::new(config.camera, config.filter.clone());
    // Only frames with observations are stepped: the prediction spans the frames between them,
    // and sparse frame ids cost nothing.
    let total = tracks.frames().count();
    let t_start = clock();
    let mut step_ms = Vec::with_capacity(total);
    // Each frame is kept as its report line (about a quarter of the estimate's size): the map
    // and the measurements of every frame are for live viewers, only the final map is kept.
    let mut per_frame: Vec<FrameReport> = Vec::with_capacity(total);
    let mut failure = None;
    for (done, f) in tracks.frames().enumerate() {
        let t0 = clock();
        let result = slam.step(f.frame, f.observations);
        step_ms.push(clock() - t0);
        match result {
            Ok(e) => per_frame.push(frame_report(&e, options.truth)),
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
        progress(done + 1, total);
    }
    let total_ms = clock() - t_start;
    let map = slam.map();
    let retired = slam.retired().to_vec();
    let (metrics, alignment) = evaluate(&per_frame, &map, &retired, options.truth, options.truth_points);
    step_ms.sort_by(f64::total_cmp);
    let timing = Timing {
        total_ms,
        step_ms_median: step_ms.get(step_ms.len() / 2).copied().unwrap_or(0.0),
        step_ms_max: step_ms.last().copied().unwrap_or(0.0),
    };
    let trajectory = per_frame
        .iter()
        .map(|f| StampedPose {
            timestamp: f64::from(f.frame) / fps,
            pose: Pose::new(Vector3::from(f.position), crate::geometry::Quat::from_array(f.rotation)),
        })
        .collect();
    Ok(RunOutput {
        report: Report { metrics, per_frame, timing, error: failure.as_ref().map(|e| e.to_string()) },
        trajectory,
        map,
        retired,
        alignment,
        failure,
    })
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// The report line of a frame's estimate; the error and NEES against the truth when it has one.
fn frame_report(e: &FrameEstimate, truth: Option<&Truth>) -> FrameReport {
    let (position_error, nees) = match truth.and_then(|t| t.poses.get(&e.frame)) {
        None => (None, None),
        Some(t) => {
            let err = Vector3::from(e.position) - t.position;
            (Some(err.norm()), metrics::nees(&err, &e.position_covariance()))
        }
    };
    FrameReport {
        frame: e.frame,
        position: e.position,
        rotation: e.rotation,
        features_in_state: e.features_in_state,
        measured: e.measured,
        rejected: e.rejected,
        rejected_by_gate: e.rejected_by_gate,
        rejected_by_ransac: e.rejected_by_ransac,
        reprojection_rms: e.reprojection_rms,
        nis: e.nis,
        nis_dof: e.nis_dof,
        position_error,
        nees,
    }
}

/// The metrics of a run from its report lines, its map and the truth.
fn evaluate(
    per_frame: &[FrameReport],
    map: &[MapPoint],
    retired: &[MapPoint],
    truth: Option<&Truth>,
    truth_points: Option<&[IdPoint]>,
) -> (Metrics, Option<Sim3>) {
    let (mut est_pos, mut true_pos) = (Vec::new(), Vec::new());
    for f in per_frame {
        if let Some(t) = truth.and_then(|t| t.poses.get(&f.frame)) {
            est_pos.push(Vector3::from(f.position));
            true_pos.push(t.position);
        }
    }
    let settle_from = per_frame.first().map_or(0, |e| e.frame + SETTLE_FRAMES);
    let reprojection = |from: u32| {
        let (sum, count) = per_frame
            .iter()
            .filter(|e| e.frame >= from)
            .filter_map(|e| e.reprojection_rms.map(|r| (r * r * e.nis_dof as f64, e.nis_dof)))
            .fold((0.0, 0usize), |(s, c), (a, b)| (s + a, c + b));
        (count > 0).then(|| (sum / count as f64).sqrt())
    };
    let nis = |from: u32| {
        mean(
            per_frame
                .iter()
                .filter(|e| e.frame >= from && e.nis_dof > 0)
                .filter_map(|e| e.nis.map(|v| v / e.nis_dof as f64)),
        )
    };
    let nees = |from: u32| mean(per_frame.iter().filter(|f| f.frame >= from).filter_map(|f| f.nees));

    let ate_sim3 = metrics::ate_sim3(&est_pos, &true_pos);
    let alignment = ate_sim3.map(|(_, s)| s);
    let (map_rmse_sim3, map_points) = match (alignment, truth_points) {
        (Some(sim), Some(points)) if !sim.collinear => {
            let by_id: BTreeMap<u32, Vector3<f64>> = points.iter().map(|p| (p.id, p.position)).collect();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for p in every_feature(map, retired) {
                if p.kind != Parametrization::Xyz {
                    continue;
                }
                if let (Some(pos), Some(t)) = (p.position, by_id.get(&p.id)) {
                    a.push(sim.apply(&Vector3::from(pos)));
                    b.push(*t);
                }
            }
            (metrics::rmse(&a, &b), a.len())
        }
        _ => (None, 0),
    };
    let metrics = Metrics {
        frames: per_frame.len(),
        trajectory_length: (!true_pos.is_empty()).then(|| metrics::path_length(&true_pos)),
        ate_rmse: metrics::rmse(&est_pos, &true_pos),
        ate_rmse_sim3: ate_sim3.map(|(a, _)| a),
        sim3_scale: alignment.map(|s| s.scale),
        map_rmse_sim3,
        map_points,
        reprojection_rms: reprojection(0),
        mean_nis: nis(0),
        mean_nees: nees(0),
        settle_frames: SETTLE_FRAMES,
        reprojection_rms_settled: reprojection(settle_from),
        mean_nis_settled: nis(settle_from),
        mean_nees_settled: nees(settle_from),
        rejected: per_frame.iter().map(|e| e.rejected).sum(),
        rejected_by_gate: per_frame.iter().map(|e| e.rejected_by_gate).sum(),
        rejected_by_ransac: per_frame.iter().map(|e| e.rejected_by_ransac).sum(),
    };
    (metrics, alignment)
}
