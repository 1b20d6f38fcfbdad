use super::*;
use crate::geometry::Distortion;

#[test]
fn noise_and_corruption_are_read_without_the_rest() {
    let spec: SceneSpec = json::parse_json(
        r#"{"camera": {"width": 1, "height": 1, "fx": 1, "fy": 1, "cx": 0, "cy": 0},
            "random_points": {"count": 9000000, "min": [0, 0, 0], "max": [1, 1, 1]},
            "trajectory": {"poses": []}, "noise": {"pixel_std": 0.5, "seed": 4}, "track_swaps": {"count": 2}}"#,
    )
    .unwrap();
    let (sigma, seed, c) = noise_and_corruption(&spec).unwrap();
    assert_eq!((sigma, seed, c.swaps, c.swap_max_distance, c.outlier_fraction), (0.5, 4, 2, 20.0, 0.0));
}

#[test]
fn the_swap_count_is_bounded() {
    let spec: SceneSpec = json::parse_json(
        r#"{"camera": {"width": 1, "height": 1, "fx": 1, "fy": 1, "cx": 0, "cy": 0},
            "trajectory": {"poses": []}, "track_swaps": {"count": 100000}}"#,
    )
    .unwrap();
    assert_eq!(noise_and_corruption(&spec).unwrap_err().key, "track_swaps.count");
}

const BASE: &str = r#"{
    "camera": {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240},
    "points": [[5, 0, 1]],
    "trajectory": {"frames": 3, "keyframes": [
        {"frame": 0, "position": [0, 0, 1], "look_at": [5, 0, 1]},
        {"frame": 2, "position": [1, 0, 1], "look_at": [5, 0, 1]}]}
}"#;

fn with(pointer: &str, value: serde_json::Value) -> String {
    let mut v: serde_json::Value = serde_json::from_str(BASE).unwrap();
    let (parent, last) = pointer.rsplit_once('/').unwrap();
    match v.pointer_mut(parent).unwrap() {
        serde_json::Value::Array(a) => a[last.parse::<usize>().unwrap()] = value,
        serde_json::Value::Object(o) => {
            o.insert(last.to_string(), value);
        }
        _ => panic!("{pointer} is not inside an object or array"),
    }
    v.to_string()
}

fn error(text: &str) -> SpecError {
    Scene::from_json(text).expect_err("the scene is invalid")
}

#[test]
fn the_base_scene_is_valid_and_interpolates() {
    let s = Scene::from_json(BASE).unwrap();
    assert_eq!(s.poses.len(), 3);
    assert!((s.poses[1].position - Vector3::new(0.5, 0.0, 1.0)).norm() < 1e-15);
    assert_eq!(s.fps, 30.0);
    assert_eq!(s.pixel_std, 0.0);
}

#[test]
fn a_radial_tangential_camera_is_read_with_k3_zero_when_absent() {
    let euroc = serde_json::json!({"width": 752, "height": 480, "fx": 458.654, "fy": 457.296, "cx": 367.215,
        "cy": 248.375, "distortion": {"model": "radtan", "k1": -0.28340811, "k2": 0.07395907, "p1": 0.00019359,
        "p2": 1.76187114e-05}});
    let scene = Scene::from_json(&with("/camera", euroc.clone())).unwrap();
    let expected =
        Distortion::RadialTangential { k1: -0.28340811, k2: 0.07395907, p1: 0.00019359, p2: 1.76187114e-05, k3: 0.0 };
    assert_eq!(scene.camera.distortion, expected);
    assert_eq!((scene.camera.width, scene.camera.fx, scene.camera.cy), (752, 458.654, 248.375));
    let mut with_k3 = euroc;
    with_k3["distortion"]["k3"] = serde_json::json!(0.01);
    let scene = Scene::from_json(&with("/camera", with_k3)).unwrap();
    assert!(matches!(scene.camera.distortion, Distortion::RadialTangential { k3: 0.01, .. }));
    // Zero coefficients are a pinhole: accepted.
    let zero = serde_json::json!({"model": "radtan", "k1": 0, "k2": 0, "p1": 0, "p2": 0});
    assert!(Scene::from_json(&with("/camera/distortion", zero)).is_ok());
}

