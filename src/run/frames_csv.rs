//! The per-frame CSV of a run (the sweep's `runs/ID.frames.csv`, the page's download): one line
//! per [`FrameReport`], its columns declared once in [`FRAME_COLUMNS`] — the header, the writer,
//! the reader and the columns the plots may ask for all come from that table, so a new column is
//! one entry there.

use super::frame::FrameReport;
use super::writers::num;
#[allow(unused_imports)]
use crate::prelude::*;
use core::fmt::Write;

/// How a column's value is kept in a [`FrameReport`].
#[derive(Clone, Copy)]
enum Cell {
    /// A count (or the frame number): always written, as an integer.
    Count(fn(&FrameReport) -> usize, fn(&mut FrameReport, usize)),
    /// A number that may be missing (no measurement, no truth): empty when `None`.
    Number(fn(&FrameReport) -> Option<f64>, fn(&mut FrameReport, Option<f64>)),
}

/// A column of the per-frame CSV: its name in the header and where it lives in a report line.
#[derive(Clone, Copy)]
pub struct FrameColumn {
    /// The header's name, as the report's field.
    pub name: &'static str,
    cell: Cell,
}

impl FrameColumn {
    /// The column's value in `f` as a number (counts too); `None` when empty.
    pub fn value(&self, f: &FrameReport) -> Option<f64> {
        match self.cell {
            Cell::Count(get, _) => Some(get(f) as f64),
            Cell::Number(get, _) => get(f),
        }
    }

    fn text(&self, f: &FrameReport) -> String {
        match self.cell {
            Cell::Count(get, _) => get(f).to_string(),
            Cell::Number(get, _) => num(get(f)),
        }
    }

    fn read(&self, f: &mut FrameReport, text: &str) -> Result<(), ()> {
        match self.cell {
            Cell::Count(_, set) => set(f, text.parse().map_err(|_| ())?),
            Cell::Number(_, set) => set(f, if text.is_empty() { None } else { Some(text.parse().map_err(|_| ())?) }),
        }
        Ok(())
    }
}

/// The columns, in the order written. Files written before a column was added still read: a
/// column the header does not name is left empty (0 for a count).
pub const FRAME_COLUMNS: [FrameColumn; 13] = [
    FrameColumn { name: "frame", cell: Cell::Count(|f| f.frame as usize, |f, v| f.frame = v as u32) },
    FrameColumn { name: "position_error", cell: Cell::Number(|f| f.position_error, |f, v| f.position_error = v) },
    FrameColumn { name: "reprojection_rms", cell: Cell::Number(|f| f.reprojection_rms, |f, v| f.reprojection_rms = v) },
    FrameColumn { name: "nis", cell: Cell::Number(|f| f.nis, |f, v| f.nis = v) },
    FrameColumn { name: "nis_dof", cell: Cell::Count(|f| f.nis_dof, |f, v| f.nis_dof = v) },
    FrameColumn { name: "nees", cell: Cell::Number(|f| f.nees, |f, v| f.nees = v) },
    FrameColumn {
        name: "features_in_state",
        cell: Cell::Count(|f| f.features_in_state, |f, v| f.features_in_state = v),
    },
    FrameColumn { name: "measured", cell: Cell::Count(|f| f.measured, |f, v| f.measured = v) },
    FrameColumn { name: "rejected", cell: Cell::Count(|f| f.rejected, |f, v| f.rejected = v) },
    FrameColumn { name: "nees_orientation", cell: Cell::Number(|f| f.nees_orientation, |f, v| f.nees_orientation = v) },
    FrameColumn { name: "nees_pose", cell: Cell::Number(|f| f.nees_pose, |f, v| f.nees_pose = v) },
    FrameColumn { name: "scale", cell: Cell::Number(|f| f.scale, |f, v| f.scale = v) },
    FrameColumn { name: "scale_std", cell: Cell::Number(|f| f.scale_std, |f, v| f.scale_std = v) },
];

/// A value of a report line that a plot of the per-frame CSVs may ask for by name.
#[derive(Clone, Copy)]
pub enum FrameValue {
    /// A column of [`FRAME_COLUMNS`].
    Column(FrameColumn),
    /// [`FrameReport::nis_per_dof`], from two columns.
    NisPerDof,
}

impl FrameValue {
    /// Its value in `f`.
    pub fn of(&self, f: &FrameReport) -> Option<f64> {
        match self {
            FrameValue::Column(c) => c.value(f),
            FrameValue::NisPerDof => f.nis_per_dof(),
        }
    }
}

/// The value called `name`: a column of [`FRAME_COLUMNS`], or `nis_per_dof`; `None` for any
/// other name.
pub fn frame_value(name: &str) -> Option<FrameValue> {
    if name == "nis_per_dof" {
        return Some(FrameValue::NisPerDof);
    }
    FRAME_COLUMNS.iter().find(|c| c.name == name).map(|c| FrameValue::Column(*c))
}

