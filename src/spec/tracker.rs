//! The `"tracker"` section: the parameters of the feature tracker ([`crate::tracker`]), declared
//! once as the filter's are (type, default, range, label, unit, hint). The defaults are those of
//! OpenCV's usual KLT set-up (21×21 window, 3 pyramid levels above full resolution, forward-backward
//! check 0.7 px), under which the reference tracks of `data/s3` were made.

use super::param::Range;
use crate::json::{SpecError, parse_json};
#[allow(unused_imports)]
use crate::prelude::*;
use serde::Deserialize;

/// The largest search window, pixels (the tracker's fixed-point kernels hold up to 127 px).
pub const MAX_WINDOW: usize = 127;
/// The most pyramid levels above full resolution.
pub const MAX_LEVELS: usize = 8;
/// The most live tracks.
pub const MAX_TRACKED_FEATURES: usize = 10_000;

crate::params! {
    /// The tracker's parameters, validated. Each default is given with its field.
    config TrackerConfig;
    /// The `"tracker"` section as written; every field optional.
    spec TrackerSpec;
    fields {
        /// Side of the square Lucas-Kanade window, pixels; odd. Default 21.
        window: usize = 21;
            range Range::between(3.0, MAX_WINDOW as f64), label "window", unit "px", basic true,
            hint "side of the square Lucas-Kanade window (odd)";
        /// Pyramid levels above full resolution (OpenCV's `maxLevel`): each doubles the motion
        /// that can be followed, about half a window at full resolution. Default 3.
        levels: usize = 3;
            range Range::between(0.0, MAX_LEVELS as f64), label "pyramid levels", unit "", basic true,
            hint "levels above full resolution (OpenCV's maxLevel); each doubles the trackable motion";
        /// Most Lucas-Kanade iterations per pyramid level (stops earlier below 0.01 px). Default 30.
        max_iterations: usize = 30;
            range Range::between(1.0, 100.0), label "iterations", unit "per level", basic false,
            hint "most Gauss-Newton iterations per pyramid level (stops below a step of 0.01 px)";
        /// At most this many live tracks; new corners are found where the grid's cells have fewer
        /// than their share. Default 150.
        max_features: usize = 150;
            range Range::between(1.0, MAX_TRACKED_FEATURES as f64), label "max features", unit "tracks", basic true,
            hint "at most this many live tracks; new corners fill the cells that have fewer than their share";
        /// Minimum distance between two corners, new or tracked, pixels. Default 10.
        min_distance: u32 = 10;
            range Range::between(0.0, 1000.0), label "min distance", unit "px", basic true,
            hint "a new corner is at least this far from every other corner and every live track";
        /// A corner's Shi-Tomasi score (the smaller eigenvalue of its structure tensor) must be at
        /// least this fraction of the frame's best. Default 0.01 (OpenCV's usual `qualityLevel`).
        quality: f64 = 0.01;
            range Range::OPEN_UNIT, label "quality", unit "of the best corner", basic true,
            hint "a corner's Shi-Tomasi score must be at least this fraction of the frame's strongest";
        /// Forward-backward check: a track is kept only if tracking its new position back to the
        /// previous frame lands within this many pixels of where it started. Default 0.7.
        fb_threshold: f64 = 0.7;
            range Range::POSITIVE, label "forward-backward threshold", unit "px", basic true,
            hint "drop a track whose position tracked back to the previous frame misses its start by more than this";
        /// Minimum-eigenvalue test: a window whose gradient matrix's smaller eigenvalue, divided by
        /// the window's area, is below this is too flat to track, (grey levels / px)². Default 0.001.
        min_eigen: f64 = 0.001;
            range Range::NON_NEGATIVE, label "min eigenvalue", unit "(grey levels/px)²", basic false,
            hint "drop a track whose window is too flat: smaller eigenvalue of its gradient matrix per window pixel";
        /// Columns of the detection grid: each cell gets `max_features / (cols × rows)` corners,
        /// counting the live tracks in it. Default 8.
        grid_cols: u32 = 8;
            range Range::between(1.0, 64.0), label "grid columns", unit "cells", basic false,
            hint "new corners are spread over a grid of cells, each with its share of max features";
        /// Rows of the detection grid. Default 6.
        grid_rows: u32 = 6;
            range Range::between(1.0, 64.0), label "grid rows", unit "cells", basic false,
            hint "rows of the detection grid";
        /// Gating in undistorted space (needs the config's camera): a track whose motion since the
        /// previous frame, in undistorted pixels, is farther than this from the median motion of
        /// the frame's tracks is dropped. `None` (the default): no gate.
        gate_undistorted: Option<f64> = None;
            range Range::POSITIVE, label "undistorted flow gate", unit "px", basic false, null "no gate", suggest 20.0,
            hint "drop a track whose undistorted motion differs from the frame's median motion by more than this";
        /// The affine check against each track's first appearance ([`crate::tracker`]): every
        /// frame the patch as first seen is aligned into the new frame under an affine warp, from
        /// Lucas-Kanade's position, and the track moves to where it lands (Lucas-Kanade's
        /// translations drift where the patch's image scales or turns); a track whose aligned
        /// patch differs from its template by more than this is dropped. The difference is Shi and
        /// Tomasi's dissimilarity: the RMS of the residual, brightness and contrast matched,
        /// divided by the template's contrast (0 identical, about 1.4 for unrelated patches).
        /// Default 0.5, a normalised cross-correlation of 0.875 with the template (the
        /// dissimilarity is √(2 (1 − NCC))). `None`: frame-to-frame Lucas-Kanade only, as OpenCV's.
        affine_dissimilarity: Option<f64> = Some(0.5);
            range Range::POSITIVE, label "affine dissimilarity", unit "of the template's contrast", basic false,
            null "frame to frame only (as OpenCV)", suggest 0.5,
            hint "align each track's first appearance into every frame (affine) and drop it when the residual exceeds this";
    }
}

