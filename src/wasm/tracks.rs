//! Track files in wasm memory: read in pieces (`TrackParser`) or at once (`TrackSet.fromText`),
//! stepped without copying them through JS.

use super::to_js;
use crate::tracks::{Observation, parse_tracks, write_tracks};
use serde::Serialize;
use wasm_bindgen::prelude::*;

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
    pub(super) tracks: crate::tracks::Tracks,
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
    #[wasm_bindgen(unchecked_return_type = "TrackSetStats")]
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
    pub(super) fn slice(&self, index: usize) -> Result<&[Observation], JsError> {
        let &(_, start) = self.starts.get(index).ok_or_else(|| JsError::new(&format!("no frame at index {index}")))?;
        let end = self.starts.get(index + 1).map_or(self.tracks.len(), |s| s.1);
        Ok(&self.tracks.observations()[start..end])
    }
}

/// `monoslam tune` over a `TrackSet` (in a Worker: it runs the filter about 18 times):
/// `{candidates: [{stage, accelStd, pixelStd, frames, meanNis, rejectedShare, blindFrames,
/// lostFrames, reprojectionRms, error, admissible, score}], chosen, expectedNis, admissible,
/// filter}` — `filter` the whole suggested `"filter"` section (the file format's snake_case keys,
/// as `monoslam tune --out` writes it), `admissible` whether the chosen candidate is. `options`:
/// `{filter?: JSON of overrides, maxFrames?: frames per run (default 600, 0 for all)}`;
/// `onProgress(done, total)` after each candidate run.
#[wasm_bindgen(js_name = tuneTracks, unchecked_return_type = "Tuning")]
pub fn tune_tracks(
    set: &TrackSet,
    config_json: &str,
    #[wasm_bindgen(unchecked_param_type = "TuneOptions | null | undefined")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "ProgressCallback | null")] on_progress: Option<js_sys::Function>,
) -> Result<JsValue, JsError> {
    #[derive(Default, serde::Deserialize)]
    #[serde(rename_all = "camelCase", deny_unknown_fields)]
    struct Options {
        filter: Option<String>,
        max_frames: Option<usize>,
    }
    let o: Options = if options.is_undefined() || options.is_null() {
        Options::default()
    } else {
        serde_wasm_bindgen::from_value(options).map_err(|e| JsError::new(&format!("options: {e}")))?
    };
    let config = super::js(super::core::config_from(config_json, o.filter.as_deref()))?;
    let mut tune_options = crate::run::tune::TuneOptions::default();
    if let Some(n) = o.max_frames {
        tune_options.max_frames = (n > 0).then_some(n);
    }
    let mut progress = |done: usize, total: usize| {
        if let Some(f) = &on_progress {
            // A throwing callback cannot stop the search; its error is ignored.
            let _ = f.call2(&JsValue::NULL, &JsValue::from(done as f64), &JsValue::from(total as f64));
        }
    };
    let t = crate::run::tune::tune(&set.tracks, &config, &tune_options, &mut progress)
        .map_err(|e| JsError::new(&e.to_string()))?;
    let mut value = serde_json::to_value(&t).map_err(|e| JsError::new(&e.to_string()))?;
    value["admissible"] = t.admissible().into();
    value["filter"] = t.filter.to_section();
    to_js(&value)
}
