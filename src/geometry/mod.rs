//! Geometry: quaternions, poses and the look-at construction, the pinhole camera with distortion.

pub mod camera;
pub mod distortion;
pub mod pose;
pub mod quaternion;

pub use camera::{Camera, MIN_DEPTH, ProjectionReject};
pub use distortion::Distortion;
pub use pose::{LookAtError, Pose, look_at};
pub use quaternion::Quat;
