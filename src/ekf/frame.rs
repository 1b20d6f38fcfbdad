//! What a step gives, as data only: every observation of the frame and what became of it
//! ([`MeasurementInfo`], [`MeasurementStatus`]), the map in XYZ ([`MapPoint`]), the estimate after
//! the frame ([`FrameEstimate`]), and between the stages of [`super::Slam::step`] the predictions
//! and the map's changes. The stages that make them (`predict.rs`, `map.rs`, `report.rs`) import
//! this module and the filter; this module imports neither.

use super::measurement::Parametrization;
use super::update::Measurement;
use crate::geometry::{Pose, Quat};
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{SMatrix, Vector3};
use serde::Serialize;

/// What happened to one observation of the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MeasurementStatus {
    /// Used in the update.
    Accepted,
    /// Rejected by the Mahalanobis gate.
    RejectedByGate,
    /// Passed the gate but rejected by 1-point RANSAC (not supported, not rescued).
    RejectedByRansac,
    /// The feature cannot be predicted (behind the camera, beyond the lens model).
    Unpredictable,
    /// Not in the state before this frame: used to initialise a new feature.
    Initialised,
    /// Not in the state and not initialised (the state is full, enough are measured, or the lens
    /// model cannot undistort its pixel).
    Ignored,
}

/// One observation of the frame with its prediction (before the update).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MeasurementInfo {
    /// Track id.
    pub feature: u32,
    /// Observed pixel.
    pub observed: [f64; 2],
    /// Predicted pixel, for features in the state that could be predicted.
    pub predicted: Option<[f64; 2]>,
    /// Innovation covariance `Hᵢ P Hᵢᵀ + R` (pixels²), row-major.
    pub innovation_covariance: Option<[[f64; 2]; 2]>,
    /// `νᵀ S⁻¹ ν`.
    pub chi2: Option<f64>,
    /// What happened to it.
    pub status: MeasurementStatus,
}

/// A feature of the map, in XYZ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MapPoint {
    /// Track id.
    pub id: u32,
    /// Its parametrisation in the state.
    pub kind: Parametrization,
    /// World position, `None` for an inverse-depth feature with ρ ≤ 0 (at or beyond infinity).
    pub position: Option<[f64; 3]>,
    /// 3×3 covariance of the position (row-major), through the conversion Jacobian.
    pub covariance: Option<[[f64; 3]; 3]>,
    /// Inverse depth ρ (1/m) for inverse-depth features.
    pub inverse_depth: Option<f64>,
    /// Frame of its initialisation.
    pub first_frame: u32,
    /// Last frame it was measured in.
    pub last_measured: u32,
}

/// An inverse-depth feature of the state after the step: its parameters, the σ of its ρ and
/// its linearity index, as map management tests them for the conversion to XYZ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct InverseDepthState {
    /// Track id.
    pub id: u32,
    /// `(x, y, z, θ, φ, ρ)`: the anchor (m), azimuth and elevation of the ray (rad), ρ (1/m).
    pub y: [f64; 6],
    /// σ of ρ (1/m); with the observability-constrained filter, given the distance travelled
    /// (the scale's share of its variance removed), as the conversion tests it.
    pub inverse_depth_std: f64,
    /// `L = 4 σ_d |cos α| / d` against the camera now; converted to XYZ when under the threshold.
    pub linearity_index: f64,
}

