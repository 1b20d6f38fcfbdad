//! The scene file's camera, simulated noise and simulated corruption as parameter groups: each
//! field's key, label, unit, hint, kind, default and range, written once here. The page builds its
//! Camera, Simulated noise and Simulated corruption panels from [`scene_schema`] (wasm
//! `sceneSchema`), as it builds the filter's from [`crate::spec::FilterSpec::schema`]; the
//! ranges are the ones the scene's validation applies (the tests check each bound against it).
//!
//! The noise and corruption groups are flat (`outlier_fraction`), where the file nests them
//! (`"outliers": {"fraction"}`); [`FieldSchema`]'s key is the group's, [`SceneField::path`] the
//! file's.

use super::param::{FieldSchema, Range};
#[allow(unused_imports)]
use crate::prelude::*;
use serde::Serialize;
use serde_json::Value;

/// The pixel noise σ is at most this many pixels (far beyond any image; larger values overflow
/// the pixels written).
pub const MAX_PIXEL_STD: f64 = 1e4;
/// At most this many track swaps in a scene (each searches a frame for a nearby pair).
pub const MAX_SWAPS: u32 = 10_000;
/// The largest distance of a swapped pair when a scene's `track_swaps` gives none, pixels.
pub const DEFAULT_SWAP_DISTANCE: f64 = 20.0;

/// One field of a group: its schema and where a scene file writes it.
#[derive(Clone, Debug)]
pub struct SceneField {
    /// The key within the file (`"outliers.fraction"`), below the file's top level.
    pub path: &'static str,
    /// Key (the group's), label, unit, hint, kind, default (`null`: the file's own, no default)
    /// and range.
    pub schema: FieldSchema,
}

/// A field: `kind` "int" or "number".
#[allow(clippy::too_many_arguments)]
fn field(
    key: &'static str,
    path: &'static str,
    kind: &'static str,
    default: Value,
    range: Range,
    label: &'static str,
    unit: &'static str,
    basic: bool,
    hint: &'static str,
) -> SceneField {
    SceneField {
        path,
        schema: FieldSchema {
            key,
            label,
            unit,
            hint,
            kind,
            nullable: None,
            admits_null: false,
            default,
            suggest: None,
            range,
            basic,
            fields: None,
            choices: None,
        },
    }
}

/// A probability per observation, 0 (none) when absent.
fn fraction(key: &'static str, path: &'static str, label: &'static str, basic: bool, hint: &'static str) -> SceneField {
    field(key, path, "number", Value::from(0.0), Range::UNIT, label, "fraction", basic, hint)
}

/// A seed: any non-negative integer, 0 when absent.
fn seed(key: &'static str, path: &'static str, label: &'static str, hint: &'static str) -> SceneField {
    field(key, path, "int", Value::from(0), Range::NON_NEGATIVE, label, "", false, hint)
}

/// The camera's intrinsics (`"camera"`; its distortion is not a field of the panel). No
/// defaults: every scene and config gives its own.
pub fn camera_fields() -> Vec<SceneField> {
    let pixels = Range::at_least(1.0);
    vec![
        field(
            "width",
            "camera.width",
            "int",
            Value::Null,
            pixels,
            "width",
            "px",
            false,
            "image width; points are seen when 0 ≤ u < width",
        ),
        field(
            "height",
            "camera.height",
            "int",
            Value::Null,
            pixels,
            "height",
            "px",
            false,
            "image height; points are seen when 0 ≤ v < height",
        ),
        field(
            "fx",
            "camera.fx",
            "number",
            Value::Null,
            Range::POSITIVE,
            "fx",
            "px",
            false,
            "focal length in pixels, horizontal",
        ),
        field(
            "fy",
            "camera.fy",
            "number",
            Value::Null,
            Range::POSITIVE,
            "fy",
            "px",
            false,
            "focal length in pixels, vertical",
        ),
        field("cx", "camera.cx", "number", Value::Null, Range::ANY, "cx", "px", false, "principal point, u"),
        field("cy", "camera.cy", "number", Value::Null, Range::ANY, "cy", "px", false, "principal point, v"),
    ]
}

/// The simulated pixel noise (`"noise"`); none when absent.
pub fn noise_fields() -> Vec<SceneField> {
    vec![
        field(
            "pixel_std",
            "noise.pixel_std",
            "number",
            Value::from(0.0),
            Range::between(0.0, MAX_PIXEL_STD),
            "pixel noise σ",
            "px",
            true,
            "simulated N(0, σ²) noise added to u and v",
        ),
        seed("seed", "noise.seed", "noise seed", "the same seed gives the same track file"),
    ]
}

/// The simulated corruption (`"outliers"`, `"dropout"`, `"track_swaps"`); none when absent.
pub fn corruption_fields() -> Vec<SceneField> {
    vec![
        fraction(
            "outlier_fraction",
            "outliers.fraction",
            "outliers",
            true,
            "each observation is replaced, with this probability, by a pixel uniform over the image (a mismatch); 0: none",
        ),
        seed("outlier_seed", "outliers.seed", "outlier seed", "of the outliers (each corruption has its own seed)"),
        fraction(
            "dropout_fraction",
            "dropout.fraction",
            "dropout",
            false,
            "each observation is removed with this probability; 0: none",
        ),
        seed("dropout_seed", "dropout.seed", "dropout seed", "of the dropout"),
        field(
            "swap_count",
            "track_swaps.count",
            "int",
            Value::from(0),
            Range::between(0.0, f64::from(MAX_SWAPS)),
            "track swaps",
            "swaps",
            false,
            "this many times, a random frame and a pair of features seen there closer than the max distance exchange their ids from that frame on (a tracker jumping to its neighbour); 0: none",
        ),
        field(
            "swap_max_distance",
            "track_swaps.max_distance",
            "number",
            Value::from(DEFAULT_SWAP_DISTANCE),
            Range::POSITIVE,
            "swap max distance",
            "px",
            false,
            "the largest pixel distance of a swapped pair",
        ),
        seed("swap_seed", "track_swaps.seed", "swap seed", "of the swaps"),
    ]
}

/// The three groups' schemas, for the page: `{camera, noise, corruption}`, each a list of
/// fields in display order.
#[derive(Clone, Debug, Serialize)]
pub struct SceneSchema {
    /// [`camera_fields`].
    pub camera: Vec<FieldSchema>,
    /// [`noise_fields`].
    pub noise: Vec<FieldSchema>,
    /// [`corruption_fields`].
    pub corruption: Vec<FieldSchema>,
}

/// [`SceneSchema`] of the three groups.
pub fn scene_schema() -> SceneSchema {
    let schemas = |fields: Vec<SceneField>| fields.into_iter().map(|f| f.schema).collect();
    SceneSchema {
        camera: schemas(camera_fields()),
        noise: schemas(noise_fields()),
        corruption: schemas(corruption_fields()),
    }
}
