//! Test helpers: central finite differences and a relative comparison of Jacobians.

use crate::geometry::{Camera, Distortion};
use nalgebra::{DMatrix, DVector, Dim, Matrix, RawStorage};

/// EuRoC MAV's cam0 with its radial-tangential lens (its `sensor.yaml`).
pub fn euroc_cam0() -> Camera {
    Camera {
        width: 752,
        height: 480,
        fx: 458.654,
        fy: 457.296,
        cx: 367.215,
        cy: 248.375,
        distortion: Distortion::RadialTangential {
            k1: -0.28340811,
            k2: 0.07395907,
            p1: 0.00019359,
            p2: 1.76187114e-05,
            k3: 0.0,
        },
    }
}

/// The Jacobian of `f` at `x` by central differences, step `1e-6 · max(1, |x_i|)`.
pub fn numeric_jacobian(x: &DVector<f64>, f: impl Fn(&DVector<f64>) -> DVector<f64>) -> DMatrix<f64> {
    let f0 = f(x);
    let mut j = DMatrix::zeros(f0.len(), x.len());
    for c in 0..x.len() {
        let h = 1e-6 * x[c].abs().max(1.0);
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[c] += h;
        xm[c] -= h;
        let d = (f(&xp) - f(&xm)) / (2.0 * h);
        j.set_column(c, &d);
    }
    j
}

/// Asserts `|a − n| ≤ tol · (|n| + max|N|)` for every entry: relative to the entry, with the
/// matrix's own scale as the floor so that entries that should be zero are judged fairly.
pub fn assert_jacobian<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    analytic: &Matrix<f64, R, C, S>,
    numeric: &DMatrix<f64>,
    tol: f64,
) {
    assert_eq!(analytic.shape(), numeric.shape(), "Jacobian shapes differ");
    let scale = numeric.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for r in 0..numeric.nrows() {
        for c in 0..numeric.ncols() {
            let a = analytic[(r, c)];
            let n = numeric[(r, c)];
            assert!(
                (a - n).abs() <= tol * (n.abs() + scale),
                "entry ({r}, {c}): analytic {a} vs numeric {n}\nanalytic = {analytic}\nnumeric = {numeric}"
            );
        }
    }
}
