//! The streaming filter: one call per frame, in frame order.
//!
//! Each [`Slam::step`] does, for frame `k` with its observations:
//! 1. prediction over `Δt = (k − k_prev) / fps` (none for the first frame), with the
//!    observability-constrained filter the covariance then carried onto the unobservable
//!    directions at the predicted mean, and of the pixel of every observed feature already in the
//!    state (`predict.rs`);
//! 2. data association: each of those measurements gated on its own innovation (χ², 2 dof), then
//!    one EKF update with all that pass, or 1-point RANSAC's choice among them
//!    (`associate.rs`); the update itself, the normalisation of `q` and the finiteness check
//!    are `apply.rs`'s;
//! 3. map management (`map.rs`): features unmeasured for more than `max_missed` frames are
//!    deleted, and those used in fewer than `delete_below_ratio` of the frames they were predicted
//!    in (after `delete_after` such frames),
//!    inverse-depth features whose linearity index is below the threshold become XYZ, and new
//!    features are initialised from this frame's observations of unknown ids (best spread over the
//!    image first) until `target_measured` are measured, within `max_features`;
//! 4. the report, a [`FrameEstimate`] (`report.rs`).
//!
//! A new feature is first measured in the frame after the one that initialised it.

use super::config::{FilterConfig, Linearization};
use super::frame::MapChanges;
use super::frame::Predictions;
pub use super::frame::{FrameEstimate, MapPoint, MeasurementInfo, MeasurementStatus};
use super::motion::{CameraState, MotionJacobian, V, W};
use super::state::State;
use super::trace::StepTrace;
use super::update::Workspace;
use crate::geometry::Camera;
#[allow(unused_imports)]
use crate::prelude::*;
use crate::tracks::Observation;

/// Why a step failed. After a numerical failure the filter refuses further steps.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SlamError {
    /// The innovation covariance `S` of the update is not positive definite.
    #[error("frame {frame}: the innovation covariance S is not positive definite (the filter diverged)")]
    InnovationNotPositiveDefinite {
        /// The frame.
        frame: u32,
    },
    /// The state or its covariance became NaN or infinite.
    #[error("frame {frame}: the state became non-finite (the filter diverged)")]
    NonFinite {
        /// The frame.
        frame: u32,
    },
    /// A step after a failure.
    #[error("frame {frame}: the filter failed at frame {failed_at} and must be restarted")]
    Failed {
        /// The frame asked for.
        frame: u32,
        /// The frame where it failed.
        failed_at: u32,
    },
    /// Frames must increase.
    #[error("frame {frame} comes after frame {previous}: frames must increase")]
    FrameOutOfOrder {
        /// The frame asked for.
        frame: u32,
        /// The previous frame.
        previous: u32,
    },
    /// An observation of another frame was passed.
    #[error("frame {frame}: an observation of frame {found} was passed with it")]
    WrongFrame {
        /// The frame stepped.
        frame: u32,
        /// The observation's frame.
        found: u32,
    },
    /// Two observations of one feature in one frame.
    #[error("frame {frame}: feature {feature} is observed twice")]
    DuplicateFeature {
        /// The frame.
        frame: u32,
        /// The feature.
        feature: u32,
    },
    /// A pixel that is NaN or infinite.
    #[error("frame {frame}: feature {feature} has a non-finite pixel")]
    NonFiniteObservation {
        /// The frame.
        frame: u32,
        /// The feature.
        feature: u32,
    },
}

/// The EKF monoSLAM filter.
#[derive(Clone, Debug)]
pub struct Slam {
    pub(super) camera: Camera,
    pub(super) config: FilterConfig,
    pub(super) state: State,
    pub(super) workspace: Workspace,
    pub(super) last_frame: Option<u32>,
    failed_at: Option<u32>,
    pub(super) retired: Vec<MapPoint>,
    /// The observations of the last frame stepped, by feature id (for `init_max_displacement`).
    pub(super) previous: alloc::collections::BTreeMap<u32, (f64, f64)>,
    /// The batches of features initialised with one shared depth, whose spreads follow it.
    pub(super) shared_batches: Vec<super::map::SharedBatch>,
    /// The stages of the step under way, during [`Slam::step_traced`] only.
    pub(super) trace: Option<Box<StepTrace>>,
}