/// The estimate after one frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FrameEstimate {
    /// Frame number.
    pub frame: u32,
    /// Camera position r^W.
    pub position: [f64; 3],
    /// Camera orientation q^WC `[w, x, y, z]` (world_from_camera).
    pub rotation: [f64; 4],
    /// Linear velocity v^W (per second).
    pub velocity: [f64; 3],
    /// Angular velocity ω^C (rad/s).
    pub angular_velocity: [f64; 3],
    /// Covariance of `(r, q)` (7×7, row-major).
    pub pose_covariance: [[f64; 7]; 7],
    /// The filter's own relative σ of its metric scale: the σ of the straight-line distance from
    /// the start, `d = |r − r⁰|`, over that distance, `√(uᵀ P_rr u) / d` with `u = (r − r⁰)/d`
    /// (r⁰ is known exactly: it fixes the world frame, so all of the distance's uncertainty is
    /// the scale's and the drift's). `None` at the start itself. See [`crate::run`] for the
    /// truth's side: the estimate's scale `d / d_true` should lie within 2σ of 1.
    pub scale_std: Option<f64>,
    /// Features in the state after the step.
    pub features_in_state: usize,
    /// Of which still in inverse depth.
    pub inverse_depth_features: usize,
    /// Observations used in the update.
    pub measured: usize,
    /// Observations of features in the state that were not used: the sum of the three below.
    pub rejected: usize,
    /// Rejected by the χ² gate.
    pub rejected_by_gate: usize,
    /// Rejected by 1-point RANSAC.
    pub rejected_by_ransac: usize,
    /// Not predictable (behind the camera, beyond the lens model).
    pub unpredictable: usize,
    /// Features initialised in this frame.
    pub initialised: usize,
    /// Features converted to XYZ in this frame.
    pub converted: usize,
    /// Features deleted in this frame.
    pub deleted: usize,
    /// Recovery rounds: times the step's process noise was inflated because most predicted
    /// observations fell outside the gate (see [`crate::ekf::FilterConfig::recovery`]).
    pub recoveries: u32,
    /// Normalised innovation squared `νᵀ S⁻¹ ν` of the update (`None` without measurements).
    pub nis: Option<f64>,
    /// Its degrees of freedom, `2 × measured`.
    pub nis_dof: usize,
    /// RMS over the u and v coordinates of the measured features of `z − h(x)` after the
    /// update, pixels (`None` without measurements).
    pub reprojection_rms: Option<f64>,
    /// Every observation of the frame and what became of it.
    pub measurements: Vec<MeasurementInfo>,
    /// The map after the step.
    pub map: Vec<MapPoint>,
    /// The inverse-depth features of the map, with their linearity.
    pub inverse_depth_states: Vec<InverseDepthState>,
}

impl FrameEstimate {
    /// The estimated pose.
    pub fn pose(&self) -> Pose {
        Pose::new(Vector3::from(self.position), Quat::from_array(self.rotation))
    }

    /// The 3×3 covariance of the position.
    pub fn position_covariance(&self) -> SMatrix<f64, 3, 3> {
        SMatrix::<f64, 3, 3>::from_fn(|i, j| self.pose_covariance[i][j])
    }

    /// The orientation error against `truth` (world_from_camera) as a rotation vector in the world
    /// frame, `log(q̂ ⊗ q*)`, and the 6×6 covariance of `(r, that error)` from `pose_covariance`
    /// through the error's Jacobian w.r.t. `q̂`, `2 ∂vec(q̂ ⊗ q*)/∂q̂` (exact as the error → 0).
    pub fn orientation_error(&self, truth: Quat) -> (Vector3<f64>, SMatrix<f64, 6, 6>) {
        let error = (Quat::from_array(self.rotation) * truth.conjugate()).to_rotation_vector();
        let d = crate::geometry::quaternion::d_product_d_left(truth.conjugate());
        let mut j = SMatrix::<f64, 6, 7>::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        j.fixed_view_mut::<3, 4>(3, 3).copy_from(&(d.fixed_view::<3, 4>(1, 0) * 2.0));
        let p = SMatrix::<f64, 7, 7>::from_fn(|i, k| self.pose_covariance[i][k]);
        (error, j * p * j.transpose())
    }
}

/// [`FrameEstimate::scale_std`] of position `r` with covariance `p_rr`, from the start `r0`.
pub fn scale_std(r: &Vector3<f64>, r0: &Vector3<f64>, p_rr: &SMatrix<f64, 3, 3>) -> Option<f64> {
    let d = r - r0;
    let norm = d.norm();
    if !(norm > 0.0) {
        return None;
    }
    let u = d / norm;
    Some(u.dot(&(p_rr * u)).max(0.0).sqrt() / norm)
}

