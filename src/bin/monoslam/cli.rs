//! The command line: argument parsing, reading inputs, writing outputs, messages.

use crate::output;
use crate::summary;

use anyhow::Context;
use clap::{Parser, Subcommand};
use monoslam::ekf::config::{FilterSpec, parse_filter_spec};
use monoslam::ekf::{Config, MapPoint};
use monoslam::formats::points::{IdPoint, parse_points, write_points};
use monoslam::formats::tum::{parse_tum, write_tum};
use monoslam::run::writers::{map_text, report_json, trajectory_tum};
use monoslam::run::{self, RunOptions, RunOutput, Truth};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::{Tracks, write_tracks};
use output::Outputs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "monoslam",
    version,
    about = "Monocular EKF SLAM with inverse-depth features: simulate scenes, inspect tracks"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// The matrix kernels of the filter's update: `scalar` (no fused multiply-add: the same bits
    /// as the page's wasm build), `avx2+fma` or `avx512f` (default: the fastest this machine runs).
    #[arg(long, global = true, value_name = "KERNELS")]
    kernel: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scene file: write what the camera sees as a track file, and the ground truth.
    Simulate {
        /// The scene file (JSON).
        scene: PathBuf,
        /// Output: the observations, `frame feature dim value` per line.
        #[arg(long, value_name = "OUT.txt")]
        tracks: PathBuf,
        /// Output: the true trajectory, TUM format (`timestamp tx ty tz qx qy qz qw`, world_from_camera).
        #[arg(long, value_name = "OUT.tum")]
        truth: Option<PathBuf>,
        /// Output: the true points, `id x y z` per line.
        #[arg(long, value_name = "OUT.txt")]
        truth_points: Option<PathBuf>,
    },
    /// Make a scene file around a recorded camera path (TUM): its poses, the frame rate from its
    /// timestamps, and seeded points on the walls, floor and ceiling of a box around it and clutter
    /// away from it, about 200 seen per frame.
    Scene {
        /// The trajectory, TUM format (`timestamp tx ty tz qx qy qz qw`, world_from_camera).
        #[arg(long, value_name = "PATH.tum")]
        trajectory: PathBuf,
        /// Output: the scene file (JSON).
        #[arg(long, value_name = "SCENE.json")]
        out: PathBuf,
        /// The camera: a config or scene file (its "camera") or a camera object (default 640×480, f = 500 px).
        #[arg(long, value_name = "CAMERA.json")]
        camera: Option<PathBuf>,
        /// Number of points (default: about 200 seen in the median frame).
        #[arg(long)]
        points: Option<usize>,
        /// Seed of the points and of the pixel noise.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// First pose used (0-based).
        #[arg(long, default_value_t = 0)]
        start: usize,
        /// Poses used from --start (default: to the end).
        #[arg(long)]
        frames: Option<usize>,
        /// σ of the simulated pixel noise, px.
        #[arg(long, default_value_t = 1.0)]
        pixel_std: f64,
    },
    /// Track features through frames (a folder of PNG or JPEG files, in name order, or the files
    /// given): Shi-Tomasi corners followed by pyramidal Lucas-Kanade; writes a track file.
    Track {
        /// A folder (its .png, .jpg and .jpeg files, by name, are frames 0, 1, …) or the frames' files in order.
        #[arg(required = true, value_name = "IMAGES")]
        images: Vec<PathBuf>,
        /// Output: the tracks, `frame feature dim value` per line (distorted pixels).
        #[arg(long, value_name = "TRACKS.txt")]
        out: PathBuf,
        /// The config: its "tracker" section (default parameters without one) and its camera
        /// (the images' size, the undistorted gate, and the filter with --run).
        #[arg(long, value_name = "CONFIG.json")]
        config: Option<PathBuf>,
        /// Then run the filter on the tracks, as `monoslam run` (needs --config).
        #[arg(long, requires = "config")]
        run: bool,
        /// With --run: filter parameters that replace those of the config, field by field.
        #[arg(long, value_name = "FILTER.json", requires = "run")]
        filter: Option<PathBuf>,
        /// With --run: the report (JSON: metrics, per_frame, timing).
        #[arg(long, value_name = "REPORT.json", requires = "run")]
        report: Option<PathBuf>,
        /// With --run: the estimated trajectory (TUM, world_from_camera).
        #[arg(long, value_name = "EST.tum", requires = "run")]
        trajectory: Option<PathBuf>,
        /// With --run: the map in the final state, `id x y z`.
        #[arg(long, value_name = "MAP.txt", requires = "run")]
        map: Option<PathBuf>,
        /// With --run: the final map and every feature deleted along the way.
        #[arg(long, value_name = "MAP.txt", requires = "run")]
        map_all: Option<PathBuf>,
    },
    /// Inspect track files.
    Tracks {
        #[command(subcommand)]
        command: TracksCommand,
    },
    /// Run the filter over a track file; compare with the truth when given.
    Run {
        /// The track file.
        tracks: PathBuf,
        /// The config (camera and filter), or a scene file with an optional "filter" section.
        #[arg(long, value_name = "CONFIG.json")]
        config: PathBuf,
        /// Filter parameters that replace those of the config, field by field.
        #[arg(long, value_name = "FILTER.json")]
        filter: Option<PathBuf>,
        /// The true trajectory (TUM), for errors, NEES and --init-from-truth.
        #[arg(long, value_name = "TRUTH.tum")]
        truth: Option<PathBuf>,
        /// The true points (`id x y z`), for the map error.
        #[arg(long, value_name = "PTS.txt")]
        truth_points: Option<PathBuf>,
        /// Take the initial pose and velocities from the first two truth poses.
        #[arg(long)]
        init_from_truth: bool,
        /// Output: the report (JSON: metrics, per_frame, timing).
        #[arg(long, value_name = "REPORT.json")]
        report: Option<PathBuf>,
        /// Output: the estimated trajectory (TUM, world_from_camera).
        #[arg(long, value_name = "EST.tum")]
        trajectory: Option<PathBuf>,
        /// Output: the map in the final state, `id x y z` (inverse depth converted to XYZ).
        #[arg(long, value_name = "MAP.txt")]
        map: Option<PathBuf>,
        /// Output: the final map and every feature deleted along the way (at its last estimate).
        #[arg(long, value_name = "MAP.txt")]
        map_all: Option<PathBuf>,
    },
    /// Suggest the process noise (σ_a = σ_α) and the measurement noise (pixel_std) for a track
    /// file without ground truth; prints the candidates and the chosen "filter" section.
    Tune {
        /// The track file.
        tracks: PathBuf,
        /// The config (camera and filter), or a scene file with an optional "filter" section.
        #[arg(long, value_name = "CONFIG.json")]
        config: PathBuf,
        /// Filter parameters that replace those of the config, field by field.
        #[arg(long, value_name = "FILTER.json")]
        filter: Option<PathBuf>,
        /// Output: the suggested "filter" section, usable as `monoslam run --filter`.
        #[arg(long, value_name = "FILTER.json")]
        out: Option<PathBuf>,
        /// Run each candidate over the first N frames with observations (0: all).
        #[arg(long, value_name = "N", default_value_t = 600)]
        max_frames: usize,
    },
    /// Run an experiment: a grid of scene and filter parameters × seeds, in parallel and
    /// resumable; writes a tidy CSV, per-frame CSVs and SVG plots. With --shard, one slice of the
    /// runs (for many machines); `monoslam sweep merge` then joins the slices.
    #[command(
        args_conflicts_with_subcommands = true,
        subcommand_negates_reqs = true,
        override_usage = "monoslam sweep EXPERIMENT.json --out DIR [--jobs N] [--shard I/N]\n       \
                          monoslam sweep merge SHARD_DIR... --out DIR"
    )]
    Sweep {
        #[command(subcommand)]
        command: Option<SweepCommand>,
        /// The experiment file (JSON). (A file named `merge` is given as `./merge`.)
        #[arg(required = true)]
        experiment: Option<PathBuf>,
        /// The output folder (runs already in it are not run again).
        #[arg(long, value_name = "DIR", required = true)]
        out: Option<PathBuf>,
        /// Worker threads (default: one per core; at most 4 per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only shard I of N (0-based, 0 ≤ I < N; e.g. `--shard $SLURM_ARRAY_TASK_ID/8`): the
        /// runs whose id hashes (FNV-1a 64) to I mod N. Writes the shard's rows and its
        /// `shard.json`, no plots; `monoslam sweep merge` joins the N folders.
        #[arg(long, value_name = "I/N", value_parser = parse_shard)]
        shard: Option<monoslam::experiment::Shard>,
    },
    /// Simulate the built-in room scene, run the filter on it, and write everything to a folder.
    Demo {
        /// Where to write the outputs.
        #[arg(long, value_name = "DIR", default_value = "out/demo")]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join the folders of `monoslam sweep --shard I/N` (every shard of one experiment, each
    /// once) into one sweep folder: the runs, `summary.csv` (the unsharded sweep's, byte for byte
    /// but `time_ms`) and the plots. All or nothing: on any error --out is left as it was.
    Merge {
        /// The shards' output folders (any order).
        #[arg(required = true, value_name = "SHARD_DIR")]
        shards: Vec<PathBuf>,
        /// The merged folder: new, empty, or an earlier merge of the same experiment (replaced).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

/// `--shard I/N`.
fn parse_shard(text: &str) -> Result<monoslam::experiment::Shard, String> {
    monoslam::experiment::Shard::parse(text)
}

#[derive(Subcommand)]
enum TracksCommand {
    /// Frames, features, observations and track-length statistics of a track file.
    Info {
        /// The track file.
        tracks: PathBuf,
    },
}

/// An error and the exit status it calls for.
pub struct Failure {
    /// The exit status.
    pub status: u8,
    /// One line for stderr.
    pub message: String,
}

/// Bad input: exit status 2.
pub fn bad_input(message: impl Into<String>) -> Failure {
    Failure { status: 2, message: message.into() }
}

impl From<anyhow::Error> for Failure {
    /// Failures to write outputs: exit status 1.
    fn from(e: anyhow::Error) -> Self {
        Failure { status: 1, message: format!("{e:#}") }
    }
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(name) = &cli.kernel {
        let chosen = monoslam::linalg::Isa::from_name(name)
            .ok_or_else(|| format!("--kernel: expected scalar, avx2+fma or avx512f, found {name:?}"))
            .and_then(monoslam::linalg::Isa::choose);
        if let Err(message) = chosen {
            errln!("monoslam: {message}");
            return ExitCode::from(2);
        }
    }
    let result = match cli.command {
        Command::Simulate { scene, tracks, truth, truth_points } => {
            cmd_simulate(&scene, &tracks, truth.as_deref(), truth_points.as_deref())
        }
        Command::Scene { trajectory, out, camera, points, seed, start, frames, pixel_std } => {
            if !(0.0..=monoslam::scene::MAX_PIXEL_STD).contains(&pixel_std) {
                let found = if pixel_std.abs() < 1e6 { pixel_std.to_string() } else { format!("{pixel_std:e}") };
                Err(bad_input(format!(
                    "--pixel-std must be a number from 0 to {} px, found {found}",
                    monoslam::scene::MAX_PIXEL_STD
                )))
            } else {
                let options = monoslam::scene::TrajectoryScene { start, frames, points, seed, pixel_std };
                crate::scene_cmd::cmd_scene(&crate::scene_cmd::SceneArgs {
                    trajectory: &trajectory,
                    out: &out,
                    camera: camera.as_deref(),
                    options,
                })
            }
        }
        Command::Track { images, out, config, run, filter, report, trajectory, map, map_all } => {
            crate::track_cmd::cmd_track(&crate::track_cmd::TrackArgs {
                images: &images,
                out: &out,
                config: config.as_deref(),
                filter: filter.as_deref(),
                run,
                run_outputs: RunOutputs { report, trajectory, map, map_all },
            })
        }
        Command::Tracks { command: TracksCommand::Info { tracks } } => cmd_tracks_info(&tracks),
        Command::Run {
            tracks,
            config,
            filter,
            truth,
            truth_points,
            init_from_truth,
            report,
            trajectory,
            map,
            map_all,
        } => {
            let outputs = RunOutputs { report, trajectory, map, map_all };
            let inputs = RunInputs { tracks, config, filter, truth, truth_points, init_from_truth };
            cmd_run(&inputs, &outputs)
        }
        Command::Tune { tracks, config, filter, out, max_frames } => {
            crate::tune_cmd::cmd_tune(&crate::tune_cmd::TuneArgs {
                tracks: &tracks,
                config: &config,
                filter: filter.as_deref(),
                out: out.as_deref(),
                max_frames,
            })
        }
        Command::Demo { out } => cmd_demo(&out),
        Command::Sweep { command: Some(SweepCommand::Merge { shards, out }), .. } => {
            crate::merge::cmd_merge(&shards, &out)
        }
        Command::Sweep { command: None, experiment: Some(experiment), out: Some(out), jobs, shard } => {
            crate::sweep::cmd_sweep(&experiment, &out, jobs, shard)
        }
        // clap requires both without a subcommand; kept as an error rather than a panic.
        Command::Sweep { .. } => {
            Err(bad_input("sweep: give EXPERIMENT.json and --out DIR (see monoslam sweep --help)"))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            errln!("monoslam: {}", f.message);
            ExitCode::from(f.status)
        }
    }
}

/// The largest file read whole (scenes, configs, filters, truths, points, experiments), bytes:
/// track files, which may be larger, are streamed.
pub const MAX_TEXT_BYTES: u64 = 256 << 20;

/// A file read whole, at most [`MAX_TEXT_BYTES`] (so that `/dev/zero` is refused, not read
/// until memory runs out).
pub fn read_text(path: &Path) -> Result<String, Failure> {
    use std::io::Read;
    let cannot = |e: std::io::Error| bad_input(format!("{}: cannot read: {e}", path.display()));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut bytes = Vec::new();
    file.take(MAX_TEXT_BYTES + 1).read_to_end(&mut bytes).map_err(cannot)?;
    if bytes.len() as u64 > MAX_TEXT_BYTES {
        return Err(bad_input(format!(
            "{}: larger than {} MB, the most read whole",
            path.display(),
            MAX_TEXT_BYTES >> 20
        )));
    }
    String::from_utf8(bytes).map_err(|_| bad_input(format!("{}: cannot read: not UTF-8 text", path.display())))
}

pub fn read_tracks(path: &Path) -> Result<Tracks, Failure> {
    let file = std::fs::File::open(path).map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))?;
    // Streamed: memory holds the observations, not the text.
    let size = file.metadata().map_or(0, |m| m.len() as usize);
    monoslam::tracks::read_tracks_sized(std::io::BufReader::with_capacity(1 << 16, file), size)
        .map_err(|e| bad_input(e.located(&path.display().to_string())))
}

