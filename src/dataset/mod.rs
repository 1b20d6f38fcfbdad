//! Dataset folders as SLAM users keep them, parsed from their texts (the CLI reads the files):
//!
//! - **TUM RGB-D** (Sturm et al. 2012): `rgb.txt` lists `timestamp filename` (seconds, the file
//!   relative to the folder), `groundtruth.txt` is a TUM trajectory of the camera
//!   (`timestamp tx ty tz qx qy qz qw`, world_from_camera);
//! - **EuRoC ASL** (Burri et al. 2016): `mav0/cam0/data.csv` lists `timestamp [ns],filename` (the
//!   file in `mav0/cam0/data/`), `mav0/cam0/sensor.yaml` holds the intrinsics, the distortion and
//!   `T_BS` (body_from_camera), and `mav0/state_groundtruth_estimate0/data.csv` the body's poses
//!   (`timestamp [ns], p_RS_R x y z [m], q_RS w x y z, …`, world_from_body).
//!
//! [`FrameClock`] numbers the frames by time, so that a dropped frame is a gap in the ids and the
//! filter's prediction spans it; [`associate`] gives each frame its true pose by time (see
//! [`MAX_TRUTH_OFFSET_S`]); [`calibration`] reads EuRoC, Kalibr and OpenCV/ROS YAML calibrations.

pub mod calibration;
pub mod folder;
#[cfg(test)]
mod tests;

use crate::formats::tum::StampedPose;
use crate::formats::{FormatError, data_fields, parse_finite};
use crate::geometry::{Pose, Quat, interpolate_pose};
use crate::tracks::{Observation, Tracks};
use nalgebra::Vector3;

/// One image of a dataset and when it was taken.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedImage {
    /// Seconds (EuRoC's nanoseconds divided by 10⁹).
    pub timestamp: f64,
    /// The file as the list names it: relative to the folder (TUM) or to `cam0/data/` (EuRoC).
    pub file: String,
}

/// A frame's true pose is taken from the truth's poses within this many seconds of it: 20 ms,
/// the largest offset TUM's `associate.py` accepts by default.
pub const MAX_TRUTH_OFFSET_S: f64 = 0.02;

/// Timestamps must increase strictly, line after line: `what` names them in the message.
fn check_increasing(previous: Option<f64>, t: f64, what: &str) -> Result<(), String> {
    match previous {
        Some(p) if !(t > p) => {
            Err(format!("{what} {t} does not come after the previous line's {p}: the list must be in time order"))
        }
        _ => Ok(()),
    }
}

/// TUM RGB-D's `rgb.txt` (or `depth.txt`): `timestamp filename` per line, `#` comments.
pub fn parse_tum_image_list(text: &str) -> Result<Vec<TimedImage>, FormatError> {
    let mut images: Vec<TimedImage> = Vec::new();
    for (i, line) in crate::json::without_bom(text).lines().enumerate() {
        let err = |message: String| FormatError { line: i as u64 + 1, message };
        let Some(fields) = data_fields(line) else {
            continue;
        };
        let [time, file] = fields[..] else {
            return Err(err(format!("expected 2 fields (timestamp filename), found {}", fields.len())));
        };
        let timestamp = parse_finite("timestamp", time).map_err(err)?;
        check_increasing(images.last().map(|l| l.timestamp), timestamp, "timestamp").map_err(err)?;
        images.push(TimedImage { timestamp, file: file.to_string() });
    }
    Ok(images)
}

/// Splits an EuRoC CSV line into its fields; `None` for a blank or `#` line.
fn csv_fields(line: &str) -> Option<Vec<&str>> {
    let line = line.trim();
    (!line.is_empty() && !line.starts_with('#')).then(|| line.split(',').map(str::trim).collect())
}

/// Nanoseconds as an unsigned integer, in seconds.
fn parse_nanoseconds(text: &str) -> Result<f64, String> {
    let shown = crate::json::clip(text, 40);
    let ns: u64 = text.parse().map_err(|_| format!("timestamp: expected whole nanoseconds, found `{shown}`"))?;
    Ok(ns as f64 * 1e-9)
}

/// EuRoC's `cam0/data.csv`: `timestamp [ns],filename` per line under a `#` header.
pub fn parse_euroc_image_list(text: &str) -> Result<Vec<TimedImage>, FormatError> {
    let mut images: Vec<TimedImage> = Vec::new();
    for (i, line) in crate::json::without_bom(text).lines().enumerate() {
        let err = |message: String| FormatError { line: i as u64 + 1, message };
        let Some(fields) = csv_fields(line) else {
            continue;
        };
        let [time, file] = fields[..] else {
            return Err(err(format!("expected 2 fields (timestamp [ns],filename), found {}", fields.len())));
        };
        if file.is_empty() {
            return Err(err("the filename is empty".to_string()));
        }
        let timestamp = parse_nanoseconds(time).map_err(err)?;
        check_increasing(images.last().map(|l| l.timestamp), timestamp, "timestamp").map_err(err)?;
        images.push(TimedImage { timestamp, file: file.to_string() });
    }
    Ok(images)
}

