//! The filter's `step` against the number of features in the state, with about 30 measured per
//! frame; the covariance update alone; and a plain dense product of the state's size, so that the
//! update's FLOP rate can be read as a fraction of what the machine does.
//!
//! `cargo bench --bench step`; each case prints its state size n, measured count m and rates.

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use monoslam::ekf::update::{self, Measurement, Workspace};
use monoslam::ekf::{Config, Slam, measurement};
use monoslam::run::{Truth, init_from_truth};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::Tracks;
use nalgebra::{DMatrix, Vector2};
use std::hint::black_box;
use std::time::Instant;

/// `examples/scenes/room-loop.json`, a 1,000-frame loop through the room: the camera sees every
/// wall, so a state with `max_missed` = ∞ fills with features that are out of view while about 30
/// are in view.
fn loop_scene() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/room-loop.json")).unwrap()
}

/// Consecutive frames stepped per timing, so that one step is the mean over a stretch of the run.
const STRETCH: u32 = 20;

/// The filter just before a frame at which it holds `n_features` inverse-depth features
/// (conversion to XYZ is off) and measures 25–35; frames from there on are stepped.
fn situation(n_features: usize) -> (Slam, u32, Tracks) {
    let text = loop_scene();
    let scene = Scene::from_json(&text).unwrap();
    let mut config = Config::from_json(&text).unwrap();
    let sim = simulate(&scene);
    init_from_truth(&mut config, &Truth::from_frames(&sim.truth), 0).unwrap();
    config.filter.max_features = Some(n_features);
    config.filter.target_measured = Some(30);
    config.filter.max_missed = u32::MAX;
    config.filter.linearity_threshold = 0.0;
    let mut slam = Slam::new(config.camera, config.filter);
    for frame in 0..1000u32 {
        let before = slam.clone();
        let e = slam.step(frame, sim.tracks.frame(frame)).unwrap();
        if e.features_in_state == n_features && (25..=35).contains(&e.measured) && frame > 0 && frame + STRETCH < 1000 {
            return (before, frame, sim.tracks);
        }
    }
    panic!("no frame with {n_features} features and about 30 measured");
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

/// Steps `slam` over `STRETCH` frames from `frame`.
fn stretch(mut slam: Slam, frame: u32, tracks: &Tracks) -> Slam {
    for f in frame..frame + STRETCH {
        slam.step(f, tracks.frame(f)).unwrap();
    }
    slam
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("filter");
    group.sample_size(30);
    for n_features in [25usize, 50, 100, 200] {
        let (slam, frame, tracks) = situation(n_features);
        let n = slam.state().dim();
        let (state, ms) = measurements(&slam, frame, &tracks);
        let k = 2 * ms.len();
        let var = slam.config().pixel_std.powi(2);
        group.bench_with_input(BenchmarkId::new("step_x20", n_features), &n_features, |b, _| {
            b.iter_batched(|| slam.clone(), |s| black_box(stretch(s, frame, &tracks)), BatchSize::LargeInput)
        });
        group.bench_with_input(BenchmarkId::new("covariance_update", n_features), &n_features, |b, _| {
            b.iter_batched(
                || (state.clone(), Workspace::default()),
                |(mut s, mut ws)| black_box(update::update(&mut s, &ms, var, &mut ws, false).unwrap()),
                BatchSize::LargeInput,
            )
        });
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 31 + j * 17) % 97) as f64 * 0.01);
        let mut out = DMatrix::zeros(n, n);
        group.bench_with_input(BenchmarkId::new("dense_product", n_features), &n_features, |b, _| {
            b.iter(|| out.gemm(1.0, black_box(&a), black_box(&a), 0.0))
        });
        // A one-line summary with the rates (medians of our own repeats, for the README); only under
        // `cargo bench`, not when `cargo test` runs each benchmark once.
        if !std::env::args().any(|a| a == "--bench") {
            continue;
        }
        let t_step =
            median_secs(31, || slam.clone(), |s| drop(black_box(stretch(s, frame, &tracks)))) / f64::from(STRETCH);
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
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
