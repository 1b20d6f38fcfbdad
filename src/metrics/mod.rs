//! Accuracy and consistency against ground truth: position error, ATE (raw and after a Sim(3)
//! alignment), map error, NEES; and χ² bands to judge NIS and NEES by.

#[allow(unused_imports)]
use crate::prelude::*;
pub mod align;
pub mod chi2;

pub use align::{Moments, Sim3, umeyama};

use nalgebra::{Matrix3, Vector3};

/// `sqrt(mean ‖aᵢ − bᵢ‖²)`; `None` for empty input.
pub fn rmse(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> Option<f64> {
    assert_eq!(a.len(), b.len(), "point lists must pair up");
    if a.is_empty() {
        return None;
    }
    Some((a.iter().zip(b).map(|(x, y)| (x - y).norm_squared()).sum::<f64>() / a.len() as f64).sqrt())
}

/// The absolute trajectory error after the best similarity (`estimate` mapped onto `truth`), with
/// the alignment; `None` when the alignment is not determined.
pub fn ate_sim3(estimate: &[Vector3<f64>], truth: &[Vector3<f64>]) -> Option<(f64, Sim3)> {
    let sim = umeyama(estimate, truth)?;
    let aligned: Vec<Vector3<f64>> = estimate.iter().map(|p| sim.apply(p)).collect();
    Some((rmse(&aligned, truth)?, sim))
}

/// The normalised estimation error squared `eᵀ P⁻¹ e` (`None` if `P` is not positive definite).
pub fn nees(error: &Vector3<f64>, covariance: &Matrix3<f64>) -> Option<f64> {
    nees_n(error, covariance)
}

/// [`nees`] of any dimension.
pub fn nees_n<const D: usize>(
    error: &nalgebra::SVector<f64, D>,
    covariance: &nalgebra::SMatrix<f64, D, D>,
) -> Option<f64> {
    let chol = covariance.cholesky()?;
    Some(error.dot(&chol.solve(error)))
}

/// Length of a polyline.
pub fn path_length(points: &[Vector3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// How far a path is from a straight line: the RMS and the largest distance of its points from
/// their principal axis.
pub fn straightness(points: &[Vector3<f64>]) -> Option<(f64, f64)> {
    if points.len() < 2 {
        return None;
    }
    let mean = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let mut cov = Matrix3::zeros();
    for p in points {
        cov += (p - mean) * (p - mean).transpose();
    }
    let eig = cov.symmetric_eigen();
    let (axis_index, _) =
        eig.eigenvalues.iter().enumerate().fold((0, f64::MIN), |b, (i, v)| if *v > b.1 { (i, *v) } else { b });
    let axis = eig.eigenvectors.column(axis_index).into_owned();
    let distances: Vec<f64> = points
        .iter()
        .map(|p| {
            let d = p - mean;
            (d - axis * axis.dot(&d)).norm()
        })
        .collect();
    let rms = (distances.iter().map(|d| d * d).sum::<f64>() / distances.len() as f64).sqrt();
    Some((rms, distances.iter().cloned().fold(0.0, f64::max)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nees_of_a_known_case() {
        let p = Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 0.25));
        assert!((nees(&Vector3::new(2.0, 1.0, 0.5), &p).unwrap() - 3.0).abs() < 1e-12);
        assert!(nees(&Vector3::x(), &Matrix3::zeros()).is_none());
    }

    #[test]
    fn a_straight_path_is_straight() {
        let pts: Vec<Vector3<f64>> = (0..10).map(|i| Vector3::new(i as f64, 2.0 * i as f64, 1.0)).collect();
        let (rms, max) = straightness(&pts).unwrap();
        assert!(rms < 1e-12 && max < 1e-12);
        assert!((path_length(&pts) - 9.0 * 5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn ate_after_alignment_removes_a_similarity() {
        let truth: Vec<Vector3<f64>> =
            (0..10).map(|i| Vector3::new(i as f64, (i as f64).sin(), 0.1 * i as f64)).collect();
        let est: Vec<Vector3<f64>> = truth.iter().map(|p| p * 0.5 + Vector3::new(3.0, 0.0, 1.0)).collect();
        let (ate, sim) = ate_sim3(&est, &truth).unwrap();
        assert!(ate < 1e-12);
        assert!((sim.scale - 2.0).abs() < 1e-12);
        assert!(rmse(&est, &truth).unwrap() > 1.0);
    }
}
