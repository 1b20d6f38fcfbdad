//! The WebAssembly bindings: a thin layer over the core for the page (and any JS caller).
//!
//! Every function takes and returns the project's text formats or plain JS objects, and throws a
//! JS `Error` whose message is the CLI's (`tracks.txt:17: expected 4 fields …`).
//!
//! Every binding is listed once, with its arguments and what it returns, in `docs/js-api.md`
//! (`tests/docs.rs` checks that the page names each one exported here).
//!
//! Objects made for JS have camelCase keys; the report is the CLI's file and keeps its own.
//! Submodules: [`tracks`] (track files in wasm memory), [`filter`] (`Slam`, `Runner`),
//! [`experiment`] (sweeps), [`tracker`] (the feature tracker), [`dataset`] (TUM RGB-D and EuRoC
//! folders, the frame clock), [`render`] (the renderer), [`bench`](mod@bench) (the step benchmark), and
//! `core` (the logic in plain Rust, tested on the host).

pub mod bench;
mod core;
pub mod dataset;
pub mod experiment;
pub mod filter;
pub mod render;
pub mod tracker;
pub mod tracks;
mod types;
mod types_run;
mod types_tools;

pub use self::core::RunJsOptions;
use self::core::{config_from, points_from, truth_from};
use crate::ekf::Config;
use crate::formats::points::{IdPoint, write_points};
use crate::formats::tum::write_tum;
use crate::run::{self, RunOptions};
use crate::scene::{Scene, simulate as simulate_scene};
use crate::tracks::{parse_tracks, write_tracks};
pub use dataset::{FrameClockJs, dataset_from_texts, dataset_plan};
pub use experiment::{
    ExperimentJs, ate_percent, csv_fields, experiment_anees_in_band, experiment_band, experiment_files, spread,
};
pub use filter::{RunnerJs, Slam};
pub use render::SceneRendererJs;
use serde::{Deserialize, Serialize};
pub use tracker::{TrackerJs, check_frame_size, tracker_schema};
pub use tracks::{TrackParser, TrackSet};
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
    crate::scene::builtin_scene(name).map(str::to_string).ok_or_else(|| {
        JsError::new(&format!(
            "no example scene called `{name}` (there are {})",
            crate::scene::builtin::builtin_names_text()
        ))
    })
}

