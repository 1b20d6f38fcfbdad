//! The EKF measurement update over all measurements of a frame, exploiting the sparsity of `H`.
//!
//! Each 2-D measurement `i` has a Jacobian with only two non-zero blocks: `H_c` over the camera's
//! `(r, q)` (7 columns) and `H_y` over its own feature (6 or 3 columns). With `m` measurements,
//! `n` state entries and `k = 2m`:
//!
//! ```text
//! B = P Hᵀ                       n×k, from 13-column slices of P           O(13 n k)
//! S = H B + σ² I = L Lᵀ          k×k, Cholesky                             O(13 k² + k³/3)
//! W = B L⁻ᵀ                      n×k, so that K S Kᵀ = W Wᵀ and K ν = W L⁻¹ν  O(n k²)
//! x ← x + W (L⁻¹ ν)              NIS = |L⁻¹ ν|²
//! P ← P − W Wᵀ                   upper triangle by column blocks, each mirrored   O(n² k)
//! ```
//!
//! The last line is the only `O(n²)` product; it runs through `matrixmultiply`'s GEMM.
//! Before the batch, each measurement is gated on its own innovation `νᵢᵀ Sᵢᵢ⁻¹ νᵢ` (χ², 2 dof).

use super::measurement::Parametrization;
use super::state::State;
use crate::linalg::{self, Operand, Scratch};
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::linalg::Cholesky;
use nalgebra::{DMatrix, DMatrixView, DVector, DVectorViewMut, Matrix2, SMatrix, Vector2};

mod gain;
use gain::{compute_pht, factorise_gain, innovation_lower};

/// One measurement: the observed pixel, its prediction and the non-zero blocks of its Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Track id of the feature.
    pub feature_id: u32,
    /// Offset of the feature in the state.
    pub offset: usize,
    /// Its parametrisation (6 or 3 entries from `offset`, see [`Measurement::dim`]).
    pub kind: Parametrization,
    /// Observed pixel.
    pub z: Vector2<f64>,
    /// Predicted pixel.
    pub h: Vector2<f64>,
    /// `∂h/∂(r, q)`.
    pub d_camera: SMatrix<f64, 2, 7>,
    /// `∂h/∂y` (first [`Measurement::dim`] columns).
    pub d_feature: SMatrix<f64, 2, 6>,
    /// Measurement noise beyond the pixel noise, pixels² (the second-order term of `h`).
    pub extra_noise: Matrix2<f64>,
}

impl Measurement {
    /// The feature's dimension in the state, 6 or 3.
    pub fn dim(&self) -> usize {
        self.kind.dim()
    }

    /// The innovation `z − h`.
    pub fn innovation(&self) -> Vector2<f64> {
        self.z - self.h
    }
}

/// A numerical failure of the update.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum UpdateError {
    /// `S` (or one of its 2×2 blocks) is not positive definite.
    #[error("the innovation covariance S is not positive definite")]
    InnovationNotPositiveDefinite,
}

/// Buffers reused from frame to frame, so that the update does not allocate.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    /// `P Hᵀ`, then `W`, column-major n×k.
    b: Vec<f64>,
    /// `S`, then its Cholesky factor, column-major k×k.
    s: Vec<f64>,
    /// `ν`, then `L⁻¹ ν`.
    nu: Vec<f64>,
    /// The packing buffers of the products.
    scratch: Scratch,
    /// The rows of `H`, flat.
    h_rows: Vec<HRow>,
}

/// Row `a` of a measurement's `H`, flat for the inner loops: its 7 camera coefficients, its
/// feature's (the first `dim` of 6) and the feature's offset in the state.
#[derive(Clone, Copy, Debug)]
struct HRow {
    camera: [f64; 7],
    feature: [f64; 6],
    offset: usize,
    dim: usize,
}

