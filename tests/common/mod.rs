//! Shared by the native and the wasm tests.
#![allow(dead_code)]

use serde_json::Value;

#[cfg(all(unix, not(target_arch = "wasm32")))]
pub mod caps;
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;

/// Asserts that two JSON values agree: the same keys and types, strings equal, numbers within
/// `rel` relative (with `rel` as the absolute floor near zero). Keys in `skip` are not compared.
pub fn assert_json_close(a: &Value, b: &Value, rel: f64, skip: &[&str], path: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= rel * x.abs().max(y.abs()).max(1.0), "{path}: {x} vs {y}");
        }
        (Value::Object(x), Value::Object(y)) => {
            let keys = |o: &serde_json::Map<String, Value>| {
                let mut k: Vec<String> = o.keys().filter(|k| !skip.contains(&k.as_str())).cloned().collect();
                k.sort();
                k
            };
            assert_eq!(keys(x), keys(y), "{path}: keys differ");
            for k in keys(x) {
                assert_json_close(&x[&k], &y[&k], rel, skip, &format!("{path}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: lengths differ");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                assert_json_close(p, q, rel, skip, &format!("{path}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

/// The scene of the golden run, its golden report, and the simulator's golden tracks.
pub const RUN_SCENE: &str = include_str!("../golden/run-scene.json");
pub const RUN_REPORT: &str = include_str!("../golden/run-report.json");
pub const SMALL_SCENE: &str = include_str!("../golden/small-scene.json");
pub const SMALL_TRACKS: &str = include_str!("../golden/small-tracks.txt");
pub const SWEEP_EXPERIMENT: &str = include_str!("../golden/sweep-experiment.json");
pub const SWEEP_SUMMARY: &str = include_str!("../golden/sweep-summary.csv");

/// A CSV without its last column (the time, which differs from run to run).
pub fn without_time(csv: &str) -> String {
    csv.lines().map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a)).collect::<Vec<_>>().join("\n")
}

/// The real s3 tracks and camera: the repository's copy in `data/s3/` (or `MONOSLAM_S3_DIR`, e.g. to
/// run the same tests on another drive).
#[cfg(not(target_arch = "wasm32"))]
pub fn s3_dir() -> std::path::PathBuf {
    let dir = std::env::var_os("MONOSLAM_S3_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/s3"));
    assert!(dir.join("tracks.txt").exists(), "the s3 data is expected at {} (or set MONOSLAM_S3_DIR)", dir.display());
    dir
}

/// Frames 0–11 of the real s3 drive (data/s3/frames, 640×480 grey JPEG).
pub const S3_FRAMES: [&[u8]; 12] = [
    include_bytes!("../../data/s3/frames/00000.jpg"),
    include_bytes!("../../data/s3/frames/00001.jpg"),
    include_bytes!("../../data/s3/frames/00002.jpg"),
    include_bytes!("../../data/s3/frames/00003.jpg"),
    include_bytes!("../../data/s3/frames/00004.jpg"),
    include_bytes!("../../data/s3/frames/00005.jpg"),
    include_bytes!("../../data/s3/frames/00006.jpg"),
    include_bytes!("../../data/s3/frames/00007.jpg"),
    include_bytes!("../../data/s3/frames/00008.jpg"),
    include_bytes!("../../data/s3/frames/00009.jpg"),
    include_bytes!("../../data/s3/frames/00010.jpg"),
    include_bytes!("../../data/s3/frames/00011.jpg"),
];

/// The tracks of [`S3_FRAMES`] with the default tracker, as made natively by
/// `monoslam track data/s3/frames --out tests/golden/s3-track-frames0-11.txt`.
pub const S3_TRACK_GOLDEN: &str = include_str!("../golden/s3-track-frames0-11.txt");

/// [`S3_FRAMES`] decoded to grey bytes, with their size.
pub fn s3_gray_frames() -> Vec<(u32, u32, Vec<u8>)> {
    S3_FRAMES
        .iter()
        .map(|bytes| {
            let g = image::load_from_memory_with_format(bytes, image::ImageFormat::Jpeg).unwrap().into_luma8();
            (g.width(), g.height(), g.into_raw())
        })
        .collect()
}
