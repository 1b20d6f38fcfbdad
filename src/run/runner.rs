//! [`Runner`]: the filter stepped frame by frame, with the truth beside it.

use super::frame::{FrameReport, Start, frame_report};
use super::report::{MapPoint, RunOutput, Timing, Totals, evaluate};
use super::stats::{Chi2Bands, chi2_band};
use super::{RunError, RunOptions, Truth, init_from_truth, trajectory_of};
use crate::ekf::trace::StepTrace;
use crate::ekf::{Config, FrameEstimate, Slam, SlamError};
use crate::formats::points::IdPoint;
use crate::metrics::Moments;
#[allow(unused_imports)]
use crate::prelude::*;
use crate::tracks::Observation;
use alloc::borrow::Cow;
use nalgebra::Vector3;
use serde::Serialize;

/// The filter over a run, frame by frame: each [`Runner::step`] gives the frame's estimate, its
/// report line and its live row, and keeps the running totals; [`Runner::finish`] gives the
/// report and the outputs of the frames stepped.
#[derive(Clone, Debug)]
pub struct Runner<'a> {
    slam: Slam,
    fps: f64,
    truth: Option<Cow<'a, Truth>>,
    truth_points: Option<Cow<'a, [IdPoint]>>,
    per_frame: Vec<FrameReport>,
    totals: Totals,
    /// NEES inside its 95 % band, NIS/dof inside its band: counts of frames.
    inside: (usize, usize),
    unpredictable: usize,
    deleted: usize,
    bands: Chi2Bands,
    nees_band: (f64, f64),
    failure: Option<SlamError>,
    /// The (estimate, truth) positions of the frames with the truth, as running moments: the
    /// Sim(3) ATE of the summary in O(1) a frame.
    aligned: Moments,
    /// The last truth position paired and the length of the truth's path through the pairs.
    truth_path: (Option<Vector3<f64>>, f64),
    /// Where the run started, when the truth has its first frame.
    start: Option<Start>,
}

/// One frame stepped.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    /// The filter's estimate: pose, covariance, every observation's fate, the map.
    pub estimate: FrameEstimate,
    /// The values the plots draw.
    pub row: LiveRow,
    /// Features the step deleted, at their estimate before it.
    pub retired: Vec<MapPoint>,
}

/// A frame's values for plots (camelCase for JS): the report line's, with NIS/dof and the
/// 95 % bands of NIS/dof and of the NEES beside them.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LiveRow {
    /// Frame number.
    pub frame: u32,
    /// Estimated position, m.
    pub position: [f64; 3],
    /// Reprojection RMS after the update, px.
    pub reprojection_rms: Option<f64>,
    /// Degrees of freedom of the NIS (2 × measured).
    pub nis_dof: usize,
    /// NIS / dof.
    pub nis_per_dof: Option<f64>,
    /// `χ²₀.₀₂₅(dof)/dof`.
    pub nis_low: Option<f64>,
    /// `χ²₀.₉₇₅(dof)/dof`.
    pub nis_high: Option<f64>,
    /// ‖r̂ − r‖ against the truth, m.
    pub position_error: Option<f64>,
    /// Position NEES.
    pub nees: Option<f64>,
    /// `χ²₀.₀₂₅(3)`.
    pub nees_low: f64,
    /// `χ²₀.₉₇₅(3)`.
    pub nees_high: f64,
    /// Features in the state.
    pub features_in_state: usize,
    /// Of which in inverse depth.
    pub inverse_depth: usize,
    /// Observations used.
    pub measured: usize,
    /// Observations of state features not used.
    pub rejected: usize,
    /// Of which by the gate.
    pub rejected_by_gate: usize,
    /// Of which by 1-point RANSAC.
    pub rejected_by_ransac: usize,
    /// Of which not predictable.
    pub unpredictable: usize,
    /// Features deleted.
    pub deleted: usize,
    /// The estimate's scale against the truth ([`FrameReport::scale`]).
    pub scale: Option<f64>,
    /// The filter's own relative σ of it ([`FrameReport::scale_std`]).
    pub scale_std: Option<f64>,
    /// The scales the filter allows, [`super::scale_band`] at 2σ: 1 inside exactly when the
    /// report counts the frame as within 2σ.
    pub scale_low: Option<f64>,
    /// See `scale_low`.
    pub scale_high: Option<f64>,
    /// The filter's σ of its position, `√(tr P_rr)` (m): what the NEES weighs the error by.
    pub position_std: f64,
    /// The error of the estimated distance from the start against the true one, `|d̂ − d|` (m):
    /// the part of the position error a wrong scale accounts for (`None` without truth).
    pub scale_error: Option<f64>,
}

