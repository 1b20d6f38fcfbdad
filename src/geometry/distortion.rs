//! Radial lens distortion: `none`, and the two-parameter model of Civera's code.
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

use nalgebra::{Matrix2, Vector2};

/// A lens distortion model. Pixel coordinates are relative to the principal point `c` given with
/// each call.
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
}

/// The inversion stops after this many iterations without converging (a bisection halves the
/// bracket each time: 200 cover any f64 range).
const MAX_NEWTON_ITERATIONS: usize = 200;
/// The bracket of the inversion grows (doubling) at most this many times.
const MAX_BRACKET_DOUBLINGS: usize = 64;

impl Distortion {
    /// The undistorted pixel of a distorted one (closed form for both models).
    pub fn undistort(&self, c: &Vector2<f64>, distorted: &Vector2<f64>) -> Vector2<f64> {
        match *self {
            Distortion::None => *distorted,
            Distortion::Civera { k1, k2, dx, dy } => {
                let d = distorted - c;
                let s = (dx * d.x).powi(2) + (dy * d.y).powi(2);
                c + d * (1.0 + k1 * s + k2 * s * s)
            }
        }
    }

    /// `∂ undistorted / ∂ distorted` at a distorted pixel.
    pub fn undistort_jacobian(&self, c: &Vector2<f64>, distorted: &Vector2<f64>) -> Matrix2<f64> {
        match *self {
            Distortion::None => Matrix2::identity(),
            Distortion::Civera { k1, k2, dx, dy } => {
                let d = distorted - c;
                let s = (dx * d.x).powi(2) + (dy * d.y).powi(2);
                let g = 1.0 + k1 * s + k2 * s * s;
                let dg_ds = k1 + 2.0 * k2 * s;
                // ∂s/∂d = (2 dx² d_u, 2 dy² d_v).
                let ds = Vector2::new(2.0 * dx * dx * d.x, 2.0 * dy * dy * d.y);
                Matrix2::identity() * g + d * (ds.transpose() * dg_ds)
            }
        }
    }

