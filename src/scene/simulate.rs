//! The simulator: what the robot's camera sees along the trajectory.

use super::Scene;
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::geometry::Pose;
#[allow(unused_imports)]
use crate::prelude::*;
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
    /// Whether the search for close pairs stopped at [`MAX_SWAP_SEARCH`] comparisons before
    /// all the swaps asked for were made.
    pub swap_search_exhausted: bool,
}

/// The search for pairs of tracks to swap compares at most this many pairs of observations in
/// all (a second or two): many points close together in `u` with a large `max_distance` would
/// otherwise make it quadratic in the points of a frame.
pub const MAX_SWAP_SEARCH: u64 = 500_000_000;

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
    let (observations, swaps, swap_search_exhausted) = swap_tracks(scene, observations);
    let points = scene.points.iter().enumerate().map(|(id, p)| IdPoint { id: id as u32, position: *p }).collect();
    Simulation {
        tracks: Tracks::new(observations).expect("one observation per (frame, point) by construction"),
        truth: scene.poses.clone(),
        fps: scene.fps,
        points,
        outliers,
        swaps,
        swap_search_exhausted,
    }
}

/// Whether two observations are closer than `max_distance` pixels: `hypot(du, dv) < max_distance`,
/// decided from the squares unless they are within a relative 10⁻⁶ of each other (hypot is
/// slower by ten times, and the search compares up to [`MAX_SWAP_SEARCH`] pairs).
fn close(a: &Observation, b: &Observation, max_distance: f64) -> bool {
    let (du, dv) = (a.u - b.u, a.v - b.v);
    let (d2, m2) = (du * du + dv * dv, max_distance * max_distance);
    if m2.is_finite() && m2 > 1e-300 && d2.is_finite() {
        if d2 < m2 * (1.0 - 1e-6) {
            return true;
        }
        if d2 > m2 * (1.0 + 1e-6) {
            return false;
        }
    }
    du.hypot(dv) < max_distance
}

/// The close pairs `(i, j)`, `i < j`, of a frame's observations `seen`, counted by a sweep over
/// them sorted by `u` (only those within `max_distance` in `u` are compared) and kept as counts,
/// so that the `k`-th pair in the order of `(i, j)` is found without listing them all. The pairs
/// are of positions in the frame, which a swap does not change (it only relabels), so a frame is
/// counted once however often it is drawn.
struct ClosePairs {
    /// The positions sorted by `u` (then position).
    by_u: Vec<u32>,
    /// Where each position is in `by_u`.
    rank: Vec<u32>,
    /// `before[i]`: the pairs whose first position is below `i`; `before[n]` is their number.
    before: Vec<u64>,
}

impl ClosePairs {
    /// Counts the pairs, or `None` when that would take more than `budget` comparisons (which
    /// are taken from it).
    fn count(seen: &[Observation], max_distance: f64, budget: &mut u64) -> Option<ClosePairs> {
        let mut by_u: Vec<u32> = (0..seen.len() as u32).collect();
        by_u.sort_by(|&a, &b| seen[a as usize].u.total_cmp(&seen[b as usize].u).then(a.cmp(&b)));
        let mut rank = vec![0u32; seen.len()];
        for (r, &i) in by_u.iter().enumerate() {
            rank[i as usize] = r as u32;
        }
        let mut from = vec![0u64; seen.len() + 1];
        // The observations in `by_u` order, for a sequential inner loop.
        let sorted: Vec<Observation> = by_u.iter().map(|&i| seen[i as usize]).collect();
        for (k, a) in sorted.iter().enumerate() {
            for (l, b) in sorted[k + 1..].iter().enumerate() {
                if b.u - a.u >= max_distance {
                    break;
                }
                *budget = budget.checked_sub(1)?;
                if close(a, b, max_distance) {
                    from[by_u[k].min(by_u[k + 1 + l]) as usize + 1] += 1;
                }
            }
        }
        for i in 1..from.len() {
            from[i] += from[i - 1];
        }
        Some(ClosePairs { by_u, rank, before: from })
    }

    /// The number of pairs.
    fn len(&self) -> u64 {
        self.before[self.before.len() - 1]
    }

