//! Quaternions `[w, x, y, z]` (Hamilton convention, scalar first) and their Jacobians.
//!
//! A unit quaternion `q` stands for the rotation `R(q)`; in this crate the quaternion of a pose is
//! always `world_from_camera` (`p_world = R(q) p_camera + r`). The rotation matrix is the
//! homogeneous quadratic form used by Civera's code (`q2r.m`), so that the Jacobians below are exact
//! for any `q`, unit or not:
//!
//! ```text
//!        | w²+x²−y²−z²   2(xy−wz)      2(xz+wy)    |
//! R(q) = | 2(xy+wz)      w²−x²+y²−z²   2(yz−wx)    |
//!        | 2(xz−wy)      2(yz+wx)      w²−x²−y²+z² |
//! ```

#[allow(unused_imports)]
use crate::prelude::*;
use core::ops::Mul;
use nalgebra::{Matrix3, Matrix3x4, Matrix4, Matrix4x3, Vector3, Vector4};

/// A quaternion `w + x i + y j + z k`, stored and serialised as `[w, x, y, z]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    /// Scalar part.
    pub w: f64,
    /// `i` component.
    pub x: f64,
    /// `j` component.
    pub y: f64,
    /// `k` component.
    pub z: f64,
}

/// Below this rotation angle (radians) the exponential map uses its Taylor series.
const SMALL_ANGLE: f64 = 1e-4;

impl Quat {
    /// The identity rotation `[1, 0, 0, 0]`.
    pub const IDENTITY: Quat = Quat { w: 1.0, x: 0.0, y: 0.0, z: 0.0 };

    /// A quaternion from its four components, scalar first.
    pub const fn new(w: f64, x: f64, y: f64, z: f64) -> Self {
        Quat { w, x, y, z }
    }

    /// From `[w, x, y, z]`.
    pub fn from_array(a: [f64; 4]) -> Self {
        Quat::new(a[0], a[1], a[2], a[3])
    }

    /// As `[w, x, y, z]`.
    pub fn to_array(self) -> [f64; 4] {
        [self.w, self.x, self.y, self.z]
    }

    /// From a column vector `(w, x, y, z)`.
    pub fn from_vector(v: &Vector4<f64>) -> Self {
        Quat::new(v[0], v[1], v[2], v[3])
    }

    /// As a column vector `(w, x, y, z)`.
    pub fn to_vector(self) -> Vector4<f64> {
        Vector4::new(self.w, self.x, self.y, self.z)
    }

