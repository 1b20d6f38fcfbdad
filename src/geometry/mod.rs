//! Geometry: quaternions, poses and the look-at construction, the pinhole camera with distortion.

#[allow(unused_imports)]
use crate::prelude::*;
pub mod camera;
pub mod distortion;
pub mod pose;
pub mod quaternion;

pub use camera::{Camera, MIN_DEPTH, ProjectionReject};

/// Coordinates (points, camera positions, look-at targets) are at most this, in metres, in every
/// file read: beyond it squares of distances and errors lose their precision and then overflow.
pub const MAX_COORDINATE: f64 = 1e6;
pub use distortion::{Distortion, Intrinsics};
pub use pose::{LookAtError, Pose, interpolate_pose, look_at};
pub use quaternion::Quat;