/// The run so far in numbers (camelCase for JS), as the report defines them.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LiveSummary {
    /// Frames stepped.
    pub frames: usize,
    /// Reprojection RMS pooled over every measured coordinate, px.
    pub reprojection_rms: Option<f64>,
    /// Mean NIS/dof.
    pub mean_nis_per_dof: Option<f64>,
    /// Share of frames with NIS/dof inside its 95 % band.
    pub nis_in_band: Option<f64>,
    /// Mean position NEES.
    pub mean_nees: Option<f64>,
    /// Share of frames with the NEES inside its 95 % band.
    pub nees_in_band: Option<f64>,
    /// RMS position error without alignment, m.
    pub ate_raw: Option<f64>,
    /// RMS position error after the best similarity (Umeyama, as the report's `ate_rmse_sim3`),
    /// m: the shape of the path, whatever its scale. Kept as running moments, so exact every
    /// frame at O(1) a frame.
    pub ate_sim3: Option<f64>,
    /// The similarity's scale (truth metres per estimate unit; the report's `sim3_scale`).
    pub sim3_scale: Option<f64>,
    /// Length of the truth's path over the frames so far, m (the report's `trajectory_length`).
    pub trajectory_length: Option<f64>,
    /// `ate_sim3 / trajectory_length`.
    pub ate_sim3_of_path: Option<f64>,
    /// Observations rejected.
    pub rejected: usize,
    /// Of which by the gate.
    pub rejected_by_gate: usize,
    /// Of which by 1-point RANSAC.
    pub rejected_by_ransac: usize,
    /// Of which not predictable.
    pub unpredictable: usize,
    /// Features in the state now.
    pub features_in_state: usize,
    /// Features deleted so far.
    pub deleted: usize,
    /// The failure that stopped the run, if any.
    pub error: Option<String>,
}

impl<'a> Runner<'a> {
    /// A run of `config` whose first frame is `first_frame` (for `init_from_truth`).
    pub fn new(config: &Config, options: RunOptions<'a>, first_frame: u32) -> Result<Runner<'a>, RunError> {
        Runner::with(
            config,
            options.truth.map(Cow::Borrowed),
            options.truth_points.map(Cow::Borrowed),
            options.init_from_truth,
            first_frame,
        )
    }

    /// As [`Runner::new`], with owned or borrowed truth.
    pub fn with(
        config: &Config,
        truth: Option<Cow<'a, Truth>>,
        truth_points: Option<Cow<'a, [IdPoint]>>,
        init: bool,
        first_frame: u32,
    ) -> Result<Runner<'a>, RunError> {
        let mut config = config.clone();
        if init {
            let t = truth.as_deref().ok_or(RunError::NoTruthToInitFrom(first_frame, first_frame + 1))?;
            init_from_truth(&mut config, t, first_frame)?;
        }
        Ok(Runner {
            fps: config.filter.fps,
            slam: Slam::new(config.camera, config.filter),
            truth,
            truth_points,
            per_frame: Vec::new(),
            totals: Totals::default(),
            inside: (0, 0),
            unpredictable: 0,
            deleted: 0,
            bands: Chi2Bands::default(),
            nees_band: chi2_band(3),
            failure: None,
            aligned: Moments::default(),
            truth_path: (None, 0.0),
            start: None,
        })
    }

