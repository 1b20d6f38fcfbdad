//! `monoslam run`, and the run that `track --run` ends with: the filter over a track file with a
//! progress line, its outputs written all or nothing with the others, the summary printed.

use crate::io::{Failure, bad_input, read_config, read_points, read_tracks, read_truth};
use crate::output::Outputs;
use crate::summary;
use monoslam::dataset::FrameClock;
use monoslam::ekf::{Config, MapPoint};
use monoslam::formats::tum::write_tum;
use monoslam::run::writers::{map_text, report_json};
use monoslam::run::{self, RunOptions, RunOutput};
use monoslam::tracks::Tracks;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// What `run` reads.
pub struct RunInputs {
    pub tracks: PathBuf,
    pub config: PathBuf,
    pub filter: Option<PathBuf>,
    pub truth: Option<PathBuf>,
    pub truth_points: Option<PathBuf>,
    pub init_from_truth: bool,
}

/// Where `run` (and `track --run`) writes.
pub struct RunOutputs {
    pub report: Option<PathBuf>,
    pub trajectory: Option<PathBuf>,
    pub map: Option<PathBuf>,
    pub map_all: Option<PathBuf>,
}

/// Runs the pipeline with a progress line on a terminal; errors name `source`, the tracks.
pub fn run_pipeline(source: &str, tracks: &Tracks, config: &Config, options: RunOptions) -> Result<RunOutput, Failure> {
    let start = Instant::now();
    let mut clock = || start.elapsed().as_secs_f64() * 1e3;
    let tty = std::io::stderr().is_terminal();
    let mut last_shown = 0.0f64;
    let mut progress = |done: usize, total: usize| {
        let t = start.elapsed().as_secs_f64();
        if tty && t > 0.5 && (t - last_shown > 0.1 || done == total) {
            last_shown = t;
            err!("\rframe {done}/{total} ({:.0}%)", 100.0 * done as f64 / total as f64);
        }
    };
    let out =
        run::run(tracks, config, options, &mut clock, &mut progress).map_err(|e| bad_input(format!("{source}: {e}")));
    if tty && last_shown > 0.0 {
        err!("\r\x1b[K");
    }
    out
}

/// Adds the outputs of a run that `paths` asks for.
pub fn add_run_outputs(outputs: &mut Outputs, out: &RunOutput, paths: &RunOutputs) {
    if let Some(p) = &paths.report {
        outputs.add(Some(p), report_json(&out.report));
    }
    outputs.add(paths.trajectory.as_deref(), write_tum(&out.trajectory));
    outputs.add(paths.map.as_deref(), map_text(&out.map.iter().collect::<Vec<_>>()));
    if paths.map_all.is_some() {
        let all: Vec<&MapPoint> = out.every_feature();
        outputs.add(paths.map_all.as_deref(), map_text(&all));
    }
}

pub fn cmd_run(inputs: &RunInputs, paths: &RunOutputs) -> Result<(), Failure> {
    let config = read_config(&inputs.config, inputs.filter.as_deref())?;
    let tracks = read_tracks(&inputs.tracks)?;
    let truth = inputs.truth.as_deref().map(|p| read_truth(p, config.filter.fps)).transpose()?;
    let points = inputs.truth_points.as_deref().map(read_points).transpose()?;
    if inputs.init_from_truth && truth.is_none() {
        return Err(bad_input("--init-from-truth needs --truth"));
    }
    let options =
        RunOptions { truth: truth.as_ref(), truth_points: points.as_deref(), init_from_truth: inputs.init_from_truth };
    run_and_write_with(&inputs.tracks.display().to_string(), &tracks, &config, options, None, Outputs::default(), paths)
}

/// Runs the filter over `tracks` (named `source` in messages), then writes `outputs` and the
/// run's outputs together, all or nothing, and prints the summary. With a dataset's `clock`, the
/// estimated trajectory carries its images' timestamps (else `frame / fps`).
pub fn run_and_write_with(
    source: &str,
    tracks: &Tracks,
    config: &Config,
    options: RunOptions,
    clock: Option<&FrameClock>,
    mut outputs: Outputs,
    paths: &RunOutputs,
) -> Result<(), Failure> {
    let mut out = run_pipeline(source, tracks, config, options)?;
    if let Some(clock) = clock {
        out.trajectory = run::trajectory_at(&out.report.per_frame, |f| clock.timestamp_of(f));
    }
    add_run_outputs(&mut outputs, &out, paths);
    let written = crate::output::commit(outputs)?;
    summary::print(source, &out);
    if !written.is_empty() {
        outln!("wrote {}", written.join(", "));
    }
    match &out.failure {
        None => Ok(()),
        Some(e) => Err(Failure { status: 1, message: format!("{source}: {e}") }),
    }
}
