//! `monoslam render SCENE.json --out DIR`: the scene's camera path rendered as grey PNG images of
//! its surfaces (`monoslam::render`), written as a dataset folder with its truth and camera — TUM
//! RGB-D (`rgb.txt`, `rgb/`, `groundtruth.txt`) or EuRoC ASL (`mav0/cam0/…`,
//! `mav0/state_groundtruth_estimate0/data.csv`) — plus `camera.json` (the scene's camera and its
//! frame rate) for `monoslam track DIR --config DIR/camera.json`. The folder is built beside its
//! target and renamed at the end: nothing half-written.

use crate::io::{Failure, bad_input, read_text};
use monoslam::dataset::{compose, inverse};
use monoslam::formats::tum::{StampedPose, write_tum};
use monoslam::geometry::{Distortion, Pose, Quat};
use monoslam::json::parse_json;
use monoslam::render::{Render, Renderer};
use monoslam::scene::{Scene, SceneSpec};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The layout of the folder written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RenderLayout {
    /// TUM RGB-D: rgb.txt, rgb/, groundtruth.txt.
    Tum,
    /// EuRoC ASL: mav0/cam0/{data.csv, data/, sensor.yaml}, mav0/state_groundtruth_estimate0/data.csv.
    Euroc,
}

/// EuRoC's cam0 extrinsics (`T_BS`, body_from_camera, row major), given to the rendered EuRoC
/// folders so that reading them exercises the body-to-camera chain.
pub const EUROC_T_BS: [f64; 16] = [
    0.0148655429818,
    -0.999880929698,
    0.00414029679422,
    -0.0216401454975,
    0.999557249008,
    0.0149672133247,
    0.025715529948,
    -0.064676986768,
    -0.0257744366974,
    0.00375618835797,
    0.999660727178,
    0.00981073058949,
    0.0,
    0.0,
    0.0,
    1.0,
];

/// What `render` reads and writes.
pub struct RenderArgs<'a> {
    pub scene: &'a Path,
    pub out: &'a Path,
    pub layout: RenderLayout,
}

/// A scene file with a render section: its text, the scene and the render.
fn read_render_scene(path: &Path) -> Result<(String, Scene, Render), Failure> {
    let name = path.display().to_string();
    let text = read_text(path)?;
    let spec: SceneSpec = parse_json(&text).map_err(|e| bad_input(format!("{name}: {e}")))?;
    let scene = Scene::from_spec(&spec).map_err(|e| bad_input(format!("{name}: {e}")))?;
    let Some(render_spec) = &spec.render else {
        return Err(bad_input(format!("{name}: no \"render\" section: nothing to draw (see docs/formats.md)")));
    };
    let render = Render::from_spec(render_spec).map_err(|e| bad_input(format!("{name}: {e}")))?;
    Ok((text, scene, render))
}

/// `monoslam tracks score T.txt --scene SCENE.json`.
pub fn cmd_tracks_score(tracks: &Path, scene: &Path) -> Result<(), Failure> {
    let (_, scene_data, render) = read_render_scene(scene)?;
    let t = crate::io::read_tracks(tracks)?;
    if let Some((_, last)) = t.frame_range()
        && last as usize >= scene_data.poses.len()
    {
        return Err(bad_input(format!(
            "{}: frame {last} is past the {} frames of {}",
            tracks.display(),
            scene_data.poses.len(),
            scene.display()
        )));
    }
    let renderer = Renderer::new(&scene_data, &render);
    let s = monoslam::render::score_tracks(&renderer, &t);
    outln!("{} against {}", tracks.display(), scene.display());
    outln!(
        "  tracks              {} whose first pixel sees a surface; {} observations after their first",
        s.tracks,
        s.observations
    );
    outln!(
        "  pixel error         median {:.3} px, 95 % {:.3} px, RMS {:.3} px within {} px",
        s.median_px,
        s.p95_px,
        s.rms_inliers_px,
        monoslam::render::MISMATCH_PX
    );
    outln!(
        "  mismatches          {} observations ({:.2} %) more than {} px off, in {} tracks ({:.1} %)",
        s.mismatches,
        100.0 * s.mismatches as f64 / s.observations.max(1) as f64,
        monoslam::render::MISMATCH_PX,
        s.mismatched_tracks,
        100.0 * s.mismatched_tracks as f64 / s.tracks.max(1) as f64
    );
    Ok(())
}

