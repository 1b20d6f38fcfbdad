//! The benchmark case of `cargo bench --bench step` and of `benches/wasm-step.mjs` (the same
//! frames natively and in wasm): the filter on `examples/scenes/room-loop.json` (a 1,000-frame
//! loop through a room whose walls carry 1,000 points) just before a frame at which it holds a
//! given number of inverse-depth features and measures about a given number; the bench steps a
//! stretch of [`STRETCH`] frames from there. Timing is the caller's (the core has no clock).

use crate::ekf::{Config, Slam};
#[allow(unused_imports)]
use crate::prelude::*;
use crate::run::{Truth, init_from_truth};
use crate::scene::{Scene, simulate};
use crate::tracks::Tracks;

/// Consecutive frames stepped per timing, so that one step is the mean over a stretch of the run.
pub const STRETCH: u32 = 20;

/// A filter about to step a stretch of frames with a given state size.
#[derive(Clone, Debug)]
pub struct StepCase {
    slam: Slam,
    frame: u32,
    tracks: Tracks,
    measured: usize,
}

impl StepCase {
    /// The filter on `scene_json` (room-loop's) with `max_features = n_features`,
    /// `target_measured = target_measured`, no deletion for being unmeasured (so that the state
    /// keeps features out of view), no conversion to XYZ, just before the first frame at which it
    /// holds `n_features` features and measures within ±⅙ of `min(target_measured, n_features)`
    /// (at least ⅚ of it, at most 7/6 of the target), with a whole stretch left after it.
    pub fn new(scene_json: &str, n_features: usize, target_measured: usize) -> Result<StepCase, String> {
        let scene = Scene::from_json(scene_json).map_err(|e| e.to_string())?;
        let mut config = Config::from_json(scene_json).map_err(|e| e.to_string())?;
        let sim = simulate(&scene);
        init_from_truth(&mut config, &Truth::from_frames(&sim.truth), 0).map_err(|e| e.to_string())?;
        config.filter.max_features = Some(n_features);
        config.filter.target_measured = Some(target_measured);
        config.filter.max_missed = u32::MAX;
        config.filter.linearity_threshold = 0.0;
        let wanted = target_measured.min(n_features);
        let (lo, hi) = (wanted * 5 / 6, target_measured * 7 / 6);
        let frames = sim.truth.len() as u32;
        let mut slam = Slam::new(config.camera, config.filter);
        for frame in 0..frames {
            let before = slam.clone();
            let e = slam.step(frame, sim.tracks.frame(frame)).map_err(|e| e.to_string())?;
            if e.features_in_state == n_features
                && (lo..=hi).contains(&e.measured)
                && frame > 0
                && frame + STRETCH < frames
            {
                return Ok(StepCase { slam: before, frame, tracks: sim.tracks, measured: e.measured });
            }
        }
        Err(format!("no frame with {n_features} features and {lo}–{hi} measured"))
    }

    /// The filter before the first frame of the stretch.
    pub fn slam(&self) -> &Slam {
        &self.slam
    }

    /// The first frame of the stretch.
    pub fn frame(&self) -> u32 {
        self.frame
    }

    /// The tracks.
    pub fn tracks(&self) -> &Tracks {
        &self.tracks
    }

    /// The state's size at the first frame, `13 + 6 · features`.
    pub fn dim(&self) -> usize {
        self.slam.state().dim()
    }

    /// The number measured at the first frame.
    pub fn measured(&self) -> usize {
        self.measured
    }

    /// Steps `slam` (a clone of [`StepCase::slam`]) over the stretch.
    pub fn stretch(&self, mut slam: Slam) -> Result<Slam, String> {
        for f in self.frame..self.frame + STRETCH {
            slam.step(f, self.tracks.frame(f)).map_err(|e| e.to_string())?;
        }
        Ok(slam)
    }
}
