//! Harnesses shared by the fuzz targets (`fuzz/`, libFuzzer) and the corpus replay test
//! (`tests/fuzz_corpus.rs`, run by CI). Each takes arbitrary bytes, must never panic, hang or
//! allocate without bound, and checks what a valid result promises.

use crate::ekf::Config;
use crate::run::{self, RunOptions};
use crate::scene::Scene;
use crate::tracks::{Observation, Tracks, parse_tracks, read_tracks, write_tracks};

/// The track parser: on any text, tracks or a located error; the streaming and chunked readers
/// agree with it; what parses writes back to the same tracks.
pub fn track_parser(data: &[u8]) {
    let streamed = read_tracks(data);
    if let Ok(text) = std::str::from_utf8(data) {
        let parsed = parse_tracks(text);
        assert_eq!(parsed, streamed, "the stream reader agrees with the text parser");
        let mut chunked = crate::tracks::TrackReader::new();
        let fed: Result<(), _> = text
            .char_indices()
            .step_by(7)
            .map(|(i, _)| i)
            .chain(std::iter::once(text.len()))
            .collect::<Vec<_>>()
            .windows(2)
            .try_for_each(|w| chunked.feed(&text[w[0]..w[1]]));
        let chunked = fed.and_then(|_| chunked.finish());
        assert_eq!(chunked.is_ok(), parsed.is_ok(), "the chunked reader agrees with the text parser");
        if let Ok(tracks) = parsed {
            assert_eq!(parse_tracks(&write_tracks(&tracks)).as_ref(), Ok(&tracks), "write ∘ parse");
            assert!(tracks.observations().iter().all(|o| o.u.is_finite() && o.v.is_finite()));
        }
    }
}

/// The scene and config parsers: on any text, a value or an error naming where.
pub fn scene_and_config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(scene) = crate::scene::Scene::from_json(text) {
        // Only simulate what is small enough to finish quickly.
        if scene.points.len() * scene.poses.len() <= 200_000 {
            let sim = crate::scene::simulate(&scene);
            assert!(sim.tracks.observations().iter().all(|o| o.u.is_finite() && o.v.is_finite()));
        }
    }
    let _ = Config::from_json(text);
    let _ = crate::ekf::config::parse_filter_spec(text);
}

/// The whole filter on arbitrary tracks (a fixed camera and config): it finishes, and whatever
/// it reports as a result is finite.
pub fn pipeline(data: &[u8]) {
    // Observations from the bytes: 10 bytes each (frame delta, feature, u, v; the last byte is
    // unused, kept so that the corpus keeps its meaning).
    let mut obs = Vec::new();
    let mut frame = 0u32;
    for c in data.chunks_exact(10).take(3000) {
        frame += u32::from(c[0] % 4);
        let feature = u32::from(u16::from_le_bytes([c[1], c[2]]) % 200);
        let u = f64::from(u32::from_le_bytes([c[3], c[4], c[5], 0])) / 16_777_216.0 * 700.0 - 30.0;
        let v = f64::from(u32::from_le_bytes([c[6], c[7], c[8], 0])) / 16_777_216.0 * 520.0 - 20.0;
        obs.push(Observation { frame, feature, u, v });
    }
    obs.sort_by_key(|o| (o.frame, o.feature));
    obs.dedup_by_key(|o| (o.frame, o.feature));
    let Ok(tracks) = Tracks::new(obs) else { return };
    if tracks.is_empty() {
        return;
    }
    let config = Config::from_json(
        r#"{"camera": {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240,
                       "distortion": {"model": "civera", "k1": 0.05, "k2": 0.01, "dx": 0.01, "dy": 0.01}},
            "filter": {"max_features": 40, "ransac": {}}}"#,
    )
    .expect("the fuzz config is valid");
    let out =
        run::run(&tracks, &config, RunOptions::default(), &mut || 0.0, &mut |_, _| {}).expect("non-empty tracks start");
    assert!(out.report.is_finite(), "a reported value is not finite");
    for p in out.trajectory {
        assert!(p.pose.position.iter().all(|x| x.is_finite()));
    }
    for m in out.map.iter().chain(&out.retired) {
        if let Some(p) = m.position {
            assert!(p.iter().all(|x| x.is_finite()));
        }
    }
}

