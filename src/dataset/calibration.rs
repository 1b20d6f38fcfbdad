//! Camera calibrations in YAML, as datasets and calibration tools write them:
//!
//! - **EuRoC** `sensor.yaml`: `resolution: [w, h]`, `intrinsics: [fu, fv, cu, cv]`,
//!   `camera_model: pinhole`, `distortion_model: radial-tangential`, `distortion_coefficients:
//!   [k1, k2, p1, p2]`, `rate_hz`, and `T_BS: {rows: 4, cols: 4, data: […]}` (body_from_sensor, row
//!   major);
//! - **Kalibr** `camchain.yaml`: the same under `cam0:` with `distortion_model: radtan`,
//!   `distortion_coeffs` and `T_cam_imu` (camera_from_imu, a list of four rows);
//! - **OpenCV** (`cv::FileStorage`, `%YAML:1.0`) and **ROS** `camera_info`: `image_width`,
//!   `image_height`, `camera_matrix` (`data`: the 3×3 K, row major), `distortion_coefficients`
//!   (`data: [k1, k2, p1, p2, k3]`), optionally `distortion_model: plumb_bob`.
//!
//! Parsed by `yaml-rust2`, a maintained pure-Rust YAML 1.2 parser: the three layouts use flow and
//! block sequences, nested maps, comments and (OpenCV) tags, more than a hand-written subset
//! would keep up with. Only pinhole cameras with no or radial-tangential distortion are taken; an
//! equidistant (fisheye) model is refused by name.

use crate::geometry::{Pose, Quat};
use nalgebra::{Matrix3, Vector3};
use yaml_rust2::{Yaml, YamlLoader};

/// A calibration's lens distortion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LensDistortion {
    /// None (all coefficients zero, or none given).
    None,
    /// Radial-tangential (OpenCV's `plumb_bob`, Kalibr's `radtan`) on normalised coordinates.
    RadialTangential {
        /// Radial, r².
        k1: f64,
        /// Radial, r⁴.
        k2: f64,
        /// Tangential.
        p1: f64,
        /// Tangential.
        p2: f64,
        /// Radial, r⁶ (OpenCV's fifth coefficient; 0 in EuRoC and Kalibr).
        k3: f64,
    },
}

/// Which layout a calibration was written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CalibrationLayout {
    /// EuRoC's `sensor.yaml`.
    Euroc,
    /// Kalibr's `camchain.yaml`.
    Kalibr,
    /// OpenCV's `cv::FileStorage` or ROS's `camera_info`.
    OpenCv,
}

/// A pinhole camera's calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The layout it was read from.
    pub layout: CalibrationLayout,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// The lens distortion.
    pub distortion: LensDistortion,
    /// body_from_camera (EuRoC `T_BS`; Kalibr's `T_cam_imu` inverted: imu_from_camera), when given.
    pub body_from_camera: Option<Pose>,
    /// The frame rate the file states (EuRoC `rate_hz`), frames/s.
    pub rate_hz: Option<f64>,
}

