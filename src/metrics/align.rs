//! Umeyama's least-squares similarity alignment (IEEE PAMI 13(4), 1991), as evo's `--align
//! --correct_scale` (`-as`): the `s, R, t` minimising `Σ ‖yᵢ − (s R xᵢ + t)‖²`.

#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::{Matrix3, Vector3};

/// A similarity transform `p ↦ s R p + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sim3 {
    /// Scale `s`.
    pub scale: f64,
    /// Rotation `R`.
    pub rotation: Matrix3<f64>,
    /// Translation `t`.
    pub translation: Vector3<f64>,
    /// The `from` points are (nearly) collinear: the rotation about their line is arbitrary.
    /// Distances of the aligned points to their partners are still optimal, but where the
    /// alignment puts points off that line (a map) is not determined.
    pub collinear: bool,
}

impl Sim3 {
    /// `s R p + t`.
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p * self.scale + self.translation
    }
}

/// The similarity that best maps `from` onto `to` (same length, at least 3 points, not all
/// equal); `None` when it is not determined. See [`Sim3::collinear`] for points on one line.
pub fn umeyama(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Option<Sim3> {
    assert_eq!(from.len(), to.len(), "point lists must pair up");
    let n = from.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mean_x = from.iter().sum::<Vector3<f64>>() / nf;
    let mean_y = to.iter().sum::<Vector3<f64>>() / nf;
    let mut sigma = Matrix3::zeros();
    let mut var_x = 0.0;
    for (x, y) in from.iter().zip(to) {
        let dx = x - mean_x;
        sigma += (y - mean_y) * dx.transpose();
        var_x += dx.norm_squared();
    }
    sigma /= nf;
    var_x /= nf;
    from_moments(mean_x, mean_y, &sigma, var_x)
}

/// Umeyama's similarity from the means, the cross-covariance `Σ (yᵢ − ȳ)(xᵢ − x̄)ᵀ / n` and the
/// variance `Σ ‖xᵢ − x̄‖² / n` of the `from` points.
fn from_moments(mean_x: Vector3<f64>, mean_y: Vector3<f64>, sigma: &Matrix3<f64>, var_x: f64) -> Option<Sim3> {
    if !(var_x > 0.0) {
        return None;
    }
    let svd = sigma.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let d = svd.singular_values;
    if !(d[0] > 0.0) {
        return None;
    }
    let collinear = !(d[1] > 1e-9 * d[0]);
    let mut s = Matrix3::identity();
    if u.determinant() * v_t.determinant() < 0.0 {
        s[(2, 2)] = -1.0;
    }
    let rotation = u * s * v_t;
    let scale = (d[0] * s[(0, 0)] + d[1] * s[(1, 1)] + d[2] * s[(2, 2)]) / var_x;
    let translation = mean_y - rotation * mean_x * scale;
    Some(Sim3 { scale, rotation, translation, collinear })
}

/// Running sums of point pairs `(xᵢ, yᵢ)` from which [`umeyama`]'s similarity and the RMS of the
/// aligned residuals follow in O(1) per pair added (a live run's Sim(3) ATE, every frame, without
/// going over the frames again). Raw moments, so equal to [`umeyama`] and [`crate::metrics::ate_sim3`]
/// up to rounding (≈1e-12 relative for paths of metres).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    n: usize,
    sum_x: Vector3<f64>,
    sum_y: Vector3<f64>,
    /// `Σ yᵢ xᵢᵀ`.
    sum_yx: Matrix3<f64>,
    sum_xx: f64,
    sum_yy: f64,
}

impl Moments {
    /// Adds a pair.
    pub fn push(&mut self, x: &Vector3<f64>, y: &Vector3<f64>) {
        self.n += 1;
        self.sum_x += x;
        self.sum_y += y;
        self.sum_yx += y * x.transpose();
        self.sum_xx += x.norm_squared();
        self.sum_yy += y.norm_squared();
    }

