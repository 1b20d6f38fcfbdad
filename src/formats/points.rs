//! Point lists: `id x y z`, one point per line (the truth points and the estimated map).

use super::{FormatError, data_fields, parse_finite};
use crate::geometry::MAX_COORDINATE;
#[allow(unused_imports)]
use crate::prelude::*;
use core::fmt::Write;
use nalgebra::Vector3;

/// A point with its feature id.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdPoint {
    /// Feature id.
    pub id: u32,
    /// World coordinates.
    pub position: Vector3<f64>,
}

/// Writes `id x y z` lines (with a header comment), numbers in shortest round-trip form.
pub fn write_points(points: &[IdPoint]) -> String {
    let mut out = String::from("# id x y z (world coordinates)\n");
    for p in points {
        let _ = writeln!(out, "{} {} {} {}", p.id, p.position.x, p.position.y, p.position.z);
    }
    out
}

/// Parses `id x y z` lines; `#` comments and blank lines are skipped; ids must be unique.
pub fn parse_points(text: &str) -> Result<Vec<IdPoint>, FormatError> {
    let mut points = Vec::new();
    let mut seen = alloc::collections::BTreeMap::new();
    for (i, line) in crate::json::without_bom(text).lines().enumerate() {
        let line_no = i as u64 + 1;
        let err = |message: String| FormatError { line: line_no, message };
        let Some(fields) = data_fields(line) else {
            continue;
        };
        if fields.len() != 4 {
            return Err(err(format!("expected 4 fields (id x y z), found {}", fields.len())));
        }
        let id: u32 = fields[0].parse().map_err(|_| {
            err(format!("id: expected a non-negative integer below 2^32, found `{}`", crate::json::clip(fields[0], 40)))
        })?;
        if let Some(first) = seen.insert(id, line_no) {
            return Err(err(format!("id {id} is given twice (first on line {first})")));
        }
        let x = parse_finite("x", fields[1]).map_err(err)?;
        let y = parse_finite("y", fields[2]).map_err(err)?;
        let z = parse_finite("z", fields[3]).map_err(err)?;
        if let Some((name, c)) = [("x", x), ("y", y), ("z", z)].into_iter().find(|(_, c)| c.abs() > MAX_COORDINATE) {
            return Err(err(format!("{name}: {c:e} is beyond the limit of ±{MAX_COORDINATE:e} m")));
        }
        points.push(IdPoint { id, position: Vector3::new(x, y, z) });
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_then_parse_round_trips() {
        let pts = vec![
            IdPoint { id: 0, position: Vector3::new(1.0, -2.5, 1e-7) },
            IdPoint { id: 42, position: Vector3::new(0.1 + 0.2, 3.0, -4.0) },
        ];
        assert_eq!(parse_points(&write_points(&pts)).unwrap(), pts);
    }

    #[test]
    fn malformed_lines_name_their_line() {
        assert_eq!(
            parse_points("1 0 0 0\n1 2 2 2\n").unwrap_err().to_string(),
            "line 2: id 1 is given twice (first on line 1)"
        );
        assert_eq!(parse_points("\n1 0 nan 0\n").unwrap_err().to_string(), "line 2: y: `nan` is not finite");
    }
}
