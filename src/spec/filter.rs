//! The `"filter"` section: the filter's parameters, each declared once below (type, default,
//! range, label, unit, hint). From that one list come [`FilterConfig`] (validated, with its
//! `Default`), [`FilterSpec`] (as written: every field optional, unknown keys refused), the
//! override of one by another, the validation and [`FilterSpec::schema`], from which the page
//! builds its parameter panel. SI units, per second (Δt = 1 / fps).

use super::param::Range;
use crate::geometry::Quat;
use crate::json::{SpecError, parse_json};
use crate::metrics::chi2::CHI2_95_2DOF;
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::Vector3;
use serde::Deserialize;

crate::params! {
    /// The filter's parameters, validated. Each default is given with its field.
    config FilterConfig;
    /// The `"filter"` section as written; `null` turns off the optional limits.
    spec FilterSpec;
    fields {
        /// Frames per second; Δt between consecutive frames is `1 / fps` seconds. Default 30 (or
        /// the scene's `trajectory.fps`).
        fps: f64 = super::DEFAULT_FPS;
            range Range::POSITIVE, label "frame rate", unit "frames/s", basic false,
            hint "Δt = 1/fps between frames";
        /// Initial camera position r⁰ (world, metres). Default the origin.
        initial_position: Vector3<f64> = Vector3::zeros();
            range Range::ANY, label "initial position r⁰", unit "m", basic false,
            hint "world, known exactly (defines the world frame); taken from the truth when starting from the truth";
        /// Initial orientation q⁰, world_from_camera, unit `[w, x, y, z]`. Default identity.
        initial_rotation: Quat = Quat::IDENTITY;
            range Range::ANY, label "initial rotation q⁰", unit "[w, x, y, z]", basic false,
            hint "world_from_camera, known exactly; taken from the truth when starting from the truth";
        /// Initial linear velocity v⁰ (world, m/s). Default zero.
        initial_velocity: Vector3<f64> = Vector3::zeros();
            range Range::ANY, label "initial velocity v⁰", unit "m/s", basic false,
            hint "world frame; from the first two truth poses when starting from the truth";
        /// Initial angular velocity ω⁰ (camera frame, rad/s). Default zero.
        initial_angular_velocity: Vector3<f64> = Vector3::zeros();
            range Range::ANY, label "initial angular velocity ω⁰", unit "rad/s", basic false,
            hint "camera frame; from the first two truth poses when starting from the truth";
        /// Standard deviation of each component of v⁰, m/s. Default 0.25: starting from rest
        /// with a looser prior let the scale run away on scenes whose camera was already moving
        /// (the robustness study of docs/robustness.md: 0.1–0.3 hold everywhere, 0.4 and more do not).
        velocity_std: f64 = 0.25;
            range Range::NON_NEGATIVE, label "σ of v⁰", unit "m/s", basic false,
            hint "initial uncertainty of each component of v⁰";
        /// Standard deviation of each component of ω⁰, rad/s. Default 0.75 (0.025 rad/frame).
        angular_velocity_std: f64 = 0.75;
            range Range::NON_NEGATIVE, label "σ of ω⁰", unit "rad/s", basic false,
            hint "initial uncertainty of each component of ω⁰";
        /// Process noise: standard deviation σ_a of the linear acceleration, m/s². Default 8,
        /// sized for real hand-held and flying cameras (2 gated out every measurement at their
        /// jerks; 6 to 12 hold on the recorded motions of the robustness study of docs/robustness.md).
        linear_accel_std: f64 = 8.0;
            range Range::NON_NEGATIVE, label "σ_a (process noise)", unit "m/s²", basic true,
            hint "linear acceleration impulses of the constant-velocity model";
        /// Process noise: standard deviation σ_α of the angular acceleration, rad/s². Default 8
        /// (as σ_a).
        angular_accel_std: f64 = 8.0;
            range Range::NON_NEGATIVE, label "σ_α (process noise)", unit "rad/s²", basic true,
            hint "angular acceleration impulses of the constant-velocity model";
        /// Measurement noise: standard deviation of u and of v, pixels. Default 1.
        pixel_std: f64 = 1.0;
            range Range::POSITIVE, label "measurement σ", unit "px", basic true,
            hint "R: the filter's σ of u and of v";
        /// Inverse depth ρ₀ given to a new feature, 1/m. Default 0.1 (Civera et al. 2008).
        initial_inverse_depth: f64 = 0.1;
            range Range::NON_NEGATIVE, label "initial inverse depth ρ₀", unit "1/m", basic true,
            hint "given to every new feature";
        /// Standard deviation σ_ρ of ρ₀, 1/m. Default 0.5 (Civera et al. 2008).
        inverse_depth_std: f64 = 0.5;
            range Range::POSITIVE, label "σ_ρ", unit "1/m", basic true,
            hint "uncertainty of ρ₀";
        /// A new feature's inverse depth relative to the map's: its `ρ₀` is the mean inverse
        /// distance `ι̅` of the features measured in the frame (from the camera), with σ this
        /// fraction of it, and as a function of their estimates, so correlated with them (see
        /// `crate::ekf::state::DepthPrior`). When nothing is measured (the first frame, or every
        /// track lost) the features share one unknown depth `ρ₀ ± σ_ρ` of the scene, each with
        /// this spread about it. Default 0.5. `None`: each feature's own `ρ₀ ± σ_ρ` (Civera et
        /// al. 2008) — a statement about metric depth that, repeated for every new feature,
        /// pulls the map's scale to where those priors agree: where features come and go fast
        /// (a turning camera) the scale then runs from where it started to there within seconds
        /// (docs/consistency.md).
        relative_inverse_depth: Option<f64> = Some(0.5);
            range Range::POSITIVE, label "relative ρ₀", unit "of ι̅", basic false, null "fixed ρ₀", suggest 0.5,
            hint "a new feature's ρ₀ is the mean inverse distance of the measured features, with σ this fraction of it (the map's scale, not a fixed depth); null: ρ₀ and σ_ρ";
        /// With `relative_inverse_depth`: the features that share one depth (the first frame's)
        /// were each given the spread `ratio · ρ₀` about it, the EKF linearising `ρᵢ = λ (1 +
        /// εᵢ)` at the prior `ρ₀`; with this on, once their mean `ρ̂` is larger (the scene nearer
        /// than `ρ₀`) each one's variance gains `ratio² (ρ̂² − given)`, so the spread follows the
        /// estimated depth (widened only: variance added, no information). Default off: on the
        /// held-out runs it prevents scale collapses (more runs under 1 %, every failure flagged),
        /// but it leaves the built-in room under-confident (its 20-seed NEES 2.19 with 69 % of
        /// frames in the band, against 2.85 and 99 %) and the inverse depth of points at infinity
        /// seen beside near ones less pinned (docs/consistency.md).
        shared_spread_follows_depth: bool = false;
            range Range::ANY, label "shared spread follows depth", unit "", basic false,
            hint "the first frame's features' own spread about their shared depth grows with its estimate (ratio × ρ̂ instead of ratio × ρ₀); widened only";
        /// A feature is converted to XYZ when its linearity index falls below this. Default 0.1.
        linearity_threshold: f64 = 0.1;
            range Range::NON_NEGATIVE, label "linearity threshold", unit "", basic false,
            hint "convert to XYZ when the linearity index 4σ_d|cos α|/d falls below this";
        /// Mahalanobis gate: an observation with `νᵀ S⁻¹ ν` above this χ² value (2 dof) is
        /// rejected. `None` disables the gate. Default 5.9915 (95 %, as Civera's code). Real
        /// trackers make mismatches that a looser gate lets through (on the s3 tracks, 13.8 let the
        /// scale collapse); for purely Gaussian synthetic noise 13.8155 (99.9 %) loses fewer good
        /// observations.
        gate_chi2: Option<f64> = Some(CHI2_95_2DOF);
            range Range::POSITIVE, label "χ² gate", unit "χ², 2 dof", basic true, null "no gate", suggest CHI2_95_2DOF,
            hint "reject an observation whose νᵀS⁻¹ν exceeds this (5.9915 = 95 %, 13.8155 = 99.9 %)";
        /// Recovery when most predictions miss: when fewer than half of at least
        /// `RECOVERY_MIN_CANDIDATES` predicted observations pass the gate, the step's process
        /// noise is inflated (σ × `RECOVERY_SIGMA_FACTOR`, at most `RECOVERY_ROUNDS` times) and
        /// the observations gated again, instead of running blind on the motion model. Default on;
        /// `false` gives the filter without it.
        recovery: bool = true;
            range Range::ANY, label "recovery", unit "", basic false,
            hint "when most predicted observations fall outside the gate (a jerk the process noise did not allow), inflate this step's process noise and gate again instead of going blind";
        /// A feature not measured for more than this many frames is deleted. Default 20.
        max_missed: u32 = 20;
            range Range::ANY, label "max missed", unit "frames", basic false,
            hint "delete a feature not measured for more than this many frames";
        /// A feature predicted in more than `delete_after` frames but used in fewer than this
        /// fraction of them is deleted (Civera's map management: a feature born from a mismatch,
        /// or on an edge the tracker slides along). Default 0.5; 0 turns the rule off.
        delete_below_ratio: f64 = 0.5;
            range Range::UNIT, label "delete below ratio", unit "of predicted", basic false,
            hint "delete a feature used in fewer than this fraction of the frames it was predicted in (Civera's map management: born from a mismatch, or sliding along an edge); 0: off";
        /// See `delete_below_ratio`. Default 5 frames.
        delete_after: u32 = 5;
            range Range::ANY, label "delete after", unit "frames", basic false,
            hint "the ratio rule applies once a feature has been predicted in more than this many frames";
        /// At most this many features in the state (`None`: no cap but the limit,
        /// [`MAX_STATE_FEATURES`]). Default 100. A step costs about `n² · 2m` operations (state
        /// size `n = 13 + 6 · features`, `m` measured): 100 features with 50 measured about 1 ms
        /// natively, but with `None` and hundreds of features in view seconds (docs/benchmarks.md);
        /// the run's health says so ([`crate::run::WarningKind::SlowSteps`]).
        max_features: Option<usize> = Some(100);
            range Range::between(1.0, MAX_STATE_FEATURES as f64), label "max features", unit "features", basic true, null "no cap (up to 1000)", suggest 100,
            hint "at most this many features in the state; the covariance grows as its square and a step as its square times the number measured (100: about 1 ms natively; 600 in view: seconds per frame)";
        /// New features are initialised, best spread over the image first, until this many are
        /// measured in the frame (`None`: initialise every new feature). Default 50 (30 let the
        /// scale drift on the recorded motions).
        target_measured: Option<usize> = Some(50);
            range Range::at_least(1.0), label "target measured", unit "per frame", basic false, null "every new one", suggest 50,
            hint "initialise new features (spread over the image) until this many are measured";
        /// A new feature is initialised only from a track that was also observed in the previous
        /// frame, less than this many pixels away (`None`: no such check). A mismatched pixel
        /// rarely lands next to the track's previous one, so features are not born from
        /// mismatches — which the spread over the image would otherwise favour, since mismatches
        /// fall where no features are. The first frame has no previous one. Default 30.
        init_max_displacement: Option<f64> = Some(30.0);
            range Range::POSITIVE, label "init max displacement", unit "px", basic false, null "no check", suggest 30,
            hint "initialise a new feature only from a track also seen in the previous frame less than this far away: a mismatch rarely lands next to the track's last pixel";
        /// Iterations of the measurement update: 1 is the EKF, more is the iterated EKF, which
        /// re-linearises at each new estimate (see `crate::ekf::update::iterated_update`).
        /// Default 1.
        update_iterations: usize = 1;
            range Range::between(1.0, 50.0), label "update iterations", unit "", basic false,
            hint "1: EKF; more: iterated EKF";
        /// Add to each inverse-depth measurement's noise the covariance of its second-order term
        /// (see `crate::ekf::measurement::second_order_noise`): `h^C` is bilinear in `ρ` and the
        /// anchor's offset from the camera, and while the depth is unknown that term is pixels,
        /// not the linearisation's nothing. Default off (docs/consistency.md: it brings
        /// the study's position NEES to its band and costs the verdict its power).
        second_order_noise: bool = false;
            range Range::ANY, label "second-order noise", unit "", basic false,
            hint "add to each inverse-depth measurement's noise the covariance of its bilinear ρ·(anchor − camera) term, less its part along the unobservable scale";
        /// After each update, set every negative inverse depth `ρ` to 0 (see
        /// `crate::ekf::state::State::project_inverse_depths`): no point lies beyond infinity.
        /// The mean is projected onto `ρ ≥ 0` one coordinate at a time, the covariance unchanged
        /// (estimate projection with the identity weight; Simon, "Kalman filtering with state
        /// constraints", IET CTA 2010). One frame's parallax under pixel noise scatters young
        /// features' `ρ̂` past zero, and the next updates' Jacobians, taken there, credit the
        /// camera's translation with information it does not have. Default on
        /// (docs/consistency.md).
        nonnegative_inverse_depth: bool = true;
            range Range::ANY, label "non-negative inverse depth", unit "", basic false,
            hint "after each update, set every negative inverse depth ρ to 0 (no point lies beyond infinity): the Jacobians are then not taken at impossible depths";
        /// 1-point RANSAC (Civera, Grasa, Davison & Montiel, JFR 2010) after the gate; on by
        /// default (with the larger process noise the gate is a search region, and RANSAC keeps
        /// a real tracker's mismatches out). `null` turns it off; an object sets its fields.
        ransac: Option<RansacConfig> = Some(RansacConfig::default());
            range Range::ANY, label "1-point RANSAC", unit "", basic true, null "off",
            hint "after the gate, keep the largest set of measurements that agree with the update from a single one (Civera, Grasa, Davison & Montiel, JFR 2010); off: the gate alone";
        /// Where the update's Jacobians are taken, and what the covariance may learn: see
        /// [`Linearization`]. Default `observability_constrained`, the consistency study's winner
        /// (docs/consistency.md).
        linearization: Linearization = Linearization::ObservabilityConstrained;
            range Range::ANY, label "linearization", unit "", basic false,
            hint "standard: the EKF, whose covariance gains false information on the scale and heading at every update; observability_constrained: the covariance is carried onto the unobservable directions at each new estimate, so no update claims to see them; first_estimates: the Jacobians at each feature's first estimate (FEJ)";
        /// How a new feature enters the state: see [`Initialization`]. Default `inverse_depth`
        /// (Civera, Davison & Montiel 2008); `xyz` is there to show why.
        initialization: Initialization = Initialization::InverseDepth;
            range Range::ANY, label "initialization", unit "", basic false,
            hint "inverse_depth: a new feature is its ray and ρ ± σ_ρ, whose depth interval may reach infinity (Civera et al. 2008); xyz: the same prior taken straight into a Gaussian in XYZ, which cannot hold a depth that may be infinite — the paper's point";
    }
}

