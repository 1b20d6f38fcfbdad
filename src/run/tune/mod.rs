//! [`tune`]: the process and measurement noise suggested for a track file without ground truth.
//!
//! Each candidate is a whole run of the filter over the tracks (or their first frames), started
//! from the config's initial state; only the innovations judge it, never a truth:
//!
//! - a candidate is **admissible** when the run did not fail, it rejected (χ² gate + 1-point
//!   RANSAC) at most [`TuneOptions::max_rejected_share`] of the observations of state features,
//!   and it lost no frame after the first [`SETTLE_FRAMES`] — a frame is *lost* when it had no
//!   accepted measurement, when more than half of its observations were rejected (with a 95 %
//!   gate a consistent filter rejects 5 %; a majority rejected means the prediction missed: the
//!   process noise is too small for the motion), or when the gate's recovery had to inflate the
//!   process noise to find the measurements at all (the same miss, caught);
//! - its **score** is `|ln(mean NIS/dof ÷ E)|`, where `E` is what a consistent filter's mean
//!   NIS/dof is with the config's gate: the gate drops the largest innovations, so the accepted
//!   ones are a χ²₂ truncated at `g`, whose mean per dof is `1 − (g/2)e^{−g/2}/(1 − e^{−g/2})`
//!   (0.843 at the 95 % gate; 1 without a gate).
//!
//! NIS/dof is governed by the measurement noise (it scales as 1/σ²), hardly by the process noise
//! once that is large enough for the motion, so the search is a 1-D search per parameter:
//!
//! 1. the pixel σ at the config's process noise (best score); when none fits (score within
//!    [`TuneOptions::fit_tolerance`], admissible), that process noise is too small for the motion
//!    and stage 1 runs again at the next larger one;
//! 2. the process noise σ_a = σ_α at that pixel σ: among the admissible ones scoring within
//!    [`TuneOptions::tie_tolerance`] of the best, the config's own, else the default's, else the
//!    smallest — the innovations cannot tell tied values apart; what differs between them is scale
//!    drift, which no innovation shows, and more process noise than the motion needs lets it grow;
//! 3. the pixel σ again at that process noise.

use super::{RunError, RunOptions, Runner, SETTLE_FRAMES, Timing};
use crate::ekf::Config;
#[allow(unused_imports)]
use crate::prelude::*;
use crate::spec::filter::FilterConfig;
use crate::tracks::Tracks;
use serde::Serialize;

/// What [`tune`] searches and how it judges.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneOptions {
    /// Candidate process noises σ_a = σ_α (m/s², rad/s²), increasing.
    pub accel_stds: Vec<f64>,
    /// Candidate measurement noises `pixel_std` (px), increasing.
    pub pixel_stds: Vec<f64>,
    /// Run only the first this many frames with observations (`None`: all).
    pub max_frames: Option<usize>,
    /// A candidate rejecting more than this share of the observations is not admissible.
    pub max_rejected_share: f64,
    /// Scores within this of the best (in `|ln|` units) are ties, settled by the config's σ_a
    /// when it is one of them, then the default's, else by the smaller σ_a.
    pub tie_tolerance: f64,
    /// A pixel σ explains the innovations when its score is at most this; when none does at a
    /// process noise, that process noise is too small for the motion.
    pub fit_tolerance: f64,
}

impl Default for TuneOptions {
    /// σ_a = σ_α over 1, 2, 4, …, 32; `pixel_std` over 0.5, 0.707, 1, 1.414, …, 4 (×√2, to
    /// three decimals); the first 600
    /// frames; at most 15 % rejected; ties within 0.1 (10 % in NIS/dof); a fit within 0.4 (half
    /// a step of the pixel grid, ln 2 / 2 = 0.35, and a margin).
    fn default() -> Self {
        TuneOptions {
            accel_stds: (0..6).map(|k| f64::from(1u32 << k)).collect(),
            pixel_stds: (0..7).map(|k| (1e3 * 2f64.powf(f64::from(k) / 2.0 - 1.0)).round() / 1e3).collect(),
            max_frames: Some(600),
            max_rejected_share: 0.15,
            tie_tolerance: 0.1,
            fit_tolerance: 0.4,
        }
    }
}

/// One candidate's run, in the figures it was judged by (camelCase when serialised, for JS).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Candidate {
    /// The search stage that ran it first: 1 pixel σ, 2 process noise, 3 pixel σ again.
    pub stage: u8,
    /// σ_a = σ_α.
    pub accel_std: f64,
    /// `pixel_std`, px.
    pub pixel_std: f64,
    /// Frames run.
    pub frames: usize,
    /// Mean NIS/dof (`None` when nothing was measured).
    pub mean_nis: Option<f64>,
    /// Share of the observations of state features rejected by the gate and RANSAC.
    pub rejected_share: f64,
    /// Frames after the first with no accepted measurement.
    pub blind_frames: usize,
    /// Frames after the first [`SETTLE_FRAMES`] with no accepted measurement or more than half
    /// of their observations rejected.
    pub lost_frames: usize,
    /// Reprojection RMS after the updates, px.
    pub reprojection_rms: Option<f64>,
    /// The numerical failure that ended the run, if any.
    pub error: Option<String>,
    /// Whether it is admissible (see the module).
    pub admissible: bool,
    /// `|ln(mean NIS/dof ÷ expected)|` (`None` without a NIS).
    pub score: Option<f64>,
}

