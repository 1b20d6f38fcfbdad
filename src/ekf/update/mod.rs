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
use nalgebra::linalg::Cholesky;
use nalgebra::{DMatrix, DMatrixView, DVector, DVectorViewMut, Matrix2, SMatrix, Vector2};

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
            camera: std::array::from_fn(|k| m.d_camera[(a, k)]),
            feature: std::array::from_fn(|k| m.d_feature[(a, k)]),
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
    let l = Cholesky::new(DMatrix::from_vec(2 * m, 2 * m, std::mem::take(&mut ws.s)));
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

/// The lower triangle of `S = H P Hᵀ + σ² I + extra noise` (column-major k × k, k = 2m, into
/// `ws.s`) of the `m` measurements `ms[which(0)], …, ms[which(m − 1)]`, from their `P Hᵀ` columns
/// in `ws.b` (measurement `j`'s at columns `2j` and `2j + 1`), column by column so that each column
/// of `P Hᵀ` is read while it is in the cache.
fn innovation_lower(
    ws: &mut Workspace,
    n: usize,
    ms: &[Measurement],
    m: usize,
    which: impl Fn(usize) -> usize,
    pixel_var: f64,
) {
    let k = 2 * m;
    ws.s.clear();
    ws.s.resize(k * k, 0.0);
    ws.h_rows.clear();
    ws.h_rows.extend((0..m).flat_map(|i| [HRow::of(&ms[which(i)], 0), HRow::of(&ms[which(i)], 1)]));
    for c in 0..k {
        let j = which(c / 2);
        let col = &ws.b[(2 * j + c % 2) * n..(2 * j + c % 2 + 1) * n];
        for (r, row) in ws.h_rows.iter().enumerate().skip(c) {
            let mut v = row.dot(col);
            if c == r {
                v += pixel_var;
            }
            if c / 2 == r / 2 {
                v += ms[j].extra_noise[(r % 2, c % 2)];
            }
            ws.s[c * k + r] = v;
        }
    }
}

/// With `ws.b = P Hᵀ`: builds `S = H P Hᵀ + σ² I`, factorises it into `L` (in `ws.s`) and turns
/// `ws.b` into `W = P Hᵀ L⁻ᵀ`.
fn factorise_gain(n: usize, ms: &[Measurement], pixel_var: f64, ws: &mut Workspace) -> Result<(), UpdateError> {
    let k = 2 * ms.len();
    innovation_lower(ws, n, ms, ms.len(), |i| i, pixel_var);
    // nalgebra's Cholesky reads the lower triangle only and works in place in the buffer (moved in
    // and out, no allocation); it rejects a zero, negative or NaN pivot, and an infinite one is
    // rejected here. Its right-looking column AXPYs subtract the same products in the same order
    // as a left-looking loop would, so L is the same to the bit.
    let s = DMatrix::from_vec(k, k, std::mem::take(&mut ws.s));
    let l = Cholesky::new(s).ok_or(UpdateError::InnovationNotPositiveDefinite)?.unpack_dirty();
    if !l.diagonal().iter().all(|d| d.is_finite()) {
        return Err(UpdateError::InnovationNotPositiveDefinite);
    }
    ws.s = l.data.into();
    solve_lower_transposed(&mut ws.b[..n * k], n, &ws.s, k, &mut ws.scratch);
    Ok(())
}

/// `W ← W L⁻ᵀ` in place for the n×k column-major `w` and the k×k lower-triangular `l`: column
/// `j` of the result is `(W_j − Σ_{i<j} L_ji X_i) / L_jj`. Columns go in blocks: the part of the
/// sum over earlier blocks is one GEMM, the rest short AXPYs.
///
/// Kept by hand: nalgebra's `solve_lower_triangular_mut` over the transposed view of `w` (k×n,
/// row stride n) makes the whole update ([`update`]) about 1.5× slower, `cargo bench --bench
/// step`, medians of 101 updates, k ≈ 58, two runs each: 0.21 / 0.20 ms vs 0.18 / 0.14 ms at
/// n = 163, 0.48 / 0.45 ms vs 0.30 / 0.30 ms at n = 301, 1.32 / 2.12 ms vs 0.89 / 0.91 ms at
/// n = 607 (3.9 / 4.1 ms vs 3.3 / 4.0 ms at n = 1207, where `P − W Wᵀ` dominates); it also
/// changes the last digits of the estimate, since its sums run in another order.
fn solve_lower_transposed(w: &mut [f64], n: usize, l: &[f64], k: usize, scratch: &mut Scratch) {
    linalg::vectorized(
        #[inline(always)]
        || solve_lower_transposed_inline(w, n, l, k, scratch),
    )
}

/// The columns of a block of the solve: the GEMM subtracts the earlier blocks, [`solve_block`] the
/// rest.
const BLOCK: usize = 16;

