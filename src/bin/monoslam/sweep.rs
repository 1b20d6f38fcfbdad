//! `monoslam sweep`: an experiment's runs in parallel, resumable, then the tidy CSV and the plots.
//!
//! `DIR/runs/<id>.row` (the run's CSV line, written last), `<id>.frames.csv` (per frame) and, for
//! the first seed of each point, `<id>.trajectory.tum`, `<id>.truth.tum`, `<id>.map.txt`,
//! `<id>.truth-points.txt`; `DIR/summary.csv`, `DIR/experiment.json`, `DIR/plots/*.svg`.
//!
//! With `--shard I/N`, only the runs of that shard ([`Shard`]); `DIR/summary.csv` holds their rows
//! (in plan order), `DIR/shard.json` says which experiment and shard the folder holds, and no plots
//! are drawn: `monoslam sweep merge` (`merge.rs`) joins the shards and draws them.

use crate::io::{Failure, bad_input, read_text};
use anyhow::Context;
use monoslam::experiment::plot::{self, Plane, Series};
use monoslam::experiment::{
    Experiment, FrameRow, RunSpec, SUMMARY_COLUMNS, Shard, Source, anees_band, anees_in_band, ate_percent, band, fnv1a,
    mean_and_quantiles, num, parse_frames_csv, plan_hash,
};
use monoslam::formats::points::{parse_points, write_points};
use monoslam::formats::tum::{parse_tum, write_tum};
use monoslam::metrics::chi2::chi2_quantile;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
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
    let fields = split_csv(line)?;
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

/// The fields of a CSV line (`"…"` quotes a field, `""` a quote inside it).
fn split_csv(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let mut field = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        field.push('"');
                    }
                    Some('"') => break,
                    Some(c) => field.push(c),
                    None => return Err("a quote is not closed".to_string()),
                }
            }
            if !matches!(chars.peek(), None | Some(',')) {
                return Err("a quoted field goes on after its closing quote".to_string());
            }
        } else {
            while let Some(c) = chars.next_if(|c| *c != ',') {
                field.push(c);
            }
        }
        fields.push(field);
        if chars.next().is_none() {
            return Ok(fields);
        }
    }
}

pub fn run_file(dir: &Path, run: &RunSpec, suffix: &str) -> PathBuf {
    dir.join("runs").join(format!("{}.{suffix}", run.id))
}

/// Whether a run is the first seed of its point (its trajectory and map are kept).
fn keeps_paths(e: &Experiment, run: &RunSpec) -> bool {
    run.seed == e.seeds[0]
}

/// Runs one run and writes its files; the `.row` file last, so that its presence means done.
fn execute(e: &Experiment, dir: &Path, run: &RunSpec) -> anyhow::Result<()> {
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

/// The field `name` of a row (the parameters, then `SUMMARY_COLUMNS`, then the time).
fn field<'r>(e: &Experiment, row: &'r [String], name: &str) -> Option<&'r str> {
    let i = e.parameters.len() + monoslam::experiment::SUMMARY_COLUMNS.iter().position(|c| *c == name)?;
    row.get(i).map(String::as_str)
}

/// A numeric field of a row.
fn column(e: &Experiment, row: &[String], name: &str) -> Option<f64> {
    field(e, row, name).and_then(|v| v.parse().ok())
}

/// `noise.pixel_std = 1, …` (a parameter that sets several paths is named by its first).
fn point_label(e: &Experiment, point: usize) -> String {
    let parts: Vec<String> = e
        .parameters
        .iter()
        .zip(&e.points[point])
        .map(|(k, v)| format!("{} = {}", k.split(',').next().unwrap_or(k).trim(), monoslam::experiment::value_text(v)))
        .collect();
    if parts.is_empty() { e.name.clone() } else { parts.join(", ") }
}

pub fn print_summary(e: &Experiment, plan: &[RunSpec], rows: &[Option<Vec<String>>], out: &Path) {
    outln!("{} — {}", e.name, e.description);
    outln!(
        "  {:<44} {:>5} {:>16} {:>14} {:>10} {:>14} {:>12} {:>9} {:>9}",
        "point",
        "runs",
        "Sim(3) ATE/len",
        "reproj. RMS",
        "mean NEES",
        "ANEES in band",
        "scale in 2σ",
        "untrusted",
        "diverged"
    );
    for point in 0..e.points.len() {
        let rs: Vec<&Vec<String>> =
            plan.iter().zip(rows).filter(|(r, _)| r.point == point).filter_map(|(_, row)| row.as_ref()).collect();
        let mean = |f: &dyn Fn(&Vec<String>) -> Option<f64>| {
            let v: Vec<f64> = rs.iter().filter_map(|r| f(r)).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        let ate = mean(&|r| Some(100.0 * column(e, r, "ate_rmse_sim3")? / column(e, r, "trajectory_length")?));
        let reproj = mean(&|r| column(e, r, "reprojection_rms_settled"));
        let nees = mean(&|r| column(e, r, "mean_nees"));
        let in_2sigma = mean(&|r| column(e, r, "scale_in_2sigma").map(|s| 100.0 * s));
        let anees = anees_in_band(&point_frames(out, plan, rows, point)).map(|a| 100.0 * a.share);
        let untrusted = rs.iter().filter(|r| field(e, r, "trusted") == Some("false")).count();
        let diverged = rs.iter().filter(|r| field(e, r, "diverged") == Some("true")).count();
        let show = |v: Option<f64>, unit: &str| v.map_or("—".to_string(), |x| format!("{x:.3}{unit}"));
        let pct = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.0} %"));
        outln!(
            "  {:<44} {:>5} {:>16} {:>14} {:>10} {:>14} {:>12} {:>9} {:>9}",
            point_label(e, point),
            rs.len(),
            show(ate, " %"),
            show(reproj, " px"),
            show(nees, ""),
            pct(anees),
            pct(in_2sigma),
            untrusted,
            diverged
        );
    }
}

