//! Lens distortion: `none`, the two-parameter radial model of Civera's code, and the
//! radial-tangential model of OpenCV and Kalibr (`radtan`, ROS's `plumb_bob`).
//!
//! Every method takes the camera's pinhole [`Intrinsics`]: the focal lengths `f = (fx, fy)` and
//! the principal point `c`, pixels.
//!
//! The `civera` model (`undistort_fm.m` / `distort_fm.m` of OpenEKFMonoSLAM) works in millimetres on
//! the sensor: with `d = distorted − c` (pixels) and `r_d = sqrt((dx·d_u)² + (dy·d_v)²)` (mm),
//!
//! ```text
//! undistorted = c + d · (1 + k1 r_d² + k2 r_d⁴)
//! ```
//!
//! Distortion is the inverse: with `r_u` the same radius of the undistorted offset, solve
//! `r_d (1 + k1 r_d² + k2 r_d⁴) = r_u` for `r_d` by Newton's method, then
//! `distorted = c + (undistorted − c) / (1 + k1 r_d² + k2 r_d⁴)`.
//!
//! The `radtan` model goes the other way: it distorts in closed form. It works on normalised
//! coordinates `x = (u − cx)/fx`, `y = (v − cy)/fy` of the undistorted pixel; with `r² = x² + y²`,
//!
//! ```text
//! g   = 1 + k1 r² + k2 r⁴ + k3 r⁶
//! x_d = x g + 2 p1 x y + p2 (r² + 2x²)
//! y_d = y g + p1 (r² + 2y²) + 2 p2 x y
//! distorted = (cx + fx x_d, cy + fy y_d)
//! ```
//!
//! and its Jacobian, with `g' = k1 + 2 k2 r² + 3 k3 r⁴`,
//!
//! ```text
//! ∂x_d/∂x = g + 2x² g' + 2 p1 y + 6 p2 x      ∂x_d/∂y = 2xy g' + 2 p1 x + 2 p2 y
//! ∂y_d/∂x = 2xy g' + 2 p1 x + 2 p2 y          ∂y_d/∂y = g + 2y² g' + 6 p1 y + 2 p2 x
//! ```
//!
//! Undistortion solves `(x_d, y_d)(x, y) = ` the measured normalised point by Newton's method on
//! the 2-D map, from the measured point itself, halving a step that would not reduce the residual,
//! for at most [`MAX_UNDISTORT_ITERATIONS`] steps; its Jacobian is the inverse of the distortion's
//! at the solution. Only the sheet of the map around the optical axis counts: a point is in the
//! model's range when the radial profile `r g(r²)` increases from 0 to its radius (its slope
//! `1 + 3 k1 r² + 5 k2 r⁴ + 7 k3 r⁶` stays positive) and the Jacobian's determinant is positive
//! there. Beyond it, where a real lens with `k1 < 0` folds points from outside the field of view
//! back into the image, neither direction gives a pixel (`None`), as when Newton does not
//! converge.

#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{Matrix2, Vector2};

/// The pinhole part of a camera that the distortion models work with, pixels
/// ([`crate::geometry::Camera::intrinsics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// The focal lengths `(fx, fy)`.
    pub f: Vector2<f64>,
    /// The principal point `(cx, cy)`.
    pub c: Vector2<f64>,
}

impl Intrinsics {
    /// The normalised coordinates `((u − cx)/fx, (v − cy)/fy)` of a pixel.
    fn normalised(&self, pixel: &Vector2<f64>) -> Vector2<f64> {
        (pixel - self.c).component_div(&self.f)
    }
}