impl Calibration {
    /// The calibration as a camera file's `"camera"` object (JSON text): the intrinsics and the
    /// distortion in the camera file's terms (`"none"`, or `"radtan"` with `k3` when it is not 0).
    /// `monoslam track` and the page's dataset folders make their config of it.
    pub fn camera_json(&self) -> String {
        let distortion = match self.distortion {
            LensDistortion::None => r#"{"model": "none"}"#.to_string(),
            LensDistortion::RadialTangential { k1, k2, p1, p2, k3 } => {
                let k3 = if k3 == 0.0 { String::new() } else { format!(r#", "k3": {k3:?}"#) };
                format!(r#"{{"model": "radtan", "k1": {k1:?}, "k2": {k2:?}, "p1": {p1:?}, "p2": {p2:?}{k3}}}"#)
            }
        };
        format!(
            r#"{{"width": {}, "height": {}, "fx": {:?}, "fy": {:?}, "cx": {:?}, "cy": {:?}, "distortion": {distortion}}}"#,
            self.width, self.height, self.fx, self.fy, self.cx, self.cy
        )
    }
}

/// Why a text is not a calibration this reads.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}{message}", line.map_or(String::new(), |l| format!("line {l}: ")))]
pub struct CalibrationError {
    /// 1-based line, when known.
    pub line: Option<u64>,
    /// What is wrong.
    pub message: String,
}

impl CalibrationError {
    /// The message in the `file:line: cause` form (`file: cause` without a line).
    pub fn located(&self, source: &str) -> String {
        match self.line {
            Some(l) => format!("{source}:{l}: {}", self.message),
            None => format!("{source}: {}", self.message),
        }
    }
}

/// A located error: the line of `key:` in `text` when it appears there.
struct Ctx<'a> {
    text: &'a str,
}

impl Ctx<'_> {
    fn line_of(&self, key: &str) -> Option<u64> {
        let last = key.rsplit('.').next().unwrap_or(key);
        self.text
            .lines()
            .position(|l| l.trim_start().trim_start_matches("- ").starts_with(&format!("{last}:")))
            .map(|i| i as u64 + 1)
    }

    fn err(&self, key: &str, message: impl std::fmt::Display) -> CalibrationError {
        CalibrationError { line: self.line_of(key), message: format!("{key}: {message}") }
    }

    fn number(&self, key: &str, y: &Yaml) -> Result<f64, CalibrationError> {
        let v = match y {
            Yaml::Real(_) => y.as_f64(),
            Yaml::Integer(i) => Some(*i as f64),
            Yaml::BadValue => return Err(CalibrationError { line: None, message: format!("{key}: missing") }),
            _ => None,
        };
        match v {
            Some(v) if v.is_finite() => Ok(v),
            Some(v) => Err(self.err(key, format!("{v} is not finite"))),
            None => Err(self.err(key, format!("expected a number, found {}", shown(y)))),
        }
    }

    fn numbers(&self, key: &str, y: &Yaml, n: std::ops::RangeInclusive<usize>) -> Result<Vec<f64>, CalibrationError> {
        let Yaml::Array(items) = y else {
            return match y {
                Yaml::BadValue => Err(CalibrationError { line: None, message: format!("{key}: missing") }),
                _ => Err(self.err(key, format!("expected a list of numbers, found {}", shown(y)))),
            };
        };
        if !n.contains(&items.len()) {
            let wanted =
                if n.start() == n.end() { n.start().to_string() } else { format!("{} to {}", n.start(), n.end()) };
            return Err(self.err(key, format!("expected {wanted} numbers, found {}", items.len())));
        }
        items.iter().enumerate().map(|(i, v)| self.number(&format!("{key}[{i}]"), v)).collect()
    }

    /// An image side, pixels: a whole number from 1 to the tracker's largest.
    fn side(&self, key: &str, v: f64) -> Result<u32, CalibrationError> {
        let max = crate::tracker::MAX_SIDE;
        if v >= 1.0 && v <= f64::from(max) && v.fract() == 0.0 {
            Ok(v as u32)
        } else {
            Err(self.err(key, format!("{v} is not an image side of 1 to {max} pixels")))
        }
    }
}

/// A YAML value as shown in a message.
fn shown(y: &Yaml) -> String {
    match y {
        Yaml::String(s) => format!("`{}`", crate::json::clip(s, 40)),
        Yaml::Array(a) => format!("a list of {}", a.len()),
        Yaml::Hash(_) => "a map".to_string(),
        Yaml::Boolean(b) => b.to_string(),
        Yaml::Null => "nothing".to_string(),
        _ => "a value".to_string(),
    }
}

/// Parses a calibration in any of the three layouts.
pub fn parse_calibration(text: &str) -> Result<Calibration, CalibrationError> {
    let doc = load(text)?;
    let not_calibration = || {
        CalibrationError {
        line: None,
        message: "not a camera calibration: expected an EuRoC sensor.yaml (resolution, intrinsics), a Kalibr camchain (cam0: intrinsics, resolution) or an OpenCV/ROS calibration (image_width, image_height, camera_matrix)".to_string(),
    }
    };
    let doc = &doc;
    if !matches!(doc, Yaml::Hash(_)) {
        return Err(not_calibration());
    }
    let ctx = Ctx { text };
    if !doc["intrinsics"].is_badvalue() {
        return euroc_or_kalibr(&ctx, doc, "", CalibrationLayout::Euroc);
    }
    if !doc["camera_matrix"].is_badvalue() {
        return opencv(&ctx, doc);
    }
    if let Yaml::Hash(map) = doc {
        let mut cams = map
            .iter()
            .filter(|(k, v)| k.as_str().is_some_and(|k| k.starts_with("cam")) && !v["intrinsics"].is_badvalue());
        if let Some((Yaml::String(name), cam)) = cams.next() {
            return euroc_or_kalibr(&ctx, cam, &format!("{name}."), CalibrationLayout::Kalibr);
        }
    }
    Err(not_calibration())
}

/// The `T_BS` (body_from_sensor) of any EuRoC `sensor.yaml` (the ground truth's, the IMU's):
/// `None` when it has none.
pub fn parse_sensor_extrinsics(text: &str) -> Result<Option<Pose>, CalibrationError> {
    let doc = load(text)?;
    let ctx = Ctx { text };
    if doc["T_BS"].is_badvalue() {
        return Ok(None);
    }
    let data = ctx.numbers("T_BS.data", &doc["T_BS"]["data"], 16..=16)?;
    rigid(&ctx, "T_BS", &data).map(Some)
}

/// The first YAML document of a text (OpenCV's `%YAML:1.0` line skipped); `Null` when empty.
fn load(text: &str) -> Result<Yaml, CalibrationError> {
    let text = crate::json::without_bom(text);
    // OpenCV writes `%YAML:1.0`, which YAML parsers refuse (the directive is `%YAML 1.0`).
    let body = match text.strip_prefix("%YAML:") {
        Some(rest) => rest.split_once('\n').map_or("", |(_, after)| after),
        None => text,
    };
    let offset = u64::from(body.len() != text.len());
    let docs = YamlLoader::load_from_str(body).map_err(|e| CalibrationError {
        line: Some(e.marker().line() as u64 + offset),
        message: format!("not YAML: {}", e.info()),
    })?;
    Ok(docs.into_iter().next().unwrap_or(Yaml::Null))
}

/// EuRoC's and Kalibr's keys (`prefix` is `cam0.` for Kalibr).
fn euroc_or_kalibr(
    ctx: &Ctx,
    y: &Yaml,
    prefix: &str,
    layout: CalibrationLayout,
) -> Result<Calibration, CalibrationError> {
    let key = |k: &str| format!("{prefix}{k}");
    if let Some(model) = y["camera_model"].as_str()
        && model != "pinhole"
    {
        return Err(ctx.err(&key("camera_model"), format!("`{model}`: only pinhole cameras are supported")));
    }
    let resolution = ctx.numbers(&key("resolution"), &y["resolution"], 2..=2)?;
    let width = ctx.side(&key("resolution"), resolution[0])?;
    let height = ctx.side(&key("resolution"), resolution[1])?;
    let k = ctx.numbers(&key("intrinsics"), &y["intrinsics"], 4..=4)?;
    let coefficients_key =
        if y["distortion_coeffs"].is_badvalue() { "distortion_coefficients" } else { "distortion_coeffs" };
    let distortion = distortion(
        ctx,
        &key("distortion_model"),
        y["distortion_model"].as_str(),
        &key(coefficients_key),
        &y[coefficients_key],
    )?;
    let body_from_camera = match layout {
        CalibrationLayout::Kalibr if !y["T_cam_imu"].is_badvalue() => {
            let rows = match &y["T_cam_imu"] {
                Yaml::Array(rows) if rows.len() == 4 => rows,
                other => {
                    return Err(
                        ctx.err(&key("T_cam_imu"), format!("expected 4 rows of 4 numbers, found {}", shown(other)))
                    );
                }
            };
            let mut m = Vec::with_capacity(16);
            for (i, row) in rows.iter().enumerate() {
                m.extend(ctx.numbers(&format!("{}[{i}]", key("T_cam_imu")), row, 4..=4)?);
            }
            Some(crate::dataset::inverse(&rigid(ctx, &key("T_cam_imu"), &m)?))
        }
        _ if !y["T_BS"].is_badvalue() => {
            let data = ctx.numbers(&key("T_BS.data"), &y["T_BS"]["data"], 16..=16)?;
            Some(rigid(ctx, &key("T_BS"), &data)?)
        }
        _ => None,
    };
    let rate_hz = match &y["rate_hz"] {
        Yaml::BadValue => None,
        r => Some(ctx.number(&key("rate_hz"), r)?).filter(|&r| r > 0.0),
    };
    let c = Calibration {
        layout,
        width,
        height,
        fx: k[0],
        fy: k[1],
        cx: k[2],
        cy: k[3],
        distortion,
        body_from_camera,
        rate_hz,
    };
    check_intrinsics(ctx, &key("intrinsics"), c)
}

/// OpenCV's and ROS's keys.
fn opencv(ctx: &Ctx, y: &Yaml) -> Result<Calibration, CalibrationError> {
    let width = ctx.side("image_width", ctx.number("image_width", &y["image_width"])?)?;
    let height = ctx.side("image_height", ctx.number("image_height", &y["image_height"])?)?;
    let k = ctx.numbers("camera_matrix.data", &y["camera_matrix"]["data"], 9..=9)?;
    if k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
        return Err(ctx.err("camera_matrix", "expected [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew)"));
    }
    let coefficients = match &y["distortion_coefficients"] {
        Yaml::Hash(_) => y["distortion_coefficients"]["data"].clone(),
        other => other.clone(),
    };
    let model = y["distortion_model"].as_str();
    let distortion = distortion(ctx, "distortion_model", model, "distortion_coefficients", &coefficients)?;
    let c = Calibration {
        layout: CalibrationLayout::OpenCv,
        width,
        height,
        fx: k[0],
        fy: k[4],
        cx: k[2],
        cy: k[5],
        distortion,
        body_from_camera: None,
        rate_hz: None,
    };
    check_intrinsics(ctx, "camera_matrix", c)
}

