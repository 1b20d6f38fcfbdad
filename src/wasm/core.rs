//! The bindings' logic in plain Rust (no `JsValue`), so that it compiles, is linted and is
//! unit-tested on the host: the JS layer in [`super`] only converts.

use crate::ekf::Config;
use crate::ekf::config::{FilterSpec, parse_filter_spec};
use crate::formats::points::{IdPoint, parse_points};
use crate::formats::tum::parse_tum;
use crate::run::{FrameReport, Runner, Truth};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Options of `runSlam`, `runSlamTracks`, the `Slam` and `Runner` constructors (camelCase keys).
#[derive(Debug, Default, Deserialize, PartialEq)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct RunJsOptions {
    /// `id x y z` text of the true points.
    pub truth_points: Option<String>,
    /// Start from the first two truth poses (`--init-from-truth`).
    #[serde(default)]
    pub init_from_truth: bool,
    /// JSON of filter fields that replace the config's (`--filter`).
    pub filter: Option<String>,
    /// TUM text of the truth (for the constructors).
    pub truth_tum: Option<String>,
    /// The first frame, for `initFromTruth` in the constructors (default: the truth's first).
    pub first_frame: Option<u32>,
}

/// The config of a config (or scene) file with the `filter` overrides applied.
pub fn config_from(config_json: &str, filter: Option<&str>) -> Result<Config, String> {
    let overrides = match filter {
        None => FilterSpec::default(),
        Some(f) => parse_filter_spec(f).map_err(|e| format!("filter: {e}"))?,
    };
    Config::from_json_with(config_json, &overrides).map_err(|e| format!("config: {e}"))
}

/// The truth of a TUM text at `fps`; errors name `name`.
pub fn truth_from(tum: &str, fps: f64, name: &str) -> Result<Truth, String> {
    let poses = parse_tum(tum).map_err(|e| e.located(name))?;
    Truth::from_tum(&poses, fps).map_err(|e| format!("{name}: {e}"))
}

/// The points of an `id x y z` text; errors name `name`.
pub fn points_from(text: &str, name: &str) -> Result<Vec<IdPoint>, String> {
    parse_points(text).map_err(|e| e.located(name))
}

/// A [`Runner`] from a config and the JS options (the truth given as text).
pub fn runner_from(config_json: &str, options: &RunJsOptions) -> Result<Runner<'static>, String> {
    let config = config_from(config_json, options.filter.as_deref())?;
    let truth = options.truth_tum.as_deref().map(|t| truth_from(t, config.filter.fps, "truth")).transpose()?;
    let points = options.truth_points.as_deref().map(|t| points_from(t, "truth points")).transpose()?;
    if options.init_from_truth && truth.is_none() {
        return Err("initFromTruth needs truthTum".to_string());
    }
    let first =
        options.first_frame.or_else(|| truth.as_ref().and_then(|t| t.poses.keys().next().copied())).unwrap_or(0);
    Runner::with(&config, truth.map(Cow::Owned), points.map(Cow::Owned), options.init_from_truth, first)
        .map_err(|e| e.to_string())
}

/// The metric scale of a run so far, as the report defines it ([`FrameReport::scale`],
/// [`FrameReport::scale_std`], the metrics' `scale_in_2sigma`), for the page (camelCase keys).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ScaleSoFar {
    /// The estimate's scale against the truth at the last frame that has it and its σ.
    pub scale: Option<f64>,
    /// The filter's own relative σ of that scale.
    pub scale_std: Option<f64>,
    /// Share of the frames with both where the true scale lies within the filter's 2σ.
    pub in_2sigma: Option<f64>,
}

/// [`ScaleSoFar`] of the report lines `per_frame`: the last frame's scale and σ, and the share
/// within 2σ (the report's `scale`, `scale_std` and `scale_in_2sigma`).
pub fn scale_so_far(per_frame: &[FrameReport]) -> ScaleSoFar {
    let last = per_frame.iter().rev().find_map(|f| Some((f.scale?, f.scale_std?)));
    let (inside, n) = per_frame
        .iter()
        .filter_map(|f| f.scale_within(2.0))
        .fold((0usize, 0usize), |(k, n), inside| (k + usize::from(inside), n + 1));
    ScaleSoFar {
        scale: last.map(|l| l.0),
        scale_std: last.map(|l| l.1),
        in_2sigma: (n > 0).then(|| inside as f64 / n as f64),
    }
}

