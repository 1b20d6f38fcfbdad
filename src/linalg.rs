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
//! Every kernel sums each entry over `l = 0, 1, …, k − 1` in order, starting from zero, and
//! subtracts the sum from `C` once. The scalar and simd128 kernels round each product and each sum
//! (wasm has no fused multiply-add), so they give the same bits; the x86 kernels fuse them (FMA),
//! which changes the last bits, as `matrixmultiply`'s FMA kernels did before.
//!
//! [`vectorized`] runs the short elementwise loops of the update (the columns of `P Hᵀ`, the AXPYs
//! of the triangular solve) compiled for AVX2 where the CPU has it: elementwise loops vectorise
//! without reordering any sum, so their results are the same bits as the scalar loops.

use std::sync::OnceLock;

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

/// The family in use, chosen once: [`Isa::choose`]'s, or else the fastest this machine runs.
static IN_USE: OnceLock<Isa> = OnceLock::new();

impl Isa {
    /// The family the products use: the one [`Isa::choose`] set, or else the fastest this machine
    /// (or this wasm build) runs, detected once.
    pub fn detected() -> Isa {
        *IN_USE.get_or_init(|| *Isa::available().last().expect("the scalar kernel is always there"))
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
        let in_use = *IN_USE.get_or_init(|| isa);
        if in_use == isa { Ok(()) } else { Err(format!("the {} kernels are already in use", in_use.name())) }
    }

    /// The family named `name` ([`Isa::name`]'s names).
    pub fn from_name(name: &str) -> Option<Isa> {
        [Isa::Scalar, Isa::Avx2, Isa::Avx512, Isa::Simd128].into_iter().find(|i| i.name() == name)
    }

