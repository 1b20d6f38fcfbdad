//! Experiments: a grid (or list) of scene and filter parameters × seeds, each a run of the
//! simulator and the filter, summarised as tidy CSV — the thesis's studies made reproducible.
//!
//! ```json
//! {
//!   "name": "noise",
//!   "description": "position error over time for noise 0 and σ = 1",
//!   "scene": "room",
//!   "seeds": 20,
//!   "init_from_truth": true,
//!   "grid": {"noise.pixel_std": [0, 1]},
//!   "set": {"filter.pixel_std": 1}
//! }
//! ```
//!
//! - `scene`: `"room"` or `"corridor"` (built in), a scene object, or `{"file": "path"}` (read by the
//!   caller, relative to the experiment file). Or real data: `"tracks": {"file"}` with
//!   `"config": {"file"}` (and optional `"filter": {"file"}` overrides); seeds then do not apply.
//! - `grid`: parameter → values, every combination is run; or `list`: one object of parameters per
//!   point. A parameter is a dotted path into the scene file (`noise.pixel_std`, `camera.fx`,
//!   `outliers.fraction`, `filter.linear_accel_std` — the `filter` section is the config), or
//!   several paths joined by commas set to the same value (`camera.fx,camera.fy`).
//! - `set`: parameters applied to every run (before the grid's).
//! - `seeds`: a count `n` (seeds `0..n`) or a list. Seed `s` sets `noise.seed` to `s` and the
//!   seeds of `outliers`, `dropout` and `track_swaps` (when present) to `s + 1000`, `s + 2000`,
//!   `s + 3000`.
//! - `init_from_truth` (default true for scenes): start each run from its truth.
//! - Two grid (or list) parameters act on the run rather than on its file: `"scene"`, whose values
//!   are scenes as for `scene` (a name, an object or `{"file": …}`) — each point then starts from
//!   its own scene, and the top-level `scene` may be left out — and `"init_from_truth"` (`true` or
//!   `false`), which overrides the setting above for its points.
//!
//! Each run has an id (a hash of everything that determines it): re-running an experiment skips
//! the runs whose results exist, and a changed parameter gives a new id. Numbers in the CSVs are
//! rounded to 6 significant digits, so that the native build and the page's wasm write the same
//! files (their floating-point differ in the last bits); the `time_ms` column is the only one
//! that differs between runs.
//!
//! This file holds the experiment, its plan and its runs; `source.rs` reads the file, `shard.rs`
//! the shards and the fixed hashes, `csv.rs` the tidy CSV's columns, `plot.rs` the SVG figures.

mod csv;
#[cfg(all(feature = "cli", not(target_arch = "wasm32")))]
pub mod plot;
mod shard;
mod source;
#[cfg(test)]
mod tests;

use crate::ekf::Config;
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::json::{SpecError, parse_json};
use crate::metrics::chi2::chi2_quantile;
use crate::run::{self, FrameReport, RunOptions, Truth};
use crate::scene::{Scene, simulate};
use crate::tracks::parse_tracks;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

pub use crate::scene::builtin_scene;
pub use csv::{SUMMARY_COLUMNS, split_csv_line, value_text};
use csv::{csv_field, value_field};
pub use shard::{MAX_SHARDS, Shard, fnv1a, plan_hash};
pub use source::file_references;
use source::{file_path, set_path};

/// Where the runs' data come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A scene file (JSON object), simulated per run.
    Scene(Value),
    /// Real tracks with a config (and optional filter overrides), as texts.
    Tracks {
        /// The track file's text.
        tracks: String,
        /// The config (or scene) file's JSON object.
        config: Value,
    },
}

/// A parsed experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// Short name (files are named after it).
    pub name: String,
    /// What it shows.
    pub description: String,
    /// The data.
    pub source: Source,
    /// The swept parameters, in column order.
    pub parameters: Vec<String>,
    /// Each point of the sweep: one value per parameter.
    pub points: Vec<Vec<Value>>,
    /// Parameters set for every run.
    pub set: Vec<(String, Value)>,
    /// Seeds (a single `None` for real tracks).
    pub seeds: Vec<Option<u64>>,
    /// Start each run from its truth (unless an `init_from_truth` parameter says otherwise).
    pub init_from_truth: bool,
    /// For each point, the index in `scenes` of the scene its `"scene"` parameter names
    /// (`None`: the source's).
    pub point_scenes: Vec<Option<usize>>,
    /// The scenes the `"scene"` parameter names, each once.
    pub scenes: Vec<Value>,
}

