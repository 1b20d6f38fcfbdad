//! Dataset folders for JS (the page's folder picker and drop): which files of a folder make a TUM
//! RGB-D or EuRoC ASL dataset (`datasetPlan`, found as `monoslam track DIR` finds them), and the
//! dataset from their texts (`datasetFromTexts`): the images in time order, their frame ids, the
//! camera's config and the truth associated by time — the library's [`crate::dataset`] parsers,
//! with the CLI's messages (each naming the file and the line). `FrameClock` puts a run's
//! trajectory and tracks at the images' own times and frame ids, as the CLI writes them.
//!
//! Which files a folder has and what they give is [`crate::dataset::folder`]'s (the CLI's too);
//! here, in plain Rust unit-tested on the host ([`plan`], [`from_texts`]), only the folder the paths
//! share, the run's config and the truth's two TUM texts are made; the bindings convert.

use super::to_js;
use crate::dataset::FrameClock;
use crate::dataset::folder::{Folder, read};
pub use crate::dataset::folder::{Layout, Plan, Texts};
use crate::ekf::Config;
use crate::formats::tum::write_tum;
use serde::Serialize;
use serde_json::{Value, json};
use std::collections::HashSet;
use wasm_bindgen::prelude::*;

/// The truth of a dataset, associated to its images by time.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct DatasetTruth {
    /// The truth file read.
    pub file: String,
    /// How many images have a pose (within [`MAX_TRUTH_OFFSET_S`](crate::dataset::MAX_TRUTH_OFFSET_S)).
    pub with_pose: usize,
    /// The camera's true poses at the images' timestamps: the TUM file `--truth-out` writes.
    pub tum: String,
    /// The same poses at `frame / fps`: the truth as a run at `fps` reads it (frame ids).
    pub frame_tum: String,
}

/// A dataset read.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Dataset {
    /// The layout.
    pub layout: Layout,
    /// Its name.
    pub layout_name: String,
    /// The image list read.
    pub list: String,
    /// The images (paths of the folder's list), in time order.
    pub images: Vec<String>,
    /// Their frame ids ([`FrameClock`]: a dropped image is a gap).
    pub frames: Vec<u32>,
    /// Their timestamps, s.
    pub timestamps: Vec<f64>,
    /// Frames per second, from the median interval.
    pub fps: f64,
    /// Frame ids with no image (dropped frames).
    pub skipped: u32,
    /// The calibration read (EuRoC's cam0/sensor.yaml), if any.
    pub calibration: Option<String>,
    /// The run's config (JSON text): the `camera.json` given, else the calibration's camera, with
    /// [`Dataset::filter`]'s fields in its `"filter"`; `None` when the folder has neither.
    pub config: Option<String>,
    /// The file the config's camera comes from.
    pub config_from: Option<String>,
    /// The filter fields the dataset sets: `fps` (the clock's), and `initial_position` and
    /// `initial_rotation` at the truth's pose of the first image (the filter starts in the
    /// truth's world frame, as `monoslam track --run` starts it), when it has one.
    pub filter: Value,
    /// The truth, if the folder has one.
    pub truth: Option<DatasetTruth>,
}

/// The folder every path starts with (`name/`), or `""` when they do not share one.
fn common_folder(paths: &[String]) -> String {
    let first = |p: &str| p.split_once('/').map(|(f, _)| f.to_string());
    let Some(folder) = paths.first().and_then(|p| first(p)) else {
        return String::new();
    };
    if paths.iter().all(|p| first(p).as_deref() == Some(folder.as_str())) {
        format!("{folder}/")
    } else {
        String::new()
    }
}

/// The dataset files among `paths` (a folder's files, `/`-separated, as a browser's
/// `webkitRelativePath` gives them: `room-tum/rgb.txt`), found as `monoslam track DIR` finds
/// them in the folder `DIR` the paths share ([`crate::dataset::folder::plan`]). `None` when it is
/// neither a TUM RGB-D nor an EuRoC ASL folder.
pub fn plan(paths: &[String]) -> Option<Plan> {
    let set: HashSet<&str> = paths.iter().map(String::as_str).collect();
    crate::dataset::folder::plan(&common_folder(paths), &|p| set.contains(p))
}