    /// Every family this machine runs, slowest first (the scalar one first).
    pub fn available() -> Vec<Isa> {
        #[allow(unused_mut)]
        let mut v = vec![Isa::Scalar];
        #[cfg(target_arch = "x86_64")]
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
        && std::ptr::eq(a.data.as_ptr(), b.data.as_ptr())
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
                    let mirror_ptr = if upper { base.wrapping_add(mirror_at) } else { std::ptr::null_mut() };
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
unsafe fn tile_scalar(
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
unsafe fn kernel_scalar<const MR: usize, const NR: usize>(
    k: usize,
    a: *const f64,
    b: *const f64,
    bs: usize,
    _rows: usize,
    out: *mut f64,
) {
    let mut acc = [[0.0f64; MR]; NR];
    // SAFETY: the caller's sizes.
    let (a, b) = unsafe { (std::slice::from_raw_parts(a, k * MR), std::slice::from_raw_parts(b, (k - 1) * bs + NR)) };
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

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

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
                let av: [__m512d; H] = std::array::from_fn(|h| _mm512_loadu_pd(a.add(a_stride * l + 8 * h)));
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
                    let rows = transpose8(std::array::from_fn(|col| acc[col][h]));
                    for (r, v) in rows.iter().enumerate() {
                        _mm512_storeu_pd(c_mirror.add((8 * h + r) * ldc), *v);
                    }
                }
            }
        }
    }
}

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod wasm {
    use core::arch::wasm32::*;

    /// 4 × 4 tile: two f64x2 of `a` by four splats of `b` per `l`, 8 accumulators; a multiply then
    /// an add (the scalar kernel's rounding).
    ///
    /// # Safety
    /// `a` holds `4k` entries, `b` `(k − 1)·bs + 4`, `out` 16.
    pub(super) unsafe fn kernel_simd128(
        k: usize,
        a: *const f64,
        b: *const f64,
        bs: usize,
        _rows: usize,
        out: *mut f64,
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{RngCore, SeedableRng};

    fn random(rng: &mut ChaCha8Rng, len: usize) -> Vec<f64> {
        (0..len).map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0).collect()
    }

    /// The plain triple loop: `C[i, j] − Σ_l A[i, l] B[j, l]`.
    fn reference(c: &[f64], ldc: usize, a: Operand, b: Operand, k: usize) -> Vec<f64> {
        let mut out = c.to_vec();
        for j in 0..b.rows {
            for i in 0..a.rows {
                let s: f64 = (0..k).map(|l| a.data[i + l * a.ld] * b.data[j + l * b.ld]).sum();
                out[i + j * ldc] -= s;
            }
        }
        out
    }

    #[test]
    fn every_kernel_matches_the_triple_loop_on_odd_sizes() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut scratch = Scratch::default();
        for &(m, n, k) in &[(1, 1, 1), (3, 5, 1), (17, 9, 2), (33, 31, 7), (64, 64, 60), (101, 23, 13), (5, 130, 3)] {
            for extra in [0, 3] {
                let (lda, ldb, ldc) = (m + extra, n + extra, m + 2 * extra);
                let a = random(&mut rng, lda * k);
                let b = random(&mut rng, ldb * k);
                let c0 = random(&mut rng, ldc * n);
                let (oa, ob) = (Operand { data: &a, ld: lda, rows: m }, Operand { data: &b, ld: ldb, rows: n });
                let want = reference(&c0, ldc, oa, ob, k);
                for isa in Isa::available() {
                    let mut c = c0.clone();
                    sub_abt_with(isa, &mut c, ldc, oa, ob, k, Shape::Full, &mut scratch);
                    for j in 0..n {
                        for i in 0..ldc {
                            let (g, w) = (c[i + j * ldc], want[i + j * ldc]);
                            if i >= m {
                                assert_eq!(g, c0[i + j * ldc], "{isa:?}: padding row {i} untouched");
                            } else {
                                assert!(
                                    (g - w).abs() <= 1e-13 * k as f64,
                                    "{isa:?} {m}×{n}×{k} at ({i}, {j}): {g} vs {w}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_triangle_is_computed_mirrored_and_the_lower_half_is_not_read() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut scratch = Scratch::default();
        for &(n, k) in &[(1, 1), (2, 3), (7, 1), (13, 26), (40, 9), (129, 50), (613, 94)] {
            let w = random(&mut rng, n * k);
            let mut p0 = random(&mut rng, n * n);
            for j in 0..n {
                for i in 0..j {
                    p0[j + i * n] = p0[i + j * n];
                }
            }
            let ow = Operand { data: &w, ld: n, rows: n };
            let want = reference(&p0, n, ow, ow, k);
            // The lower triangle holds garbage: it must be overwritten, not read.
            let mut garbage = p0.clone();
            for j in 0..n {
                for i in j + 1..n {
                    garbage[i + j * n] = f64::NAN;
                }
            }
            for isa in Isa::available() {
                let mut p = garbage.clone();
                sub_abt_with(isa, &mut p, n, ow, ow, k, Shape::UpperMirrored, &mut scratch);
                for j in 0..n {
                    for i in 0..n {
                        let (g, e) = (p[i + j * n], want[i.min(j) + i.max(j) * n]);
                        assert!((g - e).abs() <= 1e-13 * k as f64, "{isa:?} n {n} k {k} ({i}, {j}): {g} vs {e}");
                        assert_eq!(g.to_bits(), p[j + i * n].to_bits(), "exactly symmetric");
                    }
                }
            }
        }
    }

    #[test]
    fn a_family_is_named_as_printed_and_one_that_does_not_run_here_is_refused() {
        for isa in [Isa::Scalar, Isa::Avx2, Isa::Avx512, Isa::Simd128] {
            assert_eq!(Isa::from_name(isa.name()), Some(isa));
        }
        assert_eq!(Isa::from_name("sse9"), None);
        // Refused before anything is set, so that the other tests keep the detected family.
        let missing = [Isa::Avx2, Isa::Avx512, Isa::Simd128].into_iter().find(|i| !Isa::available().contains(i));
        if let Some(isa) = missing {
            assert!(Isa::choose(isa).unwrap_err().contains("do not run on this machine"));
        }
        assert_eq!(Isa::choose(Isa::detected()), Ok(()), "the family in use can be chosen again");
    }

    #[test]
    fn kernels_without_fma_give_the_scalar_bits() {
        // The scalar kernel is the triple loop's order: the same bits as a left-to-right sum.
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let (m, n, k) = (37, 11, 29);
        let a = random(&mut rng, m * k);
        let b = random(&mut rng, n * k);
        let c0 = random(&mut rng, m * n);
        let (oa, ob) = (Operand { data: &a, ld: m, rows: m }, Operand { data: &b, ld: n, rows: n });
        let mut want = c0.clone();
        for j in 0..n {
            for i in 0..m {
                let mut s = 0.0;
                for l in 0..k {
                    s += a[i + l * m] * b[j + l * n];
                }
                want[i + j * m] -= s;
            }
        }
        for isa in Isa::available().into_iter().filter(|i| matches!(i, Isa::Scalar | Isa::Simd128)) {
            let mut c = c0.clone();
            sub_abt_with(isa, &mut c, m, oa, ob, k, Shape::Full, &mut Scratch::default());
            assert_eq!(c, want, "{isa:?}");
        }
    }

    #[test]
    fn a_growing_a_gives_the_bits_of_a_fresh_packing() {
        // The solve's pattern: the same A with more columns each call, B a different block each.
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let (n, cap) = (45, 53);
        let a = random(&mut rng, n * cap);
        let l = random(&mut rng, cap * cap);
        let mut grown = Scratch::default();
        for (call, j0) in (16..cap).step_by(16).enumerate() {
            let rows = 16.min(cap - j0);
            let (oa, ob) = (Operand { data: &a, ld: n, rows: n }, Operand { data: &l[j0..], ld: cap, rows });
            let c0 = random(&mut rng, n * rows);
            let (mut c1, mut c2) = (c0.clone(), c0.clone());
            sub_abt_growing(&mut c1, n, oa, ob, j0, cap, call == 0, &mut grown);
            sub_abt(&mut c2, n, oa, ob, j0, Shape::Full, &mut Scratch::default());
            assert_eq!(c1, c2, "call {call}");
        }
    }
}
