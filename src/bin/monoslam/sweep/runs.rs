//! A sweep's runs on disk: each run executed into `DIR/runs/`, its row read back (resuming), the
//! shard manifest, and the all-or-nothing writes of the files the sweep rewrites.

use anyhow::Context;
use monoslam::experiment::{Experiment, RunSpec, SUMMARY_COLUMNS, Shard, num};
use monoslam::formats::points::write_points;
use monoslam::formats::tum::write_tum;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Writes `text` to `path` through a temporary beside it (removed again on failure).
pub fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    let tmp = crate::output::beside(path, "tmp");
    let result = std::fs::write(&tmp, text)
        .with_context(|| format!("{}: cannot write", path.display()))
        .and_then(|()| std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot replace", path.display())));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The largest `.row` file read (a row is a few hundred bytes).
const MAX_ROW_BYTES: u64 = 1 << 20;

/// A run's saved row, read and checked like input: one line ending with a newline, the header's
/// number of fields, the run's seed, numbers where numbers belong. Returns the line (without its
/// newline) and its fields, or what is wrong.
pub fn read_row(e: &Experiment, run: &RunSpec, path: &Path) -> Result<(String, Vec<String>), String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|err| format!("cannot read: {err}"))?;
    let mut bytes = Vec::new();
    file.take(MAX_ROW_BYTES + 1).read_to_end(&mut bytes).map_err(|err| format!("cannot read: {err}"))?;
    if bytes.len() as u64 > MAX_ROW_BYTES {
        return Err(format!("larger than {} MB", MAX_ROW_BYTES >> 20));
    }
    let text = String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())?;
    if text.trim().is_empty() {
        return Err("empty".to_string());
    }
    let line = text.strip_suffix('\n').ok_or("no newline at its end: cut short")?;
    if line.contains(['\n', '\r']) {
        return Err("more than one line".to_string());
    }
    let fields = monoslam::experiment::split_csv_line(line)?;
    let expected = e.parameters.len() + SUMMARY_COLUMNS.len() + 1;
    if fields.len() != expected {
        return Err(format!("{} fields, the header has {expected}", fields.len()));
    }
    let names = SUMMARY_COLUMNS.iter().copied().chain(["time_ms"]);
    for (name, value) in names.zip(&fields[e.parameters.len()..]) {
        let number = || value.parse::<f64>().is_ok_and(f64::is_finite);
        let (ok, expected) = match name {
            "seed" => {
                let seed = run.seed.map(|s| s.to_string()).unwrap_or_default();
                (*value == seed, format!("{seed:?}, the run's seed"))
            }
            "frames" => (value.parse::<u64>().is_ok(), "a count".to_string()),
            "diverged" | "trusted" => (value == "true" || value == "false", "true or false".to_string()),
            "time_ms" => (number(), "a number".to_string()),
            _ => (value.is_empty() || number(), "a number or nothing".to_string()),
        };
        if !ok {
            let shown: String = value.chars().take(40).collect();
            return Err(format!("{name} is {shown:?}, expected {expected}"));
        }
    }
    Ok((line.to_string(), fields))
}

pub fn run_file(dir: &Path, run: &RunSpec, suffix: &str) -> PathBuf {
    dir.join("runs").join(format!("{}.{suffix}", run.id))
}

/// Whether a run is the first seed of its point (its trajectory and map are kept).
pub(super) fn keeps_paths(e: &Experiment, run: &RunSpec) -> bool {
    run.seed == e.seeds[0]
}

/// Runs one run and writes its files; the `.row` file last, so that its presence means done.
pub(super) fn execute(e: &Experiment, dir: &Path, run: &RunSpec) -> anyhow::Result<()> {
    let start = Instant::now();
    let mut clock = || start.elapsed().as_secs_f64() * 1e3;
    let r = e.run(run, &mut clock).map_err(anyhow::Error::msg)?;
    write_atomic(&run_file(dir, run, "frames.csv"), &r.frames_csv)?;
    if keeps_paths(e, run) {
        write_atomic(&run_file(dir, run, "trajectory.tum"), &write_tum(&r.trajectory))?;
        write_atomic(&run_file(dir, run, "map.txt"), &write_points(&r.map))?;
        if !r.truth.is_empty() {
            write_atomic(&run_file(dir, run, "truth.tum"), &write_tum(&r.truth))?;
            write_atomic(&run_file(dir, run, "truth-points.txt"), &write_points(&r.truth_points))?;
        }
    }
    let mut row = r.summary.join(",");
    row.push(',');
    row.push_str(&num(Some(r.time_ms)));
    write_atomic(&run_file(dir, run, "row"), &(row + "\n"))
}

/// The files a run may leave in `runs/` (`<id>.<suffix>`); the row is the last written.
pub const RUN_FILES: [&str; 6] = ["frames.csv", "trajectory.tum", "map.txt", "truth.tum", "truth-points.txt", "row"];

/// `DIR/shard.json`: which experiment and which shard a sweep folder holds.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShardManifest {
    /// The shard, `I/N`.
    pub shard: String,
    /// FNV-1a 64 of `experiment.json`'s text, 16 hex digits.
    pub experiment_fnv1a: String,
    /// [`plan_hash`]: the experiment's run ids (which cover the files it reads).
    pub plan_fnv1a: String,
    /// Runs in the whole experiment.
    pub runs: usize,
    /// Runs in this shard.
    pub shard_runs: usize,
    /// The experiment file's folder (absolute), where its `{"file": …}` references are read.
    pub experiment_dir: String,
}

/// The name of the manifest in a shard's folder.
pub const SHARD_MANIFEST: &str = "shard.json";

/// Reads `DIR/shard.json`: `Ok(None)` when there is none.
pub fn read_shard_manifest(dir: &Path) -> Result<Option<(ShardManifest, Shard)>, String> {
    let path = dir.join(SHARD_MANIFEST);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(err) => return Err(format!("{}: cannot read: {err}", path.display())),
    };
    let m: ShardManifest =
        serde_json::from_str(&text).map_err(|err| format!("{}: not a shard manifest: {err}", path.display()))?;
    let shard = Shard::parse(&m.shard).map_err(|err| format!("{}: shard: {err}", path.display()))?;
    Ok(Some((m, shard)))
}