/// The per-frame rows of every finished run of a point.
fn point_frames(out: &Path, plan: &[RunSpec], rows: &[Option<Vec<String>>], point: usize) -> Vec<Vec<FrameRow>> {
    plan.iter()
        .zip(rows)
        .filter(|(r, row)| r.point == point && row.is_some())
        .filter_map(|(r, _)| parse_frames_csv(&std::fs::read_to_string(run_file(out, r, "frames.csv")).ok()?).ok())
        .collect()
}

pub fn write_plots(
    e: &Experiment,
    plan: &[RunSpec],
    rows: &[Option<Vec<String>>],
    out: &Path,
) -> anyhow::Result<Vec<String>> {
    let dir = out.join("plots");
    let mut written = Vec::new();
    let mut save = |name: &str, svg: String| -> anyhow::Result<()> {
        let p = dir.join(name);
        write_atomic(&p, &svg)?;
        written.push(p.display().to_string());
        Ok(())
    };
    let frames: Vec<Vec<Vec<FrameRow>>> = (0..e.points.len()).map(|p| point_frames(out, plan, rows, p)).collect();
    let seeds = e.seeds.len();
    let series = |value: &dyn Fn(&FrameRow) -> Option<f64>| -> Vec<Series> {
        frames
            .iter()
            .enumerate()
            .filter(|(_, runs)| !runs.is_empty())
            .map(|(p, runs)| {
                let refs: Vec<&[FrameRow]> = runs.iter().map(Vec::as_slice).collect();
                Series { label: point_label(e, p), band: band(&refs, value) }
            })
            .filter(|s| !s.band.frames.is_empty())
            .collect()
    };
    let over = if seeds > 1 { format!(" (mean and 5–95 % over {seeds} seeds)") } else { String::new() };
    let error = series(&|f| f.position_error);
    if !error.is_empty() {
        save("position_error.svg", plot::lines(&format!("Position error{over}"), "‖r̂ − r‖ (m)", &error, None, false))?;
    }
    save(
        "reprojection.svg",
        plot::lines(
            &format!("Reprojection RMS{over}"),
            "RMS of z − h(x̂) (px)",
            &series(&|f| f.reprojection_rms),
            None,
            false,
        ),
    )?;
    let nees = series(&|f| f.nees);
    if !nees.is_empty() {
        let band = anees_band(seeds);
        let label = format!("95 % band of a {seeds}-seed mean");
        save(
            "nees.svg",
            plot::lines(&format!("Position NEES{over}"), "NEES (3 dof)", &nees, Some((&label, band.0, band.1)), true),
        )?;
    }
    let nis = series(&|f| f.nis_per_dof());
    if !nis.is_empty() {
        // The band of a mean over seeds of NIS/dof, at the typical dof of the first series.
        let mut dofs: Vec<usize> = frames[0].iter().flatten().map(|f| f.nis_dof).filter(|d| *d > 0).collect();
        dofs.sort_unstable();
        let dof = dofs.get(dofs.len() / 2).copied().unwrap_or(2) as f64 * seeds as f64;
        let band = (chi2_quantile(0.025, dof) / dof, chi2_quantile(0.975, dof) / dof);
        save(
            "nis.svg",
            plot::lines(&format!("NIS / dof{over}"), "NIS / dof", &nis, Some(("95 % χ² band", band.0, band.1)), false),
        )?;
    }
    // A metric against a single numeric parameter.
    let ate_pct = |r: &Vec<String>| ate_percent(column(e, r, "ate_rmse_sim3"), column(e, r, "trajectory_length"));
    if e.parameters.len() == 1 && e.points.len() > 1 && e.points.iter().all(|p| p[0].is_number()) {
        let mut pts = Vec::new();
        let mut reproj = Vec::new();
        for (p, values) in e.points.iter().enumerate() {
            let rs: Vec<&Vec<String>> =
                plan.iter().zip(rows).filter(|(r, _)| r.point == p).filter_map(|(_, row)| row.as_ref()).collect();
            let x = values[0].as_f64().unwrap_or(0.0);
            let a: Vec<f64> = rs.iter().filter_map(|r| ate_pct(r)).collect();
            if let Some((m, lo, hi)) = mean_and_quantiles(&a) {
                pts.push((x, m, lo, hi));
            }
            let b: Vec<f64> = rs.iter().filter_map(|r| column(e, r, "reprojection_rms_settled")).collect();
            if let Some((m, lo, hi)) = mean_and_quantiles(&b) {
                reproj.push((x, m, lo, hi));
            }
        }
        let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let log_x = xs.iter().all(|x| *x > 0.0)
            && xs.iter().cloned().fold(0.0, f64::max) / xs.iter().cloned().fold(f64::MAX, f64::min) > 20.0;
        let name = e.parameters[0].split(',').next().unwrap_or_default().trim().to_string();
        let figures = [
            ("ate_vs_parameter.svg", "Sim(3) ATE", "Sim(3) ATE / trajectory length (%)", &pts),
            ("reprojection_vs_parameter.svg", "Reprojection RMS (frames 30 on)", "reprojection RMS (px)", &reproj),
        ];
        for (file, what, y_label, points) in figures {
            if !points.is_empty() {
                let title = format!("{what} against {name}{over}");
                save(file, plot::against_parameter(&title, &e.parameters[0], y_label, points, log_x))?;
            }
        }
    }
    // The heat map of two parameters.
    if e.parameters.len() == 2 {
        let distinct = |i: usize| {
            let mut v: Vec<serde_json::Value> = Vec::new();
            for p in &e.points {
                if !v.contains(&p[i]) {
                    v.push(p[i].clone());
                }
            }
            v
        };
        let (xs, ys) = (distinct(0), distinct(1));
        let cells: Vec<Vec<Option<f64>>> = ys
            .iter()
            .map(|y| {
                xs.iter()
                    .map(|x| {
                        let p = e.points.iter().position(|p| &p[0] == x && &p[1] == y)?;
                        let a: Vec<f64> = plan
                            .iter()
                            .zip(rows)
                            .filter(|(r, _)| r.point == p)
                            .filter_map(|(_, row)| ate_pct(row.as_ref()?))
                            .collect();
                        mean_and_quantiles(&a).map(|m| m.0)
                    })
                    .collect()
            })
            .collect();
        let ticks = |v: &[serde_json::Value]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        save(
            "ate_heatmap.svg",
            plot::heatmap(
                &format!("Sim(3) ATE / trajectory length (mean over {seeds} seeds)"),
                &e.parameters[0],
                &ticks(&xs),
                &e.parameters[1],
                &ticks(&ys),
                &cells,
                " %",
            ),
        )?;
    }
    // The path and the map of the first seed of each point, when there are few points.
    let planes = match e.source {
        Source::Scene(_) => {
            [("top", Plane { h: 0, v: 1, flip_v: false }), ("side", Plane { h: 0, v: 2, flip_v: false })]
        }
        Source::Tracks { .. } => {
            [("top", Plane { h: 0, v: 2, flip_v: false }), ("side", Plane { h: 0, v: 1, flip_v: true })]
        }
    };
    let with_paths = if e.points.len() <= 3 { e.points.len() } else { 0 };
    for (i, run) in plan.iter().filter(|r| keeps_paths(e, r)).take(with_paths).enumerate() {
        let read_tum = |s: &str| {
            std::fs::read_to_string(run_file(out, run, s)).ok().and_then(|t| parse_tum(&t).ok()).unwrap_or_default()
        };
        let read_pts = |s: &str| {
            std::fs::read_to_string(run_file(out, run, s)).ok().and_then(|t| parse_points(&t).ok()).unwrap_or_default()
        };
        let (est, truth, map, true_pts) =
            (read_tum("trajectory.tum"), read_tum("truth.tum"), read_pts("map.txt"), read_pts("truth-points.txt"));
        if est.is_empty() {
            continue;
        }
        for (view, plane) in planes {
            let title = format!("{} — {} view", point_label(e, run.point), view);
            let suffix =
                if plan.iter().filter(|r| keeps_paths(e, r)).count() > 1 { format!("_{i}") } else { String::new() };
            save(
                &format!("trajectory_{view}{suffix}.svg"),
                plot::trajectory(&title, &truth, &est, &true_pts, &map, plane),
            )?;
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::split_csv;

    #[test]
    fn csv_fields_may_be_quoted() {
        assert_eq!(split_csv("a,,b").unwrap(), ["a", "", "b"]);
        assert_eq!(split_csv(r#""x,y",1,"say ""hi""""#).unwrap(), ["x,y", "1", r#"say "hi""#]);
        assert_eq!(split_csv("").unwrap(), [""]);
        assert!(split_csv(r#""open,1"#).is_err());
        assert!(split_csv(r#""a"b,1"#).is_err());
    }
}
