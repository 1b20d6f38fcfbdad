//! The streaming filter: one call per frame, in frame order.
//!
//! Each [`Slam::step`] does, for frame `k` with its observations:
//! 1. prediction over `Δt = (k − k_prev) / fps` (none for the first frame);
//! 2. the measurement of every observed feature already in the state, each gated on its own
//!    innovation (χ², 2 dof), then one EKF update with all that pass; `q` is normalised;
//! 3. map management: features unmeasured for more than `max_missed` frames are deleted, and
//!    those used in fewer than `delete_below_ratio` of the frames they were predicted in (after
//!    `delete_after` such frames),
//!    inverse-depth features whose linearity index is below the threshold become XYZ, and new
//!    features are initialised from this frame's observations of unknown ids (best spread over the
//!    image first) until `target_measured` are measured, within `max_features`.
//!
//! A new feature is first measured in the frame after the one that initialised it.

use super::config::{FilterConfig, RansacConfig};
use super::inverse_depth::{InverseDepth, initialise, linearity_index};
use super::measurement::{self, Parametrization};
use super::motion::{CAMERA_DIM, CameraState, MotionJacobian, R, V, W};
use super::state::{Fate, State};
use super::update::{self, Measurement, UpdateError, Workspace};
use crate::geometry::{Camera, Pose, Quat};
use crate::metrics::chi2::CHI2_95_2DOF;
use crate::rng::Rng;
use crate::tracks::Observation;
use nalgebra::{SMatrix, Vector2, Vector3};
use serde::Serialize;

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

/// What happened to one observation of the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MeasurementStatus {
    /// Used in the update.
    Accepted,
    /// Rejected by the Mahalanobis gate.
    RejectedByGate,
    /// Passed the gate but rejected by 1-point RANSAC (not supported, not rescued).
    RejectedByRansac,
    /// The feature cannot be predicted (behind the camera, beyond the lens model).
    Unpredictable,
    /// Not in the state before this frame: used to initialise a new feature.
    Initialised,
    /// Not in the state and not initialised (the state is full or enough are measured).
    Ignored,
}

/// One observation of the frame with its prediction (before the update).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeasurementInfo {
    /// Track id.
    pub feature: u32,
    /// Observed pixel.
    pub observed: [f64; 2],
    /// Predicted pixel, for features in the state that could be predicted.
    pub predicted: Option<[f64; 2]>,
    /// Innovation covariance `Hᵢ P Hᵢᵀ + R` (pixels²), row-major.
    pub innovation_covariance: Option<[[f64; 2]; 2]>,
    /// `νᵀ S⁻¹ ν`.
    pub chi2: Option<f64>,
    /// What happened to it.
    pub status: MeasurementStatus,
}

/// A feature of the map, in XYZ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MapPoint {
    /// Track id.
    pub id: u32,
    /// Its parametrisation in the state.
    pub kind: Parametrization,
    /// World position, `None` for an inverse-depth feature with ρ ≤ 0 (at or beyond infinity).
    pub position: Option<[f64; 3]>,
    /// 3×3 covariance of the position (row-major), through the conversion Jacobian.
    pub covariance: Option<[[f64; 3]; 3]>,
    /// Inverse depth ρ (1/m) for inverse-depth features.
    pub inverse_depth: Option<f64>,
    /// Frame of its initialisation.
    pub first_frame: u32,
    /// Last frame it was measured in.
    pub last_measured: u32,
}

