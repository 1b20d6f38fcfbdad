//! Whether a run can be trusted: the stretches of frames with no accepted measurement, the share
//! of observations rejected, the consistency of the innovations, the recoveries taken, a
//! numerical failure — each a [`Warning`] that names its frames and says what to do.

use super::frame::FrameReport;
#[allow(unused_imports)]
use crate::prelude::*;
use serde::Serialize;

/// A settled mean NIS/dof above this says the filter is over-confident (1 if consistent; the
/// 95 % band of one frame's NIS/dof with 60 dof reaches 1.4, a mean over frames far less).
pub const NIS_PER_DOF_HIGH: f64 = 3.0;
/// The window of the windowed innovation test ([`worst_window`]), frames: 1.5 s at 20 fps.
pub const NIS_WINDOW_FRAMES: usize = 30;
/// The windowed test's one-sided normal quantile: a window fails when its NIS/dof exceeds
/// `1 + z √(2 / dof)`, the χ² bound at p ≈ 10⁻⁴ (z = 3.72), so that a consistent filter's
/// ~20 independent windows in a 600-frame run fail together with probability ~0.2 %.
pub const NIS_WINDOW_Z: f64 = 3.72;
/// …and the window rejected at least this share of its observations of mapped features: the
/// predictions missed. (The NIS counts only the accepted measurements, which the gate and RANSAC
/// have already cut to those that fit; a window's rejections are the rest of the evidence.)
pub const WINDOW_REJECTED_SHARE: f64 = 1.0 / 3.0;
/// The overconfidence test's z ([`overconfident_window`]): a window fails it when its NIS/dof
/// exceeds `1 + z √(2 / dof)`, whatever it rejected — ten standard deviations of a consistent
/// filter's window NIS above its mean, which no consistent filter reaches (p < 10⁻¹⁵ for the
/// hundreds of dof of a window; the χ² tail is heavier than the normal's, but not by that much).
pub const NIS_OVERCONFIDENT_Z: f64 = 10.0;
/// …and its NIS/dof is at least this: the innovations' variance 40 % above what the covariance
/// allows, a σ some 18 % too small. Over a window's thousands of dof a mismatch that mild is
/// already ten standard deviations — the jerk of a quadrotor taking off under a constant-velocity
/// model (NIS/dof 1.27–1.32 at the start of the whole EuRoC sequences, whose runs all end under
/// 0.1 %) — and it does not make the estimate wrong; the failures' windows were at 1.46 and above
/// (docs/consistency.md).
pub const NIS_OVERCONFIDENT_RATIO: f64 = 1.4;
/// A run that rejected more than this share of its predicted observations is suspect.
pub const REJECTED_SHARE_HIGH: f64 = 0.3;
/// Recoveries in more than this share of the frames are worth a warning.
pub const RECOVERY_SHARE_HIGH: f64 = 0.05;
/// At most this many stretches of blind frames are listed one by one.
pub const MAX_LISTED_STRETCHES: usize = 5;
/// A step estimated above this many floating-point operations ([`estimated_step_flops`]) is
/// slow: 2·10⁸ is 30–45 ms of the filter in the page's wasm (SIMD128: 4.5–6 GFLOP/s counted so
/// over a whole step) and 15–20 ms natively (10–14 GFLOP/s; docs/benchmarks.md), a frame or more at
/// 30 fps. The default `max_features` (100) with 50 measured is 3.8·10⁷; 200 features with 60
/// measured 1.8·10⁸.
pub const STEP_FLOP_BUDGET: f64 = 2e8;

/// The floating-point operations of a step's covariance update `P ← P − W Wᵀ` (its `O(n²)` part,
/// most of a step's time once the state holds more than a few dozen features), from the report
/// line alone: `n (n + 1) k` with `k = 2 · measured` and `n = 13 + 6 · features_in_state` (every
/// feature counted as inverse depth: an upper bound when some are XYZ). An estimate from counts,
/// not a clock, so that the health of a run is the same on every machine.
pub fn estimated_step_flops(features_in_state: usize, measured: usize) -> f64 {
    let n = (crate::ekf::motion::CAMERA_DIM + 6 * features_in_state) as f64;
    n * (n + 1.0) * (2 * measured) as f64
}

