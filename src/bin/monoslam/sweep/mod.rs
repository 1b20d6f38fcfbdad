//! `monoslam sweep`: an experiment's runs in parallel, resumable, then the tidy CSV and the plots.
//!
//! `DIR/runs/<id>.row` (the run's CSV line, written last), `<id>.frames.csv` (per frame) and, for
//! the first seed of each point, `<id>.trajectory.tum`, `<id>.truth.tum`, `<id>.map.txt`,
//! `<id>.truth-points.txt`; `DIR/summary.csv`, `DIR/experiment.json`, `DIR/plots/*.svg`.
//!
//! With `--shard I/N`, only the runs of that shard ([`Shard`]); `DIR/summary.csv` holds their rows
//! (in plan order), `DIR/shard.json` says which experiment and shard the folder holds, and no plots
//! are drawn: `monoslam sweep merge` (`merge.rs`) joins the shards and draws them.
//!
//! `runs.rs` executes and reads back the runs; `report.rs` prints the summary and draws the plots.

mod report;
mod runs;

pub use report::{print_summary, write_plots};
use runs::execute;
pub use runs::{RUN_FILES, SHARD_MANIFEST, ShardManifest, read_row, read_shard_manifest, run_file, write_atomic};

use crate::io::{Failure, bad_input, read_text};
use anyhow::Context;
use monoslam::experiment::{Experiment, RunSpec, Shard, fnv1a, plan_hash};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