#[test]
fn errors_name_the_key() {
    let cases: Vec<(String, &str, &str)> = vec![
        (with("/camera/fx", "500".into()), "camera.fx", "invalid type"),
        (with("/camera/fx", (-1.0).into()), "camera.fx", "positive"),
        (with("/camera/width", 0.into()), "camera.width", "at least 1"),
        (
            with("/camera/distortion", serde_json::json!({"model": "fisheye"})),
            "camera.distortion.model",
            "unknown variant",
        ),
        (
            with(
                "/camera/distortion",
                serde_json::json!({"model": "civera", "k1": 1, "k2": 0, "dx": 0.01, "dy": 0.01, "k3": 0}),
            ),
            "camera.distortion",
            "unknown field `k3`",
        ),
        (
            with(
                "/camera/distortion",
                serde_json::json!({"model": "civera", "k1": -1.0, "k2": 0, "dx": 0.01, "dy": 0.01}),
            ),
            "camera.distortion",
            "folds over",
        ),
        (
            with(
                "/camera/distortion",
                serde_json::json!({"model": "radtan", "k1": -0.28, "k2": 0.07, "p1": 0, "p2": 0, "k4": 0}),
            ),
            "camera.distortion",
            "unknown field `k4`",
        ),
        (
            with("/camera/distortion", serde_json::json!({"model": "radtan", "k1": -0.28, "k2": 0.07, "p1": 0})),
            "camera.distortion",
            "missing field `p2`",
        ),
        // r (1 − r²) peaks at 0.385 (normalised) and the corners are at 0.8: no undistorted point.
        (
            with("/camera/distortion", serde_json::json!({"model": "radtan", "k1": -1, "k2": 0, "p1": 0, "p2": 0})),
            "camera.distortion",
            "cannot be inverted at pixel (0.0, 0.0)",
        ),
        // Civera-sized coefficients (per mm², the corners at 2.8 mm) given to the normalised model.
        (
            with("/camera/distortion", serde_json::json!({"model": "radtan", "k1": -7.6, "k2": 0.9, "p1": 0, "p2": 0})),
            "camera.distortion",
            "check k1, k2, k3, p1 and p2",
        ),
        (with("/trajectory/keyframes/1/frame", 5.into()), "trajectory.keyframes[1].frame", "frames − 1 = 2"),
        (with("/trajectory/keyframes/0/frame", 1.into()), "trajectory.keyframes[0].frame", "frame 0"),
        (with("/trajectory/keyframes/1/look_at", serde_json::json!([1, 0, 1])), "trajectory.keyframes[1]", "coincides"),
        (with("/trajectory/keyframes/0/look_at", serde_json::json!([0, 0, 7])), "trajectory.keyframes[0]", "parallel"),
        (
            with("/trajectory/keyframes/0/position", serde_json::json!([0, 0])),
            "trajectory.keyframes[0].position",
            "invalid length",
        ),
        (with("/trajectory/up", serde_json::json!([0, 0, 0])), "trajectory.up", "zero vector"),
        (with("/points", serde_json::json!([])), "points", "no points"),
        (with("/noise", serde_json::json!({"pixel_std": -1})), "noise.pixel_std", "≥ 0"),
        (with("/noise", serde_json::json!({"sigma": 1})), "noise.sigma", "unknown field `sigma`"),
        (
            with("/random_points", serde_json::json!({"count": 3, "min": [0, 0, 1], "max": [1, 1, 0]})),
            "random_points.min",
            "greater than max[2]",
        ),
        (
            with("/trajectory/poses", serde_json::json!([{"position": [0, 0, 0], "rotation": [1, 0, 0, 0]}])),
            "trajectory",
            "not both",
        ),
        (BASE.replace("\"fy\": 500,", ""), "camera", "missing field `fy`"),
        (BASE.replace("\"points\"", "\"pionts\""), "pionts", "unknown field `pionts`"),
        (BASE.replace("500,", "1e999,"), "camera.fx", "out of range"),
        (BASE.replace("500,", "NaN,"), "camera.fx", "expected value"),
    ];
    for (text, key, needle) in cases {
        let e = error(&text);
        assert_eq!(e.key, key, "{e}");
        assert!(e.to_string().contains(needle), "`{e}` does not mention `{needle}`");
    }
}