/// The suggestion and every candidate behind it (camelCase when serialised, for JS).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Tuning {
    /// Every candidate run, in the order run.
    pub candidates: Vec<Candidate>,
    /// The index in `candidates` of the one chosen.
    pub chosen: usize,
    /// The mean NIS/dof a consistent filter has with the config's gate.
    pub expected_nis: f64,
    /// The config's filter with the chosen noises; every other field as given.
    #[serde(skip)]
    pub filter: FilterConfig,
}

impl Tuning {
    /// The chosen candidate.
    pub fn choice(&self) -> &Candidate {
        &self.candidates[self.chosen]
    }

    /// Whether the chosen candidate is admissible (otherwise none was, and the least bad one
    /// was chosen: fewest lost frames, then fewest rejected).
    pub fn admissible(&self) -> bool {
        self.choice().admissible
    }
}

/// The mean NIS/dof of a consistent filter whose 2-dof gate is `gate` (`None`: no gate): the
/// mean of a χ²₂ truncated at `g`, per dof, `1 − (g/2)e^{−g/2}/(1 − e^{−g/2})`.
pub fn expected_nis_per_dof(gate: Option<f64>) -> f64 {
    match gate {
        None => 1.0,
        Some(g) => {
            let tail = (-g / 2.0).exp();
            1.0 - (g / 2.0) * tail / (1.0 - tail)
        }
    }
}