/// The built-in scenes, in the order the page offers them: `[{name, description}]`
/// (`exampleScene(name)` gives each text).
#[wasm_bindgen(js_name = builtinScenes, unchecked_return_type = "BuiltinScene[]")]
pub fn builtin_scenes() -> Result<JsValue, JsError> {
    #[derive(Serialize)]
    struct Entry {
        name: &'static str,
        description: &'static str,
    }
    let list: Vec<Entry> =
        crate::scene::BUILTIN_SCENES.iter().map(|s| Entry { name: s.name, description: s.description }).collect();
    to_js(&list)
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
#[wasm_bindgen(unchecked_return_type = "Simulation")]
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
#[wasm_bindgen(js_name = runSlam, unchecked_return_type = "Report")]
pub fn run_slam(
    tracks_text: &str,
    config_json: &str,
    #[wasm_bindgen(unchecked_optional_param_type = "string | null")] truth_tum: Option<String>,
    #[wasm_bindgen(unchecked_optional_param_type = "RunOptions | null")] options: JsValue,
) -> Result<JsValue, JsError> {
    let options = options_from(options)?;
    let config = js(config_from(config_json, options.filter.as_deref()))?;
    let tracks = parse_tracks(tracks_text).map_err(|e| JsError::new(&e.located("tracks")))?;
    report_of(&tracks, config, truth_tum.as_deref(), &options, &mut |_, _| {})
}

/// As [`run_slam`], over a `TrackSet` already in wasm memory (a big upload parsed in a Worker is
/// not copied back into a string). `onProgress(done, total)`, if given, is called after every
/// 1 % of the frames.
#[wasm_bindgen(js_name = runSlamTracks, unchecked_return_type = "Report")]
pub fn run_slam_tracks(
    set: &TrackSet,
    config_json: &str,
    truth_tum: Option<String>,
    #[wasm_bindgen(unchecked_param_type = "RunOptions | null | undefined")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "ProgressCallback | null")] on_progress: Option<js_sys::Function>,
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
#[wasm_bindgen(js_name = parseTracks, unchecked_return_type = "ParsedTracks")]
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
#[wasm_bindgen(js_name = parseTruth, unchecked_return_type = "TruthPose[]")]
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
#[wasm_bindgen(js_name = parsePoints, unchecked_return_type = "PointRow[]")]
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
#[wasm_bindgen(js_name = parseConfig, unchecked_return_type = "ParsedConfig")]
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

/// The 95 % two-sided band `[χ²₀.₀₂₅(dof), χ²₀.₉₇₅(dof)]` of a χ² variable.
#[wasm_bindgen(js_name = chi2Band)]
pub fn chi2_band(dof: usize) -> Result<Vec<f64>, JsError> {
    if dof == 0 {
        return Err(JsError::new("chi2Band needs dof ≥ 1"));
    }
    let (low, high) = run::stats::chi2_band(dof);
    Ok(vec![low, high])
}

/// The `"filter"` section's fields, in order: `{key, label, unit, hint, kind, nullable, default,
/// suggest, min, max, minExclusive, maxExclusive, basic, fields}` (one definition in
/// [`crate::spec::filter`]; the page's parameter panel is built from it).
#[wasm_bindgen(js_name = filterSchema, unchecked_return_type = "FieldSchema[]")]
pub fn filter_schema() -> Result<JsValue, JsError> {
    to_js(&crate::spec::FilterSpec::schema())
}

/// The `"filter"` section a config (or scene) file amounts to, every field given: its own
/// fields over the defaults, the frame rate from its trajectory unless it sets one (snake_case
/// keys: it is the file format). Errors name `name` and the key.
#[wasm_bindgen(js_name = effectiveFilter, unchecked_return_type = "FilterSection")]
pub fn effective_filter(json: &str, name: &str) -> Result<JsValue, JsError> {
    let c = Config::from_json(json).map_err(|e| JsError::new(&format!("{name}: {e}")))?;
    to_js(&c.filter.to_section())
}

/// The simulated noise and corruption of a scene file as the simulator reads them (its points are
/// not built, so this is cheap for any scene), every value given (its defaults where the file is
/// silent): `{noise: {pixel_std, seed}, corruption: {outlier_fraction, outlier_seed,
/// dropout_fraction, dropout_seed, swap_count, swap_max_distance, swap_seed}}`, the keys of
/// [`scene_schema`]'s groups. Errors name `name` and the key.
#[wasm_bindgen(js_name = sceneNoise, unchecked_return_type = "SceneNoise")]
pub fn scene_noise(json: &str, name: &str) -> Result<JsValue, JsError> {
    let located = |e: crate::json::SpecError| JsError::new(&format!("{name}: {e}"));
    let spec: crate::spec::SceneSpec = crate::json::parse_json(json).map_err(located)?;
    to_js(&crate::scene::noise_and_corruption_groups(&spec).map_err(located)?)
}

/// The scene's camera, simulated noise and simulated corruption as parameter groups: `{camera,
/// noise, corruption}`, each a list of `{key, label, unit, hint, kind, default, min, max,
/// minExclusive, maxExclusive, basic}` as [`filter_schema`]'s (one definition in
/// [`crate::spec::scene_fields`]; the page's Camera and Simulated panels are built from it).
#[wasm_bindgen(js_name = sceneSchema, unchecked_return_type = "SceneSchema")]
pub fn scene_schema() -> Result<JsValue, JsError> {
    to_js(&crate::spec::scene_fields::scene_schema())
}

/// A scene file around a recorded camera path (`monoslam scene --trajectory`): `tum` the TUM
/// text, `cameraJson` the camera object (or a config or scene with one; the CLI's default camera
/// when `null`), `options` `{start?, frames?, points?, seed?, pixelStd?}`. Returns `{scene (the
/// JSON text), frames, fps, points, medianVisible, irregularSteps}`. Errors name `name`.
#[wasm_bindgen(js_name = sceneFromTrajectory, unchecked_return_type = "TrajectoryScene")]
pub fn scene_from_trajectory_js(
    tum: &str,
    name: &str,
    #[wasm_bindgen(unchecked_optional_param_type = "string | null")] camera_json: Option<String>,
    #[wasm_bindgen(unchecked_optional_param_type = "TrajectorySceneOptions | null")] options: JsValue,
) -> Result<JsValue, JsError> {
    #[derive(Default, Deserialize)]
    #[serde(rename_all = "camelCase", deny_unknown_fields)]
    struct Options {
        start: Option<usize>,
        frames: Option<usize>,
        points: Option<usize>,
        seed: Option<u64>,
        pixel_std: Option<f64>,
    }
    #[derive(Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Out {
        scene: String,
        frames: usize,
        fps: f64,
        points: usize,
        median_visible: usize,
        irregular_steps: usize,
    }
    let o: Options = if options.is_undefined() || options.is_null() {
        Options::default()
    } else {
        serde_wasm_bindgen::from_value(options).map_err(|e| JsError::new(&format!("options: {e}")))?
    };
    let (scene, info) = js(self::core::scene_from_trajectory(
        tum,
        name,
        camera_json.as_deref(),
        &crate::scene::TrajectoryScene {
            start: o.start.unwrap_or(0),
            frames: o.frames,
            points: o.points,
            seed: o.seed.unwrap_or(0),
            pixel_std: o.pixel_std.unwrap_or(1.0),
        },
    ))?;
    to_js(&Out {
        scene,
        frames: info.frames,
        fps: info.fps,
        points: info.points,
        median_visible: info.median_visible,
        irregular_steps: info.irregular_steps,
    })
}