#[test]
fn a_degenerate_look_at_between_keyframes_names_the_frame() {
    // The targets cross the camera's path: at frame 1 target = position.
    let text = with(
        "/trajectory/keyframes",
        serde_json::json!([
            {"frame": 0, "position": [0, 0, 1], "look_at": [1, 0, 1]},
            {"frame": 2, "position": [1, 0, 1], "look_at": [0, 0, 1]}]),
    );
    let e = error(&text);
    assert_eq!(e.key, "trajectory.keyframes");
    assert!(e.message.contains("at frame 1 (between keyframes 0 and 1)"), "{e}");
}

#[test]
fn smooth_interpolation_passes_the_keyframes_with_continuous_velocity() {
    let text = with(
        "/trajectory",
        serde_json::json!({"frames": 21, "interpolation": "smooth", "keyframes": [
            {"frame": 0, "position": [0, 0, 1], "look_at": [5, 0, 1]},
            {"frame": 10, "position": [1, 1, 1], "look_at": [5, 2, 1]},
            {"frame": 20, "position": [2, 0, 1], "look_at": [5, 0, 1]}]}),
    );
    let s = Scene::from_json(&text).unwrap();
    assert!((s.poses[10].position - Vector3::new(1.0, 1.0, 1.0)).norm() < 1e-12);
    assert!((s.poses[20].position - Vector3::new(2.0, 0.0, 1.0)).norm() < 1e-12);
    // The change of velocity across the middle keyframe is second order (the curve's
    // acceleration), where linear interpolation has a first-order kink.
    let turn = |p: &[Pose]| ((p[11].position - p[10].position) - (p[10].position - p[9].position)).norm();
    let linear = Scene::from_json(&text.replace("smooth", "linear")).unwrap();
    assert!((turn(&linear.poses) - 0.2).abs() < 1e-12);
    assert!(turn(&s.poses) < 0.25 * turn(&linear.poses), "{}", turn(&s.poses));
    let bad = with("/trajectory", serde_json::json!({"interpolation": "cubic", "keyframes": []}));
    assert_eq!(error(&bad).key, "trajectory.interpolation");
}

#[test]
fn explicit_poses_are_normalised_and_counted() {
    let text = with(
        "/trajectory",
        serde_json::json!({"poses": [
            {"position": [0, 0, 0], "rotation": [0.60001, 0, 0.8, 0]},
            {"position": [0, 0, 1], "rotation": [1, 0, 0, 0]}]}),
    );
    let s = Scene::from_json(&text).unwrap();
    assert_eq!(s.poses.len(), 2);
    assert!((s.poses[0].world_from_camera.norm() - 1.0).abs() < 1e-15);
    let bad = with("/trajectory", serde_json::json!({"poses": [{"position": [0, 0, 0], "rotation": [2, 0, 0, 0]}]}));
    assert_eq!(error(&bad).key, "trajectory.poses[0].rotation");
    let count = with(
        "/trajectory",
        serde_json::json!({"frames": 3, "poses": [{"position": [0, 0, 0], "rotation": [1, 0, 0, 0]}]}),
    );
    assert_eq!(error(&count).key, "trajectory.poses");
}

#[test]
fn corruption_fields_are_checked() {
    let e = error(&with("/outliers", serde_json::json!({"fraction": 1.5})));
    assert_eq!(e.key, "outliers.fraction");
    let e = error(&with("/track_swaps", serde_json::json!({"count": 2, "max_distance": -1})));
    assert_eq!(e.key, "track_swaps.max_distance");
    let s = Scene::from_json(&with("/dropout", serde_json::json!({"fraction": 0.25, "seed": 4}))).unwrap();
    assert_eq!((s.corruption.dropout_fraction, s.corruption.dropout_seed), (0.25, 4));
}

#[test]
fn random_points_accept_one_box_or_several_and_are_seeded() {
    let one = with("/random_points", serde_json::json!({"count": 4, "min": [0, 0, 0], "max": [1, 2, 0], "seed": 3}));
    let s = Scene::from_json(&one).unwrap();
    assert_eq!(s.points.len(), 5);
    assert!(s.points[1..].iter().all(|p| p.z == 0.0 && p.x >= 0.0 && p.x < 1.0 && p.y < 2.0));
    assert_eq!(Scene::from_json(&one).unwrap().points, s.points, "same seed, same points");
    let many = with(
        "/random_points",
        serde_json::json!([{"count": 2, "min": [0, 0, 0], "max": [1, 1, 1]}, {"count": 3, "min": [5, 5, 5], "max": [6, 6, 6], "extra": 1}]),
    );
    let e = error(&many);
    assert_eq!(e.key, "random_points[1].extra");
    assert!(e.message.contains("unknown field `extra`"), "{e}");
}

