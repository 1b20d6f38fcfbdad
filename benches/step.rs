//! The filter's `step` against the number of features in the state, with about 30 and about 60
//! measured per frame ([`StepCase`], the same frames as `benches/wasm-step.mjs` steps in wasm);
//! the covariance update alone; a plain dense product of the state's size, so that the update's
//! FLOP rate can be read as a fraction of what the machine does; and `P − W Wᵀ` alone through the
//! old `matrixmultiply` path and each of `linalg`'s kernels that runs here.
//!
//! `cargo bench --bench step` (criterion, then the summary lines); `cargo bench --bench step --
//! nomatch` prints only the summary (criterion's own runs are filtered out).

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use monoslam::ekf::update::{self, Measurement, Workspace};
use monoslam::ekf::{Slam, measurement};
use monoslam::linalg::{Isa, Operand, Scratch, Shape, sub_abt_with};
use monoslam::run::bench::{STRETCH, StepCase};
use monoslam::tracks::Tracks;
use nalgebra::{DMatrix, DMatrixView, Vector2};
use std::hint::black_box;
use std::time::Instant;

/// `examples/scenes/room-loop.json`, a 1,000-frame loop through the room: the camera sees every
/// wall, so a state with `max_missed` = ∞ fills with features that are out of view while the
/// target number are in view.
fn loop_scene() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/room-loop.json")).unwrap()
}

/// The measurements `step` would update with at `frame`, after its prediction.
fn measurements(slam: &Slam, frame: u32, tracks: &Tracks) -> (monoslam::ekf::state::State, Vec<Measurement>) {
    let mut state = slam.state().clone();
    let cfg = slam.config();
    let dt = f64::from(frame - slam.last_frame().unwrap()) / cfg.fps;
    state.predict(dt, cfg.linear_accel_std, cfg.angular_accel_std);
    let c = state.camera();
    let ms = tracks
        .frame(frame)
        .iter()
        .filter_map(|o| {
            let i = state.index_of(o.feature)?;
            let f = state.features()[i];
            let p = measurement::predict(slam.camera(), f.kind, state.feature_mean(i), &c.position, c.rotation).ok()?;
            Some(Measurement {
                feature_id: o.feature,
                offset: f.offset,
                kind: f.kind,
                z: Vector2::new(o.u, o.v),
                h: p.pixel,
                d_camera: p.d_camera,
                d_feature: p.d_feature,
                extra_noise: nalgebra::Matrix2::zeros(),
            })
        })
        .collect();
    (state, ms)
}

/// Median seconds of `run` over `reps` runs, each on a fresh `setup()` made outside the timer.
fn median_secs<T>(reps: usize, mut setup: impl FnMut() -> T, mut run: impl FnMut(T)) -> f64 {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let input = setup();
            let t0 = Instant::now();
            run(input);
            t0.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[reps / 2]
}

/// `P − W Wᵀ` as the update did before `linalg`: `matrixmultiply`'s GEMM (through nalgebra) on
/// the upper triangle by 96-column blocks, each block mirrored right after.
fn syrk_matrixmultiply(p: &mut DMatrix<f64>, w: &[f64], k: usize) {
    let n = p.nrows();
    let w = DMatrixView::from_slice(w, n, k);
    const BLOCK: usize = 96;
    let mut c0 = 0;
    while c0 < n {
        let c1 = (c0 + BLOCK).min(n);
        p.view_mut((0, c0), (c1, c1 - c0)).gemm(-1.0, &w.rows(0, c1), &w.rows(c0, c1 - c0).transpose(), 1.0);
        let data = p.as_mut_slice();
        for j in 0..c1 {
            for i in c0.max(j + 1)..c1 {
                data[j * n + i] = data[i * n + j];
            }
        }
        c0 = c1;
    }
}

/// Medians of interleaved timings (one of each per round, so that the machine's load falls on all
/// alike), seconds.
fn interleaved_medians(rounds: usize, runs: &mut [&mut dyn FnMut()]) -> Vec<f64> {
    let mut t = vec![Vec::with_capacity(rounds); runs.len()];
    for _ in 0..rounds {
        for (run, t) in runs.iter_mut().zip(&mut t) {
            let t0 = Instant::now();
            run();
            t.push(t0.elapsed().as_secs_f64());
        }
    }
    t.into_iter()
        .map(|mut v| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        })
        .collect()
}

