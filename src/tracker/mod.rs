//! The feature tracker: from grayscale frames to the tracks the filter reads
//! ([`crate::tracks`]), as `monoslam track` and the page's camera use it.
//!
//! Per frame: the live tracks are followed from the previous frame by pyramidal Lucas-Kanade
//! (`tracker.window`, `tracker.levels`), and each is kept only if its window passes the
//! minimum-eigenvalue test (`tracker.min_eigen`), the iteration converged inside the image, and
//! tracking its new position back to the previous frame lands within `tracker.fb_threshold`
//! pixels of where it started (the forward-backward check). With `tracker.affine_dissimilarity`
//! (the default), each track's patch as first seen is then aligned into the frame under an affine
//! warp from that position (`affine.rs`): the track moves to where its first appearance lands, so
//! that Lucas-Kanade's frame-to-frame translations do not drift where the patch's image scales
//! and turns, and it is dropped when the aligned patch no longer looks like its template. With a
//! camera and `tracker.gate_undistorted`, a track whose motion in undistorted pixels is farther than that from
//! the frame's median motion is dropped as well. Then, while fewer than `tracker.max_features`
//! tracks live, Shi-Tomasi corners (`tracker.quality` of the frame's best, `tracker.min_distance`
//! apart and from every live track, half a window from the edges) fill the cells of a
//! `grid_cols × grid_rows` grid that have fewer than their share, the strongest first. A new
//! track gets the next id: ids never repeat.
//!
//! Detection and Lucas-Kanade are those of the `optical-flow-lk` crate, run with its fixed-point
//! kernels (integer window sums, as OpenCV's): the same frames give the same tracks, bit for bit,
//! natively and in WebAssembly. Pure: frames in, tracks out; nothing here decodes a file.

mod affine;

use crate::geometry::Camera;
use crate::spec::TrackerConfig;
use crate::tracks::{Observation, Tracks};
use affine::{Alignment, Template};
use image::GrayImage;
use nalgebra::Vector2;
use optical_flow_lk::{DetectorContext, Grid, TrackKernel, TrackOptions, TrackParams, TrackStatus, TrackerContext};

/// The widest or tallest frame accepted, pixels.
pub const MAX_SIDE: u32 = 8192;
/// The most pixels a frame may have (50 megapixels: a 7 × 50 MB pyramid and gradient set).
pub const MAX_PIXELS: u64 = 50_000_000;

/// Why a frame (or a tracker) was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackerError {
    /// A frame size the tracker does not take.
    #[error("a {width}×{height} image: {why}")]
    BadSize {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
        /// What is wrong.
        why: String,
    },
    /// A frame whose byte count does not fit the tracker's size.
    #[error("frame {frame}: {found} bytes, but a {width}×{height} {what} frame has {expected}")]
    WrongLength {
        /// The frame's number.
        frame: u32,
        /// Bytes given.
        found: usize,
        /// Bytes expected.
        expected: usize,
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
        /// "grayscale" or "RGBA".
        what: &'static str,
    },
}

/// Checks a frame size against [`MAX_SIDE`] and [`MAX_PIXELS`].
pub fn check_size(width: u32, height: u32) -> Result<(), TrackerError> {
    let bad = |why: String| Err(TrackerError::BadSize { width, height, why });
    if width == 0 || height == 0 {
        return bad("a frame has at least one pixel".into());
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        return bad(format!("at most {MAX_SIDE} pixels wide and tall"));
    }
    if u64::from(width) * u64::from(height) > MAX_PIXELS {
        return bad(format!("at most {} megapixels", MAX_PIXELS / 1_000_000));
    }
    Ok(())
}

/// Grey from RGBA (or RGB) bytes: ITU-R BT.601 weights in integers, `(77 R + 150 G + 29 B + 128) / 256`,
/// so that every platform gives the same grey.
pub fn gray_from_rgb(r: u8, g: u8, b: u8) -> u8 {
    ((77 * u32::from(r) + 150 * u32::from(g) + 29 * u32::from(b) + 128) >> 8) as u8
}

