//! The text outputs of a run, one writer each, used by the CLI, the sweep, the bindings and the
//! page: the trajectory (TUM), the map (`id x y z`), the report (JSON) and the per-frame CSV
//! (with its reader, for the sweep's plots).

use super::frame::FrameReport;
use super::report::{MapPoint, Report};
use crate::formats::points::{IdPoint, write_points};
use std::fmt::Write;

/// The `id x y z` file of map points; points at infinity (inverse depth ≤ 0, no position) are
/// left out and counted in a closing comment.
pub fn map_text(points: &[&MapPoint]) -> String {
    let finite: Vec<IdPoint> =
        points.iter().filter_map(|p| p.position.map(|x| IdPoint { id: p.id, position: x.into() })).collect();
    let mut text = write_points(&finite);
    let skipped = points.len() - finite.len();
    if skipped > 0 {
        let _ = writeln!(text, "# {skipped} features at infinity (inverse depth ≤ 0) are not listed");
    }
    text
}

/// The report as `monoslam run --report` writes it: pretty JSON and a newline.
pub fn report_json(report: &Report) -> String {
    serde_json::to_string_pretty(report).expect("a report serialises") + "\n"
}

/// The header line of [`frames_csv`].
pub const FRAMES_CSV_HEADER: &str =
    "frame,position_error,reprojection_rms,nis,nis_dof,nees,features_in_state,measured,rejected";

/// A per-frame CSV that cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct FramesCsvError {
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// The per-frame CSV of a run.
pub fn frames_csv(frames: &[FrameReport]) -> String {
    let mut out = format!("{FRAMES_CSV_HEADER}\n");
    for f in frames {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            f.frame,
            num(f.position_error),
            num(f.reprojection_rms),
            num(f.nis),
            f.nis_dof,
            num(f.nees),
            f.features_in_state,
            f.measured,
            f.rejected
        );
    }
    out
}

/// A number rounded to 6 significant digits in its shortest form; empty for `None` or non-finite.
pub fn num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => {
            if x == 0.0 {
                return "0".to_string();
            }
            let rounded: f64 = format!("{x:.5e}").parse().expect("a formatted number parses");
            format!("{rounded}")
        }
        _ => String::new(),
    }
}

/// One line of a run's per-frame CSV, read back.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameRow {
    /// Frame number.
    pub frame: u32,
    /// ‖r̂ − r‖.
    pub position_error: Option<f64>,
    /// Reprojection RMS, px.
    pub reprojection_rms: Option<f64>,
    /// NIS.
    pub nis: Option<f64>,
    /// Its degrees of freedom.
    pub nis_dof: usize,
    /// Position NEES.
    pub nees: Option<f64>,
    /// Features in the state.
    pub features_in_state: usize,
    /// Observations used.
    pub measured: usize,
    /// Observations rejected.
    pub rejected: usize,
}

impl FrameRow {
    /// NIS / dof, when there were measurements.
    pub fn nis_per_dof(&self) -> Option<f64> {
        self.nis.filter(|_| self.nis_dof > 0).map(|n| n / self.nis_dof as f64)
    }
}

/// Reads a per-frame CSV written by [`frames_csv`].
pub fn parse_frames_csv(text: &str) -> Result<Vec<FrameRow>, FramesCsvError> {
    let mut lines = text.lines();
    let header = lines.next().ok_or(FramesCsvError { line: 1, message: "the file is empty".into() })?;
    if header != FRAMES_CSV_HEADER {
        return Err(FramesCsvError { line: 1, message: format!("not a per-frame file (header `{header}`)") });
    }
    lines
        .enumerate()
        .map(|(i, line)| {
            let f: Vec<&str> = line.split(',').collect();
            let bad = || FramesCsvError { line: i + 2, message: format!("malformed `{line}`") };
            if f.len() != 9 {
                return Err(bad());
            }
            let opt = |s: &str| -> Result<Option<f64>, FramesCsvError> {
                if s.is_empty() { Ok(None) } else { s.parse().map(Some).map_err(|_| bad()) }
            };
            let int = |s: &str| -> Result<usize, FramesCsvError> { s.parse().map_err(|_| bad()) };
            Ok(FrameRow {
                frame: f[0].parse().map_err(|_| bad())?,
                position_error: opt(f[1])?,
                reprojection_rms: opt(f[2])?,
                nis: opt(f[3])?,
                nis_dof: int(f[4])?,
                nees: opt(f[5])?,
                features_in_state: int(f[6])?,
                measured: int(f[7])?,
                rejected: int(f[8])?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frames_csv_round_trips() {
        let f = FrameReport {
            features_in_state: 12,
            measured: 9,
            rejected: 2,
            rejected_by_gate: 1,
            rejected_by_ransac: 1,
            reprojection_rms: Some(0.8125),
            nis: Some(17.5),
            nis_dof: 18,
            nees: Some(2.25),
            ..FrameReport::blank(7)
        };
        let rows = parse_frames_csv(&frames_csv(std::slice::from_ref(&f))).unwrap();
        let r = rows[0];
        assert_eq!((r.frame, r.nis_dof, r.features_in_state, r.measured, r.rejected), (7, 18, 12, 9, 2));
        assert_eq!((r.position_error, r.reprojection_rms, r.nis, r.nees), (None, Some(0.8125), Some(17.5), Some(2.25)));
        let e = parse_frames_csv(&(frames_csv(&[f]) + "8,1,2\n")).unwrap_err();
        assert_eq!(e.line, 3, "{e}");
        assert_eq!(parse_frames_csv("").unwrap_err().line, 1);
    }

    #[test]
    fn numbers_keep_six_significant_digits() {
        assert_eq!(num(Some(0.123456789)), "0.123457");
        assert_eq!(num(Some(0.0)), "0");
        assert_eq!(num(None), "");
        assert_eq!(num(Some(f64::NAN)), "");
    }
}
