//! A dataset folder as a whole, from its files' texts: which files make a TUM RGB-D or EuRoC ASL
//! dataset ([`plan`], given what exists), and what they give ([`read`]): the images in time order,
//! their [`FrameClock`], the calibration, the camera's config file and the truth associated by
//! time. The CLI (`monoslam track DIR`, reading the files) and the page (a folder picked or
//! dropped, reading them in the browser) both go through here, so they find the same files and
//! give the same messages, each naming the file and the line.

use super::calibration::{Calibration, parse_calibration, parse_sensor_extrinsics};
use super::{
    FrameClock, MAX_TRUTH_OFFSET_S, TimedImage, associate, camera_pose, check_time_order, parse_euroc_groundtruth,
    parse_euroc_image_list, parse_tum_image_list,
};
use crate::formats::tum::{StampedPose, parse_tum};
use crate::geometry::{Pose, Quat};
use serde::{Deserialize, Serialize};

/// A dataset folder's layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    /// TUM RGB-D: `rgb.txt`, `groundtruth.txt`.
    Tum,
    /// EuRoC ASL: `mav0/cam0/data.csv`, `mav0/cam0/sensor.yaml`, `mav0/state_groundtruth_estimate0/data.csv`.
    Euroc,
}

impl Layout {
    /// Its name as messages give it.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Tum => "TUM RGB-D",
            Layout::Euroc => "EuRoC ASL",
        }
    }
}

/// The files of a dataset folder to read, each a `/`-separated path as [`plan`]'s `exists` takes
/// them (`None`: not there).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Plan {
    /// The layout.
    pub layout: Layout,
    /// Its name (`TUM RGB-D`, `EuRoC ASL`).
    pub layout_name: String,
    /// The folder the paths start with (`room-tum/`), or `""`.
    pub folder: String,
    /// The image list: `rgb.txt` or `cam0/data.csv`.
    pub list: String,
    /// What the list's file names are relative to (`room-tum/`, `…/mav0/cam0/data/`).
    pub image_dir: String,
    /// EuRoC's `cam0/sensor.yaml`: intrinsics, distortion, `T_BS`.
    pub calibration: Option<String>,
    /// The truth: `groundtruth.txt` or `state_groundtruth_estimate0/data.csv`.
    pub truth: Option<String>,
    /// EuRoC's `state_groundtruth_estimate0/sensor.yaml` (its `T_BS`), when there is one.
    pub truth_sensor: Option<String>,
    /// A `camera.json` at the folder's root (what `monoslam render` writes): the run's config
    /// unless one is given.
    pub camera: Option<String>,
}

/// The texts of a plan's files (each one the plan names; the rest absent).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Texts {
    /// The image list's.
    pub list: String,
    /// The calibration's.
    pub calibration: Option<String>,
    /// The truth's.
    pub truth: Option<String>,
    /// The truth sensor's `sensor.yaml`.
    pub truth_sensor: Option<String>,
    /// The `camera.json`'s.
    pub camera: Option<String>,
}

/// The dataset files of the folder `folder` (`""`, or a prefix ending in `/`), given which paths
/// exist: `rgb.txt` (TUM RGB-D), else `mav0/cam0/data.csv` or `cam0/data.csv` (EuRoC ASL, the
/// folder being `mav0`'s parent or `mav0`). `None` when it is neither.
pub fn plan(folder: &str, exists: &dyn Fn(&str) -> bool) -> Option<Plan> {
    let at = |base: &str, rel: &str| Some(format!("{base}{rel}")).filter(|p| exists(p));
    let camera = at(folder, "camera.json");
    if exists(&format!("{folder}rgb.txt")) {
        return Some(Plan {
            layout: Layout::Tum,
            layout_name: Layout::Tum.name().to_string(),
            list: format!("{folder}rgb.txt"),
            image_dir: folder.to_string(),
            calibration: None,
            truth: at(folder, "groundtruth.txt"),
            truth_sensor: None,
            camera,
            folder: folder.to_string(),
        });
    }
    let mav0 =
        [format!("{folder}mav0/"), folder.to_string()].into_iter().find(|m| exists(&format!("{m}cam0/data.csv")))?;
    Some(Plan {
        layout: Layout::Euroc,
        layout_name: Layout::Euroc.name().to_string(),
        list: format!("{mav0}cam0/data.csv"),
        image_dir: format!("{mav0}cam0/data/"),
        calibration: at(&mav0, "cam0/sensor.yaml"),
        truth: at(&mav0, "state_groundtruth_estimate0/data.csv"),
        truth_sensor: at(&mav0, "state_groundtruth_estimate0/sensor.yaml"),
        camera,
        folder: folder.to_string(),
    })
}

