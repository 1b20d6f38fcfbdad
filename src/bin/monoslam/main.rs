//! `monoslam`: the command-line front end of the library.
//!
//! Exit status: 0 on success, 2 for bad input (a file that cannot be read or parsed, a bad
//! argument; the message names the file and the line or key), 1 when an output cannot be written.

mod output;

use anyhow::Context;
use clap::{Parser, Subcommand};
use monoslam::formats::{points::write_points, tum::write_tum};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::{Tracks, parse_tracks, write_tracks};
use output::Outputs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "monoslam",
    version,
    about = "Monocular EKF SLAM with inverse-depth features: simulate scenes, inspect tracks"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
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
    /// Inspect track files.
    Tracks {
        #[command(subcommand)]
        command: TracksCommand,
    },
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
struct Failure {
    status: u8,
    message: String,
}

/// Bad input: exit status 2.
fn bad_input(message: impl Into<String>) -> Failure {
    Failure {
        status: 2,
        message: message.into(),
    }
}

impl From<anyhow::Error> for Failure {
    /// Failures to write outputs: exit status 1.
    fn from(e: anyhow::Error) -> Self {
        Failure {
            status: 1,
            message: format!("{e:#}"),
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate {
            scene,
            tracks,
            truth,
            truth_points,
        } => cmd_simulate(&scene, &tracks, truth.as_deref(), truth_points.as_deref()),
        Command::Tracks {
            command: TracksCommand::Info { tracks },
        } => cmd_tracks_info(&tracks),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("monoslam: {}", f.message);
            ExitCode::from(f.status)
        }
    }
}

fn read_text(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path)
        .map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))
}

fn read_tracks(path: &Path) -> Result<Tracks, Failure> {
    let text = read_text(path)?;
    parse_tracks(&text).map_err(|e| bad_input(e.located(&path.display().to_string())))
}

fn cmd_simulate(
    scene_path: &Path,
    tracks: &Path,
    truth: Option<&Path>,
    truth_points: Option<&Path>,
) -> Result<(), Failure> {
    let scene = Scene::from_json(&read_text(scene_path)?)
        .map_err(|e| bad_input(format!("{}: {e}", scene_path.display())))?;
    let sim = simulate(&scene);
    let mut outputs = Outputs::default();
    outputs.add(Some(tracks), write_tracks(&sim.tracks));
    outputs.add(truth, write_tum(&sim.stamped_truth()));
    outputs.add(truth_points, write_points(&sim.points));
    let written: Vec<String> = outputs
        .paths()
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    outputs
        .commit()
        .context("writing the outputs (none was changed)")?;
    let stats = sim.tracks.stats();
    let per_frame = monoslam::tracks::Summary::of_with_zeros(
        sim.tracks.frames().map(|f| f.observations.len()).collect(),
        (sim.truth.len() - stats.frames_with_observations) as u64,
    );
    println!(
        "{}: {} frames at {} fps, {} points, pixel noise σ = {} px",
        scene_path.display(),
        sim.truth.len(),
        sim.fps,
        sim.points.len(),
        scene.pixel_std
    );
    println!(
        "{} observations of {} features; visible per frame: min {}, mean {:.1}, max {}",
        stats.observations, stats.features, per_frame.min, per_frame.mean, per_frame.max
    );
    let blind = sim.truth.len() - stats.frames_with_observations;
    if blind > 0 {
        println!("note: {blind} frames see no point");
    }
    println!("wrote {}", written.join(", "));
    Ok(())
}

fn cmd_tracks_info(path: &Path) -> Result<(), Failure> {
    let tracks = read_tracks(path)?;
    let s = tracks.stats();
    println!("{}", path.display());
    if tracks.is_empty() {
        println!("  no observations");
        return Ok(());
    }
    let (mut u_min, mut u_max, mut v_min, mut v_max) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for o in tracks.observations() {
        u_min = u_min.min(o.u);
        u_max = u_max.max(o.u);
        v_min = v_min.min(o.v);
        v_max = v_max.max(o.v);
    }
    let span = u64::from(s.last_frame - s.first_frame) + 1;
    println!("  observations  {} (u, v pairs)", s.observations);
    println!(
        "  frames        {} with observations, frames {}..={} ({span} in range)",
        s.frames_with_observations, s.first_frame, s.last_frame
    );
    println!("  features      {}", s.features);
    let t = s.track_length;
    println!(
        "  track length  min {}, median {}, mean {:.1}, max {} frames",
        t.min, t.median, t.mean, t.max
    );
    let p = s.observations_per_frame;
    println!(
        "  per frame     min {}, median {}, mean {:.1}, max {} observations",
        p.min, p.median, p.mean, p.max
    );
    println!("  pixels        u in [{u_min:.1}, {u_max:.1}], v in [{v_min:.1}, {v_max:.1}]");
    Ok(())
}