/// The cases: (features in the state, measured per frame). With 25 features, 60 measured is the
/// 30 case (all 25 are measured), so it is left out.
const CASES: [(usize, usize); 7] = [(25, 30), (50, 30), (100, 30), (200, 30), (50, 60), (100, 60), (200, 60)];

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("filter");
    group.sample_size(30);
    let summary = std::env::args().any(|a| a == "--bench");
    if summary {
        let isas: Vec<&str> = Isa::available().iter().map(|i| i.name()).collect();
        println!("kernels here: {} (used: {})", isas.join(", "), Isa::detected().name());
    }
    let scene = loop_scene();
    for (n_features, target) in CASES {
        let case = StepCase::new(&scene, n_features, target).unwrap();
        let (slam, frame, tracks) = (case.slam(), case.frame(), case.tracks());
        let n = case.dim();
        let (state, ms) = measurements(slam, frame, tracks);
        let k = 2 * ms.len();
        let var = slam.config().pixel_std.powi(2);
        let id = if target == 30 { n_features.to_string() } else { format!("{n_features}_m{target}") };
        group.bench_with_input(BenchmarkId::new("step_x20", &id), &n_features, |b, _| {
            b.iter_batched(|| slam.clone(), |s| black_box(case.stretch(s).unwrap()), BatchSize::LargeInput)
        });
        group.bench_with_input(BenchmarkId::new("covariance_update", &id), &n_features, |b, _| {
            b.iter_batched(
                || (state.clone(), Workspace::default()),
                |(mut s, mut ws)| black_box(update::update(&mut s, &ms, var, &mut ws, false).unwrap()),
                BatchSize::LargeInput,
            )
        });
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 31 + j * 17) % 97) as f64 * 0.01);
        let mut out = DMatrix::zeros(n, n);
        group.bench_with_input(BenchmarkId::new("dense_product", &id), &n_features, |b, _| {
            b.iter(|| out.gemm(1.0, black_box(&a), black_box(&a), 0.0))
        });
        // A summary with the rates (medians of our own repeats, for the README); only under
        // `cargo bench`, not when `cargo test` runs each benchmark once.
        if !summary {
            continue;
        }
        let t_step =
            median_secs(31, || slam.clone(), |s| drop(black_box(case.stretch(s).unwrap()))) / f64::from(STRETCH);
        let t_update = median_secs(
            101,
            || (state.clone(), Workspace::default()),
            |(mut s, mut ws)| {
                black_box(update::update(&mut s, &ms, var, &mut ws, false).unwrap());
            },
        );
        let t_gemm = median_secs(21, || (), |_| out.gemm(1.0, &a, &a, 0.0));
        // Useful flops of the symmetric rank-k update P − W Wᵀ: n(n+1)/2 entries × k multiply-adds.
        let update_flops = (n * (n + 1) * k) as f64;
        let gemm_flops = 2.0 * (n as f64).powi(3);
        println!(
            "features {n_features:3}  n {n:4}  measured {:2}  step {:.3} ms  update {:.3} ms = {:.1} GFLOP/s  dense {n}×{n} product {:.1} GFLOP/s  ratio {:.0} %",
            ms.len(),
            t_step * 1e3,
            t_update * 1e3,
            update_flops / t_update * 1e-9,
            gemm_flops / t_gemm * 1e-9,
            100.0 * (update_flops / t_update) / (gemm_flops / t_gemm)
        );
        // P − W Wᵀ alone at this n and k: the old matrixmultiply path against each kernel, one run
        // of each per round (P drifts from run to run; its values do not matter to the time).
        let w: Vec<f64> = (0..n * k).map(|i| ((i * 7919) % 1009) as f64 * 1e-4 - 0.05).collect();
        let wo = Operand { data: &w, ld: n, rows: n };
        let mut p_mm = state.p.clone();
        let mut runs: Vec<Box<dyn FnMut()>> = vec![Box::new(|| syrk_matrixmultiply(&mut p_mm, &w, k))];
        for isa in Isa::available() {
            let mut p = state.p.clone();
            let mut scratch = Scratch::default();
            runs.push(Box::new(move || {
                sub_abt_with(isa, p.as_mut_slice(), n, wo, wo, k, Shape::UpperMirrored, &mut scratch)
            }));
        }
        let mut refs: Vec<&mut dyn FnMut()> = runs.iter_mut().map(|r| &mut **r as &mut dyn FnMut()).collect();
        let t = interleaved_medians(41, &mut refs);
        let line: Vec<String> = std::iter::once("matrixmultiply")
            .chain(Isa::available().iter().map(|i| i.name()))
            .zip(&t)
            .map(|(name, t)| format!("{name} {:.3} ms = {:.1} GFLOP/s", t * 1e3, update_flops / t * 1e-9))
            .collect();
        println!("    P − W Wᵀ (n {n}, k {k}): {}", line.join(", "));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
