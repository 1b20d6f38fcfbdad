//! Harnesses shared by the fuzz targets (`fuzz/`, libFuzzer) and the corpus replay test
//! (`tests/fuzz_corpus.rs`, run by CI). Each takes arbitrary bytes, must never panic, hang or
//! allocate without bound, and checks what a valid result promises.

use crate::ekf::Config;
use crate::run::{self, RunOptions};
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