/// At most this many runs (points × seeds) in an experiment; the grid's product is checked
/// before the points are made.
pub const MAX_RUNS: usize = 100_000;
/// Seeds are at most 2⁵³ (the page holds them as JS numbers, exact up to there).
pub const MAX_SEED: u64 = 1 << 53;
/// At most this many bytes of parameter values in a grid's points (each value counted as its
/// JSON text plus 16 bytes): each point holds its own copy of its values, so a large value in a
/// grid is copied once per combination of the other parameters. Checked with the product,
/// before the points are made.
pub const MAX_POINT_BYTES: usize = 32 << 20;

/// The grid parameter that gives each point its own scene.
pub const SCENE_PARAMETER: &str = "scene";
/// The grid parameter that starts each point's runs from the truth or not.
pub const INIT_PARAMETER: &str = "init_from_truth";

/// One run of an experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Position in the plan.
    pub index: usize,
    /// Index of its point in [`Experiment::points`].
    pub point: usize,
    /// Its seed (`None` for real tracks).
    pub seed: Option<u64>,
    /// A hash of everything that determines the run (16 hex digits).
    pub id: String,
    /// Whether it starts from its truth.
    pub init_from_truth: bool,
}

/// Everything a run produces that the sweep writes.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The run.
    pub spec: RunSpec,
    /// Its line of the tidy CSV (without the time column).
    pub summary: Vec<String>,
    /// Its per-frame CSV.
    pub frames_csv: String,
    /// Wall time of the filter, ms (as measured by the caller's clock).
    pub time_ms: f64,
    /// The estimated trajectory.
    pub trajectory: Vec<StampedPose>,
    /// The true trajectory (empty for real tracks).
    pub truth: Vec<StampedPose>,
    /// The final and deleted map points, in XYZ.
    pub map: Vec<IdPoint>,
    /// The true points (empty for real tracks).
    pub truth_points: Vec<IdPoint>,
    /// Whether the filter failed before the end.
    pub diverged: bool,
}

impl Experiment {
    /// The runs, in order: each point with each seed. Their files are made when asked for
    /// ([`Self::document`]), so that a plan of many runs holds no copy of the scene per run.
    pub fn plan(&self) -> Result<Vec<RunSpec>, SpecError> {
        let tracks_hash = match &self.source {
            Source::Tracks { tracks, .. } => fnv1a(tracks.as_bytes()),
            _ => 0,
        };
        let mut runs = Vec::with_capacity(self.points.len() * self.seeds.len());
        for point in 0..self.points.len() {
            let (document, init_from_truth) = self.point_document(point)?;
            let document_hash = fnv1a(document.to_string().as_bytes());
            drop(document);
            for &seed in &self.seeds {
                let identity = format!("{document_hash:016x} {seed:?} {init_from_truth} {tracks_hash:016x}");
                let id = format!("{:016x}", fnv1a(identity.as_bytes()));
                runs.push(RunSpec { index: runs.len(), point, seed, id, init_from_truth });
            }
        }
        Ok(runs)
    }

    /// The scene (or config) file of `point` after the parameters (before the seed), and whether
    /// its runs start from the truth.
    fn point_document(&self, point: usize) -> Result<(Value, bool), SpecError> {
        let values = &self.points[point];
        let mut document = match (self.point_scenes[point], &self.source) {
            (Some(k), _) => self.scenes[k].clone(),
            (None, Source::Scene(s)) => s.clone(),
            (None, Source::Tracks { config, .. }) => config.clone(),
        };
        let mut init_from_truth = self.init_from_truth;
        let on_file = self.parameters.iter().zip(values).filter(|(k, v)| {
            if *k == INIT_PARAMETER {
                init_from_truth = v.as_bool().unwrap_or(init_from_truth);
            }
            *k != SCENE_PARAMETER && *k != INIT_PARAMETER
        });
        let on_file: Vec<(&String, &Value)> = on_file.collect();
        for (k, v) in self.set.iter().map(|(k, v)| (k, v)).chain(on_file) {
            for path in k.split(',') {
                set_path(&mut document, path.trim(), v.clone()).map_err(|e| SpecError::new(k.clone(), e))?;
            }
        }
        Ok((document, init_from_truth))
    }

    /// The scene (or config) file of a run after the parameters and its seed, as JSON.
    pub fn document(&self, run: &RunSpec) -> Result<Value, SpecError> {
        self.seeded_document(run.point, run.seed)
    }