/// A lens distortion model. Its methods map pixels, with the camera's [`Intrinsics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distortion {
    /// An ideal pinhole: distorted and undistorted pixels coincide.
    None,
    /// Civera's two-parameter radial model; `k1` (mm⁻²), `k2` (mm⁻⁴), pixel size `dx`, `dy` (mm).
    Civera {
        /// Coefficient of `r_d²` (mm⁻²).
        k1: f64,
        /// Coefficient of `r_d⁴` (mm⁻⁴).
        k2: f64,
        /// Pixel width in mm.
        dx: f64,
        /// Pixel height in mm.
        dy: f64,
    },
    /// OpenCV's radial-tangential model on normalised coordinates (dimensionless coefficients).
    RadialTangential {
        /// Coefficient of `r²`.
        k1: f64,
        /// Coefficient of `r⁴`.
        k2: f64,
        /// First tangential coefficient.
        p1: f64,
        /// Second tangential coefficient.
        p2: f64,
        /// Coefficient of `r⁶` (0 in the four-parameter model).
        k3: f64,
    },
}

/// The inversion stops after this many iterations without converging (a bisection halves the
/// bracket each time: 200 cover any f64 range).
const MAX_NEWTON_ITERATIONS: usize = 200;
/// The bracket of the inversion grows (doubling) at most this many times.
const MAX_BRACKET_DOUBLINGS: usize = 64;
/// The radial-tangential undistortion gives up after this many Newton steps (a real lens's
/// pixels converge in 3 to 6).
pub const MAX_UNDISTORT_ITERATIONS: usize = 50;
/// ... or when this many halvings of a step do not reduce the residual.
const MAX_STEP_HALVINGS: usize = 30;
/// It has converged when the residual, in pixels, is at most this times `1 + ‖distorted − c‖`.
const UNDISTORT_TOLERANCE: f64 = 1e-12;

/// The radial-tangential model's coefficients.
#[derive(Clone, Copy)]
struct RadTan {
    k1: f64,
    k2: f64,
    p1: f64,
    p2: f64,
    k3: f64,
}

impl RadTan {
    /// The distorted normalised point of an undistorted one.
    fn distort(&self, n: &Vector2<f64>) -> Vector2<f64> {
        let (x, y) = (n.x, n.y);
        let r2 = x * x + y * y;
        let g = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        let xy2 = 2.0 * x * y;
        Vector2::new(
            x * g + self.p1 * xy2 + self.p2 * (r2 + 2.0 * x * x),
            y * g + self.p1 * (r2 + 2.0 * y * y) + self.p2 * xy2,
        )
    }

    /// `∂ distorted / ∂ undistorted` in normalised coordinates.
    fn jacobian(&self, n: &Vector2<f64>) -> Matrix2<f64> {
        let (x, y) = (n.x, n.y);
        let r2 = x * x + y * y;
        let g = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        let dg = self.k1 + r2 * (2.0 * self.k2 + 3.0 * r2 * self.k3);
        let off = 2.0 * x * y * dg + 2.0 * self.p1 * x + 2.0 * self.p2 * y;
        Matrix2::new(
            g + 2.0 * x * x * dg + 2.0 * self.p1 * y + 6.0 * self.p2 * x,
            off,
            off,
            g + 2.0 * y * y * dg + 6.0 * self.p1 * y + 2.0 * self.p2 * x,
        )
    }