    /// The filter.
    pub fn slam(&self) -> &Slam {
        &self.slam
    }

    /// The report lines so far.
    pub fn per_frame(&self) -> &[FrameReport] {
        &self.per_frame
    }

    /// The failure that stopped the run, if any.
    pub fn failure(&self) -> Option<&SlamError> {
        self.failure.as_ref()
    }

    /// Steps one frame (frames must increase). After a failure every step fails.
    pub fn step(&mut self, frame: u32, observations: &[Observation]) -> Result<Step, SlamError> {
        self.advance(frame, observations, false).map(|(step, _)| step)
    }

    /// [`Runner::step`], with the step's stages ([`Slam::step_traced`]): the same step, bit for
    /// bit, and the camera, the map and the decisions after each stage.
    pub fn step_traced(&mut self, frame: u32, observations: &[Observation]) -> Result<(Step, StepTrace), SlamError> {
        self.advance(frame, observations, true).map(|(step, trace)| (step, trace.expect("a traced step has a trace")))
    }

    fn advance(
        &mut self,
        frame: u32,
        observations: &[Observation],
        traced: bool,
    ) -> Result<(Step, Option<StepTrace>), SlamError> {
        let retired_before = self.slam.retired().len();
        let stepped = if traced {
            self.slam.step_traced(frame, observations).map(|(e, t)| (e, Some(t)))
        } else {
            self.slam.step(frame, observations).map(|e| (e, None))
        };
        let (estimate, trace) = match stepped {
            Ok(e) => e,
            Err(e) => {
                if self.failure.is_none() {
                    self.failure = Some(e.clone());
                }
                return Err(e);
            }
        };
        // The truth at the first frame stepped, where the filter stands at its initial position.
        if self.per_frame.is_empty()
            && let Some(t) = self.truth.as_deref().and_then(|t| t.poses.get(&frame))
        {
            self.start = Some(Start { estimate: self.slam.config().initial_position, truth: t.position });
        }
        let report = frame_report(&estimate, self.truth.as_deref(), self.start.as_ref());
        self.totals.push(&report);
        let nis_band = report.nis_per_dof().map(|_| self.bands.per_dof(report.nis_dof));
        let nis_per_dof = report.nis_per_dof();
        if let (Some(v), Some((low, high))) = (nis_per_dof, nis_band) {
            self.inside.1 += usize::from(v >= low && v <= high);
        }
        if let Some(v) = report.nees {
            self.inside.0 += usize::from(v >= self.nees_band.0 && v <= self.nees_band.1);
        }
        self.unpredictable += estimate.unpredictable;
        self.deleted += estimate.deleted;
        let band = report.scale.zip(report.scale_std).map(|(s, sd)| super::scale_band(s, sd, 2.0));
        let row = LiveRow {
            frame,
            position: report.position,
            reprojection_rms: report.reprojection_rms,
            nis_dof: report.nis_dof,
            nis_per_dof,
            nis_low: nis_band.map(|b| b.0),
            nis_high: nis_band.map(|b| b.1),
            position_error: report.position_error,
            nees: report.nees,
            nees_low: self.nees_band.0,
            nees_high: self.nees_band.1,
            features_in_state: estimate.features_in_state,
            inverse_depth: estimate.inverse_depth_features,
            measured: estimate.measured,
            rejected: estimate.rejected,
            rejected_by_gate: estimate.rejected_by_gate,
            rejected_by_ransac: estimate.rejected_by_ransac,
            unpredictable: estimate.unpredictable,
            deleted: estimate.deleted,
            scale: report.scale,
            scale_std: report.scale_std,
            scale_low: band.map(|b| b.0),
            scale_high: band.map(|b| b.1),
            position_std: (0..3).map(|i| estimate.pose_covariance[i][i]).sum::<f64>().max(0.0).sqrt(),
            scale_error: self.start.as_ref().zip(report.scale).and_then(|(s, scale)| {
                let travelled = (Vector3::from(report.position) - s.estimate).norm();
                (scale > 0.0).then(|| (travelled - travelled / scale).abs())
            }),
        };
        if let Some(t) = self.truth.as_deref().and_then(|t| t.poses.get(&frame)) {
            self.aligned.push(&Vector3::from(report.position), &t.position);
            if let Some(last) = self.truth_path.0 {
                self.truth_path.1 += (t.position - last).norm();
            }
            self.truth_path.0 = Some(t.position);
        }
        self.per_frame.push(report);
        let retired = self.slam.retired()[retired_before..].to_vec();
        Ok((Step { estimate, row, retired }, trace))
    }