/// A scene file (JSON text) around the TUM trajectory `tum` (errors name `name`), seen by the
/// camera of `camera_json` (a camera object, or a config or scene file with one; the default
/// camera when `None`).
pub fn scene_from_trajectory(
    tum: &str,
    name: &str,
    camera_json: Option<&str>,
    options: &crate::scene::TrajectoryScene,
) -> Result<(String, crate::scene::TrajectorySceneInfo), String> {
    let value: serde_json::Value =
        crate::json::parse_json(camera_json.unwrap_or(crate::scene::from_trajectory::DEFAULT_CAMERA))
            .map_err(|e| format!("camera: {e}"))?;
    let camera_value = value.get("camera").cloned().unwrap_or(value);
    let spec: crate::spec::CameraSpec =
        crate::json::parse_json(&camera_value.to_string()).map_err(|e| format!("camera: {e}"))?;
    let camera = spec.build("camera").map_err(|e| format!("camera: {e}"))?;
    let poses = parse_tum(tum).map_err(|e| e.located(name))?;
    let (scene, info) = crate::scene::scene_from_trajectory(&poses, &camera, &camera_value, options)
        .map_err(|e| format!("{name}: {e}"))?;
    Ok((scene.to_string(), info))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = crate::scene::BUILTIN_SCENES[0].text; // the room

    fn options(json: &str) -> RunJsOptions {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn options_are_camel_case_and_strict() {
        let o = options(r#"{"truthPoints": "1 0 0 0", "initFromTruth": true, "firstFrame": 3}"#);
        assert_eq!((o.init_from_truth, o.first_frame), (true, Some(3)));
        assert!(serde_json::from_str::<RunJsOptions>(r#"{"truth_points": ""}"#).is_err());
    }

    #[test]
    fn a_trajectory_becomes_a_scene_and_bad_ones_say_where() {
        let tum = "0 0 0 0 0 0 0 1\n0.05 0.05 0 0 0 0 0 1\n0.1 0.1 0 0 0 0 0 1\n";
        let (scene, info) = scene_from_trajectory(tum, "t.tum", None, &Default::default()).unwrap();
        assert_eq!((info.frames, info.fps), (3, 20.0));
        assert_eq!(crate::scene::Scene::from_json(&scene).unwrap().poses.len(), 3);
        let e = scene_from_trajectory("0 1 2\n", "t.tum", None, &Default::default()).unwrap_err();
        assert!(e.starts_with("t.tum:1:"), "{e}");
        let e = scene_from_trajectory(tum, "t.tum", Some(r#"{"width": 0}"#), &Default::default()).unwrap_err();
        assert!(e.starts_with("camera: "), "{e}");
    }

    #[test]
    fn errors_name_their_source() {
        assert!(config_from(SCENE, Some(r#"{"pixel_stdd": 1}"#)).unwrap_err().starts_with("filter: "));
        assert!(config_from("{}", None).unwrap_err().starts_with("config: "));
        assert_eq!(truth_from("0 1 2\n", 30.0, "truth.tum").unwrap_err().split(':').next(), Some("truth.tum"));
        assert!(points_from("1 2 x 4\n", "points.txt").unwrap_err().starts_with("points.txt:1:"));
        let e = runner_from(SCENE, &options(r#"{"initFromTruth": true}"#)).unwrap_err();
        assert_eq!(e, "initFromTruth needs truthTum");
    }

    /// The scene simulated, and a runner over it started from its truth.
    fn runner_from_the_truth() -> (crate::scene::Simulation, crate::run::Runner<'static>) {
        let scene = crate::scene::Scene::from_json(SCENE).unwrap();
        let sim = crate::scene::simulate(&scene);
        let o = RunJsOptions {
            truth_tum: Some(crate::formats::tum::write_tum(&sim.stamped_truth())),
            init_from_truth: true,
            ..RunJsOptions::default()
        };
        let runner = runner_from(SCENE, &o).unwrap();
        (sim, runner)
    }

    #[test]
    fn a_runner_from_the_options_steps_the_scene() {
        let (sim, mut runner) = runner_from_the_truth();
        let frame = sim.tracks.frames().next().unwrap();
        let step = runner.step(frame.frame, frame.observations).unwrap();
        assert_eq!(step.row.position_error, Some(0.0), "started from the truth");
        assert_eq!(runner.summary().frames, 1);
    }

    #[test]
    fn the_scale_so_far_is_the_reports() {
        let (sim, mut runner) = runner_from_the_truth();
        assert_eq!(scale_so_far(runner.per_frame()), ScaleSoFar::default());
        for frame in sim.tracks.frames().take(60) {
            runner.step(frame.frame, frame.observations).unwrap();
        }
        let s = scale_so_far(runner.per_frame());
        let m =
            runner.finish(crate::run::Timing { total_ms: 0.0, step_ms_median: 0.0, step_ms_max: 0.0 }).report.metrics;
        assert_eq!((s.scale, s.scale_std, s.in_2sigma), (m.scale, m.scale_std, m.scale_in_2sigma));
        assert!(s.scale.is_some() && s.in_2sigma.is_some());
    }
}