/// What happened to the tracks so far, summed over frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TrackerStats {
    /// Frames tracked.
    pub frames: u32,
    /// Tracks started (corners detected).
    pub started: u64,
    /// Track-to-frame steps that passed every test.
    pub followed: u64,
    /// Dropped by the forward-backward check.
    pub lost_forward_backward: u64,
    /// Dropped by the minimum-eigenvalue test (a flat window).
    pub lost_low_texture: u64,
    /// Dropped because the window left the image or the iteration did not converge.
    pub lost_out_or_diverged: u64,
    /// Dropped by the undistorted-space gate.
    pub lost_gate: u64,
    /// Dropped by the affine check against the track's first appearance (`tracker.affine_dissimilarity`):
    /// a patch no longer like its template, a warp that degenerated, or an alignment that moved the
    /// track farther than [`MAX_AFFINE_CORRECTION_PX`] from Lucas-Kanade's position.
    pub lost_dissimilar: u64,
}

/// The farthest the affine alignment may move a track from where Lucas-Kanade put it in one
/// frame, pixels: the two disagree by more only where one of them slid onto another corner.
pub const MAX_AFFINE_CORRECTION_PX: f32 = 5.0;

#[derive(Clone, Debug)]
struct Live {
    id: u32,
    pos: (f32, f32),
    /// The first appearance, with `tracker.affine_dissimilarity` (none for a patch without the
    /// texture to align).
    template: Option<Box<Template>>,
}

/// The tracker's state: the last frame's pyramid, the live tracks, every observation so far.
pub struct Tracker {
    config: TrackerConfig,
    width: u32,
    height: u32,
    camera: Option<Camera>,
    lk: TrackerContext,
    detector: DetectorContext,
    live: Vec<Live>,
    next_id: u32,
    observations: Vec<Observation>,
    stats: TrackerStats,
    // Scratch, reused every frame.
    points: Vec<(f32, f32)>,
    frame_gray: Vec<u8>,
    /// The frame tracked last (for the templates of points added to it).
    last_frame: Option<GrayImage>,
}

