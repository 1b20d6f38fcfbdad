#[allow(unused_imports)]
use crate::prelude::*;

use core::arch::x86_64::*;

/// `f` compiled with AVX2 (inlined into this function).
///
/// # Safety
/// The CPU has AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// Asks for the cache lines of the `mr × nr` tile at `c` and (with `mirror`) of the `nr × mr`
/// tile at `c_mirror`: every 8 entries of each column and its last (a column's run may
/// straddle lines). P is larger than the L2 cache: the lines come in while the sums run.
/// `mr` and `nr` are the callers' constants (inlined, the loops unroll).
#[inline(always)]
unsafe fn prefetch_tile(c: *mut f64, c_mirror: *mut f64, ldc: usize, mirror: bool, mr: usize, nr: usize) {
    // SAFETY: prefetches do not fault; the addresses are inside the tiles (the caller's).
    unsafe {
        for col in 0..nr {
            let at = c.add(col * ldc) as *const i8;
            for off in (0..mr).step_by(8) {
                _mm_prefetch::<_MM_HINT_T0>(at.add(8 * off));
            }
            _mm_prefetch::<_MM_HINT_T0>(at.add(8 * (mr - 1)));
        }
        if mirror {
            for r in 0..mr {
                let at = c_mirror.add(r * ldc) as *const i8;
                _mm_prefetch::<_MM_HINT_T0>(at);
                _mm_prefetch::<_MM_HINT_T0>(at.add(8 * (nr - 1)));
            }
        }
    }
}

/// The 8 × 4 accumulators of [`kernel_avx2`]: `acc[2c + h]` holds rows `4h..4h + 4` of column `c`.
#[inline(always)]
unsafe fn sums_avx2(k: usize, a: *const f64, b: *const f64, bs: usize) -> [__m256d; 8] {
    // SAFETY: the caller's sizes; AVX2 and FMA are enabled in the caller.
    unsafe {
        let mut acc = [_mm256_setzero_pd(); 8];
        for l in 0..k {
            let a0 = _mm256_loadu_pd(a.add(8 * l));
            let a1 = _mm256_loadu_pd(a.add(8 * l + 4));
            for c in 0..4 {
                let bc = _mm256_broadcast_sd(&*b.add(bs * l + c));
                acc[2 * c] = _mm256_fmadd_pd(a0, bc, acc[2 * c]);
                acc[2 * c + 1] = _mm256_fmadd_pd(a1, bc, acc[2 * c + 1]);
            }
        }
        acc
    }
}

/// 8 × 4 tile: two ymm of `a` by four broadcasts of `b` per `l`, 8 accumulators.
///
/// # Safety
/// AVX2 and FMA are there; `a` holds `8k` entries, `b` `(k − 1)·bs + 4`, `out` 32.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn kernel_avx2(k: usize, a: *const f64, b: *const f64, bs: usize, _rows: usize, out: *mut f64) {
    // SAFETY: the caller's sizes.
    unsafe {
        for (i, v) in sums_avx2(k, a, b, bs).iter().enumerate() {
            _mm256_storeu_pd(out.add(4 * i), *v);
        }
    }
}

/// The transpose of the 4 × 4 block whose columns are `c0..c3`: its rows, as columns.
#[inline(always)]
unsafe fn transpose4(c: [__m256d; 4]) -> [__m256d; 4] {
    // SAFETY: AVX is enabled in the caller.
    unsafe {
        let t0 = _mm256_unpacklo_pd(c[0], c[1]); // c0[0] c1[0] c0[2] c1[2]
        let t1 = _mm256_unpackhi_pd(c[0], c[1]); // c0[1] c1[1] c0[3] c1[3]
        let t2 = _mm256_unpacklo_pd(c[2], c[3]);
        let t3 = _mm256_unpackhi_pd(c[2], c[3]);
        [
            _mm256_permute2f128_pd::<0x20>(t0, t2),
            _mm256_permute2f128_pd::<0x20>(t1, t3),
            _mm256_permute2f128_pd::<0x31>(t0, t2),
            _mm256_permute2f128_pd::<0x31>(t1, t3),
        ]
    }
}