impl TrackerConfig {
    /// Pixels a new corner must keep from the image's edge: half a window, so that its first
    /// window lies inside the image.
    pub fn margin(&self) -> u32 {
        (self.window / 2) as u32
    }
}

impl TrackerSpec {
    /// The validated parameters over the defaults. Errors name `tracker.{field}`.
    pub fn build(&self) -> Result<TrackerConfig, SpecError> {
        let c = self.build_over(&TrackerConfig::default(), "tracker.")?;
        if c.window % 2 == 0 {
            return Err(SpecError::new("tracker.window", format!("must be odd, found {}", c.window)));
        }
        Ok(c)
    }
}

/// Parses a tracker file: the fields of a `"tracker"` section, bare or under `"tracker"`.
pub fn parse_tracker_spec(text: &str) -> Result<TrackerSpec, SpecError> {
    let value: serde_json::Value = parse_json(text)?;
    if value.as_object().is_some_and(|o| o.len() == 1 && o.contains_key("tracker")) {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Wrapped {
            tracker: TrackerSpec,
        }
        Ok(parse_json::<Wrapped>(text)?.tracker)
    } else {
        parse_json(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schema_defaults_are_the_config_defaults_and_inside_their_ranges() {
        let schema = TrackerSpec::schema();
        let spec: TrackerSpec =
            serde_json::from_value(schema.iter().map(|f| (f.key.to_string(), f.default.clone())).collect()).unwrap();
        assert_eq!(spec.build().unwrap(), TrackerConfig::default());
        for f in &schema {
            if let Some(v) = f.default.as_f64() {
                assert!(f.range.contains(v), "{}: default {v} outside its range", f.key);
            }
            assert_eq!(f.nullable.is_some(), f.admits_null, "{}", f.key);
        }
        let keys: Vec<&str> = schema.iter().map(|f| f.key).collect();
        for k in ["window", "levels", "max_features", "min_distance", "quality", "fb_threshold"] {
            assert!(keys.contains(&k), "{k}");
        }
    }

    #[test]
    fn errors_name_the_key() {
        let cases = [
            (r#"{"window": 20}"#, "tracker.window"),
            (r#"{"window": 1}"#, "tracker.window"),
            (r#"{"quality": 1.5}"#, "tracker.quality"),
            (r#"{"fb_threshold": 0}"#, "tracker.fb_threshold"),
            (r#"{"levels": 9}"#, "tracker.levels"),
            (r#"{"grid_cols": 0}"#, "tracker.grid_cols"),
        ];
        for (text, key) in cases {
            let e = parse_tracker_spec(text).unwrap().build().unwrap_err();
            assert_eq!(e.key, key, "{e}");
        }
        assert_eq!(parse_tracker_spec(r#"{"windw": 21}"#).unwrap_err().key, "windw");
        let wrapped = parse_tracker_spec(r#"{"tracker": {"window": 15}}"#).unwrap().build().unwrap();
        assert_eq!(wrapped.window, 15);
    }
}
