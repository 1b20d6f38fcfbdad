//! The command line's arguments (clap): every subcommand and option, with its help text.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "monoslam",
    version,
    about = "Monocular EKF SLAM with inverse-depth features: simulate scenes, inspect tracks"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// The matrix kernels of the filter's update: `scalar` (no fused multiply-add: the same bits
    /// as the page's wasm build), `avx2+fma` or `avx512f` (default: the fastest this machine runs).
    #[arg(long, global = true, value_name = "KERNELS")]
    pub kernel: Option<String>,
}

#[derive(Subcommand)]
pub enum Command {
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
    /// given; or a TUM RGB-D or EuRoC ASL dataset folder, with its timestamps, calibration and
    /// truth): Shi-Tomasi corners followed by pyramidal Lucas-Kanade; writes a track file.
    Track {
        /// A folder (its .png, .jpg and .jpeg files, by name, are frames 0, 1, …), a dataset folder
        /// (TUM RGB-D: rgb.txt; EuRoC ASL: mav0/cam0/data.csv; frames numbered by their timestamps),
        /// or the frames' files in order.
        #[arg(required = true, value_name = "IMAGES")]
        images: Vec<PathBuf>,
        /// Output: the tracks, `frame feature dim value` per line (distorted pixels).
        #[arg(long, value_name = "TRACKS.txt")]
        out: PathBuf,
        /// The config: its "tracker" section (default parameters without one) and its camera
        /// (the images' size, the undistorted gate, and the filter with --run); or a YAML
        /// calibration (EuRoC sensor.yaml, Kalibr camchain, OpenCV/ROS). Default: a dataset
        /// folder's own (EuRoC's cam0/sensor.yaml).
        #[arg(long, value_name = "CONFIG.json")]
        config: Option<PathBuf>,
        /// Output: a dataset folder's truth, the camera's pose at each frame's timestamp (TUM;
        /// interpolated between poses within 20 ms, else the nearest within 20 ms), for evo.
        #[arg(long, value_name = "TRUTH.tum")]
        truth_out: Option<PathBuf>,
        /// Then run the filter on the tracks, as `monoslam run` (needs the camera: --config or a
        /// dataset's calibration); a dataset's truth scores it.
        #[arg(long)]
        run: bool,
        /// With --run on a dataset with a truth: start from the truth's first pose and velocities
        /// (without it the filter starts at the truth's first pose, its world frame, with the
        /// config's velocities).
        #[arg(long, requires = "run")]
        init_from_truth: bool,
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
    /// Render a scene's camera path as grey images of its "render" section's textured surfaces,
    /// written as a dataset folder with its truth (TUM RGB-D or EuRoC ASL) and camera.json, for
    /// `monoslam track DIR --config DIR/camera.json`.
    Render {
        /// The scene file (JSON) with a "render" section.
        scene: PathBuf,
        /// Output: the folder (must not exist, or be empty).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// The folder's layout.
        #[arg(long, value_enum, default_value = "tum")]
        layout: crate::render_cmd::RenderLayout,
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
pub enum SweepCommand {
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
pub enum TracksCommand {
    /// Frames, features, observations and track-length statistics of a track file.
    Info {
        /// The track file.
        tracks: PathBuf,
    },
    /// Score tracks of rendered frames (`monoslam render`, then `monoslam track`) against the
    /// scene's surfaces: each track's first pixel cast onto them, its later pixels against that
    /// point's projections (pixel error, mismatches over 3 px).
    Score {
        /// The track file.
        tracks: PathBuf,
        /// The scene file the frames were rendered from.
        #[arg(long, value_name = "SCENE.json")]
        scene: PathBuf,
    },
}
