//! The scene file's `"render"` section as written (see [`crate::render`] for its meaning):
//! surfaces with textures, and the sensor's noise, motion blur and exposure. Unknown keys are
//! errors.

#[allow(unused_imports)]
use crate::prelude::*;
use serde::Deserialize;

/// What `monoslam render` draws, and how the sensor takes it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RenderSpec {
    /// The textured surfaces.
    pub surfaces: Vec<SurfaceSpec>,
    /// Samples per pixel side (anti-aliasing; default 2: 4 samples a pixel).
    #[serde(default)]
    pub supersampling: Option<u32>,
    /// Grey level (0–255) where no surface is hit (default 0).
    #[serde(default)]
    pub background: Option<f64>,
    /// Gaussian sensor noise, grey levels.
    #[serde(default)]
    pub sensor_noise: Option<SensorNoiseSpec>,
    /// Motion blur: the shutter open this fraction of the frame interval (default 0: none).
    #[serde(default)]
    pub exposure_time: Option<f64>,
    /// The exposure's gain changing over time: `1 + amplitude · sin(2π t / period_s)`.
    #[serde(default)]
    pub exposure_change: Option<ExposureChangeSpec>,
}

/// A surface: an axis-aligned box (seen from inside when the camera is in it) or a quad, and its
/// texture.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// An axis-aligned box `[min, max]`, metres.
    #[serde(default, rename = "box")]
    pub aabb: Option<BoxSpec>,
    /// A parallelogram: `corner + a u + b v`, `a, b ∈ [0, 1]`, metres.
    #[serde(default)]
    pub quad: Option<QuadSpec>,
    /// Its texture (procedural, seed 0, when absent).
    #[serde(default)]
    pub texture: Option<TextureSpec>,
}

/// An axis-aligned box.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Lower corner, metres.
    pub min: [f64; 3],
    /// Upper corner, metres.
    pub max: [f64; 3],
}

/// A parallelogram.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct QuadSpec {
    /// One corner, metres.
    pub corner: [f64; 3],
    /// The first edge from it, metres.
    pub u: [f64; 3],
    /// The second edge from it, metres.
    pub v: [f64; 3],
}

/// A procedural texture: random grey cells on grids halving from `cell` metres, each octave turned
/// and shifted by its own angle, faded out where a pixel covers its cells (no aliasing).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TextureSpec {
    /// The generator's seed (0 when absent).
    #[serde(default)]
    pub seed: u64,
    /// The coarsest cells' side, metres (default 0.5).
    #[serde(default)]
    pub cell: Option<f64>,
    /// Contrast, 0–1 (default 1): the cells' grey spread about mid-grey.
    #[serde(default)]
    pub contrast: Option<f64>,
}

/// Gaussian noise added to every pixel.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorNoiseSpec {
    /// Standard deviation, grey levels.
    pub std: f64,
    /// Seed (0 when absent).
    #[serde(default)]
    pub seed: u64,
}

/// A sinusoidal change of the exposure's gain.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ExposureChangeSpec {
    /// Relative amplitude, 0–1.
    pub amplitude: f64,
    /// Period, seconds.
    pub period_s: f64,
}
