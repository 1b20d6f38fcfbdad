//! The `"filter"` section: the filter's parameters as written (every field optional) and
//! validated ([`FilterConfig`], whose `Default` documents every default). SI units, per second
//! (Δt = 1 / fps).

use crate::geometry::Quat;
use crate::json::{SpecError, non_negative, parse_json, positive, vector3};
use nalgebra::Vector3;
use serde::{Deserialize, Deserializer};

/// The filter's parameters, validated. [`FilterConfig::default`] documents every default.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterConfig {
    /// Frames per second; Δt between consecutive frames is `1 / fps` seconds. Default 30.
    pub fps: f64,
    /// Initial camera position r⁰ (world, metres). Default the origin.
    pub initial_position: Vector3<f64>,
    /// Initial orientation q⁰, world_from_camera, unit `[w, x, y, z]`. Default identity.
    pub initial_rotation: Quat,
    /// Initial linear velocity v⁰ (world, m/s). Default zero.
    pub initial_velocity: Vector3<f64>,
    /// Initial angular velocity ω⁰ (camera frame, rad/s). Default zero.
    pub initial_angular_velocity: Vector3<f64>,
    /// Standard deviation of each component of v⁰, m/s. Default 0.75 (Civera's 0.025 m/frame).
    pub velocity_std: f64,
    /// Standard deviation of each component of ω⁰, rad/s. Default 0.75 (0.025 rad/frame).
    pub angular_velocity_std: f64,
    /// Process noise: standard deviation σ_a of the linear acceleration, m/s². Default 2.
    pub linear_accel_std: f64,
    /// Process noise: standard deviation σ_α of the angular acceleration, rad/s². Default 2.
    pub angular_accel_std: f64,
    /// Measurement noise: standard deviation of u and of v, pixels. Default 1.
    pub pixel_std: f64,
    /// Inverse depth ρ₀ given to a new feature, 1/m. Default 0.1 (Civera et al. 2008).
    pub initial_inverse_depth: f64,
    /// Standard deviation σ_ρ of ρ₀, 1/m. Default 0.5 (Civera et al. 2008).
    pub inverse_depth_std: f64,
    /// A feature is converted to XYZ when its linearity index falls below this. Default 0.1.
    pub linearity_threshold: f64,
    /// Mahalanobis gate: an observation with `νᵀ S⁻¹ ν` above this χ² value (2 dof) is rejected.
    /// `None` disables the gate. Default 5.9915 (95 %, as Civera's code). Real trackers make
    /// mismatches that a looser gate lets through (on the s3 tracks, 13.8 let the scale collapse);
    /// for purely Gaussian synthetic noise 13.8155 (99.9 %) loses fewer good observations.
    pub gate_chi2: Option<f64>,
    /// A feature not measured for more than this many frames is deleted. Default 20.
    pub max_missed: u32,
    /// A feature predicted in more than `delete_after` frames but used in fewer than this fraction
    /// of them is deleted (Civera's map management: a feature born from a mismatch, or on an
    /// edge the tracker slides along). Default 0.5; 0 turns the rule off.
    pub delete_below_ratio: f64,
    /// See `delete_below_ratio`. Default 5 frames.
    pub delete_after: u32,
    /// At most this many features in the state (`None`: no cap). Default 100.
    pub max_features: Option<usize>,
    /// New features are initialised, best spread over the image first, until this many are
    /// measured in the frame (`None`: initialise every new feature). Default 30.
    pub target_measured: Option<usize>,
    /// A new feature is initialised only from a track that was also observed in the previous
    /// frame, less than this many pixels away (`None`: no such check). A mismatched pixel rarely
    /// lands next to the track's previous one, so features are not born from mismatches — which
    /// the spread over the image would otherwise favour, since mismatches fall where no features
    /// are. The first frame has no previous one. Default 30.
    pub init_max_displacement: Option<f64>,
    /// Iterations of the measurement update: 1 is the EKF, more is the iterated EKF, which
    /// re-linearises at each new estimate (see `crate::ekf::update::iterated_update`). Default 1.
    pub update_iterations: usize,
    /// 1-point RANSAC (Civera, Grasa, Davison & Montiel, JFR 2010) after the gate; `None`: off.
    pub ransac: Option<RansacConfig>,
}

