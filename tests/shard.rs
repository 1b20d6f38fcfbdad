//! Sweeps cut into shards (`monoslam sweep --shard I/N`) and merged (`monoslam sweep merge`): the
//! merge equals the unsharded sweep, and what cannot be merged is refused, naming why.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{monoslam, s, scratch};
use std::path::{Path, PathBuf};
use std::process::Output;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// 2 noise levels × 3 seeds on a 20-frame room: 6 runs, so 7 shards leave one empty at least.
fn experiment(seeds: usize) -> String {
    format!(
        r#"{{"name": "shards", "description": "two noise levels", "scene": "room", "seeds": {seeds},
  "set": {{"trajectory.frames": 20, "trajectory.keyframes": [
      {{"frame": 0, "position": [-2, -1, 1.2], "look_at": [0.8, 0, 0.75]}},
      {{"frame": 19, "position": [-1.8, -0.8, 1.2], "look_at": [0.9, 0.2, 0.8]}}]}},
  "grid": {{"noise.pixel_std": [0.5, 2]}}}}"#
    )
}

/// Runs shard `i` of `n` into `dir/name-i`; returns the folder.
fn shard(exp: &Path, dir: &Path, name: &str, i: u64, n: u64) -> PathBuf {
    let out = dir.join(format!("{name}-{i}"));
    let o = monoslam(&["sweep", s(exp), "--out", s(&out), "--shard", &format!("{i}/{n}")]);
    assert!(o.status.success(), "shard {i}/{n}: {}", stderr(&o));
    out
}

/// Runs all `n` shards; returns their folders.
fn shards(exp: &Path, dir: &Path, name: &str, n: u64) -> Vec<PathBuf> {
    (0..n).map(|i| shard(exp, dir, name, i, n)).collect()
}

fn merge(dirs: &[PathBuf], out: &Path) -> Output {
    let mut args = vec!["sweep", "merge"];
    args.extend(dirs.iter().map(|d| s(d)));
    args.extend(["--out", s(out)]);
    monoslam(&args)
}

/// The file names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn n_shards_merged_equal_the_unsharded_sweep_but_for_the_time() {
    let dir = scratch("shard-equal");
    let exp = dir.join("exp.json");
    std::fs::write(&exp, experiment(3)).unwrap();
    let full = dir.join("full");
    let o = monoslam(&["sweep", s(&exp), "--out", s(&full)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&full.join("summary.csv"));
    assert_eq!(csv.lines().count(), 7);
    let plots = names(&full.join("plots"));
    assert!(plots.len() >= 8, "{plots:?}");
    for n in [1u64, 3, 7] {
        let parts = shards(&exp, &dir, &format!("n{n}"), n);
        // The shards are disjoint and cover the runs: their rows add up to the experiment's.
        let mut rows: Vec<String> = Vec::new();
        for p in &parts {
            let part = read(&p.join("summary.csv"));
            assert_eq!(part.lines().next(), csv.lines().next(), "each shard's summary has the header");
            rows.extend(part.lines().skip(1).map(common::without_time));
            assert!(!p.join("plots").exists(), "a shard draws no plots");
        }
        rows.sort();
        let mut all: Vec<String> = csv.lines().skip(1).map(common::without_time).collect();
        all.sort();
        assert_eq!(rows, all, "{n} shards hold every run once");
        if n == 7 {
            let empty = parts.iter().filter(|p| read(&p.join("summary.csv")).lines().count() == 1).count();
            assert!(empty >= 1, "7 shards of 6 runs leave one empty");
        }
        // Merged in any order: the unsharded summary (but for time_ms) and the same plots.
        let mut given = parts.clone();
        given.reverse();
        let merged = dir.join(format!("merged-{n}"));
        let o = merge(&given, &merged);
        assert!(o.status.success(), "{n} shards: {}", stderr(&o));
        let merged_csv = read(&merged.join("summary.csv"));
        assert_eq!(common::without_time(&merged_csv), common::without_time(&csv), "{n} shards");
        assert_eq!(names(&merged.join("plots")), plots, "{n} shards");
        for f in &plots {
            assert_eq!(read(&merged.join("plots").join(f)), read(&full.join("plots").join(f)), "{n} shards: {f}");
        }
        assert_eq!(names(&merged.join("runs")), names(&full.join("runs")), "{n} shards: the runs' files");
        assert_eq!(read(&merged.join("experiment.json")), read(&exp));
        // The merged folder is a sweep's folder: sweeping into it again finds every run done.
        let o = monoslam(&["sweep", s(&exp), "--out", s(&merged)]);
        assert!(stderr(&o).contains("6 already in") && stderr(&o).contains("0 to run"), "{}", stderr(&o));
        assert_eq!(read(&merged.join("summary.csv")), merged_csv, "the merged rows are the runs' rows");
    }
    // A merge may be made again over an earlier merge of the same experiment.
    let parts: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("n3-{i}"))).collect();
    let o = merge(&parts, &dir.join("merged-3"));
    assert!(o.status.success(), "{}", stderr(&o));
    let leftovers: Vec<String> = names(&dir).into_iter().filter(|n| n.starts_with('.')).collect();
    assert!(leftovers.is_empty(), "no temporary folder is left: {leftovers:?}");
}