    /// The file of `point` with `seed`.
    fn seeded_document(&self, point: usize, seed: Option<u64>) -> Result<Value, SpecError> {
        let (mut document, _) = self.point_document(point)?;
        if let Some(s) = seed {
            set_path(&mut document, "noise.seed", s.into()).map_err(|e| SpecError::new("seeds", e))?;
            for (key, offset) in [("outliers", 1000), ("dropout", 2000), ("track_swaps", 3000)] {
                if document.get(key).is_some_and(Value::is_object) {
                    set_path(&mut document, &format!("{key}.seed"), (s + offset).into())
                        .map_err(|e| SpecError::new("seeds", e))?;
                }
            }
        }
        Ok(document)
    }

    /// Checks that the files of `point` with `seed` are valid (scene and config), naming the run.
    fn check(&self, point: usize, seed: Option<u64>) -> Result<(), SpecError> {
        let text = self.seeded_document(point, seed)?.to_string();
        let label = self.point_label(point, seed);
        let wrap = |e: SpecError| SpecError::new(e.key.clone(), format!("{} (in run {label})", e.message));
        if matches!(self.source, Source::Scene(_)) {
            Scene::from_json(&text).map_err(wrap)?;
        }
        Config::from_json(&text).map_err(wrap)?;
        Ok(())
    }

    /// `param=value, …, seed=s` of a run, for messages.
    pub fn label(&self, run: &RunSpec) -> String {
        self.point_label(run.point, run.seed)
    }

    /// The label of `point` with `seed`.
    fn point_label(&self, point: usize, seed: Option<u64>) -> String {
        let mut parts: Vec<String> =
            self.parameters.iter().zip(&self.points[point]).map(|(k, v)| format!("{k}={}", value_text(v))).collect();
        if let Some(s) = seed {
            parts.push(format!("seed={s}"));
        }
        if parts.is_empty() { "the only run".to_string() } else { parts.join(", ") }
    }

    /// The tidy CSV's header: the parameters, the seed, the metrics, the time.
    pub fn summary_header(&self) -> String {
        let mut cols: Vec<String> = self.parameters.clone();
        cols.extend(SUMMARY_COLUMNS.iter().map(|s| s.to_string()));
        cols.push("time_ms".to_string());
        cols.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(",")
    }

    /// Runs one run of the plan. `clock` returns milliseconds.
    pub fn run(&self, spec: &RunSpec, clock: &mut dyn FnMut() -> f64) -> Result<RunResult, RunFailure> {
        let failure = |cause: RunFailureCause| RunFailure { run: self.label(spec), cause };
        let text = self.document(spec).map_err(|e| failure(RunFailureCause::Spec(e)))?.to_string();
        let config = Config::from_json(&text).map_err(|e| failure(RunFailureCause::Spec(e)))?;
        let (tracks, truth, truth_points) = match &self.source {
            Source::Scene(_) => {
                let scene = Scene::from_json(&text).map_err(|e| failure(RunFailureCause::Spec(e)))?;
                let sim = simulate(&scene);
                let truth = Truth::from_frames(&sim.truth);
                let stamped = sim.stamped_truth();
                (sim.tracks, Some((truth, stamped)), sim.points)
            }
            Source::Tracks { tracks, .. } => {
                let t = parse_tracks(tracks).map_err(|e| failure(RunFailureCause::Tracks(e.located("tracks"))))?;
                (t, None, Vec::new())
            }
        };
        let options = RunOptions {
            truth: truth.as_ref().map(|(t, _)| t),
            truth_points: (!truth_points.is_empty()).then_some(truth_points.as_slice()),
            init_from_truth: spec.init_from_truth && truth.is_some(),
        };
        let t0 = clock();
        let out =
            run::run(&tracks, &config, options, clock, &mut |_, _| {}).map_err(|e| failure(RunFailureCause::Run(e)))?;
        let time_ms = clock() - t0;
        let m = &out.report.metrics;
        let mut summary: Vec<String> = self.points[spec.point].iter().map(value_field).collect();
        summary.push(spec.seed.map(|s| s.to_string()).unwrap_or_default());
        for v in [
            m.ate_rmse,
            m.ate_rmse_sim3,
            m.sim3_scale,
            m.map_rmse_sim3,
            m.reprojection_rms,
            m.reprojection_rms_settled,
            m.mean_nees,
            m.mean_nis,
            m.mean_nees_orientation,
            m.mean_nees_pose,
            m.scale,
            m.scale_std,
            m.scale_in_2sigma,
        ] {
            summary.push(num(v));
        }
        summary.push(m.trajectory_length.map_or(String::new(), |l| num(Some(l))));
        summary.push(out.report.per_frame.len().to_string());
        summary.push((out.failure.is_some()).to_string());
        summary.push(out.report.health.trusted.to_string());
        let map = out
            .every_feature()
            .into_iter()
            .filter_map(|p| p.position.map(|x| IdPoint { id: p.id, position: x.into() }))
            .collect();
        Ok(RunResult {
            spec: spec.clone(),
            summary,
            frames_csv: frames_csv(&out.report.per_frame),
            time_ms,
            trajectory: out.trajectory,
            truth: truth.map(|(_, s)| s).unwrap_or_default(),
            map,
            truth_points,
            diverged: out.failure.is_some(),
        })
    }
}

