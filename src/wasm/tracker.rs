//! `Tracker`: the feature tracker for JS (the page's camera, from a Worker): grey or RGBA frames
//! in, this frame's tracks out, and the track file of everything so far.

use super::dataset::FrameClockJs;
use super::to_js;
use crate::ekf::Config;
use crate::spec::{TrackerConfig, parse_tracker_spec};
use crate::tracker::{Tracker, TrackerError};
use crate::tracks::{Observation, write_tracks};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// The tracker a JS caller asks for: `config_json` is a config file (its camera, which must be
/// `width × height`, and its `"tracker"` section), a `"tracker"` section (bare or under
/// `"tracker"`), or empty for the defaults.
pub fn tracker_from(config_json: Option<&str>, width: u32, height: u32) -> Result<Tracker, String> {
    let text = config_json.map(str::trim).filter(|t| !t.is_empty());
    let (config, camera) = match text {
        None => (TrackerConfig::default(), None),
        Some(t) => {
            let value: serde_json::Value = crate::json::parse_json(t).map_err(|e| format!("config: {e}"))?;
            if value.get("camera").is_some() {
                let c = Config::from_json(t).map_err(|e| format!("config: {e}"))?;
                (c.tracker, Some(c.camera))
            } else {
                let spec = parse_tracker_spec(t).map_err(|e| format!("tracker: {e}"))?;
                (spec.build().map_err(|e| format!("config: {e}"))?, None)
            }
        }
    };
    Tracker::new(config, width, height, camera).map_err(|e| e.to_string())
}

/// One frame's tracks, for JS.
#[derive(Serialize)]
struct FrameJs {
    frame: u32,
    ids: Vec<u32>,
    u: Vec<f64>,
    v: Vec<f64>,
}

fn frame_js(frame: u32, obs: &[Observation]) -> FrameJs {
    FrameJs {
        frame,
        ids: obs.iter().map(|o| o.feature).collect(),
        u: obs.iter().map(|o| o.u).collect(),
        v: obs.iter().map(|o| o.v).collect(),
    }
}

/// The feature tracker ([`crate::tracker`]) for JS.
#[wasm_bindgen(js_name = Tracker)]
pub struct TrackerJs {
    inner: Tracker,
}

fn js_err(e: TrackerError) -> JsError {
    JsError::new(&e.to_string())
}

#[wasm_bindgen(js_class = Tracker)]
impl TrackerJs {
    /// `new Tracker(configJson, width, height)`: see [`tracker_from`] (`configJson` may be
    /// `null`, `undefined` or `""` for the defaults).
    #[wasm_bindgen(constructor)]
    pub fn new(config_json: Option<String>, width: u32, height: u32) -> Result<TrackerJs, JsError> {
        tracker_from(config_json.as_deref(), width, height)
            .map(|inner| TrackerJs { inner })
            .map_err(|e| JsError::new(&e))
    }

    /// Tracks the next frame, `width × height` grey bytes (a `Uint8Array`): `{frame, ids, u, v}`,
    /// this frame's tracks by id (distorted pixels, as the track file).
    #[wasm_bindgen(unchecked_return_type = "TrackedFrame")]
    pub fn track(&mut self, gray: &[u8]) -> Result<JsValue, JsError> {
        let frame = self.inner.frames();
        let obs = self.inner.track(gray).map_err(js_err)?;
        to_js(&frame_js(frame, obs))
    }

    /// As `track`, from RGBA bytes (a canvas's `ImageData.data`), grey = (77 R + 150 G + 29 B + 128) / 256.
    #[wasm_bindgen(js_name = trackRgba, unchecked_return_type = "TrackedFrame")]
    pub fn track_rgba(&mut self, rgba: &[u8]) -> Result<JsValue, JsError> {
        let frame = self.inner.frames();
        let obs = self.inner.track_rgba(rgba).map_err(js_err)?;
        to_js(&frame_js(frame, obs))
    }

    /// The track file of every frame so far (the text `monoslam track` writes).
    #[wasm_bindgen(js_name = tracksText)]
    pub fn tracks_text(&self) -> String {
        write_tracks(&self.inner.tracks())
    }

    /// As `tracksText`, image `k` numbered as a dataset's `FrameClock` numbers it (a dropped image
    /// is a gap): what `monoslam track DIR` writes for a dataset folder.
    #[wasm_bindgen(js_name = tracksTextAt)]
    pub fn tracks_text_at(&self, clock: &FrameClockJs) -> Result<String, JsError> {
        let tracks = clock.inner.renumber(&self.inner.tracks()).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(write_tracks(&tracks))
    }

    /// Frames tracked so far.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> u32 {
        self.inner.frames()
    }

    /// `{frames, started, followed, lostForwardBackward, lostLowTexture, lostOutOrDiverged, lostGate}`.
    #[wasm_bindgen(unchecked_return_type = "TrackerStats")]
    pub fn stats(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct StatsJs {
            frames: u32,
            started: u64,
            followed: u64,
            lost_forward_backward: u64,
            lost_low_texture: u64,
            lost_out_or_diverged: u64,
            lost_gate: u64,
            lost_dissimilar: u64,
        }
        let s = self.inner.stats();
        to_js(&StatsJs {
            frames: s.frames,
            started: s.started,
            followed: s.followed,
            lost_forward_backward: s.lost_forward_backward,
            lost_low_texture: s.lost_low_texture,
            lost_out_or_diverged: s.lost_out_or_diverged,
            lost_gate: s.lost_gate,
            lost_dissimilar: s.lost_dissimilar,
        })
    }
}

/// The `"tracker"` section's fields, as [`super::filter_schema`] gives the filter's.
#[wasm_bindgen(js_name = trackerSchema, unchecked_return_type = "FieldSchema[]")]
pub fn tracker_schema() -> Result<JsValue, JsError> {
    to_js(&crate::spec::TrackerSpec::schema())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_config_may_be_a_config_file_a_section_or_nothing() {
        assert_eq!(tracker_from(None, 64, 48).unwrap().config(), &TrackerConfig::default());
        assert_eq!(tracker_from(Some("  "), 64, 48).unwrap().config(), &TrackerConfig::default());
        assert_eq!(tracker_from(Some(r#"{"window": 15}"#), 64, 48).unwrap().config().window, 15);
        assert_eq!(tracker_from(Some(r#"{"tracker": {"levels": 2}}"#), 64, 48).unwrap().config().levels, 2);
        let file = r#"{"camera": {"width": 64, "height": 48, "fx": 50, "fy": 50, "cx": 32, "cy": 24},
                       "tracker": {"gate_undistorted": 5}}"#;
        assert_eq!(tracker_from(Some(file), 64, 48).unwrap().config().gate_undistorted, Some(5.0));
        assert!(tracker_from(Some(file), 640, 480).unwrap_err().contains("the camera's images are 64×48"));
        assert!(tracker_from(Some(r#"{"window": 4}"#), 64, 48).unwrap_err().contains("tracker.window"));
        assert!(tracker_from(Some("{"), 64, 48).is_err());
        assert!(tracker_from(None, 0, 48).is_err());
    }
}

/// Whether the tracker takes `width × height` frames (at most [`crate::tracker::MAX_SIDE`] a
/// side and [`crate::tracker::MAX_PIXELS`] in all): nothing, or a JS `Error` saying why, as
/// `monoslam track` words it. The page checks a source's frames with it before it tracks them.
#[wasm_bindgen(js_name = checkFrameSize)]
pub fn check_frame_size(width: u32, height: u32) -> Result<(), JsError> {
    crate::tracker::check_size(width, height).map_err(|e| JsError::new(&e.to_string()))
}