/// What a dataset folder gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Folder {
    /// The plan read.
    pub plan: Plan,
    /// The images (paths as the plan's), in time order.
    pub images: Vec<String>,
    /// Their frame ids and timestamps.
    pub clock: FrameClock,
    /// The calibration read (EuRoC's `cam0/sensor.yaml`) and its path.
    pub calibration: Option<(String, Calibration)>,
    /// The truth file read, and the camera's true pose at each image (`None` where it has none
    /// within [`MAX_TRUTH_OFFSET_S`]).
    pub truth: Option<(String, Vec<Option<Pose>>)>,
}

impl Folder {
    /// The config the folder gives, and its path: its `camera.json`'s text, else its
    /// calibration's camera as a config (`{"camera": …}`); `None` with neither.
    pub fn config(&self, texts: &Texts) -> Option<(String, String)> {
        match (&self.plan.camera, &texts.camera) {
            (Some(name), Some(text)) => Some((name.clone(), text.clone())),
            _ => self
                .calibration
                .as_ref()
                .map(|(name, c)| (name.clone(), format!(r#"{{"camera": {}}}"#, c.camera_json()))),
        }
    }

    /// The truth at the images' timestamps.
    pub fn truth_at_images(&self) -> Vec<StampedPose> {
        self.truth_stamped(|k| self.clock.timestamps[k])
    }

    /// The truth at `time(k)` of each image `k` that has a pose.
    pub fn truth_stamped(&self, time: impl Fn(usize) -> f64) -> Vec<StampedPose> {
        let Some((_, poses)) = &self.truth else {
            return Vec::new();
        };
        poses.iter().enumerate().filter_map(|(k, p)| Some(StampedPose { timestamp: time(k), pose: (*p)? })).collect()
    }

    /// The truth by frame id, as a run takes it.
    pub fn run_truth(&self) -> Option<crate::run::Truth> {
        let (_, poses) = self.truth.as_ref()?;
        Some(crate::run::Truth {
            poses: self.clock.frames.iter().zip(poses).filter_map(|(&f, p)| Some((f, (*p)?))).collect(),
        })
    }

    /// Frame ids with no image (dropped frames).
    pub fn skipped(&self) -> u32 {
        self.clock.frames[self.clock.frames.len() - 1] + 1 - self.clock.frames.len() as u32
    }
}

/// The file a plan names and its text: `None` when the plan names none, an error when its text
/// was not given.
fn text_of<'a>(name: &'a Option<String>, text: &'a Option<String>) -> Result<Option<(&'a str, &'a str)>, String> {
    match (name, text) {
        (None, _) => Ok(None),
        (Some(n), Some(t)) => Ok(Some((n, t))),
        (Some(n), None) => Err(format!("{n}: the plan names it, but its text was not given")),
    }
}

/// The folder of a [`plan`]'s files from their `texts`; `exists` checks that each listed image
/// is there. Errors name the file and the line.
pub fn read(plan: &Plan, texts: &Texts, exists: &dyn Fn(&str) -> bool) -> Result<Folder, String> {
    let list = &plan.list;
    let parsed = match plan.layout {
        Layout::Tum => parse_tum_image_list(&texts.list),
        Layout::Euroc => parse_euroc_image_list(&texts.list),
    };
    let timed: Vec<TimedImage> = parsed.map_err(|e| e.located(list))?;
    let timestamps: Vec<f64> = timed.iter().map(|t| t.timestamp).collect();
    let clock = FrameClock::new(&timestamps).map_err(|e| format!("{list}: {e}"))?;
    let mut images = Vec::with_capacity(timed.len());
    for (k, t) in timed.iter().enumerate() {
        let path = format!("{}{}", plan.image_dir, t.file);
        if !exists(&path) {
            return Err(format!("{list}: image {} ({}) is not a file: {path} does not exist", k + 1, t.file));
        }
        images.push(path);
    }
    let calibration = match text_of(&plan.calibration, &texts.calibration)? {
        Some((name, text)) => Some((name.to_string(), parse_calibration(text).map_err(|e| e.located(name))?)),
        None => None,
    };
    let truth = match text_of(&plan.truth, &texts.truth)? {
        None => None,
        Some((name, text)) => {
            let poses = match plan.layout {
                Layout::Tum => tum_truth(name, text)?,
                Layout::Euroc => euroc_truth(plan, name, text, texts, calibration.as_ref())?,
            };
            Some((name.to_string(), associated(name, &poses, &clock)?))
        }
    };
    Ok(Folder { plan: plan.clone(), images, clock, calibration, truth })
}

/// TUM's `groundtruth.txt`: the camera's poses, in time order.
fn tum_truth(name: &str, text: &str) -> Result<Vec<StampedPose>, String> {
    let poses = parse_tum(text).map_err(|e| e.located(name))?;
    check_time_order(&poses).map_err(|e| format!("{name}: {e}"))?;
    Ok(poses)
}

/// EuRoC's body poses (or its sensor's, with the `T_BS` of its `sensor.yaml`) taken into the
/// camera by cam0's `T_BS`.
fn euroc_truth(
    plan: &Plan,
    name: &str,
    text: &str,
    texts: &Texts,
    calibration: Option<&(String, Calibration)>,
) -> Result<Vec<StampedPose>, String> {
    let Some((_, Calibration { body_from_camera: Some(body_from_camera), .. })) = calibration else {
        let yaml = plan.calibration.clone().unwrap_or_else(|| plan.list.replace("data.csv", "sensor.yaml"));
        return Err(format!(
            "{name}: the truth is the body's, but {yaml} gives no T_BS (body_from_camera) to take it into the camera"
        ));
    };
    let identity = Pose::new(nalgebra::Vector3::zeros(), Quat::IDENTITY);
    let body_from_sensor = match text_of(&plan.truth_sensor, &texts.truth_sensor)? {
        Some((yaml, t)) => parse_sensor_extrinsics(t).map_err(|e| e.located(yaml))?.unwrap_or(identity),
        None => identity,
    };
    let poses = parse_euroc_groundtruth(text).map_err(|e| e.located(name))?;
    Ok(poses
        .iter()
        .map(|p| StampedPose {
            timestamp: p.timestamp,
            pose: camera_pose(&p.pose, &body_from_sensor, body_from_camera),
        })
        .collect())
}

/// The truth's poses associated to the clock's images; an error when they cover none of them.
fn associated(name: &str, poses: &[StampedPose], clock: &FrameClock) -> Result<Vec<Option<Pose>>, String> {
    let got = associate(&clock.timestamps, poses, MAX_TRUTH_OFFSET_S);
    if got.iter().all(Option::is_none) {
        let span = |a: f64, b: f64| format!("{a} … {b} s");
        let (t0, t1) = (clock.timestamps[0], clock.timestamps[clock.timestamps.len() - 1]);
        let truth_span = match (poses.first(), poses.last()) {
            (Some(a), Some(b)) => span(a.timestamp, b.timestamp),
            _ => "none".to_string(),
        };
        return Err(format!(
            "{name}: its poses ({truth_span}) cover none of the {} images ({}) within {} ms",
            clock.timestamps.len(),
            span(t0, t1),
            MAX_TRUTH_OFFSET_S * 1e3
        ));
    }
    Ok(got)
}