/// A parameter that is one of a few names (a unit enum, snake_case in JSON): its `NAMES` and
/// its `Param` impl.
macro_rules! choice_param {
    ($name:ident, $names:expr) => {
        impl $name {
            /// Every value, as written.
            pub const NAMES: &'static [&'static str] = $names;
        }

        impl super::param::Param for $name {
            type Raw = $name;
            const KIND: &'static str = "choice";
            fn build(_: &str, raw: $name, _: &Range) -> Result<Self, SpecError> {
                Ok(raw)
            }
            fn to_json(&self) -> serde_json::Value {
                serde_json::to_value(self).expect("a unit variant serialises")
            }
            fn choices() -> Option<&'static [&'static str]> {
                Some($name::NAMES)
            }
        }
    };
}

/// How a new feature enters the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Initialization {
    /// As `(x, y, z, θ, φ, ρ)`: its anchor, its ray and the prior `ρ₀ ± σ_ρ`, converted to XYZ
    /// once its linearity index says the depth is known well enough.
    InverseDepth,
    /// As `(X, Y, Z)` at once: the inverse-depth prior converted to XYZ through the conversion's
    /// Jacobian in the frame it is made. A depth of `1/ρ₀` with σ `σ_ρ/ρ₀²` along the ray is a
    /// Gaussian the projection is far from linear over, so far points' depths are wrong and
    /// overconfident (the undelayed XYZ initialisation the inverse-depth paper replaced).
    Xyz,
}

