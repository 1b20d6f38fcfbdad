//! The report of a run: its per-frame lines, its metrics against the truth, its outputs.

use super::frame::FrameReport;
use super::health::Health;
use super::{SETTLE_FRAMES, Truth};
pub use crate::ekf::MapPoint;
use crate::ekf::{Parametrization, SlamError};
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::metrics::{self, Sim3};
#[allow(unused_imports)]
use crate::prelude::*;
use alloc::collections::BTreeMap;
use nalgebra::Vector3;
use serde::Serialize;

/// Summary numbers of a run; those that need the truth are `null` without it.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Frames processed.
    pub frames: usize,
    /// Length of the true trajectory over the frames with truth.
    pub trajectory_length: Option<f64>,
    /// RMS position error without alignment.
    pub ate_rmse: Option<f64>,
    /// RMS position error after the Umeyama Sim(3) alignment of the estimate onto the truth.
    pub ate_rmse_sim3: Option<f64>,
    /// The scale of that alignment.
    pub sim3_scale: Option<f64>,
    /// RMS error of the converged (XYZ) map points, after the same alignment.
    pub map_rmse_sim3: Option<f64>,
    /// How many points that is.
    pub map_points: usize,
    /// RMS over all measured coordinates of all frames, pixels.
    pub reprojection_rms: Option<f64>,
    /// Mean over frames of NIS / dof (1 for a consistent filter).
    pub mean_nis: Option<f64>,
    /// Mean over frames of the position NEES (3 for a consistent filter).
    pub mean_nees: Option<f64>,
    /// Mean over frames of the orientation NEES (3 for a consistent filter).
    pub mean_nees_orientation: Option<f64>,
    /// Mean over frames of the pose NEES (6 for a consistent filter).
    pub mean_nees_pose: Option<f64>,
    /// The estimate's scale against the truth at the last frame ([`FrameReport::scale`]).
    pub scale: Option<f64>,
    /// The filter's own relative σ of that scale at the last frame ([`FrameReport::scale_std`]).
    pub scale_std: Option<f64>,
    /// Share of the frames with both where the true distance from the start lies within the
    /// filter's 2σ of its estimate ([`FrameReport::scale_within`]: `|scale − 1| ≤ 2 scale_std ·
    /// scale`; about 0.95 when the filter's scale σ is honest).
    pub scale_in_2sigma: Option<f64>,
    /// Frames left out of the `_settled` values.
    pub settle_frames: u32,
    /// `reprojection_rms` from frame `first + settle_frames` on.
    pub reprojection_rms_settled: Option<f64>,
    /// `mean_nis` from frame `first + settle_frames` on.
    pub mean_nis_settled: Option<f64>,
    /// `mean_nees` from frame `first + settle_frames` on.
    pub mean_nees_settled: Option<f64>,
    /// Observations rejected over the run.
    pub rejected: usize,
    /// Of which by the χ² gate.
    pub rejected_by_gate: usize,
    /// Of which by 1-point RANSAC.
    pub rejected_by_ransac: usize,
}

/// Wall-clock time of the run, as measured by the caller's clock.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    /// The whole run, ms.
    pub total_ms: f64,
    /// Median time of one `step`, ms.
    pub step_ms_median: f64,
    /// Slowest `step`, ms.
    pub step_ms_max: f64,
}

/// The report of a run (`monoslam run --report`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Summary numbers.
    pub metrics: Metrics,
    /// One entry per processed frame.
    pub per_frame: Vec<FrameReport>,
    /// Time.
    pub timing: Timing,
    /// The numerical failure that ended the run early, if any.
    pub error: Option<String>,
    /// Whether the run can be trusted, and why not.
    pub health: Health,
}

impl Report {
    /// Whether every number in the report is finite (serde_json would write NaN as `null`, so
    /// this is checked on the values themselves).
    pub fn is_finite(&self) -> bool {
        let ok = |v: &Option<f64>| v.is_none_or(f64::is_finite);
        let m = &self.metrics;
        let metrics_ok = [
            m.trajectory_length,
            m.ate_rmse,
            m.ate_rmse_sim3,
            m.sim3_scale,
            m.map_rmse_sim3,
            m.reprojection_rms,
            m.mean_nis,
            m.mean_nees,
            m.mean_nees_orientation,
            m.mean_nees_pose,
            m.scale,
            m.scale_std,
            m.scale_in_2sigma,
            m.reprojection_rms_settled,
            m.mean_nis_settled,
            m.mean_nees_settled,
        ]
        .iter()
        .all(ok);
        let frames_ok = self.per_frame.iter().all(|f| {
            f.position.iter().chain(&f.rotation).all(|v| v.is_finite())
                && [
                    f.reprojection_rms,
                    f.nis,
                    f.position_error,
                    f.nees,
                    f.nees_orientation,
                    f.nees_pose,
                    f.scale_std,
                    f.scale,
                ]
                .iter()
                .all(ok)
        });
        let t = &self.timing;
        metrics_ok && frames_ok && [t.total_ms, t.step_ms_median, t.step_ms_max].iter().all(|v| v.is_finite())
    }
}