/// Runs an experiment file into `out` (only `shard`'s runs, when given).
pub fn cmd_sweep(path: &Path, out: &Path, jobs: Option<usize>, shard: Option<Shard>) -> Result<(), Failure> {
    let text = read_text(path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut load = |p: &str| read_text(&base.join(p)).map_err(|f| f.message);
    let started = std::time::Instant::now();
    let mut said = 0.0;
    let mut progress = |done: usize, total: usize| {
        let t = started.elapsed().as_secs_f64();
        if t - said >= 1.0 && done < total {
            said = t;
            errln!(
                "checking the points of {}: {done}/{total} ({:.0} %)",
                path.display(),
                100.0 * done as f64 / total as f64
            );
        }
    };
    let e = Experiment::from_json_with_progress(&text, &mut load, &mut progress)
        .map_err(|err| bad_input(format!("{}: {err}", path.display())))?;
    let plan = e.plan().map_err(|err| bad_input(format!("{}: {err}", path.display())))?;
    // More threads than this only costs memory (each has its stack): `--jobs 100000` is capped.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = match jobs {
        Some(n) if n > 4 * cores => {
            errln!("monoslam: --jobs {n} is more than 4 × the {cores} cores: using {} threads", 4 * cores);
            4 * cores
        }
        Some(n) => n,
        None => 0,
    };
    // A shard's folder is its own: another shard's (or another count's) would mix their rows.
    let manifest = match shard {
        None => None,
        Some(s) => {
            if let Some((_, before)) = read_shard_manifest(out).map_err(bad_input)?
                && before != s
            {
                return Err(bad_input(format!(
                    "{} holds shard {before} ({}); give shard {s} a folder of its own",
                    out.display(),
                    out.join(SHARD_MANIFEST).display()
                )));
            }
            let here = if base.as_os_str().is_empty() { Path::new(".") } else { base.as_path() };
            let dir =
                std::fs::canonicalize(here).or_else(|_| std::path::absolute(here)).unwrap_or_else(|_| base.clone());
            Some(ShardManifest {
                shard: s.to_string(),
                experiment_fnv1a: format!("{:016x}", fnv1a(text.as_bytes())),
                plan_fnv1a: plan_hash(&plan),
                runs: plan.len(),
                shard_runs: plan.iter().filter(|r| s.holds(r)).count(),
                experiment_dir: dir.to_string_lossy().into_owned(),
            })
        }
    };
    std::fs::create_dir_all(out.join("runs")).with_context(|| format!("{}: cannot create", out.display()))?;
    if shard.is_none() {
        std::fs::create_dir_all(out.join("plots")).with_context(|| format!("{}: cannot create", out.display()))?;
    }
    write_atomic(&out.join("experiment.json"), &text)?;
    if let Some(m) = &manifest {
        let json = serde_json::to_string_pretty(m).context("the shard manifest")? + "\n";
        write_atomic(&out.join(SHARD_MANIFEST), &json)?;
    }
    let mine: Vec<&RunSpec> = plan.iter().filter(|r| shard.is_none_or(|s| s.holds(r))).collect();

    // A run is done when its row is there and reads well; a damaged row is run again.
    let todo: Vec<&RunSpec> = mine
        .iter()
        .copied()
        .filter(|r| {
            let row = run_file(out, r, "row");
            if std::fs::symlink_metadata(&row).is_err_and(|err| err.kind() == std::io::ErrorKind::NotFound) {
                return true;
            }
            match read_row(&e, r, &row) {
                Ok(_) => false,
                Err(why) => {
                    errln!(
                        "monoslam: run {}: its saved row is damaged ({}: {why}); running it again",
                        e.label(r),
                        row.display()
                    );
                    true
                }
            }
        })
        .collect();
    let skipped = mine.len() - todo.len();
    let slice = shard.map_or(String::new(), |s| format!(", {} of them in shard {s}", mine.len()));
    errln!(
        "{}: {} runs ({} points × {} seeds){slice}; {} already in {}, {} to run",
        path.display(),
        plan.len(),
        e.points.len(),
        e.seeds.len(),
        skipped,
        out.display(),
        todo.len()
    );
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build().context("starting the worker threads")?;
    let tty = std::io::stderr().is_terminal();
    let started = Instant::now();
    let progress = Mutex::new((0usize, 0.0f64));
    let failures: Vec<String> = pool.install(|| {
        todo.par_iter()
            .filter_map(|run| {
                let result = execute(&e, out, run);
                let mut p = progress.lock().expect("no thread panics while holding the progress");
                p.0 += 1;
                let t = started.elapsed().as_secs_f64();
                if p.0 == todo.len() || t - p.1 > if tty { 0.2 } else { 5.0 } {
                    p.1 = t;
                    let eta = t / p.0 as f64 * (todo.len() - p.0) as f64;
                    let line = format!(
                        "run {}/{} ({:.0} %), {t:.1} s, about {eta:.0} s to go",
                        p.0,
                        todo.len(),
                        100.0 * p.0 as f64 / todo.len() as f64
                    );
                    if tty {
                        err!("\r{line}\x1b[K");
                    } else {
                        errln!("{line}");
                    }
                }
                result.err().map(|err| format!("run {}: {err:#}", e.label(run)))
            })
            .collect()
    });
    if tty && !todo.is_empty() {
        errln!();
    }
    for f in &failures {
        errln!("monoslam: {f}");
    }

    // The tidy CSV, in plan order, from the run files (fresh or from an earlier sweep).
    let mut summary = e.summary_header() + "\n";
    let mut rows: Vec<Option<Vec<String>>> = Vec::with_capacity(plan.len());
    for run in &plan {
        if shard.is_some_and(|s| !s.holds(run)) {
            rows.push(None);
            continue;
        }
        match read_row(&e, run, &run_file(out, run, "row")) {
            Ok((line, fields)) => {
                summary.push_str(&line);
                summary.push('\n');
                rows.push(Some(fields));
            }
            Err(_) => rows.push(None),
        }
    }
    write_atomic(&out.join("summary.csv"), &summary)?;
    print_summary(&e, &plan, &rows, out);
    if let Some(s) = shard {
        outln!(
            "wrote {0}/summary.csv (the {1} rows of shard {s}), {0}/runs/, {0}/{SHARD_MANIFEST}; \
             the plots come with `monoslam sweep merge` of the {2} shards",
            out.display(),
            rows.iter().flatten().count(),
            s.count
        );
    } else {
        let written = write_plots(&e, &plan, &rows, out)?;
        outln!("wrote {}/summary.csv, {}/runs/, {}", out.display(), out.display(), written.join(", "));
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(Failure { status: 1, message: format!("{} of {} runs failed", failures.len(), mine.len()) })
    }
}