/// The budgets (issue 11): arbitrary bytes as a scene file and as an experiment (which may not
/// refer to files). Whatever is accepted is within the limits the parsers promise — points ×
/// frames, swaps, pixel noise and coordinates for a scene; runs, seeds and the size of the points
/// for an experiment, whose plan is made and whose first run's scene is checked the same way —
/// and a scene small enough to simulate quickly simulates, within what it asked for.
pub fn limits(data: &[u8]) {
    use crate::experiment::{Experiment, MAX_POINT_BYTES, MAX_RUNS, MAX_SEED, Source};
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(scene) = Scene::from_json(text) {
        scene_within_limits(&scene);
    }
    // An experiment is checked point by point, each as a scene (about 0.15 ms for the room), so
    // one of up to MAX_RUNS points takes seconds: accepted experiments of more than a few
    // thousand points are left to tests/hostile.rs, and here only their refusal is checked.
    let points = serde_json::from_str::<serde_json::Value>(text).ok().map_or(0, |v| match (&v["grid"], &v["list"]) {
        (serde_json::Value::Object(g), _) => {
            g.values().fold(1usize, |n, v| n.saturating_mul(v.as_array().map_or(1, Vec::len)))
        }
        (_, serde_json::Value::Array(l)) => l.len(),
        _ => 1,
    });
    if points > 2000 && points <= MAX_RUNS {
        return;
    }
    let Ok(e) = Experiment::from_json(text, &mut |_| Err("no files".into())) else { return };
    let runs = e.points.len().saturating_mul(e.seeds.len());
    assert!(runs <= MAX_RUNS, "{runs} runs");
    assert!(e.seeds.iter().all(|s| s.is_none_or(|s| s <= MAX_SEED)), "a seed above 2^53");
    // A grid's points hold at most MAX_POINT_BYTES of values; a list's, copies of its entries
    // (each at most a few times its text: `1e5` is written 100000.0).
    let values: usize = e.points.iter().map(Vec::len).sum();
    let bytes: usize = e.points.iter().flatten().map(|v| v.to_string().len() + 16).sum();
    assert!(bytes <= MAX_POINT_BYTES + 4 * text.len() + 16 * values, "{bytes} bytes of point values");
    let plan = e.plan().expect("an accepted experiment plans");
    assert_eq!(plan.len(), runs);
    if let (Some(run), Source::Scene(_)) = (plan.first(), &e.source) {
        let document = e.document(run).expect("an accepted run has its file");
        let scene = Scene::from_json(&document.to_string()).expect("an accepted run's scene is valid");
        scene_within_limits(&scene);
    }
}

/// Asserts what a validated scene promises, and simulates it when that is quick.
fn scene_within_limits(scene: &Scene) {
    use crate::scene::{
        MAX_COORDINATE, MAX_FRAMES, MAX_PIXEL_STD, MAX_POINT_FRAMES, MAX_POINTS, MAX_SWAP_WORK, MAX_SWAPS,
    };
    let (points, frames) = (scene.points.len() as u64, scene.poses.len() as u64);
    assert!((1..=MAX_POINTS as u64).contains(&points), "{points} points");
    assert!((1..=u64::from(MAX_FRAMES)).contains(&frames), "{frames} frames");
    assert!(points * frames <= MAX_POINT_FRAMES, "{points} × {frames} point-frames");
    let swaps = u64::from(scene.corruption.swaps);
    assert!(swaps <= u64::from(MAX_SWAPS) && swaps * points * frames <= MAX_SWAP_WORK, "{swaps} swaps");
    assert!((0.0..=MAX_PIXEL_STD).contains(&scene.pixel_std), "pixel_std {}", scene.pixel_std);
    assert!(scene.points.iter().flatten().all(|x| x.abs() <= MAX_COORDINATE), "a point beyond the limit");
    // Keyframes are within the limit; the smooth curve between them may overshoot them, by at
    // most 2 · 4/27 of the largest difference (the Hermite basis and Catmull–Rom tangents).
    assert!(
        scene.poses.iter().all(|p| p.position.iter().all(|x| x.abs() <= 2.0 * MAX_COORDINATE)),
        "a camera position beyond the limit"
    );
    if points * frames <= 400_000 && swaps * points * frames <= 200_000_000 {
        let sim = crate::scene::simulate(scene);
        assert!(sim.tracks.len() as u64 <= points * frames, "more observations than point-frames");
        assert!(sim.swaps.len() as u64 <= swaps, "more swaps than asked");
        assert!(sim.tracks.observations().iter().all(|o| o.u.is_finite() && o.v.is_finite()));
    }
}
