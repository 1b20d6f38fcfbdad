//! The simulator on the room (300 frames, 1,000 points): scene parsing and simulation, and
//! writing the track file. `cargo bench --bench simulate`.

use criterion::{Criterion, criterion_group, criterion_main};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::write_tracks;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/data/builtin/room.json")).unwrap();
    let scene = Scene::from_json(&text).unwrap();
    assert_eq!((scene.poses.len(), scene.points.len()), (300, 1000));
    let mut group = c.benchmark_group("simulate_room_300x1000");
    group.sample_size(20);
    group.bench_function("parse_and_simulate", |b| b.iter(|| black_box(simulate(&Scene::from_json(&text).unwrap()))));
    let sim = simulate(&scene);
    group.bench_function("write_tracks", |b| b.iter(|| black_box(write_tracks(&sim.tracks))));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
