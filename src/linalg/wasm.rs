#[allow(unused_imports)]
use crate::prelude::*;

use core::arch::wasm32::*;

/// 4 × 4 tile: two f64x2 of `a` by four splats of `b` per `l`, 8 accumulators; a multiply then
/// an add (the scalar kernel's rounding).
///
/// # Safety
/// `a` holds `4k` entries, `b` `(k − 1)·bs + 4`, `out` 16.
pub(super) unsafe fn kernel_simd128(k: usize, a: *const f64, b: *const f64, bs: usize, _rows: usize, out: *mut f64) {
    // SAFETY: the caller's sizes.
    unsafe {
        let mut acc = [f64x2_splat(0.0); 8];
        for l in 0..k {
            let a0 = v128_load(a.add(4 * l) as *const v128);
            let a1 = v128_load(a.add(4 * l + 2) as *const v128);
            for c in 0..4 {
                let bc = v128_load64_splat(b.add(bs * l + c) as *const u64);
                acc[2 * c] = f64x2_add(acc[2 * c], f64x2_mul(a0, bc));
                acc[2 * c + 1] = f64x2_add(acc[2 * c + 1], f64x2_mul(a1, bc));
            }
        }
        for (i, v) in acc.iter().enumerate() {
            v128_store(out.add(2 * i) as *mut v128, *v);
        }
    }
}

/// [`kernel_simd128`] and the tile's write: `C −= acc` two rows at a time and, with `mirror`,
/// the 2 × 2 blocks transposed (two shuffles) into the mirror tile.
///
/// # Safety
/// As [`kernel_simd128`]; `c` and `c_mirror` point at 4 × 4 tiles of stride `ldc` that do
/// not overlap.
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn tile_simd128(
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
        let mut acc = [f64x2_splat(0.0); 8];
        for l in 0..k {
            let a0 = v128_load(a.add(4 * l) as *const v128);
            let a1 = v128_load(a.add(4 * l + 2) as *const v128);
            for c in 0..4 {
                let bc = v128_load64_splat(b.add(bs * l + c) as *const u64);
                acc[2 * c] = f64x2_add(acc[2 * c], f64x2_mul(a0, bc));
                acc[2 * c + 1] = f64x2_add(acc[2 * c + 1], f64x2_mul(a1, bc));
            }
        }
        // acc[2c + h] holds rows 2h, 2h + 1 of column c.
        let mut res = [f64x2_splat(0.0); 8];
        for col in 0..4 {
            for h in 0..2 {
                let at = c.add(col * ldc + 2 * h) as *mut v128;
                let v = f64x2_sub(v128_load(at), acc[2 * col + h]);
                v128_store(at, v);
                res[2 * col + h] = v;
            }
        }
        if mirror {
            // Mirror column r (row r of the tile) = (res[c][r] for c in 0..4), in pairs of columns.
            for h in 0..2 {
                for cp in 0..2 {
                    let (x, y) = (res[2 * (2 * cp) + h], res[2 * (2 * cp + 1) + h]);
                    let lo = i64x2_shuffle::<0, 2>(x, y);
                    let hi = i64x2_shuffle::<1, 3>(x, y);
                    v128_store(c_mirror.add((2 * h) * ldc + 2 * cp) as *mut v128, lo);
                    v128_store(c_mirror.add((2 * h + 1) * ldc + 2 * cp) as *mut v128, hi);
                }
            }
        }
    }
}
