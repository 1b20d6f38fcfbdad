//! The scalar micro-kernel: the reference every SIMD kernel matches, and the kernel wherever no
//! SIMD one applies (see the module above for the tile and the order of the sums), with the
//! write of its tile into `C`.

#[allow(unused_imports)]
use crate::prelude::*;
/// The write of a whole tile from the kernel's `out`: `C −= out` column by column (fixed trip
/// counts, so that it vectorises), `out` becoming the new values, then with `mirror` the
/// transposed tile.
///
/// # Safety
/// `out` holds `MR·NR` entries; `c` and (with `mirror`) `c_mirror` point at `MR × NR` and
/// `NR × MR` tiles of stride `ldc` that do not overlap.
#[inline(always)]
unsafe fn write_tile<const MR: usize, const NR: usize>(
    out: *mut f64,
    c: *mut f64,
    c_mirror: *mut f64,
    ldc: usize,
    mirror: bool,
) {
    // SAFETY: the caller's sizes.
    unsafe {
        for col in 0..NR {
            for r in 0..MR {
                let at = c.add(col * ldc + r);
                let v = *at - *out.add(col * MR + r);
                *at = v;
                *out.add(col * MR + r) = v;
            }
        }
        if mirror {
            for r in 0..MR {
                for col in 0..NR {
                    *c_mirror.add(r * ldc + col) = *out.add(col * MR + r);
                }
            }
        }
    }
}

/// [`kernel_scalar`] with [`write_tile`].
///
/// # Safety
/// As both.
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn tile_scalar(
    k: usize,
    a: *const f64,
    b: *const f64,
    bs: usize,
    out: *mut f64,
    c: *mut f64,
    c_mirror: *mut f64,
    ldc: usize,
    mirror: bool,
) {
    // SAFETY: the caller's.
    unsafe {
        kernel_scalar::<4, 4>(k, a, b, bs, 4, out);
        write_tile::<4, 4>(out, c, c_mirror, ldc, mirror);
    }
}

/// The reference kernel: each entry summed in `l` order, products and sums rounded one by one.
///
/// # Safety
/// `a` holds `k·MR` entries, `b` `(k − 1)·bs + NR`, `out` `MR·NR`.
pub(super) unsafe fn kernel_scalar<const MR: usize, const NR: usize>(
    k: usize,
    a: *const f64,
    b: *const f64,
    bs: usize,
    _rows: usize,
    out: *mut f64,
) {
    let mut acc = [[0.0f64; MR]; NR];
    // SAFETY: the caller's sizes.
    let (a, b) = unsafe { (core::slice::from_raw_parts(a, k * MR), core::slice::from_raw_parts(b, (k - 1) * bs + NR)) };
    for l in 0..k {
        let av = &a[l * MR..(l + 1) * MR];
        for (c, acc_c) in acc.iter_mut().enumerate() {
            let bv = b[l * bs + c];
            for (s, x) in acc_c.iter_mut().zip(av) {
                *s += x * bv;
            }
        }
    }
    for (c, acc_c) in acc.iter().enumerate() {
        for (r, s) in acc_c.iter().enumerate() {
            // SAFETY: c·MR + r < MR·NR.
            unsafe { *out.add(c * MR + r) = *s };
        }
    }
}
