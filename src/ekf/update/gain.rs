//! The gain's arithmetic, for [`super::update`] and the gate: `S` of a set of measurements from
//! their `P Hᵀ` columns, its Cholesky factor and the blocked triangular solve `W = P Hᵀ L⁻ᵀ`,
//! and the `P Hᵀ` columns themselves from the 13-column slices of `P` that `H` reads.

use super::*;
#[allow(unused_imports)]
use crate::prelude::*;

/// The lower triangle of `S = H P Hᵀ + σ² I + extra noise` (column-major k × k, k = 2m, into
/// `ws.s`) of the `m` measurements `ms[which(0)], …, ms[which(m − 1)]`, from their `P Hᵀ` columns
/// in `ws.b` (measurement `j`'s at columns `2j` and `2j + 1`), column by column so that each column
/// of `P Hᵀ` is read while it is in the cache.
pub(super) fn innovation_lower(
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
pub(super) fn factorise_gain(
    n: usize,
    ms: &[Measurement],
    pixel_var: f64,
    ws: &mut Workspace,
) -> Result<(), UpdateError> {
    let k = 2 * ms.len();
    innovation_lower(ws, n, ms, ms.len(), |i| i, pixel_var);
    // nalgebra's Cholesky reads the lower triangle only and works in place in the buffer (moved in
    // and out, no allocation); it rejects a zero, negative or NaN pivot, and an infinite one is
    // rejected here. Its right-looking column AXPYs subtract the same products in the same order
    // as a left-looking loop would, so L is the same to the bit.
    let s = DMatrix::from_vec(k, k, core::mem::take(&mut ws.s));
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
pub(super) fn solve_lower_transposed(w: &mut [f64], n: usize, l: &[f64], k: usize, scratch: &mut Scratch) {
    linalg::vectorized(
        #[inline(always)]
        || solve_lower_transposed_inline(w, n, l, k, scratch),
    )
}

/// The columns of a block of the solve: the GEMM subtracts the earlier blocks, [`solve_block`] the
/// rest.
const BLOCK: usize = 16;

#[inline(always)]
pub(super) fn solve_lower_transposed_inline(w: &mut [f64], n: usize, l: &[f64], k: usize, scratch: &mut Scratch) {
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
pub(super) fn solve_block(block: &mut [f64], n: usize, l: &[f64], k: usize, j0: usize, j1: usize) {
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
pub(super) fn compute_pht(state: &State, ms: &[Measurement], ws: &mut Workspace) {
    linalg::vectorized(
        #[inline(always)]
        || compute_pht_inline(state, ms, ws),
    )
}

#[inline(always)]
pub(super) fn compute_pht_inline(state: &State, ms: &[Measurement], ws: &mut Workspace) {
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
pub(super) fn pht_pair<const D: usize>(c0: &mut [f64], c1: &mut [f64], p: &[f64], m: &Measurement) {
    let n = c0.len();
    let col = |k: usize| if k < 7 { k } else { m.offset + k - 7 };
    let h = |a: usize, k: usize| if k < 7 { m.d_camera[(a, k)] } else { m.d_feature[(a, k - 7)] };
    let src: [&[f64]; D] = core::array::from_fn(|k| &p[col(k) * n..(col(k) + 1) * n]);
    let (h0, h1): ([f64; D], [f64; D]) = (core::array::from_fn(|k| h(0, k)), core::array::from_fn(|k| h(1, k)));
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