/// The distortion from its model's name and coefficients (none given: none).
fn distortion(
    ctx: &Ctx,
    model_key: &str,
    model: Option<&str>,
    key: &str,
    y: &Yaml,
) -> Result<LensDistortion, CalibrationError> {
    match model {
        None | Some("radial-tangential" | "radtan" | "plumb_bob" | "rational_polynomial") => {}
        Some("none") => return Ok(LensDistortion::None),
        Some(other @ ("equidistant" | "fisheye" | "equi")) => {
            return Err(ctx.err(
                model_key,
                format!("`{other}`: the fisheye (equidistant) model is not supported; radial-tangential is"),
            ));
        }
        Some(other) => {
            return Err(
                ctx.err(model_key, format!("`{other}`: unknown; radial-tangential (radtan, plumb_bob) is supported"))
            );
        }
    }
    if y.is_badvalue() {
        return Ok(LensDistortion::None);
    }
    let d = ctx.numbers(key, y, 4..=8)?;
    if d.len() > 5 && d[5..].iter().any(|&v| v != 0.0) {
        return Err(ctx.err(key, "coefficients past k3 (the rational model's k4–k6) are not supported"));
    }
    if d.iter().all(|&v| v == 0.0) {
        return Ok(LensDistortion::None);
    }
    Ok(LensDistortion::RadialTangential {
        k1: d[0],
        k2: d[1],
        p1: d[2],
        p2: d[3],
        k3: d.get(4).copied().unwrap_or(0.0),
    })
}

