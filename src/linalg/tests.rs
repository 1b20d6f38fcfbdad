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
                            assert!((g - w).abs() <= 1e-13 * k as f64, "{isa:?} {m}×{n}×{k} at ({i}, {j}): {g} vs {w}");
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