impl Slam {
    /// A filter at the initial state of `config`: `r, q` known exactly (they define the world
    /// frame), `v, ω` with standard deviations `velocity_std`, `angular_velocity_std`.
    pub fn new(camera: Camera, config: FilterConfig) -> Self {
        let c = CameraState {
            position: config.initial_position,
            rotation: config.initial_rotation,
            velocity: config.initial_velocity,
            angular_velocity: config.initial_angular_velocity,
        };
        let mut p = MotionJacobian::zeros();
        for i in 0..3 {
            p[(V + i, V + i)] = config.velocity_std.powi(2);
            p[(W + i, W + i)] = config.angular_velocity_std.powi(2);
        }
        let mut state = State::new(&c, &p);
        match config.linearization {
            Linearization::ObservabilityConstrained => state.track_unobservable_directions(),
            Linearization::FirstEstimates => state.use_first_estimates(),
            Linearization::Standard => {}
        }
        Slam {
            camera,
            config,
            state,
            workspace: Workspace::default(),
            last_frame: None,
            failed_at: None,
            shared_batches: Vec::new(),
            retired: Vec::new(),
            previous: alloc::collections::BTreeMap::new(),
            trace: None,
        }
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The parameters.
    pub fn config(&self) -> &FilterConfig {
        &self.config
    }

    /// The state (mean, covariance, features).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The last frame stepped.
    pub fn last_frame(&self) -> Option<u32> {
        self.last_frame
    }

    /// The current map: every feature in the state, in XYZ.
    pub fn map(&self) -> Vec<MapPoint> {
        (0..self.state.features().len()).map(|i| self.map_point(i)).collect()
    }

    /// Features deleted from the state so far, at their last estimate.
    pub fn retired(&self) -> &[MapPoint] {
        &self.retired
    }

    /// Processes one frame. `observations` are those of `frame` (any order); frames must
    /// increase, but may skip (the prediction then spans the gap).
    pub fn step(&mut self, frame: u32, observations: &[Observation]) -> Result<FrameEstimate, SlamError> {
        if let Some(failed_at) = self.failed_at {
            return Err(SlamError::Failed { frame, failed_at });
        }
        self.check_input(frame, observations)?;
        let result = self.step_inner(frame, observations);
        if result.is_err() {
            self.failed_at = Some(frame);
        }
        result
    }

    /// [`Slam::step`], recording its stages ([`StepTrace`]): the same estimate, bit for bit, and
    /// the camera and the map after each stage with what it decided (see [`super::trace`]).
    pub fn step_traced(
        &mut self,
        frame: u32,
        observations: &[Observation],
    ) -> Result<(FrameEstimate, StepTrace), SlamError> {
        self.trace = Some(Box::new(StepTrace { frame, stages: Vec::new(), pending_map: Default::default() }));
        let result = self.step(frame, observations);
        let trace = self.trace.take().map(|t| *t).expect("the trace was set");
        result.map(|estimate| (estimate, trace))
    }

    fn check_input(&self, frame: u32, observations: &[Observation]) -> Result<(), SlamError> {
        if let Some(previous) = self.last_frame
            && frame <= previous
        {
            return Err(SlamError::FrameOutOfOrder { frame, previous });
        }
        let mut ids: Vec<u32> = Vec::with_capacity(observations.len());
        for o in observations {
            if o.frame != frame {
                return Err(SlamError::WrongFrame { frame, found: o.frame });
            }
            if !(o.u.is_finite() && o.v.is_finite()) {
                return Err(SlamError::NonFiniteObservation { frame, feature: o.feature });
            }
            ids.push(o.feature);
        }
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(SlamError::DuplicateFeature { frame, feature: w[0] });
        }
        Ok(())
    }

