//! The feature tracker on the real s3 frames (data/s3/frames 0–11, 640×480): a fresh tracker over
//! the 12 frames (detection of up to 150 corners in the first, then about 150 tracks followed
//! and topped up per frame), decoding apart. Throughput is in frames.
//!
//! `cargo bench --bench track`; OpenCV's figure on the same frames comes from
//! `scripts/track-compare.py` (README, "The tracker").

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use monoslam::spec::TrackerConfig;
use monoslam::tracker::Tracker;
use std::hint::black_box;

fn frames() -> Vec<Vec<u8>> {
    (0..12)
        .map(|k| {
            let path = format!("{}/data/s3/frames/{k:05}.jpg", env!("CARGO_MANIFEST_DIR"));
            image::open(path).unwrap().into_luma8().into_raw()
        })
        .collect()
}

fn track(c: &mut Criterion) {
    let frames = frames();
    let mut group = c.benchmark_group("track");
    group.throughput(Throughput::Elements(frames.len() as u64));
    group.bench_function("s3 frames 0-11, 640x480, 150 tracks", |b| {
        b.iter(|| {
            let mut t = Tracker::new(TrackerConfig::default(), 640, 480, None).unwrap();
            for f in &frames {
                black_box(t.track(f).unwrap().len());
            }
            t.stats().followed
        })
    });
    group.finish();
}

criterion_group!(benches, track);
criterion_main!(benches);
