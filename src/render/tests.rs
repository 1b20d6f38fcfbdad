use super::*;
use crate::json::parse_json;
use crate::scene::Scene;
use nalgebra::Vector2;

#[test]
fn a_ray_from_inside_a_box_meets_its_far_face() {
    let b = Shape::Box { min: Vector3::new(-2.0, -1.0, 0.0), max: Vector3::new(3.0, 1.0, 2.5) };
    let h = b.intersect(&Vector3::new(0.0, 0.0, 1.0), &Vector3::x()).unwrap();
    assert_eq!(h.distance, 3.0);
    // On the face x = 3 (the first axis' far side): y − min.y (shifted by a face) and z − min.z.
    assert_eq!(h.st, [1.0 + FACE_SHIFT, 1.0]);
    assert_eq!(h.cos_incidence, 1.0);
    // From outside, the near face; pointing away, nothing.
    let h = b.intersect(&Vector3::new(-5.0, 0.5, 1.0), &Vector3::x()).unwrap();
    assert_eq!(h.distance, 3.0);
    assert!(b.intersect(&Vector3::new(-5.0, 0.5, 1.0), &-Vector3::x()).is_none());
    let slanted = Vector3::new(1.0, 1.0, 0.0).normalize();
    let h = b.intersect(&Vector3::new(0.0, 0.0, 1.0), &slanted).unwrap();
    assert!((h.distance - 2f64.sqrt()).abs() < 1e-12 && (h.cos_incidence - slanted.y).abs() < 1e-12, "{h:?}");
}

#[test]
fn a_quad_is_hit_inside_its_edges_only() {
    let q = Shape::Quad {
        corner: Vector3::new(2.0, -1.0, 0.0),
        u: Vector3::new(0.0, 2.0, 0.0),
        v: Vector3::new(0.0, 0.0, 3.0),
    };
    let h = q.intersect(&Vector3::new(0.0, 0.5, 1.5), &Vector3::x()).unwrap();
    assert_eq!((h.distance, h.st), (2.0, [1.5, 1.5]));
    // From behind too.
    assert_eq!(q.intersect(&Vector3::new(4.0, 0.5, 1.5), &-Vector3::x()).unwrap().distance, 2.0);
    assert!(q.intersect(&Vector3::new(0.0, 1.5, 1.5), &Vector3::x()).is_none());
    assert!(q.intersect(&Vector3::new(0.0, 0.5, 1.5), &Vector3::y()).is_none());
}

#[test]
fn textures_are_band_limited_by_the_footprint() {
    let t = Texture::new(3, 0.5, 1.0);
    let greys = |footprint: f64| -> Vec<f64> {
        (0..400).map(|i| t.grey(0.013 * f64::from(i), 0.007 * f64::from(i * 7 % 400), footprint)).collect()
    };
    let spread = |g: &[f64]| {
        let m = g.iter().sum::<f64>() / g.len() as f64;
        (g.iter().map(|v| (v - m).powi(2)).sum::<f64>() / g.len() as f64).sqrt()
    };
    let sharp = greys(1e-4);
    assert!(sharp.iter().all(|g| (0.0..=1.0).contains(g)));
    assert!(spread(&sharp) > 0.08, "{}", spread(&sharp));
    // A sample wider than half the coarsest cell sees mid-grey: every octave faded out.
    assert!(greys(0.3).iter().all(|&g| g == 0.5));
    // Coarser footprints keep fewer octaves: less spread.
    assert!(spread(&greys(0.02)) < spread(&sharp));
    // The same seed gives the same texture; another seed another.
    assert_eq!(Texture::new(3, 0.5, 1.0).grey(0.3, 0.4, 1e-4), t.grey(0.3, 0.4, 1e-4));
    assert_ne!(Texture::new(4, 0.5, 1.0).grey(0.3, 0.4, 1e-4), t.grey(0.3, 0.4, 1e-4));
}

