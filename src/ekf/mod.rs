//! EKF monoSLAM with inverse-depth features: Civera, Davison & Montiel, "Inverse Depth
//! Parametrization for Monocular SLAM", IEEE T-RO 24(5), 2008.
//!
//! State `x = (x_c, y_1, …, y_N)` with a dense covariance `P`:
//! - camera `x_c = (r^W, q^WC, v^W, ω^C)`, 13 values ([`motion`]);
//! - feature `y_i = (x, y, z, θ, φ, ρ)` in inverse depth, anchored where first seen, or `(X, Y, Z)`
//!   once its linearity index is small ([`inverse_depth`]).
//!
//! | module | what it is for |
//! |---|---|
//! | [`config`] | parameters and the config file |
//! | [`motion`] | constant-velocity prediction, `F`, `G`, `Q` |
//! | [`inverse_depth`] | `m(θ, φ)`, XYZ conversion, initialisation, linearity index |
//! | [`measurement`] | `h^C` for both parametrisations and its Jacobians |
//! | [`state`] | mean, covariance, prediction, augmentation, deletion and conversion |
//! | [`update`] | the sparse batched EKF update and the χ² gate |
//! | [`slam`] | the streaming filter: [`Slam::step`] per frame |

pub mod config;
pub mod inverse_depth;
pub mod measurement;
pub mod motion;
pub mod slam;
pub mod state;
pub mod update;

pub use config::{Config, FilterConfig};
pub use measurement::Parametrization;
pub use slam::{FrameEstimate, MapPoint, MeasurementInfo, MeasurementStatus, Slam, SlamError};