/// The estimate after one frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameEstimate {
    /// Frame number.
    pub frame: u32,
    /// Camera position r^W.
    pub position: [f64; 3],
    /// Camera orientation q^WC `[w, x, y, z]` (world_from_camera).
    pub rotation: [f64; 4],
    /// Linear velocity v^W (per second).
    pub velocity: [f64; 3],
    /// Angular velocity ω^C (rad/s).
    pub angular_velocity: [f64; 3],
    /// Covariance of `(r, q)` (7×7, row-major).
    pub pose_covariance: [[f64; 7]; 7],
    /// Features in the state after the step.
    pub features_in_state: usize,
    /// Of which still in inverse depth.
    pub inverse_depth_features: usize,
    /// Observations used in the update.
    pub measured: usize,
    /// Observations of features in the state that were not used: the sum of the three below.
    pub rejected: usize,
    /// Rejected by the χ² gate.
    pub rejected_by_gate: usize,
    /// Rejected by 1-point RANSAC.
    pub rejected_by_ransac: usize,
    /// Not predictable (behind the camera, beyond the lens model).
    pub unpredictable: usize,
    /// Features initialised in this frame.
    pub initialised: usize,
    /// Features converted to XYZ in this frame.
    pub converted: usize,
    /// Features deleted in this frame.
    pub deleted: usize,
    /// Normalised innovation squared `νᵀ S⁻¹ ν` of the update (`None` without measurements).
    pub nis: Option<f64>,
    /// Its degrees of freedom, `2 × measured`.
    pub nis_dof: usize,
    /// RMS over the u and v coordinates of the measured features of `z − h(x)` after the
    /// update, pixels (`None` without measurements).
    pub reprojection_rms: Option<f64>,
    /// Every observation of the frame and what became of it.
    pub measurements: Vec<MeasurementInfo>,
    /// The map after the step.
    pub map: Vec<MapPoint>,
}

impl FrameEstimate {
    /// The estimated pose.
    pub fn pose(&self) -> Pose {
        Pose::new(Vector3::from(self.position), Quat::from_array(self.rotation))
    }

    /// The 3×3 covariance of the position.
    pub fn position_covariance(&self) -> SMatrix<f64, 3, 3> {
        SMatrix::<f64, 3, 3>::from_fn(|i, j| self.pose_covariance[i][j])
    }
}

/// The EKF monoSLAM filter.
#[derive(Clone, Debug)]
pub struct Slam {
    camera: Camera,
    config: FilterConfig,
    state: State,
    workspace: Workspace,
    last_frame: Option<u32>,
    failed_at: Option<u32>,
    retired: Vec<MapPoint>,
    /// The observations of the last frame stepped, by feature id (for `init_max_displacement`).
    previous: std::collections::HashMap<u32, (f64, f64)>,
}

