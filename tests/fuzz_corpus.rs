//! Replays the fuzzing corpora (`fuzz/corpus/<target>/`) through the same harnesses the fuzz
//! targets use: the regression pass that CI runs instead of fuzzing.
#![cfg(not(target_arch = "wasm32"))]

use std::path::Path;

fn replay(target: &str, harness: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(!files.is_empty(), "{} has no corpus", dir.display());
    let failures: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let data = std::fs::read(f).unwrap();
            std::panic::catch_unwind(|| harness(&data)).is_err().then(|| f.display().to_string())
        })
        .collect();
    assert!(failures.is_empty(), "{} of {} inputs fail: {failures:?}", failures.len(), files.len());
}

#[test]
fn the_track_parser_corpus_replays_cleanly() {
    replay("tracks", monoslam::fuzzing::track_parser);
}

#[test]
fn the_scene_and_config_corpus_replays_cleanly() {
    replay("config", monoslam::fuzzing::scene_and_config);
}

#[test]
fn the_pipeline_corpus_replays_cleanly() {
    replay("pipeline", monoslam::fuzzing::pipeline);
}

#[test]
fn the_limits_corpus_replays_cleanly() {
    replay("limits", monoslam::fuzzing::limits);
}
