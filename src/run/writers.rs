//! The text outputs of a run, one writer each, used by the CLI, the sweep, the bindings and the
//! page: the trajectory (TUM), the map (`id x y z`) and the report (JSON); the per-frame CSV is
//! [`super::frames_csv`]'s.

use super::report::{MapPoint, Report};
use crate::formats::points::{IdPoint, write_points};
#[allow(unused_imports)]
use crate::prelude::*;
use core::fmt::Write;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_six_significant_digits() {
        assert_eq!(num(Some(0.123456789)), "0.123457");
        assert_eq!(num(Some(0.0)), "0");
        assert_eq!(num(None), "");
        assert_eq!(num(Some(f64::NAN)), "");
    }
}