/// The scene with `path` (`"outliers.fraction"`) set to `value`, its parent object made when
/// absent (a `track_swaps` needs its `count`).
fn with_field(path: &str, value: serde_json::Value) -> String {
    let mut v: serde_json::Value = serde_json::from_str(BASE).unwrap();
    let (parent, key) = path.split_once('.').unwrap();
    let object = v.as_object_mut().unwrap().entry(parent).or_insert_with(|| match parent {
        "noise" => serde_json::json!({"pixel_std": 0.5}),
        "outliers" | "dropout" => serde_json::json!({"fraction": 0.1}),
        "track_swaps" => serde_json::json!({"count": 1}),
        other => panic!("no such group {other}"),
    });
    object.as_object_mut().unwrap().insert(key.to_string(), value);
    v.to_string()
}

#[test]
fn the_page_groups_ranges_are_the_validations_and_their_defaults_the_simulators() {
    use crate::spec::scene_fields::{camera_fields, corruption_fields, noise_fields};
    let fields: Vec<_> = camera_fields().into_iter().chain(noise_fields()).chain(corruption_fields()).collect();
    for f in &fields {
        let (r, kind) = (f.schema.range, f.schema.kind);
        let at = |x: f64| {
            let v = if kind == "int" { serde_json::json!(x as u64) } else { serde_json::json!(x) };
            Scene::from_json(&with_field(f.path, v))
        };
        // Inside: the bound itself (or a little inside an exclusive one), and the default.
        let inside = match (r.min, r.max) {
            (Some(m), _) if r.min_exclusive => m + 0.5,
            (Some(m), _) => m,
            (None, Some(m)) => m,
            (None, None) => 1.0,
        };
        at(inside).unwrap_or_else(|e| panic!("{}: {inside} is inside its range, yet {e}", f.path));
        if let Some(m) = r.max {
            at(m).unwrap_or_else(|e| panic!("{}: its max {m}, yet {e}", f.path));
            let e = at(m + 1.0).expect_err(&format!("{}: above its max {m}", f.path));
            assert_eq!(e.key, f.path, "{e}");
        }
        if let Some(m) = r.min.filter(|m| *m > 0.0 || r.min_exclusive) {
            let outside = if r.min_exclusive { m } else { m - 1.0 };
            let e = at(outside).expect_err(&format!("{}: {outside} is below its range", f.path));
            assert_eq!(e.key, f.path, "{e}");
        }
        // Unbounded sides are unbounded in the validation too.
        if r.min.is_none() {
            at(-1e3).unwrap_or_else(|e| panic!("{}: no lower bound, yet {e}", f.path));
        }
        if r.max.is_none() {
            at(1e3).unwrap_or_else(|e| panic!("{}: no upper bound, yet {e}", f.path));
        }
        if kind == "number" && r.min.is_some() {
            let e = at(-1.0).expect_err(&format!("{}: -1", f.path));
            assert_eq!(e.key, f.path, "{e}");
        }
    }
    // The defaults are the simulator's when the file is silent, for every key of the groups.
    let spec: SceneSpec = json::parse_json(BASE).unwrap();
    let groups = noise_and_corruption_groups(&spec).unwrap();
    for (group, list) in [("noise", noise_fields()), ("corruption", corruption_fields())] {
        let values = groups[group].as_object().unwrap();
        let keys: Vec<&str> = list.iter().map(|f| f.schema.key).collect();
        assert_eq!(
            values.keys().map(String::as_str).collect::<Vec<_>>(),
            keys,
            "{group}: the values' keys are the fields'"
        );
        for f in &list {
            assert_eq!(values[f.schema.key], f.schema.default, "{}: default", f.path);
        }
    }
    // And a file's values come back under their group's keys.
    let text = with_field("track_swaps.max_distance", serde_json::json!(7.5));
    let spec: SceneSpec = json::parse_json(&text).unwrap();
    let groups = noise_and_corruption_groups(&spec).unwrap();
    assert_eq!(
        (groups["corruption"]["swap_count"].as_u64(), groups["corruption"]["swap_max_distance"].as_f64()),
        (Some(1), Some(7.5))
    );
}