impl std::fmt::Debug for Tracker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tracker")
            .field("size", &(self.width, self.height))
            .field("config", &self.config)
            .field("live", &self.live.len())
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl Tracker {
    /// A tracker for `width × height` frames. With a `camera` (which must have that size), the
    /// undistorted-space gate applies when the config sets one.
    pub fn new(config: TrackerConfig, width: u32, height: u32, camera: Option<Camera>) -> Result<Self, TrackerError> {
        check_size(width, height)?;
        if let Some(c) = &camera
            && (c.width, c.height) != (width, height)
        {
            return Err(TrackerError::BadSize {
                width,
                height,
                why: format!("the camera's images are {}×{}", c.width, c.height),
            });
        }
        Ok(Tracker {
            config,
            width,
            height,
            camera,
            lk: TrackerContext::new(),
            detector: DetectorContext::new(),
            live: Vec::new(),
            next_id: 0,
            observations: Vec::new(),
            stats: TrackerStats::default(),
            points: Vec::new(),
            frame_gray: Vec::new(),
            last_frame: None,
        })
    }

    /// The frame size, pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The parameters.
    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// Frames tracked so far (the next frame's number).
    pub fn frames(&self) -> u32 {
        self.stats.frames
    }

    /// Counts of started, followed and dropped tracks.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// Every observation so far, by frame and then feature.
    pub fn observations(&self) -> &[Observation] {
        &self.observations
    }

    /// Every observation so far, as tracks.
    pub fn tracks(&self) -> Tracks {
        Tracks::new(self.observations.clone()).expect("one observation per track and frame")
    }

    /// Tracks the next frame, `width × height` grey bytes row by row; returns its observations
    /// (sorted by feature id).
    pub fn track(&mut self, gray: &[u8]) -> Result<&[Observation], TrackerError> {
        self.check_length(gray.len(), 1, "grayscale")?;
        let image = GrayImage::from_raw(self.width, self.height, gray.to_vec()).expect("length checked");
        Ok(self.track_image(&image))
    }

    /// As [`Tracker::track`], from RGBA bytes (4 per pixel, as a canvas's `ImageData`), made
    /// grey with [`gray_from_rgb`]; alpha is ignored.
    pub fn track_rgba(&mut self, rgba: &[u8]) -> Result<&[Observation], TrackerError> {
        self.check_length(rgba.len(), 4, "RGBA")?;
        let mut gray = std::mem::take(&mut self.frame_gray);
        gray.clear();
        gray.extend(rgba.chunks_exact(4).map(|p| gray_from_rgb(p[0], p[1], p[2])));
        let image = GrayImage::from_raw(self.width, self.height, gray).expect("length checked");
        self.track_image(&image);
        self.frame_gray = image.into_raw();
        let start = self.frame_start();
        Ok(&self.observations[start..])
    }

    /// Starts tracks at given points of the frame tracked last (for comparing trackers on the
    /// same start points; the corners found by the tracker itself are independent of them, since
    /// Lucas-Kanade follows each point on its own). Returns their ids; points outside the image
    /// or not finite get none (`None`). Before the first frame nothing can be added.
    pub fn add_points(&mut self, points: &[(f32, f32)]) -> Vec<Option<u32>> {
        let Some(frame) = self.stats.frames.checked_sub(1) else {
            return vec![None; points.len()];
        };
        let (w, h) = (self.width as f32, self.height as f32);
        let mut ids = Vec::with_capacity(points.len());
        for &(u, v) in points {
            if !(u.is_finite() && v.is_finite() && u >= 0.0 && v >= 0.0 && u <= w - 1.0 && v <= h - 1.0) {
                ids.push(None);
                continue;
            }
            let id = self.next_id;
            self.next_id += 1;
            self.stats.started += 1;
            let template = self.template_at(self.last_frame.as_ref(), (u, v));
            self.live.push(Live { id, pos: (u, v), template });
            self.observations.push(Observation { frame, feature: id, u: f64::from(u), v: f64::from(v) });
            ids.push(Some(id));
        }
        ids
    }

    fn check_length(&self, found: usize, per_pixel: usize, what: &'static str) -> Result<(), TrackerError> {
        let expected = self.width as usize * self.height as usize * per_pixel;
        if found == expected {
            return Ok(());
        }
        Err(TrackerError::WrongLength {
            frame: self.stats.frames,
            found,
            expected,
            width: self.width,
            height: self.height,
            what,
        })
    }

    fn frame_start(&self) -> usize {
        let last = self.stats.frames.wrapping_sub(1);
        self.observations.partition_point(|o| o.frame < last)
    }

    fn track_image(&mut self, image: &GrayImage) -> &[Observation] {
        let frame = self.stats.frames;
        let c = self.config.clone();
        self.lk.advance(image, c.levels + 1);
        if !self.live.is_empty() {
            self.follow(image, &c);
        }
        if self.live.len() < c.max_features {
            self.replenish(image, &c);
        }
        let start = self.observations.len();
        self.observations.extend(self.live.iter().map(|l| Observation {
            frame,
            feature: l.id,
            u: f64::from(l.pos.0),
            v: f64::from(l.pos.1),
        }));
        self.stats.frames += 1;
        if c.affine_dissimilarity.is_some() {
            // Kept only where templates are made: add_points makes them from the last frame.
            // Copied into the frame kept before (every frame is the tracker's size): no allocation.
            match &mut self.last_frame {
                Some(kept) => kept.copy_from_slice(image.as_raw()),
                None => self.last_frame = Some(image.clone()),
            }
        }
        &self.observations[start..]
    }

    /// The template of a new track at `pos` of `image`, when the affine check is on.
    fn template_at(&self, image: Option<&GrayImage>, pos: (f32, f32)) -> Option<Box<Template>> {
        self.config.affine_dissimilarity?;
        Template::new(image?, pos, (self.config.window / 2) as i32).map(Box::new)
    }

    /// Follows the live tracks into the frame just advanced to, dropping those that fail a test.
    fn follow(&mut self, image: &GrayImage, c: &TrackerConfig) {
        self.points.clear();
        self.points.extend(self.live.iter().map(|l| l.pos));
        let params = TrackParams {
            window_size: c.window,
            max_iterations: c.max_iterations,
            min_eigen_threshold: c.min_eigen as f32,
        };
        // Fixed point everywhere (not only where SIMD kernels exist): the same integers natively
        // and in wasm, with or without simd128.
        let options = TrackOptions::new().with_kernel(TrackKernel::FixedPoint);
        let results = self.lk.track_fb_with(&self.points, None, params, c.fb_threshold as f32, options);
        let (w, h) = (self.width as f32, self.height as f32);
        let mut kept = Vec::with_capacity(self.live.len());
        let live = std::mem::take(&mut self.live);
        for (mut live, r) in live.into_iter().zip(results) {
            match r.status {
                TrackStatus::Tracked => {
                    let (u, v) = r.pos;
                    if !(u.is_finite() && v.is_finite() && u >= 0.0 && v >= 0.0 && u <= w - 1.0 && v <= h - 1.0) {
                        self.stats.lost_out_or_diverged += 1;
                        continue;
                    }
                    let previous = live.pos;
                    live.pos = r.pos;
                    if let (Some(limit), Some(template)) = (c.affine_dissimilarity, live.template.as_mut()) {
                        match template.align(image, r.pos) {
                            Alignment::Aligned { pos, dissimilarity } => {
                                let (du, dv) = (pos.0 - u, pos.1 - v);
                                let moved = (du * du + dv * dv).sqrt();
                                if dissimilarity > limit || moved > MAX_AFFINE_CORRECTION_PX {
                                    self.stats.lost_dissimilar += 1;
                                    continue;
                                }
                                live.pos = pos;
                            }
                            // Near the edge: Lucas-Kanade's position, checked again next frame.
                            Alignment::Outside => {}
                            Alignment::Degenerate => {
                                self.stats.lost_dissimilar += 1;
                                continue;
                            }
                        }
                    }
                    kept.push((live, previous));
                }
                TrackStatus::FbInconsistent => self.stats.lost_forward_backward += 1,
                TrackStatus::LowTexture => self.stats.lost_low_texture += 1,
                TrackStatus::OutOfBounds | TrackStatus::Diverged => self.stats.lost_out_or_diverged += 1,
            }
        }
        if let (Some(gate), Some(camera)) = (c.gate_undistorted, &self.camera) {
            let before = kept.len();
            gate_undistorted(&mut kept, camera, gate);
            self.stats.lost_gate += (before - kept.len()) as u64;
        }
        self.stats.followed += kept.len() as u64;
        self.live.extend(kept.into_iter().map(|(l, _)| l));
    }

    /// New tracks from Shi-Tomasi corners in the grid cells that have fewer than their share.
    fn replenish(&mut self, image: &GrayImage, c: &TrackerConfig) {
        let cells = c.grid_cols as usize * c.grid_rows as usize;
        let share = c.max_features.div_ceil(cells).max(1) as u32;
        let grid = Grid { cols: c.grid_cols, rows: c.grid_rows, max_per_cell: share };
        self.points.clear();
        self.points.extend(self.live.iter().map(|l| l.pos));
        let corners = self.detector.detect_grid(image, grid, c.quality as f32, c.min_distance, &self.points);
        let margin = c.margin();
        let (w, h) = (self.width, self.height);
        let room = c.max_features - self.live.len();
        let inside = corners
            .iter()
            .filter(|k| k.x >= margin && k.y >= margin && k.x + margin < w && k.y + margin < h && k.score.is_finite());
        self.points.clear();
        self.points.extend(inside.take(room).map(|k| (k.x as f32, k.y as f32)));
        for i in 0..self.points.len() {
            let pos = self.points[i];
            let template = self.template_at(Some(image), pos);
            self.live.push(Live { id: self.next_id, pos, template });
            self.next_id += 1;
            self.stats.started += 1;
        }
    }
}

