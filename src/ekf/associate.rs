//! Data association: which of the predicted measurements (the candidates of [`super::predict`])
//! the update uses.
//!
//! 1. Each candidate is gated on its own innovation, `νᵢᵀ Sᵢᵢ⁻¹ νᵢ` against `gate_chi2` (χ², 2 dof;
//!    [`CHI2_95_2DOF`] by default);
//! 2. without RANSAC, all that pass go into one update; with it, 1-point RANSAC chooses the
//!    low-innovation inliers among them and then rescues the high-innovation ones.
//!
//! The updates themselves are [`Slam::apply_update`]'s ([`super::apply`]).

use super::config::RansacConfig;
use super::frame::{MeasurementInfo, MeasurementStatus};
use super::measurement;
use super::motion::{CAMERA_DIM, CameraState};
use super::slam::{Slam, SlamError};
use super::trace::{Hypothesis, StageDetail};
use super::update::{self, Measurement};
use crate::metrics::chi2::CHI2_95_2DOF;
#[allow(unused_imports)]
use crate::prelude::*;
use crate::rng::Rng;
use nalgebra::Matrix2;

/// What the gate gives: the indices (into the candidates) that pass, and every candidate's 2×2
/// innovation covariance.
pub(super) type Gated = (Vec<usize>, Vec<Matrix2<f64>>);

/// Recovery ([`crate::ekf::FilterConfig::recovery`]) is considered with at least this many
/// predicted observations.
pub const RECOVERY_MIN_CANDIDATES: usize = 6;
/// Each recovery round multiplies the step's process noise σ by this (its variance by the square).
pub const RECOVERY_SIGMA_FACTOR: f64 = 3.0;
/// At most this many rounds per step (σ × 9 in all).
pub const RECOVERY_ROUNDS: u32 = 2;

impl Slam {
    /// [`Slam::gate`], and while fewer than half of at least [`RECOVERY_MIN_CANDIDATES`] pass (and
    /// recovery is on, with a gate), the step's process noise inflated by
    /// [`RECOVERY_SIGMA_FACTOR`] and the gate again, at most [`RECOVERY_ROUNDS`] times. Returns
    /// the gate's output and the rounds taken.
    pub(super) fn gate_with_recovery(
        &mut self,
        frame: u32,
        candidates: &[Measurement],
        candidate_info: &[usize],
        infos: &mut [MeasurementInfo],
    ) -> Result<(Gated, u32), SlamError> {
        let (mut gated, mut blocks) = self.gate(frame, candidates, candidate_info, infos)?;
        let mut rounds = 0;
        while self.config.recovery
            && self.config.gate_chi2.is_some()
            && candidates.len() >= RECOVERY_MIN_CANDIDATES
            && 2 * gated.len() < candidates.len()
            && rounds < RECOVERY_ROUNDS
        {
            self.state.inflate_process_noise(RECOVERY_SIGMA_FACTOR * RECOVERY_SIGMA_FACTOR);
            rounds += 1;
            (gated, blocks) = self.gate(frame, candidates, candidate_info, infos)?;
        }
        Ok(((gated, blocks), rounds))
    }

    /// Gates each candidate on its own innovation: fills its `innovation_covariance`, `chi2` and
    /// status (`Accepted` or `RejectedByGate`) in `infos`, and returns the indices (into
    /// `candidates`) that pass with the 2×2 innovation covariance of every candidate. The
    /// workspace is left holding `P Hᵀ` for all candidates.
    pub(super) fn gate(
        &mut self,
        frame: u32,
        candidates: &[Measurement],
        candidate_info: &[usize],
        infos: &mut [MeasurementInfo],
    ) -> Result<Gated, SlamError> {
        let pixel_var = self.config.pixel_std * self.config.pixel_std;
        let blocks = update::innovation_covariances(&self.state, candidates, pixel_var, &mut self.workspace);
        let mut gated: Vec<usize> = Vec::with_capacity(candidates.len());
        for (i, (m, s)) in candidates.iter().zip(&blocks).enumerate() {
            let chi2 =
                update::mahalanobis(&m.innovation(), s).ok_or(SlamError::InnovationNotPositiveDefinite { frame })?;
            let info = &mut infos[candidate_info[i]];
            info.innovation_covariance = Some([[s[(0, 0)], s[(0, 1)]], [s[(1, 0)], s[(1, 1)]]]);
            info.chi2 = Some(chi2);
            if self.config.gate_chi2.is_some_and(|g| chi2 > g) {
                info.status = MeasurementStatus::RejectedByGate;
            } else {
                info.status = MeasurementStatus::Accepted;
                gated.push(i);
            }
        }
        Ok((gated, blocks))
    }

