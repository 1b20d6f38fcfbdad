//! The directions that monocular measurements cannot see, and keeping the filter from learning
//! along them (`filter.linearization = "observability_constrained"`).
//!
//! A camera that only sees pixels cannot tell the world from the same world scaled about a point,
//! rotated about it, or shifted: every `h` is unchanged along the 7 directions
//!
//! ```text
//! scale s:      r − c, 0, v, 0;            anchor x − c, θ 0, φ 0, ρ −ρ;   XYZ p − c
//! rotation δθ:  [δθ]×(r − c), ½[−q_vᵀ; q_w I − [q_v]×] δθ, [δθ]× v, 0;
//!               anchor [δθ]×(x − c), (θ, φ) of m turned by δθ, ρ 0;        XYZ [δθ]×(p − c)
//! translation:  I on r, anchors and XYZ points
//! ```
//!
//! (`c` the gauge origin: the camera's initial position). The EKF's `H`, evaluated at the current
//! estimate, annihilates these directions *at that estimate*; but each update moves the estimate,
//! and the next `H` annihilates the directions at the new one. Over many steps the covariance
//! gains information along every one of them: the EKF's spurious information, which makes
//! monocular EKF SLAM overconfident in its scale and heading (Julier & Uhlmann 2001; Huang,
//! Mourikis & Roumeliotis, IJRR 2010). The translation directions do not depend on the estimate,
//! so they stay unobservable in the standard EKF too; scale and rotation do not.
//!
//! The observability-constrained filter keeps, with the covariance, the basis `N` (n × 4: scale
//! and rotation) of the directions the covariance was last told are unobservable, carried through
//! every operation on `P` by that operation's own Jacobian (prediction `F`, augmentation `J_c`,
//! conversion, deletion, the normalisation of `q`). Before each update it recomputes the basis
//! `N*` at the current estimate and transports the covariance onto it:
//!
//! ```text
//! T = I + (N* − N)(NᵀN)⁻¹Nᵀ,   P ← T P Tᵀ,   N ← N*     (so that T N = N*)
//! ```
//!
//! In information form `Y ← T⁻ᵀ Y T⁻¹`, so `N*ᵀ Y N* = Nᵀ Y N`: the information along the
//! unobservable directions is carried over unchanged, and the update with `H(x̂)`, for which
//! `H N* = 0`, adds none. What the filter knows of the scale and heading is then only what its
//! priors (`v⁰`, `ρ₀`, the start pose) and the motion model gave it, which is the truth of
//! monocular SLAM. This is the idea of the OC-EKF (Huang et al. 2010) and of OC-VINS (Hesch et
//! al., T-RO 2014), who modify `Φ` so that it maps the old basis onto the new one; `T` is such a
//! modification, applied once per step. Written from the papers' reasoning, not their code.

use super::inverse_depth::direction_derivatives;
use super::measurement::Parametrization;
use super::motion::{CAMERA_DIM, Q, R, V};
use super::state::State;
use crate::linalg::{Operand, Scratch, Shape, sub_abt};
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Columns of the basis: the scale, then the rotations about x, y and z.
pub const DIRECTIONS: usize = 4;

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The basis of the scale and rotation directions at the state's mean, about the gauge origin `c`
/// (n × [`DIRECTIONS`]).
pub fn unobservable_directions(state: &State, c: &Vector3<f64>) -> DMatrix<f64> {
    let n = state.dim();
    let x = state.x.as_slice();
    let mut basis = DMatrix::zeros(n, DIRECTIONS);
    let point = |o: usize| Vector3::new(x[o], x[o + 1], x[o + 2]);
    // Writes the scale and rotation columns of a 3-vector block at `o` holding `d` (a point
    // less the gauge origin, or the velocity): both scale and turn.
    let put_point = |basis: &mut DMatrix<f64>, o: usize, d: &Vector3<f64>| {
        basis.fixed_view_mut::<3, 1>(o, 0).copy_from(d);
        basis.fixed_view_mut::<3, 3>(o, 1).copy_from(&(-skew(d)));
    };
    put_point(&mut basis, R, &(point(R) - c));
    put_point(&mut basis, V, &point(V));
    let (w, qv) = (x[Q], Vector3::new(x[Q + 1], x[Q + 2], x[Q + 3]));
    for i in 0..3 {
        basis[(Q, 1 + i)] = -0.5 * qv[i];
    }
    let lower = (Matrix3::identity() * w - skew(&qv)) * 0.5;
    basis.fixed_view_mut::<3, 3>(Q + 1, 1).copy_from(&lower);
    for f in state.features() {
        let o = f.offset;
        put_point(&mut basis, o, &(point(o) - c));
        if f.kind == Parametrization::InverseDepth {
            let (theta, phi) = (x[o + 3], x[o + 4]);
            let m = super::inverse_depth::direction(theta, phi);
            let (dm_dtheta, dm_dphi) = direction_derivatives(theta, phi);
            // dm = δθ × m = −[m]× δθ, split over ∂m/∂θ and ∂m/∂φ (orthogonal, of norms cos φ and 1).
            let dm = -skew(&m);
            let cos2 = dm_dtheta.norm_squared();
            for i in 0..3 {
                let col = dm.column(i);
                basis[(o + 3, 1 + i)] = if cos2 > 0.0 { dm_dtheta.dot(&col) / cos2 } else { 0.0 };
                basis[(o + 4, 1 + i)] = dm_dphi.dot(&col);
            }
            basis[(o + 5, 0)] = -x[o + 5];
        }
    }
    basis
}

