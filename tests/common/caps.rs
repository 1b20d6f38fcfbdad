//! The caps of the hostile-input suite (`tests/hostile.rs`): a run of the `monoslam` binary
//! under an address-space cap, a timeout and a record of its peak resident set, and the contract
//! it is checked against.

use super::cli::s;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The address-space cap, bytes (4 GB).
pub const ADDRESS_SPACE: u64 = 4 << 30;
/// The peak resident set allowed, kB (2 GB).
pub const MAX_RSS_KB: u64 = 2 << 20;
/// The timeout of a case, seconds.
pub const TIMEOUT: u32 = 20;

/// What a capped run did.
pub struct Capped {
    /// What the case was.
    pub name: String,
    /// The exit status (of `timeout`, which passes on the program's; 124 when it timed out).
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    /// Wall time, seconds.
    pub secs: f64,
    /// Peak resident set, kB.
    pub rss_kb: u64,
}

impl Capped {
    /// Asserts the contract: status 0, 1 or 2, before the timeout, under 2 GB, no panic.
    pub fn holds(&self) -> &Self {
        assert!(
            matches!(self.code, Some(0..=2)),
            "{}: exit status {:?} (124: timed out after {TIMEOUT} s; 101: a panic; above 128: a signal), \
             {:.1} s, stderr: {}",
            self.name,
            self.code,
            self.secs,
            self.stderr
        );
        assert!(self.secs < f64::from(TIMEOUT), "{}: {:.1} s", self.name, self.secs);
        self.small(MAX_RSS_KB)
    }

    /// Asserts that the peak RSS was under `kb` and that nothing panicked.
    pub fn small(&self, kb: u64) -> &Self {
        assert!(self.rss_kb < kb, "{}: peak RSS {} MB, more than {} MB", self.name, self.rss_kb >> 10, kb >> 10);
        assert!(!self.stderr.contains("panicked"), "{}: {}", self.name, self.stderr);
        self
    }

    /// Asserts the exit status.
    pub fn status(&self, code: i32) -> &Self {
        assert_eq!(self.code, Some(code), "{}: stderr: {}", self.name, self.stderr);
        self
    }

    /// Asserts that stderr contains each of `needles`.
    pub fn says(&self, needles: &[&str]) -> &Self {
        for n in needles {
            assert!(self.stderr.contains(n), "{}: stderr lacks `{n}`: {}", self.name, self.stderr);
        }
        self
    }
}

/// A tool the caps need, or a failure saying it is missing.
fn tool(path: &str, what: &str) -> String {
    if Path::new(path).exists() {
        return path.to_string();
    }
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths).map(|d| d.join(path)).find(|p| p.is_file()).map(|p| p.display().to_string())
    });
    found.unwrap_or_else(|| panic!("`{path}` ({what}) is needed to cap the runs of this suite and is not installed"))
}

/// `python3 -c RSS_WRAPPER FILE CMD…`: runs CMD (its stdin, stdout and stderr inherited), writes
/// the peak RSS of its children in KB (Linux's `ru_maxrss`) to FILE, and exits with CMD's status
/// (128 + n when a signal n ended it, as a shell says).
const RSS_WRAPPER: &str = "import resource, subprocess, sys\n\
r = subprocess.run(sys.argv[2:]).returncode\n\
open(sys.argv[1], 'w').write(str(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss))\n\
sys.exit(128 - r if r < 0 else r)\n";

/// Runs `monoslam args` under the caps with at most `timeout` seconds, stdout to `stdout`
/// (captured when `None`).
pub fn capped_with(name: &str, args: &[&str], timeout: u32, stdout: Option<Stdio>) -> Capped {
    static N: AtomicUsize = AtomicUsize::new(0);
    let rss_file = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "hostile-rss-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let python = tool("python3", "python3, to measure the peak RSS");
    let timeout_bin = tool("timeout", "coreutils, to bound the time");
    let prlimit = tool("prlimit", "util-linux, to cap the address space");
    let mut cmd = Command::new(python);
    cmd.args(["-c", RSS_WRAPPER, s(&rss_file), &timeout_bin, &timeout.to_string(), &prlimit])
        .arg(format!("--as={ADDRESS_SPACE}"))
        .arg("--")
        .arg(env!("CARGO_BIN_EXE_monoslam"))
        .args(args)
        .stdin(Stdio::null())
        .stderr(Stdio::piped());
    let captured = stdout.is_none();
    cmd.stdout(stdout.unwrap_or_else(Stdio::piped));
    let start = Instant::now();
    let out = cmd.output().expect("python3 runs");
    let secs = start.elapsed().as_secs_f64();
    let record = std::fs::read_to_string(&rss_file).unwrap_or_default();
    let _ = std::fs::remove_file(&rss_file);
    let rss_kb = record
        .lines()
        .last()
        .and_then(|l| l.trim().parse().ok())
        .unwrap_or_else(|| panic!("{name}: no peak RSS from the wrapper: `{record}`"));
    let c = Capped {
        name: name.to_string(),
        code: out.status.code(),
        stdout: if captured { String::from_utf8_lossy(&out.stdout).into_owned() } else { String::new() },
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        secs,
        rss_kb,
    };
    eprintln!("{name}: exit {:?}, {:.2} s, peak RSS {} MB", c.code, c.secs, c.rss_kb >> 10);
    c
}

pub fn capped(name: &str, args: &[&str]) -> Capped {
    capped_with(name, args, TIMEOUT, None)
}