    /// Updates with the `gated` candidates (the output of [`Slam::gate`]): all of them, or, with
    /// `ransac` configured and at least two, those 1-point RANSAC keeps (the others are marked
    /// `RejectedByRansac` in `infos`). Returns the measurements used and the NIS.
    pub(super) fn select_and_update(
        &mut self,
        frame: u32,
        candidates: &[Measurement],
        candidate_info: &[usize],
        (gated, blocks): (&[usize], &[Matrix2<f64>]),
        infos: &mut [MeasurementInfo],
    ) -> Result<(Vec<Measurement>, f64), SlamError> {
        let ransac = self.config.ransac;
        Ok(match ransac {
            Some(ransac) if gated.len() >= 2 && !self.jointly_compatible(candidates, gated, &ransac) => {
                let (accepted, nis, rejected) = self.ransac_update(frame, candidates, gated, blocks, &ransac)?;
                for i in rejected {
                    infos[candidate_info[i]].status = MeasurementStatus::RejectedByRansac;
                }
                (accepted, nis)
            }
            _ => {
                let accepted: Vec<Measurement> = gated.iter().map(|&i| candidates[i]).collect();
                update::retain_pht(&mut self.workspace, self.state.dim(), gated);
                let nis = self.apply_update(frame, &accepted, true)?;
                self.trace_update(&accepted, nis, false);
                (accepted, nis)
            }
        })
    }

    /// Whether RANSAC's `joint_test` is set and the gated measurements pass it at that
    /// probability ([`update::joint_test`] from the gate's `P Hᵀ` in the workspace;
    /// [`update::JointTest::passes`]).
    fn jointly_compatible(&mut self, candidates: &[Measurement], gated: &[usize], ransac: &RansacConfig) -> bool {
        let Some(p) = ransac.joint_test else { return false };
        let pixel_var = self.config.pixel_std * self.config.pixel_std;
        update::joint_test(&mut self.workspace, self.state.dim(), candidates, gated, pixel_var)
            .is_some_and(|t| t.passes(p, gated.len()))
    }