/// What map management ([`super::map`]) did in the frame, for the report.
pub(super) struct MapChanges {
    /// Features initialised.
    pub initialised: usize,
    /// Features converted to XYZ.
    pub converted: usize,
    /// Features deleted.
    pub deleted: usize,
    /// Recovery rounds taken by the gate.
    pub recoveries: u32,
}

/// The observations of a frame after the prediction.
pub(super) struct Predictions {
    /// Every observation, in the order given, with its prediction (status `Ignored` for the new
    /// ones until map management decides).
    pub infos: Vec<MeasurementInfo>,
    /// The observations of features in the state that could be predicted.
    pub candidates: Vec<Measurement>,
    /// For each candidate, its index in `infos` (and in the observations).
    pub candidate_info: Vec<usize>,
    /// Indices (into the observations) of the ids not in the state.
    pub new_ids: Vec<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_sigma_is_the_distance_sigma_over_the_distance() {
        let p = SMatrix::<f64, 3, 3>::from_diagonal(&Vector3::new(0.04, 9.0, 9.0));
        let s = scale_std(&Vector3::new(3.0, 2.0, 0.0), &Vector3::new(1.0, 2.0, 0.0), &p).unwrap();
        // Along x, 2 m from the start with σ 0.2 m: 10 %; the other axes do not enter.
        assert!((s - 0.1).abs() < 1e-15, "{s}");
        assert_eq!(scale_std(&Vector3::x(), &Vector3::x(), &p), None);
    }

    #[test]
    fn the_orientation_error_and_its_covariance_are_those_of_the_rotation_vector() {
        // An estimate turned 0.01 rad about z from the truth, with σ 0.02 rad about z only: as a
        // quaternion, σ 0.01 on q_z (q ≈ (1, δθ/2)).
        let truth = Quat::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5));
        let estimate = Quat::from_rotation_vector(&Vector3::new(0.0, 0.0, 0.01)) * truth;
        let mut pose_covariance = [[0.0; 7]; 7];
        let d = crate::geometry::quaternion::d_product_d_left(truth);
        // The covariance of q̂ = q(δθ) ⊗ truth for δθ_z with σ 0.02: column 3 of ∂(l ⊗ truth)/∂l, × 0.01.
        let dq = d.column(3) * 0.01;
        for i in 0..4 {
            for j in 0..4 {
                pose_covariance[3 + i][3 + j] = dq[i] * dq[j];
            }
        }
        for (i, row) in pose_covariance.iter_mut().enumerate().take(3) {
            row[i] = 1.0;
        }
        let e = FrameEstimate { rotation: estimate.to_array(), pose_covariance, ..estimate_at_origin() };
        let (err, cov) = e.orientation_error(truth);
        assert!((err - Vector3::new(0.0, 0.0, 0.01)).norm() < 1e-12, "{err}");
        assert!((cov[(5, 5)] - 0.02f64.powi(2)).abs() < 1e-3 * 0.02f64.powi(2), "{}", cov[(5, 5)]);
        assert!(cov[(3, 3)].abs() < 1e-18 && cov[(0, 0)] == 1.0);
    }

    fn estimate_at_origin() -> FrameEstimate {
        FrameEstimate {
            frame: 0,
            position: [0.0; 3],
            rotation: [1.0, 0.0, 0.0, 0.0],
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            pose_covariance: [[0.0; 7]; 7],
            scale_std: None,
            features_in_state: 0,
            inverse_depth_features: 0,
            measured: 0,
            rejected: 0,
            rejected_by_gate: 0,
            rejected_by_ransac: 0,
            unpredictable: 0,
            initialised: 0,
            converted: 0,
            deleted: 0,
            recoveries: 0,
            nis: None,
            nis_dof: 0,
            reprojection_rms: None,
            measurements: Vec::new(),
            map: Vec::new(),
            inverse_depth_states: Vec::new(),
        }
    }
}