/// `P ← T P Tᵀ` with `T = I + (to − from)(fromᵀ from)⁻¹ fromᵀ`, which maps `from` onto `to`.
/// Columns of `from` too short to carry a direction (below `1e-9` of the longest, or all zero,
/// as the scale of a camera at rest at the origin before any feature) are left out: the
/// covariance is then not transported along them. Nothing is done when `to` equals `from` (the
/// mean has not moved since the last transport). Returns whether anything was done.
pub fn transport(p: &mut DMatrix<f64>, from: &DMatrix<f64>, to: &DMatrix<f64>) -> bool {
    if from == to {
        return false;
    }
    let norms: Vec<f64> = from.column_iter().map(|c| c.norm()).collect();
    let longest = norms.iter().cloned().fold(0.0, f64::max);
    let keep: Vec<usize> = (0..from.ncols()).filter(|&j| norms[j] > 1e-9 * longest && norms[j] > 0.0).collect();
    if keep.is_empty() {
        return false;
    }
    let from = from.select_columns(&keep);
    let to = to.select_columns(&keep);
    let Some(gram_inv) = (from.transpose() * &from).try_inverse() else {
        return false;
    };
    let u = &to - &from; // n × k
    let w = &from * gram_inv; // n × k, T = I + u wᵀ
    let a = &*p * &w; // P w
    let b = w.transpose() * &a; // wᵀ P w
    // T P Tᵀ = P + u aᵀ + a uᵀ + u b uᵀ = P + u hᵀ + h uᵀ with h = a + u b/2 (b symmetric): one
    // symmetric rank-2k pass of the update's kernel, P − [−u, −h] [h, u]ᵀ on the upper triangle.
    let h = &a + &u * (&b * 0.5);
    let (n, k) = (p.nrows(), u.ncols());
    let mut left = DMatrix::zeros(n, 2 * k);
    let mut right = DMatrix::zeros(n, 2 * k);
    left.columns_mut(0, k).copy_from(&(-&u));
    left.columns_mut(k, k).copy_from(&(-&h));
    right.columns_mut(0, k).copy_from(&h);
    right.columns_mut(k, k).copy_from(&u);
    let left = Operand { data: left.as_slice(), ld: n, rows: n };
    let right = Operand { data: right.as_slice(), ld: n, rows: n };
    sub_abt(p.as_mut_slice(), n, left, right, 2 * k, Shape::UpperMirrored, &mut Scratch::default());
    true
}

