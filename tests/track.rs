//! The tracker on the real s3 frames (data/s3/frames 0–11): the golden tracks (which the wasm
//! suite checks too, bit for bit), and what they are like.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::{S3_TRACK_GOLDEN, s3_gray_frames};
use monoslam::spec::TrackerConfig;
use monoslam::tracker::Tracker;
use monoslam::tracks::{parse_tracks, write_tracks};

#[test]
fn the_s3_frames_give_the_golden_tracks() {
    let frames = s3_gray_frames();
    let (w, h, _) = frames[0];
    let mut t = Tracker::new(TrackerConfig::default(), w, h, None).unwrap();
    for (_, _, gray) in &frames {
        t.track(gray).unwrap();
    }
    let text = write_tracks(&t.tracks());
    assert!(text == S3_TRACK_GOLDEN, "the tracks differ from tests/golden/s3-track-frames0-11.txt");
    // What they are: up to 150 tracks a frame, most followed through all 12 frames, few lost.
    let s = parse_tracks(&text).unwrap().stats();
    assert_eq!((s.frames_with_observations, s.first_frame, s.last_frame), (12, 0, 11));
    assert!(s.observations_per_frame.min >= 120 && s.observations_per_frame.max <= 150, "{s:?}");
    assert!(s.track_length.median >= 11.0, "{s:?}");
    let st = t.stats();
    assert!(
        st.lost_forward_backward + st.lost_out_or_diverged + st.lost_low_texture + st.lost_dissimilar < 20,
        "{st:?}"
    );
}

#[test]
fn the_camera_gate_keeps_the_tracks_of_a_smooth_drive() {
    // The s3 camera moves smoothly: a 20 px gate on the undistorted motion drops next to nothing.
    let camera = monoslam::ekf::Config::from_json(include_str!("../data/s3/camera.json")).unwrap().camera;
    let config = TrackerConfig { gate_undistorted: Some(20.0), ..TrackerConfig::default() };
    let frames = s3_gray_frames();
    let mut t = Tracker::new(config, 640, 480, Some(camera)).unwrap();
    for (_, _, gray) in &frames {
        t.track(gray).unwrap();
    }
    assert!(t.stats().lost_gate <= 2, "{:?}", t.stats());
    // An impossible gate (0.001 px) drops most tracks: the gate is applied.
    let camera = monoslam::ekf::Config::from_json(include_str!("../data/s3/camera.json")).unwrap().camera;
    let config = TrackerConfig { gate_undistorted: Some(0.001), ..TrackerConfig::default() };
    let mut t = Tracker::new(config, 640, 480, Some(camera)).unwrap();
    for (_, _, gray) in &frames[..3] {
        t.track(gray).unwrap();
    }
    assert!(t.stats().lost_gate > 100, "{:?}", t.stats());
}