    /// The distorted pixel of an undistorted one, or `None` where the model cannot be inverted (the
    /// radial map stops increasing: far outside any real lens's field of view).
    pub fn distort(&self, c: &Vector2<f64>, undistorted: &Vector2<f64>) -> Option<Vector2<f64>> {
        match *self {
            Distortion::None => Some(*undistorted),
            Distortion::Civera { k1, k2, dx, dy } => {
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
        }
    }

    /// `∂ distorted / ∂ undistorted` at an undistorted pixel: the inverse of the undistortion
    /// Jacobian at the distorted point. `None` where [`Distortion::distort`] is.
    pub fn distort_with_jacobian(
        &self,
        c: &Vector2<f64>,
        undistorted: &Vector2<f64>,
    ) -> Option<(Vector2<f64>, Matrix2<f64>)> {
        let distorted = self.distort(c, undistorted)?;
        let j = self.undistort_jacobian(c, &distorted).try_inverse()?;
        Some((distorted, j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{assert_jacobian, numeric_jacobian};
    use nalgebra::DVector;

    /// The calibration of the s3 robot camera (`data/s3/camera.json`).
    fn s3() -> (Distortion, Vector2<f64>) {
        (
            Distortion::Civera { k1: -7.613e-3, k2: 9.388e-4, dx: 0.00702161875, dy: 0.007027222916667 },
            Vector2::new(308.649_343_121_753_36, 236.536_005_491_807_3),
        )
    }

    /// The camera of Civera's own sequences: 320×240, strong barrel distortion.
    fn civera_sequence() -> (Distortion, Vector2<f64>) {
        (Distortion::Civera { k1: 0.06333, k2: 0.0139, dx: 0.0112, dy: 0.0112 }, Vector2::new(160.2, 128.9))
    }

    #[test]
    fn distort_inverts_undistort_over_the_image() {
        for ((model, c), (w, h)) in [(s3(), (640.0, 480.0)), (civera_sequence(), (320.0, 240.0))] {
            let mut worst = 0.0f64;
            for i in 0..=32 {
                for j in 0..=24 {
                    let p = Vector2::new(w * i as f64 / 32.0, h * j as f64 / 24.0);
                    let u = model.undistort(&c, &p);
                    let back = model.distort(&c, &u).expect("inside the image the model inverts");
                    worst = worst.max((back - p).norm());
                }
            }
            assert!(worst < 1e-9, "worst round-trip error {worst} px");
        }
    }

    #[test]
    fn no_distortion_is_the_identity() {
        let c = Vector2::new(320.0, 240.0);
        let p = Vector2::new(12.5, 400.0);
        assert_eq!(Distortion::None.undistort(&c, &p), p);
        assert_eq!(Distortion::None.distort(&c, &p), Some(p));
        assert_eq!(Distortion::None.undistort_jacobian(&c, &p), Matrix2::identity());
    }

    #[test]
    fn jacobians_match_finite_differences() {
        for (model, c) in [s3(), civera_sequence()] {
            for p in [Vector2::new(10.0, 20.0), Vector2::new(200.0, 100.0), c + Vector2::new(1e-3, 0.0)] {
                let num_u = numeric_jacobian(&DVector::from_column_slice(p.as_slice()), |v| {
                    DVector::from_column_slice(model.undistort(&c, &Vector2::new(v[0], v[1])).as_slice())
                });
                assert_jacobian(&model.undistort_jacobian(&c, &p), &num_u, 1e-6);
                let num_d = numeric_jacobian(&DVector::from_column_slice(p.as_slice()), |v| {
                    DVector::from_column_slice(model.distort(&c, &Vector2::new(v[0], v[1])).unwrap().as_slice())
                });
                let (_, jd) = model.distort_with_jacobian(&c, &p).unwrap();
                assert_jacobian(&jd, &num_d, 1e-6);
            }
        }
    }

    #[test]
    fn distortion_moves_points_radially_by_the_model() {
        // Barrel distortion (k1 > 0 in this convention): undistorting pushes pixels outwards.
        let (model, c) = civera_sequence();
        let p = Vector2::new(300.0, 200.0);
        let u = model.undistort(&c, &p);
        let (d0, d1) = (p - c, u - c);
        assert!(d1.norm() > d0.norm());
        assert!((d0.normalize() - d1.normalize()).norm() < 1e-12);
    }

    #[test]
    fn distort_inverts_a_strong_model_over_the_whole_image() {
        // k2 this large passes the check (the map increases everywhere) and puts the undistorted
        // corners 10⁸ px out: plain Newton from r_u needed more than 50 steps there and gave up.
        let model = Distortion::Civera { k1: 0.0, k2: 1e3, dx: 0.01, dy: 0.01 };
        let c = Vector2::new(320.0, 240.0);
        for &(u, v) in &[(0.0, 0.0), (640.0, 480.0), (320.0, 0.0), (330.0, 250.0), (100.0, 400.0)] {
            let d = Vector2::new(u, v);
            let und = model.undistort(&c, &d);
            let back = model.distort(&c, &und).unwrap_or_else(|| panic!("({u}, {v}) → {und:?} did not invert"));
            assert!((back - d).norm() < 1e-6 * (1.0 + (d - c).norm()), "({u}, {v}): {back:?}");
        }
    }

    #[test]
    fn distort_refuses_where_the_model_folds() {
        // With k1 < 0 the radial map r(1 + k1 r²) peaks at r = 1/sqrt(−3 k1) and cannot be inverted
        // beyond its maximum value.
        let model = Distortion::Civera { k1: -0.1, k2: 0.0, dx: 0.01, dy: 0.01 };
        let c = Vector2::new(0.0, 0.0);
        // r_u = 10 mm = 1000 px is beyond the maximum (≈ 1.217 mm).
        assert_eq!(model.distort(&c, &Vector2::new(1000.0, 0.0)), None);
        assert!(model.distort(&c, &Vector2::new(50.0, 0.0)).is_some());
    }
}