    /// The run so far in numbers.
    pub fn summary(&self) -> LiveSummary {
        let t = &self.totals;
        let share = |inside: usize, of: usize| (of > 0).then(|| inside as f64 / of as f64);
        let (nis_count, nees_count) = t.nis_and_nees_frames();
        let sim3 = self.aligned.ate_sim3();
        let length = (!self.aligned.is_empty()).then_some(self.truth_path.1);
        LiveSummary {
            frames: t.frames,
            reprojection_rms: t.reprojection_rms(),
            mean_nis_per_dof: t.mean_nis_per_dof(),
            nis_in_band: share(self.inside.1, nis_count),
            mean_nees: t.mean_nees(),
            nees_in_band: share(self.inside.0, nees_count),
            ate_raw: t.ate_raw(),
            ate_sim3: sim3.map(|(a, _)| a),
            sim3_scale: sim3.map(|(_, s)| s.scale),
            trajectory_length: length,
            ate_sim3_of_path: sim3.zip(length).and_then(|((a, _), l)| (l > 0.0).then(|| a / l)),
            rejected: t.rejected,
            rejected_by_gate: t.rejected_by_gate,
            rejected_by_ransac: t.rejected_by_ransac,
            unpredictable: self.unpredictable,
            features_in_state: self.slam.state().features().len(),
            deleted: self.deleted,
            error: self.failure.as_ref().map(|e| e.to_string()),
        }
    }

    /// The health of the run so far, as the report's (O(frames): call it now and then, not every
    /// step).
    pub fn health(&self) -> super::Health {
        let settle_from = self.per_frame.first().map_or(0, |f| f.frame + super::SETTLE_FRAMES);
        let mut settled = Totals::default();
        self.per_frame.iter().filter(|f| f.frame >= settle_from).for_each(|f| settled.push(f));
        let error = self.failure.as_ref().map(|e| e.to_string());
        super::health::assess(&self.per_frame, settled.mean_nis_per_dof(), error.as_deref())
    }

    /// The estimated trajectory so far (timestamp = frame / fps).
    pub fn trajectory(&self) -> Vec<crate::formats::tum::StampedPose> {
        trajectory_of(&self.per_frame, self.fps)
    }

    /// The report and the outputs of the frames stepped; `timing` is the caller's.
    pub fn finish(self, timing: Timing) -> RunOutput {
        let map = self.slam.map();
        let retired = self.slam.retired().to_vec();
        let (metrics, alignment) =
            evaluate(&self.per_frame, &map, &retired, self.truth.as_deref(), self.truth_points.as_deref());
        let trajectory = trajectory_of(&self.per_frame, self.fps);
        RunOutput {
            report: {
                let error = self.failure.as_ref().map(|e| e.to_string());
                let health = super::health::assess(&self.per_frame, metrics.mean_nis_settled, error.as_deref());
                super::Report { metrics, per_frame: self.per_frame, timing, error, health }
            },
            trajectory,
            map,
            retired,
            alignment,
            failure: self.failure,
        }
    }
}
