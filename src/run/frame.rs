//! One frame of a run as the report gives it: the estimate's pose and counts, and against the
//! truth its errors, NEES and scale (`per_frame` of the report; the health and the summaries are
//! computed from these lines).

use super::Truth;
use crate::ekf::FrameEstimate;
use crate::metrics;
#[allow(unused_imports)]
use crate::prelude::*;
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

/// The band of scales the filter allows, `scale · (1 ± k · scale_std)`: the true distance from
/// the start lies within `k` of the filter's σ of its estimated one, `|d̂ − d| ≤ k σ_d`, exactly
/// when 1 is inside (`scale = d̂ / d` and `scale_std = σ_d / d̂`, the σ being the estimate's,
/// relative to the estimate). A scale collapsed to 0.1 with σ 100 % is outside (the truth is
/// ten estimated distances away); one grown to 10 with σ 100 % is inside.
pub fn scale_band(scale: f64, scale_std: f64, k: f64) -> (f64, f64) {
    (scale * (1.0 - k * scale_std), scale * (1.0 + k * scale_std))
}

impl FrameReport {
    /// Whether the true distance from the start lies within `k` of the filter's own σ of its
    /// estimated one ([`scale_band`] holds 1; `None` without truth or σ).
    pub fn scale_within(&self, k: f64) -> Option<bool> {
        let (low, high) = scale_band(self.scale?, self.scale_std?, k);
        Some(low <= 1.0 && 1.0 <= high)
    }

    /// NIS / dof, when there were measurements.
    pub fn nis_per_dof(&self) -> Option<f64> {
        self.nis.filter(|_| self.nis_dof > 0).map(|n| n / self.nis_dof as f64)
    }
}

impl FrameReport {
    /// A line of frame `frame` at the origin with nothing measured and no truth, to set what is
    /// known (`FrameReport { measured: 9, ..FrameReport::blank(7) }`): the per-frame CSV's reader
    /// and tests.
    pub fn blank(frame: u32) -> FrameReport {
        FrameReport {
            frame,
            position: [0.0; 3],
            rotation: [1.0, 0.0, 0.0, 0.0],
            features_in_state: 0,
            measured: 0,
            rejected: 0,
            rejected_by_gate: 0,
            rejected_by_ransac: 0,
            recoveries: 0,
            reprojection_rms: None,
            nis: None,
            nis_dof: 0,
            position_error: None,
            nees: None,
            nees_orientation: None,
            nees_pose: None,
            scale_std: None,
            scale: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_scale(scale: f64, scale_std: f64) -> FrameReport {
        FrameReport { scale_std: Some(scale_std), scale: Some(scale), ..FrameReport::blank(1) }
    }

    #[test]
    fn the_truth_is_within_the_estimates_sigma_of_its_own_distance() {
        // The estimate went 1 m where the truth went 10 m, σ 100 % of 1 m: 9 m off is 9 σ.
        assert_eq!(with_scale(0.1, 1.0).scale_within(2.0), Some(false));
        // The estimate went 10 m for the truth's 1 m, σ 100 % of 10 m: 9 m off is 0.9 σ.
        assert_eq!(with_scale(10.0, 1.0).scale_within(2.0), Some(true));
        // 1.2 m for 1 m with σ 0.1 m (10 % of 1.2 m ≈ 0.12 m): 0.2 m is 1.7 σ, inside; at 5 % outside.
        assert_eq!(with_scale(1.2, 0.1).scale_within(2.0), Some(true));
        assert_eq!(with_scale(1.2, 0.05).scale_within(2.0), Some(false));
        let mut none = with_scale(1.0, 0.1);
        none.scale = None;
        assert_eq!(none.scale_within(2.0), None);
    }
}
