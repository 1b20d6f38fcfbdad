//! The feature tracker from JS (the page's Camera source): frames in as RGBA or grey bytes, each
//! frame's observations out, and every track so far as a track file.

use super::core::config_from;
use super::{js, to_js};
use crate::tracker::{Tracker, TrackerStats};
use crate::tracks::write_tracks;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// One observation as `track` returns it, as `Runner.step` takes it.
#[derive(Serialize)]
struct ObservationOut {
    feature: u32,
    u: f64,
    v: f64,
}

/// The tracker's counts (camelCase).
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct StatsOut {
    frames: u32,
    started: u64,
    followed: u64,
    lost_forward_backward: u64,
    lost_low_texture: u64,
    lost_out_or_diverged: u64,
    lost_gate: u64,
}

impl From<TrackerStats> for StatsOut {
    fn from(s: TrackerStats) -> Self {
        StatsOut {
            frames: s.frames,
            started: s.started,
            followed: s.followed,
            lost_forward_backward: s.lost_forward_backward,
            lost_low_texture: s.lost_low_texture,
            lost_out_or_diverged: s.lost_out_or_diverged,
            lost_gate: s.lost_gate,
        }
    }
}

/// `monoslam track` frame by frame: Shi-Tomasi corners followed by pyramidal Lucas–Kanade.
#[wasm_bindgen(js_name = Tracker)]
pub struct TrackerJs {
    tracker: Tracker,
}

#[wasm_bindgen(js_class = Tracker)]
impl TrackerJs {
    /// A tracker for `width × height` frames with the `"tracker"` section of a config (or
    /// scene) file, its defaults where the file has none; the file's camera (when it has that
    /// size) for the undistorted-space gate.
    #[wasm_bindgen(constructor)]
    pub fn new(config_json: &str, width: u32, height: u32) -> Result<TrackerJs, JsError> {
        let config = js(config_from(config_json, None))?;
        let camera = ((config.camera.width, config.camera.height) == (width, height)).then_some(config.camera);
        let tracker = Tracker::new(config.tracker, width, height, camera).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(TrackerJs { tracker })
    }

    /// Tracks the next frame from RGBA bytes (a canvas's `ImageData`: 4 per pixel, row by row),
    /// made grey as `monoslam track` does; its observations `[{feature, u, v}]` (pixels).
    #[wasm_bindgen(js_name = trackRgba)]
    pub fn track_rgba(&mut self, rgba: &[u8]) -> Result<JsValue, JsError> {
        let obs = self.tracker.track_rgba(rgba).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&obs.iter().map(|o| ObservationOut { feature: o.feature, u: o.u, v: o.v }).collect::<Vec<_>>())
    }

    /// As `trackRgba`, from grey bytes (1 per pixel).
    pub fn track(&mut self, gray: &[u8]) -> Result<JsValue, JsError> {
        let obs = self.tracker.track(gray).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&obs.iter().map(|o| ObservationOut { feature: o.feature, u: o.u, v: o.v }).collect::<Vec<_>>())
    }

    /// Every track so far as a track file (`frame feature dim value`), as `monoslam track` writes.
    #[wasm_bindgen(js_name = tracksText)]
    pub fn tracks_text(&self) -> String {
        write_tracks(&self.tracker.tracks())
    }

    /// Frames tracked so far.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> u32 {
        self.tracker.frames()
    }

    /// `{frames, started, followed, lostForwardBackward, lostLowTexture, lostOutOrDiverged,
    /// lostGate}`.
    pub fn stats(&self) -> Result<JsValue, JsError> {
        to_js(&StatsOut::from(self.tracker.stats()))
    }
}
