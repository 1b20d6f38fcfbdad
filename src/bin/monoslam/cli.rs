//! The command line's entry: the arguments dispatched to their subcommands, and the small ones
//! (`demo`, `simulate`, `tracks info`); the others have a file each (`run_cmd`, `track_cmd`,
//! `tune_cmd`, `scene_cmd`, `sweep`, `merge`), all reading through `io` and writing through
//! `output`.

use crate::args::{Cli, Command, SweepCommand, TracksCommand};
use crate::io::{Failure, bad_input, read_text, read_tracks};
use crate::output::{Outputs, commit};
use crate::run_cmd::{RunInputs, RunOutputs, add_run_outputs, cmd_run, run_pipeline};
use crate::summary;
use anyhow::Context;
use clap::Parser;
use monoslam::ekf::Config;
use monoslam::formats::points::write_points;
use monoslam::formats::tum::write_tum;
use monoslam::run::{RunOptions, Truth};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::write_tracks;
use std::path::Path;
use std::process::ExitCode;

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
        Command::Track {
            images,
            out,
            config,
            truth_out,
            run,
            init_from_truth,
            filter,
            report,
            trajectory,
            map,
            map_all,
        } => crate::track_cmd::cmd_track(&crate::track_cmd::TrackArgs {
            images: &images,
            out: &out,
            config: config.as_deref(),
            filter: filter.as_deref(),
            run,
            truth_out: truth_out.as_deref(),
            init_from_truth,
            run_outputs: RunOutputs { report, trajectory, map, map_all },
        }),
        Command::Render { scene, out, layout } => {
            crate::render_cmd::cmd_render(&crate::render_cmd::RenderArgs { scene: &scene, out: &out, layout })
        }
        Command::Tracks { command: TracksCommand::Info { tracks } } => cmd_tracks_info(&tracks),
        Command::Tracks { command: TracksCommand::Score { tracks, scene } } => {
            crate::render_cmd::cmd_tracks_score(&tracks, &scene)
        }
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