    /// 1-point RANSAC (Civera, Grasa, Davison & Montiel, JFR 2010, Alg. 1) over the gated
    /// measurements `gated` (indices into `candidates`, whose `P Hᵀ` and 2×2 innovation covariances
    /// `blocks` are in the workspace):
    /// 1. hypotheses: the mean after an EKF update with one random measurement; its support is
    ///    the measurements it predicts within `threshold` pixels; the number of hypotheses is
    ///    `⌈log(1 − p) / log(ε)⌉` for the outlier ratio ε of the best support so far;
    /// 2. an EKF update with the best support (the low-innovation inliers);
    /// 3. the others are predicted again from the updated state, and those within the χ² gate
    ///    (`gate_chi2`, or [`CHI2_95_2DOF`]) are rescued (high-innovation inliers) for a second update.
    ///
    /// Returns the measurements used, the summed NIS, and the indices rejected.
    fn ransac_update(
        &mut self,
        frame: u32,
        candidates: &[Measurement],
        gated: &[usize],
        blocks: &[nalgebra::Matrix2<f64>],
        ransac: &RansacConfig,
    ) -> Result<(Vec<Measurement>, f64, Vec<usize>), SlamError> {
        let mut rng = Rng::new(ransac.seed ^ u64::from(frame).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let x = self.state.x.clone();
        let mut best: Vec<usize> = Vec::new();
        let mut tried: Vec<Hypothesis> = Vec::new();
        let mut best_tried = None;
        let mut hypotheses = ransac.max_hypotheses;
        let mut drawn = 0;
        while drawn < hypotheses {
            drawn += 1;
            let pick = gated[rng.below(gated.len() as u64) as usize];
            let m = &candidates[pick];
            let Some(x_i) = update::single_measurement_mean(&x, &self.workspace, pick, &blocks[pick], &m.innovation())
            else {
                continue;
            };
            let c = CameraState::from_slice(&x_i.as_slice()[..CAMERA_DIM]);
            let support: Vec<usize> = gated
                .iter()
                .copied()
                .filter(|&j| {
                    let m = &candidates[j];
                    let h = measurement::camera_direction(
                        m.kind,
                        &x_i.as_slice()[m.offset..m.offset + m.dim()],
                        &c.position,
                        c.rotation,
                    );
                    self.camera
                        .project_unbounded(&h)
                        .is_ok_and(|px| (m.z - px).norm() < ransac.threshold_px(self.config.pixel_std))
                })
                .collect();
            if self.tracing() {
                tried.push(Hypothesis { feature: m.feature_id, support: support.len() });
            }
            if support.len() > best.len() {
                best_tried = tried.len().checked_sub(1);
                best = support;
                let outlier_ratio = 1.0 - best.len() as f64 / gated.len() as f64;
                if outlier_ratio <= 0.0 {
                    break;
                }
                let needed = (libm::log(1.0 - ransac.probability) / libm::log(outlier_ratio)).ceil();
                hypotheses = hypotheses.min(needed.max(1.0) as usize);
            }
        }
        // Low-innovation inliers (`best` ascends, as `gated` does), with their P Hᵀ from the gate.
        let low: Vec<Measurement> = best.iter().map(|&i| candidates[i]).collect();
        self.trace_stage(|s| StageDetail::Ransac {
            hypotheses: tried,
            best: best_tried,
            support: low.iter().map(|m| m.feature_id).collect(),
            threshold_px: ransac.threshold_px(s.config.pixel_std),
        });
        update::retain_pht(&mut self.workspace, self.state.dim(), &best);
        let mut nis = self.apply_update(frame, &low, true)?;
        self.trace_update(&low, nis, true);
        // Rescue the others against the updated state.
        let c = self.state.camera();
        let mut rescued_from: Vec<usize> = Vec::new();
        let mut again: Vec<Measurement> = Vec::new();
        let mut rejected: Vec<usize> = Vec::new();
        for &i in gated.iter().filter(|i| !best.contains(i)) {
            let m = candidates[i];
            let f = self.state.index_of(m.feature_id).expect("gated features are in the state");
            let first = self.first_estimate(f);
            let first = first.as_ref().map(|(y, c)| (&y[..m.dim()], &c.position, c.rotation));
            let y = self.state.feature_mean(f);
            match measurement::predict_linearized_at(&self.camera, m.kind, y, &c.position, c.rotation, first) {
                Ok(p) => {
                    again.push(Measurement { h: p.pixel, d_camera: p.d_camera, d_feature: p.d_feature, ..m });
                    rescued_from.push(i);
                }
                Err(_) => rejected.push(i),
            }
        }
        let pixel_var = self.config.pixel_std * self.config.pixel_std;
        let blocks = update::innovation_covariances(&self.state, &again, pixel_var, &mut self.workspace);
        let rescue_gate = self.config.gate_chi2.unwrap_or(CHI2_95_2DOF);
        let mut high: Vec<Measurement> = Vec::new();
        for ((m, s), &i) in again.iter().zip(&blocks).zip(&rescued_from) {
            match update::mahalanobis(&m.innovation(), s) {
                Some(chi2) if chi2 < rescue_gate => high.push(*m),
                _ => rejected.push(i),
            }
        }
        let reuse = high.len() == again.len();
        let high_nis = self.apply_update(frame, &high, reuse)?;
        nis += high_nis;
        self.trace_stage(|s| StageDetail::Rescue {
            rescued: high.iter().map(|m| m.feature_id).collect(),
            rejected: rejected.iter().map(|&i| candidates[i].feature_id).collect(),
            nis: high_nis,
            reprojected: s.reprojected(&high),
        });
        let mut accepted = low;
        accepted.extend(high);
        Ok((accepted, nis, rejected))
    }
}