    /// Whether `r g(r²)` increases on `[0, r]` for `s = r²`: its slope
    /// `σ(t) = 1 + 3 k1 t + 5 k2 t² + 7 k3 t³` (t = r²) is positive on `[0, s]`. σ(0) = 1, so the
    /// minimum is at `s` or where `σ'(t) = 3 k1 + 10 k2 t + 21 k3 t² = 0` inside.
    fn radial_increases_up_to(&self, s: f64) -> bool {
        let (k1, k2, k3) = (self.k1, self.k2, self.k3);
        let slope = |t: f64| 1.0 + t * (3.0 * k1 + t * (5.0 * k2 + 7.0 * t * k3));
        let mut critical = [f64::NAN; 2];
        let (a, b, c) = (21.0 * k3, 10.0 * k2, 3.0 * k1);
        if a == 0.0 {
            if b != 0.0 {
                critical[0] = -c / b;
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let root = disc.sqrt();
                critical = [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)];
            }
        }
        slope(s) > 0.0 && critical.iter().all(|&t| !(t > 0.0 && t < s) || slope(t) > 0.0)
    }

    /// Whether a normalised undistorted point is in the model's range (the module's doc).
    fn in_range(&self, n: &Vector2<f64>) -> bool {
        n.x.is_finite()
            && n.y.is_finite()
            && self.radial_increases_up_to(n.norm_squared())
            && self.jacobian(n).determinant() > 0.0
    }

    /// The undistorted normalised point of a distorted one, by Newton's method (the module's doc);
    /// `scale` turns a normalised residual into pixels (`f`), `tolerance` is in pixels.
    fn undistort(&self, target: &Vector2<f64>, scale: &Vector2<f64>, tolerance: f64) -> Option<Vector2<f64>> {
        if !(target.x.is_finite() && target.y.is_finite()) {
            return None;
        }
        let pixels = |r: Vector2<f64>| r.component_mul(scale).norm();
        let mut n = *target;
        let mut residual = self.distort(&n) - target;
        for _ in 0..MAX_UNDISTORT_ITERATIONS {
            let error = pixels(residual);
            if error <= tolerance {
                return self.in_range(&n).then_some(n);
            }
            let step = self.jacobian(&n).try_inverse()? * residual;
            let mut t = 1.0;
            let mut halvings = 0;
            loop {
                let next = n - step * t;
                let r = self.distort(&next) - target;
                if pixels(r) < error {
                    (n, residual) = (next, r);
                    break;
                }
                if halvings == MAX_STEP_HALVINGS {
                    return None;
                }
                t *= 0.5;
                halvings += 1;
            }
        }
        None
    }
}

impl Distortion {
    /// The undistorted pixel of a distorted one: closed form for `civera`, Newton's method for
    /// `radtan`, which gives `None` when it does not converge or converges outside the model's
    /// range (the module's doc).
    pub fn undistort(&self, k: &Intrinsics, distorted: &Vector2<f64>) -> Option<Vector2<f64>> {
        match *self {
            Distortion::None => Some(*distorted),
            Distortion::Civera { k1, k2, dx, dy } => {
                let d = distorted - k.c;
                let s = (dx * d.x).powi(2) + (dy * d.y).powi(2);
                Some(k.c + d * (1.0 + k1 * s + k2 * s * s))
            }
            Distortion::RadialTangential { k1, k2, p1, p2, k3 } => {
                let model = RadTan { k1, k2, p1, p2, k3 };
                let target = k.normalised(distorted);
                let tolerance = UNDISTORT_TOLERANCE * (1.0 + (distorted - k.c).norm());
                let n = model.undistort(&target, &k.f, tolerance)?;
                // As an offset from the measured pixel: exactly it when nothing moves.
                Some(distorted + (n - target).component_mul(&k.f))
            }
        }
    }

    /// [`Distortion::undistort`] and `∂ undistorted / ∂ distorted` at the distorted pixel.
    pub fn undistort_with_jacobian(
        &self,
        k: &Intrinsics,
        distorted: &Vector2<f64>,
    ) -> Option<(Vector2<f64>, Matrix2<f64>)> {
        match *self {
            Distortion::None | Distortion::Civera { .. } => {
                Some((self.undistort(k, distorted)?, self.closed_form_undistort_jacobian(k, distorted)))
            }
            Distortion::RadialTangential { .. } => {
                let undistorted = self.undistort(k, distorted)?;
                let (_, j) = self.distort_with_jacobian(k, &undistorted)?;
                Some((undistorted, j.try_inverse()?))
            }
        }
    }

    /// `∂ undistorted / ∂ distorted` of the closed-form models (`none`, `civera`).
    fn closed_form_undistort_jacobian(&self, k: &Intrinsics, distorted: &Vector2<f64>) -> Matrix2<f64> {
        match *self {
            Distortion::Civera { k1, k2, dx, dy } => {
                let d = distorted - k.c;
                let s = (dx * d.x).powi(2) + (dy * d.y).powi(2);
                let g = 1.0 + k1 * s + k2 * s * s;
                let dg_ds = k1 + 2.0 * k2 * s;
                // ∂s/∂d = (2 dx² d_u, 2 dy² d_v).
                let ds = Vector2::new(2.0 * dx * dx * d.x, 2.0 * dy * dy * d.y);
                Matrix2::identity() * g + d * (ds.transpose() * dg_ds)
            }
            _ => Matrix2::identity(),
        }
    }

