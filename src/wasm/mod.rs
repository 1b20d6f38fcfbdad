//! The WebAssembly bindings: a thin layer over the core for the page (and any JS caller).
//!
//! Every function takes and returns the project's text formats or plain JS objects, and throws a
//! JS `Error` whose message is the CLI's (`tracks.txt:17: expected 4 fields …`).
//!
//! | JS | what it does |
//! |---|---|
//! | `simulate(sceneJson)` | `{tracks, truthTum, truthPoints}`: the texts `monoslam simulate` writes |
//! | `runSlam(tracksText, configJson, truthTum?, options?)` | the report of `monoslam run --report` |
//! | `new Slam(configJson, options?)`, `.step(frame, observations)` | the streaming filter |
//! | `parseTracks(text, name)`, `parseTruth(tum, fps, name)`, `parsePoints(text, name)`, `parseConfig(json, name)` | parsers with located errors |
//! | `exampleScene(name)` | the text of a built-in scene (`"room"`, `"corridor"`) |
//! | `chi2Quantile(p, dof)` | a χ² quantile, for consistency bands |
//! | `new Experiment(json)`, `.run(i)`, `.header()` | an experiment's runs one by one (for Workers): the same CSV lines as `monoslam sweep` |
//! | `experimentBand(framesCsvs, column)` | mean and 5–95 % band over runs of a per-frame column |
//! | `new TrackParser(name)`, `.feed(chunk)`, `.finish()` → `TrackSet` | a track file read in pieces (big files, in a Worker); the tracks stay in wasm memory |
//! | `slam.stepTracks(set, index)` | steps the `index`-th frame of a `TrackSet` without copying it through JS |
//! | `runSlamTracks(set, configJson, truthTum?, options?, onProgress?)` | `runSlam`'s report over a `TrackSet` |

mod core;

