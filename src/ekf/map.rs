//! Map management, after the update of each frame:
//! - every feature's tallies: in how many frames it was predicted, and measured;
//! - deletion of the features unmeasured for more than `max_missed` frames, and of those used in
//!   fewer than `delete_below_ratio` of the frames they were predicted in (after `delete_after`
//!   such frames); they are kept, at their last estimate, in [`Slam::retired`];
//! - conversion to XYZ of the inverse-depth features whose linearity index is below
//!   `linearity_threshold`;
//! - initialisation of new features from this frame's observations of unknown ids (with
//!   `init_max_displacement`, only those that moved less than that since the last frame), best
//!   spread over a [`GRID`]×[`GRID`] division of the image first, until `target_measured` are
//!   measured, within `max_features`.

use super::config::{Initialization, Linearization};
use super::frame::{MeasurementInfo, MeasurementStatus};
use super::inverse_depth::{InverseDepth, initialise, linearity_index};
use super::measurement::Parametrization;
use super::motion::R;
use super::slam::Slam;
use super::state::{DepthPrior, Fate};
use super::trace::Linearity;
use super::update::Measurement;
#[allow(unused_imports)]
use crate::prelude::*;
use crate::spec::filter::MAX_STATE_FEATURES;
use crate::tracks::Observation;
use nalgebra::Vector2;

/// The image is divided into this many cells per side to spread new features.
const GRID: usize = 4;

/// Features initialised together with one shared depth of the scene ([`DepthPrior::Shared`]:
/// the first frame, or a frame where every track was lost): the frame, and the variance of each
/// one's own spread about that depth given so far ([`Slam::widen_shared_spreads`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct SharedBatch {
    pub frame: u32,
    pub spread_variance: f64,
}

impl Slam {
    /// Counts the frame for every predicted feature (`candidates`) and, as measured, for those of
    /// the update (`accepted`).
    pub(super) fn count_measurements(&mut self, frame: u32, candidates: &[Measurement], accepted: &[Measurement]) {
        for m in candidates {
            let i = self.state.index_of(m.feature_id).expect("predicted features are in the state");
            self.state.feature_mut(i).times_predicted += 1;
        }
        for m in accepted {
            let i = self.state.index_of(m.feature_id).expect("measured features are in the state");
            let f = self.state.feature_mut(i);
            f.last_measured = frame;
            f.times_measured += 1;
        }
    }

    /// Deletes and converts features; returns how many of each.
    pub(super) fn delete_and_convert(&mut self, frame: u32) -> (usize, usize) {
        let travelled = self.travelled_direction();
        let mut fates = Vec::with_capacity(self.state.features().len());
        let tracing = self.tracing();
        let mut linearity = Vec::new();
        for (i, f) in self.state.features().iter().enumerate() {
            let unreliable = f.times_predicted > self.config.delete_after
                && f64::from(f.times_measured) < self.config.delete_below_ratio * f64::from(f.times_predicted);
            let fate = if frame - f.last_measured > self.config.max_missed || unreliable {
                Fate::Delete
            } else if f.kind == Parametrization::InverseDepth {
                let (_, index) = self.linearity(i, travelled);
                let converted = index < self.config.linearity_threshold;
                if tracing {
                    linearity.push(Linearity { feature: f.id, index, converted });
                }
                if converted { Fate::Convert } else { Fate::Keep }
            } else {
                Fate::Keep
            };
            fates.push(fate);
        }
        let deleted = fates.iter().filter(|f| **f == Fate::Delete).count();
        let converted = fates.iter().filter(|f| **f == Fate::Convert).count();
        let mut deleted_ids = Vec::new();
        for (i, fate) in fates.iter().enumerate() {
            if *fate == Fate::Delete {
                let point = self.map_point(i);
                deleted_ids.push(point.id);
                self.retired.push(point);
            }
        }
        if let Some(trace) = self.trace.as_mut() {
            trace.pending_map = (deleted_ids, linearity);
        }
        self.state.restructure(&fates);
        (deleted, converted)
    }

