//! The filter from JS: the low-level `Slam` and the page's engine, `Runner`.

use super::core::runner_from;
use super::core::{config_from, truth_from};
use super::{TrackSet, js, options_from, to_js};
use crate::ekf;
use crate::run;
use crate::tracks::Observation;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

/// One observation as JS passes it to `step`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObservationJs {
    feature: u32,
    u: f64,
    v: f64,
}

/// The observations of `frame` from a JS array of `{feature, u, v}`.
fn observations_from(frame: u32, js: JsValue) -> Result<Vec<Observation>, JsError> {
    let obs: Vec<ObservationJs> =
        serde_wasm_bindgen::from_value(js).map_err(|e| JsError::new(&format!("observations: {e}")))?;
    Ok(obs.into_iter().map(|o| Observation { frame, feature: o.feature, u: o.u, v: o.v }).collect())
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
    pub fn new(
        config_json: &str,
        #[wasm_bindgen(unchecked_optional_param_type = "RunOptions | null")] options: JsValue,
    ) -> Result<Slam, JsError> {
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
    #[wasm_bindgen(unchecked_return_type = "FrameEstimate")]
    pub fn step(
        &mut self,
        frame: u32,
        #[wasm_bindgen(unchecked_param_type = "Observation[]")] observations: JsValue,
    ) -> Result<JsValue, JsError> {
        let obs = observations_from(frame, observations)?;
        let estimate = self.inner.step(frame, &obs).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&estimate)
    }

    /// Processes the `index`-th frame of a `TrackSet` (no copy of its observations through JS).
    #[wasm_bindgen(js_name = stepTracks, unchecked_return_type = "FrameEstimate")]
    pub fn step_tracks(&mut self, set: &TrackSet, index: usize) -> Result<JsValue, JsError> {
        let frame = set.frame_number(index)?;
        let obs = set.slice(index)?;
        let estimate = self.inner.step(frame, obs).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&estimate)
    }

    /// The map: every feature of the state in XYZ with its covariance.
    #[wasm_bindgen(unchecked_return_type = "MapPoint[]")]
    pub fn map(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.map())
    }

    /// Features deleted so far, at their last estimate.
    #[wasm_bindgen(unchecked_return_type = "MapPoint[]")]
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
    #[wasm_bindgen(unchecked_return_type = "StateFeature[]")]
    pub fn features(&self) -> Result<JsValue, JsError> {
        to_js(&feature_list(self.inner.state()))
    }
}

/// A feature of the state as it crosses to JS.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct FeatureEntry {
    id: u32,
    kind: ekf::Parametrization,
    offset: usize,
    first_frame: u32,
    last_measured: u32,
}