choice_param!(Initialization, &["inverse_depth", "xyz"]);

/// How the filter linearises, and so what its covariance claims to know.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Linearization {
    /// The EKF: each update's Jacobians at the current estimate. Monocular measurements cannot
    /// see the scale or the heading, but the estimate moves between updates, and so does the
    /// direction each update is blind to: the covariance gains information that no measurement
    /// gave (the EKF's known overconfidence in monocular SLAM).
    Standard,
    /// The observability-constrained EKF ([`crate::ekf::observability`]): before each update
    /// the covariance is transported from the unobservable directions it carries onto those at
    /// the current estimate, so that no update adds information along scale or rotation.
    ObservabilityConstrained,
    /// First-estimates Jacobians (FEJ; Huang, Mourikis & Roumeliotis, IJRR 2010): the motion
    /// model's Jacobian at the previous prediction, and each XYZ feature's measurement Jacobian
    /// at its first estimate (its mean when converted) and the camera's prediction for the frame;
    /// the predicted pixels at the current estimate. An inverse-depth feature's Jacobians stay
    /// at its current estimate: its first `ρ` is only the prior `ρ₀`, and Jacobians frozen there
    /// are so wrong that the NEES rises twelvefold (docs/consistency.md).
    FirstEstimates,
}

choice_param!(Linearization, &["standard", "observability_constrained", "first_estimates"]);

