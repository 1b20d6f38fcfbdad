//! Whether a run can be trusted: the stretches of frames with no accepted measurement, the share
//! of observations rejected, the consistency of the innovations, the recoveries taken, a
//! numerical failure — each a [`Warning`] that names its frames and says what to do.

use super::report::FrameReport;
use serde::Serialize;

/// A settled mean NIS/dof above this says the filter is over-confident (1 if consistent; the
/// 95 % band of one frame's NIS/dof with 60 dof reaches 1.4, a mean over frames far less).
pub const NIS_PER_DOF_HIGH: f64 = 3.0;
/// A run that rejected more than this share of its predicted observations is suspect.
pub const REJECTED_SHARE_HIGH: f64 = 0.3;
/// Recoveries in more than this share of the frames are worth a warning.
pub const RECOVERY_SHARE_HIGH: f64 = 0.05;
/// At most this many stretches of blind frames are listed one by one.
pub const MAX_LISTED_STRETCHES: usize = 5;
/// A step estimated above this many floating-point operations ([`estimated_step_flops`]) is
/// slow: 2·10⁸ is 30–45 ms of the filter in the page's wasm (SIMD128: 4.5–6 GFLOP/s counted so
/// over a whole step) and 15–20 ms natively (10–14 GFLOP/s; README, "Speed"), a frame or more at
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
    /// Innovations larger than the filter expects.
    Inconsistent,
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

/// The frame stepped after `frame` in the run.
fn next_frame(per_frame: &[FrameReport], frame: u32) -> Option<u32> {
    let i = per_frame.partition_point(|f| f.frame <= frame);
    per_frame.get(i).map(|f| f.frame)
}

fn span(a: u32, b: u32) -> String {
    if a == b { format!("frame {a}") } else { format!("frames {a}–{b}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(frame: u32, measured: usize, rejected: usize) -> FrameReport {
        FrameReport {
            frame,
            position: [0.0; 3],
            rotation: [1.0, 0.0, 0.0, 0.0],
            features_in_state: 10,
            measured,
            rejected,
            rejected_by_gate: rejected,
            rejected_by_ransac: 0,
            reprojection_rms: None,
            nis: None,
            nis_dof: 2 * measured,
            position_error: None,
            nees: None,
            recoveries: 0,
            nees_orientation: None,
            nees_pose: None,
            scale_std: None,
            scale: None,
        }
    }

    #[test]
    fn blind_stretches_are_named_with_their_frames() {
        let mut run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
        run[0].measured = 0; // the first frame only initialises: not blind
        for f in &mut run[10..13] {
            f.measured = 0;
            f.rejected = 21;
        }
        run[20].measured = 0;
        run[20].rejected = 0;
        let h = assess(&run, Some(1.0), None);
        assert_eq!(h.blind_frames, 4);
        assert!(!h.trusted);
        assert_eq!(h.warnings.len(), 2, "{:?}", h.warnings);
        assert_eq!(h.warnings[0].frames, [10, 12]);
        assert!(
            h.warnings[0].message.starts_with("frames 10–12: no measurement passed the gate"),
            "{}",
            h.warnings[0].message
        );
        assert!(h.warnings[1].message.starts_with("frame 20: no feature of the state was observed"));
    }

    #[test]
    fn a_healthy_run_is_trusted_and_run_wide_problems_are_warned() {
        let run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
        let h = assess(&run, Some(1.1), None);
        assert!(h.trusted && h.warnings.is_empty(), "{h:?}");
        assert!((h.rejected_share.unwrap() - 30.0 / 630.0).abs() < 1e-12);
        let h = assess(&run, Some(4.0), Some("frame 29: the filter diverged"));
        let kinds: Vec<WarningKind> = h.warnings.iter().map(|w| w.kind).collect();
        assert_eq!(kinds, vec![WarningKind::Inconsistent, WarningKind::Failed]);
        let noisy: Vec<FrameReport> = (0..30).map(|f| line(f, 10, 10)).collect();
        assert_eq!(assess(&noisy, None, None).warnings[0].kind, WarningKind::Rejections);
    }

    #[test]
    fn a_full_state_is_said_with_its_frames_and_does_not_spoil_the_trust() {
        let mut run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
        for f in &mut run[12..20] {
            f.features_in_state = crate::spec::filter::MAX_STATE_FEATURES;
        }
        let h = assess(&run, Some(1.0), None);
        assert!(h.trusted, "{h:?}");
        assert_eq!(
            (h.warnings.len(), h.warnings[0].kind, h.warnings[0].frames),
            (2, WarningKind::StateLimit, [12, 19])
        );
        // 6013² · 40 operations a step: slow too.
        assert_eq!((h.warnings[1].kind, h.warnings[1].frames), (WarningKind::SlowSteps, [12, 19]));
        assert!(h.warnings[0].message.starts_with("frames 12–19: the state held its limit of 1000 features"));
    }

    #[test]
    fn the_step_cost_is_n_squared_m_and_over_budget_steps_are_said() {
        // n = 613 (100 inverse-depth features), 50 measured: 613 · 614 · 100.
        assert_eq!(estimated_step_flops(100, 50), 613.0 * 614.0 * 100.0);
        assert!(estimated_step_flops(100, 50) < STEP_FLOP_BUDGET, "the default cap is within the budget");
        assert!(estimated_step_flops(200, 60) < STEP_FLOP_BUDGET);
        let mut run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
        assert!(assess(&run, Some(1.0), None).warnings.is_empty(), "20 features, 20 measured");
        for (i, f) in run[10..16].iter_mut().enumerate() {
            f.features_in_state = 400 + 50 * i;
            f.measured = 300;
        }
        // Within the budget just below it: 13 + 6·191 = 1159, 1159 · 1160 · 2 · 74 ≈ 1.99·10⁸.
        run[20].features_in_state = 191;
        run[20].measured = 74;
        assert!(estimated_step_flops(191, 74) < STEP_FLOP_BUDGET && estimated_step_flops(191, 75) > STEP_FLOP_BUDGET);
        let h = assess(&run, Some(1.0), None);
        assert!(h.trusted, "{h:?}");
        assert_eq!((h.warnings.len(), h.warnings[0].kind, h.warnings[0].frames), (1, WarningKind::SlowSteps, [10, 15]));
        let m = &h.warnings[0].message;
        assert!(m.starts_with("frames 10–15: 6 steps cost more than 2e8 operations each (up to 9.2e9 at frame 15, 650 features in the state, 300 measured"), "{m}");
        run[21].features_in_state = 191;
        run[21].measured = 75;
        assert_eq!(assess(&run, Some(1.0), None).warnings[0].frames, [10, 21], "one more over the budget");
    }
}
