//! `monoslam scene --trajectory PATH.tum`: a scene file around a recorded camera path.

use crate::io::{Failure, bad_input, read_text};
use crate::output::Outputs;
use anyhow::Context;
use monoslam::formats::tum::parse_tum;
use monoslam::json::parse_json;
use monoslam::scene::{TrajectoryScene, scene_from_trajectory};
use monoslam::spec::CameraSpec;
use serde_json::Value;
use std::path::Path;

use monoslam::scene::from_trajectory::DEFAULT_CAMERA;

/// The arguments of `monoslam scene`.
pub struct SceneArgs<'a> {
    pub trajectory: &'a Path,
    pub out: &'a Path,
    pub camera: Option<&'a Path>,
    pub options: TrajectoryScene,
}

pub fn cmd_scene(a: &SceneArgs) -> Result<(), Failure> {
    let (camera_json, camera_name) = match a.camera {
        None => (serde_json::from_str::<Value>(DEFAULT_CAMERA).expect("valid JSON"), "the default camera".to_string()),
        Some(p) => {
            let name = p.display().to_string();
            let v: Value = parse_json(&read_text(p)?).map_err(|e| bad_input(format!("{name}: {e}")))?;
            // A config or scene file (its "camera"), or a bare camera object.
            let cam = match v.get("camera") {
                Some(c) => c.clone(),
                None => v,
            };
            (cam, name)
        }
    };
    let spec: CameraSpec =
        parse_json(&camera_json.to_string()).map_err(|e| bad_input(format!("{camera_name}: {e}")))?;
    let camera = spec.build("camera").map_err(|e| bad_input(format!("{camera_name}: {e}")))?;
    let text = read_text(a.trajectory)?;
    let poses = parse_tum(&text).map_err(|e| bad_input(e.located(&a.trajectory.display().to_string())))?;
    let (scene, info) = scene_from_trajectory(&poses, &camera, &camera_json, &a.options)
        .map_err(|e| bad_input(format!("{}: {e}", a.trajectory.display())))?;
    let mut outputs = Outputs::default();
    outputs.add(Some(a.out), serde_json::to_string(&scene).context("serialising the scene")? + "\n");
    outputs.commit()?;
    let [lo, hi] = info.room;
    outln!(
        "{}: {} frames from pose {} at {} fps; {} points on the walls of a {:.1} × {:.1} × {:.1} m box and around the path; {} seen in the median frame",
        a.trajectory.display(),
        info.frames,
        a.options.start,
        info.fps,
        info.points,
        hi[0] - lo[0],
        hi[1] - lo[1],
        hi[2] - lo[2],
        info.median_visible
    );
    if info.irregular_steps > 0 {
        outln!(
            "note: {} timestamp steps are more than 50 % off the median {:.4} s (dropped frames?): the scene plays the poses at a constant {} fps",
            info.irregular_steps,
            1.0 / info.fps,
            info.fps
        );
    }
    outln!("wrote {}", a.out.display());
    Ok(())
}