crate::params! {
    /// Parameters of 1-point RANSAC.
    #[derive(Copy)]
    config RansacConfig;
    /// The `"ransac"` object as written; every field optional.
    spec RansacSpec;
    fields {
        /// A measurement supports a hypothesis when its residual is below this, pixels (`None`,
        /// the default: [`RANSAC_THRESHOLD_SIGMAS`] × `pixel_std`).
        threshold: Option<f64> = None;
            range Range::POSITIVE, label "inlier threshold", unit "px", basic false, null "= 2 × measurement σ", suggest 2.0,
            hint "a measurement supports a hypothesis when its residual after that hypothesis's update is below this";
        /// Probability of drawing at least one outlier-free hypothesis (default 0.99).
        probability: f64 = 0.99;
            range Range::OPEN_UNIT, label "success probability", unit "", basic false,
            hint "of drawing at least one outlier-free hypothesis; sets how many are drawn (0 < p < 1)";
        /// At most this many hypotheses per frame (default 1000, Civera's starting count).
        max_hypotheses: usize = 1000;
            range Range::between(1.0, MAX_HYPOTHESES as f64), label "max hypotheses", unit "per frame", basic false,
            hint "at most this many hypotheses per frame";
        /// Seed of the hypothesis draws (mixed with the frame number; default 0).
        seed: u64 = 0;
            range Range::ANY, label "RANSAC seed", unit "", basic false,
            hint "of the hypothesis draws, mixed with the frame number";
        /// Before the hypotheses, test the gated measurements jointly at this probability `p`
        /// (default 0.99; `None`: RANSAC in every frame): when their joint NIS `νᵀ S⁻¹ ν` (2m dof,
        /// `S` their joint innovation covariance) is below its χ² quantile at `p` and each one's
        /// leave-one-out NIS (against the prediction updated with all the others) below the 2-dof
        /// quantile at `1 − (1 − p)/m`, they agree with the prediction and update at once,
        /// without RANSAC (see `crate::ekf::update::JointTest`). RANSAC's second update takes
        /// only the high-innovation measurements that agree with the state after the first, so
        /// it drops exactly those that say the prediction was wrong: on tracks without
        /// mismatches that made the filter overconfident (docs/consistency.md). The test
        /// is as good as `pixel_std`: set generously to cover a tracker's slow drift (1.5 px for
        /// s3's 0.5 px of jitter), it lets the drift in.
        joint_test: Option<f64> = Some(0.99);
            range Range::OPEN_UNIT, label "joint test", unit "", basic false, null "RANSAC in every frame", suggest 0.99,
            hint "skip RANSAC in a frame whose gated measurements pass a joint χ² test and a leave-one-out test at this probability (0 < p < 1), and update with them all";
    }
}

