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

#[cfg(not(target_arch = "wasm32"))]
pub mod plot;

use crate::ekf::Config;
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::json::{SpecError, parse_json};
use crate::metrics::chi2::chi2_quantile;
use crate::run::{self, RunOptions, Truth};
use crate::scene::{Scene, simulate};
use crate::tracks::parse_tracks;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

pub use crate::scene::builtin_scene;

/// An experiment file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentSpec {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    scene: Option<Value>,
    #[serde(default)]
    tracks: Option<Value>,
    #[serde(default)]
    config: Option<Value>,
    #[serde(default)]
    filter: Option<Value>,
    #[serde(default)]
    seeds: Option<Value>,
    #[serde(default)]
    init_from_truth: Option<bool>,
    #[serde(default)]
    grid: Option<Map<String, Value>>,
    #[serde(default)]
    list: Option<Vec<Map<String, Value>>>,
    #[serde(default)]
    set: Option<Map<String, Value>>,
}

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
    /// Parses an experiment; `load(path)` returns the text of a `{"file": path}` reference.
    pub fn from_json(
        text: &str,
        load: &mut dyn FnMut(&str) -> Result<String, String>,
    ) -> Result<Experiment, SpecError> {
        Self::from_json_with_progress(text, load, &mut |_, _| {})
    }

    /// [`Self::from_json`], calling `progress(done, total)` as its points are checked (each
    /// point's scene and config are validated before anything runs: for 10⁵ points, seconds).
    pub fn from_json_with_progress(
        text: &str,
        load: &mut dyn FnMut(&str) -> Result<String, String>,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<Experiment, SpecError> {
        let spec = parse_spec(text)?;
        let mut file_text = |key: &str, v: &Value| -> Result<String, SpecError> {
            match v.get("file").and_then(Value::as_str) {
                Some(path) if v.as_object().is_some_and(|o| o.len() == 1) => {
                    load(path).map_err(|e| SpecError::new(format!("{key}.file"), e))
                }
                _ => Err(SpecError::new(key, "expected {\"file\": \"path\"}")),
            }
        };
        let json_of = |key: &str, text: &str| -> Result<Value, SpecError> {
            serde_json::from_str(text).map_err(|e| SpecError::new(key, format!("the file is not JSON: {e}")))
        };
        type FileText<'a> = dyn FnMut(&str, &Value) -> Result<String, SpecError> + 'a;
        let scene_of = |file_text: &mut FileText, key: &str, v: &Value| -> Result<Value, SpecError> {
            match v {
                Value::String(name) => {
                    let text = builtin_scene(name).ok_or_else(|| {
                        SpecError::new(
                            key,
                            format!(
                                "no built-in scene `{name}` (there are {})",
                                crate::scene::builtin::builtin_names_text()
                            ),
                        )
                    })?;
                    Ok(serde_json::from_str(text).expect("built-in scenes are JSON"))
                }
                Value::Object(o) if o.contains_key("file") && o.len() == 1 => {
                    json_of(&format!("{key}.file"), &file_text(key, v)?)
                }
                Value::Object(_) => Ok(v.clone()),
                _ => Err(SpecError::new(key, "expected a name, a scene object or {\"file\": …}")),
            }
        };
        let grid_scenes = spec.grid.as_ref().and_then(|g| g.get(SCENE_PARAMETER)).and_then(Value::as_array).cloned();
        let source = match (&spec.scene, &spec.tracks) {
            (Some(_), Some(_)) => return Err(SpecError::new("scene", "give either `scene` or `tracks`, not both")),
            (None, None) => match grid_scenes.as_ref().and_then(|s| s.first()) {
                Some(first) => Source::Scene(scene_of(&mut file_text, "grid.scene[0]", first)?),
                None => return Err(SpecError::new("scene", "missing `scene` (or `tracks` with `config`)")),
            },
            (Some(v), None) => Source::Scene(scene_of(&mut file_text, "scene", v)?),
            (None, Some(t)) => {
                let tracks = file_text("tracks", t)?;
                let config_ref =
                    spec.config.as_ref().ok_or_else(|| SpecError::new("config", "`tracks` needs `config`"))?;
                let mut config = json_of("config.file", &file_text("config", config_ref)?)?;
                if let Some(f) = &spec.filter {
                    let overrides = json_of("filter.file", &file_text("filter", f)?)?;
                    let section =
                        config.as_object_mut().ok_or_else(|| SpecError::new("config.file", "is not an object"))?;
                    let filter = section.entry("filter").or_insert_with(|| Value::Object(Map::new()));
                    let (Some(filter), Some(over)) = (filter.as_object_mut(), overrides.as_object()) else {
                        return Err(SpecError::new("filter.file", "is not an object"));
                    };
                    for (k, v) in over {
                        filter.insert(k.clone(), v.clone());
                    }
                }
                Source::Tracks { tracks, config }
            }
        };
        if spec.tracks.is_none() && (spec.config.is_some() || spec.filter.is_some()) {
            return Err(SpecError::new("config", "`config` and `filter` files go with `tracks`; a scene has its own"));
        }
        let (parameters, points) = match (&spec.grid, &spec.list) {
            (Some(_), Some(_)) => return Err(SpecError::new("grid", "give either `grid` or `list`, not both")),
            (Some(grid), None) => {
                let parameters: Vec<String> = grid.keys().cloned().collect();
                let product = grid.values().fold(1usize, |n, v| n.saturating_mul(v.as_array().map_or(1, Vec::len)));
                if product > MAX_RUNS {
                    return Err(SpecError::new(
                        "grid",
                        format!("its {product} points are more than the limit of {MAX_RUNS} runs"),
                    ));
                }
                // Each value of a parameter with n values is copied into product / n points.
                let bytes =
                    grid.values().filter_map(Value::as_array).filter(|a| !a.is_empty()).fold(0usize, |sum, a| {
                        let one: usize = a.iter().map(|v| v.to_string().len() + 16).sum();
                        sum.saturating_add((product / a.len()).saturating_mul(one))
                    });
                if bytes > MAX_POINT_BYTES {
                    return Err(SpecError::new(
                        "grid",
                        format!(
                            "its {product} points would hold {bytes} bytes of parameter values, more than the limit of \
                             {MAX_POINT_BYTES} (each point holds a copy of its values): put large values in `set` or in \
                             the scene"
                        ),
                    ));
                }
                let mut points: Vec<Vec<Value>> = vec![Vec::new()];
                for (k, values) in grid {
                    let values = values
                        .as_array()
                        .filter(|a| !a.is_empty())
                        .ok_or_else(|| SpecError::new(format!("grid.{k}"), "expected a non-empty list of values"))?;
                    points = points
                        .into_iter()
                        .flat_map(|p| values.iter().map(move |v| p.iter().cloned().chain([v.clone()]).collect()))
                        .collect();
                }
                (parameters, points)
            }
            (None, Some(list)) => {
                let mut parameters: Vec<String> = Vec::new();
                let mut seen = std::collections::HashSet::new();
                for p in list {
                    for k in p.keys() {
                        if seen.insert(k.as_str()) {
                            parameters.push(k.clone());
                        }
                    }
                }
                let points = list
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        parameters
                            .iter()
                            .map(|k| {
                                p.get(k).cloned().ok_or_else(|| {
                                    SpecError::new(
                                        format!("list[{i}]"),
                                        format!("every point sets the same parameters; `{k}` is missing"),
                                    )
                                })
                            })
                            .collect::<Result<Vec<Value>, SpecError>>()
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                (parameters, points)
            }
            (None, None) => (Vec::new(), vec![Vec::new()]),
        };
        let is_scene = matches!(source, Source::Scene(_));
        let mut point_scenes: Vec<Option<usize>> = vec![None; points.len()];
        let mut scenes: Vec<Value> = Vec::new();
        if let Some(k) = parameters.iter().position(|p| p == SCENE_PARAMETER) {
            if !is_scene {
                return Err(SpecError::new("grid.scene", "a `scene` parameter needs scenes, not `tracks`"));
            }
            // The parameter's values (as JSON text) and their index in `scenes`.
            let mut named: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
            for (i, point) in points.iter().enumerate() {
                let v = &point[k];
                let index = match named.get(&v.to_string()) {
                    Some(&j) => j,
                    None => {
                        scenes.push(scene_of(&mut file_text, &format!("scene (point {i})"), v)?);
                        named.insert(v.to_string(), scenes.len() - 1);
                        scenes.len() - 1
                    }
                };
                point_scenes[i] = Some(index);
            }
        }
        if let Some(k) = parameters.iter().position(|p| p == INIT_PARAMETER)
            && let Some(i) = points.iter().position(|p| !p[k].is_boolean())
        {
            return Err(SpecError::new(format!("{INIT_PARAMETER} (point {i})"), "expected true or false"));
        }
        let seeds: Vec<Option<u64>> = if !is_scene {
            vec![None]
        } else {
            match &spec.seeds {
                None => vec![Some(0)],
                Some(Value::Number(n)) => {
                    let n = n
                        .as_u64()
                        .filter(|n| (1..=10_000).contains(n))
                        .ok_or_else(|| SpecError::new("seeds", "expected a count from 1 to 10000"))?;
                    (0..n).map(Some).collect()
                }
                Some(Value::Array(a)) if a.is_empty() => {
                    return Err(SpecError::new("seeds", "expected at least one seed, found an empty list"));
                }
                Some(Value::Array(a)) if a.len() > MAX_RUNS => {
                    return Err(SpecError::new("seeds", format!("more than the limit of {MAX_RUNS} runs")));
                }
                Some(Value::Array(a)) => a
                    .iter()
                    .map(|v| {
                        v.as_u64().filter(|&s| s <= MAX_SEED).map(Some).ok_or_else(|| {
                            SpecError::new("seeds", format!("expected non-negative integers up to 2^53 = {MAX_SEED}"))
                        })
                    })
                    .collect::<Result<_, _>>()?,
                Some(_) => return Err(SpecError::new("seeds", "expected a count or a list of seeds")),
            }
        };
        // An experiment without runs is a mistake, not a sweep that succeeds at nothing.
        if points.is_empty() {
            return Err(SpecError::new("list", "expected at least one point, found an empty list"));
        }
        if points.len().saturating_mul(seeds.len()) > MAX_RUNS {
            return Err(SpecError::new(
                "grid",
                format!("{} runs is more than the limit of {MAX_RUNS}", points.len() * seeds.len()),
            ));
        }
        let set = spec.set.map(|m| m.into_iter().collect()).unwrap_or_default();
        let experiment = Experiment {
            name: spec.name.unwrap_or_else(|| "experiment".to_string()),
            description: spec.description.unwrap_or_default(),
            source,
            parameters,
            points,
            set,
            seeds,
            init_from_truth: spec.init_from_truth.unwrap_or(is_scene),
            point_scenes,
            scenes,
        };
        // Every run must be valid: check each point now, before anything runs (a seed changes
        // only seeds, which are valid whatever they are), one at a time, so that a bad point is
        // named before the files of the others are made.
        let total = experiment.points.len();
        for point in 0..total {
            experiment.check(point, experiment.seeds[0])?;
            progress(point + 1, total);
        }
        // Two runs that are the same run (a seed or a point given twice) would write one file.
        let runs = experiment.plan()?;
        let mut first_of: std::collections::HashMap<&str, &RunSpec> = std::collections::HashMap::new();
        for run in &runs {
            if let Some(first) = first_of.insert(&run.id, run) {
                let key = if first.point == run.point { "seeds" } else { "grid" };
                return Err(SpecError::new(
                    key,
                    format!(
                        "runs {} and {} are the same run ({}): give each seed and each point once",
                        first.index,
                        run.index,
                        experiment.label(run)
                    ),
                ));
            }
        }
        Ok(experiment)
    }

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

/// One of `count` disjoint slices of an experiment's runs (`monoslam sweep --shard INDEX/COUNT`):
/// a run belongs to shard `fnv1a(id) mod count` (FNV-1a 64 of its id's 16 hex digits), so the
/// assignment depends on the run alone — not on the plan's order or the machine — and the
/// shards `0/N` … `N−1/N` together hold every run exactly once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based: `0..count` (as Slurm's `--array=0-N−1` sets `$SLURM_ARRAY_TASK_ID`).
    pub index: u64,
    /// How many shards there are (≥ 1).
    pub count: u64,
}

