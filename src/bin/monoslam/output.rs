//! Output files written all-or-nothing: every file goes to a temporary beside its target, and
//! only when all are written are they renamed into place. On any error the temporaries are
//! removed and the previous files stay untouched.

use anyhow::{Context, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Files to write together.
#[derive(Default)]
pub struct Outputs {
    files: Vec<(PathBuf, String)>,
}

impl Outputs {
    /// Adds a file (if `path` is given).
    pub fn add(&mut self, path: Option<&Path>, contents: String) {
        if let Some(p) = path {
            self.files.push((p.to_path_buf(), contents));
        }
    }

    /// The paths that will be written, in order.
    pub fn paths(&self) -> Vec<&Path> {
        self.files.iter().map(|(p, _)| p.as_path()).collect()
    }

    /// Writes every file to a temporary, then renames them all into place. Two outputs given
    /// the same path are an error (one would silently replace the other), and nothing is written.
    pub fn commit(self) -> Result<()> {
        for (i, (a, _)) in self.files.iter().enumerate() {
            if self.files[..i].iter().any(|(b, _)| same_file(a, b)) {
                anyhow::bail!("{} is given for two outputs", a.display());
            }
        }
        let mut temporaries: Vec<(PathBuf, &Path)> = Vec::new();
        let result = (|| -> Result<()> {
            for (path, contents) in &self.files {
                let tmp = temporary_beside(path);
                temporaries.push((tmp.clone(), path));
                let mut f = fs::File::create(&tmp).with_context(|| format!("{}: cannot create", path.display()))?;
                f.write_all(contents.as_bytes()).with_context(|| format!("{}: cannot write", path.display()))?;
                f.sync_all().with_context(|| format!("{}: cannot write", path.display()))?;
            }
            for (tmp, path) in &temporaries {
                fs::rename(tmp, path).with_context(|| format!("{}: cannot replace", path.display()))?;
            }
            Ok(())
        })();
        if result.is_err() {
            for (tmp, _) in &temporaries {
                let _ = fs::remove_file(tmp);
            }
        }
        result
    }
}

fn temporary_beside(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Whether two output paths name one file (the same path, or the same existing file).
fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((fs::canonicalize(a), fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}
