//! The dense products of the EKF update with SIMD micro-kernels: `C ← C − A Bᵀ`, on the whole of
//! `C` or, for the covariance update `P ← P − W Wᵀ`, on its upper triangle only (half the work of a
//! full product) with each result copied to its mirror image, so that `P` stays exactly symmetric.
//!
//! The driver packs `A` into panels of `MR` rows and `B` into panels of `NR` rows (`k`
//! consecutive short vectors each, zero-padded at the edge), and for every `MR × NR` tile of `C`
//! (above the diagonal, for the triangle) calls a micro-kernel that keeps the tile in registers
//! over the whole `k`, then subtracts it from `C`. The micro-kernels ([`Isa`]):
//!
//! | kernel | tile | where |
//! |---|---|---|
//! | AVX-512F, FMA | 24 × 8 (24 zmm accumulators) | x86-64, detected at run time |
//! | AVX2 + FMA | 8 × 4 (8 ymm accumulators) | x86-64, detected at run time |
//! | simd128 (f64x2 multiply, then add) | 4 × 4 (8 v128 accumulators) | wasm32 built with `+simd128` |
//! | scalar | 4 × 4 | everywhere else, and the reference |
//!
//! This file holds the driver and [`Isa`]; the kernels are in `x86.rs`, `wasm.rs` and `scalar.rs`,
//! and `tests.rs` checks each against a plain triple loop.
//!
//! Every kernel sums each entry over `l = 0, 1, …, k − 1` in order, starting from zero, and
//! subtracts the sum from `C` once. The scalar and simd128 kernels round each product and each sum
//! (wasm has no fused multiply-add), so they give the same bits; the x86 kernels fuse them (FMA),
//! which changes the last bits, as `matrixmultiply`'s FMA kernels did before.
//!
//! [`vectorized`] runs the short elementwise loops of the update (the columns of `P Hᵀ`, the AXPYs
//! of the triangular solve) compiled for AVX2 where the CPU has it: elementwise loops vectorise
//! without reordering any sum, so their results are the same bits as the scalar loops.

#[allow(unused_imports)]
use crate::prelude::*;
use core::sync::atomic::{AtomicU8, Ordering};

/// A family of micro-kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// Plain Rust, one product and one sum at a time.
    Scalar,
    /// x86-64 AVX2 with FMA, 4 lanes.
    Avx2,
    /// x86-64 AVX-512F (with FMA), 8 lanes.
    Avx512,
    /// wasm32 SIMD128, 2 lanes, no FMA.
    Simd128,
}

/// The family in use, chosen once: [`Isa::choose`]'s, or else the fastest this machine runs
/// (0 until then, else [`Isa::code`]; an atomic rather than a `OnceLock`, which `core` lacks).
static IN_USE: AtomicU8 = AtomicU8::new(0);

/// The family in use, set to `init()` if none is yet (the first setter wins, as `OnceLock`'s).
fn in_use_or(init: impl FnOnce() -> Isa) -> Isa {
    let now = IN_USE.load(Ordering::Acquire);
    let code = if now != 0 {
        now
    } else {
        let want = init().code();
        match IN_USE.compare_exchange(0, want, Ordering::AcqRel, Ordering::Acquire) {
            Ok(_) => want,
            Err(set) => set,
        }
    };
    Isa::from_code(code)
}

impl Isa {
    /// The family the products use: the one [`Isa::choose`] set, or else the fastest this machine
    /// (or this wasm build) runs, detected once.
    pub fn detected() -> Isa {
        in_use_or(|| *Isa::available().last().expect("the scalar kernel is always there"))
    }

    /// Makes `isa` the family of every product from now on, for the whole process: the scalar
    /// one has no fused multiply-add and sums in the same order, as the wasm build's kernels, so
    /// that a native run compares with the page's like for like (the rest of the arithmetic may
    /// still part them in the last bits). Refused when `isa` does not run here, or when the
    /// products have already used another family.
    pub fn choose(isa: Isa) -> Result<(), String> {
        if !Isa::available().contains(&isa) {
            return Err(format!("the {} kernels do not run on this machine", isa.name()));
        }
        let in_use = in_use_or(|| isa);
        if in_use == isa { Ok(()) } else { Err(format!("the {} kernels are already in use", in_use.name())) }
    }

