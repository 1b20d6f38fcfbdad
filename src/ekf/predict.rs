//! The prediction of a step: the camera over `Δt = (k − k_prev) / fps` (the constant-velocity
//! model of [`super::motion`], applied to the mean and covariance by [`State::predict`]), then the
//! pixel and the Jacobian blocks of every observed feature of the state
//! ([`super::measurement::predict`]), the candidates of [`super::associate`].
//!
//! [`State::predict`]: super::state::State::predict

use super::frame::{MeasurementInfo, MeasurementStatus, Predictions};
use super::measurement::{self, Parametrization};
use super::motion::CameraState;
use super::motion::R;
use super::slam::Slam;
use super::update::Measurement;
#[allow(unused_imports)]
use crate::prelude::*;
use crate::spec::filter::Linearization;
use crate::tracks::Observation;
use nalgebra::{Matrix2, Matrix4, Vector2};

impl Slam {
    /// Where feature `i`'s measurement Jacobians are taken with first-estimates Jacobians: for an
    /// XYZ feature, its first estimate (its mean when converted) and the camera's prediction for
    /// the frame; `None` (at the current estimate) for an inverse-depth feature, whose first `ρ` is
    /// only the prior `ρ₀`, and with the other linearisations.
    pub(super) fn first_estimate(&self, i: usize) -> Option<([f64; 6], CameraState)> {
        let f = &self.state.features()[i];
        (self.config.linearization == Linearization::FirstEstimates && f.kind == Parametrization::Xyz)
            .then(|| (self.state.features()[i].first_estimate, self.state.predicted_camera()))
    }

    /// The second-order noise of inverse-depth feature `i`'s pixel from camera `c`
    /// ([`measurement::second_order_noise`]) when `second_order_noise` is on, else zero.
    pub(super) fn second_order_noise(&self, i: usize, c: &CameraState) -> Matrix2<f64> {
        let f = &self.state.features()[i];
        if !self.config.second_order_noise || f.kind != Parametrization::InverseDepth {
            return Matrix2::zeros();
        }
        let (o, p) = (f.offset, &self.state.p);
        // (ρ, anchor − r): its covariance from the blocks of P.
        let mut w = Matrix4::zeros();
        w[(0, 0)] = p[(o + 5, o + 5)];
        for k in 0..3 {
            let c = p[(o + 5, o + k)] - p[(o + 5, R + k)];
            (w[(0, 1 + k)], w[(1 + k, 0)]) = (c, c);
            for l in 0..3 {
                w[(1 + k, 1 + l)] = p[(o + k, o + l)] - p[(o + k, R + l)] - p[(R + k, o + l)] + p[(R + k, R + l)];
            }
        }
        measurement::second_order_noise(&self.camera, self.state.feature_mean(i), &c.position, c.rotation, &w)
    }

    /// The EKF prediction to `frame` (none for the first frame), which becomes the last frame.
    /// With the observability-constrained filter the covariance is then carried onto the
    /// unobservable directions at the predicted mean ([`State::constrain_observability`]): the
    /// last update moved the mean but not the directions, and the gate, 1-point RANSAC and the
    /// second-order noise must see the covariance the update will use, for which `H N* = 0`.
    ///
    /// [`State::constrain_observability`]: super::state::State::constrain_observability
    pub(super) fn predict_camera(&mut self, frame: u32) {
        let cfg = &self.config;
        if let Some(previous) = self.last_frame {
            let dt = f64::from(frame - previous) / cfg.fps;
            self.state.predict(dt, cfg.linear_accel_std, cfg.angular_accel_std);
            // The shared-depth batches' own spreads follow the scene's estimated depth (map.rs).
            self.widen_shared_spreads();
        }
        self.last_frame = Some(frame);
        self.state.constrain_observability();
    }

    /// Predicts every observed feature of the state from the predicted camera; a feature behind
    /// the camera or beyond the lens model is `Unpredictable`.
    pub(super) fn predict_observations(&self, observations: &[Observation]) -> Predictions {
        let c = self.state.camera();
        let mut infos: Vec<MeasurementInfo> = Vec::with_capacity(observations.len());
        let mut candidates: Vec<Measurement> = Vec::new();
        let mut candidate_info: Vec<usize> = Vec::new();
        let mut new_ids: Vec<usize> = Vec::new();
        for (k, o) in observations.iter().enumerate() {
            let mut info = MeasurementInfo {
                feature: o.feature,
                observed: [o.u, o.v],
                predicted: None,
                innovation_covariance: None,
                chi2: None,
                status: MeasurementStatus::Ignored,
            };
            match self.state.index_of(o.feature) {
                None => new_ids.push(k),
                Some(i) => {
                    let f = self.state.features()[i];
                    let first = self.first_estimate(i);
                    match measurement::predict_linearized_at(
                        &self.camera,
                        f.kind,
                        self.state.feature_mean(i),
                        &c.position,
                        c.rotation,
                        first.as_ref().map(|(y, c)| (&y[..f.kind.dim()], &c.position, c.rotation)),
                    ) {
                        Err(_) => info.status = MeasurementStatus::Unpredictable,
                        Ok(pred) => {
                            info.predicted = Some([pred.pixel.x, pred.pixel.y]);
                            candidate_info.push(k);
                            candidates.push(Measurement {
                                feature_id: o.feature,
                                offset: f.offset,
                                kind: f.kind,
                                z: Vector2::new(o.u, o.v),
                                h: pred.pixel,
                                d_camera: pred.d_camera,
                                d_feature: pred.d_feature,
                                extra_noise: self.second_order_noise(i, &c),
                            });
                        }
                    }
                }
            }
            infos.push(info);
        }
        Predictions { infos, candidates, candidate_info, new_ids }
    }
}