    /// The step on valid input, stage by stage.
    fn step_inner(&mut self, frame: u32, observations: &[Observation]) -> Result<FrameEstimate, SlamError> {
        let first_frame = self.last_frame.is_none();
        let before = self.tracing().then(|| (self.camera_snapshot(), self.last_frame));
        // 1. Prediction: the camera, then every observed feature of the state.
        self.predict_camera(frame);
        let Predictions { mut infos, candidates, candidate_info, new_ids } = self.predict_observations(observations);

        // 2. Data association and update: the χ² gate, then all that pass or RANSAC's choice.
        let ((gated, blocks), recoveries) = self.gate_with_recovery(frame, &candidates, &candidate_info, &mut infos)?;
        if let Some((before, last)) = before {
            self.trace_gate(frame, before, last, recoveries, &infos);
        }
        let (accepted, nis) =
            self.select_and_update(frame, &candidates, &candidate_info, (&gated, &blocks), &mut infos)?;
        self.count_measurements(frame, &candidates, &accepted);
        let reprojection_rms = self.reprojection_rms(&accepted);

        // 3. Map management: delete, convert, initialise.
        let (deleted, converted) = self.delete_and_convert(frame);
        let new_ids = self.initialisable(observations, new_ids, first_frame);
        let initialised = self.initialise_features(frame, observations, &new_ids, &accepted, &mut infos);
        self.remember_observations(observations);
        self.trace_map(&infos);

        // 4. The report.
        let changes = MapChanges { initialised, converted, deleted, recoveries };
        Ok(self.estimate(frame, infos, &accepted, nis, reprojection_rms, changes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ekf::measurement;
    use crate::ekf::motion::CAMERA_DIM;
    use crate::ekf::observability::unobservable_directions;
    use crate::geometry::{Pose, Quat};
    use nalgebra::{DMatrix, Matrix2, Vector3};

    /// Exact pixels of 40 points 2–6 m ahead of a camera moving sideways at 0.6 m/s and turning
    /// slowly, at 30 fps.
    fn observations(camera: &Camera, frame: u32) -> Vec<Observation> {
        let t = f64::from(frame) / 30.0;
        let pose = Pose {
            position: Vector3::new(0.6 * t, 0.05 * t, 0.0),
            world_from_camera: Quat::from_rotation_vector(&Vector3::new(0.0, 0.2 * t, 0.05 * t)),
        };
        (0..40u32)
            .filter_map(|i| {
                let a = f64::from(i);
                let p =
                    Vector3::new((a * 0.37).sin() * 1.5, (a * 0.71).cos() * 1.0, 2.0 + (a * 0.53).sin().abs() * 4.0);
                let px = camera.project_world(&pose, &p).ok()?;
                Some(Observation { frame, feature: i, u: px.x, v: px.y })
            })
            .collect()
    }

    #[test]
    fn the_gate_sees_the_covariance_on_the_directions_at_the_predicted_mean() {
        // Observability-constrained: each update moves the mean but not the carried directions.
        // After the next prediction the covariance must already be on the directions at the
        // predicted mean, and the gate's Sᵢ = Hᵢ P Hᵢᵀ + σ² I of that covariance, for which the
        // unobservable directions give no pixel variance.
        let camera = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
        let config =
            FilterConfig { fps: 30.0, linearization: Linearization::ObservabilityConstrained, ..Default::default() };
        let mut slam = Slam::new(camera, config.clone());
        for k in 0..20 {
            slam.step(k, &observations(&camera, k)).unwrap();
        }
        let mut predicted = slam.clone();
        predicted.predict_camera(20);
        let origin = config.initial_position;
        let at_mean = unobservable_directions(&predicted.state, &origin);
        let carried = predicted.state.unobservable_basis().unwrap();
        assert!((carried - &at_mean).amax() < 1e-12, "carried directions off by {}", (carried - &at_mean).amax());

        let step = slam.step(20, &observations(&camera, 20)).unwrap();
        let (state, c) = (&predicted.state, predicted.state.camera());
        let mut checked = 0;
        for info in step.measurements.iter().filter(|m| m.innovation_covariance.is_some()) {
            let i = state.index_of(info.feature).unwrap();
            let f = state.features()[i];
            let pred = measurement::predict(&camera, f.kind, state.feature_mean(i), &c.position, c.rotation).unwrap();
            let mut h = DMatrix::zeros(2, state.dim());
            h.view_mut((0, 0), (2, 7)).copy_from(&pred.d_camera);
            h.view_mut((0, f.offset), (2, f.kind.dim())).copy_from(&pred.d_feature.columns(0, f.kind.dim()));
            assert!(h.columns(7, CAMERA_DIM - 7).amax() == 0.0);
            let s = &h * &state.p * h.transpose() + DMatrix::identity(2, 2) * config.pixel_std.powi(2);
            let reported = Matrix2::from(info.innovation_covariance.unwrap()).transpose();
            let off = (Matrix2::from_fn(|a, b| s[(a, b)]) - reported).amax();
            assert!(off < 1e-9 * s.amax(), "feature {}: S off by {off} of {}", info.feature, s.amax());
            // No pixel variance along the unobservable directions: H N* = 0.
            assert!((&h * &at_mean).amax() < 1e-6 * h.amax(), "feature {}", info.feature);
            checked += 1;
        }
        assert!(checked > 10, "{checked} measurements checked");
    }

    #[test]
    fn the_first_frames_spreads_follow_the_scenes_estimated_depth_and_only_widen() {
        let camera = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
        let config = FilterConfig { fps: 30.0, shared_spread_follows_depth: true, ..Default::default() };
        let (ratio, rho0) = (config.relative_inverse_depth.unwrap(), config.initial_inverse_depth);
        let mut slam = Slam::new(camera, config);
        slam.step(0, &observations(&camera, 0)).unwrap();
        assert_eq!(slam.shared_batches.len(), 1, "the first frame's features are one shared-depth batch");
        assert!((slam.shared_batches[0].spread_variance - (ratio * rho0).powi(2)).abs() < 1e-15);
        let rho: Vec<usize> = slam.state.features().iter().map(|f| f.offset + 5).collect();
        assert!(rho.len() > 10);
        // The scene turns out nearer: the batch's mean ρ̂ is 0.5 m⁻¹.
        for &i in &rho {
            slam.state.x[i] = 0.5;
        }
        let before = slam.state.p.clone();
        slam.widen_shared_spreads();
        let added = (ratio * 0.5).powi(2) - (ratio * rho0).powi(2);
        let mut expected = before.clone();
        for &i in &rho {
            expected[(i, i)] += added;
        }
        assert!((&slam.state.p - &expected).amax() < 1e-15, "only each ρ's own variance grows, by ratio²(ρ̂² − ρ₀²)");
        // Nearer still widens by the difference; farther again narrows nothing.
        for &i in &rho {
            slam.state.x[i] = 0.2;
        }
        let wide = slam.state.p.clone();
        slam.widen_shared_spreads();
        assert_eq!(slam.state.p, wide, "a spread is never narrowed");
        // Off, nothing widens.
        let mut off = slam.clone();
        off.config.shared_spread_follows_depth = false;
        for &i in &rho {
            off.state.x[i] = 0.9;
        }
        let kept = off.state.p.clone();
        off.widen_shared_spreads();
        assert_eq!(off.state.p, kept, "off: the spreads stay ratio · ρ₀");
        // A batch with no inverse-depth feature left (here all converted to XYZ) is done with.
        slam.state.restructure(&vec![crate::ekf::state::Fate::Convert; rho.len()]);
        slam.widen_shared_spreads();
        assert!(slam.shared_batches.is_empty());
        // Later batches come only from frames with nothing measured: the next frame has none.
        slam.step(1, &observations(&camera, 1)).unwrap();
        assert!(slam.shared_batches.len() <= 1);
    }
}
