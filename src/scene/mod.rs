//! The scene: a camera, 3-D feature points and a trajectory, read from a JSON scene file,
//! validated, and turned into what the robot's camera sees ([`simulate()`]).
//!
//! ```json
//! {
//!   "camera": {"width": 640, "height": 480, "fx": 500.0, "fy": 500.0, "cx": 320.0, "cy": 240.0,
//!              "distortion": {"model": "none"}},
//!   "points": [[1.0, 2.0, 0.5]],
//!   "random_points": {"count": 300, "min": [-5, -5, 0], "max": [5, 5, 3], "seed": 1},
//!   "trajectory": {
//!     "fps": 30.0, "frames": 300, "up": [0, 0, 1],
//!     "keyframes": [{"frame": 0, "position": [0, 0, 1], "look_at": [5, 0, 1]},
//!                   {"frame": 299, "position": [2, 0, 1], "look_at": [5, 1, 1]}]
//!   },
//!   "noise": {"pixel_std": 1.0, "seed": 42}
//! }
//! ```
//!
//! - `points` and/or `random_points` (one box or an array of boxes; a flat box is a wall). A
//!   point's feature id is its index in `points` followed by the random points in order.
//! - `trajectory`: `keyframes` (position and look-at target interpolated linearly in frame number;
//!   the first keyframe is frame 0, the last is frame `frames − 1`) or `poses` (one
//!   `{"position", "rotation": [w, x, y, z]}` per frame, world_from_camera). `fps` defaults to 30,
//!   `up` to `[0, 0, 1]`, `frames` to what the keyframes or poses imply.
//! - `noise` (optional): `pixel_std` (pixels) and `seed`.
//! - Corruption, each optional and applied after the noise, from its own seed, so that adding one
//!   leaves the rest of the file unchanged:
//!   `"outliers": {"fraction": 0.1, "seed": 9}` replaces each observation with probability
//!   `fraction` by a pixel uniform over the image (a mismatch); `"dropout": {"fraction": 0.05,
//!   "seed": 3}` removes each with probability `fraction`; `"track_swaps": {"count": 3,
//!   "max_distance": 20, "seed": 4}` picks, `count` times, a random frame and a random pair of
//!   features observed there less than `max_distance` pixels apart (default 20), and exchanges
//!   their ids from that frame on (a tracker jumping from one track to its neighbour).

#[allow(unused_imports)]
use crate::prelude::*;
pub mod builtin;
pub mod from_trajectory;
pub mod noise;
pub mod simulate;
pub use crate::spec::scene as spec;

pub use crate::spec::{CameraSpec, DEFAULT_FPS, DistortionSpec, SceneSpec};
pub use builtin::{BUILTIN_SCENES, builtin_names, builtin_scene};
pub use from_trajectory::{TrajectoryScene, TrajectorySceneError, TrajectorySceneInfo, scene_from_trajectory};
pub use simulate::{Simulation, simulate};

use crate::geometry::{Camera, LookAtError, Pose, Quat, look_at};
use crate::json::{self, SpecError, finite, non_negative, positive, vector3};
use nalgebra::Vector3;

/// At most this many points (explicit and random) in a scene.
pub const MAX_POINTS: usize = 10_000_000;
pub use crate::spec::scene_fields::{DEFAULT_SWAP_DISTANCE, MAX_PIXEL_STD, MAX_SWAPS};
/// At most this many frames in a scene.
pub const MAX_FRAMES: u32 = 10_000_000;
/// At most this many point-frames (points × frames) in a scene: the simulator projects every
/// point in every frame, and each one seen is an observation kept in memory (24 bytes) and
/// written as two lines of text (about 50 bytes), so this bounds its work (seconds) and its
/// memory: with every point seen, `monoslam simulate` peaks near 1 GB.
pub const MAX_POINT_FRAMES: u64 = 10_000_000;
pub use crate::geometry::MAX_COORDINATE;
/// At most this many swap-point-frames (swaps × points × frames): each swap relabels the
/// observations after its frame (about a second of work at the limit).
pub const MAX_SWAP_WORK: u64 = 2_000_000_000;

