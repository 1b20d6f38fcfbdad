//! Inverse-depth points (Civera, Davison & Montiel, IEEE T-RO 2008, §III).
//!
//! A feature `y = (x, y, z, θ, φ, ρ)` is the ray from the anchor `(x, y, z)` — the camera centre
//! when the feature was first seen — with azimuth θ and elevation φ in the world frame, at inverse
//! depth ρ along it:
//!
//! ```text
//! p = (x, y, z) + m(θ, φ) / ρ,     m(θ, φ) = (cos φ sin θ, −sin φ, cos φ cos θ)
//! ```
//!
//! so that ρ → 0 is a point at infinity, still usable for orientation. A new feature comes from a
//! measured pixel: the ray `h^W = R^WC h^C` through its undistorted pixel gives
//! `θ = atan2(h_x, h_z)`, `φ = atan2(−h_y, √(h_x² + h_z²))` (eq. 7), and ρ₀ with σ_ρ (eq. 8–9).
//! A feature whose depth has become well determined is converted to XYZ when its linearity
//! index `L = 4 σ_d |cos α| / ‖p − r^W‖`, `σ_d = σ_ρ / ρ²`, falls below a threshold (§VI).

use crate::geometry::{Camera, Quat, quaternion::d_rotate_d_q};
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{Matrix3, SMatrix, Vector2, Vector3};

/// An inverse-depth feature `(x, y, z, θ, φ, ρ)`.
pub type InverseDepth = nalgebra::SVector<f64, 6>;

/// The unit direction `m(θ, φ)`.
pub fn direction(theta: f64, phi: f64) -> Vector3<f64> {
    let (st, ct) = (libm::sin(theta), libm::cos(theta));
    let (sp, cp) = (libm::sin(phi), libm::cos(phi));
    Vector3::new(cp * st, -sp, cp * ct)
}

/// `∂m/∂θ` and `∂m/∂φ`.
pub fn direction_derivatives(theta: f64, phi: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (st, ct) = (libm::sin(theta), libm::cos(theta));
    let (sp, cp) = (libm::sin(phi), libm::cos(phi));
    (Vector3::new(cp * ct, 0.0, -cp * st), Vector3::new(-sp * st, -cp, -sp * ct))
}

/// The Euclidean point of an inverse-depth feature, `anchor + m/ρ` (infinite when ρ = 0).
pub fn to_xyz(y: &InverseDepth) -> Vector3<f64> {
    Vector3::new(y[0], y[1], y[2]) + direction(y[3], y[4]) / y[5]
}

/// [`to_xyz`] and its Jacobian `∂p/∂y = [I₃, ∂m/∂θ / ρ, ∂m/∂φ / ρ, −m/ρ²]` (3×6).
pub fn to_xyz_with_jacobian(y: &InverseDepth) -> (Vector3<f64>, SMatrix<f64, 3, 6>) {
    let rho = y[5];
    let m = direction(y[3], y[4]);
    let (dm_dtheta, dm_dphi) = direction_derivatives(y[3], y[4]);
    let mut j = SMatrix::<f64, 3, 6>::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
    j.set_column(3, &(dm_dtheta / rho));
    j.set_column(4, &(dm_dphi / rho));
    j.set_column(5, &(-m / (rho * rho)));
    (Vector3::new(y[0], y[1], y[2]) + m / rho, j)
}

/// The inverse-depth feature with anchor `anchor`, through the point `p` (for tests and for
/// reasoning about conversions: the inverse of [`to_xyz`]).
pub fn from_xyz(anchor: &Vector3<f64>, p: &Vector3<f64>) -> InverseDepth {
    let d = p - anchor;
    let (theta, phi) = azimuth_elevation(&d);
    let mut y = InverseDepth::zeros();
    y.fixed_rows_mut::<3>(0).copy_from(anchor);
    y[3] = theta;
    y[4] = phi;
    y[5] = 1.0 / d.norm();
    y
}

/// `θ = atan2(h_x, h_z)`, `φ = atan2(−h_y, √(h_x² + h_z²))` of a world direction `h`.
pub fn azimuth_elevation(h: &Vector3<f64>) -> (f64, f64) {
    (libm::atan2(h.x, h.z), libm::atan2(-h.y, (h.x * h.x + h.z * h.z).sqrt()))
}

/// A new feature from a measured pixel, and the Jacobians of the initialisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewFeature {
    /// The feature `(r^W, θ, φ, ρ₀)`.
    pub y: InverseDepth,
    /// `∂y/∂(r, q)` (6×7): the anchor copies `r`, θ and φ depend on `q`.
    pub d_camera: SMatrix<f64, 6, 7>,
    /// `∂y/∂(u, v, ρ₀)` (6×3), `(u, v)` the measured (distorted) pixel.
    pub d_measurement: SMatrix<f64, 6, 3>,
}