pub fn read_config(path: &Path, filter: Option<&Path>) -> Result<Config, Failure> {
    let overrides = match filter {
        None => FilterSpec::default(),
        Some(f) => parse_filter_spec(&read_text(f)?).map_err(|e| bad_input(format!("{}: {e}", f.display())))?,
    };
    Config::from_json_with(&read_text(path)?, &overrides).map_err(|e| {
        // A bad value may come from either file; name both when there are two.
        let source = match filter {
            Some(f) if e.key.starts_with("filter.") => format!("{} with {}", path.display(), f.display()),
            _ => path.display().to_string(),
        };
        bad_input(format!("{source}: {e}"))
    })
}

fn read_truth(path: &Path, fps: f64) -> Result<Truth, Failure> {
    let poses = parse_tum(&read_text(path)?).map_err(|e| bad_input(e.located(&path.display().to_string())))?;
    Truth::from_tum(&poses, fps).map_err(|e| bad_input(format!("{}: {e}", path.display())))
}

fn read_points(path: &Path) -> Result<Vec<IdPoint>, Failure> {
    parse_points(&read_text(path)?).map_err(|e| bad_input(e.located(&path.display().to_string())))
}

/// What `run` reads.
struct RunInputs {
    tracks: PathBuf,
    config: PathBuf,
    filter: Option<PathBuf>,
    truth: Option<PathBuf>,
    truth_points: Option<PathBuf>,
    init_from_truth: bool,
}

