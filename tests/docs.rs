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
    let files = book_files();
    assert!(files.len() >= 11, "docs/ holds the book: {files:?}");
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

/// The README and the book's Markdown files.
fn book_files() -> Vec<std::path::PathBuf> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    files.insert(0, root.join("README.md"));
    files
}

#[test]
fn every_file_of_the_repository_the_book_names_is_there() {
    // A code span that is a path into one of the repository's own folders, `src/run/health/mod.rs`
    // or `tests/browser/` (a file moved or renamed must take its mentions with it). Spans with a
    // placeholder (`DIR/…`, `*`, `<…>`) or a command are left out.
    const FOLDERS: [&str; 9] =
        ["src/", "www/", "tests/", "scripts/", "examples/", "data/", "benches/", "docs/", ".ci/"];
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut missing = Vec::new();
    let mut checked = 0;
    for file in book_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for span in text.split('`').skip(1).step_by(2) {
            let path = span.trim_end_matches([',', '.', ':']);
            let is_path = FOLDERS.iter().any(|f| path.starts_with(f))
                && path.chars().all(|c| c.is_ascii_alphanumeric() || "/._-".contains(c))
                && !path.contains("..");
            if !is_path {
                continue;
            }
            checked += 1;
            if !root.join(path).exists() {
                missing.push(format!("{}: `{span}`", file.strip_prefix(root).unwrap().display()));
            }
        }
    }
    assert!(checked >= 50, "only {checked} paths found: the test reads the spans wrong");
    assert!(missing.is_empty(), "the book names files that are not there:\n{}", missing.join("\n"));
}

/// The names the wasm bindings export under a JS name (`js_name = …` on a function, class or
/// method; not the JS functions they import), and the functions exported under their Rust name.
fn exported_js_names() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/wasm");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let mut in_extern = false;
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim();
            if t.starts_with("extern \"C\"") {
                in_extern = true;
            } else if in_extern && t == "}" {
                in_extern = false;
            }
            if in_extern || t.starts_with("//") {
                continue;
            }
            if let Some(rest) = t.split("js_name = ").nth(1) {
                let name: String = rest.trim_start_matches('"').chars().take_while(|c| c.is_alphanumeric()).collect();
                names.push(name);
            } else if t == "#[wasm_bindgen]"
                && let Some(f) = lines.get(i + 1).and_then(|l| l.trim().strip_prefix("pub fn "))
            {
                names.push(f.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect());
            }
        }
    }
    names.sort();
    names.dedup();
    names
}

#[test]
fn the_js_api_page_names_every_binding() {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/js-api.md")).unwrap();
    let names = exported_js_names();
    assert!(names.len() >= 40, "found only {names:?}");
    let missing: Vec<&String> = names
        .iter()
        .filter(|n| {
            !page.contains(&format!("{n}("))
                && !page.contains(&format!(".{n}`"))
                && !page.contains(&format!(".{n},"))
                && !page.contains(&format!("`{n}`"))
                && !page.contains(&format!(".{n} "))
        })
        .collect();
    assert!(missing.is_empty(), "docs/js-api.md does not name {missing:?}");
}
