//! The book documents every parameter the library has: each field of the filter's schema (and
//! of its `"ransac"` section) and of the tracker's has a row in the config section's tables of
//! `docs/formats.md`, so that adding a parameter without its documentation fails here.
#![cfg(not(target_arch = "wasm32"))]

use monoslam::spec::{FilterSpec, RansacSpec, TrackerSpec};

/// The config tables of `docs/formats.md`: the lines from their heading to the next heading.
fn config_table() -> String {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/formats.md")).unwrap();
    let start = readme.find("## Config file (JSON)").expect("docs/formats.md has its config section");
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
        assert!(
            rows.iter().any(|r| r.split('|').nth(1).is_some_and(|c| c.contains(&key))),
            "docs/formats.md: no row for {key}"
        );
    }
    let ransac = rows.iter().find(|r| r.starts_with("| `ransac`")).expect("a row for ransac");
    for f in RansacSpec::schema() {
        assert!(
            ransac.contains(&format!("\"{}\"", f.key)),
            "docs/formats.md: the ransac row does not name \"{}\"",
            f.key
        );
    }
}

#[test]
fn every_tracker_field_has_a_row_in_the_readme() {
    let table = config_table();
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| `")).collect();
    for f in TrackerSpec::schema() {
        let key = format!("`{}`", f.key);
        assert!(
            rows.iter().any(|r| r.split('|').nth(1).is_some_and(|c| c.contains(&key))),
            "docs/formats.md: no row for {key}"
        );
    }
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// A Markdown file's text outside its fenced code blocks.
fn prose(text: &str) -> String {
    let mut inside = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("```") {
            inside = !inside;
        } else if !inside {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

fn anchors(text: &str) -> Vec<String> {
    prose(text)
        .lines()
        .filter_map(|l| l.trim_start_matches('#').strip_prefix(' ').filter(|_| l.starts_with('#')))
        .map(anchor)
        .collect()
}

#[test]
fn every_link_of_the_readme_and_the_book_leads_somewhere() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut book: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    book.sort();
    assert!(book.len() >= 10, "docs/ holds the book: {book:?}");
    files.extend(book);
    let mut broken = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let prose = prose(&text);
        for (i, _) in prose.match_indices("](") {
            let rest = &prose[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = &rest[..end];
            if target.contains("://") || target.starts_with("mailto:") || target.contains(' ') {
                continue;
            }
            let (path, fragment) = target.split_once('#').map_or((target, None), |(p, a)| (p, Some(a)));
            let resolved = if path.is_empty() { file.clone() } else { file.parent().unwrap().join(path) };
            let name = file.strip_prefix(root).unwrap().display().to_string();
            if !resolved.exists() {
                broken.push(format!("{name}: {target}: no such file"));
            } else if let Some(a) = fragment.filter(|_| resolved.extension().is_some_and(|e| e == "md"))
                && !anchors(&std::fs::read_to_string(&resolved).unwrap()).iter().any(|h| h == a)
            {
                broken.push(format!("{name}: {target}: no such heading"));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}