fn check_intrinsics(ctx: &Ctx, key: &str, c: Calibration) -> Result<Calibration, CalibrationError> {
    if !(c.fx > 0.0 && c.fy > 0.0) {
        return Err(ctx.err(key, format!("the focal lengths ({}, {}) must be positive", c.fx, c.fy)));
    }
    Ok(c)
}

/// A rigid transform from a row-major 4×4 matrix: its rotation must be one (orthonormal to 1e-3,
/// determinant +1) and its last row `0 0 0 1`.
fn rigid(ctx: &Ctx, key: &str, m: &[f64]) -> Result<Pose, CalibrationError> {
    if m[12..] != [0.0, 0.0, 0.0, 1.0] {
        return Err(ctx.err(key, "the last row must be 0 0 0 1"));
    }
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    let off = (r.transpose() * r - Matrix3::identity()).abs().max();
    if !(off < 1e-3 && r.determinant() > 0.0) {
        return Err(
            ctx.err(key, format!("the upper-left 3×3 is not a rotation (RᵀR is off the identity by {off:.2e})"))
        );
    }
    let q = Quat::from_rotation_matrix(&r).normalized().expect("a rotation's quaternion has norm 1");
    Ok(Pose::new(Vector3::new(m[3], m[7], m[11]), q))
}
