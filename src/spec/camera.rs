//! The camera as written in scene and config files (`"camera": {…}`), and its validation.

use crate::geometry::{Camera, Distortion};
use crate::json::{SpecError, finite, positive};
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::Vector2;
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
    /// OpenCV's / Kalibr's radial-tangential model on normalised coordinates (see
    /// [`crate::geometry::distortion`]); `k3` is 0 when absent.
    #[serde(rename = "radtan")]
    RadialTangential {
        /// Coefficient of `r²`.
        k1: f64,
        /// Coefficient of `r⁴`.
        k2: f64,
        /// First tangential coefficient.
        p1: f64,
        /// Second tangential coefficient.
        p2: f64,
        /// Coefficient of `r⁶`.
        #[serde(default)]
        k3: f64,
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
            DistortionSpec::RadialTangential { k1, k2, p1, p2, k3 } => Distortion::RadialTangential {
                k1: finite(&k("distortion.k1"), k1)?,
                k2: finite(&k("distortion.k2"), k2)?,
                p1: finite(&k("distortion.p1"), p1)?,
                p2: finite(&k("distortion.p2"), p2)?,
                k3: finite(&k("distortion.k3"), k3)?,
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

/// Distorted pixels must have unique undistorted ones over the whole image.
fn check_distortion_invertible(camera: &Camera) -> Result<(), String> {
    match camera.distortion {
        Distortion::None => Ok(()),
        Distortion::Civera { k1, k2, dx, dy } => check_civera_invertible(camera, k1, k2, dx, dy),
        Distortion::RadialTangential { .. } => check_radtan_invertible(camera),
    }
}

/// [`check_radtan_invertible`] divides each edge and each diagonal of the image into this many
/// steps.
const RADTAN_CHECK_SAMPLES: usize = 128;
/// The round trip of [`check_radtan_invertible`] must come back within this, pixels.
const RADTAN_ROUND_TRIP_PX: f64 = 1e-6;

/// `radtan`: along the image's four edges and two diagonals (129 pixels on each, corners and
/// midpoints included), every distorted pixel must undistort — Newton converges, to a point in
/// the model's range, where the radial profile increases from the centre and the Jacobian's
/// determinant is positive ([`crate::geometry::distortion`]) — and distort back within 1e-6 px.
fn check_radtan_invertible(camera: &Camera) -> Result<(), String> {
    const CHECK: &str =
        "check k1, k2, k3, p1 and p2 (they apply to normalised coordinates, (u − cx)/fx and (v − cy)/fy)";
    let (w, h) = (camera.width as f64, camera.height as f64);
    let lines = [
        ((0.0, 0.0), (w, 0.0)),
        ((w, 0.0), (w, h)),
        ((w, h), (0.0, h)),
        ((0.0, h), (0.0, 0.0)),
        ((0.0, 0.0), (w, h)),
        ((w, 0.0), (0.0, h)),
    ];
    for ((u0, v0), (u1, v1)) in lines {
        for i in 0..=RADTAN_CHECK_SAMPLES {
            let t = i as f64 / RADTAN_CHECK_SAMPLES as f64;
            let p = Vector2::new(u0 + t * (u1 - u0), v0 + t * (v1 - v0));
            let Some(undistorted) = camera.undistort(&p) else {
                return Err(format!(
                    "the radial-tangential model cannot be inverted at pixel ({:.1}, {:.1}) of the image (its map folds over before it reaches there): {CHECK}",
                    p.x, p.y
                ));
            };
            let back = camera.distortion.distort(&camera.intrinsics(), &undistorted);
            let miss = back.map_or(f64::INFINITY, |b| (b - p).norm());
            if !(miss <= RADTAN_ROUND_TRIP_PX) {
                return Err(format!(
                    "pixel ({:.1}, {:.1}) of the image, undistorted and distorted again, misses itself by {miss:.3e} px: {CHECK}",
                    p.x, p.y
                ));
            }
        }
    }
    Ok(())
}

/// `civera`: the radial map `r ↦ r (1 + k1 r² + k2 r⁴)` must increase over the whole image, or
/// distorted pixels would not have unique undistorted ones.
fn check_civera_invertible(camera: &Camera, k1: f64, k2: f64, dx: f64, dy: f64) -> Result<(), String> {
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