fn feature_list(state: &ekf::state::State) -> Vec<FeatureEntry> {
    state
        .features()
        .iter()
        .map(|f| FeatureEntry {
            id: f.id,
            kind: f.kind,
            offset: f.offset,
            first_frame: f.first_frame,
            last_measured: f.last_measured,
        })
        .collect()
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
    pub fn new(
        config_json: &str,
        #[wasm_bindgen(unchecked_optional_param_type = "RunOptions | null")] options: JsValue,
    ) -> Result<RunnerJs, JsError> {
        let options = options_from(options)?;
        Ok(RunnerJs { inner: js(runner_from(config_json, &options))? })
    }

    /// Steps one frame of `{feature, u, v}` observations: `{estimate, row, retired}`.
    #[wasm_bindgen(unchecked_return_type = "Step")]
    pub fn step(
        &mut self,
        frame: u32,
        #[wasm_bindgen(unchecked_param_type = "Observation[]")] observations: JsValue,
    ) -> Result<JsValue, JsError> {
        let obs = observations_from(frame, observations)?;
        let step = self.inner.step(frame, &obs).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&step)
    }

    /// Steps the `index`-th frame of a `TrackSet`: `{estimate, row, retired}`.
    #[wasm_bindgen(js_name = stepTracks, unchecked_return_type = "Step")]
    pub fn step_tracks(&mut self, set: &TrackSet, index: usize) -> Result<JsValue, JsError> {
        let frame = set.frame_number(index)?;
        let step = self.inner.step(frame, set.slice(index)?).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&step)
    }

    /// [`RunnerJs::step_tracks`] with the step's stages (`Runner::step_traced`): `{estimate, row,
    /// retired, trace}`, `trace` = `{frame, stages: [{camera, map, detail: {stage, …}}]}` (see
    /// `monoslam::ekf::trace`); the same step, bit for bit, as an untraced one.
    #[wasm_bindgen(js_name = stepTracksTraced, unchecked_return_type = "TracedStep")]
    pub fn step_tracks_traced(&mut self, set: &TrackSet, index: usize) -> Result<JsValue, JsError> {
        let frame = set.frame_number(index)?;
        let (step, trace) =
            self.inner.step_traced(frame, set.slice(index)?).map_err(|e| JsError::new(&e.to_string()))?;
        to_js(&Traced { step, trace })
    }

    /// The state's layout after the last step: `{dim, features: [{id, kind, offset, firstFrame,
    /// lastMeasured}]}` (the camera's 13 entries first: r, q, v, ω; then 6 per inverse-depth
    /// feature, 3 per XYZ one, at their offsets).
    #[wasm_bindgen(js_name = stateLayout, unchecked_return_type = "StateLayout")]
    pub fn state_layout(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct Layout {
            dim: usize,
            features: Vec<FeatureEntry>,
        }
        let state = self.inner.slam().state();
        to_js(&Layout { dim: state.dim(), features: feature_list(state) })
    }

    /// The covariance's correlations after the last step, `|Pᵢⱼ| / √(Pᵢᵢ Pⱼⱼ)`, row-major n×n
    /// (`State::correlations`).
    #[wasm_bindgen(js_name = correlations)]
    pub fn correlations(&self) -> Vec<f32> {
        self.inner.slam().state().correlations()
    }

    /// The run so far in numbers (`LiveSummary`, camelCase).
    #[wasm_bindgen(unchecked_return_type = "LiveSummary")]
    pub fn summary(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.summary())
    }

    /// The health of the run so far: the report's `health` section (its file's snake_case keys:
    /// `blind_frames`, `rejected_share`, `recovery_frames`, `trusted`, `warnings: [{kind, frames,
    /// message}]`). O(frames): call it now and then.
    #[wasm_bindgen(unchecked_return_type = "Health")]
    pub fn health(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.health())
    }

    /// The estimate's metric scale against the truth at the last frame stepped (the report
    /// line's `scale`: the distance from the start, estimated over true), or undefined (no truth,
    /// at the start).
    #[wasm_bindgen(getter, js_name = lastScale)]
    pub fn last_scale(&self) -> Option<f64> {
        self.inner.per_frame().last().and_then(|f| f.scale)
    }

    /// The scale so far, as the report's metrics give it: `{scale, scaleStd, in2sigma}` (the
    /// last frame's scale and the filter's σ of it, the share of frames with the truth within
    /// 2σ; null without truth). O(frames): call it now and then.
    #[wasm_bindgen(js_name = scaleSoFar, unchecked_return_type = "ScaleSoFar")]
    pub fn scale_so_far(&self) -> Result<JsValue, JsError> {
        to_js(&super::core::scale_so_far(self.inner.per_frame()))
    }

    /// Frames stepped.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.inner.per_frame().len()
    }

    /// The estimated trajectory so far as a TUM file (`monoslam run --trajectory`).
    #[wasm_bindgen(js_name = trajectoryTum)]
    pub fn trajectory_tum(&self) -> String {
        crate::formats::tum::write_tum(&self.inner.trajectory())
    }

    /// The estimated trajectory so far at a dataset's own image times (`clock.timestampOf` of each
    /// frame): the TUM file `monoslam track DIR --run --trajectory` writes for a dataset folder.
    #[wasm_bindgen(js_name = trajectoryTumAt)]
    pub fn trajectory_tum_at(&self, clock: &super::dataset::FrameClockJs) -> String {
        let poses = run::trajectory_at(self.inner.per_frame(), |f| clock.inner.timestamp_of(f));
        crate::formats::tum::write_tum(&poses)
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
        run::frames_csv::frames_csv(self.inner.per_frame())
    }
}

/// A traced step as it crosses to JS: the step's fields and its trace beside them.
#[derive(Serialize)]
struct Traced {
    #[serde(flatten)]
    step: run::runner::Step,
    trace: crate::ekf::trace::StepTrace,
}
