//! A scene around a recorded camera path (`monoslam scene --trajectory`): the path's poses as
//! `trajectory.poses`, the frame rate from its timestamps, and seeded points on the walls, floor
//! and ceiling of a box around the path plus clutter inside it, kept away from the path.
//!
//! The box is the path's bounding box grown by [`WALL_MARGIN`] metres on every side (so a wall is
//! never closer than that to the camera's centre); a fifth of the points are clutter, uniform in
//! the box but at least [`CLUTTER_CLEARANCE`] from every camera position. Unless a count is
//! given, the number of points is chosen so that the camera sees about [`TARGET_VISIBLE`] of them
//! in the median frame: a first draw of [`FIRST_DRAW`] points is projected into every frame, and
//! the count is scaled by `TARGET_VISIBLE / median visible`. Its `"render"` section draws the walls
//! and a few clutter boxes for `monoslam render`.

use crate::formats::tum::StampedPose;
use crate::geometry::{Camera, Pose};
#[allow(unused_imports)]
use crate::prelude::*;
use crate::rng::Rng;
use nalgebra::Vector3;
use serde_json::{Value, json};

/// The camera of scenes made without one: 640×480, f = 500 px (as the example scenes).
pub const DEFAULT_CAMERA: &str = r#"{"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240}"#;

/// Distance from the path's bounding box to the walls, metres.
pub const WALL_MARGIN: f64 = 2.0;
/// Clutter is at least this far from every camera position, metres.
pub const CLUTTER_CLEARANCE: f64 = 1.0;
/// The share of the points that is clutter rather than on the walls.
pub const CLUTTER_SHARE: f64 = 0.2;
/// Points seen in the median frame that the automatic count aims at.
pub const TARGET_VISIBLE: usize = 200;
/// The first draw's size, for measuring visibility.
pub const FIRST_DRAW: usize = 2000;
/// The automatic count stays within this range.
pub const POINT_RANGE: (usize, usize) = (200, 50_000);

/// What to make.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryScene {
    /// First pose used (0-based index into the trajectory).
    pub start: usize,
    /// Poses used from `start` (`None`: to the end).
    pub frames: Option<usize>,
    /// Number of points (`None`: about [`TARGET_VISIBLE`] seen per frame).
    pub points: Option<usize>,
    /// Seed of the points and of the pixel noise.
    pub seed: u64,
    /// σ of the simulated pixel noise, px.
    pub pixel_std: f64,
}

impl Default for TrajectoryScene {
    fn default() -> Self {
        TrajectoryScene { start: 0, frames: None, points: None, seed: 0, pixel_std: 1.0 }
    }
}

/// A trajectory that cannot become a scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrajectorySceneError {
    /// Fewer than two poses from `start`.
    #[error("the trajectory has {available} poses from pose {start}; a scene needs at least 2")]
    TooShort {
        /// The first pose asked for.
        start: usize,
        /// Poses there are from it.
        available: usize,
    },
    /// Timestamps that do not increase.
    #[error("pose {pose}: timestamp {timestamp} does not come after the previous one")]
    NotIncreasing {
        /// 1-based pose number in the file.
        pose: usize,
        /// Its timestamp, s.
        timestamp: f64,
    },
    /// A pose with a non-finite position.
    #[error("pose {pose}: its position is not finite")]
    NonFinite {
        /// 1-based pose number in the file.
        pose: usize,
    },
    /// The point count asked for is outside the scene's limits.
    #[error(
        "--points must be 1 to {max} for {frames} frames (a scene is at most {} points and {} point-frames), found {found}",
        crate::scene::MAX_POINTS,
        crate::scene::MAX_POINT_FRAMES
    )]
    Points {
        /// What was asked.
        found: usize,
        /// The largest allowed.
        max: usize,
        /// The frames of the scene.
        frames: usize,
    },
    /// Fewer than two frames asked for.
    #[error("--frames {frames}: a scene needs at least 2")]
    FewFrames {
        /// What was asked.
        frames: usize,
    },
    /// More frames than a scene of the fewest points may have.
    #[error(
        "{frames} poses from pose {start} are more than the limit of {max} frames (a scene of {} points over them would be more than {} point-frames): use --start and --frames",
        POINT_RANGE.0,
        crate::scene::MAX_POINT_FRAMES
    )]
    TooLong {
        /// The first pose asked for.
        start: usize,
        /// The frames asked for.
        frames: usize,
        /// The most allowed.
        max: usize,
    },
}