pub fn cmd_render(a: &RenderArgs) -> Result<(), Failure> {
    let name = a.scene.display().to_string();
    let (text, scene, render) = read_render_scene(a.scene)?;
    let raw: Value = serde_json::from_str(crate_json_text(&text)).map_err(|e| bad_input(format!("{name}: {e}")))?;
    if a.layout == RenderLayout::Euroc && matches!(scene.camera.distortion, Distortion::Civera { .. }) {
        return Err(bad_input(format!(
            "{name}: an EuRoC folder's sensor.yaml holds radial-tangential distortion only, and this camera's is Civera's: write a TUM folder (--layout tum)"
        )));
    }
    if a.out.exists() && std::fs::read_dir(a.out).map_or(true, |mut d| d.next().is_some()) {
        return Err(bad_input(format!("{}: exists and is not an empty folder (nothing was written)", a.out.display())));
    }
    let partial = partial_path(a.out);
    let _ = std::fs::remove_dir_all(&partial);
    let result = write_folder(&scene, &render, &raw, a.layout, &partial);
    match result {
        Ok(summary) => {
            if a.out.exists() {
                std::fs::remove_dir(a.out).map_err(|e| cannot(a.out, e))?;
            }
            std::fs::rename(&partial, a.out).map_err(|e| cannot(a.out, e))?;
            outln!("{summary}");
            outln!("wrote {}", a.out.display());
            Ok(())
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&partial);
            Err(e)
        }
    }
}

/// The scene text without a byte-order mark.
fn crate_json_text(text: &str) -> &str {
    monoslam::json::without_bom(text)
}

/// Where the folder is built before it is renamed to `out`.
fn partial_path(out: &Path) -> PathBuf {
    let name = out.file_name().map_or("render".into(), |n| n.to_string_lossy().into_owned());
    out.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

fn cannot(path: &Path, e: std::io::Error) -> Failure {
    Failure { status: 1, message: format!("{}: cannot write: {e}", path.display()) }
}

fn write(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), Failure> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| cannot(dir, e))?;
    }
    std::fs::write(path, contents).map_err(|e| cannot(path, e))
}

