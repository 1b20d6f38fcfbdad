//! The simulator: what the robot's camera sees along the trajectory.

use super::Scene;
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::geometry::Pose;
use crate::rng::Rng;
use crate::tracks::{Observation, Tracks};

/// The simulator's outputs: the observations and the ground truth.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulation {
    /// The noisy observations of every visible point in every frame.
    pub tracks: Tracks,
    /// The camera's true pose in each frame, world_from_camera.
    pub truth: Vec<Pose>,
    /// Frames per second (frame `k` is at `k / fps` seconds).
    pub fps: f64,
    /// The true points, with their feature ids.
    pub points: Vec<IdPoint>,
    /// The (frame, feature) of every observation replaced by a mismatch.
    pub outliers: Vec<(u32, u32)>,
    /// The track swaps: from `frame` on, features `a` and `b` carry each other's ids.
    pub swaps: Vec<TrackSwap>,
}

/// One exchange of track ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrackSwap {
    /// The first frame with exchanged ids.
    pub frame: u32,
    /// One feature.
    pub a: u32,
    /// The other.
    pub b: u32,
}

impl Simulation {
    /// The true trajectory with timestamps `frame / fps`, for a TUM file.
    pub fn stamped_truth(&self) -> Vec<StampedPose> {
        self.truth
            .iter()
            .enumerate()
            .map(|(k, pose)| StampedPose { timestamp: k as f64 / self.fps, pose: *pose })
            .collect()
    }
}

/// Simulates a scene.
///
/// A point is seen in a frame when it is in front of the camera and its noise-free, distorted
/// projection lies inside the image. Its observation is that projection plus independent
/// `N(0, pixel_std²)` noise on `u` and on `v`, drawn in the order frame, feature id, `u`, `v` from
/// the seeded generator: the same scene gives the same numbers on every platform.
pub fn simulate(scene: &Scene) -> Simulation {
    let mut rng = Rng::new(scene.noise_seed);
    let mut observations = Vec::new();
    for (frame, pose) in scene.poses.iter().enumerate() {
        let camera_from_world = pose.world_from_camera.to_rotation_matrix().transpose();
        for (id, p) in scene.points.iter().enumerate() {
            let p_camera = camera_from_world * (p - pose.position);
            let Ok(pixel) = scene.camera.project(&p_camera) else {
                continue;
            };
            let (mut u, mut v) = (pixel.x, pixel.y);
            if scene.pixel_std > 0.0 {
                u += scene.pixel_std * rng.standard_normal();
                v += scene.pixel_std * rng.standard_normal();
            }
            observations.push(Observation { frame: frame as u32, feature: id as u32, u, v });
        }
    }
    let (observations, outliers) = corrupt(scene, observations);
    let (observations, swaps) = swap_tracks(scene, observations);
    let points = scene.points.iter().enumerate().map(|(id, p)| IdPoint { id: id as u32, position: *p }).collect();
    Simulation {
        tracks: Tracks::new(observations).expect("one observation per (frame, point) by construction"),
        truth: scene.poses.clone(),
        fps: scene.fps,
        points,
        outliers,
        swaps,
    }
}

/// The pairs `(seen[i].feature, seen[j].feature)`, `i < j`, closer than `max_distance` pixels, in
/// the order of `(i, j)`: found by a sweep over the observations sorted by `u` (only those within
/// `max_distance` in `u` are compared), not by comparing every pair.
fn close_pairs(seen: &[Observation], max_distance: f64) -> Vec<(u32, u32)> {
    let mut by_u: Vec<usize> = (0..seen.len()).collect();
    by_u.sort_by(|&a, &b| seen[a].u.total_cmp(&seen[b].u).then(a.cmp(&b)));
    let mut found: Vec<(usize, usize)> = Vec::new();
    for (k, &i) in by_u.iter().enumerate() {
        for &j in &by_u[k + 1..] {
            if seen[j].u - seen[i].u >= max_distance {
                break;
            }
            if (seen[i].u - seen[j].u).hypot(seen[i].v - seen[j].v) < max_distance {
                found.push((i.min(j), i.max(j)));
            }
        }
    }
    found.sort_unstable();
    found.into_iter().map(|(i, j)| (seen[i].feature, seen[j].feature)).collect()
}