fn room(render: &str) -> (Scene, Render) {
    let text = format!(
        r#"{{"camera": {{"width": 80, "height": 60, "fx": 70, "fy": 70, "cx": 39.5, "cy": 29.5}},
        "trajectory": {{"fps": 10, "keyframes": [{{"frame": 0, "position": [0, 0, 1.2], "look_at": [3, 0.2, 1.1]}},
                                            {{"frame": 9, "position": [0.5, 0.3, 1.2], "look_at": [3, 0.6, 1.0]}}]}},
        "render": {render}}}"#
    );
    let spec: crate::spec::SceneSpec = parse_json(&text).unwrap();
    let scene = Scene::from_spec(&spec).unwrap();
    let render = Render::from_spec(spec.render.as_ref().unwrap()).unwrap();
    (scene, render)
}

const ROOM: &str = r#"{"surfaces": [{"box": {"min": [-3, -2, 0], "max": [3, 2, 2.5]}, "texture": {"seed": 1, "cell": 0.6}},
                                   {"quad": {"corner": [2, -0.5, 0.2], "u": [0, 1, 0], "v": [0, 0, 1]}, "texture": {"seed": 2, "cell": 0.3}}]"#;

#[test]
fn a_rendered_pixel_shows_the_surface_point_that_projects_onto_it() {
    let (scene, render) = room(&format!("{ROOM}}}"));
    let r = Renderer::new(&scene, &render);
    let image = r.frame(0);
    assert_eq!(image.len(), 80 * 60);
    let mean = image.iter().map(|&g| f64::from(g)).sum::<f64>() / image.len() as f64;
    let std = (image.iter().map(|&g| (f64::from(g) - mean).powi(2)).sum::<f64>() / image.len() as f64).sqrt();
    assert!(std > 15.0, "a textured room, not a flat grey: std {std}");
    for pixel in [Vector2::new(40.0, 30.0), Vector2::new(5.0, 50.0), Vector2::new(70.0, 3.0)] {
        let p = r.surface_point(0, &pixel).unwrap();
        // On the quad (x = 2, in front) or on a wall of the box.
        let on_quad = (p.x - 2.0).abs() < 1e-9;
        let on_wall = [p.x + 3.0, p.x - 3.0, p.y + 2.0, p.y - 2.0, p.z, p.z - 2.5].iter().any(|d| d.abs() < 1e-9);
        assert!(on_quad || on_wall, "{p}");
        let back = scene.camera.project_world(&scene.poses[0], &p).unwrap();
        assert!((back - pixel).norm() < 1e-9, "{back} vs {pixel}");
    }
    // Deterministic.
    assert_eq!(r.frame(3), Renderer::new(&scene, &render).frame(3));
}