/// A validated scene, ready to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Feature points in world coordinates; the id of a point is its index.
    pub points: Vec<Vector3<f64>>,
    /// The camera's pose in each frame, world_from_camera.
    pub poses: Vec<Pose>,
    /// Frames per second.
    pub fps: f64,
    /// Standard deviation of the pixel noise, pixels (0: none).
    pub pixel_std: f64,
    /// Seed of the pixel noise.
    pub noise_seed: u64,
    /// Mismatches, dropout and track swaps applied after the noise.
    pub corruption: Corruption,
}

/// How the simulator corrupts its observations (all off by default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Corruption {
    /// Probability that an observation is replaced by a uniform pixel, and the seed.
    pub outlier_fraction: f64,
    /// Seed of the outliers.
    pub outlier_seed: u64,
    /// Probability that an observation is removed.
    pub dropout_fraction: f64,
    /// Seed of the dropout.
    pub dropout_seed: u64,
    /// Number of track swaps.
    pub swaps: u32,
    /// Largest pixel distance of a swapped pair.
    pub swap_max_distance: f64,
    /// Seed of the swaps.
    pub swap_seed: u64,
}

impl Corruption {
    /// The value of the corruption group's field `key` ([`crate::spec::scene_fields::corruption_fields`]).
    pub fn value_of(&self, key: &str) -> Option<serde_json::Value> {
        Some(match key {
            "outlier_fraction" => self.outlier_fraction.into(),
            "outlier_seed" => self.outlier_seed.into(),
            "dropout_fraction" => self.dropout_fraction.into(),
            "dropout_seed" => self.dropout_seed.into(),
            "swap_count" => self.swaps.into(),
            "swap_max_distance" => self.swap_max_distance.into(),
            "swap_seed" => self.swap_seed.into(),
            _ => return None,
        })
    }
}

/// A scene file's simulated noise and corruption as the page's groups, every field given (its
/// default where the file is silent), validated without building its points or trajectory:
/// `{"noise": {pixel_std, seed}, "corruption": {outlier_fraction, …}}`, the keys of
/// [`crate::spec::scene_fields`].
pub fn noise_and_corruption_groups(spec: &SceneSpec) -> Result<serde_json::Value, SpecError> {
    use crate::spec::scene_fields::{corruption_fields, noise_fields};
    let (pixel_std, seed, c) = noise_and_corruption(spec)?;
    let noise: serde_json::Map<String, serde_json::Value> = noise_fields()
        .iter()
        .map(|f| {
            let v = match f.schema.key {
                "pixel_std" => pixel_std.into(),
                "seed" => seed.into(),
                other => unreachable!("a noise field without a value: {other}"),
            };
            (f.schema.key.to_string(), v)
        })
        .collect();
    let corruption: serde_json::Map<String, serde_json::Value> = corruption_fields()
        .iter()
        .map(|f| {
            let v = c
                .value_of(f.schema.key)
                .unwrap_or_else(|| unreachable!("a corruption field without a value: {}", f.schema.key));
            (f.schema.key.to_string(), v)
        })
        .collect();
    Ok(serde_json::json!({"noise": noise, "corruption": corruption}))
}

impl Scene {
    /// Parses and validates a scene file.
    pub fn from_json(text: &str) -> Result<Scene, SpecError> {
        Scene::from_spec(&json::parse_json::<SceneSpec>(text)?)
    }

    /// Validates a parsed scene file.
    pub fn from_spec(spec: &SceneSpec) -> Result<Scene, SpecError> {
        let camera = spec.camera.build("camera")?;
        check_size(spec)?;
        let points = build_points(spec)?;
        let (poses, fps) = build_trajectory(&spec.trajectory)?;
        let (pixel_std, noise_seed, corruption) = noise_and_corruption(spec)?;
        Ok(Scene { camera, points, poses, fps, pixel_std, noise_seed, corruption })
    }
}

/// The pixel noise (σ in pixels, seed) and the corruption of a scene, validated, without building
/// its points or trajectory (no noise: σ 0; absent corruptions: none).
pub fn noise_and_corruption(spec: &SceneSpec) -> Result<(f64, u64, Corruption), SpecError> {
    let (pixel_std, noise_seed) = match &spec.noise {
        None => (0.0, 0),
        Some(n) if n.pixel_std > MAX_PIXEL_STD => {
            return Err(SpecError::new(
                "noise.pixel_std",
                format!("must be at most {MAX_PIXEL_STD} px, found {:e}", n.pixel_std),
            ));
        }
        Some(n) => (non_negative("noise.pixel_std", n.pixel_std)?, n.seed),
    };
    Ok((pixel_std, noise_seed, build_corruption(spec)?))
}