    /// Euclidean norm of the four components.
    pub fn norm(self) -> f64 {
        (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt()
    }

    /// The quaternion divided by its norm; `None` if the norm is zero or not finite.
    pub fn normalized(self) -> Option<Quat> {
        let n = self.norm();
        if n > 0.0 && n.is_finite() { Some(Quat::new(self.w / n, self.x / n, self.y / n, self.z / n)) } else { None }
    }

    /// The conjugate `[w, −x, −y, −z]`: the inverse rotation of a unit quaternion.
    pub fn conjugate(self) -> Quat {
        Quat::new(self.w, -self.x, -self.y, -self.z)
    }

    /// The rotation matrix `R(q)` (see the module docs; a rotation when `q` is unit).
    pub fn to_rotation_matrix(self) -> Matrix3<f64> {
        let Quat { w, x, y, z } = self;
        Matrix3::new(
            w * w + x * x - y * y - z * z,
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
            2.0 * (x * y + w * z),
            w * w - x * x + y * y - z * z,
            2.0 * (y * z - w * x),
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            w * w - x * x - y * y + z * z,
        )
    }

    /// The unit quaternion of a rotation matrix (Shepperd's method; `w ≥ 0`).
    ///
    /// The input is assumed orthonormal with determinant +1.
    pub fn from_rotation_matrix(m: &Matrix3<f64>) -> Quat {
        let trace = m[(0, 0)] + m[(1, 1)] + m[(2, 2)];
        let q = if trace > 0.0 {
            let s = 2.0 * (1.0 + trace).sqrt();
            Quat::new(0.25 * s, (m[(2, 1)] - m[(1, 2)]) / s, (m[(0, 2)] - m[(2, 0)]) / s, (m[(1, 0)] - m[(0, 1)]) / s)
        } else if m[(0, 0)] > m[(1, 1)] && m[(0, 0)] > m[(2, 2)] {
            let s = 2.0 * (1.0 + m[(0, 0)] - m[(1, 1)] - m[(2, 2)]).sqrt();
            Quat::new((m[(2, 1)] - m[(1, 2)]) / s, 0.25 * s, (m[(0, 1)] + m[(1, 0)]) / s, (m[(0, 2)] + m[(2, 0)]) / s)
        } else if m[(1, 1)] > m[(2, 2)] {
            let s = 2.0 * (1.0 + m[(1, 1)] - m[(0, 0)] - m[(2, 2)]).sqrt();
            Quat::new((m[(0, 2)] - m[(2, 0)]) / s, (m[(0, 1)] + m[(1, 0)]) / s, 0.25 * s, (m[(1, 2)] + m[(2, 1)]) / s)
        } else {
            let s = 2.0 * (1.0 + m[(2, 2)] - m[(0, 0)] - m[(1, 1)]).sqrt();
            Quat::new((m[(1, 0)] - m[(0, 1)]) / s, (m[(0, 2)] + m[(2, 0)]) / s, (m[(1, 2)] + m[(2, 1)]) / s, 0.25 * s)
        };
        let q = q.normalized().expect("a rotation matrix has a non-zero quaternion");
        if q.w < 0.0 { Quat::new(-q.w, -q.x, -q.y, -q.z) } else { q }
    }

    /// The exponential map: the unit quaternion of the rotation vector `omega` (axis × angle in
    /// radians), `[cos(θ/2), sin(θ/2) ω/θ]` with `θ = |ω|`.
    pub fn from_rotation_vector(omega: &Vector3<f64>) -> Quat {
        let theta = omega.norm();
        let (c, s) = half_angle_terms(theta);
        Quat::new(c, s * omega.x, s * omega.y, s * omega.z)
    }

    /// The rotation vector (axis × angle, angle in `[0, π]`) of a unit quaternion.
    pub fn to_rotation_vector(self) -> Vector3<f64> {
        let q = if self.w < 0.0 { Quat::new(-self.w, -self.x, -self.y, -self.z) } else { self };
        let v = Vector3::new(q.x, q.y, q.z);
        let s = v.norm();
        if s < 1e-12 {
            return 2.0 * v;
        }
        let angle = 2.0 * libm::atan2(s, q.w);
        v * (angle / s)
    }

    /// `R(q) v`.
    pub fn rotate(self, v: &Vector3<f64>) -> Vector3<f64> {
        self.to_rotation_matrix() * v
    }

    /// The angle (radians, in `[0, π]`) of the rotation from `self` to `other`.
    pub fn angle_to(self, other: Quat) -> f64 {
        let d = (self.w * other.w + self.x * other.x + self.y * other.y + self.z * other.z).abs()
            / (self.norm() * other.norm());
        2.0 * libm::acos(d.min(1.0))
    }
}

impl Mul for Quat {
    type Output = Quat;