    /// The distorted pixel of an undistorted one, or `None` where the model cannot be inverted
    /// (`civera`: the radial map stops increasing) or is out of its range (`radtan`: the module's
    /// doc) — far outside any real lens's field of view.
    pub fn distort(&self, k: &Intrinsics, undistorted: &Vector2<f64>) -> Option<Vector2<f64>> {
        match *self {
            Distortion::None => Some(*undistorted),
            Distortion::Civera { k1, k2, dx, dy } => {
                let c = &k.c;
                let d = undistorted - c;
                let r_u = ((dx * d.x).powi(2) + (dy * d.y).powi(2)).sqrt();
                if r_u == 0.0 {
                    return Some(*undistorted);
                }
                let f = |r: f64| r * (1.0 + k1 * r * r + k2 * r.powi(4)) - r_u;
                let df = |r: f64| 1.0 + 3.0 * k1 * r * r + 5.0 * k2 * r.powi(4);
                // Bracket the root: f(0) = −r_u < 0; grow `hi` until f(hi) ≥ 0, on the increasing
                // branch (a slope ≤ 0 on the way: the map folds before reaching r_u).
                let (mut lo, mut hi) = (0.0, r_u);
                let mut grown = 0;
                while !(f(hi) >= 0.0) {
                    if !(df(hi) > 0.0) || grown == MAX_BRACKET_DOUBLINGS {
                        return None;
                    }
                    (lo, hi) = (hi, 2.0 * hi);
                    grown += 1;
                }
                // Newton's method kept inside the bracket (a bisection when a step would leave it),
                // so that it converges however far r_u is from the root (a large k2, say).
                let mut r = hi;
                let mut converged = false;
                for _ in 0..MAX_NEWTON_ITERATIONS {
                    let (value, slope) = (f(r), df(r));
                    if value == 0.0 {
                        converged = true;
                        break;
                    }
                    if value < 0.0 {
                        lo = r;
                    } else {
                        hi = r;
                    }
                    let newton = r - value / slope;
                    let next = if slope > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
                    let step = (next - r).abs();
                    r = next;
                    if step <= 1e-15 * r || hi - lo <= 1e-15 * hi {
                        converged = true;
                        break;
                    }
                }
                // The root must lie on the increasing branch, where the inverse is unique.
                if !converged || !(r > 0.0) || !(df(r) > 0.0) {
                    return None;
                }
                let g = 1.0 + k1 * r * r + k2 * r.powi(4);
                Some(c + d / g)
            }
            Distortion::RadialTangential { k1, k2, p1, p2, k3 } => {
                let model = RadTan { k1, k2, p1, p2, k3 };
                let n = k.normalised(undistorted);
                if !model.in_range(&n) {
                    return None;
                }
                // As an offset from the undistorted pixel: exactly it when nothing moves.
                Some(undistorted + (model.distort(&n) - n).component_mul(&k.f))
            }
        }
    }

