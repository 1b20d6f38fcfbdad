//! The tidy CSV's columns and how a value is written in it.

use super::*;

/// The columns of the tidy CSV after the parameters (then `time_ms`).
pub const SUMMARY_COLUMNS: [&str; 18] = [
    "seed",
    "ate_rmse",
    "ate_rmse_sim3",
    "sim3_scale",
    "map_rmse_sim3",
    "reprojection_rms",
    "reprojection_rms_settled",
    "mean_nees",
    "mean_nis",
    "mean_nees_orientation",
    "mean_nees_pose",
    "scale",
    "scale_std",
    "scale_in_2sigma",
    "trajectory_length",
    "frames",
    "diverged",
    "trusted",
];

pub(super) fn value_field(v: &Value) -> String {
    if let Some(path) = file_path(v) {
        return csv_field(path);
    }
    match v {
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), |x| num(Some(x))),
        Value::String(s) => csv_field(s),
        other => csv_field(&other.to_string()),
    }
}

/// A parameter's value for a person: the path of a `{"file": path}`, else the JSON.
pub fn value_text(v: &Value) -> String {
    file_path(v).map_or_else(|| v.to_string(), str::to_string)
}

pub(super) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}
