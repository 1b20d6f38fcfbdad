//! `monoslam track DIR` on a dataset folder: which layout it is (TUM RGB-D: `rgb.txt`; EuRoC ASL:
//! `mav0/cam0/data.csv`, or `cam0/data.csv` inside `mav0`), its images in time order, its frame
//! clock, its calibration and its truth associated to each image by time. The parsing is the
//! library's (`monoslam::dataset`); this reads the files and names them in errors.

use crate::io::{Failure, bad_input, read_text};
use monoslam::dataset::calibration::{Calibration, parse_calibration, parse_sensor_extrinsics};
use monoslam::dataset::{
    FrameClock, MAX_TRUTH_OFFSET_S, TimedImage, associate, camera_pose, check_time_order, parse_euroc_groundtruth,
    parse_euroc_image_list, parse_tum_image_list,
};
use monoslam::formats::tum::{StampedPose, parse_tum};
use monoslam::geometry::{Pose, Quat};
use monoslam::run::Truth;
use std::path::{Path, PathBuf};

/// A dataset folder's layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// TUM RGB-D.
    Tum,
    /// EuRoC ASL.
    Euroc,
}

impl Layout {
    pub fn name(self) -> &'static str {
        match self {
            Layout::Tum => "TUM RGB-D",
            Layout::Euroc => "EuRoC ASL",
        }
    }
}

/// A truth file and the camera's pose at each image (`None` where it has none within 20 ms).
pub type FileTruth = (PathBuf, Vec<Option<Pose>>);

/// What a dataset folder gives.
pub struct Dataset {
    pub layout: Layout,
    /// The image list read (rgb.txt, cam0/data.csv).
    pub list: PathBuf,
    /// The images, in time order.
    pub images: Vec<PathBuf>,
    /// Their frame ids and timestamps.
    pub clock: FrameClock,
    /// The folder's own calibration (EuRoC's cam0/sensor.yaml) and where it was read.
    pub calibration: Option<(PathBuf, Calibration)>,
    /// The truth file read, and the camera's true pose at each image (by time, `None` where the
    /// truth has no pose within 20 ms).
    pub truth: Option<FileTruth>,
}

impl Dataset {
    /// The truth as the run takes it: the pose of each frame id that has one.
    pub fn run_truth(&self) -> Option<Truth> {
        let (_, poses) = self.truth.as_ref()?;
        let poses = self.clock.frames.iter().zip(poses).filter_map(|(&f, p)| Some((f, (*p)?))).collect();
        Some(Truth { poses })
    }

    /// The truth at the images' timestamps, as a TUM trajectory.
    pub fn truth_trajectory(&self) -> Vec<StampedPose> {
        let Some((_, poses)) = &self.truth else {
            return Vec::new();
        };
        self.clock
            .timestamps
            .iter()
            .zip(poses)
            .filter_map(|(&timestamp, p)| Some(StampedPose { timestamp, pose: (*p)? }))
            .collect()
    }
}

/// The layout of `dir`, if it is a dataset folder.
pub fn layout_of(dir: &Path) -> Option<(Layout, PathBuf)> {
    if dir.join("rgb.txt").is_file() {
        return Some((Layout::Tum, dir.to_path_buf()));
    }
    [dir.join("mav0"), dir.to_path_buf()]
        .into_iter()
        .find(|mav0| mav0.join("cam0").join("data.csv").is_file())
        .map(|mav0| (Layout::Euroc, mav0))
}

/// Reads the dataset in `dir`, or `None` when it is not one (a plain folder of images).
pub fn read_dataset(dir: &Path) -> Result<Option<Dataset>, Failure> {
    let Some((layout, root)) = layout_of(dir) else {
        return Ok(None);
    };
    let (list, image_dir, calibration_file) = match layout {
        Layout::Tum => (root.join("rgb.txt"), root.clone(), None),
        Layout::Euroc => {
            let cam0 = root.join("cam0");
            (cam0.join("data.csv"), cam0.join("data"), Some(cam0.join("sensor.yaml")))
        }
    };
    let text = read_text(&list)?;
    let parsed = match layout {
        Layout::Tum => parse_tum_image_list(&text),
        Layout::Euroc => parse_euroc_image_list(&text),
    };
    let timed: Vec<TimedImage> = parsed.map_err(|e| bad_input(e.located(&list.display().to_string())))?;
    let clock = FrameClock::new(&timed.iter().map(|t| t.timestamp).collect::<Vec<_>>())
        .map_err(|e| bad_input(format!("{}: {e}", list.display())))?;
    let mut images = Vec::with_capacity(timed.len());
    for (k, t) in timed.iter().enumerate() {
        let path = image_dir.join(&t.file);
        if !path.is_file() {
            return Err(bad_input(format!(
                "{}: image {} ({}) is not a file: {} does not exist",
                list.display(),
                k + 1,
                t.file,
                path.display()
            )));
        }
        images.push(path);
    }
    let calibration = match calibration_file.filter(|f| f.is_file()) {
        Some(f) => Some((f.clone(), read_calibration(&f)?)),
        None => None,
    };
    let truth = match layout {
        Layout::Tum => tum_truth(&root, &clock)?,
        Layout::Euroc => euroc_truth(&root, &clock, calibration.as_ref())?,
    };
    Ok(Some(Dataset { layout, list, images, clock, calibration, truth }))
}

