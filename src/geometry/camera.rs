//! The pinhole camera `x = K [R|T] X` with optional lens distortion, its projection (which says
//! why it rejects a point), back-projection, and their analytic Jacobians.
//!
//! `K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]` in pixels. A point `p` in camera coordinates (x right,
//! y down, z forward) projects to the ideal pixel `(cx + fx·x/z, cy + fy·y/z)`, which the lens then
//! distorts ([`Distortion`]). Pixel `(0, 0)` is the top-left corner of the top-left pixel; a
//! pixel is inside the image when `0 ≤ u < width` and `0 ≤ v < height`.

use super::distortion::{Distortion, Intrinsics};
use super::pose::Pose;
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector2, Vector3};

/// Points closer than this to the camera plane (`z_c`, in scene units) are not projected.
pub const MIN_DEPTH: f64 = 1e-6;

/// A calibrated camera: image size, intrinsics in pixels, and lens distortion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Lens distortion.
    pub distortion: Distortion,
}

/// Why a point has no pixel in this camera.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ProjectionReject {
    /// The point is behind the camera or on its plane (`z_c ≤ MIN_DEPTH`).
    #[error("the point is behind the camera (depth {depth})")]
    BehindCamera {
        /// Its `z` in camera coordinates.
        depth: f64,
    },
    /// The distortion model cannot map the point (it is far outside the field of view).
    #[error("the point is beyond the range of the distortion model")]
    BeyondDistortionRange,
    /// The pixel falls outside `[0, width) × [0, height)`.
    #[error("the point projects outside the image at ({u}, {v})")]
    OutsideImage {
        /// Distorted pixel x.
        u: f64,
        /// Distorted pixel y.
        v: f64,
    },
}

impl Camera {
    /// An ideal pinhole camera (no distortion).
    pub fn pinhole(width: u32, height: u32, fx: f64, fy: f64, cx: f64, cy: f64) -> Self {
        Camera { width, height, fx, fy, cx, cy, distortion: Distortion::None }
    }

