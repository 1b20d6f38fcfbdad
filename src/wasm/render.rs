//! `SceneRenderer`: the renderer with ground truth ([`crate::render`]) for JS — a scene's frames
//! as grey images of its `"render"` section's surfaces (the page's "rendered camera" source, in
//! its Worker), the same bytes as `monoslam render` writes into its PNGs, and the scene's path as
//! the truth.

use crate::formats::tum::{StampedPose, write_tum};
use crate::render::{Render, Renderer};
use crate::scene::{Scene, SceneSpec};
use wasm_bindgen::prelude::*;

/// A scene file's scene and its render section; errors name `name` (as `monoslam render`'s).
pub fn scene_and_render(text: &str, name: &str) -> Result<(Scene, Render), String> {
    let spec: SceneSpec = crate::json::parse_json(text).map_err(|e| format!("{name}: {e}"))?;
    let scene = Scene::from_spec(&spec).map_err(|e| format!("{name}: {e}"))?;
    let Some(render_spec) = &spec.render else {
        return Err(format!("{name}: no \"render\" section: nothing to draw (see docs/formats.md)"));
    };
    let render = Render::from_spec(render_spec).map_err(|e| format!("{name}: {e}"))?;
    Ok((scene, render))
}

/// The scene's path as a TUM trajectory, frame `k` at `k / fps` (the simulator's truth file).
pub fn truth_tum(scene: &Scene) -> String {
    let poses: Vec<StampedPose> = scene
        .poses
        .iter()
        .enumerate()
        .map(|(k, pose)| StampedPose { timestamp: k as f64 / scene.fps, pose: *pose })
        .collect();
    write_tum(&poses)
}

/// A scene's renderer for JS.
#[wasm_bindgen(js_name = SceneRenderer)]
pub struct SceneRendererJs {
    /// Its rays computed once, for every frame.
    renderer: Renderer,
}

#[wasm_bindgen(js_class = SceneRenderer)]
impl SceneRendererJs {
    /// `new SceneRenderer(sceneJson, name)`: a scene file with a `"render"` section; errors name
    /// `name` and the key.
    #[wasm_bindgen(constructor)]
    pub fn new(scene_json: &str, name: &str) -> Result<SceneRendererJs, JsError> {
        let (scene, render) = scene_and_render(scene_json, name).map_err(|e| JsError::new(&e))?;
        Ok(SceneRendererJs { renderer: Renderer::new(&scene, &render) })
    }

    /// Image width, pixels.
    #[wasm_bindgen(getter)]
    pub fn width(&self) -> u32 {
        self.renderer.scene().camera.width
    }

    /// Image height, pixels.
    #[wasm_bindgen(getter)]
    pub fn height(&self) -> u32 {
        self.renderer.scene().camera.height
    }

    /// Number of frames (the scene's path).
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.renderer.frames()
    }

    /// Frames per second.
    #[wasm_bindgen(getter)]
    pub fn fps(&self) -> f64 {
        self.renderer.scene().fps
    }

    /// Frame `k`'s image: `width × height` grey bytes, row by row (a `Uint8Array`).
    pub fn frame(&self, k: usize) -> Result<Vec<u8>, JsError> {
        if k >= self.renderer.frames() {
            return Err(JsError::new(&format!("frame {k}: the scene has {} frames", self.renderer.frames())));
        }
        Ok(self.renderer.frame(k))
    }

    /// The scene's path, frame `k` at `k / fps`: the TUM text `simulate` gives as `truthTum`.
    #[wasm_bindgen(js_name = truthTum)]
    pub fn truth_tum(&self) -> String {
        truth_tum(self.renderer.scene())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"{"camera": {"width": 32, "height": 24, "fx": 30, "fy": 30, "cx": 16, "cy": 12},
        "trajectory": {"fps": 10, "frames": 3, "keyframes": [
            {"frame": 0, "position": [0, 0, 1], "look_at": [1, 0, 1]},
            {"frame": 2, "position": [0.1, 0, 1], "look_at": [1, 0, 1]}]},
        "render": {"surfaces": [{"box": {"min": [-2, -2, 0], "max": [2, 2, 2]}, "texture": {"seed": 1}}]}}"#;

    #[test]
    fn a_scene_renders_its_frames_and_its_truth() {
        let (scene, render) = scene_and_render(SCENE, "s.json").unwrap();
        let r = Renderer::new(&scene, &render);
        assert_eq!(r.frame(1).len(), 32 * 24);
        let tum = truth_tum(&scene);
        assert_eq!(tum.lines().filter(|l| !l.starts_with('#')).count(), 3);
        assert!(tum.lines().nth(2).unwrap().starts_with("0.1 "), "{tum}");
        let points = r#""random_points": [{"count": 5, "min": [1, -1, 0], "max": [1, 1, 2], "seed": 1}], "trajectory""#;
        let no_render = SCENE.split(r#""render""#).next().unwrap().trim_end().trim_end_matches(',').to_string() + "}";
        let no_render = no_render.replace(r#""trajectory""#, points);
        let e = scene_and_render(&no_render, "s.json").unwrap_err();
        assert_eq!(e, "s.json: no \"render\" section: nothing to draw (see docs/formats.md)");
        let e = scene_and_render(&SCENE.replace(r#""seed": 1"#, r#""seed": 1, "cell": -1"#), "s.json").unwrap_err();
        assert!(e.starts_with("s.json: render.surfaces[0].texture.cell"), "{e}");
    }
}
