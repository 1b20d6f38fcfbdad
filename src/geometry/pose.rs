//! Camera poses (`world_from_camera`) and the look-at construction.
//!
//! Camera frame: x right, y down, z forward along the optical axis. A pose maps camera
//! coordinates to world coordinates: `p_world = R p_camera + position`, where `R` is the rotation
//! of the unit quaternion `world_from_camera` and `position` is the optical centre in the world.

use super::quaternion::Quat;
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{Matrix3, Vector3};

/// A camera pose: where the optical centre is and how the camera is turned, `world_from_camera`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Optical centre in world coordinates (metres, or whatever unit the scene uses).
    pub position: Vector3<f64>,
    /// Unit quaternion `[w, x, y, z]` rotating camera coordinates into world coordinates.
    pub world_from_camera: Quat,
}

impl Pose {
    /// A pose from a position and a unit `world_from_camera` quaternion.
    pub fn new(position: Vector3<f64>, world_from_camera: Quat) -> Self {
        Pose { position, world_from_camera }
    }

    /// The camera coordinates of a world point: `Rᵀ (p_world − position)`.
    pub fn camera_from_world(&self, p_world: &Vector3<f64>) -> Vector3<f64> {
        self.world_from_camera.to_rotation_matrix().transpose() * (p_world - self.position)
    }

    /// The world coordinates of a camera point: `R p_camera + position`.
    pub fn world_from_camera_point(&self, p_camera: &Vector3<f64>) -> Vector3<f64> {
        self.world_from_camera.rotate(p_camera) + self.position
    }
}

/// The pose a fraction `s` of the way from `a` to `b`: the position linearly, the rotation along
/// the shortest arc (`s` = 0 gives `a`, 1 gives `b`).
pub fn interpolate_pose(a: &Pose, b: &Pose, s: f64) -> Pose {
    let qa = a.world_from_camera;
    let mut delta = qa.conjugate() * b.world_from_camera;
    if delta.w < 0.0 {
        delta = Quat::new(-delta.w, -delta.x, -delta.y, -delta.z);
    }
    let q = (qa * Quat::from_rotation_vector(&(delta.to_rotation_vector() * s))).normalized().unwrap_or(qa);
    Pose::new(a.position + (b.position - a.position) * s, q)
}

/// Why a look-at frame cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LookAtError {
    /// The target is (numerically) at the camera position: no view direction.
    #[error("the look-at target coincides with the camera position")]
    TargetAtPosition,
    /// The view direction is parallel to `up`: the camera's x axis is undefined.
    #[error("the view direction is parallel to the up vector")]
    ViewParallelToUp,
}

/// The `world_from_camera` rotation of a camera at `position` looking at `target`.
///
/// `z_c = normalize(target − position)`, `x_c = normalize(z_c × up)`, `y_c = z_c × x_c`; the
/// columns of the result are `x_c, y_c, z_c`. With `up = +z` the image's y axis (down) points
/// towards −z in the world, as a camera held upright.
///
/// # Example
/// ```
/// use monoslam::geometry::look_at;
/// use nalgebra::Vector3;
/// let r = look_at(&Vector3::zeros(), &Vector3::new(1.0, 0.0, 0.0), &Vector3::z()).unwrap();
/// assert_eq!(r.column(2).into_owned(), Vector3::x()); // looks along world x
/// assert_eq!(r.column(1).into_owned(), -Vector3::z()); // image down is world −z
/// ```
pub fn look_at(position: &Vector3<f64>, target: &Vector3<f64>, up: &Vector3<f64>) -> Result<Matrix3<f64>, LookAtError> {
    let forward = target - position;
    let distance = forward.norm();
    if !(distance > 1e-9 * (1.0 + position.norm())) {
        return Err(LookAtError::TargetAtPosition);
    }
    let z = forward / distance;
    let up_norm = up.norm();
    if !(up_norm > 0.0) {
        return Err(LookAtError::ViewParallelToUp);
    }
    let side = z.cross(&(up / up_norm));
    let side_norm = side.norm();
    if side_norm < 1e-6 {
        return Err(LookAtError::ViewParallelToUp);
    }
    let x = side / side_norm;
    let y = z.cross(&x);
    Ok(Matrix3::from_columns(&[x, y, z]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_frames_are_orthonormal_and_right_handed() {
        let up = Vector3::new(0.0, 0.0, 1.0);
        let position = Vector3::new(0.5, -1.0, 1.2);
        for target in [
            Vector3::new(5.0, 0.0, 1.0),
            Vector3::new(-3.0, 2.0, 0.0),
            Vector3::new(0.5, -1.0 + 1e-3, 4.0),
            Vector3::new(1.0, 1.0, -2.0),
        ] {
            let r = look_at(&position, &target, &up).unwrap();
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12, "right-handed");
            let z = r.column(2).into_owned();
            assert!((z - (target - position).normalize()).norm() < 1e-12, "z looks at the target");
            // The image's x axis is horizontal and y points down (against up).
            assert!(r.column(0).dot(&up).abs() < 1e-12);
            assert!(r.column(1).dot(&up) <= 0.0);
        }
    }

    #[test]
    fn look_at_rejects_degenerate_input() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert_eq!(look_at(&p, &p, &Vector3::z()), Err(LookAtError::TargetAtPosition));
        let above = p + Vector3::new(0.0, 0.0, 2.0);
        assert_eq!(look_at(&p, &above, &Vector3::z()), Err(LookAtError::ViewParallelToUp));
        assert_eq!(look_at(&p, &Vector3::zeros(), &Vector3::zeros()), Err(LookAtError::ViewParallelToUp));
    }

    #[test]
    fn camera_and_world_points_round_trip() {
        let r = look_at(&Vector3::new(1.0, 0.0, 1.0), &Vector3::new(3.0, 4.0, 0.0), &Vector3::z()).unwrap();
        let pose = Pose::new(Vector3::new(1.0, 0.0, 1.0), Quat::from_rotation_matrix(&r));
        let p = Vector3::new(0.3, -2.0, 5.0);
        let back = pose.world_from_camera_point(&pose.camera_from_world(&p));
        assert!((back - p).norm() < 1e-13);
        // The target lies on the optical axis, in front.
        let t = pose.camera_from_world(&Vector3::new(3.0, 4.0, 0.0));
        assert!(t.x.abs() < 1e-12 && t.y.abs() < 1e-12 && t.z > 0.0);
    }
}
