//! The simulator: what the robot's camera sees along the trajectory.

use super::Scene;
use super::noise::Rng;
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use crate::geometry::Pose;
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
    let points = scene.points.iter().enumerate().map(|(id, p)| IdPoint { id: id as u32, position: *p }).collect();
    Simulation {
        tracks: Tracks::new(observations).expect("one observation per (frame, point) by construction"),
        truth: scene.poses.clone(),
        fps: scene.fps,
        points,
    }
}
