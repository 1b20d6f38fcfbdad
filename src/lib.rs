#![doc = include_str!("../README.md")]
//!
//! ## Modules
//!
//! | module | what it is for |
//! |---|---|
//! | [`dataset`] | TUM RGB-D and EuRoC folders: frame lists, truths by time, YAML calibrations |
//! | [`ekf`] | the filter: state, prediction, measurement, update, feature management |
//! | [`experiment`] | sweeps over parameters × seeds: tidy CSV, per-frame series, SVG plots |
//! | [`geometry`] | quaternions, poses, look-at, the pinhole camera with distortion, Jacobians |
//! | [`scene`] | the scene file, trajectory interpolation, the seeded simulator |
//! | [`tracker`] | the feature tracker: Shi-Tomasi corners and pyramidal Lucas-Kanade, frames to tracks |
//! | [`tracks`] | observations `frame feature u v`; the track file parser and writer |
//! | [`metrics`] | ATE (raw and Sim(3)), map error, NEES, χ² bands |
//! | [`render`] | the renderer with ground truth: the scene's path as grey images of textured surfaces |
//! | [`run`] | the engine: a run stepped frame by frame, its report, statistics and writers |
//! | [`spec`] | the schemas of scene, camera and filter files, with defaults, units and ranges |
//! | [`linalg`] | the SIMD products of the EKF update (AVX2 / AVX-512 detected at run time, wasm simd128) |
//! | [`rng`] | the seeded generator, bit-identical natively and in wasm |
//! | [`formats`] | other text formats: TUM trajectories, `id x y z` point lists |
//! | `wasm` | the JS bindings (feature `wasm`, on by default; compiled and unit-tested on the host too): `simulate`, `runSlam`, the `Slam` class, parsers |
//!
//! The core is pure and deterministic: no I/O, seeded random numbers, the same numbers natively and
//! in WebAssembly. The `monoslam` binary and the wasm bindings are thin layers over it.
// Without `std` the crate uses only `core` and `alloc`, and on a bare-metal target it is `no_std`
// (docs/embedded.md). A host build still links std: the `cdylib` crate type (wasm-pack's) must link.
#![cfg_attr(all(not(feature = "std"), target_os = "none"), no_std)]
#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate rejects NaN together with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

extern crate alloc;

#[cfg(feature = "std")]
pub mod dataset;
pub mod ekf;
#[cfg(feature = "std")]
pub mod experiment;
pub mod formats;
#[cfg(feature = "std")]
#[doc(hidden)]
pub mod fuzzing;
pub mod geometry;
pub mod json;
pub mod linalg;
pub mod metrics;
mod prelude;
#[cfg(feature = "std")]
pub mod render;
pub mod rng;
pub mod run;
pub mod scene;
pub mod spec;
#[cfg(feature = "std")]
pub mod tracker;
pub mod tracks;
#[cfg(feature = "wasm")]
pub mod wasm;

#[cfg(test)]
pub(crate) mod testing;