/// Initialises an inverse-depth feature from the distorted pixel `pixel` seen by a camera at
/// `position` with orientation `rotation` (world_from_camera), at inverse depth `rho0`; `None`
/// when the camera cannot undistort the pixel ([`Camera::unproject`]).
pub fn initialise(
    camera: &Camera,
    position: &Vector3<f64>,
    rotation: Quat,
    pixel: &Vector2<f64>,
    rho0: f64,
) -> Option<NewFeature> {
    let (h_c, dhc_dpixel) = camera.unproject_with_jacobian(pixel)?;
    let r_wc = rotation.to_rotation_matrix();
    let h = r_wc * h_c;
    let (theta, phi) = azimuth_elevation(&h);
    let (x, yy, z) = (h.x, h.y, h.z);
    let xz2 = x * x + z * z;
    let n2 = xz2 + yy * yy;
    let xz = xz2.sqrt();
    let dtheta_dh = nalgebra::RowVector3::new(z / xz2, 0.0, -x / xz2);
    let dphi_dh = nalgebra::RowVector3::new(x * yy / (n2 * xz), -xz / n2, z * yy / (n2 * xz));
    let dh_dq = d_rotate_d_q(rotation, &h_c);
    let dh_dpixel: SMatrix<f64, 3, 2> = r_wc * dhc_dpixel;

    let mut y = InverseDepth::zeros();
    y.fixed_rows_mut::<3>(0).copy_from(position);
    y[3] = theta;
    y[4] = phi;
    y[5] = rho0;

    let mut d_camera = SMatrix::<f64, 6, 7>::zeros();
    d_camera.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
    d_camera.fixed_view_mut::<1, 4>(3, 3).copy_from(&(dtheta_dh * dh_dq));
    d_camera.fixed_view_mut::<1, 4>(4, 3).copy_from(&(dphi_dh * dh_dq));
    let mut d_measurement = SMatrix::<f64, 6, 3>::zeros();
    d_measurement.fixed_view_mut::<1, 2>(3, 0).copy_from(&(dtheta_dh * dh_dpixel));
    d_measurement.fixed_view_mut::<1, 2>(4, 0).copy_from(&(dphi_dh * dh_dpixel));
    d_measurement[(5, 2)] = 1.0;
    Some(NewFeature { y, d_camera, d_measurement })
}