/// Renders every frame into `dir` with the layout's lists, truth and camera files; returns the
/// summary line.
fn write_folder(
    scene: &Scene,
    render: &Render,
    raw: &Value,
    layout: RenderLayout,
    dir: &Path,
) -> Result<String, Failure> {
    let renderer = Renderer::new(scene, render);
    let n = renderer.frames();
    let (w, h) = (scene.camera.width, scene.camera.height);
    let times: Vec<f64> = (0..n).map(|k| k as f64 / scene.fps).collect();
    let nanoseconds: Vec<u64> = (0..n).map(|k| (k as f64 * 1e9 / scene.fps).round() as u64).collect();
    let image_path = |k: usize| match layout {
        RenderLayout::Tum => dir.join(format!("rgb/{:.6}.png", times[k])),
        RenderLayout::Euroc => dir.join(format!("mav0/cam0/data/{}.png", nanoseconds[k])),
    };
    let start = Instant::now();
    let tty = std::io::stderr().is_terminal();
    let done = std::sync::atomic::AtomicUsize::new(0);
    // Frames in parallel, a chunk at a time so that memory holds a chunk's images.
    for chunk in (0..n).collect::<Vec<_>>().chunks(64) {
        let images: Vec<Result<Vec<u8>, Failure>> = chunk
            .par_iter()
            .map(|&k| {
                let grey = image::GrayImage::from_raw(w, h, renderer.frame(k)).expect("width × height bytes");
                let mut png = Vec::new();
                grey.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                    .map_err(|e| Failure { status: 1, message: format!("encoding frame {k}: {e}") })?;
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                if tty && start.elapsed().as_secs_f64() > 0.5 {
                    err!("\rrendering frame {d}/{n} ({:.0}%)", 100.0 * d as f64 / n as f64);
                }
                Ok(png)
            })
            .collect();
        for (&k, png) in chunk.iter().zip(images) {
            write(&image_path(k), png?)?;
        }
    }
    if tty {
        err!("\r\x1b[K");
    }
    let poses = &scene.poses;
    let mut camera_file =
        json!({"camera": raw["camera"].clone(), "filter": raw.get("filter").cloned().unwrap_or(json!({}))});
    camera_file["filter"]["fps"] = json!(scene.fps);
    write(&dir.join("camera.json"), serde_json::to_string_pretty(&camera_file).expect("JSON") + "\n")?;
    match layout {
        RenderLayout::Tum => {
            let mut list = String::from("# color images\n# timestamp filename\n");
            for (k, t) in times.iter().enumerate() {
                let _ = writeln!(list, "{t:.6} rgb/{t:.6}.png");
                let _ = k;
            }
            write(&dir.join("rgb.txt"), list)?;
            let truth: Vec<StampedPose> = times
                .iter()
                .zip(poses)
                .map(|(&t, p)| StampedPose { timestamp: format!("{t:.6}").parse().expect("a number"), pose: *p })
                .collect();
            write(&dir.join("groundtruth.txt"), write_tum(&truth))?;
        }
        RenderLayout::Euroc => {
            let mut list = String::from("#timestamp [ns],filename\n");
            for ns in &nanoseconds {
                let _ = writeln!(list, "{ns},{ns}.png");
            }
            write(&dir.join("mav0/cam0/data.csv"), list)?;
            write(&dir.join("mav0/cam0/sensor.yaml"), sensor_yaml(scene))?;
            let body_from_camera = t_bs();
            let camera_from_body = inverse(&body_from_camera);
            let mut truth = String::from(
                "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n",
            );
            for (ns, p) in nanoseconds.iter().zip(poses) {
                let b = compose(p, &camera_from_body);
                let (t, q) = (b.position, b.world_from_camera);
                let _ = writeln!(truth, "{ns},{},{},{},{},{},{},{}", t.x, t.y, t.z, q.w, q.x, q.y, q.z);
            }
            write(&dir.join("mav0/state_groundtruth_estimate0/data.csv"), truth)?;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    Ok(format!(
        "{n} frames of {w}×{h} rendered from {} surfaces ({}×{} rays a pixel) in {seconds:.1} s ({:.0} ms a frame on {} threads)",
        render.surfaces.len(),
        render.supersampling,
        render.supersampling,
        1e3 * seconds * rayon::current_num_threads() as f64 / n as f64,
        rayon::current_num_threads()
    ))
}

/// EuRoC's cam0 `T_BS` as a pose.
fn t_bs() -> Pose {
    let m = EUROC_T_BS;
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    Pose::new(Vector3::new(m[3], m[7], m[11]), Quat::from_rotation_matrix(&r).normalized().expect("a rotation"))
}

/// The camera's EuRoC `sensor.yaml` (radial-tangential or no distortion).
fn sensor_yaml(scene: &Scene) -> String {
    let c = &scene.camera;
    let (k1, k2, p1, p2, k3) = match c.distortion {
        Distortion::RadialTangential { k1, k2, p1, p2, k3 } => (k1, k2, p1, p2, k3),
        _ => (0.0, 0.0, 0.0, 0.0, 0.0),
    };
    let coefficients = if k3 == 0.0 {
        format!("[{k1:?}, {k2:?}, {p1:?}, {p2:?}]")
    } else {
        format!("[{k1:?}, {k2:?}, {p1:?}, {p2:?}, {k3:?}]")
    };
    let t = EUROC_T_BS.map(|v| format!("{v:?}"));
    format!(
        "# General sensor definitions.\nsensor_type: camera\ncomment: rendered by monoslam render\n\n\
         # Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [{}]\n\n\
         # Camera specific definitions.\nrate_hz: {}\nresolution: [{}, {}]\ncamera_model: pinhole\n\
         intrinsics: [{:?}, {:?}, {:?}, {:?}] #fu, fv, cu, cv\ndistortion_model: radial-tangential\n\
         distortion_coefficients: {coefficients}\n",
        t.join(", "),
        scene.fps,
        c.width,
        c.height,
        c.fx,
        c.fy,
        c.cx,
        c.cy
    )
}