/// [`kernel_avx2`] writing the tile from its registers: `C −= acc` column by column and, with
/// `mirror`, the transposed tile (two 4 × 4 transposes) to `c_mirror`.
///
/// # Safety
/// As [`kernel_avx2`]; `c` and (with `mirror`) `c_mirror` point at 8 × 4 and 4 × 8 tiles of
/// stride `ldc` that do not overlap.
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn tile_avx2(
    k: usize,
    a: *const f64,
    b: *const f64,
    bs: usize,
    _out: *mut f64,
    c: *mut f64,
    c_mirror: *mut f64,
    ldc: usize,
    mirror: bool,
) {
    // SAFETY: the caller's sizes.
    unsafe {
        prefetch_tile(c, c_mirror, ldc, mirror, 8, 4);
        let mut acc = sums_avx2(k, a, b, bs);
        for col in 0..4 {
            for h in 0..2 {
                let at = c.add(col * ldc + 4 * h);
                acc[2 * col + h] = _mm256_sub_pd(_mm256_loadu_pd(at), acc[2 * col + h]);
                _mm256_storeu_pd(at, acc[2 * col + h]);
            }
        }
        if mirror {
            // Mirror column r = row r of the tile, 4 entries.
            for h in 0..2 {
                let rows = transpose4([acc[h], acc[2 + h], acc[4 + h], acc[6 + h]]);
                for (r, v) in rows.iter().enumerate() {
                    _mm256_storeu_pd(c_mirror.add((4 * h + r) * ldc), *v);
                }
            }
        }
    }
}

/// The `8H × 8` accumulators of [`kernel_avx512`]: `acc[c][h]` holds rows `8h..8h + 8` of
/// column `c`.
#[inline(always)]
unsafe fn sums_avx512<const H: usize>(
    k: usize,
    a: *const f64,
    a_stride: usize,
    b: *const f64,
    bs: usize,
) -> [[__m512d; H]; 8] {
    // SAFETY: the caller's sizes; AVX-512F is enabled in the caller.
    unsafe {
        let mut acc = [[_mm512_setzero_pd(); H]; 8];
        for l in 0..k {
            let av: [__m512d; H] = core::array::from_fn(|h| _mm512_loadu_pd(a.add(a_stride * l + 8 * h)));
            for (c, acc_c) in acc.iter_mut().enumerate() {
                let bc = _mm512_set1_pd(*b.add(bs * l + c));
                for (s, a) in acc_c.iter_mut().zip(&av) {
                    *s = _mm512_fmadd_pd(*a, bc, *s);
                }
            }
        }
        acc
    }
}

/// `8H × 8` tile: `H` zmm of `a` by eight broadcasts of `b` per `l`, `8H` accumulators (`H` = 3:
/// 24 of the 32 registers, 24 multiply-adds per 11 loads); only the first `⌈rows / 8⌉` blocks of
/// 8 rows are summed (a tile across the diagonal of the triangle, the last row panel).
///
/// # Safety
/// AVX-512F is there; `a` holds `8Hk` entries, `b` `(k − 1)·bs + 8`, `out` `64H`.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn kernel_avx512<const H: usize>(
    k: usize,
    a: *const f64,
    b: *const f64,
    bs: usize,
    rows: usize,
    out: *mut f64,
) {
    // SAFETY: the caller's sizes.
    unsafe {
        match rows.div_ceil(8) {
            1 => store_avx512::<H, 1>(sums_avx512::<1>(k, a, 8 * H, b, bs), out),
            2 if H > 2 => store_avx512::<H, 2>(sums_avx512::<2>(k, a, 8 * H, b, bs), out),
            _ => store_avx512::<H, H>(sums_avx512::<H>(k, a, 8 * H, b, bs), out),
        }
    }
}