/// Where `run` (and `track --run`) writes.
pub struct RunOutputs {
    pub report: Option<PathBuf>,
    pub trajectory: Option<PathBuf>,
    pub map: Option<PathBuf>,
    pub map_all: Option<PathBuf>,
}

/// Runs the pipeline with a progress line on a terminal; errors name `source`, the tracks.
fn run_pipeline(source: &str, tracks: &Tracks, config: &Config, options: RunOptions) -> Result<RunOutput, Failure> {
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
fn add_run_outputs(outputs: &mut Outputs, out: &RunOutput, paths: &RunOutputs) {
    if let Some(p) = &paths.report {
        outputs.add(Some(p), report_json(&out.report));
    }
    outputs.add(paths.trajectory.as_deref(), trajectory_tum(&out.trajectory));
    outputs.add(paths.map.as_deref(), map_text(&out.map.iter().collect::<Vec<_>>()));
    if paths.map_all.is_some() {
        let all: Vec<&MapPoint> = out.every_feature();
        outputs.add(paths.map_all.as_deref(), map_text(&all));
    }
}

/// Writes `outputs` all-or-nothing and returns the paths written.
pub fn commit(outputs: Outputs) -> Result<Vec<String>, Failure> {
    let written: Vec<String> = outputs.paths().iter().map(|p| p.display().to_string()).collect();
    outputs.commit()?;
    Ok(written)
}

fn cmd_run(inputs: &RunInputs, paths: &RunOutputs) -> Result<(), Failure> {
    let config = read_config(&inputs.config, inputs.filter.as_deref())?;
    let tracks = read_tracks(&inputs.tracks)?;
    let truth = inputs.truth.as_deref().map(|p| read_truth(p, config.filter.fps)).transpose()?;
    let points = inputs.truth_points.as_deref().map(read_points).transpose()?;
    if inputs.init_from_truth && truth.is_none() {
        return Err(bad_input("--init-from-truth needs --truth"));
    }
    let options =
        RunOptions { truth: truth.as_ref(), truth_points: points.as_deref(), init_from_truth: inputs.init_from_truth };
    run_and_write_with(&inputs.tracks.display().to_string(), &tracks, &config, options, Outputs::default(), paths)
}

/// Runs the filter over `tracks` (named `source` in messages) without truth, then writes
/// `outputs` and the run's outputs together, all or nothing, and prints the summary.
pub fn run_and_write(
    source: &str,
    tracks: &Tracks,
    config: &Config,
    outputs: Outputs,
    paths: &RunOutputs,
) -> Result<(), Failure> {
    run_and_write_with(source, tracks, config, RunOptions::default(), outputs, paths)
}

fn run_and_write_with(
    source: &str,
    tracks: &Tracks,
    config: &Config,
    options: RunOptions,
    mut outputs: Outputs,
    paths: &RunOutputs,
) -> Result<(), Failure> {
    let out = run_pipeline(source, tracks, config, options)?;
    add_run_outputs(&mut outputs, &out, paths);
    let written = commit(outputs)?;
    summary::print(source, &out);
    if !written.is_empty() {
        outln!("wrote {}", written.join(", "));
    }
    match &out.failure {
        None => Ok(()),
        Some(e) => Err(Failure { status: 1, message: format!("{source}: {e}") }),
    }
}

/// The built-in room scene (`data/builtin/room.json`).
fn demo_scene() -> &'static str {
    monoslam::scene::builtin_scene("room").expect("the room is built in")
}