/// The rows of the basis for the camera's 13 entries after the prediction `F`.
pub fn predict_rows(basis: &mut DMatrix<f64>, f: &super::motion::MotionJacobian) {
    let rows = f * basis.rows(0, CAMERA_DIM);
    basis.rows_mut(0, CAMERA_DIM).copy_from(&rows);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ekf::inverse_depth::initialise;
    use crate::ekf::measurement;
    use crate::ekf::motion::{CameraState, MotionJacobian};
    use crate::ekf::state::Fate;
    use crate::geometry::{Camera, Quat};
    use nalgebra::{DVector, Vector2};

    fn camera() -> Camera {
        Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0)
    }

    /// A state with the camera away from the origin, moving and turned, three inverse-depth
    /// features (one converted to XYZ) seen from two places.
    fn state() -> State {
        let c = CameraState {
            position: Vector3::new(0.3, -0.2, 0.1),
            rotation: Quat::from_rotation_vector(&Vector3::new(0.1, -0.3, 0.05)),
            velocity: Vector3::new(0.5, 0.1, -0.2),
            angular_velocity: Vector3::new(0.05, 0.2, -0.1),
        };
        let mut s = State::new(&c, &(MotionJacobian::identity() * 1e-3));
        s.track_unobservable_directions();
        let cam = camera();
        let add = |s: &mut State, ids: [u32; 2]| {
            let c = s.camera();
            let new: Vec<_> = ids
                .iter()
                .zip([(100.0, 200.0), (400.0, 350.0)])
                .map(|(&id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), 0.3).unwrap()))
                .collect();
            s.add_features(&new, 1.0, &crate::ekf::state::DepthPrior::Independent { variance: 0.25 }, 0);
        };
        add(&mut s, [1, 2]);
        for _ in 0..5 {
            s.predict(1.0 / 30.0, 1.0, 1.0);
        }
        add(&mut s, [3, 4]);
        s.restructure(&[Fate::Keep, Fate::Convert, Fate::Delete, Fate::Keep]);
        s
    }

    /// Every feature's pixel, as a function of the whole state.
    fn pixels(s: &State, x: &DVector<f64>) -> DVector<f64> {
        let c = CameraState::from_slice(&x.as_slice()[..CAMERA_DIM]);
        let q = c.rotation.normalized().unwrap();
        let mut out = Vec::new();
        for f in s.features() {
            let y = &x.as_slice()[f.offset..f.offset + f.kind.dim()];
            let p = measurement::predict(&camera(), f.kind, y, &c.position, q).unwrap();
            out.extend_from_slice(p.pixel.as_slice());
        }
        DVector::from_vec(out)
    }

    #[test]
    fn no_pixel_moves_along_the_unobservable_directions() {
        let s = state();
        let basis = unobservable_directions(&s, &Vector3::new(0.3, -0.2, 0.1));
        for k in 0..DIRECTIONS {
            let h = 1e-6;
            let d = basis.column(k).into_owned();
            let plus = pixels(&s, &(&s.x + &d * h));
            let minus = pixels(&s, &(&s.x - &d * h));
            let rate = (plus - minus) / (2.0 * h);
            assert!(rate.amax() < 1e-5, "direction {k}: pixels move at {} px per unit", rate.amax());
            assert!(d.norm() > 0.1, "direction {k} is not degenerate here");
        }
    }

    #[test]
    fn the_carried_basis_follows_every_operation_on_the_state() {
        // With no update in between, the basis carried through the prediction, the augmentation,
        // the conversion and the deletion is the basis at the mean: exactly for the rotations,
        // and for the scale on the camera (a new feature's ρ prior does not scale: the carried
        // scale has 0 in its ρ, where the mean's has −ρ₀; what it converts to inherits that).
        let mut s = state();
        let carried = s.unobservable_basis().unwrap().clone();
        let at_mean = unobservable_directions(&s, &Vector3::new(0.3, -0.2, 0.1));
        let rotations = (carried.columns(1, 3) - at_mean.columns(1, 3)).amax();
        assert!(rotations < 1e-9, "carried rotations off by {rotations}");
        let scale = (carried.view((0, 0), (CAMERA_DIM, 1)) - at_mean.view((0, 0), (CAMERA_DIM, 1))).amax();
        assert!(scale < 1e-9, "carried scale off by {scale} on the camera");
        let anchor = s.features()[0].offset;
        let rho_row = (carried[(anchor + 5, 0)], at_mean[(anchor + 5, 0)]);
        assert!(rho_row.0 == 0.0 && (rho_row.1 + 0.3).abs() < 1e-12, "{rho_row:?}");
        // The transport then maps the carried basis onto the one at the mean: T N = N*.
        let p0 = s.p.clone();
        s.constrain_observability();
        let now = s.unobservable_basis().unwrap();
        assert!((now - &at_mean).amax() < 1e-12);
        assert!(((&s.p - s.p.transpose()).amax()) == 0.0, "P stays exactly symmetric");
        assert!((&s.p - p0).amax() > 0.0, "the new features' ρ moved the basis");
    }

    #[test]
    fn with_depth_priors_relative_to_the_map_the_carried_basis_is_the_basis_at_the_mean() {
        // The first features share one scene depth (ρ rows −ρ₀), later ones take the map's mean
        // inverse distance (ρ rows gᵀN): through the prediction, the augmentation, the
        // conversion and the deletion the carried basis stays the one at the mean, scale
        // included, so the transport has nothing to move before the first update.
        use crate::ekf::state::DepthPrior;
        let cam = camera();
        let c0 = CameraState {
            position: Vector3::new(0.3, -0.2, 0.1),
            rotation: Quat::from_rotation_vector(&Vector3::new(0.1, -0.3, 0.05)),
            velocity: Vector3::new(0.5, 0.1, -0.2),
            angular_velocity: Vector3::new(0.05, 0.2, -0.1),
        };
        let mut s = State::new(&c0, &(MotionJacobian::identity() * 1e-3));
        s.track_unobservable_directions();
        let pixels = [(100.0, 200.0), (400.0, 350.0), (250.0, 100.0)];
        let add = |s: &mut State, ids: [u32; 3], prior: Option<DepthPrior>| {
            let c = s.camera();
            let (rho, prior) = match prior {
                Some(p) => (0.3, p),
                None => {
                    let (mean, gradient) = s.mean_inverse_distance(&[0, 1]).unwrap();
                    (mean, DepthPrior::Relative { variance: 0.25 * mean * mean, gradient })
                }
            };
            let new: Vec<_> = ids
                .iter()
                .zip(pixels)
                .map(|(&id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), rho).unwrap()))
                .collect();
            s.add_features(&new, 1.0, &prior, 0);
        };
        add(&mut s, [1, 2, 3], Some(DepthPrior::Shared { variance: 0.0225, shared_variance: 0.25 }));
        for _ in 0..5 {
            s.predict(1.0 / 30.0, 1.0, 1.0);
        }
        let origin = Vector3::new(0.3, -0.2, 0.1);
        let off = (s.unobservable_basis().unwrap() - unobservable_directions(&s, &origin)).amax();
        assert!(off < 1e-9, "the shared prior's basis is off by {off}");
        let rho = s.features()[1].offset + 5;
        s.x[rho] = 0.5; // the map learnt a depth
        s.constrain_observability();
        add(&mut s, [4, 5, 6], None);
        s.restructure(&[Fate::Keep, Fate::Convert, Fate::Delete, Fate::Keep, Fate::Keep, Fate::Keep]);
        let carried = s.unobservable_basis().unwrap().clone();
        let at_mean = unobservable_directions(&s, &origin);
        assert!((&carried - &at_mean).amax() < 1e-9, "carried basis off by {}", (&carried - &at_mean).amax());
        let p0 = s.p.clone();
        s.constrain_observability();
        assert!((&s.p - p0).amax() < 1e-9 * s.p.amax(), "the transport moved P");
    }

    #[test]
    fn the_transport_keeps_the_information_along_the_directions() {
        // For a positive definite P: N*ᵀ (T P Tᵀ)⁻¹ N* = Nᵀ P⁻¹ N.
        let n = 8;
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4);
        let p0 = &a * a.transpose() + DMatrix::identity(n, n) * 0.5;
        let from = DMatrix::from_fn(n, 2, |i, j| ((i + 2 * j) % 5) as f64 - 1.5);
        let to = &from + DMatrix::from_fn(n, 2, |i, j| 0.1 * ((i * j) % 3) as f64);
        let mut p = p0.clone();
        assert!(!transport(&mut p, &from, &from), "directions that did not move change nothing");
        assert_eq!(p, p0);
        assert!(transport(&mut p, &from, &to));
        let before = from.transpose() * p0.clone().try_inverse().unwrap() * &from;
        let after = to.transpose() * p.clone().try_inverse().unwrap() * &to;
        assert!((before - after).amax() < 1e-9);
    }
}
