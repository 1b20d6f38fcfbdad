//! The simulator against its definition: visibility, noise statistics, determinism.
#![cfg(not(target_arch = "wasm32"))]

use monoslam::geometry::{Camera, Distortion, Pose};
use monoslam::scene::{Scene, simulate};
use monoslam::tracks::write_tracks;
use nalgebra::Vector3;

/// A built-in scene (`data/builtin/`).
fn example(name: &str) -> String {
    monoslam::scene::builtin_scene(name).expect("a built-in scene").to_string()
}

/// A scene with `pixel_std` noise and many visible points: a camera sweeping past a wall.
fn wall_scene(pixel_std: f64) -> Scene {
    Scene::from_json(&format!(
        r#"{{"camera": {{"width": 640, "height": 480, "fx": 450, "fy": 460, "cx": 320, "cy": 240}},
            "random_points": {{"count": 2000, "min": [-4, 5, 0], "max": [4, 5, 3], "seed": 3}},
            "trajectory": {{"frames": 200, "keyframes": [
                {{"frame": 0, "position": [-1, 0, 1.5], "look_at": [-1, 5, 1.5]}},
                {{"frame": 199, "position": [1, 0, 1.5], "look_at": [1, 5, 1.5]}}]}},
            "noise": {{"pixel_std": {pixel_std}, "seed": 11}}}}"#
    ))
    .unwrap()
}

fn ideal(camera: &Camera, pose: &Pose, p: &Vector3<f64>) -> Option<(f64, f64)> {
    camera.project(&pose.camera_from_world(p)).ok().map(|px| (px.x, px.y))
}

#[test]
fn exactly_the_visible_points_are_observed() {
    let scene = wall_scene(0.0);
    let sim = simulate(&scene);
    for (frame, pose) in sim.truth.iter().enumerate() {
        let seen = sim.tracks.frame(frame as u32);
        let expected: Vec<(u32, (f64, f64))> = scene
            .points
            .iter()
            .enumerate()
            .filter_map(|(id, p)| ideal(&scene.camera, pose, p).map(|px| (id as u32, px)))
            .collect();
        let got: Vec<(u32, (f64, f64))> = seen.iter().map(|o| (o.feature, (o.u, o.v))).collect();
        assert_eq!(got, expected, "frame {frame}");
    }
    assert!(sim.tracks.len() > 100_000, "the wall fills the view: {} observations", sim.tracks.len());
}

#[test]
fn a_radial_tangential_lens_observes_its_distorted_projections() {
    // EuRoC MAV's cam0: its barrel distortion brings points from beyond a pinhole's edges into
    // the image.
    let camera = Camera {
        width: 752,
        height: 480,
        fx: 458.654,
        fy: 457.296,
        cx: 367.215,
        cy: 248.375,
        distortion: Distortion::RadialTangential {
            k1: -0.28340811,
            k2: 0.07395907,
            p1: 0.00019359,
            p2: 1.76187114e-05,
            k3: 0.0,
        },
    };
    let pinhole = Camera { distortion: Distortion::None, ..camera };
    let scene = Scene { camera, ..wall_scene(0.0) };
    let sim = simulate(&scene);
    let mut beyond_the_pinhole = 0;
    for (frame, pose) in sim.truth.iter().enumerate() {
        for o in sim.tracks.frame(frame as u32) {
            let p = &scene.points[o.feature as usize];
            assert_eq!(ideal(&camera, pose, p), Some((o.u, o.v)), "frame {frame}, point {}", o.feature);
            beyond_the_pinhole += usize::from(ideal(&pinhole, pose, p).is_none());
        }
        let visible = scene.points.iter().filter(|p| ideal(&camera, pose, p).is_some()).count();
        assert_eq!(sim.tracks.frame(frame as u32).len(), visible, "frame {frame}");
    }
    assert!(beyond_the_pinhole > 1000, "{beyond_the_pinhole} observations outside the pinhole's image");
}

#[test]
fn noise_statistics_match_pixel_std() {
    for pixel_std in [1.0, 2.5] {
        let scene = wall_scene(pixel_std);
        let sim = simulate(&scene);
        let mut residuals = Vec::new();
        for o in sim.tracks.observations() {
            let pose = &sim.truth[o.frame as usize];
            let (u, v) =
                ideal(&scene.camera, pose, &scene.points[o.feature as usize]).expect("observed points are visible");
            residuals.push(o.u - u);
            residuals.push(o.v - v);
        }
        let n = residuals.len() as f64;
        let mean = residuals.iter().sum::<f64>() / n;
        let std = (residuals.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        // n ≈ 2.6e5: the standard error of the mean is σ/√n ≈ 0.002σ and of the std ≈ 0.0014σ.
        assert!(mean.abs() < 0.01 * pixel_std, "σ = {pixel_std}: mean {mean}");
        assert!((std / pixel_std - 1.0).abs() < 0.01, "σ = {pixel_std}: std {std}");
        // u and v noise are independent.
        let pairs: Vec<(f64, f64)> = residuals.chunks(2).map(|c| (c[0], c[1])).collect();
        let corr = pairs.iter().map(|(a, b)| a * b).sum::<f64>() / (pairs.len() as f64 * std * std);
        assert!(corr.abs() < 0.02, "σ = {pixel_std}: u-v correlation {corr}");
    }
}

#[test]
fn the_same_seed_gives_the_same_file_and_another_seed_does_not() {
    let scene = wall_scene(1.0);
    let a = write_tracks(&simulate(&scene).tracks);
    assert_eq!(a, write_tracks(&simulate(&scene).tracks));
    let mut other = scene.clone();
    other.noise_seed += 1;
    assert_ne!(a, write_tracks(&simulate(&other).tracks));
}

/// The golden file pins the exact bytes: the wasm build must produce the same (see tests/wasm.rs).
#[test]
fn the_small_scene_matches_its_golden_file() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden");
    let scene = Scene::from_json(&std::fs::read_to_string(format!("{dir}/small-scene.json")).unwrap()).unwrap();
    let text = write_tracks(&simulate(&scene).tracks);
    let golden_path = format!("{dir}/small-tracks.txt");
    if std::env::var_os("MONOSLAM_BLESS").is_some() {
        std::fs::write(&golden_path, &text).unwrap();
    }
    let golden = std::fs::read_to_string(&golden_path).expect("golden file (regenerate with MONOSLAM_BLESS=1)");
    assert_eq!(text, golden);
}