/// What a warning is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WarningKind {
    /// Frames with no accepted measurement: the filter ran on its motion model alone.
    Blind,
    /// Many observations rejected.
    Rejections,
    /// Innovations larger than the filter expects, over the run.
    Inconsistent,
    /// A window of frames whose innovations exceed the covariance's χ² bound while many
    /// observations were rejected ([`worst_window`]): the filter lost its pose or map there.
    Lost,
    /// A window of frames whose innovations exceed the covariance by far ([`overconfident_window`]),
    /// with or without rejections: the covariance was too small there, and the estimate may have
    /// drifted (its scale, most often) where its σ says it cannot.
    Overconfident,
    /// The process noise was inflated often.
    Recoveries,
    /// The filter failed numerically.
    Failed,
    /// The state reached its limit of features ([`crate::spec::filter::MAX_STATE_FEATURES`]):
    /// no more were added, and each step was slow.
    StateLimit,
    /// Steps whose estimated cost ([`estimated_step_flops`]) exceeds [`STEP_FLOP_BUDGET`]: the
    /// state is so large, with so many measured, that a step takes far longer than a frame.
    SlowSteps,
}

/// One warning about a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// What it is about.
    pub kind: WarningKind,
    /// The frames it concerns, first and last (the whole run for run-wide warnings).
    pub frames: [u32; 2],
    /// One sentence for a person: what happened, and what to try.
    pub message: String,
}

/// The health of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Health {
    /// Frames after the first with no accepted measurement.
    pub blind_frames: usize,
    /// Share of the observations of state features that were not used (gate, RANSAC,
    /// unpredictable); `None` without any.
    pub rejected_share: Option<f64>,
    /// Frames in which the gate's recovery inflated the process noise.
    pub recovery_frames: usize,
    /// False when a warning other than about recoveries or the state's limit was raised.
    pub trusted: bool,
    /// What went wrong, in frame order, then the run-wide ones.
    pub warnings: Vec<Warning>,
}