    /// The family named `name` ([`Isa::name`]'s names).
    pub fn from_name(name: &str) -> Option<Isa> {
        [Isa::Scalar, Isa::Avx2, Isa::Avx512, Isa::Simd128].into_iter().find(|i| i.name() == name)
    }

    fn code(self) -> u8 {
        self as u8 + 1
    }

    fn from_code(code: u8) -> Isa {
        [Isa::Scalar, Isa::Avx2, Isa::Avx512, Isa::Simd128][usize::from(code - 1)]
    }

    /// Every family this machine runs, slowest first (the scalar one first).
    pub fn available() -> Vec<Isa> {
        #[allow(unused_mut)]
        let mut v = vec![Isa::Scalar];
        // Run-time detection needs std; without it only the scalar kernels run on x86-64.
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        {
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                v.push(Isa::Avx2);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                v.push(Isa::Avx512);
            }
        }
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        v.push(Isa::Simd128);
        v
    }

    /// Its name as docs/benchmarks.md and the benches print it.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Scalar => "scalar",
            Isa::Avx2 => "avx2+fma",
            Isa::Avx512 => "avx512f",
            Isa::Simd128 => "simd128",
        }
    }
}

/// Which entries of `C` a product writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// All of them.
    Full,
    /// `C` is square: the upper triangle (diagonal included) is computed and each entry above the
    /// diagonal is copied to its mirror image below it. The lower triangle is not read.
    UpperMirrored,
}

/// Packing buffers, kept from call to call so that the products do not allocate.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    a: Vec<f64>,
    b: Vec<f64>,
    /// For [`sub_abt_growing`]: the columns of `A` packed so far, the panels' capacity, `A`'s rows.
    a_cols: usize,
    a_cap: usize,
    a_rows: usize,
}

/// A column-major matrix operand: `rows × cols` entries with column stride `ld`.
#[derive(Clone, Copy, Debug)]
pub struct Operand<'a> {
    /// The entries, `data[i + j·ld]` for row `i`, column `j`.
    pub data: &'a [f64],
    /// The column stride (at least `rows`).
    pub ld: usize,
    /// The number of rows.
    pub rows: usize,
}

/// `C ← C − A Bᵀ` with [`Isa::detected`]'s kernels: `c` is column-major with stride `ldc`, of size
/// `a.rows × b.rows`; `A` and `B` have `k` columns. See [`sub_abt_with`].
pub fn sub_abt(c: &mut [f64], ldc: usize, a: Operand, b: Operand, k: usize, shape: Shape, scratch: &mut Scratch) {
    sub_abt_with(Isa::detected(), c, ldc, a, b, k, shape, scratch)
}

/// As [`sub_abt`], for a blocked solve that calls it with the same `A` and more columns each time
/// (`k` grows, at most `capacity`): the columns packed by the calls since the last `restart` are
/// kept, and only the new ones are packed (packing all of `A` for each block would cost
/// `n k² / 32` copies per solve, more than the product for hundreds of measurements).
#[allow(clippy::too_many_arguments)]
pub fn sub_abt_growing(
    c: &mut [f64],
    ldc: usize,
    a: Operand,
    b: Operand,
    k: usize,
    capacity: usize,
    restart: bool,
    scratch: &mut Scratch,
) {
    check_operands(c, ldc, a, b, k, Shape::Full);
    assert!(k <= capacity, "k beyond the capacity");
    if restart || scratch.a_cap != capacity || scratch.a_rows != a.rows {
        scratch.a_cols = 0;
        scratch.a_cap = capacity;
        scratch.a_rows = a.rows;
    }
    assert!(k >= scratch.a_cols, "the columns only grow");
    run_isa(Isa::detected(), c, ldc, a, b, k, Shape::Full, scratch, true)
}

