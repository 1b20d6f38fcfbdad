//! The constant-velocity, constant-angular-velocity camera model (Civera et al. 2008, §II-B;
//! Davison et al. 2007).
//!
//! Camera state `x_c = (r^W, q^WC, v^W, ω^C)`, 13 values. Unknown accelerations act as impulses
//! `V = a Δt`, `Ω = α Δt` with `a ~ N(0, σ_a² I)`, `α ~ N(0, σ_α² I)`:
//!
//! ```text
//! r' = r + (v + V) Δt        q' = q ⊗ q((ω + Ω) Δt)
//! v' = v + V                 ω' = ω + Ω
//! ```
//!
//! where `q(θ)` is the quaternion of the rotation vector `θ`. The covariance predicts as
//! `P_cc' = F P_cc Fᵀ + G Q Gᵀ` with `F = ∂f/∂x_c`, `G = ∂f/∂(V, Ω)`,
//! `Q = diag((σ_a Δt)² I₃, (σ_α Δt)² I₃)`, and `P_cy' = F P_cy`; feature blocks do not change.

use crate::geometry::Quat;
use crate::geometry::quaternion::{d_product_d_left, d_product_d_right, d_rotation_vector};
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{Matrix4x3, SMatrix, SVector, Vector3};

/// Size of the camera state.
pub const CAMERA_DIM: usize = 13;
/// Offset of `r` (position, world) in the state.
pub const R: usize = 0;
/// Offset of `q` (world_from_camera quaternion `[w, x, y, z]`).
pub const Q: usize = 3;
/// Offset of `v` (linear velocity, world, per second).
pub const V: usize = 7;
/// Offset of `ω` (angular velocity, camera frame, rad/s).
pub const W: usize = 10;

/// The 13-vector camera state.
pub type CameraVector = SVector<f64, CAMERA_DIM>;
/// `F = ∂f/∂x_c`.
pub type MotionJacobian = SMatrix<f64, CAMERA_DIM, CAMERA_DIM>;
/// `G = ∂f/∂(V, Ω)`.
pub type NoiseJacobian = SMatrix<f64, CAMERA_DIM, 6>;

/// The camera state's parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraState {
    /// Position r^W.
    pub position: Vector3<f64>,
    /// Orientation q^WC.
    pub rotation: Quat,
    /// Linear velocity v^W (units per second).
    pub velocity: Vector3<f64>,
    /// Angular velocity ω^C (rad/s, camera frame).
    pub angular_velocity: Vector3<f64>,
}

impl CameraState {
    /// From the first 13 entries of a state vector.
    pub fn from_slice(x: &[f64]) -> Self {
        CameraState {
            position: Vector3::new(x[R], x[R + 1], x[R + 2]),
            rotation: Quat::new(x[Q], x[Q + 1], x[Q + 2], x[Q + 3]),
            velocity: Vector3::new(x[V], x[V + 1], x[V + 2]),
            angular_velocity: Vector3::new(x[W], x[W + 1], x[W + 2]),
        }
    }

    /// As a 13-vector.
    pub fn to_vector(&self) -> CameraVector {
        let mut x = CameraVector::zeros();
        x.fixed_rows_mut::<3>(R).copy_from(&self.position);
        x.fixed_rows_mut::<4>(Q).copy_from(&self.rotation.to_vector());
        x.fixed_rows_mut::<3>(V).copy_from(&self.velocity);
        x.fixed_rows_mut::<3>(W).copy_from(&self.angular_velocity);
        x
    }
}

/// `f(x_c, V, Ω)` for impulses `(V, Ω)` (zero for the prediction itself).
pub fn propagate(c: &CameraState, impulse: &SVector<f64, 6>, dt: f64) -> CameraState {
    let big_v = impulse.fixed_rows::<3>(0).into_owned();
    let big_w = impulse.fixed_rows::<3>(3).into_owned();
    let v = c.velocity + big_v;
    let w = c.angular_velocity + big_w;
    CameraState {
        position: c.position + v * dt,
        rotation: c.rotation * Quat::from_rotation_vector(&(w * dt)),
        velocity: v,
        angular_velocity: w,
    }
}