/// Everything a run produces.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The report.
    pub report: Report,
    /// The estimated trajectory, one pose per processed frame.
    pub trajectory: Vec<StampedPose>,
    /// The map in the final state.
    pub map: Vec<MapPoint>,
    /// Features deleted along the way, at their last estimate.
    pub retired: Vec<MapPoint>,
    /// The Sim(3) alignment of the estimate onto the truth, if there was truth.
    pub alignment: Option<Sim3>,
    /// The failure that ended the run early; the outputs cover the frames before it.
    pub failure: Option<SlamError>,
}

/// Every feature the run estimated, once: the map of the final state, then the features deleted
/// along the way that are not in it (a track's feature may be deleted and initialised again; its
/// latest estimate is kept).
pub fn every_feature<'a>(map: &'a [MapPoint], retired: &'a [MapPoint]) -> Vec<&'a MapPoint> {
    let mut seen: alloc::collections::BTreeSet<u32> = map.iter().map(|p| p.id).collect();
    let mut all: Vec<&MapPoint> = map.iter().collect();
    for p in retired.iter().rev() {
        if seen.insert(p.id) {
            all.push(p);
        }
    }
    all
}

impl RunOutput {
    /// [`every_feature`] of this run.
    pub fn every_feature(&self) -> Vec<&MapPoint> {
        every_feature(&self.map, &self.retired)
    }
}

/// The metrics of a run from its report lines, its map and the truth.
pub(crate) fn evaluate(
    per_frame: &[FrameReport],
    map: &[MapPoint],
    retired: &[MapPoint],
    truth: Option<&Truth>,
    truth_points: Option<&[IdPoint]>,
) -> (Metrics, Option<Sim3>) {
    let (mut est_pos, mut true_pos) = (Vec::new(), Vec::new());
    for f in per_frame {
        if let Some(t) = truth.and_then(|t| t.poses.get(&f.frame)) {
            est_pos.push(Vector3::from(f.position));
            true_pos.push(t.position);
        }
    }
    let settle_from = per_frame.first().map_or(0, |e| e.frame + SETTLE_FRAMES);
    let (mut all, mut settled) = (Totals::default(), Totals::default());
    for f in per_frame {
        all.push(f);
        if f.frame >= settle_from {
            settled.push(f);
        }
    }

    let last_scale = per_frame.iter().rev().find_map(|f| Some((f.scale?, f.scale_std?)));
    let ate_sim3 = metrics::ate_sim3(&est_pos, &true_pos);
    let alignment = ate_sim3.map(|(_, s)| s);
    let (map_rmse_sim3, map_points) = match (alignment, truth_points) {
        (Some(sim), Some(points)) if !sim.collinear => {
            let by_id: BTreeMap<u32, Vector3<f64>> = points.iter().map(|p| (p.id, p.position)).collect();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for p in every_feature(map, retired) {
                if p.kind != Parametrization::Xyz {
                    continue;
                }
                if let (Some(pos), Some(t)) = (p.position, by_id.get(&p.id)) {
                    a.push(sim.apply(&Vector3::from(pos)));
                    b.push(*t);
                }
            }
            (metrics::rmse(&a, &b), a.len())
        }
        _ => (None, 0),
    };
    let metrics = Metrics {
        frames: per_frame.len(),
        trajectory_length: (!true_pos.is_empty()).then(|| metrics::path_length(&true_pos)),
        ate_rmse: metrics::rmse(&est_pos, &true_pos),
        ate_rmse_sim3: ate_sim3.map(|(a, _)| a),
        sim3_scale: alignment.map(|s| s.scale),
        map_rmse_sim3,
        map_points,
        reprojection_rms: all.reprojection_rms(),
        mean_nis: all.mean_nis_per_dof(),
        mean_nees: all.mean_nees(),
        mean_nees_orientation: ratio(all.nees_orientation),
        mean_nees_pose: ratio(all.nees_pose),
        scale: last_scale.map(|f| f.0),
        scale_std: last_scale.map(|f| f.1),
        scale_in_2sigma: ratio(all.scale_inside),
        settle_frames: SETTLE_FRAMES,
        reprojection_rms_settled: settled.reprojection_rms(),
        mean_nis_settled: settled.mean_nis_per_dof(),
        mean_nees_settled: settled.mean_nees(),
        rejected: all.rejected,
        rejected_by_gate: all.rejected_by_gate,
        rejected_by_ransac: all.rejected_by_ransac,
    };
    (metrics, alignment)
}