fn build_corruption(spec: &SceneSpec) -> Result<Corruption, SpecError> {
    let fraction = |key: &str, f: &Option<spec::FractionSpec>| -> Result<(f64, u64), SpecError> {
        match f {
            None => Ok((0.0, 0)),
            Some(f) if f.fraction.is_finite() && (0.0..=1.0).contains(&f.fraction) => Ok((f.fraction, f.seed)),
            Some(f) => {
                Err(SpecError::new(format!("{key}.fraction"), format!("must be between 0 and 1, found {}", f.fraction)))
            }
        }
    };
    let (outlier_fraction, outlier_seed) = fraction("outliers", &spec.outliers)?;
    let (dropout_fraction, dropout_seed) = fraction("dropout", &spec.dropout)?;
    let (swaps, swap_max_distance, swap_seed) = match &spec.track_swaps {
        None => (0, DEFAULT_SWAP_DISTANCE, 0),
        Some(t) if t.count > MAX_SWAPS => {
            return Err(SpecError::new("track_swaps.count", format!("must be at most {MAX_SWAPS}, found {}", t.count)));
        }
        Some(t) => {
            (t.count, positive("track_swaps.max_distance", t.max_distance.unwrap_or(DEFAULT_SWAP_DISTANCE))?, t.seed)
        }
    };
    Ok(Corruption {
        outlier_fraction,
        outlier_seed,
        dropout_fraction,
        dropout_seed,
        swaps,
        swap_max_distance,
        swap_seed,
    })
}

/// The number of points and of frames a scene asks for, checked against the limits before
/// anything is built.
fn check_size(spec: &SceneSpec) -> Result<(), SpecError> {
    let points = spec.points.len() as u64 + spec.random_points.0.iter().map(|r| u64::from(r.count)).sum::<u64>();
    if points > MAX_POINTS as u64 {
        return Err(SpecError::new("points", format!("{points} points is more than the limit of {MAX_POINTS}")));
    }
    let t = &spec.trajectory;
    let frames = match (t.frames, &t.keyframes, &t.poses) {
        (Some(n), _, _) => u64::from(n),
        (None, Some(k), _) => k.last().map_or(0, |k| u64::from(k.frame) + 1),
        (None, None, Some(p)) => p.len() as u64,
        (None, None, None) => 0,
    };
    if points.saturating_mul(frames) > MAX_POINT_FRAMES {
        return Err(SpecError::new(
            "points",
            format!(
                "{points} points × {frames} frames is more than the limit of {MAX_POINT_FRAMES} point-frames \
                 (each point is projected in each frame): fewer points or frames"
            ),
        ));
    }
    let swaps = spec.track_swaps.as_ref().map_or(0, |t| u64::from(t.count));
    if swaps.saturating_mul(points.saturating_mul(frames)) > MAX_SWAP_WORK {
        return Err(SpecError::new(
            "track_swaps.count",
            format!(
                "{swaps} swaps over {points} points × {frames} frames is more than the limit of {MAX_SWAP_WORK:e} \
                 (each swap relabels the tracks after its frame): fewer swaps, points or frames"
            ),
        ));
    }
    Ok(())
}

/// A point or position in metres: finite and within ±[`MAX_COORDINATE`].
fn coordinate(key: &str, p: [f64; 3]) -> Result<Vector3<f64>, SpecError> {
    let v = vector3(key, p)?;
    match v.iter().position(|x| x.abs() > MAX_COORDINATE) {
        Some(axis) => {
            Err(SpecError::new(key, format!("[{axis}] = {:e} is beyond the limit of ±{MAX_COORDINATE:e} m", v[axis])))
        }
        None => Ok(v),
    }
}