    /// Inverse-depth feature `i`'s σ of ρ as the conversion tests it and its linearity index
    /// `L` against the camera now; `travelled` is [`Slam::travelled_direction`].
    pub(super) fn linearity(&self, i: usize, travelled: Option<(nalgebra::Vector3<f64>, f64)>) -> (f64, f64) {
        let f = self.state.features()[i];
        let y = InverseDepth::from_column_slice(self.state.feature_mean(i));
        let rho = f.offset + 5;
        let mut rho_var = self.state.p[(rho, rho)];
        if let (Linearization::ObservabilityConstrained, Some((u, d_var))) = (self.config.linearization, travelled) {
            // An honest covariance holds the scale's uncertainty in every depth; along the
            // scale the measurements are exactly invariant, in XYZ as in inverse depth, so
            // the linearity that matters is the depth's given the scale: given the
            // distance travelled from the start, d = uᵀ(r − r⁰).
            let cov: f64 = (0..3).map(|j| u[j] * self.state.p[(R + j, rho)]).sum();
            rho_var -= cov * cov / d_var;
        }
        let rho_std = rho_var.max(0.0).sqrt();
        (rho_std, linearity_index(&y, rho_std, &self.state.camera().position))
    }

    /// The direction `u` of the camera from its start and the variance of the distance along it,
    /// `uᵀ P_rr u` (`None` at the start or with no variance).
    pub(super) fn travelled_direction(&self) -> Option<(nalgebra::Vector3<f64>, f64)> {
        let d = self.state.camera().position - self.config.initial_position;
        let n = d.norm();
        if !(n > 0.0) {
            return None;
        }
        let u = d / n;
        let p_rr = self.state.p.fixed_view::<3, 3>(R, R);
        let var = u.dot(&(p_rr * u));
        (var > 0.0).then_some((u, var))
    }

    /// The observations of unknown ids (`new_ids`, indices into `observations`) that may start a
    /// feature: with `init_max_displacement`, after the first frame, only those observed in the
    /// last frame stepped less than that many pixels away.
    pub(super) fn initialisable(
        &self,
        observations: &[Observation],
        new_ids: Vec<usize>,
        first_frame: bool,
    ) -> Vec<usize> {
        match self.config.init_max_displacement {
            Some(max) if !first_frame => new_ids
                .into_iter()
                .filter(|&k| {
                    let o = &observations[k];
                    self.previous.get(&o.feature).is_some_and(|&(u, v)| (o.u - u).hypot(o.v - v) < max)
                })
                .collect(),
            _ => new_ids,
        }
    }

    /// Chooses and initialises new features among this frame's observations of unknown ids.
    pub(super) fn initialise_features(
        &mut self,
        frame: u32,
        observations: &[Observation],
        new_ids: &[usize],
        accepted: &[Measurement],
        infos: &mut [MeasurementInfo],
    ) -> usize {
        let cap = self.config.max_features.map_or(MAX_STATE_FEATURES, |m| m.min(MAX_STATE_FEATURES));
        let room = cap.saturating_sub(self.state.features().len());
        let want = self.config.target_measured.map_or(usize::MAX, |t| t.saturating_sub(accepted.len()));
        let count = room.min(want).min(new_ids.len());
        if count == 0 {
            return 0;
        }
        // Spread: repeatedly take a candidate from the least occupied image cell.
        let cell = |u: f64, v: f64| {
            let cx = ((u / self.camera.width as f64) * GRID as f64).clamp(0.0, (GRID - 1) as f64) as usize;
            let cy = ((v / self.camera.height as f64) * GRID as f64).clamp(0.0, (GRID - 1) as f64) as usize;
            cy * GRID + cx
        };
        let mut occupancy = [0usize; GRID * GRID];
        for m in accepted {
            occupancy[cell(m.z.x, m.z.y)] += 1;
        }
        let mut per_cell: Vec<Vec<usize>> = vec![Vec::new(); GRID * GRID];
        for &k in new_ids {
            per_cell[cell(observations[k].u, observations[k].v)].push(k);
        }
        for list in &mut per_cell {
            // Lowest id first within a cell; popped from the end.
            list.sort_by_key(|&k| core::cmp::Reverse(observations[k].feature));
        }
        let c = self.state.camera();
        let (rho0, prior) = self.depth_prior(accepted);
        let mut chosen = Vec::with_capacity(count);
        while chosen.len() < count {
            let best = (0..GRID * GRID).filter(|&i| !per_cell[i].is_empty()).min_by_key(|&i| (occupancy[i], i));
            let Some(i) = best else { break };
            let k = per_cell[i].pop().expect("the cell has candidates");
            let o = &observations[k];
            // A pixel the lens model cannot undistort (far outside the image) gives no ray.
            let Some(f) = initialise(&self.camera, &c.position, c.rotation, &Vector2::new(o.u, o.v), rho0) else {
                infos[k].status = MeasurementStatus::Ignored;
                continue;
            };
            occupancy[i] += 1;
            chosen.push((o.feature, f));
            infos[k].status = MeasurementStatus::Initialised;
        }
        chosen.sort_by_key(|(id, _)| *id);
        self.state.add_features(&chosen, self.config.pixel_std.powi(2), &prior, frame);
        if self.config.initialization == Initialization::Xyz {
            // Straight into XYZ: the features just added are the last ones.
            let n = self.state.features().len();
            let fates: Vec<Fate> =
                (0..n).map(|i| if i + chosen.len() >= n { Fate::Convert } else { Fate::Keep }).collect();
            self.state.restructure(&fates);
        }
        if let DepthPrior::Shared { variance, .. } = prior {
            self.shared_batches.push(SharedBatch { frame, spread_variance: variance });
        }
        chosen.len()
    }