#[test]
fn noise_blur_and_exposure_change_the_image_as_asked() {
    let (scene, render) = room(&format!("{ROOM}}}"));
    let clean = Renderer::new(&scene, &render).frame(5);
    let mean = |im: &[u8]| im.iter().map(|&g| f64::from(g)).sum::<f64>() / im.len() as f64;
    // Sensor noise: the difference from the clean image has the σ asked (clipping aside).
    let (noisy_scene, noisy) = room(&format!(r#"{ROOM}, "sensor_noise": {{"std": 4, "seed": 9}}}}"#));
    let n = Renderer::new(&noisy_scene, &noisy).frame(5);
    let d: Vec<f64> = n.iter().zip(&clean).map(|(&a, &b)| f64::from(a) - f64::from(b)).collect();
    let sd = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    assert!((sd - 4.0).abs() < 0.4, "{sd}");
    // Exposure: the gain at t = 0.5 s of a 2 s period is 1 + 0.3 sin(π/2) = 1.3.
    let (s2, bright) = room(&format!(r#"{ROOM}, "exposure_change": {{"amplitude": 0.3, "period_s": 2}}}}"#));
    let b = Renderer::new(&s2, &bright).frame(5);
    assert!((mean(&b) / mean(&clean) - 1.3).abs() < 0.03, "{} {}", mean(&b), mean(&clean));
    // Motion blur smooths: less energy in horizontal differences while the camera turns.
    let (s3, blurred) = room(&format!(r#"{ROOM}, "exposure_time": 1.0, "supersampling": 4}}"#));
    let (s4, sharp) = room(&format!(r#"{ROOM}, "supersampling": 4}}"#));
    let energy = |im: &[u8]| im.windows(2).map(|w| (f64::from(w[1]) - f64::from(w[0])).powi(2)).sum::<f64>();
    let (e_blur, e_sharp) =
        (energy(&Renderer::new(&s3, &blurred).frame(5)), energy(&Renderer::new(&s4, &sharp).frame(5)));
    assert!(e_blur < 0.9 * e_sharp, "{e_blur} vs {e_sharp}");
}

#[test]
fn bad_render_sections_name_their_key() {
    let cases = [
        (r#"{"surfaces": []}"#, "render.surfaces"),
        (r#"{"surfaces": [{"box": {"min": [0, 0, 0], "max": [1, 0, 1]}}]}"#, "render.surfaces[0].box"),
        (
            r#"{"surfaces": [{"quad": {"corner": [0, 0, 0], "u": [1, 0, 0], "v": [2, 0, 0]}}]}"#,
            "render.surfaces[0].quad",
        ),
        (r#"{"surfaces": [{}]}"#, "render.surfaces[0]"),
        (
            r#"{"surfaces": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}, "texture": {"cell": 0}}]}"#,
            "render.surfaces[0].texture.cell",
        ),
        (
            r#"{"surfaces": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}}], "supersampling": 0}"#,
            "render.supersampling",
        ),
        (
            r#"{"surfaces": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}}], "exposure_time": 2}"#,
            "render.exposure_time",
        ),
        (r#"{"surfaces": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}}], "background": 300}"#, "render.background"),
        (
            r#"{"surfaces": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}}], "exposure_change": {"amplitude": 2, "period_s": 1}}"#,
            "render.exposure_change.amplitude",
        ),
    ];
    for (json, key) in cases {
        let spec: crate::spec::render::RenderSpec = parse_json(json).unwrap();
        let e = Render::from_spec(&spec).unwrap_err();
        assert_eq!(e.key, key, "{json}: {e}");
    }
}

#[test]
fn tracks_are_scored_against_the_rendered_truth() {
    use crate::tracks::{Observation, Tracks};
    let (scene, render) = room(&format!("{ROOM}}}"));
    let r = Renderer::new(&scene, &render);
    // Feature 0 follows a surface point exactly; feature 1 drifts 0.45 px a frame; feature 2
    // jumps 10 px at frame 5.
    let start = Vector2::new(30.0, 25.0);
    let point = r.surface_point(0, &start).unwrap();
    let mut obs = Vec::new();
    for k in 0..10u32 {
        let truth = scene.camera.project_world(&scene.poses[k as usize], &point).unwrap();
        obs.push(Observation { frame: k, feature: 0, u: truth.x, v: truth.y });
        obs.push(Observation { frame: k, feature: 1, u: truth.x + 0.45 * f64::from(k), v: truth.y });
        let jump = if k >= 5 { 10.0 } else { 0.0 };
        obs.push(Observation { frame: k, feature: 2, u: truth.x, v: truth.y + jump });
    }
    let score = score_tracks(&r, &Tracks::new(obs).unwrap());
    assert_eq!((score.tracks, score.observations), (3, 27));
    // Errors: 9 zeros (feature 0), 0.45…4.05 (feature 1), 4 zeros then 5 × 10 (feature 2).
    assert_eq!(score.mismatches, 3 + 5, "{score:?}");
    assert_eq!(score.mismatched_tracks, 2);
    assert!((score.median_px - 0.45).abs() < 1e-6, "{score:?}");
    assert!((score.p95_px - 10.0).abs() < 1e-6, "{score:?}");
}