/// The most shards an experiment is cut into (an experiment has at most [`MAX_RUNS`] runs).
pub const MAX_SHARDS: u64 = MAX_RUNS as u64;

impl Shard {
    /// Parses `I/N` (0 ≤ I < N ≤ [`MAX_SHARDS`]), or says what is wrong.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let form = "expected INDEX/COUNT with 0 ≤ INDEX < COUNT, e.g. 0/4 … 3/4 (0-based, as `$SLURM_ARRAY_TASK_ID` of `--array=0-3`)";
        let (i, n) = text.split_once('/').ok_or_else(|| form.to_string())?;
        let number = |s: &str| s.parse::<u64>().ok().filter(|_| !s.starts_with('+'));
        let (Some(index), Some(count)) = (number(i), number(n)) else {
            return Err(form.to_string());
        };
        if count == 0 {
            return Err("the count of shards must be at least 1".to_string());
        }
        if count > MAX_SHARDS {
            return Err(format!("at most {MAX_SHARDS} shards (an experiment has at most {MAX_RUNS} runs)"));
        }
        if index >= count {
            return Err(format!(
                "shard indices are 0-based: 0 to {} for {count} shards (`--array=0-{}` in Slurm)",
                count - 1,
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard, of `count`, that a run id belongs to.
    pub fn of(id: &str, count: u64) -> u64 {
        fnv1a(id.as_bytes()) % count.max(1)
    }

    /// Whether `run` is in this shard.
    pub fn holds(&self, run: &RunSpec) -> bool {
        Self::of(&run.id, self.count) == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A hash of a plan (its run ids in order, 16 hex digits): two sweeps with the same plan hash run
/// the same runs, whatever files their experiments read.
pub fn plan_hash(plan: &[RunSpec]) -> String {
    let ids: Vec<&str> = plan.iter().map(|r| r.id.as_str()).collect();
    format!("{:016x}", fnv1a(ids.join(",").as_bytes()))
}

/// The columns of the tidy CSV after the parameters (then `time_ms`).
pub const SUMMARY_COLUMNS: [&str; 18] = [
    "seed",
    "ate_rmse",
    "ate_rmse_sim3",
    "sim3_scale",
    "map_rmse_sim3",
    "reprojection_rms",
    "reprojection_rms_settled",
    "mean_nees",
    "mean_nis",
    "mean_nees_orientation",
    "mean_nees_pose",
    "scale",
    "scale_std",
    "scale_in_2sigma",
    "trajectory_length",
    "frames",
    "diverged",
    "trusted",
];

fn value_field(v: &Value) -> String {
    if let Some(path) = file_path(v) {
        return csv_field(path);
    }
    match v {
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), |x| num(Some(x))),
        Value::String(s) => csv_field(s),
        other => csv_field(&other.to_string()),
    }
}

/// A parameter's value for a person: the path of a `{"file": path}`, else the JSON.
pub fn value_text(v: &Value) -> String {
    file_path(v).map_or_else(|| v.to_string(), str::to_string)
}

/// The paths of every `{"file": path}` reference in an experiment's text, each once, in the
/// order written: the files [`Experiment::from_json`] may ask its `load` for (the page fetches or
/// asks for them first, since it cannot read paths).
pub fn file_references(text: &str) -> Result<Vec<String>, SpecError> {
    fn walk(v: &Value, out: &mut Vec<String>) {
        if let Some(p) = file_path(v) {
            if !out.iter().any(|o| o == p) {
                out.push(p.to_string());
            }
            return;
        }
        match v {
            Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            Value::Object(o) => o.values().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let v: Value = parse_json(text)?;
    let mut out = Vec::new();
    walk(&v, &mut out);
    Ok(out)
}

/// The path of a `{"file": path}` value.
fn file_path(v: &Value) -> Option<&str> {
    v.as_object().filter(|o| o.len() == 1).and_then(|o| o.get("file")).and_then(Value::as_str)
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// Sets `path` (dotted) in a JSON object, creating objects on the way.
fn set_path(doc: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let mut node = doc;
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(format!("`{path}` is not a dotted path such as `noise.pixel_std`"));
    }
    for key in &keys[..keys.len() - 1] {
        let obj =
            node.as_object_mut().ok_or_else(|| format!("`{path}`: `{key}` is inside a value that is not an object"))?;
        node = obj.entry(key.to_string()).or_insert_with(|| Value::Object(Map::new()));
    }
    let obj = node.as_object_mut().ok_or_else(|| format!("`{path}` is inside a value that is not an object"))?;
    obj.insert(keys[keys.len() - 1].to_string(), value);
    Ok(())
}

/// 64-bit FNV-1a (offset basis 0xcbf29ce484222325, prime 0x100000001b3): fixed, unlike Rust's
/// `DefaultHasher`, so run ids and shard assignments stay the same across builds and machines.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

pub use crate::run::stats::{Band, mean_and_quantiles};
pub use crate::run::writers::{FrameRow, frames_csv, num, parse_frames_csv};

/// The [`Band`] of `value(frame)` over runs (frames where every run has a value).
pub fn band(runs: &[&[FrameRow]], value: &dyn Fn(&FrameRow) -> Option<f64>) -> Band {
    crate::run::stats::band(runs, |f| f.frame, value)
}

/// The 95 % band of the position NEES (3 dof) averaged over `runs` runs of a consistent filter:
/// `[χ²₀.₀₂₅(3S), χ²₀.₉₇₅(3S)] / S` for `S = runs` (the sweep's NEES plot and [`anees_in_band`]).
pub fn anees_band(runs: usize) -> (f64, f64) {
    let s = runs as f64;
    (chi2_quantile(0.025, 3.0 * s) / s, chi2_quantile(0.975, 3.0 * s) / s)
}

/// [`anees_in_band`]: the band of the average NEES over `runs` runs and how many of the
/// `frames` (those where every run has a NEES) have their average inside it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AneesInBand {
    /// Runs averaged (`S`).
    pub runs: usize,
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
pub fn anees_in_band<R: AsRef<[FrameRow]>>(runs: &[R]) -> Option<AneesInBand> {
    let refs: Vec<&[FrameRow]> = runs.iter().map(AsRef::as_ref).collect();
    let b = band(&refs, &|f| f.nees);
    if b.frames.is_empty() {
        return None;
    }
    let (low, high) = anees_band(runs.len());
    let inside = b.mean.iter().filter(|m| (low..=high).contains(*m)).count();
    Some(AneesInBand {
        runs: runs.len(),
        low,
        high,
        frames: b.mean.len(),
        inside,
        share: inside as f64 / b.mean.len() as f64,
    })
}

/// The experiment in `text`, with serde's errors in the words of the file's format: serde names
/// the Rust type and its data model's kinds ("sequence", "map"), and reads a JSON array as the
/// fields in order ("[0]: invalid type …, expected a string"); whoever wrote the file knows JSON's.
fn parse_spec(text: &str) -> Result<ExperimentSpec, SpecError> {
    let e = match parse_json::<ExperimentSpec>(text) {
        Ok(spec) => return Ok(spec),
        Err(e) => e,
    };
    let top = crate::json::without_bom(text).trim_start();
    if !top.starts_with('{') && serde_json::from_str::<serde::de::IgnoredAny>(text).is_ok() {
        let found = match top.chars().next() {
            Some('[') => "an array",
            Some('"') => "a string",
            Some('t' | 'f') => "true or false",
            Some('n') => "null",
            _ => "a number",
        };
        return Err(SpecError::new(
            "",
            format!(
                "the file is not an experiment: expected a JSON object {{…}} with \"scene\" (or \"tracks\" and \"config\") \
                 and \"grid\", \"list\" or \"set\", found {found}"
            ),
        ));
    }
    let message = [
        ("invalid type: sequence", "invalid type: an array"),
        ("invalid type: map", "invalid type: an object"),
        ("expected a sequence", "expected an array"),
        ("expected a map", "expected an object"),
        ("invalid type: floating point `", "invalid type: number `"),
        ("invalid type: integer `", "invalid type: number `"),
    ]
    .iter()
    .fold(e.message, |m, (serde, json)| m.replace(serde, json));
    Err(SpecError::new(e.key, message))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_and_init_from_truth_parameters_act_on_the_run() {
        let e = parse(
            r#"{"grid": {"scene": ["room", "corridor"], "init_from_truth": [true, false]}, "seeds": [1],
                "set": {"trajectory.frames": null}}"#,
        );
        // `set` paths apply to each point's own scene; `trajectory.frames` null keeps its own.
        let e = e.unwrap();
        let plan = e.plan().unwrap();
        assert_eq!(plan.len(), 4);
        let room: Value = serde_json::from_str(builtin_scene("room").unwrap()).unwrap();
        assert_eq!(e.document(&plan[0]).unwrap()["camera"], room["camera"]);
        assert_ne!(
            e.document(&plan[0]).unwrap()["trajectory"],
            e.document(&plan[2]).unwrap()["trajectory"],
            "room, then corridor"
        );
        assert_eq!(plan.iter().map(|r| r.init_from_truth).collect::<Vec<_>>(), [true, false, true, false]);
        assert!(
            e.document(&plan[0]).unwrap().get("init_from_truth").is_none()
                && e.document(&plan[0]).unwrap().get("scene").is_none()
        );
        assert_ne!(plan[0].id, plan[1].id, "the start mode is part of the run's identity");
        assert_eq!(e.label(&plan[3]), "scene=\"corridor\", init_from_truth=false, seed=1");
        let bad = parse(r#"{"grid": {"scene": ["room"], "init_from_truth": [1]}}"#).unwrap_err();
        assert_eq!(bad.key, "init_from_truth (point 0)");
        let bad = parse(r#"{"grid": {"scene": ["nowhere"]}}"#).unwrap_err();
        assert!(bad.key.starts_with("grid.scene"), "{bad}");
    }

    #[test]
    fn the_ate_percentage_needs_both_and_a_path() {
        assert_eq!(ate_percent(Some(0.05), Some(10.0)), Some(0.5));
        assert_eq!(ate_percent(None, Some(10.0)), None);
        assert_eq!(ate_percent(Some(0.05), Some(0.0)), None);
    }

    fn no_files(_: &str) -> Result<String, String> {
        Err("no files here".to_string())
    }

    fn parse(text: &str) -> Result<Experiment, SpecError> {
        Experiment::from_json(text, &mut no_files)
    }

    #[test]
    fn a_grid_is_the_product_and_seeds_multiply_it() {
        let e = parse(r#"{"scene": "room", "seeds": 3, "grid": {"noise.pixel_std": [0, 1], "filter.linear_accel_std": [0.1, 0.3, 1]}}"#).unwrap();
        assert_eq!(e.points.len(), 6);
        let plan = e.plan().unwrap();
        assert_eq!(plan.len(), 18);
        assert_eq!(e.document(&plan[4]).unwrap()["noise"]["pixel_std"], 0);
        assert_eq!(e.document(&plan[4]).unwrap()["filter"]["linear_accel_std"], 0.3);
        assert_eq!(plan[4].seed, Some(1));
        assert_eq!(e.document(&plan[4]).unwrap()["noise"]["seed"], 1);
        // Ids are distinct, and stable.
        let ids: std::collections::HashSet<&str> = plan.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(ids.len(), 18);
        assert_eq!(e.plan().unwrap()[4].id, plan[4].id);
    }

    #[test]
    fn comma_paths_set_several_keys_and_seeds_reach_the_corruption() {
        let e = parse(r#"{"scene": "room", "seeds": [7], "set": {"outliers": {"fraction": 0.1}}, "list": [{"camera.fx,camera.fy": 400}]}"#).unwrap();
        let run = &e.plan().unwrap()[0];
        let doc = e.document(run).unwrap();
        assert_eq!((doc["camera"]["fx"].as_f64(), doc["camera"]["fy"].as_f64()), (Some(400.0), Some(400.0)));
        assert_eq!(doc["outliers"]["seed"], 1007);
        assert_eq!(e.label(run), "camera.fx,camera.fy=400, seed=7");
    }

    #[test]
    fn a_file_that_is_not_an_experiment_is_told_so_in_json_words() {
        for (text, found) in [
            ("[1, 2]", "found an array"),
            ("\"room\"", "found a string"),
            (" 3", "found a number"),
            ("null", "found null"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.key.is_empty(), "{text}: {e}");
            assert!(e.message.starts_with("the file is not an experiment: expected a JSON object"), "{text}: {e}");
            assert!(e.message.contains(found) && !e.message.contains("ExperimentSpec"), "{text}: {e}");
        }
        let e = parse(r#"{"scene": "room", "grid": [1]}"#).unwrap_err();
        assert_eq!(e.key, "grid");
        assert!(e.message.contains("invalid type: an array, expected an object"), "{e}");
    }

    #[test]
    fn errors_name_the_key_and_the_run() {
        let cases = [
            (r#"{"scene": "attic"}"#, "scene"),
            (r#"{"scene": "room", "grid": {"noise.pixel_std": []}}"#, "grid.noise.pixel_std"),
            (r#"{"scene": "room", "grid": {"camera.fx": [500, -1]}}"#, "camera.fx"),
            (r#"{"scene": "room", "seeds": 0}"#, "seeds"),
            (r#"{"scene": "room", "seeds": []}"#, "seeds"),
            (r#"{"scene": "room", "seeds": [1, 2, 1]}"#, "seeds"),
            (r#"{"scene": "room", "grid": {"noise.pixel_std": [1, 2, 1]}}"#, "grid"),
            (r#"{"scene": "room", "list": []}"#, "list"),
            (r#"{"scene": "room", "sweep": {}}"#, "sweep"),
            (r#"{"scene": {"file": "room.json"}}"#, "scene.file"),
            (r#"{"tracks": {"file": "t.txt"}}"#, "tracks.file"),
        ];
        for (text, key) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!(e.key, key, "{text}: {e}");
        }
        let e = parse(r#"{"scene": "room", "grid": {"camera.fx": [500, -1]}}"#).unwrap_err();
        assert!(e.message.contains("in run camera.fx=-1"), "{e}");
    }

    #[test]
    fn hostile_grids_and_lists_are_refused_quickly() {
        let numbers = |n: usize| (0..n).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
        // A large value in a grid is copied into every point: 300 kB × 10⁴ points is refused
        // before the points are made.
        let big = format!("{{{}}}", (0..20_000).map(|i| format!(r#""k{i}": {i}"#)).collect::<Vec<_>>().join(", "));
        let text = format!(
            r#"{{"scene": "room", "grid": {{"outliers": [{big}], "noise.pixel_std": [{}]}}}}"#,
            numbers(10_000)
        );
        let e = parse(&text).unwrap_err();
        assert_eq!(e.key, "grid");
        assert!(e.message.contains(&format!("more than the limit of {MAX_POINT_BYTES}")), "{e}");
        // Many distinct scenes, many parameters, a large `set`: each is refused at the first bad
        // point, in linear time (each once took minutes).
        let start = std::time::Instant::now();
        let scenes = (0..20_000).map(|i| format!(r#"{{"a": {i}}}"#)).collect::<Vec<_>>().join(", ");
        let e = parse(&format!(r#"{{"scene": "room", "grid": {{"scene": [{scenes}]}}}}"#)).unwrap_err();
        assert!(e.message.contains("(in run scene={\"a\":0}"), "{e}");
        let list = (0..20_000).map(|i| format!(r#"{{"k{i}": 1}}"#)).collect::<Vec<_>>().join(", ");
        assert_eq!(parse(&format!(r#"{{"scene": "room", "list": [{list}]}}"#)).unwrap_err().key, "list[0]");
        let set = (0..20_000).map(|i| format!(r#""x{i}": 1"#)).collect::<Vec<_>>().join(", ");
        let text =
            format!(r#"{{"scene": "room", "set": {{{set}}}, "grid": {{"noise.pixel_std": [{}]}}}}"#, numbers(20_000));
        assert_eq!(parse(&text).unwrap_err().key, "x0");
        assert!(start.elapsed().as_secs_f64() < 10.0, "{:?}", start.elapsed());
    }

    #[test]
    fn runs_give_rows_and_frames_and_numbers_have_six_digits() {
        let e = parse(
            r#"{"scene": "room", "seeds": 1, "set": {"trajectory.frames": 40, "trajectory.keyframes": [
            {"frame": 0, "position": [-2, -1, 1.2], "look_at": [0.8, 0, 0.75]},
            {"frame": 39, "position": [-1.5, -0.6, 1.25], "look_at": [1.0, 0.4, 0.8]}]}}"#,
        )
        .unwrap();
        let plan = e.plan().unwrap();
        let r = e.run(&plan[0], &mut || 0.0).unwrap();
        assert_eq!(r.summary.len(), e.summary_header().split(',').count() - 1, "all columns but the time");
        assert_eq!(r.frames_csv.lines().count(), 41);
        assert!(!r.diverged);
        assert_eq!(num(Some(0.123456789)), "0.123457");
        assert_eq!(num(Some(1234567.0)), "1234570");
        assert_eq!(num(None), "");
        assert_eq!(num(Some(f64::NAN)), "");
    }

    #[test]
    fn the_band_is_mean_and_quantiles_over_runs() {
        let e = parse(
            r#"{"scene": "room", "seeds": 3, "set": {"trajectory.frames": 20, "trajectory.keyframes": [
            {"frame": 0, "position": [-2, -1, 1.2], "look_at": [0.8, 0, 0.75]},
            {"frame": 19, "position": [-1.8, -0.8, 1.2], "look_at": [0.9, 0.2, 0.8]}]}}"#,
        )
        .unwrap();
        let runs: Vec<Vec<FrameRow>> = e
            .plan()
            .unwrap()
            .iter()
            .map(|s| parse_frames_csv(&e.run(s, &mut || 0.0).unwrap().frames_csv).unwrap())
            .collect();
        let refs: Vec<&[FrameRow]> = runs.iter().map(Vec::as_slice).collect();
        let b = band(&refs, &|f| f.reprojection_rms);
        assert!(!b.frames.is_empty());
        for i in 0..b.frames.len() {
            assert!(b.low[i] <= b.mean[i] && b.mean[i] <= b.high[i]);
        }
    }

    #[test]
    fn the_anees_band_and_the_share_of_frames_inside_it() {
        // S = 2: [χ²₀.₀₂₅(6), χ²₀.₉₇₅(6)] / 2 = [1.237 344 / 2, 14.449 375 / 2] (standard tables).
        let (low, high) = anees_band(2);
        assert!((low - 1.237_344 / 2.0).abs() < 1e-5 && (high - 14.449_375 / 2.0).abs() < 1e-5, "{low} {high}");
        assert_eq!(anees_band(20), crate::metrics::chi2::mean_band_95(3.0, 20));
        let row = |frame, nees| FrameRow { frame, nees, ..FrameRow::default() };
        // Frame 0: mean 3 (inside); 1: 15 (above); 2: a run without NEES (left out); 3: 0.1 (below);
        // 4: exactly the upper end (inside).
        let a = vec![row(0, Some(3.0)), row(1, Some(10.0)), row(2, None), row(3, Some(0.1)), row(4, Some(high))];
        let b = vec![row(0, Some(3.0)), row(1, Some(20.0)), row(2, Some(3.0)), row(3, Some(0.1)), row(4, Some(high))];
        let got = anees_in_band(&[a.clone(), b]).unwrap();
        assert_eq!((got.runs, got.frames, got.inside, got.low, got.high), (2, 4, 2, low, high));
        assert_eq!(got.share, 0.5);
        // One run: the band of a single NEES, [0.216, 9.348].
        let one = anees_in_band(&[&a[..]]).unwrap();
        assert!((one.low - 0.215_795).abs() < 1e-5 && (one.high - 9.348_404).abs() < 1e-5, "{one:?}");
        assert_eq!((one.frames, one.inside), (4, 2), "3 and 7.22 inside; 10 and 0.1 outside");
        let none: [Vec<FrameRow>; 0] = [];
        assert_eq!(anees_in_band(&none), None);
        assert_eq!(anees_in_band(&[vec![row(0, None)]]), None);
    }

    #[test]
    fn the_file_references_are_every_file_the_parser_asks_for() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/experiments");
        for name in ["robustness.json", "s3-real.json", "noise-levels.json"] {
            let text = std::fs::read_to_string(format!("{dir}/{name}")).unwrap();
            let refs = file_references(&text).unwrap();
            let mut asked = Vec::new();
            let mut load = |p: &str| {
                asked.push(p.to_string());
                std::fs::read_to_string(format!("{dir}/{p}")).map_err(|e| e.to_string())
            };
            Experiment::from_json(&text, &mut load).unwrap();
            asked.dedup();
            assert_eq!(refs, asked, "{name}");
        }
        let refs = file_references(r#"{"grid": {"scene": [{"file": "a.json"}, {"file": "a.json"}, "room"]}}"#);
        assert_eq!(refs.unwrap(), ["a.json"]);
        assert!(file_references("{").is_err());
    }

    #[test]
    fn fnv1a_is_the_published_fnv1a_64() {
        // The reference values of the FNV authors' test suite.
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn shards_are_parsed_0_based_and_bad_ones_refused() {
        assert_eq!(Shard::parse("0/4"), Ok(Shard { index: 0, count: 4 }));
        assert_eq!(Shard::parse("3/4"), Ok(Shard { index: 3, count: 4 }));
        assert_eq!(Shard::parse("0/1").unwrap().to_string(), "0/1");
        for (text, needle) in [
            ("4/4", "0-based: 0 to 3 for 4 shards"),
            ("0/0", "at least 1"),
            ("1", "expected INDEX/COUNT"),
            ("a/4", "expected INDEX/COUNT"),
            ("-1/4", "expected INDEX/COUNT"),
            ("+1/4", "expected INDEX/COUNT"),
            ("1/4/5", "expected INDEX/COUNT"),
            (" 1/4", "expected INDEX/COUNT"),
            ("0/100001", "at most 100000 shards"),
            ("0/99999999999999999999", "expected INDEX/COUNT"),
        ] {
            let e = Shard::parse(text).unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn the_shards_cut_a_plan_into_disjoint_slices_of_about_equal_size() {
        let text = include_str!("../../examples/experiments/noise-levels.json");
        let plan = Experiment::from_json(text, &mut |_| Err("no files".into())).unwrap().plan().unwrap();
        assert_eq!(plan.len(), 200);
        for count in [1, 3, 7, 8] {
            let shards: Vec<Shard> = (0..count).map(|index| Shard { index, count }).collect();
            let mut sizes = vec![0usize; count as usize];
            for run in &plan {
                let holders: Vec<&Shard> = shards.iter().filter(|s| s.holds(run)).collect();
                assert_eq!(holders.len(), 1, "run {} is in exactly one of {count} shards", run.id);
                sizes[holders[0].index as usize] += 1;
                assert_eq!(Shard::of(&run.id, count), holders[0].index);
            }
            // 200 runs over `count` shards: each within 50 % of the mean (a binomial's spread is
            // far smaller; a hash that ignored bits of the id would pile runs into few shards).
            let mean = plan.len() as f64 / count as f64;
            assert!(sizes.iter().all(|s| (*s as f64 - mean).abs() <= 0.5 * mean), "{count} shards: {sizes:?}");
        }
        // The assignment is the id's alone: a pinned id and its shards.
        assert_eq!(Shard::of("0000000000000000", 1), 0);
        let h = fnv1a(b"0123456789abcdef");
        assert_eq!(Shard::of("0123456789abcdef", 7), h % 7);
    }
}