/// EuRoC's `state_groundtruth_estimate0/data.csv` (also `vicon0` and `leica0`-style files with a
/// quaternion): `timestamp [ns], p x y z [m], q w x y z` then any further columns (velocity,
/// biases), world_from_sensor. Quaternions are normalised; a norm off by more than 1e-3 is an error.
pub fn parse_euroc_groundtruth(text: &str) -> Result<Vec<StampedPose>, FormatError> {
    let mut poses: Vec<StampedPose> = Vec::new();
    let names = ["p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"];
    for (i, line) in crate::json::without_bom(text).lines().enumerate() {
        let err = |message: String| FormatError { line: i as u64 + 1, message };
        let Some(fields) = csv_fields(line) else {
            continue;
        };
        if fields.len() < 8 {
            return Err(err(format!(
                "expected at least 8 fields (timestamp [ns], p x y z, q w x y z), found {}",
                fields.len()
            )));
        }
        let timestamp = parse_nanoseconds(fields[0]).map_err(err)?;
        let mut v = [0.0; 7];
        for k in 0..7 {
            v[k] = parse_finite(names[k], fields[k + 1]).map_err(err)?;
        }
        if let Some(k) = (0..3).find(|&k| v[k].abs() > crate::geometry::MAX_COORDINATE) {
            let limit = crate::geometry::MAX_COORDINATE;
            return Err(err(format!("{}: {:e} is beyond the limit of ±{limit:e} m", names[k], v[k])));
        }
        let q = Quat::new(v[3], v[4], v[5], v[6]);
        if (q.norm() - 1.0).abs() > 1e-3 {
            return Err(err(format!("the quaternion has norm {}, not 1", q.norm())));
        }
        check_increasing(poses.last().map(|p| p.timestamp), timestamp, "timestamp").map_err(err)?;
        let q = q.normalized().expect("norm is near 1");
        poses.push(StampedPose { timestamp, pose: Pose::new(Vector3::new(v[0], v[1], v[2]), q) });
    }
    Ok(poses)
}

/// Checks that a TUM trajectory's timestamps increase strictly (`parse_tum` takes any order): the
/// error names the pose (1-based, comments not counted).
pub fn check_time_order(poses: &[StampedPose]) -> Result<(), String> {
    for (i, w) in poses.windows(2).enumerate() {
        if !(w[1].timestamp > w[0].timestamp) {
            return Err(format!(
                "pose {} (timestamp {}) does not come after pose {} ({}): the truth must be in time order",
                i + 2,
                w[1].timestamp,
                i + 1,
                w[0].timestamp
            ));
        }
    }
    Ok(())
}

/// The frame ids of a dataset's images, from their timestamps: `frame_k = round((t_k − t_0) · fps)`
/// with `fps` the inverse of the median interval, so that a dropped image leaves a gap in the ids
/// (the prediction then spans it) instead of shortening the filter's Δt.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameClock {
    /// Frames per second, from the median interval between images.
    pub fps: f64,
    /// The first image's timestamp, s: frame 0.
    pub start: f64,
    /// Each image's frame id, in order (strictly increasing).
    pub frames: Vec<u32>,
    /// Each image's timestamp, s.
    pub timestamps: Vec<f64>,
}

/// Why timestamps cannot be numbered as frames.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ClockError {
    /// Fewer than two images: no interval, no frame rate.
    #[error("{0} image(s): a frame rate needs at least two")]
    TooFew(usize),
    /// Two images fall on one frame id at the median rate.
    #[error(
        "images {first} and {second} (timestamps {t1} and {t2}) are less than half a frame apart at the median rate of {fps:.3} frames/s"
    )]
    SameFrame {
        /// 1-based index of the earlier image.
        first: usize,
        /// 1-based index of the later one.
        second: usize,
        /// Its timestamp, s.
        t1: f64,
        /// The later one's, s.
        t2: f64,
        /// The median rate.
        fps: f64,
    },
    /// Tracks name an image the clock does not have.
    #[error("the tracks' frame {0} is past the dataset's images")]
    NoSuchImage(u32),
    /// The images span more frames than a track file numbers.
    #[error("the images span {0:.0} frames at the median rate: more than a track file numbers")]
    TooLong(f64),
}