fn cmd_demo(dir: &Path) -> Result<(), Failure> {
    let scene = Scene::from_json(demo_scene()).expect("the built-in scene is valid");
    let sim = simulate(&scene);
    let config = Config::from_json(demo_scene()).expect("the built-in scene is a valid config");
    let truth = Truth::from_frames(&sim.truth);
    let options = RunOptions { truth: Some(&truth), truth_points: Some(&sim.points), init_from_truth: true };
    let out = run_pipeline("the demo scene", &sim.tracks, &config, options)?;
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    // The inputs and the outputs together: all or nothing.
    let mut outputs = Outputs::default();
    outputs.add(Some(&dir.join("scene.json")), demo_scene().to_string());
    outputs.add(Some(&dir.join("tracks.txt")), write_tracks(&sim.tracks));
    outputs.add(Some(&dir.join("truth.tum")), write_tum(&sim.stamped_truth()));
    outputs.add(Some(&dir.join("truth-points.txt")), write_points(&sim.points));
    let paths = RunOutputs {
        report: Some(dir.join("report.json")),
        trajectory: Some(dir.join("estimate.tum")),
        map: Some(dir.join("map.txt")),
        map_all: Some(dir.join("map-all.txt")),
    };
    add_run_outputs(&mut outputs, &out, &paths);
    outputs.commit()?;
    summary::print("the room scene (data/builtin/room.json), σ = 1 px, initialised from the truth", &out);
    outln!(
        "wrote {}/: scene.json tracks.txt truth.tum truth-points.txt estimate.tum map.txt map-all.txt report.json",
        dir.display()
    );
    outln!(
        "again by hand: monoslam run {0}/tracks.txt --config {0}/scene.json --truth {0}/truth.tum --truth-points {0}/truth-points.txt --init-from-truth",
        dir.display()
    );
    match &out.failure {
        None => Ok(()),
        Some(e) => Err(Failure { status: 1, message: e.to_string() }),
    }
}

