//! `monoslam sweep merge SHARD_DIR… --out DIR`: the folders of `monoslam sweep --shard I/N` joined
//! into one sweep folder, as if the experiment had been swept on one machine.
//!
//! Checked before anything is written: every folder is a shard (`shard.json`) of one experiment
//! (the same `experiment.json`, the same plan) and one count N; each shard `0/N` … `N−1/N` is given
//! exactly once; each holds a row that reads well for every one of its runs. The merged folder
//! gets the runs' files (hard links, else copies), `experiment.json`, `summary.csv` (rows in plan
//! order: the unsharded sweep's file but for `time_ms`), the plots, and `merged.json`. It is built
//! beside `--out` (`.NAME.tmp-PID`) and renamed into place at the end, so an error leaves `--out`
//! as it was. `--out` must be new, empty, or an earlier merge of the same experiment (replaced).

use crate::io::{Failure, bad_input, read_text};
use crate::sweep::{
    RUN_FILES, SHARD_MANIFEST, ShardManifest, print_summary, read_row, read_shard_manifest, run_file, write_atomic,
    write_plots,
};
use anyhow::Context;
use monoslam::experiment::{Experiment, RunSpec, Shard, fnv1a, plan_hash};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `DIR/merged.json`: what a merged folder was made from.
#[derive(Serialize, Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct MergeManifest {
    /// FNV-1a 64 of `experiment.json`'s text.
    experiment_fnv1a: String,
    /// The plan's hash (its run ids).
    plan_fnv1a: String,
    /// Runs in the experiment.
    runs: usize,
    /// How many shards were merged.
    shards: u64,
}

const MERGE_MANIFEST: &str = "merged.json";

/// At most this many run ids or problems are listed in a message.
const LISTED: usize = 10;

/// `a, b, c` of at most [`LISTED`] items, with "and N more".
fn listed(items: &[String]) -> String {
    let mut text = items.iter().take(LISTED).cloned().collect::<Vec<_>>().join(", ");
    if items.len() > LISTED {
        text.push_str(&format!(" and {} more", items.len() - LISTED));
    }
    text
}

/// One shard folder as given.
struct ShardDir {
    dir: PathBuf,
    manifest: ShardManifest,
    shard: Shard,
    experiment: String,
}