/// The health of a run from its report lines; `settled_nis` is the mean NIS/dof after the
/// transient, `failure` the message of a numerical failure.
pub fn assess(per_frame: &[FrameReport], settled_nis: Option<f64>, failure: Option<&str>) -> Health {
    let (Some(first), Some(last)) = (per_frame.first(), per_frame.last()) else {
        return Health { trusted: failure.is_none(), ..Health::default() };
    };
    let whole = [first.frame, last.frame];
    let mut warnings = Vec::new();
    // Stretches of consecutive blind frames (the first frame only initialises).
    let blind: Vec<&FrameReport> = per_frame.iter().skip(1).filter(|f| f.measured == 0).collect();
    let mut stretches: Vec<(u32, u32, usize)> = Vec::new(); // first, last, of them rejected
    for f in &blind {
        match stretches.last_mut() {
            Some((_, end, rejected)) if next_frame(per_frame, *end) == Some(f.frame) => {
                *end = f.frame;
                *rejected += f.rejected;
            }
            _ => stretches.push((f.frame, f.frame, f.rejected)),
        }
    }
    for &(a, b, rejected) in stretches.iter().take(MAX_LISTED_STRETCHES) {
        let what = if rejected > 0 {
            "no measurement passed the gate: the motion is faster than the process noise allows (raise linear_accel_std and angular_accel_std) or the tracks are wrong there"
        } else {
            "no feature of the state was observed (the tracks were lost, or none was initialised)"
        };
        warnings.push(Warning { kind: WarningKind::Blind, frames: [a, b], message: format!("{}: {what}", span(a, b)) });
    }
    if stretches.len() > MAX_LISTED_STRETCHES {
        let rest = &stretches[MAX_LISTED_STRETCHES..];
        let frames: usize =
            rest.iter().map(|s| blind.iter().filter(|f| f.frame >= s.0 && f.frame <= s.1).count()).sum();
        warnings.push(Warning {
            kind: WarningKind::Blind,
            frames: [rest[0].0, rest[rest.len() - 1].1],
            message: format!("{} more stretches of frames with no accepted measurement ({frames} frames)", rest.len()),
        });
    }
    let (measured, rejected): (usize, usize) =
        per_frame.iter().fold((0, 0), |(m, r), f| (m + f.measured, r + f.rejected));
    let rejected_share = (measured + rejected > 0).then(|| rejected as f64 / (measured + rejected) as f64);
    if let Some(share) = rejected_share.filter(|s| *s > REJECTED_SHARE_HIGH) {
        warnings.push(Warning {
            kind: WarningKind::Rejections,
            frames: whole,
            message: format!(
                "{:.0} % of the observations of mapped features were rejected: the tracker makes many mismatches, or the process noise is too small for the motion",
                100.0 * share
            ),
        });
    }
    let lost = worst_window(per_frame);
    if let Some(w) = lost {
        warnings.push(Warning {
            kind: WarningKind::Lost,
            frames: w.frames,
            message: format!(
                "{}: the innovations are larger than the filter's covariance allows (NIS/dof {:.2} over {} dof, above the χ² bound {:.2}) and {:.0} % of the observations were rejected: the filter lost track of its pose or map there, so its estimate and its σ are not to be trusted",
                span(w.frames[0], w.frames[1]),
                w.nis_per_dof,
                w.dof,
                w.bound,
                100.0 * w.rejected_share
            ),
        });
    }
    // A lost window that overlaps it says more (its rejections too), so only one is said.
    let overlaps = |w: &FailedWindow| lost.is_some_and(|l| w.frames[0] <= l.frames[1] && l.frames[0] <= w.frames[1]);
    if let Some(w) = overconfident_window(per_frame).filter(|w| !overlaps(w)) {
        warnings.push(Warning {
            kind: WarningKind::Overconfident,
            frames: w.frames,
            message: format!(
                "{}: the innovations are far larger than the filter's covariance allows (NIS/dof {:.2} over {} dof, above {:.2}: {:.0} standard deviations of a consistent filter's, {:.0} % of the observations rejected): its σ was too small there, so the estimate may have drifted — its scale most often — where its σ says it cannot",
                span(w.frames[0], w.frames[1]),
                w.nis_per_dof,
                w.dof,
                w.bound,
                (w.nis_per_dof - 1.0) / (2.0 / w.dof as f64).sqrt(),
                100.0 * w.rejected_share
            ),
        });
    }
    if let Some(nis) = settled_nis.filter(|n| *n > NIS_PER_DOF_HIGH) {
        warnings.push(Warning {
            kind: WarningKind::Inconsistent,
            frames: whole,
            message: format!(
                "the mean NIS/dof is {nis:.2} (1 if consistent): the innovations are larger than the filter expects — pixel_std may be too small for the tracks, or the motion model too confident"
            ),
        });
    }
    let recovery_frames = per_frame.iter().filter(|f| f.recoveries > 0).count();
    let recoveries_many = recovery_frames as f64 > RECOVERY_SHARE_HIGH * per_frame.len() as f64;
    if recoveries_many {
        warnings.push(Warning {
            kind: WarningKind::Recoveries,
            frames: whole,
            message: format!(
                "in {recovery_frames} frames most predictions missed and the process noise was inflated to find the measurements again: the motion is rougher than linear_accel_std and angular_accel_std allow"
            ),
        });
    }
    let limit = crate::spec::filter::MAX_STATE_FEATURES;
    let full: Vec<u32> = per_frame.iter().filter(|f| f.features_in_state >= limit).map(|f| f.frame).collect();
    if let (Some(&a), Some(&b)) = (full.first(), full.last()) {
        warnings.push(Warning {
            kind: WarningKind::StateLimit,
            frames: [a, b],
            message: format!(
                "frames {a}–{b}: the state held its limit of {limit} features, so new ones were not added; each step costs about a second there (P is {n}² numbers): set max_features to 100–200",
                n = crate::ekf::motion::CAMERA_DIM + 6 * limit
            ),
        });
    }
    let slow: Vec<&FrameReport> =
        per_frame.iter().filter(|f| estimated_step_flops(f.features_in_state, f.measured) > STEP_FLOP_BUDGET).collect();
    if let (Some(a), Some(b)) = (slow.first(), slow.last()) {
        let worst = slow
            .iter()
            .max_by(|x, y| {
                estimated_step_flops(x.features_in_state, x.measured)
                    .total_cmp(&estimated_step_flops(y.features_in_state, y.measured))
            })
            .expect("not empty");
        let flops = estimated_step_flops(worst.features_in_state, worst.measured);
        warnings.push(Warning {
            kind: WarningKind::SlowSteps,
            frames: [a.frame, b.frame],
            message: format!(
                "{}: {} steps cost more than {:.0e} operations each (up to {flops:.1e} at frame {}, {} features in the state, {} measured; a step then takes roughly {:.0} ms in the page, {:.0} natively): set max_features to 100–200 or target_measured lower",
                span(a.frame, b.frame),
                slow.len(),
                STEP_FLOP_BUDGET,
                worst.frame,
                worst.features_in_state,
                worst.measured,
                flops / STEP_FLOP_BUDGET * 40.0,
                flops / STEP_FLOP_BUDGET * 15.0,
            ),
        });
    }
    if let Some(message) = failure {
        warnings.push(Warning {
            kind: WarningKind::Failed,
            frames: [last.frame, last.frame],
            message: message.to_string(),
        });
    }
    // A recovery, a full state or slow steps are said, but do not make the estimate wrong.
    let trusted = warnings
        .iter()
        .all(|w| matches!(w.kind, WarningKind::Recoveries | WarningKind::StateLimit | WarningKind::SlowSteps));
    Health { blind_frames: blind.len(), rejected_share, recovery_frames, trusted, warnings }
}