    /// Pairs added.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No pair added.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The similarity [`umeyama`] gives for the pairs added, and the RMS of `yᵢ − (s R xᵢ + t)`.
    pub fn ate_sim3(&self) -> Option<(f64, Sim3)> {
        if self.n < 3 {
            return None;
        }
        let nf = self.n as f64;
        let (mean_x, mean_y) = (self.sum_x / nf, self.sum_y / nf);
        let sigma = self.sum_yx / nf - mean_y * mean_x.transpose();
        let var_x = self.sum_xx / nf - mean_x.norm_squared();
        let var_y = self.sum_yy / nf - mean_y.norm_squared();
        let sim = from_moments(mean_x, mean_y, &sigma, var_x)?;
        // Σ‖(y − ȳ) − s R (x − x̄)‖² / n = var_y − 2 s tr(Rᵀ Σ) + s² var_x.
        let cross = (sim.rotation.transpose() * sigma).trace();
        let mse = var_y - 2.0 * sim.scale * cross + sim.scale * sim.scale * var_x;
        Some((mse.max(0.0).sqrt(), sim))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Quat;

    #[test]
    fn recovers_a_known_similarity() {
        let truth = Sim3 {
            scale: 2.5,
            rotation: Quat::from_rotation_vector(&Vector3::new(0.3, -1.2, 0.7)).to_rotation_matrix(),
            translation: Vector3::new(1.0, -2.0, 0.5),
            collinear: false,
        };
        let xs: Vec<Vector3<f64>> =
            (0..20).map(|i| Vector3::new((i as f64).sin(), (i as f64 * 0.7).cos(), i as f64 * 0.1)).collect();
        let ys: Vec<Vector3<f64>> = xs.iter().map(|x| truth.apply(x)).collect();
        let est = umeyama(&xs, &ys).unwrap();
        assert!((est.scale - truth.scale).abs() < 1e-12);
        assert!((est.rotation - truth.rotation).norm() < 1e-12);
        assert!((est.translation - truth.translation).norm() < 1e-12);
    }

    #[test]
    fn moments_give_umeyamas_alignment_and_residual() {
        let xs: Vec<Vector3<f64>> =
            (0..50).map(|i| Vector3::new((i as f64).sin() + 3.0, (i as f64 * 0.7).cos(), i as f64 * 0.1)).collect();
        let ys: Vec<Vector3<f64>> = xs
            .iter()
            .enumerate()
            .map(|(i, x)| Vector3::new(2.0 * x.y + 1.0, -2.0 * x.x, 2.0 * x.z + 0.01 * (i as f64 * 1.3).sin()))
            .collect();
        let mut m = Moments::default();
        for (k, (x, y)) in xs.iter().zip(&ys).enumerate() {
            m.push(x, y);
            let (Some((a, sa)), Some((b, sb))) = (m.ate_sim3(), crate::metrics::ate_sim3(&xs[..=k], &ys[..=k])) else {
                assert!(k < 2, "pair {k}");
                continue;
            };
            assert!((a - b).abs() < 1e-9, "pair {k}: {a} vs {b}");
            assert!((sa.scale - sb.scale).abs() < 1e-9 * sb.scale, "pair {k}");
        }
        assert!(m.ate_sim3().unwrap().0 > 1e-3, "the noise is left");
    }

    #[test]
    fn a_reflection_is_not_returned() {
        // Mirror-image points: the best proper rotation, never a reflection.
        let xs = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        let ys: Vec<Vector3<f64>> = xs.iter().map(|x| Vector3::new(-x.x, x.y, x.z)).collect();
        let est = umeyama(&xs, &ys).unwrap();
        assert!((est.rotation.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_give_none() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert!(umeyama(&[p, p, p], &[p, p, p]).is_none());
        assert!(umeyama(&[p, p], &[p, p]).is_none());
        // Collinear points still align in scale and along the line.
        let line: Vec<Vector3<f64>> = (0..5).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect();
        let twice: Vec<Vector3<f64>> = line.iter().map(|x| x * 2.0 + Vector3::new(0.0, 1.0, 0.0)).collect();
        let est = umeyama(&line, &twice).unwrap();
        assert!(est.collinear);
        assert!((est.scale - 2.0).abs() < 1e-12);
        assert!(line.iter().zip(&twice).all(|(a, b)| (est.apply(a) - b).norm() < 1e-12));
    }
}