pub use self::core::RunJsOptions;
use self::core::{config_from, points_from, runner_from, truth_from};
use crate::ekf::{self, Config};
use crate::formats::points::{IdPoint, write_points};
use crate::formats::tum::write_tum;
use crate::run::{self, RunOptions};
use crate::scene::{Scene, simulate as simulate_scene};
use crate::tracks::{Observation, parse_tracks, write_tracks};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
extern "C" {
    /// `performance.now()`, in browsers and in Node.
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

#[wasm_bindgen(start)]
fn start() {
    console_error_panic_hook::set_once();
}

/// Plain JS objects: `null` for `None`, objects (not `Map`s) for maps.
fn to_js<T: Serialize>(value: &T) -> Result<JsValue, JsError> {
    let serializer =
        serde_wasm_bindgen::Serializer::new().serialize_missing_as_null(true).serialize_maps_as_objects(true);
    value.serialize(&serializer).map_err(|e| JsError::new(&e.to_string()))
}

/// The text of a built-in example scene: `"room"` or `"corridor"`.
#[wasm_bindgen(js_name = exampleScene)]
pub fn example_scene(name: &str) -> Result<String, JsError> {
    match name {
        "room" => Ok(include_str!("../../examples/scenes/room.json").to_string()),
        "corridor" => Ok(include_str!("../../examples/scenes/corridor.json").to_string()),
        other => Err(JsError::new(&format!("no example scene called `{other}` (there are `room` and `corridor`)"))),
    }
}

/// The `p`-quantile of the χ² distribution with `dof` degrees of freedom.
#[wasm_bindgen(js_name = chi2Quantile)]
pub fn chi2_quantile(p: f64, dof: f64) -> Result<f64, JsError> {
    if !(p > 0.0 && p < 1.0 && dof > 0.0) {
        return Err(JsError::new(&format!("chi2Quantile needs 0 < p < 1 and dof > 0, got p = {p}, dof = {dof}")));
    }
    Ok(crate::metrics::chi2::chi2_quantile(p, dof))
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SimulateOutput {
    tracks: String,
    truth_tum: String,
    truth_points: String,
}

/// Simulates a scene file: the same texts as `monoslam simulate` writes for it.
#[wasm_bindgen]
pub fn simulate(scene_json: &str) -> Result<JsValue, JsError> {
    let scene = Scene::from_json(scene_json).map_err(|e| JsError::new(&format!("scene: {e}")))?;
    let sim = simulate_scene(&scene);
    to_js(&SimulateOutput {
        tracks: write_tracks(&sim.tracks),
        truth_tum: write_tum(&sim.stamped_truth()),
        truth_points: write_points(&sim.points),
    })
}

fn js<T>(r: Result<T, String>) -> Result<T, JsError> {
    r.map_err(|e| JsError::new(&e))
}

fn options_from(js: JsValue) -> Result<RunJsOptions, JsError> {
    if js.is_undefined() || js.is_null() {
        return Ok(RunJsOptions::default());
    }
    serde_wasm_bindgen::from_value(js).map_err(|e| JsError::new(&format!("options: {e}")))
}

/// Runs the filter over a track file: the report object of `monoslam run --report` (same keys,
/// same values). `options`: `{truthPoints?, initFromTruth?, filter?}`.
#[wasm_bindgen(js_name = runSlam)]
pub fn run_slam(
    tracks_text: &str,
    config_json: &str,
    truth_tum: Option<String>,
    options: JsValue,
) -> Result<JsValue, JsError> {
    let options = options_from(options)?;
    let config = js(config_from(config_json, options.filter.as_deref()))?;
    let tracks = parse_tracks(tracks_text).map_err(|e| JsError::new(&e.located("tracks")))?;
    report_of(&tracks, config, truth_tum.as_deref(), &options, &mut |_, _| {})
}

/// As [`run_slam`], over a `TrackSet` already in wasm memory (a big upload parsed in a Worker is
/// not copied back into a string). `onProgress(done, total)`, if given, is called after every
/// 1 % of the frames.
#[wasm_bindgen(js_name = runSlamTracks)]
pub fn run_slam_tracks(
    set: &TrackSet,
    config_json: &str,
    truth_tum: Option<String>,
    options: JsValue,
    on_progress: Option<js_sys::Function>,
) -> Result<JsValue, JsError> {
    let options = options_from(options)?;
    let config = js(config_from(config_json, options.filter.as_deref()))?;
    let mut progress = |done: usize, total: usize| {
        if let Some(f) = &on_progress
            && (done == total || done.is_multiple_of((total / 100).max(1)))
        {
            // A throwing callback cannot stop the run; its error is ignored.
            let _ = f.call2(&JsValue::NULL, &JsValue::from(done as f64), &JsValue::from(total as f64));
        }
    };
    report_of(&set.tracks, config, truth_tum.as_deref(), &options, &mut progress)
}

/// The report of a whole run over `tracks` (the body of `runSlam` and `runSlamTracks`).
fn report_of(
    tracks: &crate::tracks::Tracks,
    config: Config,
    truth_tum: Option<&str>,
    options: &RunJsOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<JsValue, JsError> {
    let truth = js(truth_tum.map(|t| truth_from(t, config.filter.fps, "truth")).transpose())?;
    let points: Option<Vec<IdPoint>> =
        js(options.truth_points.as_deref().map(|t| points_from(t, "truth points")).transpose())?;
    if options.init_from_truth && truth.is_none() {
        return Err(JsError::new("initFromTruth needs the truth"));
    }
    let run_options =
        RunOptions { truth: truth.as_ref(), truth_points: points.as_deref(), init_from_truth: options.init_from_truth };
    let out = run::run(tracks, &config, run_options, &mut performance_now, progress)
        .map_err(|e| JsError::new(&e.to_string()))?;
    // Through serde_json, so that the object is exactly what the CLI writes.
    let json = serde_json::to_string(&out.report).map_err(|e| JsError::new(&e.to_string()))?;
    js_sys::JSON::parse(&json).map_err(|_| JsError::new("the report is not valid JSON"))
}

#[derive(Serialize)]
struct ParsedFrame {
    frame: u32,
    /// `[feature, u, v]` triples.
    observations: Vec<(u32, f64, f64)>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct ParsedTracks {
    frames: Vec<ParsedFrame>,
    observations: usize,
    features: usize,
    first_frame: u32,
    last_frame: u32,
}

/// Parses a track file; the error message names `name` and the line.
#[wasm_bindgen(js_name = parseTracks)]
pub fn parse_tracks_js(text: &str, name: &str) -> Result<JsValue, JsError> {
    let tracks = parse_tracks(text).map_err(|e| JsError::new(&e.located(name)))?;
    let stats = tracks.stats();
    let frames = tracks
        .frames()
        .map(|f| ParsedFrame {
            frame: f.frame,
            observations: f.observations.iter().map(|o| (o.feature, o.u, o.v)).collect(),
        })
        .collect();
    to_js(&ParsedTracks {
        frames,
        observations: stats.observations,
        features: stats.features,
        first_frame: stats.first_frame,
        last_frame: stats.last_frame,
    })
}

#[derive(Serialize)]
struct ParsedPose {
    frame: u32,
    position: [f64; 3],
    rotation: [f64; 4],
}

/// Parses a TUM trajectory into `{frame, position, rotation [w,x,y,z]}` by `round(t · fps)`.
#[wasm_bindgen(js_name = parseTruth)]
pub fn parse_truth_js(text: &str, fps: f64, name: &str) -> Result<JsValue, JsError> {
    let truth = js(truth_from(text, fps, name))?;
    let list: Vec<ParsedPose> = truth
        .poses
        .iter()
        .map(|(f, p)| ParsedPose { frame: *f, position: p.position.into(), rotation: p.world_from_camera.to_array() })
        .collect();
    to_js(&list)
}

/// Parses `id x y z` lines into `[id, x, y, z]` rows.
#[wasm_bindgen(js_name = parsePoints)]
pub fn parse_points_js(text: &str, name: &str) -> Result<JsValue, JsError> {
    let points = js(points_from(text, name))?;
    let rows: Vec<(u32, f64, f64, f64)> =
        points.iter().map(|p| (p.id, p.position.x, p.position.y, p.position.z)).collect();
    to_js(&rows)
}

#[derive(Serialize)]
struct CameraJs {
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct ConfigJs {
    camera: CameraJs,
    fps: f64,
    pixel_std: f64,
    gate_chi2: Option<f64>,
}

/// Validates a config (or scene) file: the camera and the parameters the page shows; errors name
/// `name` and the key.
#[wasm_bindgen(js_name = parseConfig)]
pub fn parse_config_js(json: &str, name: &str) -> Result<JsValue, JsError> {
    let c = Config::from_json(json).map_err(|e| JsError::new(&format!("{name}: {e}")))?;
    let cam = c.camera;
    to_js(&ConfigJs {
        camera: CameraJs { width: cam.width, height: cam.height, fx: cam.fx, fy: cam.fy, cx: cam.cx, cy: cam.cy },
        fps: c.filter.fps,
        pixel_std: c.filter.pixel_std,
        gate_chi2: c.filter.gate_chi2,
    })
}

/// A track file read in pieces: `feed` chunks split anywhere (e.g. `file.slice(a, b).text()` in a
/// Worker), then `finish`. Errors name the file and the line, as the CLI's.
#[wasm_bindgen]
pub struct TrackParser {
    reader: Option<crate::tracks::TrackReader>,
    name: String,
}

#[wasm_bindgen]
impl TrackParser {
    /// A parser for the file called `name` (for messages), of about `size_bytes` (its
    /// `File.size`; 0 if unknown), so that memory is reserved once.
    #[wasm_bindgen(constructor)]
    pub fn new(name: &str, size_bytes: Option<f64>) -> TrackParser {
        let hint = size_bytes.filter(|s| s.is_finite() && *s > 0.0).map_or(0, |s| s.min(4e9) as usize);
        TrackParser { reader: Some(crate::tracks::TrackReader::with_size_hint(hint)), name: name.to_string() }
    }

    /// Reads the next chunk of text.
    pub fn feed(&mut self, chunk: &str) -> Result<(), JsError> {
        let reader = self.reader.as_mut().ok_or_else(|| JsError::new("the parser has already finished"))?;
        reader.feed(chunk).map_err(|e| JsError::new(&e.located(&self.name)))
    }

    /// Lines read so far.
    #[wasm_bindgen(getter, js_name = linesRead)]
    pub fn lines_read(&self) -> f64 {
        self.reader.as_ref().map_or(0.0, |r| r.lines_read() as f64)
    }

    /// Ends the file: the tracks, or the first error.
    pub fn finish(&mut self) -> Result<TrackSet, JsError> {
        let reader = self.reader.take().ok_or_else(|| JsError::new("the parser has already finished"))?;
        let tracks = reader.finish().map_err(|e| JsError::new(&e.located(&self.name)))?;
        let starts = frame_starts(&tracks);
        Ok(TrackSet { tracks, starts })
    }
}

fn frame_starts(tracks: &crate::tracks::Tracks) -> Vec<(u32, usize)> {
    let mut starts = Vec::new();
    let mut at = 0;
    for f in tracks.frames() {
        starts.push((f.frame, at));
        at += f.observations.len();
    }
    starts
}

/// Parsed tracks kept in wasm memory, frame by frame.
#[wasm_bindgen]
#[derive(Debug)]
pub struct TrackSet {
    tracks: crate::tracks::Tracks,
    /// (frame number, index of its first observation) of each frame with observations.
    starts: Vec<(u32, usize)>,
}

#[wasm_bindgen]
impl TrackSet {
    /// Parses a whole text at once.
    #[wasm_bindgen(js_name = fromText)]
    pub fn from_text(text: &str, name: &str) -> Result<TrackSet, JsError> {
        let tracks = parse_tracks(text).map_err(|e| JsError::new(&e.located(name)))?;
        let starts = frame_starts(&tracks);
        Ok(TrackSet { tracks, starts })
    }

    /// Frames with observations.
    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> usize {
        self.starts.len()
    }

    /// The frame number of the `index`-th frame with observations.
    #[wasm_bindgen(js_name = frameNumber)]
    pub fn frame_number(&self, index: usize) -> Result<u32, JsError> {
        self.starts.get(index).map(|s| s.0).ok_or_else(|| JsError::new(&format!("no frame at index {index}")))
    }

    /// The observations of the `index`-th frame as `[feature, u, v, feature, u, v, …]`.
    pub fn observations(&self, index: usize) -> Result<Vec<f64>, JsError> {
        Ok(self.slice(index)?.iter().flat_map(|o| [f64::from(o.feature), o.u, o.v]).collect())
    }

    /// Counts: `{observations, features, frames, firstFrame, lastFrame}`.
    pub fn stats(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct S {
            observations: usize,
            features: usize,
            frames: usize,
            first_frame: u32,
            last_frame: u32,
        }
        let s = self.tracks.stats();
        to_js(&S {
            observations: s.observations,
            features: s.features,
            frames: s.frames_with_observations,
            first_frame: s.first_frame,
            last_frame: s.last_frame,
        })
    }

    /// The tracks as a track file (sorted, shortest round-trip decimals).
    #[wasm_bindgen(js_name = toText)]
    pub fn to_text(&self) -> String {
        write_tracks(&self.tracks)
    }
}

impl TrackSet {
    fn slice(&self, index: usize) -> Result<&[Observation], JsError> {
        let &(_, start) = self.starts.get(index).ok_or_else(|| JsError::new(&format!("no frame at index {index}")))?;
        let end = self.starts.get(index + 1).map_or(self.tracks.len(), |s| s.1);
        Ok(&self.tracks.observations()[start..end])
    }
}

/// An experiment (as `monoslam sweep` reads it) whose runs JS drives one by one, e.g. spread over
/// Web Workers. The page cannot read files: scenes must be built in (`room`, `corridor`) or inline.
#[wasm_bindgen(js_name = Experiment)]
pub struct ExperimentJs {
    inner: crate::experiment::Experiment,
    plan: Vec<crate::experiment::RunSpec>,
}

#[wasm_bindgen(js_class = Experiment)]
impl ExperimentJs {
    /// Parses an experiment file; errors name the key (and the run).
    #[wasm_bindgen(constructor)]
    pub fn new(json: &str) -> Result<ExperimentJs, JsError> {
        let mut no_files = |p: &str| Err(format!("the page cannot read `{p}`: use a built-in scene or an inline one"));
        let inner = crate::experiment::Experiment::from_json(json, &mut no_files)
            .map_err(|e| JsError::new(&format!("experiment: {e}")))?;
        let plan = inner.plan().map_err(|e| JsError::new(&format!("experiment: {e}")))?;
        Ok(ExperimentJs { inner, plan })
    }

    /// Its name.
    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// What it shows.
    #[wasm_bindgen(getter)]
    pub fn description(&self) -> String {
        self.inner.description.clone()
    }

    /// Number of runs (points × seeds).
    #[wasm_bindgen(getter, js_name = runCount)]
    pub fn run_count(&self) -> usize {
        self.plan.len()
    }

    /// Number of points of the sweep.
    #[wasm_bindgen(getter, js_name = pointCount)]
    pub fn point_count(&self) -> usize {
        self.inner.points.len()
    }

    /// The swept parameters.
    pub fn parameters(&self) -> Vec<String> {
        self.inner.parameters.clone()
    }

    /// The point (index into the sweep's points) of run `index`.
    #[wasm_bindgen(js_name = pointOf)]
    pub fn point_of(&self, index: usize) -> Result<usize, JsError> {
        self.plan.get(index).map(|r| r.point).ok_or_else(|| JsError::new(&format!("no run {index}")))
    }

    /// `param=value, …, seed=s` of run `index`.
    pub fn label(&self, index: usize) -> Result<String, JsError> {
        let r = self.plan.get(index).ok_or_else(|| JsError::new(&format!("no run {index}")))?;
        Ok(self.inner.label(r))
    }

    /// The tidy CSV's header line.
    pub fn header(&self) -> String {
        self.inner.summary_header()
    }

    /// Runs run `index`: `{row, framesCsv, id, point, seed, diverged}`; `row` is its line of the
    /// tidy CSV (with this run's `time_ms`).
    pub fn run(&self, index: usize) -> Result<JsValue, JsError> {
        let spec = self.plan.get(index).ok_or_else(|| JsError::new(&format!("no run {index}")))?;
        let r = self.inner.run(spec, &mut performance_now).map_err(|e| JsError::new(&e.to_string()))?;
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct R {
            row: String,
            frames_csv: String,
            id: String,
            point: usize,
            seed: Option<u64>,
            diverged: bool,
        }
        let mut row = r.summary.join(",");
        row.push(',');
        row.push_str(&crate::experiment::num(Some(r.time_ms)));
        to_js(&R {
            row,
            frames_csv: r.frames_csv,
            id: spec.id.clone(),
            point: spec.point,
            seed: spec.seed,
            diverged: r.diverged,
        })
    }
}

/// Mean and 5–95 % band over runs of a per-frame column (`position_error`, `reprojection_rms`,
/// `nees`, `nis_per_dof`) from their per-frame CSVs: `{frames, mean, low, high}`.
#[wasm_bindgen(js_name = experimentBand)]
pub fn experiment_band(frames_csvs: Vec<String>, column: &str) -> Result<JsValue, JsError> {
    use crate::experiment::{FrameRow, band, parse_frames_csv};
    let runs: Vec<Vec<FrameRow>> = frames_csvs
        .iter()
        .map(|t| parse_frames_csv(t))
        .collect::<Result<_, _>>()
        .map_err(|e| JsError::new(&format!("per-frame CSV: {e}")))?;
    let refs: Vec<&[FrameRow]> = runs.iter().map(Vec::as_slice).collect();
    let value: &dyn Fn(&FrameRow) -> Option<f64> = match column {
        "position_error" => &|f| f.position_error,
        "reprojection_rms" => &|f| f.reprojection_rms,
        "nees" => &|f| f.nees,
        "nis_per_dof" => &|f| f.nis_per_dof(),
        other => {
            return Err(JsError::new(&format!(
                "no per-frame column `{other}` (position_error, reprojection_rms, nees, nis_per_dof)"
            )));
        }
    };
    let b = band(&refs, value);
    #[derive(Serialize)]
    struct B {
        frames: Vec<u32>,
        mean: Vec<f64>,
        low: Vec<f64>,
        high: Vec<f64>,
    }
    to_js(&B { frames: b.frames, mean: b.mean, low: b.low, high: b.high })
}

/// One observation as JS passes it to `step`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObservationJs {
    feature: u32,
    u: f64,
    v: f64,
}

/// The streaming filter, for driving frame by frame.
#[wasm_bindgen]
pub struct Slam {
    inner: ekf::Slam,
}

#[wasm_bindgen]
impl Slam {
    /// A filter from a config (or scene) file. `options`: `{filter?, truthTum?, initFromTruth?,
    /// firstFrame?}`.
    #[wasm_bindgen(constructor)]
    pub fn new(config_json: &str, options: JsValue) -> Result<Slam, JsError> {
        let options = options_from(options)?;
        let mut config = js(config_from(config_json, options.filter.as_deref()))?;
        if options.init_from_truth {
            let tum = options.truth_tum.as_deref().ok_or_else(|| JsError::new("initFromTruth needs truthTum"))?;
            let truth = js(truth_from(tum, config.filter.fps, "truth"))?;
            let first = options.first_frame.or_else(|| truth.poses.keys().next().copied()).unwrap_or(0);
            run::init_from_truth(&mut config, &truth, first).map_err(|e| JsError::new(&e.to_string()))?;
        }
        Ok(Slam { inner: ekf::Slam::new(config.camera, config.filter) })
    }

    /// Processes one frame; `observations` is an array of `{feature, u, v}` (pixels). Returns the
    /// frame's estimate: pose, pose covariance, counts, NIS, reprojection RMS, every observation's
    /// prediction and innovation covariance, and the map.
    pub fn step(&mut self, frame: u32, observations: JsValue) -> Result<JsValue, JsError> {
        let obs: Vec<ObservationJs> =
            serde_wasm_bindgen::from_value(observations).map_err(|e| JsError::new(&format!("observations: {e}")))?;
        let obs: Vec<Observation> =
            obs.into_iter().map(|o| Observation { frame, feature: o.feature, u: o.u, v: o.v }).collect();
        let estimate = self.inner.step(frame, &obs).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&estimate)
    }

    /// Processes the `index`-th frame of a `TrackSet` (no copy of its observations through JS).
    #[wasm_bindgen(js_name = stepTracks)]
    pub fn step_tracks(&mut self, set: &TrackSet, index: usize) -> Result<JsValue, JsError> {
        let frame = set.frame_number(index)?;
        let obs = set.slice(index)?;
        let estimate = self.inner.step(frame, obs).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&estimate)
    }

    /// The map: every feature of the state in XYZ with its covariance.
    pub fn map(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.map())
    }

    /// Features deleted so far, at their last estimate.
    pub fn retired(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.retired())
    }

    /// Size of the state vector.
    #[wasm_bindgen(getter)]
    pub fn dim(&self) -> usize {
        self.inner.state().dim()
    }

    /// The state vector `x`.
    pub fn state(&self) -> Vec<f64> {
        self.inner.state().x.as_slice().to_vec()
    }

    /// A block of the covariance, row-major: rows `row..row+rows`, columns `col..col+cols`.
    #[wasm_bindgen(js_name = covarianceBlock)]
    pub fn covariance_block(&self, row: usize, col: usize, rows: usize, cols: usize) -> Result<Vec<f64>, JsError> {
        let p = &self.inner.state().p;
        if row + rows > p.nrows() || col + cols > p.ncols() {
            return Err(JsError::new(&format!(
                "block ({row}, {col}) + ({rows}, {cols}) is outside the {0}×{0} covariance",
                p.nrows()
            )));
        }
        Ok((row..row + rows).flat_map(|r| (col..col + cols).map(move |c| p[(r, c)])).collect())
    }

    /// The features of the state: `{id, kind, offset, firstFrame, lastMeasured}`.
    pub fn features(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct F {
            id: u32,
            kind: ekf::Parametrization,
            offset: usize,
            first_frame: u32,
            last_measured: u32,
        }
        let list: Vec<F> = self
            .inner
            .state()
            .features()
            .iter()
            .map(|f| F {
                id: f.id,
                kind: f.kind,
                offset: f.offset,
                first_frame: f.first_frame,
                last_measured: f.last_measured,
            })
            .collect();
        to_js(&list)
    }
}