fn build_points(spec: &SceneSpec) -> Result<Vec<Vector3<f64>>, SpecError> {
    let total = spec.points.len() as u64 + spec.random_points.0.iter().map(|r| u64::from(r.count)).sum::<u64>();
    if total > MAX_POINTS as u64 {
        return Err(SpecError::new("points", format!("{total} points is more than the limit of {MAX_POINTS}")));
    }
    let mut points = Vec::with_capacity(total as usize);
    for (i, p) in spec.points.iter().enumerate() {
        points.push(coordinate(&format!("points[{i}]"), *p)?);
    }
    let many = spec.random_points.0.len() > 1;
    for (i, r) in spec.random_points.0.iter().enumerate() {
        let key = if many { format!("random_points[{i}]") } else { "random_points".to_string() };
        let min = coordinate(&format!("{key}.min"), r.min)?;
        let max = coordinate(&format!("{key}.max"), r.max)?;
        if let Some(axis) = (0..3).find(|&a| min[a] > max[a]) {
            return Err(SpecError::new(
                format!("{key}.min"),
                format!("min[{axis}] = {} is greater than max[{axis}] = {}", min[axis], max[axis]),
            ));
        }
        points.extend(noise::uniform_points(r.seed, r.count as usize, &min, &max));
    }
    // A scene to render needs no points: its surfaces are what the camera sees.
    if points.is_empty() && spec.render.is_none() {
        return Err(SpecError::new(
            "points",
            "the scene has no points: give `points` or `random_points` (or a `render` section)",
        ));
    }
    Ok(points)
}

fn build_trajectory(t: &spec::TrajectorySpec) -> Result<(Vec<Pose>, f64), SpecError> {
    let fps = positive("trajectory.fps", t.fps.unwrap_or(DEFAULT_FPS))?;
    let up = vector3("trajectory.up", t.up.unwrap_or([0.0, 0.0, 1.0]))?;
    if !(up.norm() > 0.0) {
        return Err(SpecError::new("trajectory.up", "must not be the zero vector"));
    }
    if let Some(frames) = t.frames {
        if frames == 0 {
            return Err(SpecError::new("trajectory.frames", "must be at least 1"));
        }
        if frames > MAX_FRAMES {
            return Err(SpecError::new(
                "trajectory.frames",
                format!("{frames} is more than the limit of {MAX_FRAMES}"),
            ));
        }
    }
    let poses = match (&t.keyframes, &t.poses) {
        (Some(_), Some(_)) => {
            return Err(SpecError::new("trajectory", "give either `keyframes` or `poses`, not both"));
        }
        (None, None) => {
            return Err(SpecError::new("trajectory", "missing `keyframes` or `poses`"));
        }
        (Some(k), None) => interpolate_keyframes(k, t.frames, &up, t.interpolation)?,
        (None, Some(p)) => {
            if t.interpolation != spec::Interpolation::Linear {
                return Err(SpecError::new("trajectory.interpolation", "applies to keyframes, not to explicit poses"));
            }
            explicit_poses(p, t.frames)?
        }
    };
    Ok((poses, fps))
}