/// `C ← C − A Bᵀ` with the kernels of `isa` (which must be in [`Isa::available`]).
///
/// # Panics
/// If an operand's slice is too short for its size and stride, if the shape is
/// [`Shape::UpperMirrored`] and `C` is not square, or if `isa` is not available here.
#[allow(clippy::too_many_arguments)]
pub fn sub_abt_with(
    isa: Isa,
    c: &mut [f64],
    ldc: usize,
    a: Operand,
    b: Operand,
    k: usize,
    shape: Shape,
    scratch: &mut Scratch,
) {
    check_operands(c, ldc, a, b, k, shape);
    assert!(Isa::available().contains(&isa), "the {} kernels do not run here", isa.name());
    run_isa(isa, c, ldc, a, b, k, shape, scratch, false)
}

/// The panics of [`sub_abt_with`].
fn check_operands(c: &[f64], ldc: usize, a: Operand, b: Operand, k: usize, shape: Shape) {
    let (m, n) = (a.rows, b.rows);
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    assert!(ldc >= m && c.len() >= ldc * (n - 1) + m, "C is too short");
    for (op, what) in [(a, "A"), (b, "B")] {
        assert!(op.ld >= op.rows && op.data.len() >= op.ld * (k - 1) + op.rows, "{what} is too short");
    }
    assert!(shape == Shape::Full || m == n, "the triangle needs a square C");
}

/// [`drive`] with the kernels of `isa`; `growing`: see [`sub_abt_growing`].
#[allow(clippy::too_many_arguments)]
fn run_isa(
    isa: Isa,
    c: &mut [f64],
    ldc: usize,
    a: Operand,
    b: Operand,
    k: usize,
    shape: Shape,
    scratch: &mut Scratch,
    growing: bool,
) {
    if a.rows == 0 || b.rows == 0 || k == 0 {
        return;
    }
    match isa {
        Isa::Scalar => {
            drive::<4, 4>(kernel_scalar::<4, 4>, Some(tile_scalar), c, ldc, a, b, k, shape, scratch, growing)
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => drive::<8, 4>(x86::kernel_avx2, Some(x86::tile_avx2), c, ldc, a, b, k, shape, scratch, growing),
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => drive::<24, 8>(
            x86::kernel_avx512::<3>,
            Some(x86::tile_avx512::<3>),
            c,
            ldc,
            a,
            b,
            k,
            shape,
            scratch,
            growing,
        ),
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        Isa::Simd128 => {
            drive::<4, 4>(wasm::kernel_simd128, Some(wasm::tile_simd128), c, ldc, a, b, k, shape, scratch, growing)
        }
        #[allow(unreachable_patterns)]
        _ => unreachable!("checked above"),
    }
}

/// `P ← P − W Wᵀ` for the symmetric n×n `p` and the n×k `w` (both column-major, packed), on the
/// upper triangle, mirrored.
pub fn syrk_sub(p: &mut [f64], n: usize, w: &[f64], k: usize, scratch: &mut Scratch) {
    let w = Operand { data: w, ld: n, rows: n };
    sub_abt(p, n, w, w, k, Shape::UpperMirrored, scratch)
}

/// Runs `f` compiled for AVX2 where the CPU has it (wasm: as built, with `+simd128` the page's
/// build), so that the elementwise loops inlined into it vectorise 4 lanes wide. The results are
/// the same bits either way (elementwise loops are not reordered). Mark the closure
/// `#[inline(always)]`: a closure that is not inlined into the AVX2 function is compiled for the
/// baseline (SSE2), as are loops over nalgebra's strided iterators (iterate over slices).
#[inline(always)]
pub fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if Isa::detected() != Isa::Scalar {
        // SAFETY: AVX2 was detected at run time.
        return unsafe { x86::with_avx2(f) };
    }
    f()
}

/// A micro-kernel: `out[c·MR + r] = Σ_l a[l·MR + r] · b[l·bs + c]` for the packed panels `a`
/// (k × MR) and `b` (k × NR, `bs ≥ NR` entries apart: NR for B's own panels, MR when B's rows are
/// read from A's panels).
/// The fifth argument is the number of rows of `out` wanted (at most MR; a kernel may compute
/// more).
type Kernel = unsafe fn(usize, *const f64, *const f64, usize, usize, *mut f64);