impl RansacConfig {
    /// The inlier threshold in pixels: [`RansacConfig::threshold`], or
    /// [`RANSAC_THRESHOLD_SIGMAS`] times the filter's `pixel_std`.
    pub fn threshold_px(&self, pixel_std: f64) -> f64 {
        self.threshold.unwrap_or(RANSAC_THRESHOLD_SIGMAS * pixel_std)
    }
}

/// At most this many RANSAC hypotheses per frame may be asked for (each is an EKF mean update:
/// 10⁵ of them take seconds per frame; Civera's count is 1000).
pub const MAX_HYPOTHESES: usize = 100_000;
/// At most this many features in the state, whatever `max_features` says: the covariance of
/// 1000 inverse-depth features is 6013² doubles (290 MB) and a step costs seconds; beyond, a
/// frame of new features would ask for more memory than a machine (or a browser tab) has.
pub const MAX_STATE_FEATURES: usize = 1000;

/// The default inlier threshold of 1-point RANSAC in units of the measurement σ. A good
/// measurement's residual after a correct hypothesis is about `N(0, σ² I₂)`, so `|r| < 2σ` keeps
/// `1 − e⁻² = 86 %` of the good ones as low-innovation inliers (the χ² rescue takes the rest);
/// Civera's code uses 1σ (39 %), which rejected most good measurements of real motion, and 2.45σ
/// (the gate's 95 %) let the real s3 tracks' mismatches bend the path (docs/robustness.md).
pub const RANSAC_THRESHOLD_SIGMAS: f64 = 2.0;