pub fn cmd_merge(dirs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    // The folders: each a shard, all of one experiment and one count, each shard once.
    let mut shards: Vec<ShardDir> = Vec::new();
    for dir in dirs {
        let (manifest, shard) = read_shard_manifest(dir).map_err(bad_input)?.ok_or_else(|| {
            bad_input(format!(
                "{}: not a shard's folder (no {SHARD_MANIFEST}): make one with `monoslam sweep EXPERIMENT.json --out {} --shard I/N`",
                dir.display(),
                dir.display()
            ))
        })?;
        let experiment = read_text(&dir.join("experiment.json"))?;
        if format!("{:016x}", fnv1a(experiment.as_bytes())) != manifest.experiment_fnv1a {
            return Err(bad_input(format!(
                "{}: experiment.json is not the one its {SHARD_MANIFEST} was written for (changed since): run the shard again",
                dir.display()
            )));
        }
        shards.push(ShardDir { dir: dir.clone(), manifest, shard, experiment });
    }
    let first = &shards[0];
    for s in &shards[1..] {
        if s.experiment != first.experiment || s.manifest.plan_fnv1a != first.manifest.plan_fnv1a {
            return Err(bad_input(format!(
                "{} and {} are shards of different experiments (their experiment.json or the runs differ): \
                 merge the shards of one experiment",
                first.dir.display(),
                s.dir.display()
            )));
        }
        if s.shard.count != first.shard.count {
            return Err(bad_input(format!(
                "{} is shard {} and {} is shard {}: merge the shards of one count",
                first.dir.display(),
                first.shard,
                s.dir.display(),
                s.shard
            )));
        }
    }
    for (i, a) in shards.iter().enumerate() {
        if let Some(b) = shards[..i].iter().find(|b| b.shard == a.shard) {
            return Err(bad_input(format!(
                "{} and {} are both shard {}: give each shard once",
                b.dir.display(),
                a.dir.display(),
                a.shard
            )));
        }
    }
    if shards.iter().any(|s| same_dir(&s.dir, out)) {
        return Err(bad_input(format!("{}: the merged folder must not be one of the shards", out.display())));
    }

    // The experiment, its files read where the shards read them; the same runs.
    let base = PathBuf::from(&first.manifest.experiment_dir);
    let mut load = |p: &str| read_text(&base.join(p)).map_err(|f| f.message);
    let source = first.dir.join("experiment.json");
    let e = Experiment::from_json(&first.experiment, &mut load).map_err(|err| {
        bad_input(format!(
            "{}: {err} (its files are read from {}, as the shards read them)",
            source.display(),
            base.display()
        ))
    })?;
    let plan = e.plan().map_err(|err| bad_input(format!("{}: {err}", source.display())))?;
    if plan_hash(&plan) != first.manifest.plan_fnv1a {
        return Err(bad_input(format!(
            "{}: its runs are not the shards' runs: a file it reads (in {}) has changed since the shards ran",
            source.display(),
            base.display()
        )));
    }
    let count = first.shard.count;
    let missing: Vec<String> = (0..count)
        .filter(|i| !shards.iter().any(|s| s.shard.index == *i))
        .map(|index| {
            let runs: Vec<String> = plan
                .iter()
                .filter(|r| Shard::of(&r.id, count) == index)
                .map(|r| format!("{} ({})", r.id, e.label(r)))
                .collect();
            let which = match runs.len() {
                0 => "no runs".to_string(),
                1 => format!("1 run: {}", listed(&runs)),
                n => format!("{n} runs: {}", listed(&runs)),
            };
            format!("shard {index}/{count} ({which})")
        })
        .collect();
    if !missing.is_empty() {
        return Err(bad_input(format!(
            "{} of the {count} shards {} missing: {}",
            missing.len(),
            if missing.len() == 1 { "is" } else { "are" },
            missing.join("; ")
        )));
    }

    // Every run's row, from the shard that holds it, read as the sweep reads it.
    let mut holder: Vec<&ShardDir> = Vec::with_capacity(plan.len());
    let mut rows = Vec::with_capacity(plan.len());
    let mut problems: Vec<String> = Vec::new();
    let mut lacking: Vec<(usize, Vec<String>)> = Vec::new();
    for run in &plan {
        let Some(k) = shards.iter().position(|s| s.shard.holds(run)) else {
            return Err(bad_input(format!("run {}: no shard given holds it", run.id)));
        };
        let s = &shards[k];
        holder.push(s);
        let path = run_file(&s.dir, run, "row");
        if std::fs::symlink_metadata(&path).is_err_and(|err| err.kind() == std::io::ErrorKind::NotFound) {
            match lacking.iter_mut().find(|(j, _)| *j == k) {
                Some((_, ids)) => ids.push(format!("{} ({})", run.id, e.label(run))),
                None => lacking.push((k, vec![format!("{} ({})", run.id, e.label(run))])),
            }
            rows.push(None);
            continue;
        }
        match read_row(&e, run, &path) {
            Ok((_, fields)) => rows.push(Some(fields)),
            Err(why) => {
                problems.push(format!(
                    "run {} ({}): its row is damaged ({}: {why})",
                    run.id,
                    e.label(run),
                    path.display()
                ));
                rows.push(None);
            }
        }
    }
    for (k, ids) in &lacking {
        let s = &shards[*k];
        problems.push(format!(
            "{} (shard {}) lacks {} of its {} runs: {} — finish it with `monoslam sweep EXPERIMENT.json --out {} --shard {}`",
            s.dir.display(),
            s.shard,
            ids.len(),
            s.manifest.shard_runs,
            listed(ids),
            s.dir.display(),
            s.shard
        ));
    }
    if !problems.is_empty() {
        return Err(bad_input(format!("nothing was merged: {}", problems.join("; "))));
    }

    // The merged folder, built beside --out and renamed into place.
    let replacing = check_out(out, &first.manifest)?;
    let tmp = crate::output::beside(out, "tmp");
    let parent = tmp.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).with_context(|| format!("{}: cannot create", parent.display()))?;
    let _ = std::fs::remove_dir_all(&tmp);
    let built = build(&tmp, &e, &plan, &holder, &rows, &first.experiment, &first.manifest, count);
    let written = match built {
        Ok(w) => w,
        Err(err) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(err.into());
        }
    };
    put_in_place(&tmp, out, replacing)?;
    print_summary(&e, &plan, &rows, out);
    let dir = out.display();
    let plots: Vec<String> = written.iter().map(|p| format!("{dir}/plots/{p}")).collect();
    outln!(
        "merged {count} shards ({} run{}) into {dir}/summary.csv, {dir}/runs/, {}",
        plan.len(),
        if plan.len() == 1 { "" } else { "s" },
        plots.join(", ")
    );
    Ok(())
}

