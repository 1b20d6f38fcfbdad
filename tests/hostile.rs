//! Hostile input under resource caps (issue 11, "Nothing breaks it"): each input class ends in
//! exit status 0, 1 or 2, before a 20 s timeout, in under 2 GB of memory, with a true message.
//!
//! Every case runs the `monoslam` binary as
//! `python3 RSS_WRAPPER RSS timeout 20 prlimit --as=4294967296 monoslam …`: the address space
//! is capped at 4 GB (an allocation beyond it fails, so a runaway one aborts instead of swapping
//! the machine), `timeout` kills what runs too long (status 124), and the wrapper records the
//! peak resident set of what it waited for (`getrusage(RUSAGE_CHILDREN)`: `timeout` and the
//! process it waited for, so also when it was killed). The
//! checks are then: the status is 0, 1 or 2 (not 101, a panic; not 124, the timeout; not
//! 128 + n, a signal such as an abort or a kill), the peak RSS is under 2 GB, stderr says
//! nothing of a panic, and a refusal names its key or file and the limit.
//!
//! The time bound is the timeout, not a tight time, so that the suite does not race a loaded
//! machine; each case prints its status, time and peak RSS (`--nocapture` shows them).
//!
//! The three tools are on every machine the README's set-up expects (util-linux, coreutils and
//! python3, which it requires; GNU time is not, so it is not used): a missing one fails the suite
//! with a message saying which, rather than skipping the caps.
#![cfg(all(unix, not(target_arch = "wasm32")))]

mod common;

use common::caps::{TIMEOUT, capped, capped_with};
use common::cli::{s, scratch};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The camera of the small golden scene (320×240, Civera distortion).
const CAMERA: &str = r#"{"width": 320, "height": 240, "fx": 200.0, "fy": 210.0, "cx": 160.5, "cy": 120.25,
    "distortion": {"model": "civera", "k1": 0.06333, "k2": 0.0139, "dx": 0.0112, "dy": 0.0112}}"#;

/// A small valid scene with `extra` (JSON members, each with its leading comma) appended.
fn scene(extra: &str) -> String {
    format!(
        r#"{{"camera": {CAMERA},
            "random_points": {{"count": 60, "min": [2, -2, 0], "max": [6, 2, 2], "seed": 7}},
            "trajectory": {{"fps": 25.0, "frames": 20, "keyframes": [
                {{"frame": 0, "position": [0, 0, 1], "look_at": [4, 0, 1]}},
                {{"frame": 19, "position": [0.3, 0.2, 1.1], "look_at": [4, 0.5, 0.9]}}]}},
            "noise": {{"pixel_std": 0.5, "seed": 5}}{extra}}}"#
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn golden_tracks() -> String {
    format!("{}/tests/golden/small-tracks.txt", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn an_experiment_grid_too_large_is_refused_before_its_points_are_made() {
    let dir = scratch("hostile-grid");
    let values = |scale: f64| (1..=200).map(|i| format!("{}", scale * f64::from(i))).collect::<Vec<_>>().join(", ");
    let exp = write(
        &dir,
        "grid.json",
        &format!(
            r#"{{"scene": "room", "grid": {{"noise.pixel_std": [{}], "camera.fx": [{}], "camera.fy": [{}],
                 "filter.linear_accel_std": [{}]}}}}"#,
            values(0.01),
            values(10.0),
            values(10.0),
            values(0.01)
        ),
    );
    capped("grid of 200^4 points", &["sweep", s(&exp), "--out", s(&dir.join("out"))])
        .holds()
        .status(2)
        .says(&["grid: its 1600000000 points are more than the limit of 100000 runs"]);
}

