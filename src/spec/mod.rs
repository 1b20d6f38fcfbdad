//! The file formats' schemas: what users write in scene, camera, filter and experiment files,
//! before and after validation. Below [`crate::scene`] and [`crate::ekf`], which both read from
//! it; it depends only on [`crate::geometry`], [`crate::json`] and one constant of [`crate::metrics`].
//!
//! | module | what it is for |
//! |---|---|
//! | [`camera`] | `"camera"`: intrinsics and distortion |
//! | [`scene`] | a scene file: points, trajectory, noise, corruption |
//! | [`scene_fields`] | the scene's camera, noise and corruption as the page's parameter groups |
//! | [`filter`] | `"filter"`: every parameter of the filter, its default, unit and range |
//! | [`tracker`] | `"tracker"`: the feature tracker's parameters |
//! | [`param`] | the `params!` declaration behind it: one definition per parameter, and the schema |

#[allow(unused_imports)]
use crate::prelude::*;
pub mod camera;
pub mod filter;
pub mod param;
pub mod render;
pub mod scene;
pub mod scene_fields;
pub mod tracker;

pub use camera::{CameraSpec, DistortionSpec};
pub use filter::{FilterConfig, FilterSpec, Linearization, RansacConfig, RansacSpec, parse_filter_spec};
pub use scene::SceneSpec;
pub use tracker::{TrackerConfig, TrackerSpec, parse_tracker_spec};

/// Frame rate assumed when a file gives none, frames per second.
pub const DEFAULT_FPS: f64 = 30.0;