/// A YAML calibration file.
pub fn read_calibration(path: &Path) -> Result<Calibration, Failure> {
    parse_calibration(&read_text(path)?).map_err(|e| bad_input(e.located(&path.display().to_string())))
}

/// The truth's poses associated to the clock's images; an error when they cover none of them.
fn associated(file: &Path, poses: &[StampedPose], clock: &FrameClock) -> Result<Vec<Option<Pose>>, Failure> {
    let got = associate(&clock.timestamps, poses, MAX_TRUTH_OFFSET_S);
    if got.iter().all(Option::is_none) {
        let span = |a: f64, b: f64| format!("{a} … {b} s");
        let (t0, t1) = (clock.timestamps[0], clock.timestamps[clock.timestamps.len() - 1]);
        let truth_span = match (poses.first(), poses.last()) {
            (Some(a), Some(b)) => span(a.timestamp, b.timestamp),
            _ => "none".to_string(),
        };
        return Err(bad_input(format!(
            "{}: its poses ({truth_span}) cover none of the {} images ({}) within {} ms",
            file.display(),
            clock.timestamps.len(),
            span(t0, t1),
            MAX_TRUTH_OFFSET_S * 1e3
        )));
    }
    Ok(got)
}

/// TUM's `groundtruth.txt`: the camera's poses.
fn tum_truth(root: &Path, clock: &FrameClock) -> Result<Option<FileTruth>, Failure> {
    let file = root.join("groundtruth.txt");
    if !file.is_file() {
        return Ok(None);
    }
    let poses = parse_tum(&read_text(&file)?).map_err(|e| bad_input(e.located(&file.display().to_string())))?;
    check_time_order(&poses).map_err(|e| bad_input(format!("{}: {e}", file.display())))?;
    Ok(Some((file.clone(), associated(&file, &poses, clock)?)))
}

/// EuRoC's `state_groundtruth_estimate0/data.csv`: the body's poses (or its sensor's, with the
/// `T_BS` of its `sensor.yaml`), taken into the camera by cam0's `T_BS`.
fn euroc_truth(
    root: &Path,
    clock: &FrameClock,
    calibration: Option<&(PathBuf, Calibration)>,
) -> Result<Option<FileTruth>, Failure> {
    let dir = root.join("state_groundtruth_estimate0");
    let file = dir.join("data.csv");
    if !file.is_file() {
        return Ok(None);
    }
    let Some((_, Calibration { body_from_camera: Some(body_from_camera), .. })) = calibration else {
        return Err(bad_input(format!(
            "{}: the truth is the body's, but {} gives no T_BS (body_from_camera) to take it into the camera",
            file.display(),
            root.join("cam0").join("sensor.yaml").display()
        )));
    };
    let body_from_sensor = match dir.join("sensor.yaml") {
        f if f.is_file() => sensor_extrinsics(&f)?,
        _ => Pose::new(nalgebra::Vector3::zeros(), Quat::IDENTITY),
    };
    let poses =
        parse_euroc_groundtruth(&read_text(&file)?).map_err(|e| bad_input(e.located(&file.display().to_string())))?;
    let camera: Vec<StampedPose> = poses
        .iter()
        .map(|p| StampedPose {
            timestamp: p.timestamp,
            pose: camera_pose(&p.pose, &body_from_sensor, body_from_camera),
        })
        .collect();
    Ok(Some((file.clone(), associated(&file, &camera, clock)?)))
}

/// A non-camera sensor.yaml's `T_BS` (EuRoC's ground-truth and IMU sensors): identity without one.
fn sensor_extrinsics(path: &Path) -> Result<Pose, Failure> {
    let t =
        parse_sensor_extrinsics(&read_text(path)?).map_err(|e| bad_input(e.located(&path.display().to_string())))?;
    Ok(t.unwrap_or(Pose::new(nalgebra::Vector3::zeros(), Quat::IDENTITY)))
}