    /// The `k`-th pair in the order of `(i, j)`.
    fn nth(&self, seen: &[Observation], max_distance: f64, k: u64) -> (usize, usize) {
        let i = self.before.partition_point(|&b| b <= k) - 1;
        let r = (k - self.before[i]) as usize;
        // The close positions after `i`: within `max_distance` in `u` on either side of it.
        let at = self.rank[i] as usize;
        let a = &seen[i];
        let within = |&&j: &&u32| (seen[j as usize].u - a.u).abs() < max_distance;
        let mut js: Vec<usize> = (self.by_u[..at].iter().rev().take_while(within))
            .chain(self.by_u[at + 1..].iter().take_while(within))
            .map(|&j| j as usize)
            .filter(|&j| j > i && close(a, &seen[j], max_distance))
            .collect();
        js.sort_unstable();
        (i, js[r])
    }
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

/// Exchanges the ids of nearby pairs of tracks from random frames on; says whether the search
/// stopped at [`MAX_SWAP_SEARCH`].
fn swap_tracks(scene: &Scene, mut observations: Vec<Observation>) -> (Vec<Observation>, Vec<TrackSwap>, bool) {
    let c = &scene.corruption;
    let mut swaps = Vec::new();
    if c.swaps == 0 || scene.poses.is_empty() {
        return (observations, swaps, false);
    }
    let mut rng = Rng::new(c.swap_seed);
    let frames = scene.poses.len() as u64;
    // The observations are in frame order (simulate makes them so, and corrupt keeps it).
    debug_assert!(observations.windows(2).all(|w| w[0].frame <= w[1].frame));
    let mut counted: alloc::collections::BTreeMap<u32, ClosePairs> = alloc::collections::BTreeMap::new();
    let mut budget = MAX_SWAP_SEARCH;
    // A few draws per swap: a frame may have no pair close enough.
    for _ in 0..c.swaps.saturating_mul(20) {
        if swaps.len() == c.swaps as usize {
            break;
        }
        let frame = rng.below(frames) as u32;
        let start = observations.partition_point(|o| o.frame < frame);
        let end = start + observations[start..].partition_point(|o| o.frame == frame);
        let seen = &observations[start..end];
        let pairs = match counted.entry(frame) {
            alloc::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
            alloc::collections::btree_map::Entry::Vacant(e) => {
                match ClosePairs::count(seen, c.swap_max_distance, &mut budget) {
                    Some(p) => e.insert(p),
                    None => return (observations, swaps, true),
                }
            }
        };
        if pairs.len() == 0 {
            continue;
        }
        let (i, j) = pairs.nth(seen, c.swap_max_distance, rng.below(pairs.len()));
        let (a, b) = (seen[i].feature, seen[j].feature);
        for o in observations[start..].iter_mut() {
            if o.feature == a {
                o.feature = b;
            } else if o.feature == b {
                o.feature = a;
            }
        }
        swaps.push(TrackSwap { frame, a, b });
    }
    (observations, swaps, false)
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
            let mut budget = u64::MAX;
            let pairs = ClosePairs::count(&seen, 20.0, &mut budget).unwrap();
            let listed: Vec<(u32, u32)> = (0..pairs.len())
                .map(|k| pairs.nth(&seen, 20.0, k))
                .map(|(i, j)| (seen[i].feature, seen[j].feature))
                .collect();
            assert_eq!(listed, all, "{n} observations");
        }
    }

    #[test]
    fn the_search_for_close_pairs_stops_at_its_budget() {
        // 400 observations within a pixel: 79800 comparisons.
        let seen: Vec<Observation> =
            (0..400).map(|k| Observation { frame: 0, feature: k, u: f64::from(k) * 1e-3, v: 0.0 }).collect();
        let mut budget = 79_800;
        assert_eq!(ClosePairs::count(&seen, 1.0, &mut budget).map(|p| p.len()), Some(79_800));
        assert_eq!(budget, 0);
        let mut budget = 79_799;
        assert!(ClosePairs::count(&seen, 1.0, &mut budget).is_none());
    }
}