impl FrameClock {
    /// Numbers `timestamps` (strictly increasing, seconds).
    pub fn new(timestamps: &[f64]) -> Result<FrameClock, ClockError> {
        if timestamps.len() < 2 {
            return Err(ClockError::TooFew(timestamps.len()));
        }
        let mut intervals: Vec<f64> = timestamps.windows(2).map(|w| w[1] - w[0]).collect();
        intervals.sort_by(f64::total_cmp);
        let n = intervals.len();
        let median = if n % 2 == 1 { intervals[n / 2] } else { 0.5 * (intervals[n / 2 - 1] + intervals[n / 2]) };
        let fps = 1.0 / median;
        let start = timestamps[0];
        let span = (timestamps[timestamps.len() - 1] - start) * fps;
        if !(span.round() <= f64::from(u32::MAX)) {
            return Err(ClockError::TooLong(span));
        }
        let frames: Vec<u32> = timestamps.iter().map(|t| ((t - start) * fps).round() as u32).collect();
        if let Some(k) = frames.windows(2).position(|w| w[1] <= w[0]) {
            return Err(ClockError::SameFrame {
                first: k + 1,
                second: k + 2,
                t1: timestamps[k],
                t2: timestamps[k + 1],
                fps,
            });
        }
        Ok(FrameClock { fps, start, frames, timestamps: timestamps.to_vec() })
    }

    /// Tracks numbered by image (the tracker's `0, 1, 2, …`) renumbered by time: image `k`
    /// becomes frame `frames[k]`. Fails on an image index past the clock's.
    pub fn renumber(&self, tracks: &Tracks) -> Result<Tracks, ClockError> {
        let mut observations = Vec::with_capacity(tracks.len());
        for o in tracks.observations() {
            let frame = *self.frames.get(o.frame as usize).ok_or(ClockError::NoSuchImage(o.frame))?;
            observations.push(Observation { frame, ..*o });
        }
        Ok(Tracks::new(observations).expect("distinct images have distinct frame ids"))
    }

    /// The timestamp of frame id `frame`, s: an image's own when it has one, else `start + frame / fps`.
    pub fn timestamp_of(&self, frame: u32) -> f64 {
        match self.frames.binary_search(&frame) {
            Ok(k) => self.timestamps[k],
            Err(_) => self.start + f64::from(frame) / self.fps,
        }
    }
}

/// The pose at time `t` on the segment from `a` to `b`.
fn interpolate(a: &StampedPose, b: &StampedPose, t: f64) -> Pose {
    interpolate_pose(&a.pose, &b.pose, (t - a.timestamp) / (b.timestamp - a.timestamp))
}

/// Each time's true pose, from `truth` (strictly increasing timestamps, as
/// [`check_time_order`] checks): interpolated between the two poses around it when both lie within
/// `max_offset` seconds of it (EuRoC's 200 Hz truth), else the nearest pose within `max_offset`
/// (TUM's `associate.py`), else `None`.
pub fn associate(times: &[f64], truth: &[StampedPose], max_offset: f64) -> Vec<Option<Pose>> {
    times
        .iter()
        .map(|&t| {
            let after = truth.partition_point(|p| p.timestamp < t);
            let next = truth.get(after);
            let previous = after.checked_sub(1).and_then(|k| truth.get(k));
            let near = |p: &&StampedPose| (p.timestamp - t).abs() <= max_offset;
            match (previous.filter(near), next.filter(near)) {
                (_, Some(n)) if n.timestamp == t => Some(n.pose),
                (Some(p), Some(n)) => Some(interpolate(p, n, t)),
                (Some(p), None) => Some(p.pose),
                (None, Some(n)) => Some(n.pose),
                (None, None) => None,
            }
        })
        .collect()
}

/// `world_from_sensor · body_from_sensor⁻¹ · body_from_camera`: a camera's pose from a sensor's
/// (EuRoC's truth is the body's, or a sensor's with its own `T_BS`).
pub fn camera_pose(world_from_sensor: &Pose, body_from_sensor: &Pose, body_from_camera: &Pose) -> Pose {
    let sensor_from_camera = compose(&inverse(body_from_sensor), body_from_camera);
    compose(world_from_sensor, &sensor_from_camera)
}

/// `a · b` for poses as rigid transforms (`a` maps `b`'s target frame on).
pub fn compose(a: &Pose, b: &Pose) -> Pose {
    Pose::new(a.position + a.world_from_camera.rotate(&b.position), a.world_from_camera * b.world_from_camera)
}

/// The inverse rigid transform.
pub fn inverse(a: &Pose) -> Pose {
    let q = a.world_from_camera.conjugate();
    Pose::new(-q.rotate(&a.position), q)
}