/// Parameters of 1-point RANSAC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RansacConfig {
    /// A measurement supports a hypothesis when its residual is below this, pixels (default: the
    /// filter's `pixel_std`, as Civera's code).
    pub threshold: f64,
    /// Probability of drawing at least one outlier-free hypothesis (default 0.99).
    pub probability: f64,
    /// At most this many hypotheses per frame (default 1000, Civera's starting count).
    pub max_hypotheses: usize,
    /// Seed of the hypothesis draws (mixed with the frame number; default 0).
    pub seed: u64,
}

/// The `"ransac"` object as written; every field optional.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RansacSpec {
    /// See [`RansacConfig::threshold`].
    pub threshold: Option<f64>,
    /// See [`RansacConfig::probability`].
    pub probability: Option<f64>,
    /// See [`RansacConfig::max_hypotheses`].
    pub max_hypotheses: Option<usize>,
    /// See [`RansacConfig::seed`].
    pub seed: Option<u64>,
}

impl Default for FilterConfig {
    fn default() -> Self {
        FilterConfig {
            fps: 30.0,
            initial_position: Vector3::zeros(),
            initial_rotation: Quat::IDENTITY,
            initial_velocity: Vector3::zeros(),
            initial_angular_velocity: Vector3::zeros(),
            velocity_std: 0.75,
            angular_velocity_std: 0.75,
            linear_accel_std: 2.0,
            angular_accel_std: 2.0,
            pixel_std: 1.0,
            initial_inverse_depth: 0.1,
            inverse_depth_std: 0.5,
            linearity_threshold: 0.1,
            gate_chi2: Some(crate::metrics::chi2::CHI2_95_2DOF),
            max_missed: 20,
            delete_below_ratio: 0.5,
            delete_after: 5,
            max_features: Some(100),
            target_measured: Some(30),
            init_max_displacement: Some(30.0),
            update_iterations: 1,
            ransac: None,
        }
    }
}

impl FilterConfig {
    /// Δt between consecutive frames, seconds.
    pub fn frame_interval(&self) -> f64 {
        1.0 / self.fps
    }
}

/// The `"filter"` section as written; `null` disables the optional limits.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    /// See [`FilterConfig::fps`].
    pub fps: Option<f64>,
    /// See [`FilterConfig::initial_position`].
    pub initial_position: Option<[f64; 3]>,
    /// See [`FilterConfig::initial_rotation`].
    pub initial_rotation: Option<[f64; 4]>,
    /// See [`FilterConfig::initial_velocity`].
    pub initial_velocity: Option<[f64; 3]>,
    /// See [`FilterConfig::initial_angular_velocity`].
    pub initial_angular_velocity: Option<[f64; 3]>,
    /// See [`FilterConfig::velocity_std`].
    pub velocity_std: Option<f64>,
    /// See [`FilterConfig::angular_velocity_std`].
    pub angular_velocity_std: Option<f64>,
    /// See [`FilterConfig::linear_accel_std`].
    pub linear_accel_std: Option<f64>,
    /// See [`FilterConfig::angular_accel_std`].
    pub angular_accel_std: Option<f64>,
    /// See [`FilterConfig::pixel_std`].
    pub pixel_std: Option<f64>,
    /// See [`FilterConfig::initial_inverse_depth`].
    pub initial_inverse_depth: Option<f64>,
    /// See [`FilterConfig::inverse_depth_std`].
    pub inverse_depth_std: Option<f64>,
    /// See [`FilterConfig::linearity_threshold`].
    pub linearity_threshold: Option<f64>,
    /// See [`FilterConfig::gate_chi2`]; `null` disables the gate.
    #[serde(default, deserialize_with = "present")]
    pub gate_chi2: Option<Option<f64>>,
    /// See [`FilterConfig::max_missed`].
    pub max_missed: Option<u32>,
    /// See [`FilterConfig::delete_below_ratio`].
    pub delete_below_ratio: Option<f64>,
    /// See [`FilterConfig::delete_after`].
    pub delete_after: Option<u32>,
    /// See [`FilterConfig::max_features`]; `null` for no cap.
    #[serde(default, deserialize_with = "present")]
    pub max_features: Option<Option<usize>>,
    /// See [`FilterConfig::target_measured`]; `null` to initialise every new feature.
    #[serde(default, deserialize_with = "present")]
    pub target_measured: Option<Option<usize>>,
    /// See [`FilterConfig::init_max_displacement`]; `null` for no check.
    #[serde(default, deserialize_with = "present")]
    pub init_max_displacement: Option<Option<f64>>,
    /// See [`FilterConfig::update_iterations`].
    pub update_iterations: Option<usize>,
    /// See [`FilterConfig::ransac`]: an object (`{}` for the defaults) turns it on, `null` off.
    #[serde(default, deserialize_with = "present")]
    pub ransac: Option<Option<RansacSpec>>,
}