/// Running sums over report lines, in frame order: what the report's means and the page's live
/// summary are computed from (so both are one definition, and exact whatever the page draws).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Totals {
    /// Lines added.
    pub frames: usize,
    /// `Σ rms² · dof` over frames with measurements (dof = 2 × measured).
    reprojection_sq: f64,
    /// `Σ dof` over the same frames.
    reprojection_dof: usize,
    /// `Σ NIS/dof` and its count.
    nis_per_dof: (f64, usize),
    /// `Σ NEES` and its count.
    nees: (f64, usize),
    /// `Σ ‖r̂ − r‖²` and its count.
    error_sq: (f64, usize),
    /// `Σ` orientation NEES and its count.
    nees_orientation: (f64, usize),
    /// `Σ` pose NEES and its count.
    nees_pose: (f64, usize),
    /// Frames with the true scale within the filter's 2σ, of those with a scale and its σ.
    scale_inside: (f64, usize),
    /// Observations rejected over the lines.
    pub rejected: usize,
    /// Of which by the gate.
    pub rejected_by_gate: usize,
    /// Of which by 1-point RANSAC.
    pub rejected_by_ransac: usize,
}

impl Totals {
    /// Adds a line.
    pub fn push(&mut self, f: &FrameReport) {
        self.frames += 1;
        if let Some(r) = f.reprojection_rms {
            self.reprojection_sq += r * r * f.nis_dof as f64;
            self.reprojection_dof += f.nis_dof;
        }
        if let Some(v) = f.nis_per_dof() {
            self.nis_per_dof.0 += v;
            self.nis_per_dof.1 += 1;
        }
        if let Some(v) = f.nees {
            self.nees.0 += v;
            self.nees.1 += 1;
        }
        if let Some(e) = f.position_error {
            self.error_sq.0 += e * e;
            self.error_sq.1 += 1;
        }
        for (sum, v) in [(&mut self.nees_orientation, f.nees_orientation), (&mut self.nees_pose, f.nees_pose)] {
            if let Some(v) = v {
                sum.0 += v;
                sum.1 += 1;
            }
        }
        if let Some(inside) = f.scale_within(2.0) {
            self.scale_inside.0 += f64::from(u8::from(inside));
            self.scale_inside.1 += 1;
        }
        self.rejected += f.rejected;
        self.rejected_by_gate += f.rejected_by_gate;
        self.rejected_by_ransac += f.rejected_by_ransac;
    }

    /// The reprojection RMS pooled over every measured coordinate, `√(Σ rms² · dof / Σ dof)`, px.
    pub fn reprojection_rms(&self) -> Option<f64> {
        (self.reprojection_dof > 0).then(|| (self.reprojection_sq / self.reprojection_dof as f64).sqrt())
    }

    /// The mean over frames of NIS/dof (1 for a consistent filter).
    pub fn mean_nis_per_dof(&self) -> Option<f64> {
        ratio(self.nis_per_dof)
    }

    /// The mean over frames of the position NEES (3 for a consistent filter).
    pub fn mean_nees(&self) -> Option<f64> {
        ratio(self.nees)
    }

    /// Frames with a NIS (with measurements) and with a NEES (with truth).
    pub fn nis_and_nees_frames(&self) -> (usize, usize) {
        (self.nis_per_dof.1, self.nees.1)
    }

    /// RMS of the position error without alignment, m.
    pub fn ate_raw(&self) -> Option<f64> {
        ratio(self.error_sq).map(f64::sqrt)
    }
}

fn ratio((sum, n): (f64, usize)) -> Option<f64> {
    (n > 0).then(|| sum / n as f64)
}