/// The image is divided into this many cells per side to spread new features.
const GRID: usize = 4;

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
        Slam {
            camera,
            config,
            state: State::new(&c, &p),
            workspace: Workspace::default(),
            last_frame: None,
            failed_at: None,
            retired: Vec::new(),
            previous: std::collections::HashMap::new(),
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

    fn map_point(&self, i: usize) -> MapPoint {
        let f = self.state.features()[i];
        let rho = (f.kind == Parametrization::InverseDepth).then(|| self.state.feature_mean(i)[5]);
        let finite = rho.is_none_or(|r| r > 0.0);
        let (p, cov) = self.state.feature_xyz(i);
        let finite = finite && p.iter().all(|v| v.is_finite()) && cov.iter().all(|v| v.is_finite());
        MapPoint {
            id: f.id,
            kind: f.kind,
            position: finite.then(|| [p.x, p.y, p.z]),
            covariance: finite.then(|| rows3(&cov)),
            inverse_depth: rho,
            first_frame: f.first_frame,
            last_measured: f.last_measured,
        }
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

    fn step_inner(&mut self, frame: u32, observations: &[Observation]) -> Result<FrameEstimate, SlamError> {
        let cfg = &self.config;
        let first_frame = self.last_frame.is_none();
        if let Some(previous) = self.last_frame {
            let dt = f64::from(frame - previous) / cfg.fps;
            self.state.predict(dt, cfg.linear_accel_std, cfg.angular_accel_std);
        }
        self.last_frame = Some(frame);
        let pixel_var = cfg.pixel_std * cfg.pixel_std;

        // Predict every observed feature of the state.
        let c = self.state.camera();
        let mut infos: Vec<MeasurementInfo> = Vec::with_capacity(observations.len());
        let mut candidates: Vec<Measurement> = Vec::new();
        let mut candidate_info: Vec<usize> = Vec::new();
        let mut new_ids: Vec<usize> = Vec::new();
        for (k, o) in observations.iter().enumerate() {
            let mut info = MeasurementInfo {
                feature: o.feature,
                observed: [o.u, o.v],
                predicted: None,
                innovation_covariance: None,
                chi2: None,
                status: MeasurementStatus::Ignored,
            };
            match self.state.index_of(o.feature) {
                None => new_ids.push(k),
                Some(i) => {
                    let f = self.state.features()[i];
                    match measurement::predict(
                        &self.camera,
                        f.kind,
                        self.state.feature_mean(i),
                        &c.position,
                        c.rotation,
                    ) {
                        Err(_) => info.status = MeasurementStatus::Unpredictable,
                        Ok(pred) => {
                            info.predicted = Some([pred.pixel.x, pred.pixel.y]);
                            candidate_info.push(k);
                            candidates.push(Measurement {
                                feature_id: o.feature,
                                offset: f.offset,
                                kind: f.kind,
                                z: Vector2::new(o.u, o.v),
                                h: pred.pixel,
                                d_camera: pred.d_camera,
                                d_feature: pred.d_feature,
                            });
                        }
                    }
                }
            }
            infos.push(info);
        }

        // Gate each on its own innovation; then either update with all that pass, or let 1-point
        // RANSAC choose among them.
        let blocks = update::innovation_covariances(&self.state, &candidates, pixel_var, &mut self.workspace);
        let mut gated: Vec<usize> = Vec::with_capacity(candidates.len());
        for (i, (m, s)) in candidates.iter().zip(&blocks).enumerate() {
            let chi2 =
                update::mahalanobis(&m.innovation(), s).ok_or(SlamError::InnovationNotPositiveDefinite { frame })?;
            let info = &mut infos[candidate_info[i]];
            info.innovation_covariance = Some([[s[(0, 0)], s[(0, 1)]], [s[(1, 0)], s[(1, 1)]]]);
            info.chi2 = Some(chi2);
            if self.config.gate_chi2.is_some_and(|g| chi2 > g) {
                info.status = MeasurementStatus::RejectedByGate;
            } else {
                info.status = MeasurementStatus::Accepted;
                gated.push(i);
            }
        }
        let (accepted, nis) = match self.config.ransac {
            Some(ransac) if gated.len() >= 2 => {
                let (accepted, nis, rejected) = self.ransac_update(frame, &candidates, &gated, &blocks, &ransac)?;
                for i in rejected {
                    infos[candidate_info[i]].status = MeasurementStatus::RejectedByRansac;
                }
                (accepted, nis)
            }
            _ => {
                let accepted: Vec<Measurement> = gated.iter().map(|&i| candidates[i]).collect();
                let nis = self.apply_update(frame, &accepted, accepted.len() == candidates.len())?;
                (accepted, nis)
            }
        };
        for m in &candidates {
            let i = self.state.index_of(m.feature_id).expect("predicted features are in the state");
            self.state.feature_mut(i).times_predicted += 1;
        }
        for m in &accepted {
            let i = self.state.index_of(m.feature_id).expect("measured features are in the state");
            let f = self.state.feature_mut(i);
            f.last_measured = frame;
            f.times_measured += 1;
        }
        let reprojection_rms = self.reprojection_rms(&accepted);

        // Map management: delete, convert, initialise.
        let (deleted, converted) = self.delete_and_convert(frame);
        let new_ids: Vec<usize> = match self.config.init_max_displacement {
            Some(max) if !first_frame => new_ids
                .into_iter()
                .filter(|&k| {
                    let o = &observations[k];
                    self.previous.get(&o.feature).is_some_and(|&(u, v)| (o.u - u).hypot(o.v - v) < max)
                })
                .collect(),
            _ => new_ids,
        };
        let initialised = self.initialise_features(frame, observations, &new_ids, &accepted, &mut infos);
        self.previous = observations.iter().map(|o| (o.feature, (o.u, o.v))).collect();

        let c = self.state.camera();
        let mut pose_covariance = [[0.0; 7]; 7];
        for (i, row) in pose_covariance.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = self.state.p[(R + i, R + j)];
            }
        }
        let features = self.state.features();
        let count = |status: MeasurementStatus| infos.iter().filter(|i| i.status == status).count();
        let (by_gate, by_ransac, unpredictable) = (
            count(MeasurementStatus::RejectedByGate),
            count(MeasurementStatus::RejectedByRansac),
            count(MeasurementStatus::Unpredictable),
        );
        Ok(FrameEstimate {
            frame,
            position: c.position.into(),
            rotation: c.rotation.to_array(),
            velocity: c.velocity.into(),
            angular_velocity: c.angular_velocity.into(),
            pose_covariance,
            features_in_state: features.len(),
            inverse_depth_features: features.iter().filter(|f| f.kind == Parametrization::InverseDepth).count(),
            measured: accepted.len(),
            rejected: by_gate + by_ransac + unpredictable,
            rejected_by_gate: by_gate,
            rejected_by_ransac: by_ransac,
            unpredictable,
            initialised,
            converted,
            deleted,
            nis: (!accepted.is_empty()).then_some(nis),
            nis_dof: 2 * accepted.len(),
            reprojection_rms,
            measurements: infos,
            map: self.map(),
        })
    }

    /// One EKF (or iterated EKF) update with `ms`, the normalisation of `q`, and the finiteness
    /// check. `reuse`: the workspace holds `P Hᵀ` for exactly these measurements.
    fn apply_update(&mut self, frame: u32, ms: &[Measurement], reuse: bool) -> Result<f64, SlamError> {
        let pixel_var = self.config.pixel_std * self.config.pixel_std;
        let camera = self.camera;
        let mut relinearize = |x: &nalgebra::DVector<f64>| -> Option<Vec<Measurement>> {
            let c = CameraState::from_slice(&x.as_slice()[..CAMERA_DIM]);
            ms.iter()
                .map(|m| {
                    let y = &x.as_slice()[m.offset..m.offset + m.dim()];
                    let p = measurement::predict(&camera, m.kind, y, &c.position, c.rotation).ok()?;
                    Some(Measurement { h: p.pixel, d_camera: p.d_camera, d_feature: p.d_feature, ..*m })
                })
                .collect()
        };
        let nis = update::iterated_update(
            &mut self.state,
            ms,
            pixel_var,
            &mut self.workspace,
            reuse,
            self.config.update_iterations,
            &mut relinearize,
        )
        .map_err(|e| match e {
            UpdateError::InnovationNotPositiveDefinite => SlamError::InnovationNotPositiveDefinite { frame },
        })?;
        if !ms.is_empty() {
            self.state.normalize_quaternion();
        }
        if !self.state_is_finite() {
            return Err(SlamError::NonFinite { frame });
        }
        Ok(nis)
    }

    /// 1-point RANSAC (Civera, Grasa, Davison & Montiel, JFR 2010, Alg. 1) over the gated
    /// measurements `gated` (indices into `candidates`, whose `P Hᵀ` and 2×2 innovation covariances
    /// `blocks` are in the workspace):
    /// 1. hypotheses: the mean after an EKF update with one random measurement; its support is
    ///    the measurements it predicts within `threshold` pixels; the number of hypotheses is
    ///    `⌈log(1 − p) / log(ε)⌉` for the outlier ratio ε of the best support so far;
    /// 2. an EKF update with the best support (the low-innovation inliers);
    /// 3. the others are predicted again from the updated state, and those within the χ² gate
    ///    (`gate_chi2`, or [`CHI2_95_2DOF`]) are rescued (high-innovation inliers) for a second update.
    ///
    /// Returns the measurements used, the summed NIS, and the indices rejected.
    fn ransac_update(
        &mut self,
        frame: u32,
        candidates: &[Measurement],
        gated: &[usize],
        blocks: &[nalgebra::Matrix2<f64>],
        ransac: &RansacConfig,
    ) -> Result<(Vec<Measurement>, f64, Vec<usize>), SlamError> {
        let mut rng = Rng::new(ransac.seed ^ u64::from(frame).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let x = self.state.x.clone();
        let mut best: Vec<usize> = Vec::new();
        let mut hypotheses = ransac.max_hypotheses;
        let mut drawn = 0;
        while drawn < hypotheses {
            drawn += 1;
            let pick = gated[rng.below(gated.len() as u64) as usize];
            let m = &candidates[pick];
            let Some(x_i) = update::single_measurement_mean(&x, &self.workspace, pick, &blocks[pick], &m.innovation())
            else {
                continue;
            };
            let c = CameraState::from_slice(&x_i.as_slice()[..CAMERA_DIM]);
            let support: Vec<usize> = gated
                .iter()
                .copied()
                .filter(|&j| {
                    let m = &candidates[j];
                    let h = measurement::camera_direction(
                        m.kind,
                        &x_i.as_slice()[m.offset..m.offset + m.dim()],
                        &c.position,
                        c.rotation,
                    );
                    self.camera.project_unbounded(&h).is_ok_and(|px| (m.z - px).norm() < ransac.threshold)
                })
                .collect();
            if support.len() > best.len() {
                best = support;
                let outlier_ratio = 1.0 - best.len() as f64 / gated.len() as f64;
                if outlier_ratio <= 0.0 {
                    break;
                }
                let needed = (libm::log(1.0 - ransac.probability) / libm::log(outlier_ratio)).ceil();
                hypotheses = hypotheses.min(needed.max(1.0) as usize);
            }
        }
        // Low-innovation inliers.
        let low: Vec<Measurement> = best.iter().map(|&i| candidates[i]).collect();
        let mut nis = self.apply_update(frame, &low, false)?;
        // Rescue the others against the updated state.
        let c = self.state.camera();
        let mut rescued_from: Vec<usize> = Vec::new();
        let mut again: Vec<Measurement> = Vec::new();
        let mut rejected: Vec<usize> = Vec::new();
        for &i in gated.iter().filter(|i| !best.contains(i)) {
            let m = candidates[i];
            let f = self.state.index_of(m.feature_id).expect("gated features are in the state");
            match measurement::predict(&self.camera, m.kind, self.state.feature_mean(f), &c.position, c.rotation) {
                Ok(p) => {
                    again.push(Measurement { h: p.pixel, d_camera: p.d_camera, d_feature: p.d_feature, ..m });
                    rescued_from.push(i);
                }
                Err(_) => rejected.push(i),
            }
        }
        let pixel_var = self.config.pixel_std * self.config.pixel_std;
        let blocks = update::innovation_covariances(&self.state, &again, pixel_var, &mut self.workspace);
        let rescue_gate = self.config.gate_chi2.unwrap_or(CHI2_95_2DOF);
        let mut high: Vec<Measurement> = Vec::new();
        for ((m, s), &i) in again.iter().zip(&blocks).zip(&rescued_from) {
            match update::mahalanobis(&m.innovation(), s) {
                Some(chi2) if chi2 < rescue_gate => high.push(*m),
                _ => rejected.push(i),
            }
        }
        let reuse = high.len() == again.len();
        nis += self.apply_update(frame, &high, reuse)?;
        let mut accepted = low;
        accepted.extend(high);
        Ok((accepted, nis, rejected))
    }

    fn state_is_finite(&self) -> bool {
        let n = self.state.dim();
        self.state.x.iter().all(|v| v.is_finite())
            && (0..n).all(|i| self.state.p[(i, i)].is_finite() && self.state.p[(i, i)] >= 0.0)
    }

    /// RMS of `z − h(x)` over the coordinates of the measured features, after the update.
    fn reprojection_rms(&self, accepted: &[Measurement]) -> Option<f64> {
        if accepted.is_empty() {
            return None;
        }
        let c = self.state.camera();
        let mut sum = 0.0;
        let mut count = 0usize;
        for m in accepted {
            let i = self.state.index_of(m.feature_id).expect("measured features are in the state");
            let f = self.state.features()[i];
            let h = measurement::camera_direction(f.kind, self.state.feature_mean(i), &c.position, c.rotation);
            // A point the update pushed behind the camera has no residual to count.
            if let Ok(px) = self.camera.project_unbounded(&h) {
                sum += (m.z - px).norm_squared();
                count += 2;
            }
        }
        (count > 0).then(|| (sum / count as f64).sqrt())
    }

    fn delete_and_convert(&mut self, frame: u32) -> (usize, usize) {
        let r = self.state.camera().position;
        let mut fates = Vec::with_capacity(self.state.features().len());
        for (i, f) in self.state.features().iter().enumerate() {
            let unreliable = f.times_predicted > self.config.delete_after
                && f64::from(f.times_measured) < self.config.delete_below_ratio * f64::from(f.times_predicted);
            let fate = if frame - f.last_measured > self.config.max_missed || unreliable {
                Fate::Delete
            } else if f.kind == Parametrization::InverseDepth {
                let y = InverseDepth::from_column_slice(self.state.feature_mean(i));
                let rho_std = self.state.p[(f.offset + 5, f.offset + 5)].sqrt();
                if linearity_index(&y, rho_std, &r) < self.config.linearity_threshold {
                    Fate::Convert
                } else {
                    Fate::Keep
                }
            } else {
                Fate::Keep
            };
            fates.push(fate);
        }
        let deleted = fates.iter().filter(|f| **f == Fate::Delete).count();
        let converted = fates.iter().filter(|f| **f == Fate::Convert).count();
        for (i, fate) in fates.iter().enumerate() {
            if *fate == Fate::Delete {
                let point = self.map_point(i);
                self.retired.push(point);
            }
        }
        self.state.restructure(&fates);
        (deleted, converted)
    }

    /// Chooses and initialises new features among this frame's observations of unknown ids.
    fn initialise_features(
        &mut self,
        frame: u32,
        observations: &[Observation],
        new_ids: &[usize],
        accepted: &[Measurement],
        infos: &mut [MeasurementInfo],
    ) -> usize {
        let room = self.config.max_features.map_or(usize::MAX, |m| m.saturating_sub(self.state.features().len()));
        let want = self.config.target_measured.map_or(usize::MAX, |t| t.saturating_sub(accepted.len()));
        let count = room.min(want).min(new_ids.len());
        if count == 0 {
            return 0;
        }
        // Spread: repeatedly take a candidate from the least occupied image cell.
        let cell = |u: f64, v: f64| {
            let cx = ((u / self.camera.width as f64) * GRID as f64).clamp(0.0, (GRID - 1) as f64) as usize;
            let cy = ((v / self.camera.height as f64) * GRID as f64).clamp(0.0, (GRID - 1) as f64) as usize;
            cy * GRID + cx
        };
        let mut occupancy = [0usize; GRID * GRID];
        for m in accepted {
            occupancy[cell(m.z.x, m.z.y)] += 1;
        }
        let mut per_cell: Vec<Vec<usize>> = vec![Vec::new(); GRID * GRID];
        for &k in new_ids {
            per_cell[cell(observations[k].u, observations[k].v)].push(k);
        }
        for list in &mut per_cell {
            // Lowest id first within a cell; popped from the end.
            list.sort_by_key(|&k| std::cmp::Reverse(observations[k].feature));
        }
        let c = self.state.camera();
        let mut chosen = Vec::with_capacity(count);
        while chosen.len() < count {
            let best = (0..GRID * GRID).filter(|&i| !per_cell[i].is_empty()).min_by_key(|&i| (occupancy[i], i));
            let Some(i) = best else { break };
            let k = per_cell[i].pop().expect("the cell has candidates");
            occupancy[i] += 1;
            let o = &observations[k];
            let f = initialise(
                &self.camera,
                &c.position,
                c.rotation,
                &Vector2::new(o.u, o.v),
                self.config.initial_inverse_depth,
            );
            chosen.push((o.feature, f));
            infos[k].status = MeasurementStatus::Initialised;
        }
        chosen.sort_by_key(|(id, _)| *id);
        self.state.add_features(&chosen, self.config.pixel_std.powi(2), self.config.inverse_depth_std.powi(2), frame);
        chosen.len()
    }
}

fn rows3(m: &SMatrix<f64, 3, 3>) -> [[f64; 3]; 3] {
    [[m[(0, 0)], m[(0, 1)], m[(0, 2)]], [m[(1, 0)], m[(1, 1)], m[(1, 2)]], [m[(2, 0)], m[(2, 1)], m[(2, 2)]]]
}
