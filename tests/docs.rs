//! The README documents every parameter the library has: each field of the filter's schema (and
//! of its `"ransac"` section) and of the tracker's has a row in the config section's tables, so that adding a parameter without
//! its documentation fails here.
#![cfg(not(target_arch = "wasm32"))]

use monoslam::spec::{FilterSpec, RansacSpec, TrackerSpec};

/// The README's config table: the lines from its heading to the next heading.
fn config_table() -> String {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme.find("### Config file (JSON)").expect("the README has its config section");
    let rest = &readme[start..];
    let end = rest[4..].find("\n#").map_or(rest.len(), |i| i + 4);
    rest[..end].to_string()
}

#[test]
fn every_filter_field_has_a_row_in_the_readme() {
    let table = config_table();
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| `")).collect();
    for f in FilterSpec::schema() {
        let key = format!("`{}`", f.key);
        assert!(rows.iter().any(|r| r.split('|').nth(1).is_some_and(|c| c.contains(&key))), "README: no row for {key}");
    }
    let ransac = rows.iter().find(|r| r.starts_with("| `ransac`")).expect("a row for ransac");
    for f in RansacSpec::schema() {
        assert!(ransac.contains(&format!("\"{}\"", f.key)), "README: the ransac row does not name \"{}\"", f.key);
    }
}

#[test]
fn every_tracker_field_has_a_row_in_the_readme() {
    let table = config_table();
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| `")).collect();
    for f in TrackerSpec::schema() {
        let key = format!("`{}`", f.key);
        assert!(rows.iter().any(|r| r.split('|').nth(1).is_some_and(|c| c.contains(&key))), "README: no row for {key}");
    }
}
