//! Running the `monoslam` binary from the integration tests (native only).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `monoslam` with `args`.
pub fn monoslam(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_monoslam")).args(args).output().expect("the binary runs")
}

/// A fresh, empty folder for a test's files.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The text of a run's standard error.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The path of a built-in scene's file (`data/builtin/`).
pub fn example(name: &str) -> String {
    format!("{}/data/builtin/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

/// Simulates the room into `dir` and returns (tracks, truth, points) paths.
pub fn simulated_room(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let (t, tum, pts) = (dir.join("t.txt"), dir.join("truth.tum"), dir.join("pts.txt"));
    let o = monoslam(&["simulate", &example("room"), "--tracks", s(&t), "--truth", s(&tum), "--truth-points", s(&pts)]);
    assert!(o.status.success(), "{}", stderr(&o));
    (t, tum, pts)
}