    /// The intrinsic matrix `K`.
    pub fn intrinsic_matrix(&self) -> Matrix3<f64> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }

    /// The principal point `(cx, cy)`.
    pub fn principal_point(&self) -> Vector2<f64> {
        Vector2::new(self.cx, self.cy)
    }

    /// The focal lengths and principal point, as the distortion models take them.
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics { f: Vector2::new(self.fx, self.fy), c: self.principal_point() }
    }

    /// Whether a pixel is inside the image, `0 ≤ u < width` and `0 ≤ v < height`.
    pub fn contains(&self, pixel: &Vector2<f64>) -> bool {
        pixel.x >= 0.0 && pixel.x < self.width as f64 && pixel.y >= 0.0 && pixel.y < self.height as f64
    }

    /// The distorted pixel of a point in camera coordinates, whether or not it is inside the image.
    ///
    /// Only the direction of `p_camera` matters, so it may be any positive multiple of the point
    /// (as the inverse-depth measurement model uses).
    pub fn project_unbounded(&self, p_camera: &Vector3<f64>) -> Result<Vector2<f64>, ProjectionReject> {
        let ideal = self.project_ideal(p_camera)?;
        self.distortion.distort(&self.intrinsics(), &ideal).ok_or(ProjectionReject::BeyondDistortionRange)
    }

    /// The distorted pixel of a point in camera coordinates, rejecting points behind the camera
    /// and outside the image.
    ///
    /// # Example
    /// ```
    /// use monoslam::geometry::Camera;
    /// use nalgebra::{Vector2, Vector3};
    /// let cam = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
    /// let px = cam.project(&Vector3::new(0.2, -0.1, 2.0)).unwrap();
    /// assert_eq!(px, Vector2::new(370.0, 215.0));
    /// assert!(cam.project(&Vector3::new(0.0, 0.0, -1.0)).is_err());
    /// ```
    pub fn project(&self, p_camera: &Vector3<f64>) -> Result<Vector2<f64>, ProjectionReject> {
        let pixel = self.project_unbounded(p_camera)?;
        if self.contains(&pixel) { Ok(pixel) } else { Err(ProjectionReject::OutsideImage { u: pixel.x, v: pixel.y }) }
    }

    /// The distorted pixel of a world point seen from `pose`.
    pub fn project_world(&self, pose: &Pose, p_world: &Vector3<f64>) -> Result<Vector2<f64>, ProjectionReject> {
        self.project(&pose.camera_from_world(p_world))
    }

    /// The distorted pixel and `∂ pixel / ∂ p_camera` (2×3), whether or not it is in the image.
    pub fn project_with_jacobian(
        &self,
        p_camera: &Vector3<f64>,
    ) -> Result<(Vector2<f64>, Matrix2x3<f64>), ProjectionReject> {
        let ideal = self.project_ideal(p_camera)?;
        let (x, y, z) = (p_camera.x, p_camera.y, p_camera.z);
        let j_ideal =
            Matrix2x3::new(self.fx / z, 0.0, -self.fx * x / (z * z), 0.0, self.fy / z, -self.fy * y / (z * z));
        let (pixel, j_distort) = self
            .distortion
            .distort_with_jacobian(&self.intrinsics(), &ideal)
            .ok_or(ProjectionReject::BeyondDistortionRange)?;
        Ok((pixel, j_distort * j_ideal))
    }

    /// The undistorted (ideal pinhole) pixel of a point, without distortion or bounds.
    pub fn project_ideal(&self, p_camera: &Vector3<f64>) -> Result<Vector2<f64>, ProjectionReject> {
        if !(p_camera.z > MIN_DEPTH) {
            return Err(ProjectionReject::BehindCamera { depth: p_camera.z });
        }
        Ok(Vector2::new(self.cx + self.fx * p_camera.x / p_camera.z, self.cy + self.fy * p_camera.y / p_camera.z))
    }

    /// The undistorted pixel of a distorted (measured) one; `None` where the distortion model
    /// cannot undistort it ([`Distortion::undistort`]: far outside the image).
    pub fn undistort(&self, pixel: &Vector2<f64>) -> Option<Vector2<f64>> {
        self.distortion.undistort(&self.intrinsics(), pixel)
    }

    /// The ray through a measured (distorted) pixel, in camera coordinates with `z = 1`; `None`
    /// where [`Camera::undistort`] is.
    pub fn unproject(&self, pixel: &Vector2<f64>) -> Option<Vector3<f64>> {
        self.undistort(pixel).map(|u| self.ray(&u))
    }

    /// [`Camera::unproject`] and its Jacobian `∂ ray / ∂ pixel` (3×2).
    pub fn unproject_with_jacobian(&self, pixel: &Vector2<f64>) -> Option<(Vector3<f64>, Matrix3x2<f64>)> {
        let (u, j_undistort): (_, Matrix2<f64>) = self.distortion.undistort_with_jacobian(&self.intrinsics(), pixel)?;
        let j_ray = Matrix3x2::new(1.0 / self.fx, 0.0, 0.0, 1.0 / self.fy, 0.0, 0.0);
        Some((self.ray(&u), j_ray * j_undistort))
    }

    /// The ray `((u − cx)/fx, (v − cy)/fy, 1)` through an undistorted pixel.
    fn ray(&self, undistorted: &Vector2<f64>) -> Vector3<f64> {
        Vector3::new((undistorted.x - self.cx) / self.fx, (undistorted.y - self.cy) / self.fy, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_jacobian, numeric_jacobian};
    use nalgebra::DVector;

    fn s3_camera() -> Camera {
        Camera {
            width: 640,
            height: 480,
            fx: 525.060_143_149_240_4,
            fy: 524.245_488_213_640_2,
            cx: 308.649_343_121_753_36,
            cy: 236.536_005_491_807_3,
            distortion: Distortion::Civera { k1: -7.613e-3, k2: 9.388e-4, dx: 0.00702161875, dy: 0.007027222916667 },
        }
    }

    #[test]
    fn hand_computed_projections() {
        let cam = Camera::pinhole(640, 480, 500.0, 400.0, 320.0, 240.0);
        // u = 320 + 500·1/4 = 445, v = 240 + 400·(−0.5)/4 = 190.
        assert_eq!(cam.project(&Vector3::new(1.0, -0.5, 4.0)), Ok(Vector2::new(445.0, 190.0)));
        // On the optical axis: the principal point.
        assert_eq!(cam.project(&Vector3::new(0.0, 0.0, 7.0)), Ok(Vector2::new(320.0, 240.0)));
        // u = 320 + 500·(−3)/2 = −430: outside the image, and it says where.
        assert_eq!(
            cam.project(&Vector3::new(-3.0, 0.0, 2.0)),
            Err(ProjectionReject::OutsideImage { u: -430.0, v: 240.0 })
        );
        assert_eq!(cam.project(&Vector3::new(0.0, 0.0, -2.0)), Err(ProjectionReject::BehindCamera { depth: -2.0 }));
        // The image bounds are half-open: u = width is outside.
        assert!(cam.project(&Vector3::new(0.64, 0.0, 1.0)).is_err()); // u = 640
        assert!(cam.project(&Vector3::new(-0.64, 0.0, 1.0)).is_ok()); // u = 0
    }

    #[test]
    fn hand_computed_projection_through_the_pose() {
        // K [R|T] X with the camera at (0, 0, 1) looking along world +x, up = +z:
        // camera x = world −y, camera y = world −z, camera z = world +x.
        let r = crate::geometry::look_at(&Vector3::new(0.0, 0.0, 1.0), &Vector3::new(5.0, 0.0, 1.0), &Vector3::z())
            .unwrap();
        let pose = Pose::new(Vector3::new(0.0, 0.0, 1.0), crate::geometry::Quat::from_rotation_matrix(&r));
        let cam = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
        // World (4, 1, 2) → camera (−1, −1, 4) → (320 − 125, 240 − 125).
        let px = cam.project_world(&pose, &Vector3::new(4.0, 1.0, 2.0)).unwrap();
        assert!((px - Vector2::new(195.0, 115.0)).norm() < 1e-12, "{px}");
        // The same through x = K [R|T] X with R = camera_from_world, T = −R r.
        let rot = r.transpose();
        let t = -rot * Vector3::new(0.0, 0.0, 1.0);
        let x = cam.intrinsic_matrix() * (rot * Vector3::new(4.0, 1.0, 2.0) + t);
        assert!((Vector2::new(x.x / x.z, x.y / x.z) - px).norm() < 1e-12);
    }

    #[test]
    fn projection_jacobian_matches_finite_differences() {
        for cam in [Camera::pinhole(640, 480, 500.0, 450.0, 320.0, 240.0), s3_camera(), crate::testing::euroc_cam0()] {
            for p in [Vector3::new(0.3, -0.2, 2.0), Vector3::new(-1.0, 0.7, 1.5), Vector3::new(0.0, 0.0, 3.0)] {
                let (_, j) = cam.project_with_jacobian(&p).unwrap();
                let num = numeric_jacobian(&DVector::from_column_slice(p.as_slice()), |v| {
                    DVector::from_column_slice(
                        cam.project_unbounded(&Vector3::new(v[0], v[1], v[2])).unwrap().as_slice(),
                    )
                });
                assert_jacobian(&j, &num, 1e-6);
            }
        }
    }

    #[test]
    fn unproject_inverts_project() {
        for cam in [s3_camera(), crate::testing::euroc_cam0()] {
            for p in [Vector3::new(0.3, -0.2, 2.0), Vector3::new(-0.8, 0.6, 1.5)] {
                let px = cam.project(&p).unwrap();
                let ray = cam.unproject(&px).unwrap();
                assert!((ray - p / p.z).norm() < 1e-10, "{ray} vs {}", p / p.z);
            }
        }
    }

    #[test]
    fn unproject_jacobian_matches_finite_differences() {
        for cam in [s3_camera(), crate::testing::euroc_cam0()] {
            let px = Vector2::new(100.0, 400.0);
            let (ray, j) = cam.unproject_with_jacobian(&px).unwrap();
            assert_eq!(Some(ray), cam.unproject(&px));
            let num = numeric_jacobian(&DVector::from_column_slice(px.as_slice()), |v| {
                DVector::from_column_slice(cam.unproject(&Vector2::new(v[0], v[1])).unwrap().as_slice())
            });
            assert_jacobian(&j, &num, 1e-6);
        }
    }
}
