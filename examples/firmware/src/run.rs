// The firmware's loop, shared with the native test: tests/firmware.rs `include!`s this file, so
// that QEMU and the host run the same code over the same embedded files.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use monoslam::ekf::{Config, FrameEstimate, Slam};
use monoslam::tracks::parse_tracks;

/// One track set and its scene file (the camera, and the filter's parameters: the defaults).
pub struct TrackSet {
    /// What the output calls it: `features20`, `features50`.
    pub name: &'static str,
    /// The scene file the tracks were simulated from (`monoslam simulate`), read as the config.
    pub scene: &'static str,
    /// The track file, `frame feature dim value`.
    pub tracks: &'static str,
}

/// The two track sets: 60 frames each, 20 and 50 features seen in every frame.
pub const TRACK_SETS: [TrackSet; 2] = [
    TrackSet {
        name: "features20",
        scene: include_str!("../data/scene20.json"),
        tracks: include_str!("../data/tracks20.txt"),
    },
    TrackSet {
        name: "features50",
        scene: include_str!("../data/scene50.json"),
        tracks: include_str!("../data/tracks50.txt"),
    },
];

/// What a run gives: the last frame's estimate, and each step's cost on `clock`.
pub struct Outcome {
    /// The estimate after the last frame (pose, its covariance, the map's size).
    pub last: FrameEstimate,
    /// `clock()` after each step minus before it.
    pub step_costs: Vec<u64>,
}

/// Parses the set's files and steps the filter over every frame, as a robot would frame by frame.
/// `mark()` is called once the files are parsed, just before the filter starts (the firmware
/// resets its heap's high-water mark there).
pub fn run(set: &TrackSet, clock: &mut dyn FnMut() -> u64, mark: &mut dyn FnMut()) -> Result<Outcome, String> {
    let config = Config::from_json(set.scene).map_err(|e| format!("{}: scene: {e}", set.name))?;
    let tracks = parse_tracks(set.tracks).map_err(|e| format!("{}: tracks: {e}", set.name))?;
    mark();
    let mut slam = Slam::new(config.camera, config.filter);
    let mut last = None;
    let mut step_costs = Vec::new();
    for frame in tracks.frames() {
        let before = clock();
        let estimate = slam.step(frame.frame, frame.observations).map_err(|e| format!("{}: {e}", set.name))?;
        step_costs.push(clock().wrapping_sub(before));
        last = Some(estimate);
    }
    let last = last.ok_or_else(|| format!("{}: the tracks have no frames", set.name))?;
    Ok(Outcome { last, step_costs })
}

/// The line the firmware prints for a pose, and the test parses: `name frame x y z qw qx qy qz`
/// (world_from_camera, metres of the filter's scale; each number as Rust's shortest round trip).
pub fn pose_line(name: &str, e: &FrameEstimate) -> String {
    let [x, y, z] = e.position;
    let [qw, qx, qy, qz] = e.rotation;
    format!("pose {name} {} {x:?} {y:?} {z:?} {qw:?} {qx:?} {qy:?} {qz:?}", e.frame)
}
