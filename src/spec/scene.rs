//! The scene file (JSON) as written by users, before validation. See [`crate::scene`] for the
//! meaning of each key; unknown keys are errors.

pub use super::camera::{CameraSpec, DistortionSpec};
#[allow(unused_imports)]
use crate::prelude::*;
use core::fmt;
use core::marker::PhantomData;
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};

/// A whole scene file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// The camera.
    pub camera: CameraSpec,
    /// Explicit points `[x, y, z]`; their ids are their indices.
    #[serde(default)]
    pub points: Vec<[f64; 3]>,
    /// Uniform random points in one box or a list of boxes, appended after `points`.
    #[serde(default)]
    pub random_points: OneOrMany<RandomPointsSpec>,
    /// The camera's path.
    pub trajectory: TrajectorySpec,
    /// Pixel noise; none when absent.
    #[serde(default)]
    pub noise: Option<NoiseSpec>,
    /// Mismatches: observations replaced by a pixel uniform over the image.
    #[serde(default)]
    pub outliers: Option<FractionSpec>,
    /// Observations removed at random.
    #[serde(default)]
    pub dropout: Option<FractionSpec>,
    /// Pairs of nearby tracks whose ids are exchanged from some frame on.
    #[serde(default)]
    pub track_swaps: Option<TrackSwapsSpec>,
    /// The filter's parameters, so that a scene file serves as a config (ignored by the simulator).
    #[serde(default)]
    pub filter: Option<super::filter::FilterSpec>,
    /// What `monoslam render` draws (ignored by the simulator): see [`crate::render`].
    #[serde(default)]
    pub render: Option<super::render::RenderSpec>,
}

/// `count` points uniform in the box `[min, max]` (a box may be flat: a wall), from `seed`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RandomPointsSpec {
    /// How many points.
    pub count: u32,
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
    /// Seed of the generator (0 when absent).
    #[serde(default)]
    pub seed: u64,
}

/// The trajectory: keyframes with look-at targets, or one explicit pose per frame.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Frames per second (30 when absent); frame `k` is at time `k / fps` seconds.
    #[serde(default)]
    pub fps: Option<f64>,
    /// Number of frames; optional, and checked against the keyframes or poses when given.
    #[serde(default)]
    pub frames: Option<u32>,
    /// The world's up direction for look-at (`[0, 0, 1]` when absent).
    #[serde(default)]
    pub up: Option<[f64; 3]>,
    /// Keyframes, interpolated in frame number.
    #[serde(default)]
    pub keyframes: Option<Vec<KeyframeSpec>>,
    /// How keyframes are interpolated (`"linear"` when absent).
    #[serde(default)]
    pub interpolation: Interpolation,
    /// One pose per frame.
    #[serde(default)]
    pub poses: Option<Vec<PoseSpec>>,
}

/// Interpolation between keyframes.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Straight segments at constant velocity between keyframes (velocity jumps at keyframes).
    #[default]
    Linear,
    /// A Catmull–Rom cubic through the keyframes: continuous velocity, as a real vehicle moves.
    Smooth,
}

/// A keyframe: where the camera is at `frame` and what it looks at.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KeyframeSpec {
    /// Frame number.
    pub frame: u32,
    /// Camera centre.
    pub position: [f64; 3],
    /// The point on the optical axis.
    pub look_at: [f64; 3],
}

/// An explicit pose.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Camera centre.
    pub position: [f64; 3],
    /// Unit quaternion `[w, x, y, z]`, world_from_camera.
    pub rotation: [f64; 4],
}

/// Gaussian pixel noise.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Standard deviation in pixels, on u and on v.
    pub pixel_std: f64,
    /// Seed of the generator (0 when absent).
    #[serde(default)]
    pub seed: u64,
}

/// Each observation is affected with probability `fraction`, independently, from `seed`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FractionSpec {
    /// Probability per observation, in `[0, 1]`.
    pub fraction: f64,
    /// Seed of the generator (0 when absent).
    #[serde(default)]
    pub seed: u64,
}

/// `count` times: a random frame, a random pair of features seen there within `max_distance`
/// pixels of each other, their ids exchanged from that frame on (a tracker jumping tracks).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackSwapsSpec {
    /// Number of swaps.
    pub count: u32,
    /// Largest distance between the two tracks at the swap, pixels (default 20).
    #[serde(default)]
    pub max_distance: Option<f64>,
    /// Seed of the generator (0 when absent).
    #[serde(default)]
    pub seed: u64,
}

/// A JSON value that may be one object or an array of them.
#[derive(Clone, Debug, PartialEq)]
pub struct OneOrMany<T>(pub Vec<T>);

impl<T> Default for OneOrMany<T> {
    fn default() -> Self {
        OneOrMany(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object or an array of objects")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(|t| OneOrMany(vec![t]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                Vec::<T>::deserialize(de::value::SeqAccessDeserializer::new(seq)).map(OneOrMany)
            }
        }
        deserializer.deserialize_any(V(PhantomData))
    }
}