#[test]
fn an_experiment_of_100000_runs_plans_quickly_and_stays_small() {
    // 10 points × 10,000 seeds: the limit exactly, so it is accepted and starts running. Running
    // it all would take hours: the case is killed by a 5 s timeout (status 124, expected here),
    // having printed its plan line, within a small memory (the runs' files are made when each
    // runs, not all at once).
    let dir = scratch("hostile-many-runs");
    let exp = write(
        &dir,
        "many.json",
        r#"{"scene": "room", "seeds": 10000,
            "grid": {"noise.pixel_std": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]}}"#,
    );
    let c = capped_with("100000 runs (killed at 5 s)", &["sweep", s(&exp), "--out", s(&dir.join("out"))], 5, None);
    assert!(matches!(c.code, Some(0..=2 | 124)), "{:?}: {}", c.code, c.stderr);
    c.small(512 << 10).says(&["100000 runs (10 points × 10000 seeds)"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn experiments_that_would_copy_or_compare_without_bound_are_refused_quickly() {
    let dir = scratch("hostile-experiments");
    let out = dir.join("out");
    let numbers = |n: usize| (0..n).map(|i| format!("{}", i as f64 * 1e-5)).collect::<Vec<_>>().join(", ");
    // A 300 kB value in a grid of 316 × 316 others: each of the 99856 points would hold a copy
    // (28 GB), refused before the points are made.
    let big = (0..20_000).map(|i| format!(r#""k{i}": {i}"#)).collect::<Vec<_>>().join(", ");
    let exp = write(
        &dir,
        "copies.json",
        &format!(
            r#"{{"scene": "room", "grid": {{"outliers": [{{{big}}}], "noise.pixel_std": [{}], "camera.fx": [{}]}}}}"#,
            numbers(316),
            (0..316).map(|i| (400 + i).to_string()).collect::<Vec<_>>().join(", ")
        ),
    );
    capped("a large value copied into 99856 points", &["sweep", s(&exp), "--out", s(&out)])
        .holds()
        .status(2)
        .says(&["copies.json: grid: its 99856 points would hold", "more than the limit of 33554432"]);
    // 100,000 distinct scenes (once compared pairwise: minutes), 100,000 distinct parameters
    // (the same), a `set` of 100,000 keys over 100,000 points (once applied to every point
    // before the first was checked: hours). Each is refused at its first bad point.
    let scenes = (0..100_000).map(|i| format!(r#"{{"scene": {{"a": {i}}}}}"#)).collect::<Vec<_>>().join(", ");
    let exp = write(&dir, "scenes.json", &format!(r#"{{"scene": "room", "list": [{scenes}]}}"#));
    capped("100000 distinct scenes", &["sweep", s(&exp), "--out", s(&out)])
        .holds()
        .status(2)
        .says(&["scenes.json: a: unknown field `a`", "(in run scene={\"a\":0}, seed=0)"]);
    let keys = (0..100_000).map(|i| format!(r#"{{"k{i}": 1}}"#)).collect::<Vec<_>>().join(", ");
    let exp = write(&dir, "keys.json", &format!(r#"{{"scene": "room", "list": [{keys}]}}"#));
    capped("100000 distinct parameters", &["sweep", s(&exp), "--out", s(&out)])
        .holds()
        .status(2)
        .says(&["keys.json: list[0]: every point sets the same parameters; `k1` is missing"]);
    let set = (0..100_000).map(|i| format!(r#""x{i}": 1"#)).collect::<Vec<_>>().join(", ");
    let exp = write(
        &dir,
        "set.json",
        &format!(r#"{{"scene": "room", "set": {{{set}}}, "grid": {{"noise.pixel_std": [{}]}}}}"#, numbers(100_000)),
    );
    capped("a set of 100000 keys over 100000 points", &["sweep", s(&exp), "--out", s(&out)])
        .holds()
        .status(2)
        .says(&["set.json: x0: unknown field `x0`", "(in run noise.pixel_std=0, seed=0)"]);
    // Endless files: the experiment itself, and a scene it refers to.
    if Path::new("/dev/zero").exists() {
        capped("/dev/zero as the experiment", &["sweep", "/dev/zero", "--out", s(&out)])
            .holds()
            .status(2)
            .says(&["/dev/zero: larger than 256 MB"]);
        let exp = write(&dir, "endless.json", r#"{"scene": {"file": "/dev/zero"}}"#);
        capped("an experiment's scene /dev/zero", &["sweep", s(&exp), "--out", s(&out)])
            .holds()
            .status(2)
            .says(&["endless.json: scene.file: /dev/zero: larger than 256 MB"]);
    }
    assert!(!out.exists(), "a refused experiment writes nothing");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_scene_around_a_path_stays_within_the_scene_limits() {
    let dir = scratch("hostile-scene-cmd");
    let path = format!("{}/tests/data/motions/MH01-200-800.tum", env!("CARGO_MANIFEST_DIR"));
    let out = dir.join("scene.json");
    // 10⁷ points over 600 frames: refused before they are drawn (each once was projected into
    // every frame: minutes), with the most this path allows.
    capped("scene --points 1e7", &["scene", "--trajectory", &path, "--out", s(&out), "--points", "10000000"])
        .holds()
        .status(2)
        .says(&["--points must be 1 to 16666 for 600 frames", "10000000 point-frames"]);
    capped("scene --pixel-std 1e300", &["scene", "--trajectory", &path, "--out", s(&out), "--pixel-std", "1e300"])
        .holds()
        .status(2)
        .says(&["--pixel-std must be a number from 0 to 10000 px, found 1e300"]);
    capped("scene --frames 0", &["scene", "--trajectory", &path, "--out", s(&out), "--frames", "0"])
        .holds()
        .status(2)
        .says(&["--frames 0: a scene needs at least 2"]);
    assert!(!out.exists());
}

#[test]
fn scenes_of_too_many_point_frames_are_refused() {
    let dir = scratch("hostile-point-frames");
    let many_points = write(
        &dir,
        "points.json",
        &format!(
            r#"{{"camera": {CAMERA}, "random_points": {{"count": 10000000, "min": [2, -2, 0], "max": [6, 2, 2]}},
                "trajectory": {{"fps": 25, "frames": 100, "keyframes": [
                    {{"frame": 0, "position": [0, 0, 1], "look_at": [4, 0, 1]}},
                    {{"frame": 99, "position": [0.3, 0.2, 1.1], "look_at": [4, 0.5, 0.9]}}]}}}}"#
        ),
    );
    capped("10 M points × 100 frames", &["simulate", s(&many_points), "--tracks", s(&dir.join("t.txt"))])
        .holds()
        .status(2)
        .says(&["points.json", "10000000 points × 100 frames", "limit of 10000000 point-frames"]);
    let many_frames = write(
        &dir,
        "frames.json",
        &format!(
            r#"{{"camera": {CAMERA}, "random_points": {{"count": 300, "min": [2, -2, 0], "max": [6, 2, 2]}},
                "trajectory": {{"fps": 25, "keyframes": [
                    {{"frame": 0, "position": [0, 0, 1], "look_at": [4, 0, 1]}},
                    {{"frame": 9999999, "position": [0.3, 0.2, 1.1], "look_at": [4, 0.5, 0.9]}}]}}}}"#
        ),
    );
    capped("300 points × 10 M frames", &["simulate", s(&many_frames), "--tracks", s(&dir.join("t.txt"))])
        .holds()
        .status(2)
        .says(&["frames.json", "300 points × 10000000 frames", "limit of 10000000 point-frames"]);
    assert!(!dir.join("t.txt").exists());
}

#[test]
fn a_frame_of_100000_new_features_without_caps_stops_at_the_state_limit() {
    // Two frames of 100,000 new features each, every cap on new features lifted: the state
    // still stops at 1000 features (`MAX_STATE_FEATURES`), so the covariance stays at 290 MB.
    // (Were the second frame to measure all 1000 again, the step would take about 5 s here: a
    // legitimate cost of asking for 1000 features, kept out of this suite's time.)
    let dir = scratch("hostile-features");
    let mut text = String::with_capacity(8 << 20);
    let mut rng = monoslam::rng::Rng::new(1);
    for frame in 0..2 {
        for f in frame * 100_000..(frame + 1) * 100_000 {
            let (u, v) = (rng.uniform() * 319.0, rng.uniform() * 239.0);
            writeln!(text, "{frame} {f} 0 {u:.1}\n{frame} {f} 1 {v:.1}").unwrap();
        }
    }
    let tracks = write(&dir, "tracks.txt", &text);
    drop(text);
    let config = write(
        &dir,
        "config.json",
        &format!(
            r#"{{"camera": {CAMERA},
                "filter": {{"fps": 25, "max_features": null, "target_measured": null, "init_max_displacement": null}}}}"#
        ),
    );
    let report = dir.join("report.json");
    capped("2 frames × 100000 features", &["run", s(&tracks), "--config", s(&config), "--report", s(&report)]).holds();
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let in_state: Vec<u64> =
        report["per_frame"].as_array().unwrap().iter().map(|f| f["features_in_state"].as_u64().unwrap()).collect();
    assert_eq!(in_state, [1000, 1000]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn corruption_and_search_counts_beyond_their_limits_are_refused_naming_the_key() {
    let dir = scratch("hostile-counts");
    let swaps = write(&dir, "swaps.json", &scene(r#", "track_swaps": {"count": 100000}"#));
    capped("track_swaps.count 1e5", &["simulate", s(&swaps), "--tracks", s(&dir.join("t.txt"))])
        .holds()
        .status(2)
        .says(&["swaps.json", "track_swaps.count: must be at most 10000, found 100000"]);
    let config = write(
        &dir,
        "ransac.json",
        &format!(r#"{{"camera": {CAMERA}, "filter": {{"ransac": {{"max_hypotheses": 1000000000000}}}}}}"#),
    );
    capped("ransac.max_hypotheses 1e12", &["run", &golden_tracks(), "--config", s(&config)]).holds().status(2).says(&[
        "ransac.json",
        "filter.ransac.max_hypotheses",
        "100000",
    ]);
    // Swaps that find no pair of tracks that close: made as far as they can be, and said so.
    let close = write(&dir, "close.json", &scene(r#", "track_swaps": {"count": 50, "max_distance": 0.01, "seed": 3}"#));
    let c = capped("track swaps within 0.01 px", &["simulate", s(&close), "--tracks", s(&dir.join("t.txt"))]);
    c.holds().status(0);
    assert!(c.stdout.contains("of the 50 track swaps asked for were made"), "{}", c.stdout);
}

#[test]
fn scenes_at_the_limits_simulate_within_the_caps() {
    let dir = scratch("hostile-at-the-limits");
    let camera = r#"{"width": 320, "height": 240, "fx": 200, "fy": 210, "cx": 160.5, "cy": 120.25}"#;
    let wall = |count: u32, last: u32, extra: &str| {
        format!(
            r#"{{"camera": {camera}, "random_points": {{"count": {count}, "min": [4, -1, 0.5], "max": [4, 1, 1.5]}},
                "trajectory": {{"fps": 25, "keyframes": [{{"frame": 0, "position": [0, 0, 1], "look_at": [4, 0, 1]}},
                    {{"frame": {last}, "position": [0.01, 0, 1], "look_at": [4, 0.01, 1]}}]}},
                "noise": {{"pixel_std": 1, "seed": 1}}{extra}}}"#
        )
    };
    let tracks = dir.join("t.txt");
    // 10⁵ points × 100 frames, every one seen: 10⁷ observations, the most a scene may make
    // (the limit was 5·10⁷ point-frames, which took 47 s and 4.2 GB here).
    let full = write(&dir, "full.json", &wall(100_000, 99, ""));
    let c = capped("10⁷ point-frames, all seen", &["simulate", s(&full), "--tracks", s(&tracks)]);
    c.holds().status(0);
    assert!(c.stdout.contains("10000000 observations"), "{}", c.stdout);
    let _ = std::fs::remove_file(&tracks);
    // 10⁵ points seen within a few pixels of each other, swaps with any pair close enough: the
    // search for pairs stops at its limit and says so (it was quadratic in the points of a frame).
    let dense =
        write(&dir, "dense.json", &wall(100_000, 1, r#", "track_swaps": {"count": 20, "max_distance": 10000}"#));
    let c = capped("dense swaps", &["simulate", s(&dense), "--tracks", s(&tracks)]);
    c.holds().status(0);
    assert!(c.stdout.contains("the search for close pairs stopped at its limit of 5e8 comparisons"), "{}", c.stdout);
    // 10⁴ swaps over 2000 points × 100 frames, the most swap work a scene may ask for (each
    // draw once searched its frame anew: 133 s here).
    let swaps = write(&dir, "swaps.json", &wall(2000, 99, r#", "track_swaps": {"count": 10000, "seed": 2}"#));
    capped("10⁴ swaps at the work limit", &["simulate", s(&swaps), "--tracks", s(&tracks)]).holds().status(0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn numbers_beyond_the_limits_are_refused_naming_file_line_and_limit() {
    let dir = scratch("hostile-numbers");
    let noisy = write(&dir, "noisy.json", &scene("").replace(r#""pixel_std": 0.5"#, r#""pixel_std": 1.5e308"#));
    capped("noise.pixel_std 1.5e308", &["simulate", s(&noisy), "--tracks", s(&dir.join("t.txt"))])
        .holds()
        .status(2)
        .says(&["noisy.json", "noise.pixel_std: must be at most 10000 px"]);
    // A keyframe far away: the coordinate limit, not a look-at target that coincides (in
    // floating point) with the camera.
    let far = write(&dir, "far.json", &scene("").replace("[0, 0, 1]", "[1e300, 0, 1]"));
    let c = capped("keyframe at 1e300 m", &["simulate", s(&far), "--tracks", s(&dir.join("t.txt"))]);
    c.holds().status(2).says(&["far.json", "trajectory.keyframes[0].position", "beyond the limit of ±1e6 m"]);
    assert!(!c.stderr.contains("coincides"), "{}", c.stderr);
    // A truth of 2e200 m.
    let config = write(&dir, "config.json", &format!(r#"{{"camera": {CAMERA}, "filter": {{"fps": 25}}}}"#));
    let truth = write(&dir, "truth.tum", "0 0 0 1 0 0 0 1\n0.04 2e200 0 1 0 0 0 1\n");
    capped("truth at 2e200 m", &["run", &golden_tracks(), "--config", s(&config), "--truth", s(&truth)])
        .holds()
        .status(2)
        .says(&[&format!("{}:2: tx: 2e200 is beyond the limit of ±1e6 m", truth.display())]);
}

#[test]
fn a_closed_or_full_stdout_ends_quietly() {
    // A pipe whose reader is gone (`monoslam tracks info T | head -1`, `head` done): status 0,
    // nothing on stderr.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let c = capped_with("stdout a closed pipe", &["tracks", "info", &golden_tracks()], TIMEOUT, Some(writer.into()));
    c.holds().status(0);
    assert!(c.stderr.is_empty(), "{}", c.stderr);
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        capped_with("stdout /dev/full", &["tracks", "info", &golden_tracks()], TIMEOUT, Some(full.into()))
            .holds()
            .status(1)
            .says(&["cannot write to stdout"]);
    }
}

#[test]
fn malformed_files_are_refused_with_short_true_messages() {
    let dir = scratch("hostile-files");
    // An unknown key 20 MB long: the message clips it.
    let mut text = String::with_capacity(21 << 20);
    text.push_str(r#"{"camera": {"width": 320, "height": 240, "fx": 200, "fy": 200, "cx": 160, "cy": 120}, ""#);
    text.extend(std::iter::repeat_n('k', 20 << 20));
    text.push_str(r#"": 1}"#);
    let long = write(&dir, "long-key.json", &text);
    drop(text);
    let c = capped("a 20 MB key", &["run", &golden_tracks(), "--config", s(&long)]);
    c.holds().status(2).says(&["long-key.json", "kkk…"]);
    assert!(c.stderr.len() < 2000, "{} bytes of stderr", c.stderr.len());
    let _ = std::fs::remove_file(&long);
    // An empty track file (no byte at all): the message names it.
    let config = write(&dir, "config.json", &format!(r#"{{"camera": {CAMERA}, "filter": {{"fps": 25}}}}"#));
    let empty = write(&dir, "empty.txt", "");
    capped("an empty track file", &["run", s(&empty), "--config", s(&config)])
        .holds()
        .status(2)
        .says(&[&format!("{}: the tracks have no observations", empty.display())]);
    // A byte-order mark before the first line is skipped.
    let bom = write(&dir, "bom.txt", &format!("\u{feff}{}", std::fs::read_to_string(golden_tracks()).unwrap()));
    let c = capped("a BOM-prefixed track file", &["tracks", "info", s(&bom)]);
    c.holds().status(0);
    assert!(c.stdout.contains("observations") && !c.stdout.contains("no observations"), "{}", c.stdout);
    // An endless config: refused at 256 MB, not read until memory runs out.
    if Path::new("/dev/zero").exists() {
        capped("/dev/zero as --config", &["run", &golden_tracks(), "--config", "/dev/zero"])
            .holds()
            .status(2)
            .says(&["/dev/zero: larger than 256 MB"]);
    }
}

#[test]
fn a_strong_admissible_distortion_still_sees_points() {
    // k2 = 1e3 passes the distortion check (the map increases everywhere): its inversion
    // converges, and the simulated camera observes the points.
    let dir = scratch("hostile-distortion");
    let strong = scene("").replace(
        r#""k1": 0.06333, "k2": 0.0139, "dx": 0.0112, "dy": 0.0112"#,
        r#""k1": 0, "k2": 1e3, "dx": 0.01, "dy": 0.01"#,
    );
    let path = write(&dir, "strong.json", &strong);
    let tracks = dir.join("t.txt");
    capped("civera k2 1e3", &["simulate", s(&path), "--tracks", s(&tracks)]).holds().status(0);
    let n = std::fs::read_to_string(&tracks).unwrap().lines().filter(|l| !l.starts_with('#')).count();
    assert!(n > 0, "no observation");
}
