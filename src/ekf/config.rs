//! The filter's parameters and the config file (`{"camera": …, "filter": …, "tracker": …}`).
//!
//! Every field of `"filter"` is optional; SI units, per second (Δt = 1 / fps). A scene file with a
//! `"filter"` section serves as a config too: its `camera` is used, and its trajectory's `fps`
//! unless the filter gives one. Unknown keys are errors, as in the scene file.

use crate::geometry::Camera;
use crate::json::{SpecError, parse_json, positive};
#[allow(unused_imports)]
use crate::prelude::*;
pub use crate::spec::filter::{
    FilterConfig, FilterSpec, Initialization, Linearization, RansacConfig, RansacSpec, parse_filter_spec,
};
use crate::spec::{CameraSpec, DEFAULT_FPS, SceneSpec, TrackerConfig, TrackerSpec};
use serde::Deserialize;

/// A config: the camera and the filter's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The camera (intrinsics and distortion) the tracks come from.
    pub camera: Camera,
    /// The filter's parameters.
    pub filter: FilterConfig,
    /// The feature tracker's parameters (`monoslam track`), the defaults when the file has no
    /// `"tracker"` section (a scene file never has one).
    pub tracker: TrackerConfig,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigSpec {
    camera: CameraSpec,
    #[serde(default)]
    filter: FilterSpec,
    #[serde(default)]
    tracker: TrackerSpec,
}

impl Config {
    /// Parses a config file, or a scene file (recognised by its `"trajectory"` key) with an
    /// optional `"filter"` section.
    pub fn from_json(text: &str) -> Result<Config, SpecError> {
        Config::from_json_with(text, &FilterSpec::default())
    }

    /// As [`Config::from_json`], with the fields of `overrides` replacing those of the file's
    /// `"filter"` section.
    pub fn from_json_with(text: &str, overrides: &FilterSpec) -> Result<Config, SpecError> {
        let value: serde_json::Value = parse_json(text)?;
        let is_scene = value.as_object().is_some_and(|o| o.contains_key("trajectory"));
        let (camera, filter, tracker, fps) = if is_scene {
            let scene: SceneSpec = parse_json(text)?;
            let fps = positive("trajectory.fps", scene.trajectory.fps.unwrap_or(DEFAULT_FPS))?;
            (scene.camera, scene.filter.unwrap_or_default(), TrackerSpec::default(), fps)
        } else {
            let spec: ConfigSpec = parse_json(text)?;
            (spec.camera, spec.filter, spec.tracker, DEFAULT_FPS)
        };
        Ok(Config {
            camera: camera.build("camera")?,
            filter: filter.overridden_by(overrides).build(fps)?,
            tracker: tracker.build()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    const CAMERA: &str = r#""camera": {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240}"#;

    #[test]
    fn every_filter_field_is_optional() {
        let c = Config::from_json(&format!("{{{CAMERA}}}")).unwrap();
        assert_eq!(c.filter, FilterConfig::default());
        let c = Config::from_json(&format!("{{{CAMERA}, \"filter\": {{}}}}")).unwrap();
        assert_eq!(c.filter, FilterConfig::default());
    }

    #[test]
    fn fields_are_read_and_null_disables_limits() {
        let text = format!(
            r#"{{{CAMERA}, "filter": {{"fps": 25, "initial_position": [1, 2, 3], "linear_accel_std": 0.5,
                "gate_chi2": null, "max_features": null, "target_measured": 40, "max_missed": 3}}}}"#
        );
        let f = Config::from_json(&text).unwrap().filter;
        assert_eq!(f.fps, 25.0);
        assert_eq!(f.initial_position, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(f.linear_accel_std, 0.5);
        assert_eq!(f.gate_chi2, None);
        assert_eq!(f.max_features, None);
        assert_eq!(f.target_measured, Some(40));
        assert_eq!(f.max_missed, 3);
    }

    #[test]
    fn errors_name_the_key() {
        let cases = [
            (r#""filter": {"pixel_sdt": 1}"#, "filter.pixel_sdt"),
            (r#""filter": {"pixel_std": 0}"#, "filter.pixel_std"),
            (r#""filter": {"initial_rotation": [2, 0, 0, 0]}"#, "filter.initial_rotation"),
            (r#""filter": {"max_features": 0}"#, "filter.max_features"),
            (r#""filter": {"fps": -30}"#, "filter.fps"),
            (r#""filter": {"initial_velocity": [1, 2]}"#, "filter.initial_velocity"),
            (r#""trajectroy": {}"#, "trajectroy"),
            (r#""tracker": {"window": 20}"#, "tracker.window"),
            (r#""tracker": {"windw": 21}"#, "tracker.windw"),
        ];
        for (extra, key) in cases {
            let e = Config::from_json(&format!("{{{CAMERA}, {extra}}}")).unwrap_err();
            assert_eq!(e.key, key, "{e}");
        }
    }

    #[test]
    fn a_filter_file_overrides_the_config_field_by_field() {
        let text = format!(r#"{{{CAMERA}, "filter": {{"fps": 25, "pixel_std": 2}}}}"#);
        let over = parse_filter_spec(r#"{"pixel_std": 0.5, "gate_chi2": null}"#).unwrap();
        let f = Config::from_json_with(&text, &over).unwrap().filter;
        assert_eq!((f.fps, f.pixel_std, f.gate_chi2), (25.0, 0.5, None));
        let wrapped = parse_filter_spec(r#"{"filter": {"pixel_std": 0.5}}"#).unwrap();
        assert_eq!(wrapped.pixel_std, Some(0.5));
        let e = parse_filter_spec(r#"{"pixel_stdd": 0.5}"#).unwrap_err();
        assert_eq!(e.key, "pixel_stdd");
    }

    #[test]
    fn ransac_is_on_unless_null_and_takes_its_defaults() {
        let base = |extra: &str| Config::from_json(&format!(r#"{{{CAMERA}, "filter": {{"pixel_std": 0.8{extra}}}}}"#));
        assert_eq!(base("").unwrap().filter.ransac, Some(RansacConfig::default()));
        assert_eq!(base(r#", "ransac": null"#).unwrap().filter.ransac, None);
        let r = base(r#", "ransac": {}"#).unwrap().filter.ransac.unwrap();
        // The default threshold is 2σ of the measurement noise.
        assert_eq!(r.threshold_px(0.8), 1.6);
        assert_eq!((r.probability, r.max_hypotheses), (0.99, 1000));
        let r = base(r#", "ransac": {"threshold": 3}"#).unwrap().filter.ransac.unwrap();
        assert_eq!(r.threshold_px(0.8), 3.0);
        assert_eq!(base(r#", "ransac": {"probability": 1}"#).unwrap_err().key, "filter.ransac.probability");
        assert_eq!(base(r#", "ransac": {"treshold": 1}"#).unwrap_err().key, "filter.ransac.treshold");
    }

    #[test]
    fn a_scene_file_serves_as_a_config() {
        let scene = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/data/builtin/room.json")).unwrap();
        let c = Config::from_json(&scene).unwrap();
        assert_eq!(c.camera.fx, 500.0);
        assert_eq!(c.filter.fps, 30.0);
    }
}
