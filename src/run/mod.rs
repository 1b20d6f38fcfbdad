//! A run of the filter, one engine for the command line, the sweep, the bindings and the page:
//! [`Runner`] steps the filter frame by frame and returns each frame's report line and live row
//! while it keeps the running totals; [`run`] drives it over a whole track file; [`report`] holds
//! the report and its metrics against the truth, [`stats`] the statistics (means, quantiles,
//! χ² bands), [`writers`] the text outputs (TUM, map, report), [`frames_csv`] the per-frame CSV, [`tune`] the noises
//! suggested for a track file without ground truth.
//!
//! Pure: the caller passes a clock (milliseconds) for the timing section and receives progress.

#[allow(unused_imports)]
use crate::prelude::*;
pub mod bench;
pub mod frame;
pub mod frames_csv;
pub mod health;
pub mod report;
pub mod runner;
pub mod stats;
pub mod tune;
pub mod writers;

pub use frame::{FrameReport, scale_band};
pub use health::{Health, Warning, WarningKind};
pub use report::{Metrics, Report, RunOutput, Timing, Totals, every_feature};
pub use runner::{LiveRow, LiveSummary, Runner, Step};

use crate::ekf::Config;
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::geometry::Pose;
use crate::tracks::Tracks;
use alloc::collections::BTreeMap;

/// Frames at the start of a run that the "settled" metrics leave out (the filter's transient).
pub const SETTLE_FRAMES: u32 = 30;

/// Ground-truth camera poses by frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Truth {
    /// world_from_camera of each frame that has one.
    pub poses: BTreeMap<u32, Pose>,
}

impl Truth {
    /// From a TUM trajectory: frame = round(timestamp · fps). Fails if a timestamp is not within
    /// 1 % of a frame time, or two poses fall on one frame.
    pub fn from_tum(poses: &[StampedPose], fps: f64) -> Result<Truth, TruthError> {
        let mut map = BTreeMap::new();
        for (i, p) in poses.iter().enumerate() {
            let f = p.timestamp * fps;
            let frame = f.round();
            if !(frame >= 0.0 && frame <= u32::MAX as f64) || (f - frame).abs() > 0.01 {
                return Err(TruthError::NotAtFrameTime { pose: i + 1, timestamp: p.timestamp, fps });
            }
            if map.insert(frame as u32, p.pose).is_some() {
                return Err(TruthError::TwoPosesOnFrame { frame: frame as u32, timestamp: p.timestamp });
            }
        }
        Ok(Truth { poses: map })
    }

    /// From per-frame poses starting at frame 0 (the simulator's truth).
    pub fn from_frames(poses: &[Pose]) -> Truth {
        Truth { poses: poses.iter().enumerate().map(|(i, p)| (i as u32, *p)).collect() }
    }
}

/// What a run needs besides the tracks and the config.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions<'a> {
    /// Ground-truth trajectory, for errors and NEES.
    pub truth: Option<&'a Truth>,
    /// Ground-truth points, for the map error.
    pub truth_points: Option<&'a [IdPoint]>,
    /// Take the initial pose and velocities from the first two truth poses.
    pub init_from_truth: bool,
}

/// A run that could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The track file has no observations.
    #[error("the tracks have no observations")]
    NoObservations,
    /// `init_from_truth` without the truth of the first two frames.
    #[error("--init-from-truth needs truth poses for frames {0} and {1}")]
    NoTruthToInitFrom(u32, u32),
}

/// A truth trajectory that does not fit the frames.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TruthError {
    /// A timestamp more than 1 % of a frame away from every frame time.
    #[error("pose {pose} (timestamp {timestamp}) is not at a frame time of {fps} fps")]
    NotAtFrameTime {
        /// 1-based pose number.
        pose: usize,
        /// Its timestamp, s.
        timestamp: f64,
        /// The frame rate.
        fps: f64,
    },
    /// Two poses round to one frame.
    #[error("two poses fall on frame {frame} (timestamp {timestamp})")]
    TwoPosesOnFrame {
        /// The frame.
        frame: u32,
        /// The second pose's timestamp, s.
        timestamp: f64,
    },
}

/// Initial pose and velocities from the truth of the first two frames: `v = Δr·fps/Δframe`,
/// `ω = log(q₀* ⊗ q₁)·fps/Δframe` (camera frame, as the motion model's `q' = q ⊗ q(ωΔt)`).
pub fn init_from_truth(config: &mut Config, truth: &Truth, first_frame: u32) -> Result<(), RunError> {
    let mut it = truth.poses.range(first_frame..);
    let (f0, p0) = it
        .next()
        .filter(|(f, _)| **f == first_frame)
        .ok_or(RunError::NoTruthToInitFrom(first_frame, first_frame + 1))?;
    let (f1, p1) = it.next().ok_or(RunError::NoTruthToInitFrom(first_frame, first_frame + 1))?;
    let dt = f64::from(f1 - f0) / config.filter.fps;
    let c = &mut config.filter;
    c.initial_position = p0.position;
    c.initial_rotation = p0.world_from_camera;
    c.initial_velocity = (p1.position - p0.position) / dt;
    c.initial_angular_velocity = (p0.world_from_camera.conjugate() * p1.world_from_camera).to_rotation_vector() / dt;
    Ok(())
}

/// Runs the filter over every frame of `tracks` that has observations, in order.
///
/// `clock` returns milliseconds (any origin); `progress(done, total)` is called after each frame.
/// A numerical failure ends the run early: the output then covers the frames before it and
/// carries the error.
pub fn run(
    tracks: &Tracks,
    config: &Config,
    options: RunOptions,
    clock: &mut dyn FnMut() -> f64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunOutput, RunError> {
    let (first, _) = tracks.frame_range().ok_or(RunError::NoObservations)?;
    let mut runner = Runner::new(config, options, first)?;
    // Only frames with observations are stepped: the prediction spans the frames between them,
    // and sparse frame ids cost nothing.
    let total = tracks.frames().count();
    let t_start = clock();
    let mut step_ms = Vec::with_capacity(total);
    for (done, f) in tracks.frames().enumerate() {
        let t0 = clock();
        let result = runner.step(f.frame, f.observations);
        step_ms.push(clock() - t0);
        if result.is_err() {
            break;
        }
        progress(done + 1, total);
    }
    let total_ms = clock() - t_start;
    step_ms.sort_by(f64::total_cmp);
    let timing = Timing {
        total_ms,
        step_ms_median: step_ms.get(step_ms.len() / 2).copied().unwrap_or(0.0),
        step_ms_max: step_ms.last().copied().unwrap_or(0.0),
    };
    Ok(runner.finish(timing))
}

/// The trajectory of report lines, timestamped `frame / fps`.
pub fn trajectory_of(per_frame: &[FrameReport], fps: f64) -> Vec<StampedPose> {
    trajectory_at(per_frame, |frame| f64::from(frame) / fps)
}

/// The trajectory of report lines, each frame timestamped by `timestamp_of(frame)` (seconds): a
/// dataset's own image times ([`crate::dataset::FrameClock::timestamp_of`]).
pub fn trajectory_at(per_frame: &[FrameReport], timestamp_of: impl Fn(u32) -> f64) -> Vec<StampedPose> {
    per_frame
        .iter()
        .map(|f| StampedPose {
            timestamp: timestamp_of(f.frame),
            pose: Pose::new(f.position.into(), crate::geometry::Quat::from_array(f.rotation)),
        })
        .collect()
}