/// The first `G` blocks of 8 rows of an `8H × 8` tile into `out` (column stride `8H`).
#[inline(always)]
unsafe fn store_avx512<const H: usize, const G: usize>(acc: [[__m512d; G]; 8], out: *mut f64) {
    // SAFETY: `out` holds 64H entries and G ≤ H (the caller's).
    unsafe {
        for (c, acc_c) in acc.iter().enumerate() {
            for (g, v) in acc_c.iter().enumerate() {
                _mm512_storeu_pd(out.add(8 * H * c + 8 * g), *v);
            }
        }
    }
}

/// The transpose of the 8 × 8 block whose columns are `c[0..8]`: its rows, as columns
/// (pairs interleaved, then 128-bit lanes gathered twice).
#[inline(always)]
unsafe fn transpose8(c: [__m512d; 8]) -> [__m512d; 8] {
    // SAFETY: AVX-512F is enabled in the caller.
    unsafe {
        // t[2p] lanes: (c_2p[i], c_2p+1[i]) for i = 0, 2, 4, 6; t[2p + 1] for i = 1, 3, 5, 7.
        let mut t = [_mm512_setzero_pd(); 8];
        for p in 0..4 {
            t[2 * p] = _mm512_unpacklo_pd(c[2 * p], c[2 * p + 1]);
            t[2 * p + 1] = _mm512_unpackhi_pd(c[2 * p], c[2 * p + 1]);
        }
        let mut rows = [_mm512_setzero_pd(); 8];
        for odd in 0..2 {
            let (t0, t2, t4, t6) = (t[odd], t[2 + odd], t[4 + odd], t[6 + odd]);
            // Lanes 0 and 2 (entries i = odd, odd + 4), then lanes 1 and 3 (odd + 2, odd + 6).
            let u0 = _mm512_shuffle_f64x2::<0x88>(t0, t2);
            let u1 = _mm512_shuffle_f64x2::<0x88>(t4, t6);
            let u2 = _mm512_shuffle_f64x2::<0xDD>(t0, t2);
            let u3 = _mm512_shuffle_f64x2::<0xDD>(t4, t6);
            rows[odd] = _mm512_shuffle_f64x2::<0x88>(u0, u1);
            rows[odd + 4] = _mm512_shuffle_f64x2::<0xDD>(u0, u1);
            rows[odd + 2] = _mm512_shuffle_f64x2::<0x88>(u2, u3);
            rows[odd + 6] = _mm512_shuffle_f64x2::<0xDD>(u2, u3);
        }
        rows
    }
}

/// [`kernel_avx512`] writing the tile from its registers: `C −= acc` column by column and, with
/// `mirror`, the transposed tile (`H` 8 × 8 transposes) to `c_mirror`.
///
/// # Safety
/// As [`kernel_avx512`]; `c` and (with `mirror`) `c_mirror` point at `8H × 8` and `8 × 8H`
/// tiles of stride `ldc` that do not overlap.
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn tile_avx512<const H: usize>(
    k: usize,
    a: *const f64,
    b: *const f64,
    bs: usize,
    _out: *mut f64,
    c: *mut f64,
    c_mirror: *mut f64,
    ldc: usize,
    mirror: bool,
) {
    // SAFETY: the caller's sizes.
    unsafe {
        prefetch_tile(c, c_mirror, ldc, mirror, 8 * H, 8);
        let mut acc = sums_avx512::<H>(k, a, 8 * H, b, bs);
        for (col, acc_c) in acc.iter_mut().enumerate() {
            for (h, v) in acc_c.iter_mut().enumerate() {
                let at = c.add(col * ldc + 8 * h);
                *v = _mm512_sub_pd(_mm512_loadu_pd(at), *v);
                _mm512_storeu_pd(at, *v);
            }
        }
        if mirror {
            // `h` picks the block of rows in every column (the inner index of `acc`).
            #[allow(clippy::needless_range_loop)]
            for h in 0..H {
                let rows = transpose8(core::array::from_fn(|col| acc[col][h]));
                for (r, v) in rows.iter().enumerate() {
                    _mm512_storeu_pd(c_mirror.add((8 * h + r) * ldc), *v);
                }
            }
        }
    }
}