    /// `∂ distorted / ∂ undistorted` at an undistorted pixel: the inverse of the undistortion
    /// Jacobian at the distorted point (`civera`), the closed form (`radtan`). `None` where
    /// [`Distortion::distort`] is.
    pub fn distort_with_jacobian(
        &self,
        k: &Intrinsics,
        undistorted: &Vector2<f64>,
    ) -> Option<(Vector2<f64>, Matrix2<f64>)> {
        match *self {
            Distortion::None | Distortion::Civera { .. } => {
                let distorted = self.distort(k, undistorted)?;
                let j = self.closed_form_undistort_jacobian(k, &distorted).try_inverse()?;
                Some((distorted, j))
            }
            Distortion::RadialTangential { k1, k2, p1, p2, k3 } => {
                let model = RadTan { k1, k2, p1, p2, k3 };
                let distorted = self.distort(k, undistorted)?;
                let j = model.jacobian(&k.normalised(undistorted));
                // In pixels: diag(f) J diag(1/f).
                let j = Matrix2::from_fn(|r, c| k.f[r] * j[(r, c)] / k.f[c]);
                Some((distorted, j))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_jacobian, numeric_jacobian};
    use nalgebra::DVector;

    fn intrinsics(fx: f64, fy: f64, cx: f64, cy: f64) -> Intrinsics {
        Intrinsics { f: Vector2::new(fx, fy), c: Vector2::new(cx, cy) }
    }

    /// The calibration of the s3 robot camera (`data/s3/camera.json`).
    fn s3() -> (Distortion, Intrinsics) {
        (
            Distortion::Civera { k1: -7.613e-3, k2: 9.388e-4, dx: 0.00702161875, dy: 0.007027222916667 },
            intrinsics(525.060_143_149_240_4, 524.245_488_213_640_2, 308.649_343_121_753_36, 236.536_005_491_807_3),
        )
    }

    /// The camera of Civera's own sequences: 320×240, strong barrel distortion.
    fn civera_sequence() -> (Distortion, Intrinsics) {
        (Distortion::Civera { k1: 0.06333, k2: 0.0139, dx: 0.0112, dy: 0.0112 }, intrinsics(194.0, 194.0, 160.2, 128.9))
    }

    /// EuRoC MAV's cam0 (Kalibr's `radtan`): 752×480.
    fn euroc() -> (Distortion, Intrinsics) {
        (
            Distortion::RadialTangential {
                k1: -0.28340811,
                k2: 0.07395907,
                p1: 0.00019359,
                p2: 1.76187114e-05,
                k3: 0.0,
            },
            intrinsics(458.654, 457.296, 367.215, 248.375),
        )
    }

    /// A radial-tangential lens with every coefficient at work (k3 and strong tangential terms),
    /// 640×480.
    fn radtan_strong() -> (Distortion, Intrinsics) {
        (
            Distortion::RadialTangential { k1: 0.1, k2: -0.05, p1: 0.01, p2: -0.02, k3: 0.02 },
            intrinsics(500.0, 480.0, 330.0, 235.0),
        )
    }

    #[test]
    fn distort_inverts_undistort_over_the_image() {
        for ((model, k), (w, h)) in [
            (s3(), (640.0, 480.0)),
            (civera_sequence(), (320.0, 240.0)),
            (euroc(), (752.0, 480.0)),
            (radtan_strong(), (640.0, 480.0)),
        ] {
            let mut worst = 0.0f64;
            for i in 0..=32 {
                for j in 0..=24 {
                    let p = Vector2::new(w * i as f64 / 32.0, h * j as f64 / 24.0);
                    let u = model.undistort(&k, &p).expect("inside the image the model inverts");
                    let back = model.distort(&k, &u).expect("inside the image the model inverts");
                    worst = worst.max((back - p).norm());
                }
            }
            assert!(worst < 1e-9, "{model:?}: worst round-trip error {worst} px");
        }
    }

    #[test]
    fn no_distortion_is_the_identity() {
        let k = intrinsics(500.0, 480.0, 320.0, 240.0);
        let p = Vector2::new(12.5, 400.0);
        assert_eq!(Distortion::None.undistort(&k, &p), Some(p));
        assert_eq!(Distortion::None.distort(&k, &p), Some(p));
        assert_eq!(Distortion::None.undistort_with_jacobian(&k, &p), Some((p, Matrix2::identity())));
        assert_eq!(Distortion::None.distort_with_jacobian(&k, &p), Some((p, Matrix2::identity())));
    }

    #[test]
    fn radtan_with_zero_coefficients_is_no_distortion() {
        let zero = Distortion::RadialTangential { k1: 0.0, k2: 0.0, p1: 0.0, p2: 0.0, k3: 0.0 };
        let k = intrinsics(458.654, 457.296, 367.215, 248.375);
        for p in [Vector2::new(12.5, 400.0), Vector2::new(367.215, 248.375), Vector2::new(-300.0, 1e4)] {
            assert_eq!(zero.undistort(&k, &p), Distortion::None.undistort(&k, &p));
            assert_eq!(zero.distort(&k, &p), Distortion::None.distort(&k, &p));
            assert_eq!(zero.undistort_with_jacobian(&k, &p), Distortion::None.undistort_with_jacobian(&k, &p));
            assert_eq!(zero.distort_with_jacobian(&k, &p), Distortion::None.distort_with_jacobian(&k, &p));
        }
    }

    #[test]
    fn radtan_distorts_a_point_as_computed_by_hand() {
        // EuRoC cam0, the undistorted normalised point (0.5, −0.25), pixel (596.542, 134.051):
        // r² = 0.3125, g = 1 − 0.28340811·0.3125 + 0.07395907·0.3125² = 0.918657531055;
        // x_d = 0.5 g + 2 p1 (0.5)(−0.25) + p2 (0.3125 + 0.5)
        //     = 0.459328765527 − 0.0000483975 + 0.0000143152 = 0.459294683230;
        // y_d = −0.25 g + p1 (0.3125 + 0.125) + 2 p2 (0.5)(−0.25)
        //     = −0.229664382764 + 0.0000846956 − 0.0000044047 = −0.229584091817;
        // u_d = 367.215 + 458.654 x_d = 577.872344, v_d = 248.375 + 457.296 y_d = 143.387113.
        let (model, k) = euroc();
        let undistorted = Vector2::new(367.215 + 458.654 * 0.5, 248.375 - 457.296 * 0.25);
        let d = model.distort(&k, &undistorted).unwrap();
        assert!((d - Vector2::new(577.872344, 143.387113)).norm() < 1e-6, "{d}");
        let back = model.undistort(&k, &d).unwrap();
        assert!((back - undistorted).norm() < 1e-9, "{back}");
    }

    #[test]
    fn jacobians_match_finite_differences() {
        for (model, k) in [s3(), civera_sequence(), euroc(), radtan_strong()] {
            let c = k.c;
            for p in [
                Vector2::new(10.0, 20.0),
                Vector2::new(200.0, 100.0),
                Vector2::new(600.0, 470.0),
                c + Vector2::new(1e-3, 0.0),
            ] {
                let num_u = numeric_jacobian(&DVector::from_column_slice(p.as_slice()), |v| {
                    DVector::from_column_slice(model.undistort(&k, &Vector2::new(v[0], v[1])).unwrap().as_slice())
                });
                let (u, ju) = model.undistort_with_jacobian(&k, &p).unwrap();
                assert_eq!(Some(u), model.undistort(&k, &p));
                assert_jacobian(&ju, &num_u, 1e-6);
                let num_d = numeric_jacobian(&DVector::from_column_slice(p.as_slice()), |v| {
                    DVector::from_column_slice(model.distort(&k, &Vector2::new(v[0], v[1])).unwrap().as_slice())
                });
                let (d, jd) = model.distort_with_jacobian(&k, &p).unwrap();
                assert_eq!(Some(d), model.distort(&k, &p));
                assert_jacobian(&jd, &num_d, 1e-6);
            }
        }
    }

    #[test]
    fn distortion_moves_points_radially_by_the_model() {
        // Barrel distortion (k1 > 0 in this convention): undistorting pushes pixels outwards.
        let (model, k) = civera_sequence();
        let p = Vector2::new(300.0, 200.0);
        let u = model.undistort(&k, &p).unwrap();
        let (d0, d1) = (p - k.c, u - k.c);
        assert!(d1.norm() > d0.norm());
        assert!((d0.normalize() - d1.normalize()).norm() < 1e-12);
        // EuRoC's barrel distortion has k1 < 0 in OpenCV's: the same outward push.
        let (model, k) = euroc();
        let p = Vector2::new(700.0, 450.0);
        assert!((model.undistort(&k, &p).unwrap() - k.c).norm() > (p - k.c).norm());
    }

    #[test]
    fn distort_inverts_a_strong_model_over_the_whole_image() {
        // k2 this large passes the check (the map increases everywhere) and puts the undistorted
        // corners 10⁸ px out: plain Newton from r_u needed more than 50 steps there and gave up.
        let model = Distortion::Civera { k1: 0.0, k2: 1e3, dx: 0.01, dy: 0.01 };
        let k = intrinsics(500.0, 500.0, 320.0, 240.0);
        for &(u, v) in &[(0.0, 0.0), (640.0, 480.0), (320.0, 0.0), (330.0, 250.0), (100.0, 400.0)] {
            let d = Vector2::new(u, v);
            let und = model.undistort(&k, &d).unwrap();
            let back = model.distort(&k, &und).unwrap_or_else(|| panic!("({u}, {v}) → {und:?} did not invert"));
            assert!((back - d).norm() < 1e-6 * (1.0 + (d - k.c).norm()), "({u}, {v}): {back:?}");
        }
    }

    #[test]
    fn distort_refuses_where_the_model_folds() {
        // With k1 < 0 the radial map r(1 + k1 r²) peaks at r = 1/sqrt(−3 k1) and cannot be inverted
        // beyond its maximum value.
        let model = Distortion::Civera { k1: -0.1, k2: 0.0, dx: 0.01, dy: 0.01 };
        let k = intrinsics(500.0, 500.0, 0.0, 0.0);
        // r_u = 10 mm = 1000 px is beyond the maximum (≈ 1.217 mm).
        assert_eq!(model.distort(&k, &Vector2::new(1000.0, 0.0)), None);
        assert!(model.distort(&k, &Vector2::new(50.0, 0.0)).is_some());
    }

    #[test]
    fn radtan_refuses_beyond_its_fold_both_ways() {
        // r (1 − r²) peaks at r = 1/√3 ≈ 0.577 (normalised), at 0.385: a point at r = 0.8
        // distorts to 0.288, back inside, so it is out of range; a distorted radius of 0.5 has no
        // undistorted point at all.
        let model = Distortion::RadialTangential { k1: -1.0, k2: 0.0, p1: 0.0, p2: 0.0, k3: 0.0 };
        let k = intrinsics(100.0, 100.0, 0.0, 0.0);
        assert_eq!(model.distort(&k, &Vector2::new(80.0, 0.0)), None);
        assert_eq!(model.distort_with_jacobian(&k, &Vector2::new(0.0, -80.0)), None);
        assert_eq!(model.undistort(&k, &Vector2::new(0.0, 50.0)), None);
        assert_eq!(model.undistort_with_jacobian(&k, &Vector2::new(50.0, 0.0)), None);
        // Inside the fold both directions work: 0.3 (1 − 0.09) = 0.273.
        let d = model.distort(&k, &Vector2::new(30.0, 0.0)).unwrap();
        assert!((d - Vector2::new(27.3, 0.0)).norm() < 1e-12, "{d}");
        assert!((model.undistort(&k, &d).unwrap() - Vector2::new(30.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn radtan_undistortion_gives_up_on_what_it_cannot_solve() {
        let (model, k) = euroc();
        assert_eq!(model.undistort(&k, &Vector2::new(f64::NAN, 0.0)), None);
        assert_eq!(model.undistort(&k, &Vector2::new(f64::INFINITY, 0.0)), None);
        // Far outside the image, whatever it returns is a true inverse.
        for p in [Vector2::new(1e4, -3e3), Vector2::new(1e9, 1e9), Vector2::new(-1e15, 0.0)] {
            if let Some(u) = model.undistort(&k, &p) {
                let back = model.distort(&k, &u).unwrap();
                assert!((back - p).norm() < 1e-9 * (1.0 + p.norm()), "{p} → {u} → {back}");
            }
        }
    }
}
