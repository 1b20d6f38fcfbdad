//! The application of an update: one EKF or iterated-EKF update ([`super::update`]) with the
//! chosen measurements, re-linearised at each iterate; the normalisation of `q` (with its Jacobian
//! on `P`, [`State::normalize_quaternion`]); with `nonnegative_inverse_depth`, the projection of
//! the mean onto `ρ ≥ 0` ([`State::project_inverse_depths`]); and the check that the state stayed
//! finite.
//!
//! [`State::normalize_quaternion`]: super::state::State::normalize_quaternion
//! [`State::project_inverse_depths`]: super::state::State::project_inverse_depths

use super::measurement;
use super::motion::{CAMERA_DIM, CameraState};
use super::slam::{Slam, SlamError};
use super::update::{self, Measurement, UpdateError};
#[allow(unused_imports)]
use crate::prelude::*;

impl Slam {
    /// One EKF (or iterated EKF) update with `ms`, the normalisation of `q`, and the finiteness
    /// check. `reuse`: the workspace holds `P Hᵀ` for exactly these measurements.
    pub(super) fn apply_update(&mut self, frame: u32, ms: &[Measurement], reuse: bool) -> Result<f64, SlamError> {
        let pixel_var = self.config.pixel_std * self.config.pixel_std;
        // Each update (RANSAC's rescue is a second one in the frame) is blind to the directions at
        // the mean it linearises at: carry the covariance onto them first.
        // The workspace's P Hᵀ is then of the P before.
        let transported = !ms.is_empty() && self.state.constrain_observability();
        let reuse = reuse && !transported;
        let camera = self.camera;
        let firsts: Vec<_> =
            ms.iter().map(|m| self.state.index_of(m.feature_id).and_then(|i| self.first_estimate(i))).collect();
        let mut relinearize = |x: &nalgebra::DVector<f64>| -> Option<Vec<Measurement>> {
            let c = CameraState::from_slice(&x.as_slice()[..CAMERA_DIM]);
            ms.iter()
                .zip(&firsts)
                .map(|(m, first)| {
                    let y = &x.as_slice()[m.offset..m.offset + m.dim()];
                    let first = first.as_ref().map(|(y, c)| (&y[..m.dim()], &c.position, c.rotation));
                    let p =
                        measurement::predict_linearized_at(&camera, m.kind, y, &c.position, c.rotation, first).ok()?;
                    Some(Measurement { h: p.pixel, d_camera: p.d_camera, d_feature: p.d_feature, ..*m })
                })
                .collect()
        };
        let nis = update::iterated_update(
            &mut self.state,
            ms,
            pixel_var,
            &mut self.workspace,
            reuse,
            self.config.update_iterations,
            &mut relinearize,
        )
        .map_err(|e| match e {
            UpdateError::InnovationNotPositiveDefinite => SlamError::InnovationNotPositiveDefinite { frame },
        })?;
        if !ms.is_empty() {
            self.state.normalize_quaternion();
            if self.config.nonnegative_inverse_depth {
                self.state.project_inverse_depths();
            }
        }
        if !self.state_is_finite() {
            return Err(SlamError::NonFinite { frame });
        }
        Ok(nis)
    }

    /// The mean and the diagonal of `P` are finite, and the diagonal non-negative.
    fn state_is_finite(&self) -> bool {
        let n = self.state.dim();
        self.state.x.iter().all(|v| v.is_finite())
            && (0..n).all(|i| self.state.p[(i, i)].is_finite() && self.state.p[(i, i)] >= 0.0)
    }
}
