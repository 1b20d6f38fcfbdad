//! A step in stages, for teaching: what [`Slam::step_traced`] records between the stages of
//! [`Slam::step`] — the camera and the map after each one, and what the stage decided. Tracing
//! only reads the filter: a traced step gives the same estimate, bit for bit, as a plain one.
//!
//! The stages of a frame, in order (those that did not run are left out):
//! 1. [`StageDetail::Prediction`]: the camera over `Δt` by the constant-velocity model, `P` grown by
//!    `F P Fᵀ + G Q Gᵀ` (and by the gate's recovery rounds, if any);
//! 2. [`StageDetail::Predicted`]: every observation with its prediction `h(x⁻)`, innovation
//!    `ν = z − h` and innovation covariance `S = H P Hᵀ + R`;
//! 3. [`StageDetail::Gate`]: each one's `νᵀ S⁻¹ ν` against the χ² gate;
//! 4. [`StageDetail::Ransac`]: 1-point RANSAC's hypotheses and the support of the best;
//! 5. [`StageDetail::Update`]: the EKF update with all that passed, or RANSAC's low-innovation
//!    inliers;
//! 6. [`StageDetail::Rescue`]: RANSAC's high-innovation inliers, predicted again and updated;
//! 7. [`StageDetail::Map`]: deletions, conversions to XYZ (the linearity index against its
//!    threshold) and new features (their ray and depth interval).
//!
//! [`Slam::step`]: super::Slam::step
//! [`Slam::step_traced`]: super::Slam::step_traced

use super::frame::{MapPoint, MeasurementInfo, MeasurementStatus};
use super::inverse_depth::direction;
use super::motion::R;
use super::slam::Slam;
#[allow(unused_imports)]
use crate::prelude::*;
use serde::Serialize;

/// One frame's step, stage by stage.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct StepTrace {
    /// The frame stepped.
    pub frame: u32,
    /// The stages, in the order they ran.
    pub stages: Vec<Stage>,
    /// Map management's deletions and linearity indices, until its stage is recorded.
    #[serde(skip)]
    pub(super) pending_map: (Vec<u32>, Vec<Linearity>),
}

/// The filter after one stage.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Stage {
    /// The camera after the stage.
    pub camera: CameraSnapshot,
    /// The map after the stage, in XYZ with its covariance.
    pub map: Vec<MapPoint>,
    /// What the stage did.
    pub detail: StageDetail,
}

/// The camera's mean and position covariance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct CameraSnapshot {
    /// Position r^W (m).
    pub position: [f64; 3],
    /// Orientation q^WC `[w, x, y, z]` (world_from_camera).
    pub rotation: [f64; 4],
    /// Linear velocity v^W (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity ω^C (rad/s).
    pub angular_velocity: [f64; 3],
    /// Covariance of r (m², row-major).
    pub position_covariance: [[f64; 3]; 3],
    /// σ of each coordinate of r (m): the square roots of that covariance's diagonal.
    pub position_std: [f64; 3],
}

/// One RANSAC hypothesis: the state updated with one measurement, and how many it predicts well.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Hypothesis {
    /// The feature whose measurement made it.
    pub feature: u32,
    /// The measurements it predicts within the threshold.
    pub support: usize,
}

/// An inverse-depth feature's linearity index at the map stage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Linearity {
    /// The feature.
    pub feature: u32,
    /// `L = 4 σ_d |cos α| / d` (the σ of ρ given the scale, with the observability-constrained filter).
    pub index: f64,
    /// Converted to XYZ in this frame (`index` below the threshold).
    pub converted: bool,
}

/// A feature initialised in this frame: its ray from the camera and its inverse depth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct NewFeature {
    /// The feature.
    pub feature: u32,
    /// Its anchor (x, y, z): the camera's position (m).
    pub anchor: [f64; 3],
    /// The unit direction of its ray, `m(θ, φ)`.
    pub direction: [f64; 3],
    /// ρ (1/m).
    pub inverse_depth: f64,
    /// σ of ρ (1/m).
    pub inverse_depth_std: f64,
    /// The depths along the ray at ρ + 2σ and ρ − 2σ (m): the nearest and the farthest its 95 %
    /// interval allows; the second `None` when ρ − 2σ ≤ 0 (the interval reaches infinity).
    pub depth_interval: (f64, Option<f64>),
}