/// The engine behind the page: the filter stepped frame by frame with the truth beside it
/// ([`crate::run::Runner`]). Each step returns `{estimate, row, retired}`; the summary, the
/// trajectory and the map files come from here, computed once, as the CLI computes them.
#[wasm_bindgen(js_name = Runner)]
pub struct RunnerJs {
    inner: run::Runner<'static>,
}

#[wasm_bindgen(js_class = Runner)]
impl RunnerJs {
    /// A run of a config (or scene) file. `options`: `{filter?, truthTum?, truthPoints?,
    /// initFromTruth?, firstFrame?}`.
    #[wasm_bindgen(constructor)]
    pub fn new(config_json: &str, options: JsValue) -> Result<RunnerJs, JsError> {
        let options = options_from(options)?;
        Ok(RunnerJs { inner: js(runner_from(config_json, &options))? })
    }

    /// Steps one frame of `{feature, u, v}` observations: `{estimate, row, retired}`.
    pub fn step(&mut self, frame: u32, observations: JsValue) -> Result<JsValue, JsError> {
        let obs: Vec<ObservationJs> =
            serde_wasm_bindgen::from_value(observations).map_err(|e| JsError::new(&format!("observations: {e}")))?;
        let obs: Vec<Observation> =
            obs.into_iter().map(|o| Observation { frame, feature: o.feature, u: o.u, v: o.v }).collect();
        let step = self.inner.step(frame, &obs).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&step)
    }

    /// Steps the `index`-th frame of a `TrackSet`: `{estimate, row, retired}`.
    #[wasm_bindgen(js_name = stepTracks)]
    pub fn step_tracks(&mut self, set: &TrackSet, index: usize) -> Result<JsValue, JsError> {
        let frame = set.frame_number(index)?;
        let step = self.inner.step(frame, set.slice(index)?).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&step)
    }

    /// The run so far in numbers (`LiveSummary`, camelCase).
    pub fn summary(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.summary())
    }

    /// Frames stepped.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.inner.per_frame().len()
    }

    /// The estimated trajectory so far as a TUM file (`monoslam run --trajectory`).
    #[wasm_bindgen(js_name = trajectoryTum)]
    pub fn trajectory_tum(&self) -> String {
        run::writers::trajectory_tum(&self.inner.trajectory())
    }

    /// Every feature estimated so far as an `id x y z` file (`monoslam run --map-all`).
    #[wasm_bindgen(js_name = mapText)]
    pub fn map_text(&self) -> String {
        let slam = self.inner.slam();
        let map = slam.map();
        run::writers::map_text(&run::every_feature(&map, slam.retired()))
    }

    /// The per-frame CSV so far (as `monoslam sweep` writes for each run).
    #[wasm_bindgen(js_name = framesCsv)]
    pub fn frames_csv(&self) -> String {
        run::writers::frames_csv(self.inner.per_frame())
    }
}