fn cmd_simulate(
    scene_path: &Path,
    tracks: &Path,
    truth: Option<&Path>,
    truth_points: Option<&Path>,
) -> Result<(), Failure> {
    let scene =
        Scene::from_json(&read_text(scene_path)?).map_err(|e| bad_input(format!("{}: {e}", scene_path.display())))?;
    let sim = simulate(&scene);
    let mut outputs = Outputs::default();
    outputs.add(Some(tracks), write_tracks(&sim.tracks));
    outputs.add(truth, write_tum(&sim.stamped_truth()));
    outputs.add(truth_points, write_points(&sim.points));
    let written = commit(outputs)?;
    let stats = sim.tracks.stats();
    let per_frame = monoslam::tracks::Summary::of_with_zeros(
        sim.tracks.frames().map(|f| f.observations.len()).collect(),
        (sim.truth.len() - stats.frames_with_observations) as u64,
    );
    outln!(
        "{}: {} frames at {} fps, {} points, pixel noise σ = {} px",
        scene_path.display(),
        sim.truth.len(),
        sim.fps,
        sim.points.len(),
        scene.pixel_std
    );
    outln!(
        "{} observations of {} features; visible per frame: min {}, mean {:.1}, max {}",
        stats.observations,
        stats.features,
        per_frame.min,
        per_frame.mean,
        per_frame.max
    );
    let blind = sim.truth.len() - stats.frames_with_observations;
    if blind > 0 {
        outln!("note: {blind} frames see no point");
    }
    let asked = scene.corruption.swaps as usize;
    if sim.swap_search_exhausted {
        outln!(
            "note: {} of the {asked} track swaps asked for were made: the search for close pairs stopped at its limit of {:e} comparisons (many points close together in the image): a smaller track_swaps.max_distance or fewer points",
            sim.swaps.len(),
            monoslam::scene::simulate::MAX_SWAP_SEARCH
        );
    } else if sim.swaps.len() < asked {
        outln!(
            "note: {} of the {asked} track swaps asked for were made: the frames drawn had no pair of tracks closer than track_swaps.max_distance = {} px",
            sim.swaps.len(),
            scene.corruption.swap_max_distance
        );
    }
    outln!("wrote {}", written.join(", "));
    Ok(())
}