    /// With `shared_spread_follows_depth`: each feature of a shared-depth batch ([`SharedBatch`]) has its own spread about the scene's
    /// depth, `relative_inverse_depth` times that depth; at its initialisation the depth was only
    /// the prior `ρ₀`, where the EKF linearised `ρᵢ = λ (1 + εᵢ)` (so each got `ratio · ρ₀`).
    /// Once the batch's mean `ρ̂` is larger (the scene nearer than `ρ₀` says), each one's
    /// variance gains `ratio² (ρ̂² − given)`: the spread follows the estimated depth, as a new
    /// feature's relative prior does (`ratio · ι̅`). It is only ever widened — variance added,
    /// no information — and a batch whose features are all converted or deleted is done with.
    pub(super) fn widen_shared_spreads(&mut self) {
        let Some(ratio) = self.config.relative_inverse_depth.filter(|_| self.config.shared_spread_follows_depth) else {
            return;
        };
        let state = &mut self.state;
        let in_batch =
            |f: &super::state::Feature, frame: u32| f.first_frame == frame && f.kind == Parametrization::InverseDepth;
        // Every frame: two passes over the features instead of a list of the batch's entries.
        self.shared_batches.retain_mut(|batch| {
            let (sum, count) = state
                .features()
                .iter()
                .filter(|f| in_batch(f, batch.frame))
                .fold((0.0, 0usize), |(s, n), f| (s + state.x[f.offset + 5], n + 1));
            if count == 0 {
                return false;
            }
            let target = (ratio * sum / count as f64).powi(2);
            if target > batch.spread_variance {
                for i in 0..state.features().len() {
                    let f = state.features()[i];
                    if in_batch(&f, batch.frame) {
                        state.p[(f.offset + 5, f.offset + 5)] += target - batch.spread_variance;
                    }
                }
                batch.spread_variance = target;
            }
            true
        });
    }

    /// The mean and prior of new features' inverse depth (`filter.relative_inverse_depth`): with
    /// a ratio, relative to the mean inverse distance of the features measured in this frame,
    /// or, when none is (the first frame; a frame where every track was lost), one shared depth
    /// `ρ₀ ± σ_ρ` of the scene with each feature's spread `ratio · ρ₀` about it; without, the
    /// independent `ρ₀ ± σ_ρ` of each (Civera et al. 2008).
    fn depth_prior(&self, accepted: &[Measurement]) -> (f64, DepthPrior) {
        let (rho0, std) = (self.config.initial_inverse_depth, self.config.inverse_depth_std);
        let Some(ratio) = self.config.relative_inverse_depth else {
            return (rho0, DepthPrior::Independent { variance: std * std });
        };
        let measured: Vec<usize> = accepted.iter().filter_map(|m| self.state.index_of(m.feature_id)).collect();
        match self.state.mean_inverse_distance(&measured) {
            Some((mean, gradient)) => (mean, DepthPrior::Relative { variance: (ratio * mean).powi(2), gradient }),
            None => (rho0, DepthPrior::Shared { variance: (ratio * rho0).powi(2), shared_variance: std * std }),
        }
    }

    /// Keeps this frame's observations for the next frame's `init_max_displacement`.
    pub(super) fn remember_observations(&mut self, observations: &[Observation]) {
        self.previous = observations.iter().map(|o| (o.feature, (o.u, o.v))).collect();
    }
}
