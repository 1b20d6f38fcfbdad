//! One frame of a run as the report gives it: the estimate's pose and counts, and against the
//! truth its errors, NEES and scale (`per_frame` of the report; the health and the summaries are
//! computed from these lines).

use super::Truth;
use crate::ekf::FrameEstimate;
use crate::metrics;
use nalgebra::Vector3;
use serde::Serialize;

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
    /// Recovery rounds of the gate (the process noise inflated because most predictions missed).
    pub recoveries: u32,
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
    /// NEES of the orientation (3 dof), the error `log(q̂ ⊗ q*)` against its covariance
    /// ([`FrameEstimate::orientation_error`]).
    pub nees_orientation: Option<f64>,
    /// NEES of the pose, position and orientation together (6 dof).
    pub nees_pose: Option<f64>,
    /// The filter's own relative σ of its scale ([`FrameEstimate::scale_std`]).
    pub scale_std: Option<f64>,
    /// The estimate's scale against the truth: the distance from the start, estimated over true,
    /// `|r̂ − r̂⁰| / |r − r⁰|` (1 when the metric scale is right; `None` without truth, or at
    /// the start).
    pub scale: Option<f64>,
}

/// Where a run started: the filter's initial position and the truth's position at the first
/// frame (for the scale of [`FrameReport::scale`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Start {
    pub estimate: Vector3<f64>,
    pub truth: Vector3<f64>,
}

/// The report line of a frame's estimate; the errors, NEES and scale against the truth when it
/// has one.
pub(crate) fn frame_report(e: &FrameEstimate, truth: Option<&Truth>, start: Option<&Start>) -> FrameReport {
    let (mut position_error, mut nees, mut nees_orientation, mut nees_pose, mut scale) = (None, None, None, None, None);
    if let Some(t) = truth.and_then(|t| t.poses.get(&e.frame)) {
        let r = Vector3::from(e.position);
        let err = r - t.position;
        position_error = Some(err.norm());
        nees = metrics::nees(&err, &e.position_covariance());
        let (rot, cov) = e.orientation_error(t.world_from_camera);
        nees_orientation = metrics::nees(&rot, &cov.fixed_view::<3, 3>(3, 3).into_owned());
        let mut pose_err = nalgebra::SVector::<f64, 6>::zeros();
        pose_err.fixed_rows_mut::<3>(0).copy_from(&err);
        pose_err.fixed_rows_mut::<3>(3).copy_from(&rot);
        nees_pose = metrics::nees_n(&pose_err, &cov);
        if let Some(s) = start {
            let travelled = (t.position - s.truth).norm();
            scale = (travelled > 0.0).then(|| (r - s.estimate).norm() / travelled);
        }
    }
    FrameReport {
        frame: e.frame,
        position: e.position,
        rotation: e.rotation,
        features_in_state: e.features_in_state,
        measured: e.measured,
        rejected: e.rejected,
        rejected_by_gate: e.rejected_by_gate,
        rejected_by_ransac: e.rejected_by_ransac,
        recoveries: e.recoveries,
        reprojection_rms: e.reprojection_rms,
        nis: e.nis,
        nis_dof: e.nis_dof,
        position_error,
        nees,
        nees_orientation,
        nees_pose,
        scale_std: e.scale_std,
        scale,
    }
}

impl FrameReport {
    /// Whether the true scale lies within `k` of the filter's own σ of it, `|scale − 1| ≤ k σ`
    /// (`None` without truth or σ).
    pub fn scale_within(&self, k: f64) -> Option<bool> {
        Some((self.scale? - 1.0).abs() <= k * self.scale_std?)
    }

    /// NIS / dof, when there were measurements.
    pub fn nis_per_dof(&self) -> Option<f64> {
        self.nis.filter(|_| self.nis_dof > 0).map(|n| n / self.nis_dof as f64)
    }
}