/// A measured feature's pixel predicted from the state after an update, `h(x⁺)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Reprojection {
    /// The feature.
    pub feature: u32,
    /// Its pixel, `None` where it no longer projects (pushed behind the camera).
    pub pixel: Option<[f64; 2]>,
}

/// What a stage did.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "stage", rename_all = "snake_case")]
pub enum StageDetail {
    /// The camera moved by the constant-velocity model.
    #[serde(rename_all = "camelCase")]
    Prediction {
        /// Seconds predicted over (0 for the first frame).
        dt: f64,
        /// The camera before the prediction.
        before: CameraSnapshot,
        /// Rounds of the gate's recovery (the step's process noise inflated), included here.
        recoveries: u32,
    },
    /// Every observation with its prediction, innovation covariance and χ² (and what the gate
    /// made of it; the page shows that at the next stage).
    Predicted {
        /// As [`crate::ekf::FrameEstimate::measurements`] after the gate.
        measurements: Vec<MeasurementInfo>,
    },
    /// The χ² gate on each innovation.
    #[serde(rename_all = "camelCase")]
    Gate {
        /// The gate (χ², 2 dof), `None` without one.
        threshold: Option<f64>,
        /// Passed.
        passed: Vec<u32>,
        /// Rejected.
        rejected: Vec<u32>,
    },
    /// 1-point RANSAC's hypotheses.
    #[serde(rename_all = "camelCase")]
    Ransac {
        /// Each hypothesis drawn, in order.
        hypotheses: Vec<Hypothesis>,
        /// The index in `hypotheses` of the best (first with the largest support).
        best: Option<usize>,
        /// Its support: the low-innovation inliers.
        support: Vec<u32>,
        /// The pixel threshold of the support.
        threshold_px: f64,
    },
    /// An EKF update.
    #[serde(rename_all = "camelCase")]
    Update {
        /// The features whose measurements went in.
        features: Vec<u32>,
        /// Their NIS, `νᵀ S⁻¹ ν` over all of them.
        nis: f64,
        /// Their pixels predicted again from the updated state.
        reprojected: Vec<Reprojection>,
        /// Its degrees of freedom, 2 per measurement.
        dof: usize,
        /// RANSAC's low-innovation update (else the update with all that passed the gate).
        low_innovation: bool,
    },
    /// RANSAC's rescue of high-innovation inliers.
    #[serde(rename_all = "camelCase")]
    Rescue {
        /// Rescued and updated with.
        rescued: Vec<u32>,
        /// Rejected by RANSAC.
        rejected: Vec<u32>,
        /// The NIS of the rescued.
        nis: f64,
        /// Their pixels predicted again from the state after this update.
        reprojected: Vec<Reprojection>,
    },
    /// Map management.
    #[serde(rename_all = "camelCase")]
    Map {
        /// Deleted.
        deleted: Vec<u32>,
        /// Every inverse-depth feature's linearity index before the conversions.
        linearity: Vec<Linearity>,
        /// The conversion threshold.
        linearity_threshold: f64,
        /// New features.
        initialised: Vec<NewFeature>,
    },
}

impl Slam {
    /// The camera now.
    pub(super) fn camera_snapshot(&self) -> CameraSnapshot {
        let c = self.state.camera();
        let p = &self.state.p;
        let cov = [0, 1, 2].map(|i| [0, 1, 2].map(|j| p[(R + i, R + j)]));
        CameraSnapshot {
            position: c.position.into(),
            rotation: c.rotation.to_array(),
            velocity: c.velocity.into(),
            angular_velocity: c.angular_velocity.into(),
            position_covariance: cov,
            position_std: [0, 1, 2].map(|i| cov[i][i].max(0.0).sqrt()),
        }
    }