/// Dropout and outliers: each observation draws one number from each generator (whether or not
/// the option is on), so the streams never depend on each other.
fn corrupt(scene: &Scene, observations: Vec<Observation>) -> (Vec<Observation>, Vec<(u32, u32)>) {
    let c = &scene.corruption;
    if c.dropout_fraction == 0.0 && c.outlier_fraction == 0.0 {
        return (observations, Vec::new());
    }
    let mut drop_rng = Rng::new(c.dropout_seed);
    let mut out_rng = Rng::new(c.outlier_seed);
    let (w, h) = (f64::from(scene.camera.width), f64::from(scene.camera.height));
    let mut outliers = Vec::new();
    let kept = observations
        .into_iter()
        .filter_map(|mut o| {
            let dropped = drop_rng.uniform() < c.dropout_fraction;
            let (p, u, v) = (out_rng.uniform(), out_rng.uniform(), out_rng.uniform());
            if dropped {
                return None;
            }
            if p < c.outlier_fraction {
                o.u = u * w;
                o.v = v * h;
                outliers.push((o.frame, o.feature));
            }
            Some(o)
        })
        .collect();
    (kept, outliers)
}

/// Exchanges the ids of nearby pairs of tracks from random frames on.
fn swap_tracks(scene: &Scene, mut observations: Vec<Observation>) -> (Vec<Observation>, Vec<TrackSwap>) {
    let c = &scene.corruption;
    let mut swaps = Vec::new();
    if c.swaps == 0 || scene.poses.is_empty() {
        return (observations, swaps);
    }
    let mut rng = Rng::new(c.swap_seed);
    let frames = scene.poses.len() as u64;
    // The observations are in frame order (simulate makes them so, and corrupt keeps it).
    debug_assert!(observations.windows(2).all(|w| w[0].frame <= w[1].frame));
    // A few draws per swap: a frame may have no pair close enough.
    for _ in 0..c.swaps.saturating_mul(20) {
        if swaps.len() == c.swaps as usize {
            break;
        }
        let frame = rng.below(frames) as u32;
        let start = observations.partition_point(|o| o.frame < frame);
        let end = start + observations[start..].partition_point(|o| o.frame == frame);
        let pairs = close_pairs(&observations[start..end], c.swap_max_distance);
        if pairs.is_empty() {
            continue;
        }
        let (a, b) = pairs[rng.below(pairs.len() as u64) as usize];
        for o in observations[start..].iter_mut() {
            if o.feature == a {
                o.feature = b;
            } else if o.feature == b {
                o.feature = a;
            }
        }
        swaps.push(TrackSwap { frame, a, b });
    }
    (observations, swaps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sweep_finds_the_close_pairs_of_the_all_pairs_loop_in_its_order() {
        let mut rng = Rng::new(5);
        for n in [0usize, 1, 2, 30, 400] {
            let seen: Vec<Observation> = (0..n)
                .map(|k| Observation {
                    frame: 0,
                    feature: (k * 7 % 1009) as u32,
                    u: 640.0 * rng.uniform(),
                    v: 480.0 * rng.uniform(),
                })
                .collect();
            let mut all = Vec::new();
            for (i, a) in seen.iter().enumerate() {
                for b in &seen[i + 1..] {
                    if (a.u - b.u).hypot(a.v - b.v) < 20.0 {
                        all.push((a.feature, b.feature));
                    }
                }
            }
            assert_eq!(close_pairs(&seen, 20.0), all, "{n} observations");
        }
    }
}
