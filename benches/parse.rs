//! Parsing a 100 MB track file (5 million lines) from memory: the text parser and the streaming
//! reader. `cargo bench --bench parse`.

use criterion::{Criterion, criterion_group, criterion_main};
use monoslam::tracks::{parse_tracks, read_tracks};
use std::fmt::Write;
use std::hint::black_box;

/// 50,000 frames of 50 features with six-decimal pixels: 5,000,000 lines, about 107 MB.
fn big_file() -> String {
    let mut text = String::with_capacity(110 << 20);
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for frame in 0..50_000u32 {
        for feature in frame % 7..frame % 7 + 50 {
            let _ = writeln!(text, "{frame} {feature} 0 {:.6}", 640.0 * next());
            let _ = writeln!(text, "{frame} {feature} 1 {:.6}", 480.0 * next());
        }
    }
    text
}

fn bench(c: &mut Criterion) {
    let text = big_file();
    let mut group = c.benchmark_group("parse_100MB");
    group.sample_size(10);
    group.bench_function("parse_tracks", |b| b.iter(|| black_box(parse_tracks(&text).unwrap())));
    group.bench_function("read_tracks", |b| b.iter(|| black_box(read_tracks(text.as_bytes()).unwrap())));
    group.finish();
    if std::env::args().any(|a| a == "--bench") {
        println!("{} MB, {} lines", text.len() >> 20, text.lines().count());
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