    /// Records a stage when tracing.
    pub(super) fn trace_stage(&mut self, detail: impl FnOnce(&Slam) -> StageDetail) {
        if self.trace.is_none() {
            return;
        }
        let stage = Stage { camera: self.camera_snapshot(), map: self.map(), detail: detail(self) };
        if let Some(trace) = self.trace.as_mut() {
            trace.stages.push(stage);
        }
    }

    /// Whether this step is traced.
    pub(super) fn tracing(&self) -> bool {
        self.trace.is_some()
    }

    /// The prediction's, the predictions' and the gate's stages (after the gate, whose recovery
    /// rounds belong to the prediction): `before` the camera before the prediction, `last` the
    /// frame stepped before.
    pub(super) fn trace_gate(
        &mut self,
        frame: u32,
        before: CameraSnapshot,
        last: Option<u32>,
        recoveries: u32,
        infos: &[MeasurementInfo],
    ) {
        let dt = last.map_or(0.0, |l| f64::from(frame - l) / self.config.fps);
        self.trace_stage(|_| StageDetail::Prediction { dt, before, recoveries });
        self.trace_stage(|_| StageDetail::Predicted { measurements: infos.to_vec() });
        let with = |status| infos.iter().filter(|i| i.status == status).map(|i| i.feature).collect();
        let (passed, rejected) = (with(MeasurementStatus::Accepted), with(MeasurementStatus::RejectedByGate));
        self.trace_stage(|s| StageDetail::Gate { threshold: s.config.gate_chi2, passed, rejected });
    }

    /// The map stage, after the new features are in: `infos` says which they are.
    pub(super) fn trace_map(&mut self, infos: &[MeasurementInfo]) {
        let Some(trace) = self.trace.as_mut() else { return };
        let (deleted, linearity) = core::mem::take(&mut trace.pending_map);
        let initialised = infos
            .iter()
            .filter(|i| i.status == MeasurementStatus::Initialised)
            .filter_map(|i| self.state.index_of(i.feature))
            .map(|k| {
                let (y, f) = (self.state.feature_mean(k), self.state.features()[k]);
                let rho = f.offset + 5;
                let std = self.state.p[(rho, rho)].max(0.0).sqrt();
                NewFeature {
                    feature: f.id,
                    anchor: [y[0], y[1], y[2]],
                    direction: direction(y[3], y[4]).into(),
                    inverse_depth: y[5],
                    inverse_depth_std: std,
                    depth_interval: (
                        1.0 / (y[5] + 2.0 * std),
                        (y[5] - 2.0 * std > 0.0).then(|| 1.0 / (y[5] - 2.0 * std)),
                    ),
                }
            })
            .collect();
        self.trace_stage(|s| StageDetail::Map {
            deleted,
            linearity,
            linearity_threshold: s.config.linearity_threshold,
            initialised,
        });
    }

    /// An update's stage: `accepted` its measurements, `nis` their NIS.
    pub(super) fn trace_update(&mut self, accepted: &[super::update::Measurement], nis: f64, low_innovation: bool) {
        self.trace_stage(|s| StageDetail::Update {
            features: accepted.iter().map(|m| m.feature_id).collect(),
            nis,
            reprojected: s.reprojected(accepted),
            dof: 2 * accepted.len(),
            low_innovation,
        });
    }

    /// The pixels of `measured`'s features predicted from the state now.
    pub(super) fn reprojected(&self, measured: &[super::update::Measurement]) -> Vec<Reprojection> {
        let c = self.state.camera();
        measured
            .iter()
            .map(|m| {
                let i = self.state.index_of(m.feature_id).expect("measured features are in the state");
                let kind = self.state.features()[i].kind;
                let h = super::measurement::camera_direction(kind, self.state.feature_mean(i), &c.position, c.rotation);
                Reprojection {
                    feature: m.feature_id,
                    pixel: self.camera.project_unbounded(&h).ok().map(|p| [p.x, p.y]),
                }
            })
            .collect()
    }
}