#[inline(always)]
fn solve_lower_transposed_inline(w: &mut [f64], n: usize, l: &[f64], k: usize, scratch: &mut Scratch) {
    let mut j0 = 0;
    while j0 < k {
        let j1 = (j0 + BLOCK).min(k);
        let (done, rest) = w.split_at_mut(j0 * n);
        if j0 > 0 {
            // W[:, j0..j1] −= X[:, 0..j0] · L[j0..j1, 0..j0]ᵀ.
            let x = Operand { data: done, ld: n, rows: n };
            let l_block = Operand { data: &l[j0..], ld: k, rows: j1 - j0 };
            // X's columns are final once solved: only the new block's are packed (`restart` at
            // the first block).
            let c = &mut rest[..(j1 - j0) * n];
            linalg::sub_abt_growing(c, n, x, l_block, j0, k, j0 == BLOCK, scratch);
        }
        solve_block(&mut rest[..(j1 - j0) * n], n, l, k, j0, j1);
        j0 = j1;
    }
}

/// Within a block of columns `j0..j1` (`block`: those columns of `W`, the earlier blocks already
/// subtracted): column `j` becomes `(W_j − Σ_{j0≤i<j} L_ji X_i) / L_jj`, the same sums in the same
/// order (a multiply, then a subtract) as column-by-column AXPYs. It goes `ROWS` rows at a time,
/// the panel's columns held in a stack array, so that a column's sum reads the panel in L1 rather
/// than the block's whole columns (each `n` long) from L2.
#[inline(always)]
fn solve_block(block: &mut [f64], n: usize, l: &[f64], k: usize, j0: usize, j1: usize) {
    const ROWS: usize = 32;
    let width = j1 - j0;
    debug_assert!(width <= BLOCK && block.len() == width * n);
    let mut panel = [[0.0f64; ROWS]; BLOCK];
    let mut r0 = 0;
    while r0 < n {
        let rows = ROWS.min(n - r0);
        for (c, col) in panel[..width].iter_mut().enumerate() {
            col[..rows].copy_from_slice(&block[c * n + r0..c * n + r0 + rows]);
        }
        for j in j0..j1 {
            let (solved, rest) = panel.split_at_mut(j - j0);
            let xj = &mut rest[0];
            for (i, xi) in (j0..j).zip(solved.iter()) {
                let c = l[i * k + j];
                if c != 0.0 {
                    // All ROWS, a fixed-length loop, also in the last panel of fewer rows: the
                    // rows past `rows` hold stale values (zeros or the previous panel's), never written back.
                    for (a, b) in xj.iter_mut().zip(xi) {
                        *a -= c * b;
                    }
                }
            }
            let d = 1.0 / l[j * k + j];
            xj.iter_mut().for_each(|v| *v *= d);
        }
        for (c, col) in panel[..width].iter().enumerate() {
            block[c * n + r0..c * n + r0 + rows].copy_from_slice(&col[..rows]);
        }
        r0 += rows;
    }
}

/// `ws.b ← P Hᵀ`: each column is a combination of the 13 (or 10) columns of `P` where `H` is
/// non-zero.
fn compute_pht(state: &State, ms: &[Measurement], ws: &mut Workspace) {
    linalg::vectorized(
        #[inline(always)]
        || compute_pht_inline(state, ms, ws),
    )
}

#[inline(always)]
fn compute_pht_inline(state: &State, ms: &[Measurement], ws: &mut Workspace) {
    let n = state.dim();
    let p = state.p.as_slice();
    // Every entry is written below: the buffer is only resized, not cleared.
    ws.b.resize(n * 2 * ms.len(), 0.0);
    for (i, m) in ms.iter().enumerate() {
        let (c0, rest) = ws.b[2 * i * n..].split_at_mut(n);
        let c1 = &mut rest[..n];
        match m.kind {
            Parametrization::InverseDepth => pht_pair::<13>(c0, c1, p, m),
            Parametrization::Xyz => pht_pair::<10>(c0, c1, p, m),
        }
    }
}

/// The two columns of `P Hᵀ` of one measurement whose `H` has `D` non-zero columns (the camera's
/// 7, then the feature's `D − 7`), in one pass over the rows: `c_a[r] = Σ_k H[a, k] P[r, col_k]`,
/// summed from zero in the order of `k`.
#[inline(always)]
fn pht_pair<const D: usize>(c0: &mut [f64], c1: &mut [f64], p: &[f64], m: &Measurement) {
    let n = c0.len();
    let col = |k: usize| if k < 7 { k } else { m.offset + k - 7 };
    let h = |a: usize, k: usize| if k < 7 { m.d_camera[(a, k)] } else { m.d_feature[(a, k - 7)] };
    let src: [&[f64]; D] = std::array::from_fn(|k| &p[col(k) * n..(col(k) + 1) * n]);
    let (h0, h1): ([f64; D], [f64; D]) = (std::array::from_fn(|k| h(0, k)), std::array::from_fn(|k| h(1, k)));
    let c1 = &mut c1[..n];
    for r in 0..n {
        let (mut s0, mut s1) = (0.0, 0.0);
        for k in 0..D {
            let v = src[k][r];
            s0 += h0[k] * v;
            s1 += h1[k] * v;
        }
        c0[r] = s0;
        c1[r] = s1;
    }
}

#[cfg(test)]
mod tests;