#[test]
fn merge_refuses_missing_duplicate_mixed_and_damaged_shards_writing_nothing() {
    let dir = scratch("shard-refused");
    let exp = dir.join("exp.json");
    std::fs::write(&exp, experiment(3)).unwrap();
    let parts = shards(&exp, &dir, "s", 3);
    let out = dir.join("merged");
    let refused = |dirs: &[PathBuf], needle: &str| {
        let o = merge(dirs, &out);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(needle), "`{}` lacks `{needle}`", stderr(&o));
        assert!(!out.exists(), "nothing is written");
        let leftovers: Vec<String> = names(&dir).into_iter().filter(|n| n.starts_with('.')).collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        stderr(&o)
    };
    // A shard left out: named, with its runs.
    let err = refused(&parts[..2], "1 of the 3 shards is missing: shard 2/3 (");
    let held: Vec<String> = read(&parts[2].join("summary.csv")).lines().skip(1).map(str::to_string).collect();
    let ids: Vec<String> =
        names(&parts[2].join("runs")).into_iter().filter_map(|n| n.strip_suffix(".row").map(str::to_string)).collect();
    assert_eq!(ids.len(), held.len());
    for id in &ids {
        assert!(err.contains(id.as_str()), "`{err}` names run {id}");
    }
    // The same shard twice (a copy of its folder).
    let copy = dir.join("copy-of-0");
    std::fs::create_dir_all(copy.join("runs")).unwrap();
    for f in ["experiment.json", "shard.json", "summary.csv"] {
        std::fs::copy(parts[0].join(f), copy.join(f)).unwrap();
    }
    for f in names(&parts[0].join("runs")) {
        std::fs::copy(parts[0].join("runs").join(&f), copy.join("runs").join(&f)).unwrap();
    }
    refused(
        &[parts[0].clone(), parts[1].clone(), copy.clone(), parts[2].clone()],
        &format!("{} and {} are both shard 0/3: give each shard once", parts[0].display(), copy.display()),
    );
    // A shard of another experiment (4 seeds), and one of another count.
    let other = dir.join("other.json");
    std::fs::write(&other, experiment(4)).unwrap();
    let foreign = shard(&other, &dir, "other", 1, 3);
    refused(&[parts[0].clone(), foreign, parts[2].clone()], "are shards of different experiments");
    let halves = shard(&exp, &dir, "half", 1, 2);
    refused(&[parts[0].clone(), halves], "is shard 0/3 and");
    // A folder that is not a shard's.
    let full = dir.join("full");
    assert!(monoslam(&["sweep", s(&exp), "--out", s(&full)]).status.success());
    refused(std::slice::from_ref(&full), "not a shard's folder (no shard.json)");
    // A run's row damaged, and one missing: each named, nothing merged.
    let k = parts.iter().position(|p| names(&p.join("runs")).iter().filter(|n| n.ends_with(".row")).count() >= 2);
    let p = &parts[k.expect("a shard of at least 2 of the 6 runs")];
    let rows: Vec<String> = names(&p.join("runs")).into_iter().filter(|n| n.ends_with(".row")).collect();
    let (cut, gone) = (p.join("runs").join(&rows[0]), p.join("runs").join(&rows[1]));
    let text = read(&cut);
    std::fs::write(&cut, text.trim_end()).unwrap();
    std::fs::remove_file(&gone).unwrap();
    let err = refused(&parts, "nothing was merged: ");
    assert!(err.contains(&format!("{}: no newline at its end: cut short", cut.display())), "{err}");
    let id = rows[1].strip_suffix(".row").unwrap();
    assert!(err.contains(&format!("lacks 1 of its {} runs: {id} (", rows.len())), "{err}");
    // Finishing the shard (it runs those two again) makes it mergeable.
    let i = k.unwrap();
    let o = monoslam(&["sweep", s(&exp), "--out", s(p), "--shard", &format!("{i}/3")]);
    assert!(stderr(&o).contains("2 to run"), "{}", stderr(&o));
    // An --out that holds something else is refused and left alone.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = merge(&parts, &out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("exists and is not empty"), "{}", stderr(&o));
    assert_eq!(names(&out), ["notes.txt"]);
    std::fs::remove_dir_all(&out).unwrap();
    let o = merge(&parts, &out);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bad_shard_arguments_exit_2_with_a_message_and_write_nothing() {
    let dir = scratch("shard-args");
    let exp = dir.join("exp.json");
    std::fs::write(&exp, experiment(1)).unwrap();
    let out = dir.join("out");
    for (value, needle) in [
        ("4/4", "0-based: 0 to 3 for 4 shards"),
        ("1/0", "at least 1"),
        ("0/0", "at least 1"),
        ("2", "expected INDEX/COUNT"),
        ("one/4", "expected INDEX/COUNT"),
        ("-1/4", "expected INDEX/COUNT"),
        ("1/", "expected INDEX/COUNT"),
    ] {
        let o = monoslam(&["sweep", s(&exp), "--out", s(&out), &format!("--shard={value}")]);
        assert_eq!(o.status.code(), Some(2), "{value}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{value}: `{}` lacks `{needle}`", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        assert!(!out.exists(), "{value}: nothing is written");
    }
    // A shard's folder is its own.
    let o = monoslam(&["sweep", s(&exp), "--out", s(&out), "--shard", "0/2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = monoslam(&["sweep", s(&exp), "--out", s(&out), "--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds shard 0/2"), "{}", stderr(&o));
    // merge needs folders and --out.
    assert_eq!(monoslam(&["sweep", "merge", "--out", s(&dir.join("m"))]).status.code(), Some(2));
    assert_eq!(monoslam(&["sweep", "merge", s(&out)]).status.code(), Some(2));
}

#[test]
fn sweep_help_shows_the_sweep_and_its_merge() {
    let o = monoslam(&["sweep", "--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for needle in
        ["monoslam sweep EXPERIMENT.json --out DIR", "--shard <I/N>", "monoslam sweep merge SHARD_DIR", "merge"]
    {
        assert!(help.contains(needle), "`{help}` lacks `{needle}`");
    }
    let o = monoslam(&["sweep", "merge", "--help"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("byte for byte"));
    // Without arguments: the usage, exit 2.
    let o = monoslam(&["sweep"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Runs `scripts/sweep.sbatch` as Slurm would run array task `task` (bash, no Slurm needed).
fn sbatch_task(args: &[&str], env: &[(&str, &str)]) -> Output {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/sweep.sbatch");
    let mut c = std::process::Command::new("bash");
    c.arg(script).args(args).env("MONOSLAM", env!("CARGO_BIN_EXE_monoslam"));
    for v in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_STEP"] {
        c.env_remove(v);
    }
    c.envs(env.iter().copied()).output().expect("bash runs")
}

#[test]
fn the_sbatch_script_runs_the_shards_of_an_array_job() {
    let dir = scratch("shard-sbatch");
    let exp = dir.join("exp.json");
    std::fs::write(&exp, experiment(2)).unwrap();
    let out = dir.join("study");
    for task in ["0", "1", "2"] {
        let o = sbatch_task(
            &[s(&exp), s(&out)],
            &[("SLURM_ARRAY_TASK_ID", task), ("SLURM_ARRAY_TASK_COUNT", "3"), ("SLURM_ARRAY_TASK_MIN", "0")],
        );
        assert!(o.status.success(), "task {task}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("in shard {task}/3")), "{}", stderr(&o));
    }
    // A task run again alone, with the count given.
    let o = sbatch_task(&[s(&exp), s(&out), "3"], &[("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_COUNT", "1")]);
    assert!(o.status.success() && stderr(&o).contains("0 to run"), "{}", stderr(&o));
    let parts: Vec<PathBuf> = (0..3).map(|i| out.join(format!("shard-{i}"))).collect();
    let o = merge(&parts, &out.join("all"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&out.join("all/summary.csv")).lines().count(), 5);
    // A 1-based array without the count, and no array at all: refused with the usage.
    let o = sbatch_task(
        &[s(&exp), s(&out)],
        &[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_COUNT", "3"), ("SLURM_ARRAY_TASK_MIN", "1")],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the array must be --array=0-2"), "{}", stderr(&o));
    let o = sbatch_task(&[s(&exp), s(&out)], &[]);
    assert!(!o.status.success() && stderr(&o).contains("not a Slurm array task"), "{}", stderr(&o));
}
