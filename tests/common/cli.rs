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