/// The dataset of a [`plan`]'s files: their `texts`, and `paths` (the folder's files, to check
/// that each listed image is there). Errors name the file and the line, as the CLI's.
pub fn from_texts(plan: &Plan, texts: &Texts, paths: &[String]) -> Result<Dataset, String> {
    let set: HashSet<&str> = paths.iter().map(String::as_str).collect();
    let folder = read(plan, texts, &|p| set.contains(p))?;
    let mut filter = json!({"fps": folder.clock.fps});
    if let Some((_, poses)) = &folder.truth
        && let Some(Some(p)) = poses.first()
    {
        let q = p.world_from_camera;
        filter["initial_position"] = json!([p.position.x, p.position.y, p.position.z]);
        filter["initial_rotation"] = json!([q.w, q.x, q.y, q.z]);
    }
    let camera = folder.config(texts);
    let config = camera.as_ref().map(|(name, text)| config_with(name, text, &filter)).transpose()?;
    Ok(Dataset {
        layout: plan.layout,
        layout_name: plan.layout.name().to_string(),
        list: plan.list.clone(),
        skipped: folder.skipped(),
        fps: folder.clock.fps,
        calibration: folder.calibration.as_ref().map(|(name, _)| name.clone()),
        config,
        config_from: camera.map(|(name, _)| name),
        filter,
        truth: dataset_truth(&folder),
        images: folder.images,
        frames: folder.clock.frames,
        timestamps: folder.clock.timestamps,
    })
}

/// The truth's two TUM texts: at the images' timestamps and at their frame ids' times.
fn dataset_truth(folder: &Folder) -> Option<DatasetTruth> {
    let (file, poses) = folder.truth.as_ref()?;
    let clock = &folder.clock;
    Some(DatasetTruth {
        file: file.clone(),
        with_pose: poses.iter().filter(|p| p.is_some()).count(),
        tum: write_tum(&folder.truth_at_images()),
        frame_tum: write_tum(&folder.truth_stamped(|k| f64::from(clock.frames[k]) / clock.fps)),
    })
}

/// The config of `name` (a config or scene file, JSON) with `filter`'s fields in its `"filter"`
/// section: checked before (errors name the file and the key) and after.
fn config_with(name: &str, text: &str, filter: &Value) -> Result<String, String> {
    Config::from_json(text).map_err(|e| format!("{name}: {e}"))?;
    let mut value: Value = crate::json::parse_json(text).map_err(|e| format!("{name}: {e}"))?;
    let Some(object) = value.as_object_mut() else {
        return Err(format!("{name}: expected a JSON object"));
    };
    let section = object.entry("filter").or_insert_with(|| json!({}));
    if let (Some(section), Some(fields)) = (section.as_object_mut(), filter.as_object()) {
        for (k, v) in fields {
            section.insert(k.clone(), v.clone());
        }
    }
    let merged = value.to_string();
    Config::from_json(&merged).map_err(|e| format!("{name}: {e}"))?;
    Ok(merged)
}

/// `datasetPlan(paths)`: the dataset files of a folder's `paths` (`/`-separated, as
/// `webkitRelativePath`: `room-tum/rgb.txt`): `{layout: "tum" | "euroc", layoutName, folder,
/// list, imageDir, calibration, truth, truthSensor, camera}` (each file a path of `paths`, or
/// `null`), or `null` when it is not a TUM RGB-D or EuRoC ASL folder.
#[wasm_bindgen(js_name = datasetPlan, unchecked_return_type = "DatasetPlan | null")]
pub fn dataset_plan(paths: Vec<String>) -> Result<JsValue, JsError> {
    match plan(&paths) {
        Some(p) => to_js(&p),
        None => Ok(JsValue::NULL),
    }
}