/// The Sim(3) ATE as a percentage of the true path's length, the sweep's headline metric;
/// `None` without either or for a path of no length.
pub fn ate_percent(ate_rmse_sim3: Option<f64>, trajectory_length: Option<f64>) -> Option<f64> {
    let (ate, length) = (ate_rmse_sim3?, trajectory_length?);
    (length > 0.0).then(|| 100.0 * ate / length)
}

/// A run of an experiment that could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("run {run}: {cause}")]
pub struct RunFailure {
    /// The run's label (`param=value, …, seed=s`).
    pub run: String,
    /// What went wrong.
    pub cause: RunFailureCause,
}

/// Why a run could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunFailureCause {
    /// Its scene or config, with the experiment's values set, is not valid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// Its track file is not valid (`tracks:LINE: …`).
    #[error("{0}")]
    Tracks(String),
    /// The run could not start.
    #[error(transparent)]
    Run(#[from] run::RunError),
}

pub use crate::run::frames_csv::{frame_value, frames_csv, parse_frames_csv};
pub use crate::run::stats::{Band, mean_and_quantiles};
pub use crate::run::writers::num;

/// The [`Band`] of `value(frame)` over runs (frames where every run has a value).
pub fn band(runs: &[&[FrameReport]], value: &dyn Fn(&FrameReport) -> Option<f64>) -> Band {
    crate::run::stats::band(runs, |f| f.frame, value)
}

/// The 95 % band of the position NEES (3 dof) averaged over `runs` runs of a consistent filter:
/// `[χ²₀.₀₂₅(3S), χ²₀.₉₇₅(3S)] / S` for `S = runs` (the sweep's NEES plot and [`anees_in_band`]).
pub fn anees_band(runs: usize) -> (f64, f64) {
    anees_band_of(runs, 3)
}

/// [`anees_band`] of a NEES with `dof` degrees of freedom: `[χ²₀.₀₂₅(dof·S), χ²₀.₉₇₅(dof·S)] / S`.
pub fn anees_band_of(runs: usize, dof: usize) -> (f64, f64) {
    let (s, k) = (runs as f64, dof as f64);
    (chi2_quantile(0.025, k * s) / s, chi2_quantile(0.975, k * s) / s)
}

/// [`anees_in_band`]: the band of the average NEES over `runs` runs and how many of the
/// `frames` (those where every run has a NEES) have their average inside it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AneesInBand {
    /// Runs averaged (`S`).
    pub runs: usize,
    /// The NEES's degrees of freedom (3 for the position's).
    pub dof: usize,
    /// The band's lower end, [`anees_band`]`(S).0`.
    pub low: f64,
    /// Its upper end.
    pub high: f64,
    /// Frames where every run has a NEES.
    pub frames: usize,
    /// Of them, frames whose average lies inside the band (its ends included).
    pub inside: usize,
    /// `inside / frames`.
    pub share: f64,
}

/// The share of frames where the position NEES averaged over the runs (the ANEES) lies inside
/// the 95 % band of such an average for a consistent filter, [`anees_band`]; `None` without
/// NEES (no truth) or without runs. The sweep's "ANEES in band" and the page's per-frame plot.
pub fn anees_in_band<R: AsRef<[FrameReport]>>(runs: &[R]) -> Option<AneesInBand> {
    anees_in_band_of(runs, &|f| f.nees, 3)
}

/// [`anees_in_band`] of any NEES of the report lines, `value`, with `dof` degrees of freedom (the
/// orientation's 3, the pose's 6: [`crate::run::frames_csv::nees_dof`]).
pub fn anees_in_band_of<R: AsRef<[FrameReport]>>(
    runs: &[R],
    value: &dyn Fn(&FrameReport) -> Option<f64>,
    dof: usize,
) -> Option<AneesInBand> {
    let refs: Vec<&[FrameReport]> = runs.iter().map(AsRef::as_ref).collect();
    let b = band(&refs, value);
    if b.frames.is_empty() {
        return None;
    }
    let (low, high) = anees_band_of(runs.len(), dof);
    let inside = b.mean.iter().filter(|m| (low..=high).contains(*m)).count();
    Some(AneesInBand {
        runs: runs.len(),
        dof,
        low,
        high,
        frames: b.mean.len(),
        inside,
        share: inside as f64 / b.mean.len() as f64,
    })
}