/// The 95 % two-sided band `[χ²₀.₀₂₅(dof), χ²₀.₉₇₅(dof)]` of a χ² variable.
#[wasm_bindgen(js_name = chi2Band)]
pub fn chi2_band(dof: usize) -> Result<Vec<f64>, JsError> {
    if dof == 0 {
        return Err(JsError::new("chi2Band needs dof ≥ 1"));
    }
    let (low, high) = run::stats::chi2_band(dof);
    Ok(vec![low, high])
}

/// The mean and the 5 % and 95 % quantiles of some values (`{mean, low, high, n}`), as the
/// sweep's summary computes them; `null` for none. Non-finite values are left out.
#[wasm_bindgen]
pub fn spread(values: Vec<f64>) -> Result<JsValue, JsError> {
    let finite: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
    to_js(&run::stats::spread(&finite))
}

/// The `"filter"` section's fields, in order: `{key, label, unit, hint, kind, nullable, default,
/// suggest, min, max, minExclusive, maxExclusive, basic, fields}` (one definition in
/// [`crate::spec::filter`]; the page's parameter panel is built from it).
#[wasm_bindgen(js_name = filterSchema)]
pub fn filter_schema() -> Result<JsValue, JsError> {
    to_js(&crate::spec::FilterSpec::schema())
}