/// Suggests σ_a = σ_α and `pixel_std` for `tracks` (see the module); `progress(done, total)`
/// counts candidate runs. Deterministic: the same input gives the same output.
pub fn tune(
    tracks: &Tracks,
    config: &Config,
    options: &TuneOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Tuning, RunError> {
    let (first, _) = tracks.frame_range().ok_or(RunError::NoObservations)?;
    // The candidate process noises, the config's own among them.
    let a0 = config.filter.linear_accel_std;
    let mut accels = options.accel_stds.clone();
    if !accels.contains(&a0) {
        accels.push(a0);
        accels.sort_by(f64::total_cmp);
    }
    let mut search = Search {
        tracks,
        config,
        options,
        first,
        expected: expected_nis_per_dof(config.filter.gate_chi2),
        candidates: Vec::new(),
        total: options.pixel_stds.len() * 2 + accels.len(),
        progress,
    };
    let p_sigmas = &options.pixel_stds;
    // Stage 1 at the config's process noise; when no pixel σ explains the innovations there, the
    // process noise is too small for the motion: stage 1 again at the next larger one.
    let mut a1 = a0;
    let p1 = loop {
        let stage1: Vec<usize> = p_sigmas.iter().map(|&p| search.run(1, a1, p)).collect::<Result<_, _>>()?;
        let best = search.best_pixel(&stage1);
        let fits = search.scored(best).is_some_and(|s| s <= options.fit_tolerance);
        match accels.iter().find(|&&a| a > a1) {
            Some(&a) if !fits => {
                search.total += p_sigmas.len();
                a1 = a;
            }
            _ => break search.candidates[best].pixel_std,
        }
    };
    let stage2: Vec<usize> = accels.iter().map(|&a| search.run(2, a, p1)).collect::<Result<_, _>>()?;
    let a2 = search.candidates[search.pick_accel(&stage2, &[a0, FilterConfig::default().linear_accel_std])].accel_std;
    let stage3: Vec<usize> = p_sigmas.iter().map(|&p| search.run(3, a2, p)).collect::<Result<_, _>>()?;
    let chosen = search.best_pixel(&stage3);
    let total = search.total;
    (search.progress)(total, total);
    let c = &search.candidates[chosen];
    let filter = FilterConfig {
        linear_accel_std: c.accel_std,
        angular_accel_std: c.accel_std,
        pixel_std: c.pixel_std,
        ..config.filter.clone()
    };
    Ok(Tuning { expected_nis: search.expected, candidates: search.candidates, chosen, filter })
}

struct Search<'a, 'p> {
    tracks: &'a Tracks,
    config: &'a Config,
    options: &'a TuneOptions,
    first: u32,
    expected: f64,
    candidates: Vec<Candidate>,
    total: usize,
    progress: &'p mut dyn FnMut(usize, usize),
}

impl Search<'_, '_> {
    /// The candidate `(accel, pixel)`, run unless it already was; its index.
    fn run(&mut self, stage: u8, accel: f64, pixel: f64) -> Result<usize, RunError> {
        if let Some(i) = self.candidates.iter().position(|c| c.accel_std == accel && c.pixel_std == pixel) {
            self.total -= 1;
            return Ok(i);
        }
        let mut config = self.config.clone();
        (config.filter.linear_accel_std, config.filter.angular_accel_std, config.filter.pixel_std) =
            (accel, accel, pixel);
        let mut runner = Runner::new(&config, RunOptions::default(), self.first)?;
        let frames = self.tracks.frames().take(self.options.max_frames.unwrap_or(usize::MAX));
        for f in frames {
            if runner.step(f.frame, f.observations).is_err() {
                break;
            }
        }
        let out = runner.finish(Timing::default());
        let mut c = judge(stage, accel, pixel, &out.report, self.first, self.expected);
        c.admissible &= c.rejected_share <= self.options.max_rejected_share;
        self.candidates.push(c);
        (self.progress)(self.candidates.len(), self.total);
        Ok(self.candidates.len() - 1)
    }

    /// The best-scoring admissible candidate of `indices` (ties to the larger pixel σ, the
    /// later one); without one, the least bad.
    fn best_pixel(&self, indices: &[usize]) -> usize {
        let admissible: Vec<usize> = indices.iter().copied().filter(|&i| self.scored(i).is_some()).collect();
        match admissible.iter().copied().min_by(|&a, &b| self.score(a).total_cmp(&self.score(b)).then(b.cmp(&a))) {
            Some(i) => i,
            None => self.least_bad(indices),
        }
    }

    /// Of the admissible σ_a of `indices` scoring within the tie tolerance of the best of them:
    /// the first of `preferred` that is one, else the smallest; without an admissible one, the
    /// least bad.
    fn pick_accel(&self, indices: &[usize], preferred: &[f64]) -> usize {
        let best = indices.iter().filter_map(|&i| self.scored(i)).min_by(f64::total_cmp);
        let Some(best) = best else { return self.least_bad(indices) };
        let tied: Vec<usize> = indices
            .iter()
            .copied()
            .filter(|&i| self.scored(i).is_some_and(|s| s <= best + self.options.tie_tolerance))
            .collect();
        let accel = |i: usize| self.candidates[i].accel_std;
        preferred
            .iter()
            .find_map(|&a| tied.iter().copied().find(|&i| accel(i) == a))
            .or_else(|| tied.iter().copied().min_by(|&a, &b| accel(a).total_cmp(&accel(b))))
            .unwrap_or(indices[0])
    }

    /// Fewest lost frames, then the smallest rejected share, then the first.
    fn least_bad(&self, indices: &[usize]) -> usize {
        let key = |i: usize| {
            let c = &self.candidates[i];
            (c.error.is_some(), c.lost_frames, c.rejected_share)
        };
        indices
            .iter()
            .copied()
            .min_by(|&a, &b| {
                let (ka, kb) = (key(a), key(b));
                ka.0.cmp(&kb.0).then(ka.1.cmp(&kb.1)).then(ka.2.total_cmp(&kb.2)).then(a.cmp(&b))
            })
            .unwrap_or(0)
    }

    fn scored(&self, i: usize) -> Option<f64> {
        let c = &self.candidates[i];
        c.score.filter(|_| c.admissible)
    }

    fn score(&self, i: usize) -> f64 {
        self.candidates[i].score.unwrap_or(f64::INFINITY)
    }
}

/// A candidate's figures from its report; admissible unless it failed or lost a frame (the
/// rejected-share bound is the caller's).
fn judge(stage: u8, accel: f64, pixel: f64, report: &super::Report, first: u32, expected: f64) -> Candidate {
    let (mut used, mut rejected, mut blind, mut lost) = (0usize, 0usize, 0usize, 0usize);
    for f in &report.per_frame {
        let r = f.rejected_by_gate + f.rejected_by_ransac;
        used += f.measured;
        rejected += r;
        if f.frame == first {
            continue;
        }
        let no_measurement = f.measured == 0;
        blind += usize::from(no_measurement);
        if f.frame >= first + SETTLE_FRAMES && (no_measurement || 2 * r > f.measured + r || f.recoveries > 0) {
            lost += 1;
        }
    }
    let m = &report.metrics;
    let score = m.mean_nis.filter(|v| *v > 0.0 && v.is_finite()).map(|v| (v / expected).ln().abs());
    Candidate {
        stage,
        accel_std: accel,
        pixel_std: pixel,
        frames: report.per_frame.len(),
        mean_nis: m.mean_nis,
        rejected_share: if used + rejected > 0 { rejected as f64 / (used + rejected) as f64 } else { 0.0 },
        blind_frames: blind,
        lost_frames: lost,
        reprojection_rms: m.reprojection_rms,
        error: report.error.clone(),
        admissible: report.error.is_none() && lost == 0 && score.is_some(),
        score,
    }
}

#[cfg(test)]
mod tests;
