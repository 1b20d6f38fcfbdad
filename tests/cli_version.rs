//! `monoslam --version` (and `-V`) prints the crate's version from Cargo.toml, and CHANGELOG.md
//! has an entry for that version.
#![cfg(all(feature = "cli", not(target_arch = "wasm32")))]

mod common;

use common::cli::{monoslam, stderr};

#[test]
fn version_is_the_crates() {
    let expected = format!("monoslam {}\n", env!("CARGO_PKG_VERSION"));
    for flag in ["--version", "-V"] {
        let o = monoslam(&[flag]);
        assert!(o.status.success(), "{flag}: {}", stderr(&o));
        assert_eq!(String::from_utf8(o.stdout).unwrap(), expected, "{flag}");
    }
}

#[test]
fn the_changelog_has_an_entry_for_the_version() {
    let changelog = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/CHANGELOG.md")).unwrap();
    let heading = format!("## [{}]", env!("CARGO_PKG_VERSION"));
    assert!(changelog.lines().any(|l| l.starts_with(&heading)), "CHANGELOG.md has no `{heading}` entry");
    assert!(changelog.lines().any(|l| l == "## [Unreleased]"), "CHANGELOG.md has no `## [Unreleased]` section");
}