impl HRow {
    fn of(m: &Measurement, a: usize) -> HRow {
        HRow {
            camera: core::array::from_fn(|k| m.d_camera[(a, k)]),
            feature: core::array::from_fn(|k| m.d_feature[(a, k)]),
            offset: m.offset,
            dim: m.dim(),
        }
    }

    /// The row dotted with a state-sized column: the camera's sum, then the feature's, then the two
    /// added.
    #[inline(always)]
    fn dot(&self, col: &[f64]) -> f64 {
        let camera: f64 = self.camera.iter().zip(&col[..7]).map(|(h, c)| h * c).sum();
        let feature = &col[self.offset..self.offset + self.dim];
        let feature: f64 = self.feature.iter().zip(feature).map(|(h, c)| h * c).sum();
        camera + feature
    }
}

/// `P Hᵀ` for the given measurements into `ws.b` (n × 2m), and the 2×2 innovation covariance of
/// each, `Sᵢᵢ = Hᵢ P Hᵢᵀ + σ² I`.
pub fn innovation_covariances(
    state: &State,
    ms: &[Measurement],
    pixel_var: f64,
    ws: &mut Workspace,
) -> Vec<Matrix2<f64>> {
    compute_pht(state, ms, ws);
    let n = state.dim();
    ms.iter()
        .enumerate()
        .map(|(i, m)| {
            let mut s = Matrix2::identity() * pixel_var + m.extra_noise;
            let rows = [HRow::of(m, 0), HRow::of(m, 1)];
            for b in 0..2 {
                let col = &ws.b[(2 * i + b) * n..(2 * i + b + 1) * n];
                for (a, row) in rows.iter().enumerate() {
                    s[(a, b)] += row.dot(col);
                }
            }
            (s + s.transpose()) * 0.5
        })
        .collect()
}

/// What the gated measurements of a frame say together ([`joint_test`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTest {
    /// The joint NIS `νᵀ S⁻¹ ν` (χ² with `2 m` dof when the filter is consistent).
    pub nis: f64,
    /// The largest leave-one-out statistic `tᵢ = gᵢᵀ [(S⁻¹)ᵢᵢ]⁻¹ gᵢ` over the measurements, with
    /// `g = S⁻¹ ν` and `gᵢ`, `(S⁻¹)ᵢᵢ` measurement `i`'s 2 rows and 2×2 block: the NIS of
    /// measurement `i` against the prediction updated with all the others (Baarda's w-test in
    /// two dimensions; χ² with 2 dof for each good measurement). One mismatch among many barely
    /// moves the joint NIS, but stands out here once the others have pinned the state.
    pub max_leave_one_out: f64,
}

impl JointTest {
    /// Whether the `m` measurements pass at probability `p`: the joint NIS below the χ² quantile
    /// at `p` with `2m` dof, and every leave-one-out NIS below the 2-dof quantile at
    /// `1 − (1 − p)/m` (Bonferroni over the `m` measurements), so that a consistent frame fails
    /// either part with probability ≲ 2(1 − p).
    pub fn passes(&self, p: f64, m: usize) -> bool {
        // The 2-dof χ² quantile in closed form: −2 ln(1 − q).
        let each = -2.0 * libm::log((1.0 - p) / m as f64);
        self.nis <= crate::metrics::chi2::chi2_quantile(p, 2.0 * m as f64) && self.max_leave_one_out <= each
    }
}

