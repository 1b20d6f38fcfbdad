//! Output files written all-or-nothing.
//!
//! 1. Every target is checked before anything is written: no two outputs on one file, none a
//!    directory or a device, each in an existing directory.
//! 2. Every file is written to a temporary beside its target (`.NAME.tmp-PID`), and each target
//!    that exists is kept as a backup beside it (`.NAME.old-PID`, a hard link, else a copy).
//!    Creating these is what shows the directories writable; an error here removes them all and
//!    no target has been touched.
//! 3. The temporaries are renamed over their targets. If a rename fails, the targets already
//!    replaced get their backups back (and those that did not exist are removed); the message
//!    says whether that worked, and names any file it could not restore.
//! 4. The backups are removed.
//!
//! No temporary stays behind, on success or failure; a backup stays only when it could not be
//! put back, and the message then says where it is.

use crate::io::{Failure, bad_input};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Files to write together.
#[derive(Default)]
pub struct Outputs {
    files: Vec<(PathBuf, String)>,
}

/// A failure to write (exit status 1).
fn cannot(message: String) -> Failure {
    Failure { status: 1, message }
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

    /// Writes every file, all or none (see the module's comment). A bad target (two outputs on
    /// one path, a directory, a device) is bad input, exit status 2; a failure to write, 1.
    pub fn commit(self) -> Result<(), Failure> {
        self.prepare()?.finish()
    }

    /// Checks every target, then writes the temporaries and the backups. No target is touched.
    fn prepare(self) -> Result<Prepared, Failure> {
        for (i, (a, _)) in self.files.iter().enumerate() {
            if self.files[..i].iter().any(|(b, _)| same_file(a, b)) {
                return Err(bad_input(format!("{} is given for two outputs (nothing was written)", a.display())));
            }
            check_target(a)?;
        }
        let mut prepared = Prepared { targets: Vec::new() };
        for (path, contents) in self.files {
            prepared.targets.push(Target { tmp: beside(&path, "tmp"), backup: None, path });
            let t = prepared.targets.last_mut().expect("just pushed");
            if let Err(message) = t.write(&contents) {
                prepared.discard();
                return Err(cannot(format!("{message} (nothing was changed)")));
            }
        }
        Ok(prepared)
    }
}

/// Refuses a target that cannot be replaced by a renamed file.
fn check_target(path: &Path) -> Result<(), Failure> {
    let shown = path.display();
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(cannot(format!("{shown}: cannot create: {} is not a directory", dir.display()))),
        Err(e) => return Err(cannot(format!("{shown}: cannot create: no directory {} ({e})", dir.display()))),
    }
    match fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            Err(bad_input(format!("{shown}: is a directory; an output must be a file (nothing was written)")))
        }
        Ok(m) if !m.is_file() => Err(bad_input(format!(
            "{shown}: is not a regular file (a device, a pipe or a socket); an output is written beside it and \
             renamed over it, so it must be a file or not exist yet (nothing was written)"
        ))),
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if path.file_name().is_none() || path.to_string_lossy().ends_with(std::path::is_separator) {
                Err(bad_input(format!("{shown}: names a directory; an output must be a file (nothing was written)")))
            } else {
                Ok(())
            }
        }
        Err(e) => Err(cannot(format!("{shown}: cannot write: {e}"))),
    }
}

/// One output on its way: its temporary and, if it existed, the backup of its previous file.
struct Target {
    path: PathBuf,
    tmp: PathBuf,
    backup: Option<PathBuf>,
}

impl Target {
    /// Writes the temporary, and keeps the previous file (if any) as a backup.
    fn write(&mut self, contents: &str) -> Result<(), String> {
        let shown = self.path.display();
        let mut f = fs::File::create(&self.tmp).map_err(|e| format!("{shown}: cannot create: {e}"))?;
        f.write_all(contents.as_bytes()).map_err(|e| format!("{shown}: cannot write: {e}"))?;
        f.sync_all().map_err(|e| format!("{shown}: cannot write: {e}"))?;
        if fs::symlink_metadata(&self.path).is_ok() {
            let backup = beside(&self.path, "old");
            let _ = fs::remove_file(&backup);
            // A hard link keeps the previous file without copying it; a copy where links are not
            // supported.
            fs::hard_link(&self.path, &backup)
                .or_else(|_| fs::copy(&self.path, &backup).map(|_| ()))
                .map_err(|e| format!("{shown}: cannot keep a copy of the previous file beside it: {e}"))?;
            self.backup = Some(backup);
        }
        Ok(())
    }
}

