//! The measurement model (Civera et al. 2008, §III-B): a feature seen from the camera, in pixels.
//!
//! ```text
//! inverse depth:  h^C = R^CW (ρ (x_i − r^W) + m(θ, φ))
//! XYZ:            h^C = R^CW (p − r^W)
//! ```
//!
//! with `R^CW = R(q^WC)ᵀ`; `h^C` is then projected through the camera, distortion included. For
//! inverse depth `h^C` is the point scaled by ρ, which the projection does not see, so a feature at
//! infinity (ρ = 0) still has a well-defined pixel: the direction `R^CW m`.

use super::inverse_depth::{InverseDepth, direction, direction_derivatives};
use crate::geometry::quaternion::d_rotate_inverse_d_q;
use crate::geometry::{Camera, ProjectionReject, Quat};
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{Matrix2, Matrix3, Matrix4, SMatrix, Vector2, Vector3, Vector4};

/// A feature's parametrisation in the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Parametrization {
    /// `(x, y, z, θ, φ, ρ)`, 6 values.
    InverseDepth,
    /// `(X, Y, Z)`, 3 values.
    Xyz,
}

impl Parametrization {
    /// Number of state entries.
    pub fn dim(self) -> usize {
        match self {
            Parametrization::InverseDepth => 6,
            Parametrization::Xyz => 3,
        }
    }
}

/// A predicted measurement and its Jacobians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Predicted {
    /// The (distorted) pixel.
    pub pixel: Vector2<f64>,
    /// `∂pixel/∂(r, q)` (2×7); the velocities do not enter.
    pub d_camera: SMatrix<f64, 2, 7>,
    /// `∂pixel/∂y` (2×6; only the first 3 columns are used for XYZ features).
    pub d_feature: SMatrix<f64, 2, 6>,
}

/// `h^C` and its Jacobians w.r.t. `r`, `q` and the feature (3×3, 3×4, 3×dim).
fn camera_point(
    kind: Parametrization,
    y: &[f64],
    r: &Vector3<f64>,
    q: Quat,
) -> (Vector3<f64>, Matrix3<f64>, SMatrix<f64, 3, 4>, SMatrix<f64, 3, 6>) {
    let r_cw = q.to_rotation_matrix().transpose();
    let mut d_y = SMatrix::<f64, 3, 6>::zeros();
    match kind {
        Parametrization::InverseDepth => {
            let f = InverseDepth::from_column_slice(&y[..6]);
            let anchor = Vector3::new(f[0], f[1], f[2]);
            let rho = f[5];
            let m = direction(f[3], f[4]);
            let (dm_dtheta, dm_dphi) = direction_derivatives(f[3], f[4]);
            let a = (anchor - r) * rho + m;
            d_y.fixed_view_mut::<3, 3>(0, 0).copy_from(&(r_cw * rho));
            d_y.set_column(3, &(r_cw * dm_dtheta));
            d_y.set_column(4, &(r_cw * dm_dphi));
            d_y.set_column(5, &(r_cw * (anchor - r)));
            (r_cw * a, -r_cw * rho, d_rotate_inverse_d_q(q, &a), d_y)
        }
        Parametrization::Xyz => {
            let p = Vector3::new(y[0], y[1], y[2]);
            let a = p - r;
            d_y.fixed_view_mut::<3, 3>(0, 0).copy_from(&r_cw);
            (r_cw * a, -r_cw, d_rotate_inverse_d_q(q, &a), d_y)
        }
    }
}

/// The point of a feature in camera coordinates, up to a positive scale (ρ for inverse depth).
pub fn camera_direction(kind: Parametrization, y: &[f64], r: &Vector3<f64>, q: Quat) -> Vector3<f64> {
    camera_point(kind, y, r, q).0
}

/// Predicts the pixel of a feature from camera position `r` and orientation `q`, with Jacobians.
/// Fails when the feature is behind the camera or beyond the distortion model.
pub fn predict(
    camera: &Camera,
    kind: Parametrization,
    y: &[f64],
    r: &Vector3<f64>,
    q: Quat,
) -> Result<Predicted, ProjectionReject> {
    let (h, d_r, d_q, d_y) = camera_point(kind, y, r, q);
    let (pixel, j) = camera.project_with_jacobian(&h)?;
    let mut d_camera = SMatrix::<f64, 2, 7>::zeros();
    d_camera.fixed_view_mut::<2, 3>(0, 0).copy_from(&(j * d_r));
    d_camera.fixed_view_mut::<2, 4>(0, 3).copy_from(&(j * d_q));
    Ok(Predicted { pixel, d_camera, d_feature: j * d_y })
}

