//! Experiments driven run by run from JS (e.g. one Web Worker per core), and their statistics.

use super::{performance_now, to_js};
use serde::Serialize;
use std::collections::BTreeMap;
use wasm_bindgen::prelude::*;

/// An experiment (as `monoslam sweep` reads it) whose runs JS drives one by one, e.g. spread over
/// Web Workers. The page cannot read paths: the texts of the files it refers to
/// ([`experiment_files`]) come with it, keyed by the path as written.
#[wasm_bindgen(js_name = Experiment)]
pub struct ExperimentJs {
    inner: crate::experiment::Experiment,
    plan: Vec<crate::experiment::RunSpec>,
}

#[wasm_bindgen(js_class = Experiment)]
impl ExperimentJs {
    /// Parses an experiment file; `files` (optional) is `{path: text}` for its `{"file": path}`
    /// references. Errors name the key (and the run), and a file that was not given.
    #[wasm_bindgen(constructor)]
    pub fn new(
        json: &str,
        #[wasm_bindgen(unchecked_optional_param_type = "Record<string, string> | null")] files: JsValue,
    ) -> Result<ExperimentJs, JsError> {
        let files: BTreeMap<String, String> = if files.is_undefined() || files.is_null() {
            BTreeMap::new()
        } else {
            serde_wasm_bindgen::from_value(files).map_err(|e| JsError::new(&format!("experiment files: {e}")))?
        };
        let mut load = |p: &str| {
            files.get(p).cloned().ok_or_else(|| format!("the page needs the file `{p}`: give it with the experiment"))
        };
        let inner = crate::experiment::Experiment::from_json(json, &mut load)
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

    /// The sweep's points, in run order: for each, its values of [`Self::parameters`] (JSON).
    #[wasm_bindgen(unchecked_return_type = "JsonValue[][]")]
    pub fn points(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.points)
    }

    /// The sweep's points as text, in run order: for each, its values of [`Self::parameters`]
    /// as the run labels and the CLI's tables write them (a number as written, a `{"file": path}`
    /// as its path, else the JSON), for the page's labels.
    #[wasm_bindgen(js_name = pointTexts, unchecked_return_type = "string[][]")]
    pub fn point_texts(&self) -> Vec<js_sys::Array> {
        self.inner
            .points
            .iter()
            .map(|p| p.iter().map(|v| JsValue::from(crate::experiment::value_text(v))).collect())
            .collect()
    }

    /// The seeds every point is run with, in run order (`null` for real tracks: no seed).
    #[wasm_bindgen(unchecked_return_type = "(number | null)[]")]
    pub fn seeds(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.seeds)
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
    #[wasm_bindgen(unchecked_return_type = "ExperimentRun")]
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

/// The paths of an experiment's `{"file": path}` references, each once, in the order written:
/// the files to fetch or ask for before `new Experiment(json, files)`.
#[wasm_bindgen(js_name = experimentFiles)]
pub fn experiment_files(json: &str) -> Result<Vec<String>, JsError> {
    crate::experiment::file_references(json).map_err(|e| JsError::new(&format!("experiment: {e}")))
}

/// The fields of one line of an experiment's tidy CSV (the header or a run's row), as the CLI
/// reads its runs' rows back (`"…"` quotes a field, `""` a quote inside it); a malformed line is
/// an error that says what is wrong.
#[wasm_bindgen(js_name = csvFields)]
pub fn csv_fields(line: &str) -> Result<Vec<String>, JsError> {
    crate::experiment::split_csv_line(line).map_err(|e| JsError::new(&format!("a CSV line: {e}")))
}

/// Mean and 5–95 % band over runs of a per-frame column (any of the per-frame CSV's, e.g.
/// `position_error`, `reprojection_rms`, `nees`, `scale_std`, or `nis_per_dof`) from their
/// per-frame CSVs: `{frames, mean, low, high}`.
#[wasm_bindgen(js_name = experimentBand, unchecked_return_type = "Band")]
pub fn experiment_band(frames_csvs: Vec<String>, column: &str) -> Result<JsValue, JsError> {
    use crate::experiment::{band, frame_value, parse_frames_csv};
    use crate::run::FrameReport;
    let runs: Vec<Vec<FrameReport>> = frames_csvs
        .iter()
        .map(|t| parse_frames_csv(t))
        .collect::<Result<_, _>>()
        .map_err(|e| JsError::new(&format!("per-frame CSV: {e}")))?;
    let refs: Vec<&[FrameReport]> = runs.iter().map(Vec::as_slice).collect();
    let Some(value) = frame_value(column) else {
        let names: Vec<&str> = crate::run::frames_csv::FRAME_COLUMNS.iter().map(|c| c.name).collect();
        return Err(JsError::new(&format!("no per-frame column `{column}` ({}, nis_per_dof)", names.join(", "))));
    };
    let b = band(&refs, &|f| value.of(f));
    #[derive(Serialize)]
    struct B {
        frames: Vec<u32>,
        mean: Vec<f64>,
        low: Vec<f64>,
        high: Vec<f64>,
    }
    to_js(&B { frames: b.frames, mean: b.mean, low: b.low, high: b.high })
}

/// The 95 % band of a NEES averaged over the runs (the ANEES) and the share of frames inside it,
/// from the runs' per-frame CSVs (`experiment::anees_in_band_of`; for the position's, the sweep's
/// "ANEES in band"): `{runs, dof, low, high, frames, inside, share}`, `null` when no frame has a
/// NEES of every run (no truth) or there are no runs. `column`: `nees` (the position's, when
/// left out), `nees_orientation` or `nees_pose`.
#[wasm_bindgen(js_name = experimentAneesInBand, unchecked_return_type = "AneesInBand | null")]
pub fn experiment_anees_in_band(frames_csvs: Vec<String>, column: Option<String>) -> Result<JsValue, JsError> {
    use crate::experiment::{anees_in_band_of, frame_value, parse_frames_csv};
    use crate::run::frames_csv::nees_dof;
    let column = column.as_deref().unwrap_or("nees");
    let (Some(value), Some(dof)) = (frame_value(column), nees_dof(column)) else {
        return Err(JsError::new(&format!("`{column}` is not a NEES column (nees, nees_orientation, nees_pose)")));
    };
    let runs: Vec<Vec<crate::run::FrameReport>> = frames_csvs
        .iter()
        .map(|t| parse_frames_csv(t))
        .collect::<Result<_, _>>()
        .map_err(|e| JsError::new(&format!("per-frame CSV: {e}")))?;
    to_js(&anees_in_band_of(&runs, &|f| value.of(f), dof))
}

/// The mean and the 5 % and 95 % quantiles of some values (`{mean, low, high, n}`), as the
/// sweep's summary computes them; `null` for none. Non-finite values are left out.
#[wasm_bindgen(unchecked_return_type = "Spread | null")]
pub fn spread(values: Vec<f64>) -> Result<JsValue, JsError> {
    let finite: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
    to_js(&crate::run::stats::spread(&finite))
}

/// The Sim(3) ATE as a percentage of the path length (`experiment::ate_percent`); `undefined`
/// without either or for a path of no length.
#[wasm_bindgen(js_name = atePercent)]
pub fn ate_percent(ate_rmse_sim3: Option<f64>, trajectory_length: Option<f64>) -> Option<f64> {
    crate::experiment::ate_percent(ate_rmse_sim3, trajectory_length)
}