/// Every temporary written and every backup made: only the renames are left.
struct Prepared {
    targets: Vec<Target>,
}

impl Prepared {
    /// Removes the temporaries and the backups (before any rename: nothing was changed).
    fn discard(&self) {
        for t in &self.targets {
            let _ = fs::remove_file(&t.tmp);
            if let Some(b) = &t.backup {
                let _ = fs::remove_file(b);
            }
        }
    }

    /// Renames the temporaries over their targets; on a failure, restores the targets replaced.
    fn finish(self) -> Result<(), Failure> {
        for (i, t) in self.targets.iter().enumerate() {
            if let Err(e) = fs::rename(&t.tmp, &t.path) {
                return Err(self.roll_back(i, format!("{}: cannot replace: {e}", t.path.display())));
            }
        }
        for t in &self.targets {
            if let Some(b) = &t.backup {
                let _ = fs::remove_file(b);
            }
        }
        Ok(())
    }

    /// After the rename of target `failed` failed: puts back the targets before it, removes
    /// the temporaries and backups left, and says what is true.
    fn roll_back(&self, failed: usize, cause: String) -> Failure {
        let mut changed = Vec::new();
        for t in self.targets[..failed].iter().rev() {
            let shown = t.path.display();
            match &t.backup {
                Some(b) => {
                    if let Err(e) = fs::rename(b, &t.path) {
                        changed.push(if b.exists() {
                            format!(
                                "{shown} was replaced and its previous contents could not be put back ({e}); \
                                 they are kept in {}",
                                b.display()
                            )
                        } else {
                            format!("{shown} was replaced and its previous contents are lost ({e})")
                        });
                    }
                }
                None => {
                    if let Err(e) = fs::remove_file(&t.path) {
                        changed.push(format!("{shown} was written and could not be removed ({e})"));
                    }
                }
            }
        }
        for t in &self.targets[failed..] {
            let _ = fs::remove_file(&t.tmp);
            if let Some(b) = &t.backup {
                let _ = fs::remove_file(b);
            }
        }
        let message = match (failed, changed.is_empty()) {
            (0, _) => format!("{cause} (nothing was changed)"),
            (_, true) => format!("{cause} (the outputs already replaced were restored: nothing was changed)"),
            (_, false) => format!("{cause}; {}; the other outputs are unchanged", changed.join("; ")),
        };
        cannot(message)
    }
}

/// `.NAME.KIND-PID` beside `path`: the temporary (`"tmp"`) or backup every writer of the CLI
/// makes there (this file's outputs, `sweep`'s rewritten files, `sweep merge`'s folder).
pub fn beside(path: &Path, kind: &str) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{kind}-{}", std::process::id()))
}

/// Where a path leads: the file itself if it exists, else its directory's real path and its name.
fn resolved(path: &Path) -> Option<PathBuf> {
    fs::canonicalize(path).ok().or_else(|| {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        Some(fs::canonicalize(dir).ok()?.join(path.file_name()?))
    })
}

/// Whether two output paths name one file (the same path, or the same file however written).
fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((resolved(a), resolved(b)), (Some(x), Some(y)) if x == y)
}