/// [`JointTest`] of the measurements `subset` (indices into `ms`, whose `P Hᵀ` the last
/// [`innovation_covariances`] call left in `ws`), with `S` their joint innovation covariance
/// (built as the update builds it, in `ws`'s buffers), `O(m² n + m³)`; `None` when `S` is not
/// positive definite.
pub fn joint_test(
    ws: &mut Workspace,
    n: usize,
    ms: &[Measurement],
    subset: &[usize],
    pixel_var: f64,
) -> Option<JointTest> {
    let m = subset.len();
    innovation_lower(ws, n, ms, m, |i| subset[i], pixel_var);
    let nu = DVector::from_iterator(2 * m, subset.iter().flat_map(|&j| <[f64; 2]>::from(ms[j].innovation())));
    // Cholesky reads the lower triangle only; the buffer goes back to the workspace.
    let l = Cholesky::new(DMatrix::from_vec(2 * m, 2 * m, core::mem::take(&mut ws.s)));
    let test = l.as_ref().and_then(|l| {
        let g = l.solve(&nu);
        let s_inv = l.inverse();
        let mut max_leave_one_out: f64 = 0.0;
        for c in 0..m {
            let block = s_inv.fixed_view::<2, 2>(2 * c, 2 * c).into_owned();
            let gi = g.fixed_rows::<2>(2 * c).into_owned();
            max_leave_one_out = max_leave_one_out.max(block.try_inverse().map(|b| gi.dot(&(b * gi)))?);
        }
        Some(JointTest { nis: nu.dot(&g), max_leave_one_out })
    });
    if let Some(l) = l {
        ws.s = l.unpack_dirty().data.into();
    }
    test
}

/// Keeps in `ws` the `P Hᵀ` columns of the measurements `kept` (ascending indices into those of
/// the last [`innovation_covariances`] call), in that order, so that an update with that subset
/// reuses them (`pht_ready`) instead of computing them again: each column depends only on its own
/// measurement, so the copies are the bits a new computation would give.
pub fn retain_pht(ws: &mut Workspace, n: usize, kept: &[usize]) {
    for (t, &i) in kept.iter().enumerate() {
        assert!(i >= t && (t == 0 || i > kept[t - 1]), "kept indices ascend");
        if i != t {
            ws.b.copy_within(2 * i * n..(2 * i + 2) * n, 2 * t * n);
        }
    }
    ws.b.truncate(2 * kept.len() * n);
}

/// The mean after an update with the single measurement `i` of the last
/// [`innovation_covariances`] call: `x + K_i ν_i`, `K_i = (P Hᵀ)_i S_ii⁻¹` (a 1-point RANSAC
/// hypothesis; the covariance is not touched). `None` if `S_ii` is singular.
pub fn single_measurement_mean(
    x: &DVector<f64>,
    ws: &Workspace,
    i: usize,
    s_ii: &Matrix2<f64>,
    nu: &Vector2<f64>,
) -> Option<DVector<f64>> {
    let n = x.len();
    let c = s_ii.try_inverse()? * nu;
    let (b0, b1) = (&ws.b[2 * i * n..(2 * i + 1) * n], &ws.b[(2 * i + 1) * n..(2 * i + 2) * n]);
    Some(DVector::from_iterator(n, x.iter().zip(b0).zip(b1).map(|((x, p), q)| x + p * c.x + q * c.y)))
}

/// The Mahalanobis distance `νᵀ S⁻¹ ν`, or `None` if `S` is not positive definite.
pub fn mahalanobis(nu: &Vector2<f64>, s: &Matrix2<f64>) -> Option<f64> {
    let det = s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)];
    if !(s[(0, 0)] > 0.0 && det > 0.0) {
        return None;
    }
    let inv = Matrix2::new(s[(1, 1)], -s[(0, 1)], -s[(1, 0)], s[(0, 0)]) / det;
    Some((nu.transpose() * inv * nu)[0])
}

/// Updates the state with `ms` (all of which are applied), returning the NIS `νᵀ S⁻¹ ν`.
///
/// If `ws.b` already holds `P Hᵀ` for exactly these measurements (from
/// [`innovation_covariances`]), pass `pht_ready = true` to reuse it.
pub fn update(
    state: &mut State,
    ms: &[Measurement],
    pixel_var: f64,
    ws: &mut Workspace,
    pht_ready: bool,
) -> Result<f64, UpdateError> {
    iterated_update(state, ms, pixel_var, ws, pht_ready, 1, &mut |_| None)
}