    /// The Hamilton product `self ⊗ rhs` (apply `rhs` first, then `self`).
    fn mul(self, r: Quat) -> Quat {
        let l = self;
        Quat::new(
            l.w * r.w - l.x * r.x - l.y * r.y - l.z * r.z,
            l.w * r.x + l.x * r.w + l.y * r.z - l.z * r.y,
            l.w * r.y - l.x * r.z + l.y * r.w + l.z * r.x,
            l.w * r.z + l.x * r.y - l.y * r.x + l.z * r.w,
        )
    }
}

/// `cos(θ/2)` and `sin(θ/2)/θ`, the latter by its Taylor series near zero.
fn half_angle_terms(theta: f64) -> (f64, f64) {
    if theta < SMALL_ANGLE {
        let t2 = theta * theta;
        (1.0 - t2 / 8.0, 0.5 - t2 / 48.0)
    } else {
        (libm::cos(theta / 2.0), libm::sin(theta / 2.0) / theta)
    }
}

/// `∂(l ⊗ r)/∂r`: the left-multiplication matrix of `l`.
pub fn d_product_d_right(l: Quat) -> Matrix4<f64> {
    Matrix4::new(
        l.w, -l.x, -l.y, -l.z, //
        l.x, l.w, -l.z, l.y, //
        l.y, l.z, l.w, -l.x, //
        l.z, -l.y, l.x, l.w,
    )
}

/// `∂(l ⊗ r)/∂l`: the right-multiplication matrix of `r`.
pub fn d_product_d_left(r: Quat) -> Matrix4<f64> {
    Matrix4::new(
        r.w, -r.x, -r.y, -r.z, //
        r.x, r.w, r.z, -r.y, //
        r.y, -r.z, r.w, r.x, //
        r.z, r.y, -r.x, r.w,
    )
}

/// `∂q(ω)/∂ω` of the exponential map [`Quat::from_rotation_vector`], exact at `ω = 0` too.
pub fn d_rotation_vector(omega: &Vector3<f64>) -> Matrix4x3<f64> {
    let theta = omega.norm();
    let (_, s) = half_angle_terms(theta);
    // d s / dθ divided by θ, so that d s/dω_j = (ds/dθ)(ω_j/θ) = ds_over_theta · ω_j.
    let ds_over_theta = if theta < SMALL_ANGLE {
        -1.0 / 24.0 + theta * theta / 960.0
    } else {
        (0.5 * libm::cos(theta / 2.0) * theta - libm::sin(theta / 2.0)) / (theta * theta * theta)
    };
    let mut j = Matrix4x3::zeros();
    for c in 0..3 {
        // d cos(θ/2) / dω_c = −sin(θ/2)/2 · ω_c/θ = −(s/2) ω_c.
        j[(0, c)] = -0.5 * s * omega[c];
        for r in 0..3 {
            let delta = if r == c { s } else { 0.0 };
            j[(r + 1, c)] = delta + omega[r] * ds_over_theta * omega[c];
        }
    }
    j
}

/// `∂(q/|q|)/∂q = (I − n nᵀ)/|q|` with `n = q/|q|`.
pub fn d_normalized(q: Quat) -> Matrix4<f64> {
    let v = q.to_vector();
    let norm = v.norm();
    let n = v / norm;
    (Matrix4::identity() - n * n.transpose()) / norm
}

/// `∂(R(q) a)/∂q` for the quadratic `R(q)` of the module docs.
pub fn d_rotate_d_q(q: Quat, a: &Vector3<f64>) -> Matrix3x4<f64> {
    let Quat { w, x, y, z } = q;
    let (ax, ay, az) = (a.x, a.y, a.z);
    2.0 * Matrix3x4::new(
        w * ax - z * ay + y * az,
        x * ax + y * ay + z * az,
        -y * ax + x * ay + w * az,
        -z * ax - w * ay + x * az,
        //
        z * ax + w * ay - x * az,
        y * ax - x * ay - w * az,
        x * ax + y * ay + z * az,
        w * ax - z * ay + y * az,
        //
        -y * ax + x * ay + w * az,
        z * ax + w * ay - x * az,
        -w * ax + z * ay - y * az,
        x * ax + y * ay + z * az,
    )
}

/// `∂(R(q)ᵀ a)/∂q`: the Jacobian of the inverse rotation (for `camera_from_world`).
pub fn d_rotate_inverse_d_q(q: Quat, a: &Vector3<f64>) -> Matrix3x4<f64> {
    let mut j = d_rotate_d_q(q.conjugate(), a);
    for c in 1..4 {
        for r in 0..3 {
            j[(r, c)] = -j[(r, c)];
        }
    }
    j
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::numeric_jacobian;
    use nalgebra::DVector;

    fn q_test() -> Quat {
        Quat::new(0.8, -0.3, 0.4, 0.2)
    }

    fn unit(q: Quat) -> Quat {
        q.normalized().unwrap()
    }

    fn q_of(v: &DVector<f64>) -> Quat {
        Quat::new(v[0], v[1], v[2], v[3])
    }

    #[test]
    fn product_is_associative_and_matches_rotation_composition() {
        let a = unit(q_test());
        let b = unit(Quat::new(0.1, 0.9, -0.2, 0.3));
        let c = unit(Quat::new(-0.5, 0.2, 0.2, 0.7));
        let l = ((a * b) * c).to_vector();
        let r = (a * (b * c)).to_vector();
        assert!((l - r).norm() < 1e-14);
        let m = (a * b).to_rotation_matrix();
        let m2 = a.to_rotation_matrix() * b.to_rotation_matrix();
        assert!((m - m2).norm() < 1e-14);
    }

    #[test]
    fn inverse_is_identity() {
        let a = unit(q_test());
        let i = a * a.conjugate();
        assert!((i.to_vector() - Quat::IDENTITY.to_vector()).norm() < 1e-15);
    }

    #[test]
    fn rotation_matrix_round_trip_covers_every_branch() {
        // Angles near 0, π/2 and π about each axis reach every branch of Shepperd's method.
        for axis in [Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(1.0, -2.0, 0.5)] {
            for angle in [0.0, 0.3, 1.6, 3.0, core::f64::consts::PI] {
                let q = Quat::from_rotation_vector(&(axis.normalize() * angle));
                let back = Quat::from_rotation_matrix(&q.to_rotation_matrix());
                assert!(q.angle_to(back) < 1e-7, "axis {axis:?} angle {angle}: {q:?} vs {back:?}");
                let m = q.to_rotation_matrix();
                assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-14);
                assert!((m.determinant() - 1.0).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn rotation_vector_round_trip() {
        for w in [Vector3::new(0.1, -0.2, 0.3), Vector3::new(2.0, 1.0, -0.5), Vector3::zeros()] {
            let back = Quat::from_rotation_vector(&w).to_rotation_vector();
            assert!((back - w).norm() < 1e-12, "{w:?} -> {back:?}");
        }
    }

    #[test]
    fn rotation_vector_is_a_rotation_about_its_axis() {
        let q = Quat::from_rotation_vector(&Vector3::new(0.0, 0.0, core::f64::consts::FRAC_PI_2));
        let v = q.rotate(&Vector3::x());
        assert!((v - Vector3::y()).norm() < 1e-15);
    }

    #[test]
    fn d_product_matches_finite_differences() {
        let l = q_test();
        let r = Quat::new(0.1, 0.9, -0.2, 0.3);
        let jl = numeric_jacobian(&DVector::from_column_slice(&l.to_array()), |v| {
            DVector::from_column_slice(&(q_of(v) * r).to_array())
        });
        let jr = numeric_jacobian(&DVector::from_column_slice(&r.to_array()), |v| {
            DVector::from_column_slice(&(l * q_of(v)).to_array())
        });
        crate::testing::assert_jacobian(&d_product_d_left(r), &jl, 1e-6);
        crate::testing::assert_jacobian(&d_product_d_right(l), &jr, 1e-6);
    }

    #[test]
    fn d_rotation_vector_matches_finite_differences() {
        // Large, moderate, and tiny angles (the Taylor branch), and exactly zero.
        for w in [
            Vector3::new(0.5, -1.2, 0.7),
            Vector3::new(0.01, 0.02, -0.015),
            Vector3::new(3e-5, -2e-5, 1e-5),
            Vector3::zeros(),
        ] {
            let num = numeric_jacobian(&DVector::from_column_slice(w.as_slice()), |v| {
                let q = Quat::from_rotation_vector(&Vector3::new(v[0], v[1], v[2]));
                DVector::from_column_slice(&q.to_array())
            });
            crate::testing::assert_jacobian(&d_rotation_vector(&w), &num, 1e-6);
        }
    }

    #[test]
    fn d_normalized_matches_finite_differences() {
        let q = Quat::new(1.3, -0.3, 0.4, 0.2);
        let num = numeric_jacobian(&DVector::from_column_slice(&q.to_array()), |v| {
            DVector::from_column_slice(&q_of(v).normalized().unwrap().to_array())
        });
        crate::testing::assert_jacobian(&d_normalized(q), &num, 1e-6);
    }

    #[test]
    fn d_rotate_matches_finite_differences() {
        let q = Quat::new(1.3, -0.3, 0.4, 0.2);
        let a = Vector3::new(0.7, -1.1, 2.5);
        let num = numeric_jacobian(&DVector::from_column_slice(&q.to_array()), |v| {
            DVector::from_column_slice(q_of(v).rotate(&a).as_slice())
        });
        crate::testing::assert_jacobian(&d_rotate_d_q(q, &a), &num, 1e-6);
        let num_inv = numeric_jacobian(&DVector::from_column_slice(&q.to_array()), |v| {
            let rt = q_of(v).to_rotation_matrix().transpose();
            DVector::from_column_slice((rt * a).as_slice())
        });
        crate::testing::assert_jacobian(&d_rotate_inverse_d_q(q, &a), &num_inv, 1e-6);
    }
}