/// A micro-kernel that also writes a whole tile: as [`Kernel`], then `C[i0.., j0..] −= out` for
/// the `MR × NR` tile of `C` at `c` (column stride `ldc`) and, with `mirror`, the transposed tile
/// to `c_mirror` (the tile `C[j0.., i0..]`, all of it above the diagonal).
type TileKernel = unsafe fn(usize, *const f64, *const f64, usize, *mut f64, *mut f64, *mut f64, usize, bool);

/// Packs the `rows × k` operand into panels of `R` rows: `dst[p·R·k + l·R + r] = src[p·R + r, l]`,
/// zero past the last row. Every entry of the panels is written, so `dst` is only grown, not
/// cleared (a memset of the whole buffer per product otherwise).
fn pack<const R: usize>(dst: &mut Vec<f64>, src: Operand, k: usize) {
    let panels = src.rows.div_ceil(R);
    if dst.len() < panels * R * k {
        dst.resize(panels * R * k, 0.0);
    }
    for p in 0..panels {
        let r0 = p * R;
        let rn = R.min(src.rows - r0);
        let panel = &mut dst[p * R * k..(p + 1) * R * k];
        for l in 0..k {
            let col = &src.data[l * src.ld + r0..l * src.ld + r0 + rn];
            let dst = &mut panel[l * R..(l + 1) * R];
            if rn == R {
                // A fixed-size copy: moves, not a call to memcpy for R entries (slow in wasm).
                let (d, c): (&mut [f64; R], &[f64; R]) = (dst.try_into().unwrap(), col.try_into().unwrap());
                *d = *c;
            } else {
                dst[..rn].copy_from_slice(col);
                dst[rn..].fill(0.0);
            }
        }
    }
}

/// Packs columns `from..to` of the operand into panels of `R` rows holding `cap` columns each:
/// `dst[p·R·cap + l·R + r] = src[p·R + r, l]` (the rest of `dst` as it was: zero, or earlier
/// columns).
fn pack_columns<const R: usize>(dst: &mut [f64], src: Operand, from: usize, to: usize, cap: usize) {
    for p in 0..src.rows.div_ceil(R) {
        let r0 = p * R;
        let rn = R.min(src.rows - r0);
        let panel = &mut dst[p * R * cap..(p + 1) * R * cap];
        for l in from..to {
            let col = &src.data[l * src.ld + r0..l * src.ld + r0 + rn];
            let dst = &mut panel[l * R..l * R + rn];
            if rn == R {
                // As in `pack`: a fixed-size move, not a call to memcpy (slow in wasm).
                let (d, c): (&mut [f64; R], &[f64; R]) = (dst.try_into().unwrap(), col.try_into().unwrap());
                *d = *c;
            } else {
                dst.copy_from_slice(col);
            }
        }
    }
}