/// [`predict`]'s pixel at `(y, r, q)`, with the Jacobians taken at `first` (a feature mean of the
/// same parametrisation, a camera position and orientation) when given: first-estimates
/// Jacobians. Fails when either point cannot be projected.
pub fn predict_linearized_at(
    camera: &Camera,
    kind: Parametrization,
    y: &[f64],
    r: &Vector3<f64>,
    q: Quat,
    first: Option<(&[f64], &Vector3<f64>, Quat)>,
) -> Result<Predicted, ProjectionReject> {
    let now = predict(camera, kind, y, r, q)?;
    match first {
        None => Ok(now),
        Some((y0, r0, q0)) => Ok(Predicted { pixel: now.pixel, ..predict(camera, kind, y0, r0, q0)? }),
    }
}

/// The covariance, pixels², of the second-order term of an inverse-depth feature's pixel, from
/// the covariance `w` of `(ρ, a − r)` (4×4; `a` its anchor, `r` the camera).
///
/// `h^C = R^CW (ρ (a − r) + m(θ, φ))` is bilinear in `ρ` and `e = a − r`: to second order it
/// holds `R^CW δe δρ`, whose covariance for Gaussian `(δρ, δe)` is `σ²_ρ Σ_e + c cᵀ` (Isserlis;
/// `c = cov(δρ, δe)`), carried to pixels by the projection's Jacobian. The EKF drops it; while a
/// depth is unknown (σ_ρ ~ ρ) and the camera's offset from the anchor uncertain by centimetres it
/// is pixels, and the update then takes the parallax for rotation with a confidence it does not
/// have. Along the scale's tangent `n = (−ρ, a − r)` the pixel does not change at all (to every
/// order: the tangent of the curve `(ρ/λ, λ e)`), so that part of `w`, `n nᵀ / (nᵀ w⁻¹ n)`, is
/// taken out first: otherwise an honest scale uncertainty would count as noise. Zero when the
/// point cannot be projected or `w` is singular without that part removed.
pub fn second_order_noise(camera: &Camera, y: &[f64], r: &Vector3<f64>, q: Quat, w: &Matrix4<f64>) -> Matrix2<f64> {
    let f = InverseDepth::from_column_slice(&y[..6]);
    let r_cw = q.to_rotation_matrix().transpose();
    let e = Vector3::new(f[0], f[1], f[2]) - r;
    let h = r_cw * (e * f[5] + direction(f[3], f[4]));
    let Ok((_, j)) = camera.project_with_jacobian(&h) else {
        return Matrix2::zeros();
    };
    let n = Vector4::new(-f[5], e.x, e.y, e.z);
    let mut w = *w;
    if let Some(inv) = w.try_inverse() {
        let along = (n.transpose() * inv * n)[0];
        if along > 0.0 {
            w -= n * n.transpose() / along;
        }
    }
    let c = Vector3::new(w[(1, 0)], w[(2, 0)], w[(3, 0)]);
    let bilinear = w.fixed_view::<3, 3>(1, 1) * w[(0, 0)].max(0.0) + c * c.transpose();
    let a = j * r_cw;
    let out = a * bilinear * a.transpose();
    (out + out.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ekf::inverse_depth::{from_xyz, to_xyz};
    use crate::geometry::{Distortion, Pose};
    use crate::testing::{assert_jacobian, numeric_jacobian};
    use nalgebra::DVector;

    fn camera() -> Camera {
        Camera {
            width: 640,
            height: 480,
            fx: 500.0,
            fy: 510.0,
            cx: 320.0,
            cy: 240.0,
            distortion: Distortion::Civera { k1: 0.06, k2: 0.01, dx: 0.0112, dy: 0.0112 },
        }
    }

    fn pose() -> (Vector3<f64>, Quat) {
        // Looking roughly along world +x from near the origin.
        let r = crate::geometry::look_at(&Vector3::new(0.1, -0.2, 1.0), &Vector3::new(5.0, 0.5, 1.3), &Vector3::z())
            .unwrap();
        (Vector3::new(0.1, -0.2, 1.0), Quat::from_rotation_matrix(&r))
    }

    fn check(cam: &Camera, kind: Parametrization, y: &[f64]) {
        let (r, q) = pose();
        let pred = predict(cam, kind, y, &r, q).unwrap();
        let mut x0 = DVector::zeros(7);
        x0.rows_mut(0, 3).copy_from(&r);
        x0.rows_mut(3, 4).copy_from(&q.to_vector());
        let num_c = numeric_jacobian(&x0, |x| {
            let p = predict(cam, kind, y, &Vector3::new(x[0], x[1], x[2]), Quat::new(x[3], x[4], x[5], x[6])).unwrap();
            DVector::from_column_slice(p.pixel.as_slice())
        });
        assert_jacobian(&pred.d_camera, &num_c, 1e-6);
        let d = kind.dim();
        let num_y = numeric_jacobian(&DVector::from_column_slice(y), |v| {
            DVector::from_column_slice(predict(cam, kind, v.as_slice(), &r, q).unwrap().pixel.as_slice())
        });
        assert_jacobian(&pred.d_feature.columns(0, d), &num_y, 1e-6);
    }

    #[test]
    fn inverse_depth_measurement_jacobians_match_finite_differences() {
        let y = from_xyz(&Vector3::new(-0.3, 0.2, 1.1), &Vector3::new(4.0, 1.0, 0.6));
        for cam in [camera(), crate::testing::euroc_cam0()] {
            check(&cam, Parametrization::InverseDepth, y.as_slice());
            // Nearly at infinity.
            let mut far = y;
            far[5] = 1e-6;
            check(&cam, Parametrization::InverseDepth, far.as_slice());
        }
    }

    #[test]
    fn first_estimates_jacobians_are_those_at_the_first_estimate_with_the_pixel_of_now() {
        let cam = camera();
        let (r, q) = pose();
        let now = from_xyz(&r, &Vector3::new(4.0, 0.3, 1.2)).as_slice().to_vec();
        let first = from_xyz(&(r * 0.5), &Vector3::new(6.0, 0.5, 0.9)).as_slice().to_vec();
        let (r0, q0) = (r * 0.5, Quat::from_rotation_vector(&Vector3::new(0.01, 0.02, 0.0)) * q);
        let at_now = predict(&cam, Parametrization::InverseDepth, &now, &r, q).unwrap();
        let at_first = predict(&cam, Parametrization::InverseDepth, &first, &r0, q0).unwrap();
        let none = predict_linearized_at(&cam, Parametrization::InverseDepth, &now, &r, q, None).unwrap();
        assert_eq!(none, at_now);
        let fej =
            predict_linearized_at(&cam, Parametrization::InverseDepth, &now, &r, q, Some((&first, &r0, q0))).unwrap();
        assert_eq!(fej.pixel, at_now.pixel);
        assert_eq!((fej.d_camera, fej.d_feature), (at_first.d_camera, at_first.d_feature));
        assert!((fej.d_camera - at_now.d_camera).norm() > 1e-3, "the two points differ");
    }

    /// A covariance of `(ρ, a − r)` for the second-order tests: σ_ρ 0.2, the offset's σ 3 cm,
    /// correlated.
    fn offset_covariance() -> Matrix4<f64> {
        let l =
            Matrix4::new(0.2, 0.0, 0.0, 0.0, 0.004, 0.03, 0.0, 0.0, -0.002, 0.005, 0.02, 0.0, 0.001, 0.0, 0.004, 0.025);
        l * l.transpose()
    }

    #[test]
    fn second_order_noise_ignores_variance_along_the_scale() {
        let cam = camera();
        let (r, q) = pose();
        let y = from_xyz(&(r + Vector3::new(0.05, 0.02, -0.03)), &Vector3::new(4.0, 0.3, 1.2));
        let w = offset_covariance();
        let base = second_order_noise(&cam, y.as_slice(), &r, q, &w);
        assert!(base.norm() > 0.1, "pixels² while the depth is unknown: {base}");
        let n = Vector4::new(-y[5], y[0] - r.x, y[1] - r.y, y[2] - r.z);
        // k is the relative variance of the scale (1: σ 100 %); at 1000 the 4×4 inverse loses digits.
        for k in [0.01, 1.0, 10.0] {
            let more = second_order_noise(&cam, y.as_slice(), &r, q, &(w + n * n.transpose() * k));
            assert!((more - base).norm() < 1e-6 * base.norm(), "k = {k}: {more} against {base}");
        }
        assert_eq!(second_order_noise(&cam, y.as_slice(), &r, q, &Matrix4::zeros()), Matrix2::zeros());
    }

    #[test]
    fn second_order_noise_is_the_covariance_of_the_bilinear_term() {
        // Sample (δρ, δe) from the covariance less its scale part and project R^CW δe δρ.
        let cam = camera();
        let (r, q) = pose();
        let y = from_xyz(&(r + Vector3::new(0.05, 0.02, -0.03)), &Vector3::new(4.0, 0.3, 1.2));
        let n = Vector4::new(-y[5], y[0] - r.x, y[1] - r.y, y[2] - r.z);
        let w = offset_covariance();
        let reduced = w - n * n.transpose() / (n.transpose() * w.try_inverse().unwrap() * n)[0];
        let eig = nalgebra::SymmetricEigen::new(reduced);
        let root = eig.eigenvectors * Matrix4::from_diagonal(&eig.eigenvalues.map(|v| v.max(0.0).sqrt()));
        let r_cw = q.to_rotation_matrix().transpose();
        let h = r_cw * ((Vector3::new(y[0], y[1], y[2]) - r) * y[5] + crate::ekf::inverse_depth::direction(y[3], y[4]));
        let (_, j) = cam.project_with_jacobian(&h).unwrap();
        let mut rng = crate::rng::Rng::new(7);
        let count = 200_000;
        let (mut mean, mut second) = (Vector2::zeros(), Matrix2::zeros());
        for _ in 0..count {
            let s = root * Vector4::from_fn(|_, _| rng.standard_normal());
            let px = j * r_cw * (Vector3::new(s[1], s[2], s[3]) * s[0]);
            mean += px;
            second += px * px.transpose();
        }
        let mean = mean / count as f64;
        let sampled = second / count as f64 - mean * mean.transpose();
        let analytic = second_order_noise(&cam, y.as_slice(), &r, q, &w);
        assert!((sampled - analytic).norm() < 0.02 * analytic.norm(), "{sampled} against {analytic}");
    }

    #[test]
    fn xyz_measurement_jacobians_match_finite_differences() {
        for cam in [camera(), crate::testing::euroc_cam0()] {
            check(&cam, Parametrization::Xyz, &[4.0, 1.0, 0.6]);
        }
    }

    #[test]
    fn both_parametrisations_predict_the_true_pixel() {
        for cam in [camera(), crate::testing::euroc_cam0()] {
            let (r, q) = pose();
            let p = Vector3::new(4.0, 1.0, 0.6);
            let truth = cam.project(&Pose::new(r, q).camera_from_world(&p)).unwrap();
            let y = from_xyz(&Vector3::new(-0.3, 0.2, 1.1), &p);
            assert!((to_xyz(&y) - p).norm() < 1e-12);
            let a = predict(&cam, Parametrization::InverseDepth, y.as_slice(), &r, q).unwrap().pixel;
            let b = predict(&cam, Parametrization::Xyz, p.as_slice(), &r, q).unwrap().pixel;
            assert!((a - truth).norm() < 1e-9 && (b - truth).norm() < 1e-9, "{a} {b} {truth}");
        }
    }

    #[test]
    fn a_feature_at_infinity_projects_its_direction() {
        let cam = camera();
        let (r, q) = pose();
        let mut y = from_xyz(&Vector3::new(-0.3, 0.2, 1.1), &Vector3::new(4.0, 1.0, 0.6));
        y[5] = 0.0;
        let pred = predict(&cam, Parametrization::InverseDepth, y.as_slice(), &r, q).unwrap();
        // Moving the camera does not move a point at infinity.
        assert!(pred.d_camera.columns(0, 3).norm() < 1e-12);
        let moved =
            predict(&cam, Parametrization::InverseDepth, y.as_slice(), &(r + Vector3::new(1.0, 1.0, 0.0)), q).unwrap();
        assert!((moved.pixel - pred.pixel).norm() < 1e-9);
    }
}