/// The prediction `f(x_c, 0, 0)` with its Jacobians `F` and `G`.
pub fn predict(c: &CameraState, dt: f64) -> (CameraState, MotionJacobian, NoiseJacobian) {
    let next = propagate(c, &SVector::zeros(), dt);
    let step = Quat::from_rotation_vector(&(c.angular_velocity * dt));
    // ∂q'/∂ω = ∂(q ⊗ s)/∂s · ∂s/∂θ · Δt with s = q(θ), θ = ω Δt.
    let dq_dw: Matrix4x3<f64> = d_product_d_right(c.rotation) * d_rotation_vector(&(c.angular_velocity * dt)) * dt;
    let mut f = MotionJacobian::identity();
    f.fixed_view_mut::<3, 3>(R, V).fill_with_identity();
    f.fixed_view_mut::<3, 3>(R, V).scale_mut(dt);
    f.fixed_view_mut::<4, 4>(Q, Q).copy_from(&d_product_d_left(step));
    f.fixed_view_mut::<4, 3>(Q, W).copy_from(&dq_dw);
    let mut g = NoiseJacobian::zeros();
    g.fixed_view_mut::<3, 3>(R, 0).fill_with_identity();
    g.fixed_view_mut::<3, 3>(R, 0).scale_mut(dt);
    g.fixed_view_mut::<4, 3>(Q, 3).copy_from(&dq_dw);
    g.fixed_view_mut::<3, 3>(V, 0).fill_with_identity();
    g.fixed_view_mut::<3, 3>(W, 3).fill_with_identity();
    (next, f, g)
}

/// `G Q Gᵀ` with `Q = diag((σ_a Δt)² I₃, (σ_α Δt)² I₃)`.
pub fn process_noise(g: &NoiseJacobian, linear_accel_std: f64, angular_accel_std: f64, dt: f64) -> MotionJacobian {
    let mut q = SMatrix::<f64, 6, 6>::zeros();
    let (a, b) = ((linear_accel_std * dt).powi(2), (angular_accel_std * dt).powi(2));
    for i in 0..3 {
        q[(i, i)] = a;
        q[(i + 3, i + 3)] = b;
    }
    g * q * g.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_jacobian, numeric_jacobian};
    use nalgebra::DVector;

    fn camera() -> CameraState {
        CameraState {
            position: Vector3::new(0.5, -1.0, 1.2),
            rotation: Quat::new(0.8, -0.3, 0.4, 0.2).normalized().unwrap(),
            velocity: Vector3::new(0.3, 0.1, -0.05),
            angular_velocity: Vector3::new(0.2, -0.4, 0.3),
        }
    }

    fn as_dvector(c: &CameraState) -> DVector<f64> {
        DVector::from_column_slice(c.to_vector().as_slice())
    }

    #[test]
    fn f_and_g_match_finite_differences() {
        let dt = 1.0 / 30.0;
        for c in [camera(), CameraState { angular_velocity: Vector3::zeros(), ..camera() }] {
            let (_, f, g) = predict(&c, dt);
            let num_f = numeric_jacobian(&as_dvector(&c), |x| {
                as_dvector(&propagate(&CameraState::from_slice(x.as_slice()), &SVector::zeros(), dt))
            });
            assert_jacobian(&f, &num_f, 1e-6);
            let num_g = numeric_jacobian(&DVector::zeros(6), |n| {
                as_dvector(&propagate(&c, &SVector::<f64, 6>::from_column_slice(n.as_slice()), dt))
            });
            assert_jacobian(&g, &num_g, 1e-6);
        }
    }

    #[test]
    fn constant_velocity_moves_and_turns_as_it_should() {
        let c = CameraState {
            position: Vector3::zeros(),
            rotation: Quat::IDENTITY,
            velocity: Vector3::new(3.0, 0.0, 0.0),
            angular_velocity: Vector3::new(0.0, 0.0, core::f64::consts::PI),
        };
        let (next, _, _) = predict(&c, 0.5);
        assert!((next.position - Vector3::new(1.5, 0.0, 0.0)).norm() < 1e-15);
        // Half a second at π rad/s about the camera's z: a quarter turn.
        let x = next.rotation.rotate(&Vector3::x());
        assert!((x - Vector3::y()).norm() < 1e-12, "{x}");
    }

    #[test]
    fn process_noise_is_symmetric_and_scales_with_dt() {
        let (_, _, g) = predict(&camera(), 0.1);
        let q = process_noise(&g, 2.0, 3.0, 0.1);
        assert!((q - q.transpose()).norm() < 1e-18);
        // Velocity variance (σ_a Δt)² = 0.04, position (σ_a Δt²)² = 4e-4.
        assert!((q[(V, V)] - 0.04).abs() < 1e-15);
        assert!((q[(R, R)] - 4e-4).abs() < 1e-15);
        assert!((q[(W, W)] - 0.09).abs() < 1e-15);
    }
}