/// The degrees of freedom of a NEES column, χ² with that many when the filter is consistent
/// (`nees` and `nees_orientation` 3, `nees_pose` 6); `None` for the other columns.
pub fn nees_dof(name: &str) -> Option<usize> {
    match name {
        "nees" | "nees_orientation" => Some(3),
        "nees_pose" => Some(6),
        _ => None,
    }
}

/// The header line of [`frames_csv`].
pub fn frames_csv_header() -> String {
    FRAME_COLUMNS.iter().map(|c| c.name).collect::<Vec<_>>().join(",")
}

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
    let mut out = frames_csv_header() + "\n";
    for f in frames {
        let cells: Vec<String> = FRAME_COLUMNS.iter().map(|c| c.text(f)).collect();
        let _ = writeln!(out, "{}", cells.join(","));
    }
    out
}

/// Reads a per-frame CSV written by [`frames_csv`], now or before a column was added: the
/// header names its columns (each known, none twice, `frame` among them) and every line has
/// one cell for each. Only the columns of the file are set; the rest of each line is
/// [`FrameReport::blank`]'s.
pub fn parse_frames_csv(text: &str) -> Result<Vec<FrameReport>, FramesCsvError> {
    let mut lines = text.lines();
    let header = lines.next().ok_or(FramesCsvError { line: 1, message: "the file is empty".into() })?;
    let not_ours =
        |why: String| FramesCsvError { line: 1, message: format!("not a per-frame file (header `{header}`): {why}") };
    let mut columns: Vec<&FrameColumn> = Vec::new();
    for name in header.split(',') {
        let c = FRAME_COLUMNS.iter().find(|c| c.name == name).ok_or_else(|| not_ours(format!("no column `{name}`")))?;
        if columns.iter().any(|k| k.name == name) {
            return Err(not_ours(format!("`{name}` twice")));
        }
        columns.push(c);
    }
    if !columns.iter().any(|c| c.name == "frame") {
        return Err(not_ours("no `frame` column".into()));
    }
    lines
        .enumerate()
        .map(|(i, line)| {
            let cells: Vec<&str> = line.split(',').collect();
            let bad = || FramesCsvError { line: i + 2, message: format!("malformed `{line}`") };
            if cells.len() != columns.len() {
                return Err(bad());
            }
            let mut f = FrameReport::blank(0);
            for (c, text) in columns.iter().zip(cells) {
                c.read(&mut f, text).map_err(|_| bad())?;
            }
            Ok(f)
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
            nees_orientation: Some(4.5),
            nees_pose: Some(7.75),
            scale: Some(1.125),
            scale_std: Some(0.0625),
            ..FrameReport::blank(7)
        };
        let text = frames_csv(core::slice::from_ref(&f));
        assert_eq!(text.lines().next().unwrap().split(',').count(), FRAME_COLUMNS.len());
        let rows = parse_frames_csv(&text).unwrap();
        // Every column comes back; what the file does not hold (the pose, the rejections' kinds)
        // is the blank line's.
        assert_eq!(rows, vec![FrameReport { rejected_by_gate: 0, rejected_by_ransac: 0, ..f.clone() }]);
        for c in &FRAME_COLUMNS {
            assert_eq!(c.value(&rows[0]), c.value(&f), "{}", c.name);
        }
        let e = parse_frames_csv(&(frames_csv(core::slice::from_ref(&f)) + "8,1,2\n")).unwrap_err();
        assert_eq!(e.line, 3, "{e}");
        assert_eq!(parse_frames_csv("").unwrap_err().line, 1);
    }

    #[test]
    fn a_file_from_before_the_new_columns_reads_and_a_strange_header_is_refused() {
        let old = "frame,position_error,reprojection_rms,nis,nis_dof,nees,features_in_state,measured,rejected\n\
                   3,0.5,0.75,4,4,2.5,10,2,1\n";
        let rows = parse_frames_csv(old).unwrap();
        assert_eq!((rows[0].frame, rows[0].nis_dof, rows[0].measured, rows[0].rejected), (3, 4, 2, 1));
        assert_eq!((rows[0].nees, rows[0].nis_per_dof(), rows[0].scale), (Some(2.5), Some(1.0), None));
        for (header, why) in [
            ("frame,speed", "no column `speed`"),
            ("frame,nees,nees", "`nees` twice"),
            ("nees,nis", "no `frame` column"),
        ] {
            let e = parse_frames_csv(&format!("{header}\n")).unwrap_err();
            assert!(e.line == 1 && e.message.ends_with(why), "{header}: {e}");
        }
        assert_eq!(parse_frames_csv("frame,nees\n1,x\n").unwrap_err().line, 2);
    }

    #[test]
    fn the_plots_ask_for_columns_by_name() {
        let f = FrameReport { nis: Some(9.0), nis_dof: 6, scale_std: Some(0.25), ..FrameReport::blank(2) };
        assert_eq!(frame_value("nis_per_dof").unwrap().of(&f), Some(1.5));
        assert_eq!(frame_value("scale_std").unwrap().of(&f), Some(0.25));
        assert_eq!(frame_value("measured").unwrap().of(&f), Some(0.0));
        assert!(frame_value("speed").is_none());
    }
}