/// Writes the merged folder into `tmp`; returns the plots' file names.
#[allow(clippy::too_many_arguments)]
fn build(
    tmp: &Path,
    e: &Experiment,
    plan: &[RunSpec],
    holder: &[&ShardDir],
    rows: &[Option<Vec<String>>],
    experiment: &str,
    manifest: &ShardManifest,
    count: u64,
) -> anyhow::Result<Vec<String>> {
    std::fs::create_dir_all(tmp.join("runs")).with_context(|| format!("{}: cannot create", tmp.display()))?;
    std::fs::create_dir_all(tmp.join("plots")).with_context(|| format!("{}: cannot create", tmp.display()))?;
    for (run, s) in plan.iter().zip(holder) {
        for suffix in RUN_FILES {
            let from = run_file(&s.dir, run, suffix);
            if std::fs::symlink_metadata(&from).is_err() {
                continue;
            }
            let to = run_file(tmp, run, suffix);
            std::fs::hard_link(&from, &to)
                .or_else(|_| std::fs::copy(&from, &to).map(|_| ()))
                .with_context(|| format!("{}: cannot copy to {}", from.display(), to.display()))?;
        }
    }
    write_atomic(&tmp.join("experiment.json"), experiment)?;
    // The summary from the rows as read (each checked above), in plan order: the sweep's own.
    let mut summary = e.summary_header() + "\n";
    for (run, s) in plan.iter().zip(holder) {
        let (line, _) = read_row(e, run, &run_file(&s.dir, run, "row")).map_err(anyhow::Error::msg)?;
        summary.push_str(&line);
        summary.push('\n');
    }
    write_atomic(&tmp.join("summary.csv"), &summary)?;
    let merged = MergeManifest {
        experiment_fnv1a: manifest.experiment_fnv1a.clone(),
        plan_fnv1a: manifest.plan_fnv1a.clone(),
        runs: plan.len(),
        shards: count,
    };
    write_atomic(&tmp.join(MERGE_MANIFEST), &(serde_json::to_string_pretty(&merged)? + "\n"))?;
    let written = write_plots(e, plan, rows, tmp)?;
    Ok(written
        .iter()
        .map(|p| Path::new(p).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default())
        .collect())
}

/// What stands at `--out` now.
enum Replacing {
    /// Nothing (or an empty folder, removed when the merge is put in place).
    Nothing,
    /// An earlier merge of the same experiment.
    EarlierMerge,
}

/// Refuses an `--out` that is neither new, empty, nor an earlier merge of the same experiment.
fn check_out(out: &Path, shard: &ShardManifest) -> Result<Replacing, Failure> {
    let shown = out.display();
    let meta = match std::fs::symlink_metadata(out) {
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => return Ok(Replacing::Nothing),
        Err(err) => return Err(bad_input(format!("{shown}: cannot read: {err}"))),
        Ok(m) => m,
    };
    if !meta.is_dir() {
        return Err(bad_input(format!("{shown}: exists and is not a folder (nothing was written)")));
    }
    let empty =
        std::fs::read_dir(out).map_err(|err| bad_input(format!("{shown}: cannot read: {err}")))?.next().is_none();
    if empty {
        return Ok(Replacing::Nothing);
    }
    let earlier = std::fs::read_to_string(out.join(MERGE_MANIFEST))
        .ok()
        .and_then(|t| serde_json::from_str::<MergeManifest>(&t).ok());
    match earlier {
        Some(m) if m.experiment_fnv1a == shard.experiment_fnv1a && m.plan_fnv1a == shard.plan_fnv1a => {
            Ok(Replacing::EarlierMerge)
        }
        Some(_) => Err(bad_input(format!(
            "{shown}: holds the merge of another experiment; give a new or empty folder (nothing was written)"
        ))),
        None => Err(bad_input(format!(
            "{shown}: exists and is not empty (nor an earlier merge of this experiment); give a new or empty folder \
             (nothing was written)"
        ))),
    }
}

/// Renames `tmp` to `out`; an earlier merge there is moved aside first and removed after (put
/// back if the rename fails).
fn put_in_place(tmp: &Path, out: &Path, replacing: Replacing) -> Result<(), Failure> {
    let fail = |message: String| {
        let _ = std::fs::remove_dir_all(tmp);
        Failure { status: 1, message }
    };
    match replacing {
        Replacing::Nothing => {
            if out.is_dir() {
                std::fs::remove_dir(out).map_err(|err| fail(format!("{}: cannot replace: {err}", out.display())))?;
            }
            std::fs::rename(tmp, out).map_err(|err| fail(format!("{}: cannot create: {err}", out.display())))
        }
        Replacing::EarlierMerge => {
            let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let old = out.with_file_name(format!(".{name}.old-{}", std::process::id()));
            std::fs::rename(out, &old).map_err(|err| fail(format!("{}: cannot replace: {err}", out.display())))?;
            if let Err(err) = std::fs::rename(tmp, out) {
                let restored = std::fs::rename(&old, out).is_ok();
                return Err(fail(format!(
                    "{}: cannot replace: {err} ({})",
                    out.display(),
                    if restored {
                        "the earlier merge is unchanged".to_string()
                    } else {
                        format!("the earlier merge is kept in {}", old.display())
                    }
                )));
            }
            let _ = std::fs::remove_dir_all(&old);
            Ok(())
        }
    }
}

/// Whether two paths name one folder.
fn same_dir(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