#[test]
fn example_scenes_simulate_with_enough_points_in_every_frame() {
    for name in ["room", "corridor"] {
        let scene = Scene::from_json(&example(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let sim = simulate(&scene);
        assert_eq!(sim.truth.len(), 300, "{name}");
        for frame in 0..300 {
            let n = sim.tracks.frame(frame).len();
            assert!(n >= 60, "{name}: frame {frame} sees only {n} points");
        }
        let length: f64 = sim.truth.windows(2).map(|w| (w[1].position - w[0].position).norm()).sum();
        assert!(length > 3.0, "{name}: the camera moves {length} m");
    }
}

fn with_corruption(corruption: serde_json::Value) -> Scene {
    let mut v: serde_json::Value = serde_json::from_str(&example("room")).unwrap();
    for (k, c) in corruption.as_object().unwrap() {
        v[k] = c.clone();
    }
    Scene::from_json(&v.to_string()).unwrap()
}

#[test]
fn outliers_replace_the_given_fraction_and_leave_the_rest_untouched() {
    let clean = simulate(&Scene::from_json(&example("room")).unwrap());
    let dirty = simulate(&with_corruption(serde_json::json!({"outliers": {"fraction": 0.1, "seed": 9}})));
    assert_eq!(clean.tracks.len(), dirty.tracks.len());
    let n = clean.tracks.len() as f64;
    let k = dirty.outliers.len() as f64;
    // Binomial(n, 0.1): σ = sqrt(n · 0.09) ≈ 74 for n ≈ 61,600.
    assert!((k - 0.1 * n).abs() < 4.0 * (n * 0.09).sqrt(), "{k} outliers of {n}");
    let outliers: std::collections::HashSet<(u32, u32)> = dirty.outliers.iter().copied().collect();
    let mut moved = 0;
    for (a, b) in clean.tracks.observations().iter().zip(dirty.tracks.observations()) {
        assert_eq!((a.frame, a.feature), (b.frame, b.feature));
        if outliers.contains(&(a.frame, a.feature)) {
            assert!((0.0..640.0).contains(&b.u) && (0.0..480.0).contains(&b.v));
            moved += usize::from((a.u - b.u).hypot(a.v - b.v) > 5.0);
        } else {
            assert_eq!((a.u, a.v), (b.u, b.v), "an inlier changed");
        }
    }
    assert!(moved as f64 > 0.95 * k, "outliers are far from the true pixel");
}

#[test]
fn dropout_removes_the_given_fraction() {
    let clean = simulate(&Scene::from_json(&example("room")).unwrap());
    let dropped = simulate(&with_corruption(serde_json::json!({"dropout": {"fraction": 0.3, "seed": 2}})));
    let ratio = dropped.tracks.len() as f64 / clean.tracks.len() as f64;
    assert!((ratio - 0.7).abs() < 0.01, "kept {ratio}");
    // What is kept is unchanged.
    for o in dropped.tracks.observations().iter().step_by(97) {
        let c = clean.tracks.frame(o.frame).iter().find(|c| c.feature == o.feature).unwrap();
        assert_eq!((c.u, c.v), (o.u, o.v));
    }
}

#[test]
fn track_swaps_exchange_nearby_ids_from_their_frame_on() {
    let clean = simulate(&Scene::from_json(&example("room")).unwrap());
    let swapped =
        simulate(&with_corruption(serde_json::json!({"track_swaps": {"count": 3, "max_distance": 25, "seed": 4}})));
    assert_eq!(swapped.swaps.len(), 3);
    let s = swapped.swaps[0];
    let at = |t: &monoslam::tracks::Tracks, frame: u32, id: u32| {
        t.frame(frame).iter().find(|o| o.feature == id).map(|o| (o.u, o.v))
    };
    let (pa, pb) = (at(&clean.tracks, s.frame, s.a).unwrap(), at(&clean.tracks, s.frame, s.b).unwrap());
    assert!((pa.0 - pb.0).hypot(pa.1 - pb.1) < 25.0, "the pair was close");
    // Before the swap frame the ids are the true ones; from it on (until a later swap of the same
    // ids, which this seed does not make) they are exchanged.
    if s.frame > 0 {
        assert_eq!(at(&swapped.tracks, s.frame - 1, s.a), at(&clean.tracks, s.frame - 1, s.a));
    }
    assert_eq!(at(&swapped.tracks, s.frame, s.a), at(&clean.tracks, s.frame, s.b));
    assert_eq!(at(&swapped.tracks, s.frame, s.b), at(&clean.tracks, s.frame, s.a));
}