/// Drops the tracks whose motion in undistorted pixels differs from the median motion (per
/// component) by more than `gate` pixels. Each entry is a track and its previous position.
/// Fewer than 5 tracks give no reliable median: then nothing is dropped. A track whose pixels the
/// lens model cannot undistort (never inside the image of a validated camera) is dropped.
fn gate_undistorted(kept: &mut Vec<(Live, (f32, f32))>, camera: &Camera, gate: f64) {
    let px = |p: (f32, f32)| Vector2::new(f64::from(p.0), f64::from(p.1));
    let flows: Vec<Option<Vector2<f64>>> =
        kept.iter().map(|(l, prev)| Some(camera.undistort(&px(l.pos))? - camera.undistort(&px(*prev))?)).collect();
    let known: Vec<Vector2<f64>> = flows.iter().flatten().copied().collect();
    if known.len() < 5 {
        return;
    }
    let median = |mut xs: Vec<f64>| {
        xs.sort_by(f64::total_cmp);
        let n = xs.len();
        if n % 2 == 1 { xs[n / 2] } else { 0.5 * (xs[n / 2 - 1] + xs[n / 2]) }
    };
    let m = Vector2::new(median(known.iter().map(|f| f.x).collect()), median(known.iter().map(|f| f.y).collect()));
    let mut i = 0;
    kept.retain(|_| {
        let keep = flows[i].is_some_and(|f| (f - m).norm() <= gate);
        i += 1;
        keep
    });
}

#[cfg(test)]
mod tests;