/// Writes `outputs` all-or-nothing and returns the paths written.
pub fn commit(outputs: Outputs) -> Result<Vec<String>, Failure> {
    let written: Vec<String> = outputs.paths().iter().map(|p| p.display().to_string()).collect();
    outputs.commit()?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh, empty folder.
    /// A fresh directory under the system's temporary one, removed again when the test ends
    /// (passed or failed).
    struct Scratch(PathBuf);

    impl std::ops::Deref for Scratch {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn scratch(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("monoslam-output-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    /// The names in `dir` that start with a dot (temporaries and backups).
    fn hidden(dir: &Path) -> Vec<String> {
        fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect()
    }

    fn read(p: &Path) -> String {
        fs::read_to_string(p).unwrap()
    }

    /// Makes the rename onto `path` fail for real: a non-empty directory takes its place after
    /// the checks (as a race with another program would), which no permission lets a file
    /// replace, even as root.
    fn sabotage(path: &Path) {
        let _ = fs::remove_file(path);
        fs::create_dir(path).unwrap();
        fs::write(path.join("inside"), "x").unwrap();
    }

    #[test]
    fn commit_replaces_every_file_and_leaves_no_temporaries_or_backups() {
        let dir = scratch("ok");
        let (a, b) = (dir.join("a.txt"), dir.join("b.txt"));
        fs::write(&a, "old a").unwrap();
        let mut o = Outputs::default();
        o.add(Some(&a), "new a".into());
        o.add(Some(&b), "new b".into());
        o.commit().map_err(|f| f.message).unwrap();
        assert_eq!((read(&a), read(&b)), ("new a".to_string(), "new b".to_string()));
        assert!(hidden(&dir).is_empty(), "{:?}", hidden(&dir));
    }

    #[test]
    fn a_rename_failing_midway_restores_the_files_already_replaced() {
        let dir = scratch("midway");
        let (a, new, b) = (dir.join("a.txt"), dir.join("new.txt"), dir.join("b.txt"));
        fs::write(&a, "old a").unwrap();
        fs::write(&b, "old b").unwrap();
        let mut o = Outputs::default();
        o.add(Some(&a), "new a".into());
        o.add(Some(&new), "new".into());
        o.add(Some(&b), "new b".into());
        let prepared = o.prepare().map_err(|f| f.message).unwrap();
        assert_eq!(read(&a), "old a", "preparing touches no target");
        sabotage(&b);
        let f = prepared.finish().unwrap_err();
        assert_eq!(f.status, 1);
        assert!(f.message.starts_with(&format!("{}: cannot replace: ", b.display())), "{}", f.message);
        assert!(
            f.message.ends_with("(the outputs already replaced were restored: nothing was changed)"),
            "{}",
            f.message
        );
        assert_eq!(read(&a), "old a", "a is restored");
        assert!(!new.exists(), "a file that did not exist is removed again");
        assert!(hidden(&dir).is_empty(), "no temporary or backup is left: {:?}", hidden(&dir));
    }

    #[test]
    fn a_restore_that_fails_is_named_in_the_message() {
        let dir = scratch("unrestored");
        let (a, b) = (dir.join("a.txt"), dir.join("b.txt"));
        fs::write(&a, "old a").unwrap();
        let mut o = Outputs::default();
        o.add(Some(&a), "new a".into());
        o.add(Some(&b), "new b".into());
        let prepared = o.prepare().map_err(|f| f.message).unwrap();
        // The backup of a disappears (another program), then b's rename fails.
        fs::remove_file(prepared.targets[0].backup.as_ref().unwrap()).unwrap();
        sabotage(&b);
        let f = prepared.finish().unwrap_err();
        assert!(f.message.starts_with(&format!("{}: cannot replace: ", b.display())), "{}", f.message);
        assert!(
            f.message.contains(&format!("{} was replaced and its previous contents are lost", a.display())),
            "{}",
            f.message
        );
        assert!(!f.message.contains("nothing was changed"), "{}", f.message);
        assert_eq!(read(&a), "new a", "the message says a was changed, and it was");
        assert!(hidden(&dir).is_empty(), "{:?}", hidden(&dir));
    }

    #[test]
    fn bad_targets_are_refused_before_anything_is_written() {
        let dir = scratch("refused");
        let a = dir.join("a.txt");
        fs::write(&a, "old a").unwrap();
        let sub = dir.join("sub");
        fs::create_dir(&sub).unwrap();
        let fifo = dir.join("fifo");
        let has_fifo = std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
        let mut cases = vec![
            (sub.clone(), 2, "is a directory"),
            (PathBuf::from(format!("{}/", sub.display())), 2, "is a directory"),
            (dir.join("nowhere/"), 2, "names a directory"),
            (dir.join("nowhere/x.txt"), 1, "cannot create: no directory"),
            (dir.join("a.txt/x.txt"), 1, "is not a directory"),
            (dir.join("sub/../a.txt"), 2, "is given for two outputs"),
        ];
        if has_fifo {
            cases.push((fifo.clone(), 2, "is not a regular file"));
        }
        for (path, status, needle) in cases {
            let mut o = Outputs::default();
            o.add(Some(&a), "new a".into());
            o.add(Some(&path), "x".into());
            let f = o.commit().unwrap_err();
            assert_eq!(f.status, status, "{}: {}", path.display(), f.message);
            assert!(f.message.contains(needle) && f.message.contains(&path.display().to_string()), "{}", f.message);
            assert_eq!(read(&a), "old a");
            assert!(hidden(&dir).is_empty(), "{:?}", hidden(&dir));
        }
        assert_eq!(fs::read_dir(&sub).unwrap().count(), 0);
    }
}