/// `datasetFromTexts(plan, texts, paths)`: the dataset of a `datasetPlan`'s files, from `texts`
/// `{list, calibration?, truth?, truthSensor?, camera?}` (each file the plan names) and the
/// folder's `paths`: `{layout, layoutName, list, images, frames, timestamps, fps, skipped,
/// calibration, config, configFrom, filter, truth: {file, withPose, tum, frameTum} | null}`.
/// Throws the CLI's message, naming the file and the line.
#[wasm_bindgen(js_name = datasetFromTexts, unchecked_return_type = "Dataset")]
pub fn dataset_from_texts(
    #[wasm_bindgen(unchecked_param_type = "DatasetPlan")] plan: JsValue,
    #[wasm_bindgen(unchecked_param_type = "DatasetTexts")] texts: JsValue,
    paths: Vec<String>,
) -> Result<JsValue, JsError> {
    let plan: Plan = serde_wasm_bindgen::from_value(plan).map_err(|e| JsError::new(&format!("plan: {e}")))?;
    let texts: Texts = serde_wasm_bindgen::from_value(texts).map_err(|e| JsError::new(&format!("texts: {e}")))?;
    to_js(&from_texts(&plan, &texts, &paths).map_err(|e| JsError::new(&e))?)
}

/// A dataset's frame clock ([`FrameClock`]): frame ids from the images' timestamps, for a run's
/// files at the images' own times (`runner.trajectoryTum(clock)`, `tracker.tracksText(clock)`).
#[wasm_bindgen(js_name = FrameClock)]
pub struct FrameClockJs {
    pub(crate) inner: FrameClock,
}

#[wasm_bindgen(js_class = FrameClock)]
impl FrameClockJs {
    /// `new FrameClock(timestamps)`: the images' timestamps (s, strictly increasing, at least two).
    #[wasm_bindgen(constructor)]
    pub fn new(timestamps: Vec<f64>) -> Result<FrameClockJs, JsError> {
        FrameClock::new(&timestamps).map(|inner| FrameClockJs { inner }).map_err(|e| JsError::new(&e.to_string()))
    }

    /// Frames per second (the inverse of the median interval).
    #[wasm_bindgen(getter)]
    pub fn fps(&self) -> f64 {
        self.inner.fps
    }

    /// Each image's frame id.
    pub fn frames(&self) -> Vec<u32> {
        self.inner.frames.clone()
    }