/// Distinguishes an absent key (`None`, via `#[serde(default)]`) from `null` (`Some(None)`).
fn present<'de, T: Deserialize<'de>, D: Deserializer<'de>>(d: D) -> Result<Option<Option<T>>, D::Error> {
    Option::<T>::deserialize(d).map(Some)
}

impl FilterSpec {
    /// This spec with every field that `other` sets replaced by `other`'s.
    pub fn overridden_by(&self, other: &FilterSpec) -> FilterSpec {
        macro_rules! pick {
            ($($f:ident),*) => { FilterSpec { $($f: other.$f.clone().or_else(|| self.$f.clone())),* } };
        }
        pick!(
            fps,
            initial_position,
            initial_rotation,
            initial_velocity,
            initial_angular_velocity,
            velocity_std,
            angular_velocity_std,
            linear_accel_std,
            angular_accel_std,
            pixel_std,
            initial_inverse_depth,
            inverse_depth_std,
            linearity_threshold,
            gate_chi2,
            max_missed,
            delete_below_ratio,
            delete_after,
            max_features,
            target_measured,
            init_max_displacement,
            update_iterations,
            ransac
        )
    }

    /// The validated parameters; `default_fps` applies when the spec gives none.
    pub fn build(&self, default_fps: f64) -> Result<FilterConfig, SpecError> {
        let d = FilterConfig::default();
        let k = |f: &str| format!("filter.{f}");
        let pos = |name: &str, v: Option<f64>, default: f64| positive(&k(name), v.unwrap_or(default));
        let nonneg = |name: &str, v: Option<f64>, default: f64| non_negative(&k(name), v.unwrap_or(default));
        let vec3 = |name: &str, v: Option<[f64; 3]>, default: Vector3<f64>| match v {
            Some(a) => vector3(&k(name), a),
            None => Ok(default),
        };
        let initial_rotation = match self.initial_rotation {
            None => d.initial_rotation,
            Some(a) => {
                if a.iter().any(|x| !x.is_finite()) {
                    return Err(SpecError::new(k("initial_rotation"), "has a non-finite component"));
                }
                let q = Quat::from_array(a);
                if (q.norm() - 1.0).abs() > 1e-3 {
                    return Err(SpecError::new(
                        k("initial_rotation"),
                        format!("has norm {}, but must be a unit quaternion [w, x, y, z]", q.norm()),
                    ));
                }
                q.normalized().expect("norm is near 1")
            }
        };
        let gate_chi2 = match self.gate_chi2 {
            None => d.gate_chi2,
            Some(None) => None,
            Some(Some(g)) => Some(positive(&k("gate_chi2"), g)?),
        };
        let cap = |name: &str, v: Option<Option<usize>>, default: Option<usize>| match v {
            None => Ok(default),
            Some(None) => Ok(None),
            Some(Some(0)) => Err(SpecError::new(k(name), "must be at least 1, or null for no limit")),
            Some(Some(n)) => Ok(Some(n)),
        };
        Ok(FilterConfig {
            fps: pos("fps", self.fps, default_fps)?,
            initial_position: vec3("initial_position", self.initial_position, d.initial_position)?,
            initial_rotation,
            initial_velocity: vec3("initial_velocity", self.initial_velocity, d.initial_velocity)?,
            initial_angular_velocity: vec3(
                "initial_angular_velocity",
                self.initial_angular_velocity,
                d.initial_angular_velocity,
            )?,
            velocity_std: nonneg("velocity_std", self.velocity_std, d.velocity_std)?,
            angular_velocity_std: nonneg("angular_velocity_std", self.angular_velocity_std, d.angular_velocity_std)?,
            linear_accel_std: nonneg("linear_accel_std", self.linear_accel_std, d.linear_accel_std)?,
            angular_accel_std: nonneg("angular_accel_std", self.angular_accel_std, d.angular_accel_std)?,
            pixel_std: pos("pixel_std", self.pixel_std, d.pixel_std)?,
            initial_inverse_depth: nonneg(
                "initial_inverse_depth",
                self.initial_inverse_depth,
                d.initial_inverse_depth,
            )?,
            inverse_depth_std: pos("inverse_depth_std", self.inverse_depth_std, d.inverse_depth_std)?,
            linearity_threshold: nonneg("linearity_threshold", self.linearity_threshold, d.linearity_threshold)?,
            gate_chi2,
            max_missed: self.max_missed.unwrap_or(d.max_missed),
            delete_below_ratio: match self.delete_below_ratio.unwrap_or(d.delete_below_ratio) {
                r if (0.0..=1.0).contains(&r) => r,
                r => {
                    return Err(SpecError::new(k("delete_below_ratio"), format!("must be between 0 and 1, found {r}")));
                }
            },
            delete_after: self.delete_after.unwrap_or(d.delete_after),
            max_features: cap("max_features", self.max_features, d.max_features)?,
            target_measured: cap("target_measured", self.target_measured, d.target_measured)?,
            init_max_displacement: match self.init_max_displacement {
                None => d.init_max_displacement,
                Some(None) => None,
                Some(Some(px)) => Some(positive(&k("init_max_displacement"), px)?),
            },
            update_iterations: match self.update_iterations {
                None => d.update_iterations,
                Some(i) if (1..=50).contains(&i) => i,
                Some(i) => return Err(SpecError::new(k("update_iterations"), format!("must be 1 to 50, found {i}"))),
            },
            ransac: match &self.ransac {
                None | Some(None) => None,
                Some(Some(r)) => {
                    let pixel_std = pos("pixel_std", self.pixel_std, d.pixel_std)?;
                    let probability = r.probability.unwrap_or(0.99);
                    if !(probability > 0.0 && probability < 1.0) {
                        return Err(SpecError::new(
                            k("ransac.probability"),
                            format!("must be between 0 and 1, found {probability}"),
                        ));
                    }
                    Some(RansacConfig {
                        threshold: positive(&k("ransac.threshold"), r.threshold.unwrap_or(pixel_std))?,
                        probability,
                        max_hypotheses: match r.max_hypotheses {
                            Some(0) => return Err(SpecError::new(k("ransac.max_hypotheses"), "must be at least 1")),
                            h => h.unwrap_or(1000),
                        },
                        seed: r.seed.unwrap_or(0),
                    })
                }
            },
        })
    }
}

/// Parses a filter file: the fields of a `"filter"` section, either bare or under `"filter"`.
pub fn parse_filter_spec(text: &str) -> Result<FilterSpec, SpecError> {
    let value: serde_json::Value = parse_json(text)?;
    if value.as_object().is_some_and(|o| o.len() == 1 && o.contains_key("filter")) {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Wrapped {
            filter: FilterSpec,
        }
        Ok(parse_json::<Wrapped>(text)?.filter)
    } else {
        let spec: FilterSpec = parse_json(text)?;
        Ok(spec)
    }
}
