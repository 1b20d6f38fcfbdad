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
//! | [`slam`] | the streaming filter: [`Slam`], [`SlamError`], and [`Slam::step`] per frame, which runs the stages below |
//! | `predict.rs` | step 1: the camera over Δt, then the pixel of every observed feature of the state |
//! | `associate.rs` | step 2: the per-measurement χ² gate and 1-point RANSAC with its rescue |
//! | `apply.rs` | step 2: an (iterated) EKF update, the normalisation of `q`, the finiteness check |
//! | `map.rs` | step 3: the features' tallies, deletion, conversion to XYZ, new features spread over the image |
//! | `report.rs` | step 4: the estimate and the map in XYZ, built from the state |
//! | [`frame`] | what a step gives, as data: [`FrameEstimate`], [`MeasurementInfo`], [`MeasurementStatus`], [`MapPoint`] |
//! | [`trace`] | a step in stages, for teaching: [`Slam::step_traced`]'s camera, map and decisions after each stage |

#[allow(unused_imports)]
use crate::prelude::*;
mod apply;
mod associate;
pub mod config;
pub mod frame;
pub mod inverse_depth;
mod map;
pub mod measurement;
pub mod motion;
pub mod observability;
mod predict;
mod report;
pub mod slam;
pub mod state;
pub mod trace;
pub mod update;

pub use config::{Config, FilterConfig};
pub use measurement::Parametrization;
pub use slam::{FrameEstimate, MapPoint, MeasurementInfo, MeasurementStatus, Slam, SlamError};