/// A window of [`NIS_WINDOW_FRAMES`] report lines that fails the windowed innovation test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FailedWindow {
    /// Its first and last frames.
    pub frames: [u32; 2],
    /// Its NIS over its degrees of freedom (the accepted measurements'), 1 if consistent.
    pub nis_per_dof: f64,
    /// Those degrees of freedom.
    pub dof: usize,
    /// The bound it exceeds, `1 + z √(2 / dof)` (for the overconfidence test, at least
    /// [`NIS_OVERCONFIDENT_RATIO`]).
    pub bound: f64,
    /// The share of its observations of mapped features that were rejected.
    pub rejected_share: f64,
}

/// The window of [`NIS_WINDOW_FRAMES`] consecutive report lines (sliding by one) whose NIS/dof
/// exceeds its χ² bound ([`NIS_WINDOW_Z`]) by the most among those that also rejected at least
/// [`WINDOW_REJECTED_SHARE`] of their observations; `None` when none does. A window says what
/// one mean over the run cannot: a filter that lost itself for a while and found a consistent
/// state again passes a run-wide test. The test is as good as the covariance: with the
/// standard EKF, overconfident along the scale, a lost filter's innovations still look
/// consistent (docs/consistency.md).
pub fn worst_window(per_frame: &[FrameReport]) -> Option<FailedWindow> {
    most_over(per_frame, NIS_WINDOW_Z, 0.0, WINDOW_REJECTED_SHARE)
}

/// The window of [`NIS_WINDOW_FRAMES`] report lines whose NIS/dof exceeds both `1 + z √(2 / dof)`
/// with [`NIS_OVERCONFIDENT_Z`] and [`NIS_OVERCONFIDENT_RATIO`] by the most, whatever it
/// rejected; `None` when none does. Where
/// the innovations fit (few rejections) but are that much larger than their covariance, the
/// state's σ is too small: on the consistency study's held-out runs such windows come in the
/// first seconds, and five of the six runs that ended at or over 1 % Sim(3) ATE without a lost
/// window had one (docs/consistency.md).
pub fn overconfident_window(per_frame: &[FrameReport]) -> Option<FailedWindow> {
    most_over(per_frame, NIS_OVERCONFIDENT_Z, NIS_OVERCONFIDENT_RATIO, 0.0)
}

/// The window whose NIS/dof exceeds its bound, the larger of `1 + z √(2 / dof)` and `at_least`,
/// by the most (as a ratio) among those that rejected at least `min_rejected` of their
/// observations.
fn most_over(per_frame: &[FrameReport], z: f64, at_least: f64, min_rejected: f64) -> Option<FailedWindow> {
    let w = NIS_WINDOW_FRAMES;
    if per_frame.len() < w {
        return None;
    }
    let mut worst: Option<(f64, FailedWindow)> = None;
    for lines in per_frame.windows(w) {
        let dof: usize = lines.iter().map(|f| if f.nis.is_some() { f.nis_dof } else { 0 }).sum();
        let (measured, rejected) = lines.iter().fold((0, 0), |(m, r), f| (m + f.measured, r + f.rejected));
        if dof == 0 || measured + rejected == 0 {
            continue;
        }
        let nis: f64 = lines.iter().filter_map(|f| f.nis).sum();
        let nis_per_dof = nis / dof as f64;
        let bound = (1.0 + z * (2.0 / dof as f64).sqrt()).max(at_least);
        let rejected_share = rejected as f64 / (measured + rejected) as f64;
        let excess = nis_per_dof / bound;
        if excess > 1.0 && rejected_share >= min_rejected && worst.is_none_or(|(e, _)| excess > e) {
            let frames = [lines[0].frame, lines[w - 1].frame];
            worst = Some((excess, FailedWindow { frames, nis_per_dof, dof, bound, rejected_share }));
        }
    }
    worst.map(|(_, f)| f)
}

/// The frame stepped after `frame` in the run.
fn next_frame(per_frame: &[FrameReport], frame: u32) -> Option<u32> {
    let i = per_frame.partition_point(|f| f.frame <= frame);
    per_frame.get(i).map(|f| f.frame)
}

fn span(a: u32, b: u32) -> String {
    if a == b { format!("frame {a}") } else { format!("frames {a}–{b}") }
}

#[cfg(test)]
mod tests;
