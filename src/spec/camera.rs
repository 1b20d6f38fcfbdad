//! The camera as written in scene and config files (`"camera": {…}`), and its validation.

use crate::geometry::{Camera, Distortion};
use crate::json::{SpecError, finite, positive};
use serde::Deserialize;

/// The camera: image size, intrinsics (pixels) and distortion. Shared with the filter's config.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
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
    /// Lens distortion; `{"model": "none"}` when absent.
    #[serde(default)]
    pub distortion: DistortionSpec,
}

/// The lens distortion model, tagged by `"model"`.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum DistortionSpec {
    /// No distortion.
    #[default]
    None,
    /// Civera's two-parameter radial model (see [`crate::geometry::distortion`]).
    Civera {
        /// mm⁻².
        k1: f64,
        /// mm⁻⁴.
        k2: f64,
        /// Pixel width, mm.
        dx: f64,
        /// Pixel height, mm.
        dy: f64,
    },
}

impl CameraSpec {
    /// The camera, after checking every number (errors name `{key}.field`).
    pub fn build(&self, key: &str) -> Result<Camera, SpecError> {
        let k = |f: &str| format!("{key}.{f}");
        if self.width == 0 {
            return Err(SpecError::new(k("width"), "must be at least 1 pixel"));
        }
        if self.height == 0 {
            return Err(SpecError::new(k("height"), "must be at least 1 pixel"));
        }
        let distortion = match self.distortion {
            DistortionSpec::None => Distortion::None,
            DistortionSpec::Civera { k1, k2, dx, dy } => Distortion::Civera {
                k1: finite(&k("distortion.k1"), k1)?,
                k2: finite(&k("distortion.k2"), k2)?,
                dx: positive(&k("distortion.dx"), dx)?,
                dy: positive(&k("distortion.dy"), dy)?,
            },
        };
        let camera = Camera {
            width: self.width,
            height: self.height,
            fx: positive(&k("fx"), self.fx)?,
            fy: positive(&k("fy"), self.fy)?,
            cx: finite(&k("cx"), self.cx)?,
            cy: finite(&k("cy"), self.cy)?,
            distortion,
        };
        check_distortion_invertible(&camera).map_err(|m| SpecError::new(k("distortion"), m))?;
        Ok(camera)
    }
}

/// The radial map `r ↦ r (1 + k1 r² + k2 r⁴)` must increase over the whole image, or distorted
/// pixels would not have unique undistorted ones.
fn check_distortion_invertible(camera: &Camera) -> Result<(), String> {
    let Distortion::Civera { k1, k2, dx, dy } = camera.distortion else {
        return Ok(());
    };
    let (w, h) = (camera.width as f64, camera.height as f64);
    let s_max = [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)]
        .iter()
        .map(|&(u, v)| (dx * (u - camera.cx)).powi(2) + (dy * (v - camera.cy)).powi(2))
        .fold(0.0, f64::max);
    // d/dr [r (1 + k1 r² + k2 r⁴)] = 1 + 3 k1 s + 5 k2 s² with s = r²: check its minimum on [0, s_max].
    let slope = |s: f64| 1.0 + 3.0 * k1 * s + 5.0 * k2 * s * s;
    let mut candidates = vec![s_max];
    if k2 > 0.0 {
        let s_star = -3.0 * k1 / (10.0 * k2);
        if s_star > 0.0 && s_star < s_max {
            candidates.push(s_star);
        }
    }
    for s in candidates {
        if !(slope(s) > 0.0) {
            return Err(format!(
                "the radial model folds over inside the image (at {:.3} mm from the centre): check k1, k2, dx and dy",
                s.sqrt()
            ));
        }
    }
    Ok(())
}
