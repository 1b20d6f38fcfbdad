//! New features' inverse-depth prior (`filter.relative_inverse_depth`): its kinds, and the mean
//! inverse distance of the map that the relative prior is a function of. `State::add_features`
//! applies it.

use super::State;
use crate::ekf::measurement::Parametrization;
use crate::ekf::motion::R;
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::Vector3;

/// The prior of the inverse depth `ρ` of new features (`filter.relative_inverse_depth`): its
/// mean is each feature's `y[5]`; what is uncertain about it, and how it moves with the scale of
/// the world (the carried basis of [`super::observability`]), depends on its kind.
#[derive(Clone, Debug, PartialEq)]
pub enum DepthPrior {
    /// `ρ₀ ± σ` independently for each feature (Civera et al. 2008). Each is a statement about
    /// metric depth: many of them pin the scale to where they agree, whatever the truth. The
    /// carried basis leaves them out of the scale (its `ρ` rows 0).
    Independent {
        /// σ², (1/m)².
        variance: f64,
    },
    /// `ρᵢ = λ + eᵢ` for the features added together: one unknown depth `λ ± σ_λ` of the scene
    /// they share, and each its own spread `eᵢ ± σ_e` about it. The batch then carries the
    /// information of one depth prior, not of as many as there are features; it scales with the
    /// world (`ρ` rows `−ρ`), so what it says of the scale is kept (not discarded by the
    /// transport).
    Shared {
        /// σ_e², (1/m)².
        variance: f64,
        /// σ_λ², (1/m)².
        shared_variance: f64,
    },
    /// `ρ = ι̅(x) + e`: a function of the state (the mean inverse distance of the measured
    /// features, [`State::mean_inverse_distance`]) plus an independent part. The new feature's
    /// depth is then relative to the map's, correlated with it: it tells nothing of the scale,
    /// and its `ρ` row of the carried basis is `gᵀN`.
    Relative {
        /// σ_e², (1/m)².
        variance: f64,
        /// `∂ι̅/∂x` as `(index into x, value)` pairs, summed when repeated.
        gradient: Vec<(usize, f64)>,
    },
}

impl DepthPrior {
    /// The variance of each feature's own part.
    pub(super) fn variance(&self) -> f64 {
        match self {
            DepthPrior::Independent { variance }
            | DepthPrior::Shared { variance, .. }
            | DepthPrior::Relative { variance, .. } => *variance,
        }
    }

    pub(super) fn gradient(&self) -> &[(usize, f64)] {
        match self {
            DepthPrior::Relative { gradient, .. } => gradient,
            _ => &[],
        }
    }
}

impl State {
    /// The mean inverse distance `ι̅ = (1/K) Σ 1/‖p_k − r‖` of features `indices` (into
    /// [`State::features`]) from the camera's position `r`, and its gradient with respect to the
    /// state (sparse: `(index into x, ∂ι̅/∂x)`, repeated indices to be summed). `None` for no
    /// features or a zero mean. For an inverse-depth feature `1/‖p − r‖ = ρ / ‖ρ(a − r) + m‖`,
    /// finite at `ρ = 0`.
    pub fn mean_inverse_distance(&self, indices: &[usize]) -> Option<(f64, Vec<(usize, f64)>)> {
        if indices.is_empty() {
            return None;
        }
        let x = self.x.as_slice();
        let r = Vector3::new(x[R], x[R + 1], x[R + 2]);
        let k = indices.len() as f64;
        let (mut sum, mut gradient) = (0.0, Vec::with_capacity(indices.len() * 7 + 3));
        let mut d_r = Vector3::zeros();
        for &i in indices {
            let f = &self.features[i];
            let o = f.offset;
            let a = Vector3::new(x[o], x[o + 1], x[o + 2]);
            match f.kind {
                Parametrization::Xyz => {
                    let d = a - r;
                    let n = d.norm();
                    sum += 1.0 / n;
                    let g = -d / (n * n * n);
                    for j in 0..3 {
                        gradient.push((o + j, g[j] / k));
                    }
                    d_r -= g;
                }
                Parametrization::InverseDepth => {
                    let (theta, phi, rho) = (x[o + 3], x[o + 4], x[o + 5]);
                    let m = crate::ekf::inverse_depth::direction(theta, phi);
                    let (dm_dtheta, dm_dphi) = crate::ekf::inverse_depth::direction_derivatives(theta, phi);
                    let w = (a - r) * rho + m;
                    let n = w.norm();
                    sum += rho / n;
                    // ι = ρ/‖w‖: ∂ι/∂w = −ρ w/‖w‖³.
                    let d_w = -w * (rho / (n * n * n));
                    for j in 0..3 {
                        gradient.push((o + j, d_w[j] * rho / k));
                    }
                    d_r -= d_w * rho;
                    gradient.push((o + 3, d_w.dot(&dm_dtheta) / k));
                    gradient.push((o + 4, d_w.dot(&dm_dphi) / k));
                    gradient.push((o + 5, (1.0 / n + d_w.dot(&(a - r))) / k));
                }
            }
        }
        for j in 0..3 {
            gradient.push((R + j, d_r[j] / k));
        }
        let mean = sum / k;
        (mean > 0.0 && mean.is_finite()).then_some((mean, gradient))
    }
}