/// The blocked product of [`sub_abt_with`] with `MR × NR` tiles.
#[allow(clippy::too_many_arguments)]
fn drive<const MR: usize, const NR: usize>(
    kernel: Kernel,
    tile_kernel: Option<TileKernel>,
    c: &mut [f64],
    ldc: usize,
    a: Operand,
    b: Operand,
    k: usize,
    shape: Shape,
    scratch: &mut Scratch,
    growing: bool,
) {
    let (m, n) = (a.rows, b.rows);
    let upper = shape == Shape::UpperMirrored;
    // A's panels hold `a_stride / MR` columns: k, or the capacity of a growing A.
    let a_stride = if growing {
        let (from, cap) = (scratch.a_cols, scratch.a_cap);
        if from == 0 {
            scratch.a.clear();
            scratch.a.resize(m.div_ceil(MR) * MR * cap, 0.0);
        }
        pack_columns::<MR>(&mut scratch.a, a, from, k, cap);
        scratch.a_cols = k;
        MR * cap
    } else {
        pack::<MR>(&mut scratch.a, a, k);
        MR * k
    };
    // For P − W Wᵀ, B is A: its rows are read from A's panels (NR of the MR rows of a panel, MR
    // entries apart), so W is packed once.
    let shared = upper
        && !growing
        && MR.is_multiple_of(NR)
        && core::ptr::eq(a.data.as_ptr(), b.data.as_ptr())
        && a.ld == b.ld
        && a.rows == b.rows;
    if !shared {
        pack::<NR>(&mut scratch.b, b, k);
    }
    let b_stride = if shared { MR } else { NR };
    let mut out = [0.0f64; 192];
    assert!(MR * NR <= out.len() && 64 % NR == 0);
    // Blocks of NC columns; in each, row panel by row panel, the tiles along the row. So the writes
    // of a block stay within NC columns of C, and those of the mirror image go down MR columns
    // in runs of NC entries (not across all the columns for each tile, which thrashes the TLB).
    const NC: usize = 64;
    for jb in (0..n).step_by(NC) {
        let jb_end = (jb + NC).min(n);
        // For the triangle, the row panels that reach row jb_end − 1.
        let i_end = if upper { jb_end.min(m) } else { m };
        for ip in 0..i_end.div_ceil(MR) {
            let i0 = ip * MR;
            let im = MR.min(m - i0);
            let a_panel = &scratch.a[ip * a_stride..ip * a_stride + MR * k];
            for jp in jb / NR..jb_end.div_ceil(NR) {
                let j0 = jp * NR;
                let jn = NR.min(n - j0);
                if upper && i0 >= j0 + jn {
                    continue;
                }
                let b_panel = if shared {
                    let at = (j0 / MR) * MR * k + j0 % MR;
                    &scratch.a[at..at + (k - 1) * MR + NR]
                } else {
                    &scratch.b[jp * NR * k..(jp + 1) * NR * k]
                };
                if let Some(tile) = tile_kernel
                    && im == MR
                    && jn == NR
                    && (!upper || i0 + MR <= j0)
                {
                    // A whole tile (above the diagonal, on the triangle): the kernel writes it.
                    let tile_at = j0 * ldc + i0;
                    let mirror_at = i0 * ldc + j0;
                    assert!(tile_at + (NR - 1) * ldc + MR <= c.len());
                    assert!(!upper || mirror_at + (MR - 1) * ldc + NR <= c.len());
                    let base = c.as_mut_ptr();
                    let mirror_ptr = if upper { base.wrapping_add(mirror_at) } else { core::ptr::null_mut() };
                    // SAFETY: the panels as below; both tiles lie inside `c` (checked above) and do
                    // not overlap when mirrored (one is above the diagonal, the other below).
                    unsafe {
                        tile(
                            k,
                            a_panel.as_ptr(),
                            b_panel.as_ptr(),
                            b_stride,
                            out.as_mut_ptr(),
                            base.add(tile_at),
                            mirror_ptr,
                            ldc,
                            upper,
                        )
                    };
                    continue;
                }
                // SAFETY: the panels hold k·MR and (k − 1)·bs + NR entries, `out` at least MR·NR, and the kernel
                // only runs where `sub_abt_with` found its instruction set.
                // The rows the write below uses: on the triangle, those down to the tile's last column.
                let wanted = if upper { im.min(j0 + jn - i0) } else { im };
                unsafe { kernel(k, a_panel.as_ptr(), b_panel.as_ptr(), b_stride, wanted, out.as_mut_ptr()) };
                // `out` becomes the tile's new values (rows i ≤ j only, on the triangle).
                for cc in 0..jn {
                    let j = j0 + cc;
                    let rows = if upper { im.min((j + 1).saturating_sub(i0)) } else { im };
                    let col = &mut c[j * ldc + i0..j * ldc + i0 + rows];
                    for (v, s) in col.iter_mut().zip(&mut out[cc * MR..cc * MR + rows]) {
                        *s = *v - *s;
                        *v = *s;
                    }
                }
                if upper {
                    // The mirror image of the entries above the diagonal, C[j, i] ← C[i, j] for i < j,
                    // written along column i (contiguous over j).
                    for r in 0..im {
                        let i = i0 + r;
                        let from = j0.max(i + 1);
                        if from < j0 + jn {
                            let row = &mut c[i * ldc + from..i * ldc + j0 + jn];
                            for (v, cc) in row.iter_mut().zip(from - j0..) {
                                *v = out[cc * MR + r];
                            }
                        }
                    }
                }
            }
        }
    }
}

mod scalar;
use scalar::{kernel_scalar, tile_scalar};

#[cfg(target_arch = "x86_64")]
mod x86;

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod wasm;

#[cfg(test)]
mod tests;