    /// The timestamp of frame `frame` (an image's own, else interpolated at the clock's rate).
    #[wasm_bindgen(js_name = timestampOf)]
    pub fn timestamp_of(&self, frame: u32) -> f64 {
        self.inner.timestamp_of(frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paths(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    const TUM_LIST: &str = "# color images\n0.0 rgb/a.png\n0.05 rgb/b.png\n0.1 rgb/c.png\n0.2 rgb/d.png\n";
    const TUM_TRUTH: &str =
        "0 0 0 0 0 0 0 1\n0.05 0.1 0 0 0 0 0 1\n0.1 0.2 0 0 0 0 0 1\n0.15 0.3 0 0 0 0 0 1\n0.2 0.4 0 0 0 0 0 1\n";
    const CAMERA: &str = r#"{"camera": {"width": 64, "height": 48, "fx": 50, "fy": 50, "cx": 32, "cy": 24}, "filter": {"pixel_std": 2}}"#;

    fn tum_folder() -> Vec<String> {
        paths(&[
            "d/rgb.txt",
            "d/groundtruth.txt",
            "d/camera.json",
            "d/rgb/a.png",
            "d/rgb/b.png",
            "d/rgb/c.png",
            "d/rgb/d.png",
        ])
    }

    #[test]
    fn a_folder_s_layout_is_found_as_the_cli_finds_it() {
        let p = plan(&tum_folder()).unwrap();
        assert_eq!((p.layout, p.folder.as_str(), p.list.as_str()), (Layout::Tum, "d/", "d/rgb.txt"));
        assert_eq!((p.truth.as_deref(), p.camera.as_deref()), (Some("d/groundtruth.txt"), Some("d/camera.json")));
        let e =
            plan(&paths(&["V1/mav0/cam0/data.csv", "V1/mav0/cam0/sensor.yaml", "V1/mav0/cam0/data/1.png"])).unwrap();
        assert_eq!((e.layout, e.image_dir.as_str()), (Layout::Euroc, "V1/mav0/cam0/data/"));
        assert_eq!((e.calibration.as_deref(), e.truth.as_deref()), (Some("V1/mav0/cam0/sensor.yaml"), None));
        // The mav0 folder itself, picked: cam0/data.csv in it.
        let m = plan(&paths(&["mav0/cam0/data.csv", "mav0/state_groundtruth_estimate0/data.csv"])).unwrap();
        assert_eq!(
            (m.list.as_str(), m.truth.as_deref()),
            ("mav0/cam0/data.csv", Some("mav0/state_groundtruth_estimate0/data.csv"))
        );
        assert_eq!(plan(&paths(&["f/a.png", "f/b.png"])), None);
        assert_eq!(plan(&[]), None);
        // Files of no one folder: the paths as they are.
        assert_eq!(plan(&paths(&["rgb.txt", "rgb/a.png"])).unwrap().list, "rgb.txt");
    }

    #[test]
    fn a_tum_folder_gives_its_clock_config_and_truth() {
        let folder = tum_folder();
        let p = plan(&folder).unwrap();
        let texts = Texts {
            list: TUM_LIST.into(),
            truth: Some(TUM_TRUTH.into()),
            camera: Some(CAMERA.into()),
            ..Texts::default()
        };
        let d = from_texts(&p, &texts, &folder).unwrap();
        assert_eq!(d.images, paths(&["d/rgb/a.png", "d/rgb/b.png", "d/rgb/c.png", "d/rgb/d.png"]));
        assert_eq!((d.frames.clone(), d.fps, d.skipped), (vec![0, 1, 2, 4], 20.0, 1));
        let t = d.truth.as_ref().unwrap();
        assert_eq!((t.file.as_str(), t.with_pose), ("d/groundtruth.txt", 4));
        let lines = |s: &str| s.lines().filter(|l| !l.starts_with('#')).map(str::to_string).collect::<Vec<_>>();
        assert_eq!(
            lines(&t.tum),
            ["0 0 0 0 0 0 0 1", "0.05 0.1 0 0 0 0 0 1", "0.1 0.2 0 0 0 0 0 1", "0.2 0.4 0 0 0 0 0 1"]
        );
        assert_eq!(lines(&t.frame_tum), lines(&t.tum), "at 20 Hz from 0, frame / fps is the timestamp");
        // The config: the camera.json with the clock's rate and the truth's first pose.
        let c = Config::from_json(d.config.as_deref().unwrap()).unwrap();
        assert_eq!((c.filter.fps, c.filter.pixel_std, d.config_from.as_deref()), (20.0, 2.0, Some("d/camera.json")));
        assert_eq!(
            d.filter,
            json!({"fps": 20.0, "initial_position": [0.0, 0.0, 0.0], "initial_rotation": [1.0, 0.0, 0.0, 0.0]})
        );
        // The frames' truth is what a run at that rate reads.
        let truth = crate::wasm::core::truth_from(&t.frame_tum, d.fps, "truth").unwrap();
        assert_eq!(truth.poses.keys().copied().collect::<Vec<_>>(), vec![0, 1, 2, 4]);
        // Without a camera.json, no config (the page asks for one).
        let d = from_texts(&Plan { camera: None, ..p }, &Texts { camera: None, ..texts }, &folder).unwrap();
        assert_eq!((d.config, d.config_from), (None, None));
    }

    #[test]
    fn bad_folders_name_the_file_and_the_line() {
        let folder = tum_folder();
        let p = plan(&folder).unwrap();
        let with = |list: &str, truth: Option<&str>, camera: Option<&str>| {
            let texts = Texts {
                list: list.into(),
                truth: truth.map(Into::into),
                camera: camera.map(Into::into),
                ..Texts::default()
            };
            from_texts(&p, &texts, &folder).unwrap_err()
        };
        let e = with("0.1 rgb/a.png\n0.05 rgb/b.png\n", None, None);
        assert!(e.starts_with("d/rgb.txt:2: timestamp 0.05 does not come after"), "{e}");
        let e = with("0.0 rgb/a.png\n0.05 rgb/x.png\n", None, None);
        assert_eq!(e, "d/rgb.txt: image 2 (rgb/x.png) is not a file: d/rgb/x.png does not exist");
        assert!(with("0.0 rgb/a.png\n", None, None).starts_with("d/rgb.txt: 1 image(s)"));
        let e = with(TUM_LIST, Some("0 0 0\n"), None);
        assert!(e.starts_with("d/groundtruth.txt:1:"), "{e}");
        let e = with(TUM_LIST, Some("100 0 0 0 0 0 0 1\n"), None);
        assert!(e.starts_with("d/groundtruth.txt: its poses (100 … 100 s) cover none of the 4 images"), "{e}");
        let e = with(TUM_LIST, Some(TUM_TRUTH), Some(r#"{"camera": {"width": 0}}"#));
        assert!(e.starts_with("d/camera.json: camera"), "{e}");
        // A plan that names a file whose text is not given.
        let e = from_texts(&p, &Texts { list: TUM_LIST.into(), ..Texts::default() }, &folder).unwrap_err();
        assert_eq!(e, "d/groundtruth.txt: the plan names it, but its text was not given");
    }

    const SENSOR: &str = "T_BS:\n  cols: 4\n  rows: 4\n  data: [0, -1, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n\
        rate_hz: 20\nresolution: [64, 48]\ncamera_model: pinhole\nintrinsics: [50, 50, 32, 24]\n\
        distortion_model: radial-tangential\ndistortion_coefficients: [0.01, 0, 0, 0]\n";

    #[test]
    fn an_euroc_folder_takes_the_body_s_truth_into_the_camera() {
        let folder = paths(&[
            "V/mav0/cam0/data.csv",
            "V/mav0/cam0/sensor.yaml",
            "V/mav0/cam0/data/0.png",
            "V/mav0/cam0/data/50000000.png",
            "V/mav0/state_groundtruth_estimate0/data.csv",
        ]);
        let p = plan(&folder).unwrap();
        let list = "#timestamp [ns],filename\n0,0.png\n50000000,50000000.png\n";
        let truth = "#t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n50000000,1,2,3,1,0,0,0\n";
        let texts = Texts {
            list: list.into(),
            calibration: Some(SENSOR.into()),
            truth: Some(truth.into()),
            ..Texts::default()
        };
        let d = from_texts(&p, &texts, &folder).unwrap();
        assert_eq!(
            (d.frames.clone(), d.fps, d.config_from.as_deref()),
            (vec![0, 1], 20.0, Some("V/mav0/cam0/sensor.yaml"))
        );
        let c = Config::from_json(d.config.as_deref().unwrap()).unwrap();
        assert_eq!((c.camera.width, c.camera.fx, c.filter.fps), (64, 50.0, 20.0));
        // world_from_camera = world_from_body · body_from_camera: the position moves by T_BS's.
        assert_eq!(d.filter["initial_position"], json!([1.5, 2.0, 3.0]));
        // Without the camera's T_BS, the body's truth cannot be used.
        let no_tbs = SENSOR.lines().skip(4).collect::<Vec<_>>().join("\n");
        let e = from_texts(&p, &Texts { calibration: Some(no_tbs), ..texts }, &folder).unwrap_err();
        assert!(e.starts_with("V/mav0/state_groundtruth_estimate0/data.csv: the truth is the body's, but V/mav0/cam0/sensor.yaml gives no T_BS"), "{e}");
    }
}