fn cmd_tracks_info(path: &Path) -> Result<(), Failure> {
    let tracks = read_tracks(path)?;
    let s = tracks.stats();
    outln!("{}", path.display());
    if tracks.is_empty() {
        outln!("  no observations");
        return Ok(());
    }
    let (mut u_min, mut u_max, mut v_min, mut v_max) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for o in tracks.observations() {
        u_min = u_min.min(o.u);
        u_max = u_max.max(o.u);
        v_min = v_min.min(o.v);
        v_max = v_max.max(o.v);
    }
    let span = u64::from(s.last_frame - s.first_frame) + 1;
    outln!("  observations  {} (u, v pairs)", s.observations);
    outln!(
        "  frames        {} with observations, frames {}..={} ({span} in range)",
        s.frames_with_observations,
        s.first_frame,
        s.last_frame
    );
    outln!("  features      {}", s.features);
    let t = s.track_length;
    outln!("  track length  min {}, median {}, mean {:.1}, max {} frames", t.min, t.median, t.mean, t.max);
    let p = s.observations_per_frame;
    outln!("  per frame     min {}, median {}, mean {:.1}, max {} observations", p.min, p.median, p.mean, p.max);
    outln!("  pixels        u in [{u_min:.1}, {u_max:.1}], v in [{v_min:.1}, {v_max:.1}]");
    Ok(())
}