fn interpolate_keyframes(
    keys: &[spec::KeyframeSpec],
    frames: Option<u32>,
    up: &Vector3<f64>,
    interpolation: spec::Interpolation,
) -> Result<Vec<Pose>, SpecError> {
    if keys.is_empty() {
        return Err(SpecError::new("trajectory.keyframes", "needs at least one keyframe"));
    }
    let mut positions = Vec::with_capacity(keys.len());
    let mut targets = Vec::with_capacity(keys.len());
    for (i, k) in keys.iter().enumerate() {
        let key = format!("trajectory.keyframes[{i}]");
        if i == 0 && k.frame != 0 {
            return Err(SpecError::new(
                format!("{key}.frame"),
                format!("the first keyframe must be frame 0, found {}", k.frame),
            ));
        }
        if i > 0 && k.frame <= keys[i - 1].frame {
            return Err(SpecError::new(
                format!("{key}.frame"),
                format!("keyframes must have increasing frames: {} follows {}", k.frame, keys[i - 1].frame),
            ));
        }
        positions.push(coordinate(&format!("{key}.position"), k.position)?);
        targets.push(coordinate(&format!("{key}.look_at"), k.look_at)?);
    }
    let last = keys[keys.len() - 1].frame;
    if last >= MAX_FRAMES {
        return Err(SpecError::new(
            "trajectory.keyframes",
            format!("frame {last} is beyond the limit of {MAX_FRAMES} frames"),
        ));
    }
    if let Some(frames) = frames
        && last != frames - 1
    {
        return Err(SpecError::new(
            format!("trajectory.keyframes[{}].frame", keys.len() - 1),
            format!("the last keyframe must be frame frames − 1 = {}, found {last}", frames - 1),
        ));
    }
    let mut poses = Vec::with_capacity(last as usize + 1);
    let mut seg = 0;
    for frame in 0..=last {
        while seg + 1 < keys.len() && keys[seg + 1].frame <= frame {
            seg += 1;
        }
        let (position, target) = if seg + 1 == keys.len() {
            (positions[seg], targets[seg])
        } else {
            let frames_of = |i: usize| keys[i].frame as f64;
            let s = (frame as f64 - frames_of(seg)) / (frames_of(seg + 1) - frames_of(seg));
            match interpolation {
                spec::Interpolation::Linear => (
                    positions[seg] + (positions[seg + 1] - positions[seg]) * s,
                    targets[seg] + (targets[seg + 1] - targets[seg]) * s,
                ),
                spec::Interpolation::Smooth => {
                    (catmull_rom(&positions, &frames_of, seg, s), catmull_rom(&targets, &frames_of, seg, s))
                }
            }
        };
        let rotation = look_at(&position, &target, up).map_err(|e| {
            let at_key = keys[seg].frame == frame;
            let key = if at_key { format!("trajectory.keyframes[{seg}]") } else { "trajectory.keyframes".to_string() };
            let why = match e {
                LookAtError::TargetAtPosition => "the look-at target coincides with the camera position",
                LookAtError::ViewParallelToUp => "the view direction is parallel to `up`",
            };
            let place = if at_key { String::new() } else { format!(" (between keyframes {seg} and {})", seg + 1) };
            SpecError::new(key, format!("at frame {frame}{place}, {why}"))
        })?;
        poses.push(Pose::new(position, Quat::from_rotation_matrix(&rotation)));
    }
    Ok(poses)
}

/// The cubic Hermite curve through `values[seg]` and `values[seg + 1]` at `s ∈ [0, 1]`, with
/// Catmull–Rom tangents `(v[i+1] − v[i−1]) / (f[i+1] − f[i−1])` per frame (one-sided at the ends).
fn catmull_rom(values: &[Vector3<f64>], frame: &dyn Fn(usize) -> f64, seg: usize, s: f64) -> Vector3<f64> {
    let last = values.len() - 1;
    let tangent = |i: usize| {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(last));
        (values[b] - values[a]) / (frame(b) - frame(a))
    };
    let h = frame(seg + 1) - frame(seg);
    let (s2, s3) = (s * s, s * s * s);
    values[seg] * (2.0 * s3 - 3.0 * s2 + 1.0)
        + tangent(seg) * (h * (s3 - 2.0 * s2 + s))
        + values[seg + 1] * (-2.0 * s3 + 3.0 * s2)
        + tangent(seg + 1) * (h * (s3 - s2))
}

fn explicit_poses(list: &[spec::PoseSpec], frames: Option<u32>) -> Result<Vec<Pose>, SpecError> {
    if list.is_empty() {
        return Err(SpecError::new("trajectory.poses", "needs at least one pose"));
    }
    if let Some(frames) = frames
        && list.len() != frames as usize
    {
        return Err(SpecError::new("trajectory.poses", format!("{} poses for {frames} frames", list.len())));
    }
    if list.len() > MAX_FRAMES as usize {
        return Err(SpecError::new("trajectory.poses", format!("more than the limit of {MAX_FRAMES} frames")));
    }
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let key = format!("trajectory.poses[{i}]");
            let position = coordinate(&format!("{key}.position"), p.position)?;
            for (j, x) in p.rotation.iter().enumerate() {
                finite(&format!("{key}.rotation[{j}]"), *x)?;
            }
            let q = Quat::from_array(p.rotation);
            if (q.norm() - 1.0).abs() > 1e-3 {
                return Err(SpecError::new(
                    format!("{key}.rotation"),
                    format!("has norm {}, but must be a unit quaternion [w, x, y, z]", q.norm()),
                ));
            }
            Ok(Pose::new(position, q.normalized().expect("norm is near 1")))
        })
        .collect()
}

#[cfg(test)]
mod tests;
