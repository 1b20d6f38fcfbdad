//! TUM RGB-D trajectories: `timestamp tx ty tz qx qy qz qw`, one pose per line.
//!
//! The pose is `world_from_camera` (`t` the camera centre in the world). Note the quaternion order:
//! TUM puts `qw` last, while this crate's code and JSON put `w` first.

use super::{FormatError, data_fields, parse_finite};
use crate::geometry::{Pose, Quat};
#[allow(unused_imports)]
use crate::prelude::*;
use core::fmt::Write;
use nalgebra::Vector3;

/// One timestamped pose of a trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StampedPose {
    /// Seconds.
    pub timestamp: f64,
    /// `world_from_camera`.
    pub pose: Pose,
}

/// Writes a TUM trajectory (with a header comment), numbers in shortest round-trip form.
pub fn write_tum(poses: &[StampedPose]) -> String {
    let mut out = String::from("# timestamp tx ty tz qx qy qz qw (world_from_camera)\n");
    for p in poses {
        let t = p.pose.position;
        let q = p.pose.world_from_camera;
        let _ = writeln!(out, "{} {} {} {} {} {} {} {}", p.timestamp, t.x, t.y, t.z, q.x, q.y, q.z, q.w);
    }
    out
}

/// Parses a TUM trajectory; `#` comments and blank lines are skipped. Quaternions are normalised
/// (a norm off by more than 1e-3 is an error: it is not a rotation).
pub fn parse_tum(text: &str) -> Result<Vec<StampedPose>, FormatError> {
    let mut poses = Vec::new();
    for (i, line) in crate::json::without_bom(text).lines().enumerate() {
        let line_no = i as u64 + 1;
        let err = |message: String| FormatError { line: line_no, message };
        let Some(fields) = data_fields(line) else {
            continue;
        };
        if fields.len() != 8 {
            return Err(err(format!("expected 8 fields (timestamp tx ty tz qx qy qz qw), found {}", fields.len())));
        }
        let names = ["timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"];
        let mut v = [0.0; 8];
        for k in 0..8 {
            v[k] = parse_finite(names[k], fields[k]).map_err(err)?;
        }
        if let Some(k) = (1..4).find(|&k| v[k].abs() > crate::geometry::MAX_COORDINATE) {
            let limit = crate::geometry::MAX_COORDINATE;
            return Err(err(format!("{}: {:e} is beyond the limit of ±{limit:e} m", names[k], v[k])));
        }
        let q = Quat::new(v[7], v[4], v[5], v[6]);
        if (q.norm() - 1.0).abs() > 1e-3 {
            return Err(err(format!("the quaternion has norm {}, not 1", q.norm())));
        }
        let q = q.normalized().expect("norm is near 1");
        poses.push(StampedPose { timestamp: v[0], pose: Pose::new(Vector3::new(v[1], v[2], v[3]), q) });
    }
    Ok(poses)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_then_parse_round_trips() {
        let q = Quat::new(0.5, -0.5, 0.5, 0.5);
        let poses = vec![
            StampedPose { timestamp: 0.0, pose: Pose::new(Vector3::new(1.0, 2.0, 3.0), Quat::IDENTITY) },
            StampedPose { timestamp: 1.0 / 30.0, pose: Pose::new(Vector3::new(-0.1, 1e-9, 7.25), q) },
        ];
        let text = write_tum(&poses);
        assert!(text.contains("\n0.03333333333333333 -0.1 0.000000001 7.25 -0.5 0.5 0.5 0.5\n"), "{text}");
        assert_eq!(parse_tum(&text).unwrap(), poses);
    }

    #[test]
    fn positions_beyond_the_coordinate_limit_are_refused() {
        let e = parse_tum("0 0 0 0 0 0 0 1\n1 0 -2e200 0 0 0 0 1\n").unwrap_err();
        assert_eq!((e.line, e.message.as_str()), (2, "ty: -2e200 is beyond the limit of ±1e6 m"));
        assert!(parse_tum("0 1e6 -1e6 0 0 0 0 1\n").is_ok());
    }

    #[test]
    fn malformed_lines_name_their_line() {
        let e = parse_tum("# c\n0 0 0 0 0 0 0 1\n0 0 0 0 0 0 1\n").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.message.contains("expected 8 fields"), "{e}");
        let e = parse_tum("0 0 0 x 0 0 0 1\n").unwrap_err();
        assert_eq!(e.to_string(), "line 1: tz: expected a number, found `x`");
        let e = parse_tum("0 0 0 0 0 0 0 2\n").unwrap_err();
        assert!(e.message.contains("norm 2"), "{e}");
    }
}