/// The iterated EKF update (Bell & Cathey 1993; `ekf_update_iterated.m` of Civera's code): the
/// measurement model is re-linearised at each new estimate,
///
/// ```text
/// x_{i+1} = x₀ + K_i (z − h(x_i) − H_i (x₀ − x_i)),   K_i = P H_iᵀ (H_i P H_iᵀ + R)⁻¹,
/// ```
///
/// for at most `iterations` steps (1 is the plain EKF), stopping early when the step is below
/// 1e-9 of the state's norm or `relinearize(x_i)` returns `None` (a feature could not be
/// predicted); then `P ← P − K_i S_i K_iᵀ` with the last linearisation. `relinearize` returns the
/// measurements (same order, same features) at the given mean. The NIS is that of the first
/// linearisation, at the prior mean.
pub fn iterated_update(
    state: &mut State,
    ms: &[Measurement],
    pixel_var: f64,
    ws: &mut Workspace,
    pht_ready: bool,
    iterations: usize,
    relinearize: &mut dyn FnMut(&DVector<f64>) -> Option<Vec<Measurement>>,
) -> Result<f64, UpdateError> {
    if ms.is_empty() {
        return Ok(0.0);
    }
    let n = state.dim();
    let x0 = state.x.clone();
    let mut current: Vec<Measurement> = ms.to_vec();
    let mut x_i = x0.clone();
    let mut nis = 0.0;
    let mut reuse = pht_ready;
    for it in 0..iterations.max(1) {
        if !reuse {
            compute_pht(state, &current, ws);
        }
        reuse = false;
        factorise_gain(n, &current, pixel_var, ws)?;
        // r = z − h(x_i) − H_i (x₀ − x_i); at the first step x_i = x₀ and r = ν.
        ws.nu.clear();
        for m in &current {
            let mut r = m.innovation();
            if it > 0 {
                for a in 0..2 {
                    let mut hd = 0.0;
                    for k in 0..7 {
                        hd += m.d_camera[(a, k)] * (x0[k] - x_i[k]);
                    }
                    for k in 0..m.dim() {
                        hd += m.d_feature[(a, k)] * (x0[m.offset + k] - x_i[m.offset + k]);
                    }
                    r[a] -= hd;
                }
            }
            ws.nu.extend_from_slice(&[r.x, r.y]);
        }
        let k = ws.nu.len();
        // ws.nu ← L⁻¹ ws.nu (the diagonal of L is positive, so the solve succeeds).
        DMatrixView::from_slice(&ws.s, k, k).solve_lower_triangular_mut(&mut DVectorViewMut::from_slice(&mut ws.nu, k));
        if it == 0 {
            nis = ws.nu.iter().map(|v| v * v).sum();
        }
        // x_{i+1} = x₀ + W (L⁻¹ r), column by column (elementwise, so vectorised to the same bits).
        let mut next = x0.clone();
        linalg::vectorized(
            #[inline(always)]
            || {
                for (j, &c) in ws.nu.iter().enumerate() {
                    let wj = &ws.b[j * n..(j + 1) * n];
                    for (x, w) in next.as_mut_slice().iter_mut().zip(wj) {
                        *x += c * w;
                    }
                }
            },
        );
        let step = (&next - &x_i).norm();
        x_i = next;
        if it + 1 == iterations.max(1) || step <= 1e-9 * x_i.norm() {
            break;
        }
        match relinearize(&x_i) {
            Some(ms) => current = ms,
            None => break,
        }
    }
    state.x = x_i;
    // P ← P − W Wᵀ on the upper triangle, each entry mirrored at once (`linalg`'s SIMD kernels).
    let k = 2 * current.len();
    linalg::syrk_sub(state.p.as_mut_slice(), n, &ws.b[..n * k], k, &mut ws.scratch);
    Ok(nis)
}

#[cfg(test)]
mod tests;