/// The linearity index `L = 4 σ_d |cos α| / ‖p − r‖` of Civera et al. (2008, eq. 14 and §VI),
/// with `σ_d = σ_ρ / ρ²` and α the parallax angle between the rays to `p` from the anchor and from
/// the current camera position `r`. Infinite when ρ ≤ 0 (no finite point to linearise about).
pub fn linearity_index(y: &InverseDepth, rho_std: f64, camera_position: &Vector3<f64>) -> f64 {
    let rho = y[5];
    if !(rho > 0.0) {
        return f64::INFINITY;
    }
    let anchor = Vector3::new(y[0], y[1], y[2]);
    let p = to_xyz(y);
    let from_anchor = p - anchor;
    let from_camera = p - camera_position;
    let d = from_camera.norm();
    if !(d > 0.0) {
        return f64::INFINITY;
    }
    let cos_alpha = from_anchor.dot(&from_camera) / (from_anchor.norm() * d);
    4.0 * (rho_std / (rho * rho)) * cos_alpha.abs() / d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Distortion;
    use crate::testing::{assert_jacobian, numeric_jacobian};
    use nalgebra::DVector;

    fn y_test() -> InverseDepth {
        InverseDepth::from_column_slice(&[0.3, -0.2, 1.1, 0.7, -0.3, 0.4])
    }

    fn s3_camera() -> Camera {
        Camera {
            width: 640,
            height: 480,
            fx: 525.06,
            fy: 524.25,
            cx: 308.65,
            cy: 236.54,
            distortion: Distortion::Civera { k1: -7.613e-3, k2: 9.388e-4, dx: 0.00702161875, dy: 0.007027222916667 },
        }
    }

    #[test]
    fn direction_is_unit_and_its_derivatives_match() {
        let (t, p) = (0.7, -0.3);
        assert!((direction(t, p).norm() - 1.0).abs() < 1e-15);
        let (dt, dp) = direction_derivatives(t, p);
        let num = numeric_jacobian(&DVector::from_column_slice(&[t, p]), |v| {
            DVector::from_column_slice(direction(v[0], v[1]).as_slice())
        });
        let analytic = SMatrix::<f64, 3, 2>::from_columns(&[dt, dp]);
        assert_jacobian(&analytic, &num, 1e-6);
    }

    #[test]
    fn xyz_conversion_jacobian_matches_finite_differences() {
        let y = y_test();
        let (_, j) = to_xyz_with_jacobian(&y);
        let num = numeric_jacobian(&DVector::from_column_slice(y.as_slice()), |v| {
            DVector::from_column_slice(to_xyz(&InverseDepth::from_column_slice(v.as_slice())).as_slice())
        });
        assert_jacobian(&j, &num, 1e-6);
    }

    #[test]
    fn inverse_depth_and_xyz_round_trip() {
        let anchor = Vector3::new(1.0, 2.0, 0.5);
        for p in [Vector3::new(4.0, -1.0, 2.0), Vector3::new(-3.0, 5.0, 0.0), Vector3::new(1.0, 2.0, 9.0)] {
            let y = from_xyz(&anchor, &p);
            assert!((to_xyz(&y) - p).norm() < 1e-12, "{p}");
            let back = from_xyz(&anchor, &to_xyz(&y));
            assert!((back - y).norm() < 1e-12);
        }
    }

    #[test]
    fn initialisation_points_the_ray_through_the_pixel() {
        for cam in [s3_camera(), crate::testing::euroc_cam0()] {
            let position = Vector3::new(0.2, 0.1, -0.3);
            let rotation = Quat::new(0.9, 0.1, -0.3, 0.2).normalized().unwrap();
            let pixel = Vector2::new(100.0, 350.0);
            let f = initialise(&cam, &position, rotation, &pixel, 0.25).unwrap();
            // The point at depth 1/ρ along the ray projects back onto the pixel.
            let p = to_xyz(&f.y);
            let pose = crate::geometry::Pose::new(position, rotation);
            let back = cam.project(&pose.camera_from_world(&p)).unwrap();
            assert!((back - pixel).norm() < 1e-9, "{back} vs {pixel}");
            assert!(((p - position).norm() - 4.0).abs() < 1e-12);
        }
    }

    #[test]
    fn initialisation_refuses_a_pixel_the_lens_cannot_undistort() {
        // Beyond the peak of r (1 − r²) (normalised radius 0.385) no ray distorts to the pixel.
        let mut cam = crate::testing::euroc_cam0();
        cam.distortion = Distortion::RadialTangential { k1: -1.0, k2: 0.0, p1: 0.0, p2: 0.0, k3: 0.0 };
        let pixel = Vector2::new(cam.cx + 0.5 * cam.fx, cam.cy);
        assert_eq!(initialise(&cam, &Vector3::zeros(), Quat::IDENTITY, &pixel, 0.25), None);
    }

    #[test]
    fn initialisation_jacobians_match_finite_differences() {
        for cam in [s3_camera(), crate::testing::euroc_cam0()] {
            let position = Vector3::new(0.2, 0.1, -0.3);
            let rotation = Quat::new(0.9, 0.1, -0.3, 0.2).normalized().unwrap();
            let pixel = Vector2::new(100.0, 350.0);
            let f = initialise(&cam, &position, rotation, &pixel, 0.25).unwrap();
            let mut x0 = DVector::zeros(7);
            x0.rows_mut(0, 3).copy_from(&position);
            x0.rows_mut(3, 4).copy_from(&rotation.to_vector());
            let num_c = numeric_jacobian(&x0, |x| {
                let q = Quat::new(x[3], x[4], x[5], x[6]);
                let y = initialise(&cam, &Vector3::new(x[0], x[1], x[2]), q, &pixel, 0.25).unwrap().y;
                DVector::from_column_slice(y.as_slice())
            });
            assert_jacobian(&f.d_camera, &num_c, 1e-6);
            let num_z = numeric_jacobian(&DVector::from_column_slice(&[pixel.x, pixel.y, 0.25]), |z| {
                let y = initialise(&cam, &position, rotation, &Vector2::new(z[0], z[1]), z[2]).unwrap().y;
                DVector::from_column_slice(y.as_slice())
            });
            assert_jacobian(&f.d_measurement, &num_z, 1e-6);
        }
    }

    #[test]
    fn linearity_index_falls_with_parallax_and_certainty() {
        let anchor = Vector3::new(0.0, 0.0, 0.0);
        let y = from_xyz(&anchor, &Vector3::new(0.0, 0.0, 4.0));
        // Seen again from the anchor: no parallax, |cos α| = 1.
        let no_parallax = linearity_index(&y, 0.01, &anchor);
        let with_parallax = linearity_index(&y, 0.01, &Vector3::new(2.0, 0.0, 0.0));
        assert!(with_parallax < no_parallax);
        assert!((no_parallax - 4.0 * (0.01 / (0.25 * 0.25)) / 4.0).abs() < 1e-12);
        assert!(linearity_index(&y, 0.001, &anchor) < no_parallax);
        let mut at_infinity = y;
        at_infinity[5] = 0.0;
        assert_eq!(linearity_index(&at_infinity, 0.01, &anchor), f64::INFINITY);
    }
}