/// What was made, besides the scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySceneInfo {
    /// Frames (poses) in the scene.
    pub frames: usize,
    /// Frames per second, from the median timestamp step.
    pub fps: f64,
    /// Steps more than 50 % away from the median (dropped or doubled frames): the scene assumes
    /// a constant rate, so the motion jumps there.
    pub irregular_steps: usize,
    /// Points made.
    pub points: usize,
    /// Points seen in the median frame.
    pub median_visible: usize,
    /// The box of the walls, `[min, max]`, metres.
    pub room: [[f64; 3]; 2],
}

/// The scene file (JSON) around `poses[start..start + frames]` seen by `camera` (whose JSON
/// object `camera_json` goes into the file as it is).
pub fn scene_from_trajectory(
    poses: &[StampedPose],
    camera: &Camera,
    camera_json: &Value,
    options: &TrajectoryScene,
) -> Result<(Value, TrajectorySceneInfo), TrajectorySceneError> {
    let available = poses.len().saturating_sub(options.start);
    if let Some(frames) = options.frames.filter(|&f| f < 2) {
        return Err(TrajectorySceneError::FewFrames { frames });
    }
    let count = options.frames.map_or(available, |f| f.min(available));
    if count < 2 {
        return Err(TrajectorySceneError::TooShort { start: options.start, available });
    }
    // The scene is at most MAX_POINT_FRAMES point-frames (`Scene` refuses more), so the points
    // it may have depend on its frames; the visibility measured below stays within that too.
    let point_frames = crate::scene::MAX_POINT_FRAMES as usize;
    let max_frames = point_frames / POINT_RANGE.0;
    if count > max_frames {
        return Err(TrajectorySceneError::TooLong { start: options.start, frames: count, max: max_frames });
    }
    let max_points = (point_frames / count).min(crate::scene::MAX_POINTS);
    let used = &poses[options.start..options.start + count];
    for (i, p) in used.iter().enumerate() {
        let pose = options.start + i + 1;
        if !p.pose.position.iter().all(|v| v.is_finite()) {
            return Err(TrajectorySceneError::NonFinite { pose });
        }
        if i > 0 && !(p.timestamp > used[i - 1].timestamp) {
            return Err(TrajectorySceneError::NotIncreasing { pose, timestamp: p.timestamp });
        }
    }
    let mut steps: Vec<f64> = used.windows(2).map(|w| w[1].timestamp - w[0].timestamp).collect();
    steps.sort_by(f64::total_cmp);
    let median_step = steps[steps.len() / 2];
    let irregular_steps = steps.iter().filter(|s| (**s / median_step - 1.0).abs() > 0.5).count();
    // The rate to 1 mHz: a 20 Hz recording whose clock stamps 49.99995 ms steps gives 20.
    let fps = (1e3 / median_step).round() / 1e3;

    let path: Vec<Vector3<f64>> = used.iter().map(|p| p.pose.position).collect();
    let mut lo = path[0];
    let mut hi = path[0];
    for p in &path {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let margin = Vector3::repeat(WALL_MARGIN);
    let (lo, hi) = (lo - margin, hi + margin);
    let frames: Vec<Pose> = used.iter().map(|p| p.pose).collect();
    let points = match options.points {
        Some(n) if n == 0 || n > max_points => {
            return Err(TrajectorySceneError::Points { found: n, max: max_points, frames: count });
        }
        Some(n) => draw_points(options.seed, n, &lo, &hi, &path),
        None => {
            let first = draw_points(options.seed, FIRST_DRAW, &lo, &hi, &path);
            // Measured in every frame, or in evenly spaced ones on a path too long for that.
            let step = (count * FIRST_DRAW).div_ceil(point_frames);
            let seen = median_visible(camera, &frames[..].iter().step_by(step).copied().collect::<Vec<_>>(), &first);
            let n = (FIRST_DRAW * TARGET_VISIBLE / seen.max(1)).clamp(POINT_RANGE.0, POINT_RANGE.1.min(max_points));
            draw_points(options.seed, n, &lo, &hi, &path)
        }
    };
    let info = TrajectorySceneInfo {
        frames: count,
        fps,
        irregular_steps,
        points: points.len(),
        median_visible: median_visible(camera, &frames, &points),
        room: [lo.into(), hi.into()],
    };
    let scene = json!({
        "camera": camera_json,
        "points": points.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
        "trajectory": {
            "fps": fps,
            "poses": frames.iter().map(|p| json!({
                "position": [p.position.x, p.position.y, p.position.z],
                "rotation": p.world_from_camera.to_array(),
            })).collect::<Vec<_>>(),
        },
        "noise": {"pixel_std": options.pixel_std, "seed": options.seed},
        "render": render_section(options.seed, &lo, &hi, &path),
    });
    Ok((scene, info))
}

/// Clutter boxes drawn for `monoslam render`, besides the room's walls.
pub const CLUTTER_BOXES: usize = 8;

/// The scene's `"render"` section (see [`crate::render`]): the box of the walls, textured, and
/// [`CLUTTER_BOXES`] boxes of 0.3–0.9 m inside it, each at least [`CLUTTER_CLEARANCE`] from every
/// camera position (a bounded number of draws: a path that fills its box gets fewer). From its
/// own stream of `seed`, so that the points are those of a scene made without it.
fn render_section(seed: u64, lo: &Vector3<f64>, hi: &Vector3<f64>, path: &[Vector3<f64>]) -> Value {
    let mut rng = Rng::new(seed ^ 0x7e4d_e7b0_c5e5_u64);
    let size = hi - lo;
    let thinned: Vec<&Vector3<f64>> = path.iter().step_by((path.len() / 500).max(1)).collect();
    let mut surfaces = vec![json!({"box": {"min": [lo.x, lo.y, lo.z], "max": [hi.x, hi.y, hi.z]},
                                   "texture": {"seed": seed, "cell": 0.5}})];
    for tries in 0..100 * CLUTTER_BOXES {
        if surfaces.len() > CLUTTER_BOXES || tries == 100 * CLUTTER_BOXES {
            break;
        }
        let half = Vector3::from_fn(|_, _| 0.15 + 0.3 * rng.uniform());
        let centre = Vector3::from_fn(|i, _| lo[i] + half[i] + (size[i] - 2.0 * half[i]).max(0.0) * rng.uniform());
        // Clear of the path: the distance from each camera position to the box.
        let clear =
            thinned.iter().all(|c| (c.sup(&(centre - half)).inf(&(centre + half)) - *c).norm() >= CLUTTER_CLEARANCE);
        if clear {
            let (a, b) = (centre - half, centre + half);
            let cell = 0.15 + 0.2 * rng.uniform();
            surfaces.push(json!({"box": {"min": [a.x, a.y, a.z], "max": [b.x, b.y, b.z]},
                                 "texture": {"seed": seed.wrapping_add(surfaces.len() as u64), "cell": cell}}));
        }
    }
    json!({"surfaces": surfaces, "supersampling": 2})
}

/// `n` points: on the six faces of the box `[lo, hi]` in proportion to their areas, and a share
/// [`CLUTTER_SHARE`] inside it away from the path. One stream from `seed`, in this order.
fn draw_points(seed: u64, n: usize, lo: &Vector3<f64>, hi: &Vector3<f64>, path: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let mut rng = Rng::new(seed);
    let size = hi - lo;
    // Faces by their fixed axis: two of each, area size[j] · size[k].
    let areas = [size.y * size.z, size.x * size.z, size.x * size.y];
    let total_area = 2.0 * areas.iter().sum::<f64>();
    let clutter = ((n as f64) * CLUTTER_SHARE).round() as usize;
    let on_walls = n - clutter;
    let mut points = Vec::with_capacity(n);
    let uniform_in_box = |rng: &mut Rng| Vector3::from_fn(|i, _| lo[i] + size[i] * rng.uniform());
    for _ in 0..on_walls {
        let mut p = uniform_in_box(&mut rng);
        // Pick a face with probability ∝ its area, then put the point on it.
        let mut pick = rng.uniform() * total_area;
        let mut axis = 0;
        while axis < 2 && pick >= 2.0 * areas[axis] {
            pick -= 2.0 * areas[axis];
            axis += 1;
        }
        p[axis] = if pick < areas[axis] { lo[axis] } else { hi[axis] };
        points.push(p);
    }
    // Clutter, rejecting draws near the path (a bounded number of tries: a path that fills its
    // box leaves the rest on the walls).
    let thinned: Vec<&Vector3<f64>> = path.iter().step_by((path.len() / 500).max(1)).collect();
    let clear = |p: &Vector3<f64>| thinned.iter().all(|c| (p - *c).norm() >= CLUTTER_CLEARANCE);
    let mut tries = 0;
    while points.len() < n {
        let p = uniform_in_box(&mut rng);
        tries += 1;
        if clear(&p) || tries > 100 * n {
            points.push(if clear(&p) { p } else { Vector3::new(p.x, p.y, lo.z) });
        }
    }
    points
}

/// Points in the image in the median frame.
fn median_visible(camera: &Camera, frames: &[Pose], points: &[Vector3<f64>]) -> usize {
    let mut counts: Vec<usize> = frames
        .iter()
        .map(|pose| {
            let camera_from_world = pose.world_from_camera.to_rotation_matrix().transpose();
            points.iter().filter(|p| camera.project(&(camera_from_world * (*p - pose.position))).is_ok()).count()
        })
        .collect();
    counts.sort_unstable();
    counts[counts.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Quat;

    fn camera() -> (Camera, Value) {
        let json = json!({"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240});
        let spec: crate::spec::CameraSpec = serde_json::from_value(json.clone()).unwrap();
        (spec.build("camera").unwrap(), json)
    }

    /// A camera walking along x at 1 m/s, 20 Hz, looking along +x (camera z = world x).
    fn walk(n: usize) -> Vec<StampedPose> {
        let r = crate::geometry::look_at(&Vector3::zeros(), &Vector3::x(), &Vector3::z()).unwrap();
        let look_x = Quat::from_rotation_matrix(&r);
        (0..n)
            .map(|i| StampedPose {
                timestamp: 100.0 + i as f64 * 0.05,
                pose: Pose::new(Vector3::new(i as f64 * 0.05, 0.0, 1.0), look_x),
            })
            .collect()
    }

    #[test]
    fn the_scene_is_valid_sees_about_its_target_and_keeps_clear_of_the_path() {
        let (cam, cam_json) = camera();
        let poses = walk(120);
        let (scene, info) =
            scene_from_trajectory(&poses, &cam, &cam_json, &TrajectoryScene { start: 20, ..Default::default() })
                .unwrap();
        assert_eq!((info.frames, info.fps, info.irregular_steps), (100, 20.0, 0));
        assert!((120..=300).contains(&info.median_visible), "{info:?}");
        let parsed = crate::scene::Scene::from_json(&scene.to_string()).unwrap();
        assert_eq!(parsed.poses.len(), 100);
        assert_eq!(parsed.poses[0].position, poses[20].pose.position);
        for p in &parsed.points {
            let d = poses[20..].iter().map(|c| (p - c.pose.position).norm()).fold(f64::MAX, f64::min);
            assert!(d >= CLUTTER_CLEARANCE - 1e-9, "a point {d} m from the path");
        }
        let again =
            scene_from_trajectory(&poses, &cam, &cam_json, &TrajectoryScene { start: 20, ..Default::default() });
        assert_eq!(again.unwrap().0, scene, "the same seed gives the same scene");
    }

    #[test]
    fn bad_trajectories_are_errors() {
        let (cam, cam_json) = camera();
        let opts = TrajectoryScene::default();
        let e = scene_from_trajectory(&walk(1), &cam, &cam_json, &opts).unwrap_err();
        assert_eq!(e, TrajectorySceneError::TooShort { start: 0, available: 1 });
        let mut back = walk(5);
        back[3].timestamp = back[2].timestamp;
        assert!(matches!(
            scene_from_trajectory(&back, &cam, &cam_json, &opts),
            Err(TrajectorySceneError::NotIncreasing { pose: 4, .. })
        ));
        let e = scene_from_trajectory(&walk(5), &cam, &cam_json, &TrajectoryScene { points: Some(0), ..opts.clone() });
        assert!(matches!(e, Err(TrajectorySceneError::Points { found: 0, .. })));
        let e = scene_from_trajectory(&walk(5), &cam, &cam_json, &TrajectoryScene { frames: Some(0), ..opts.clone() });
        assert_eq!(e.unwrap_err().to_string(), "--frames 0: a scene needs at least 2");
    }

    #[test]
    fn the_points_stay_within_the_point_frame_limit() {
        let (cam, cam_json) = camera();
        // 1000 frames: at most 10000 points (10⁷ point-frames), refused before they are drawn.
        let opts = TrajectoryScene { points: Some(10_000_000), ..Default::default() };
        let e = scene_from_trajectory(&walk(1000), &cam, &cam_json, &opts).unwrap_err();
        assert_eq!(e, TrajectorySceneError::Points { found: 10_000_000, max: 10_000, frames: 1000 });
        assert!(e.to_string().starts_with("--points must be 1 to 10000 for 1000 frames"), "{e}");
        let poses = walk(50_001);
        let e = scene_from_trajectory(&poses, &cam, &cam_json, &TrajectoryScene::default()).unwrap_err();
        assert_eq!(e, TrajectorySceneError::TooLong { start: 0, frames: 50_001, max: 50_000 });
        let opts = TrajectoryScene { frames: Some(50_000), ..Default::default() };
        let (_, info) = scene_from_trajectory(&poses, &cam, &cam_json, &opts).unwrap();
        assert_eq!(info.points, 200, "the automatic count stays within the limit");
    }
}