/// The `"ransac"` object is a section of the filter's schema.
impl super::param::Param for RansacConfig {
    type Raw = RansacSpec;
    const KIND: &'static str = "section";
    fn build(key: &str, raw: RansacSpec, _: &Range) -> Result<Self, SpecError> {
        raw.build_over(&RansacConfig::default(), &format!("{key}."))
    }
    fn to_json(&self) -> serde_json::Value {
        self.to_section()
    }
    fn fields() -> Option<Vec<super::param::FieldSchema>> {
        Some(RansacSpec::schema())
    }
}

impl FilterConfig {
    /// Δt between consecutive frames, seconds.
    pub fn frame_interval(&self) -> f64 {
        1.0 / self.fps
    }
}

impl FilterSpec {
    /// The validated parameters; `default_fps` applies when the spec gives none. Errors name
    /// `filter.{field}`.
    pub fn build(&self, default_fps: f64) -> Result<FilterConfig, SpecError> {
        let defaults = FilterConfig { fps: default_fps, ..FilterConfig::default() };
        if self.fps.is_none() {
            Range::POSITIVE.check("filter.fps", default_fps)?;
        }
        self.build_over(&defaults, "filter.")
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::param::FieldSchema;

    /// The spec that sets every field to the schema's default.
    fn spec_of_defaults(schema: &[FieldSchema]) -> serde_json::Value {
        schema.iter().map(|f| (f.key.to_string(), f.default.clone())).collect()
    }

    #[test]
    fn the_schema_defaults_are_the_config_defaults() {
        let schema = FilterSpec::schema();
        let spec: FilterSpec = serde_json::from_value(spec_of_defaults(&schema)).unwrap();
        assert_eq!(spec.build(30.0).unwrap(), FilterConfig::default());
        let keys: Vec<&str> = schema.iter().map(|f| f.key).collect();
        assert_eq!(keys.len(), 29);
        assert!(keys.contains(&"gate_chi2") && keys.contains(&"ransac"));
        let basic = schema.iter().filter(|f| f.basic).count();
        assert!((8..=12).contains(&basic), "{basic} basic fields");
        let ransac = schema.iter().find(|f| f.key == "ransac").unwrap();
        assert_eq!((ransac.kind, ransac.default.is_object()), ("section", true), "on by default");
        let fields = ransac.fields.as_ref().unwrap();
        let r: RansacSpec = serde_json::from_value(spec_of_defaults(fields)).unwrap();
        assert_eq!(r.build_over(&RansacConfig::default(), "").unwrap(), RansacConfig::default());
    }

    #[test]
    fn every_range_admits_its_default_and_nullable_fields_say_what_null_means() {
        for f in FilterSpec::schema().iter().chain(RansacSpec::schema().iter()) {
            if let Some(v) = f.default.as_f64() {
                assert!(f.range.contains(v), "{}: default {v} outside its range", f.key);
            }
            assert_eq!(f.nullable.is_some(), f.admits_null, "{}: a field that may be null says what null means", f.key);
            assert!(!f.default.is_null() || f.admits_null, "{}", f.key);
            assert!(!f.label.is_empty() && !f.hint.is_empty(), "{}", f.key);
        }
    }

    #[test]
    fn a_config_written_as_a_section_reads_back_the_same() {
        let spec: FilterSpec = serde_json::from_str(
            r#"{"fps": 20, "gate_chi2": null, "max_features": 40, "initial_velocity": [1, 2, 3],
                "ransac": {"threshold": 1.5, "seed": 7}}"#,
        )
        .unwrap();
        let c = spec.build(30.0).unwrap();
        let back: FilterSpec = serde_json::from_value(c.to_section()).unwrap();
        assert_eq!(back.build(99.0).unwrap(), c);
        let d = FilterConfig::default().to_section();
        assert_eq!((d["ransac"]["threshold"].is_null(), d["gate_chi2"].as_f64()), (true, Some(CHI2_95_2DOF)));
    }

    #[test]
    fn null_turns_off_only_the_nullable_fields() {
        let spec: FilterSpec = serde_json::from_str(r#"{"gate_chi2": null, "max_features": null}"#).unwrap();
        let c = spec.build(30.0).unwrap();
        assert_eq!((c.gate_chi2, c.max_features), (None, None));
        assert!(serde_json::from_str::<FilterSpec>(r#"{"pixel_std": null}"#).is_err());
        let e = parse_filter_spec(r#"{"update_iterations": 60}"#).unwrap().build(30.0).unwrap_err();
        assert_eq!(e.key, "filter.update_iterations");
        let e = parse_filter_spec(r#"{"ransac": {"probability": 1}}"#).unwrap().build(30.0).unwrap_err();
        assert_eq!(e.key, "filter.ransac.probability");
        // Bounded: 10¹² hypotheses would run for hours.
        let e = parse_filter_spec(r#"{"ransac": {"max_hypotheses": 1000000000000}}"#).unwrap().build(30.0).unwrap_err();
        assert_eq!(e.key, "filter.ransac.max_hypotheses", "{e}");
    }
}
