//! Step 4: the estimate after the frame ([`FrameEstimate`]) and the map in XYZ ([`MapPoint`]),
//! built from the state by [`Slam::step`] (the types are in `frame.rs`).

use super::frame::{
    FrameEstimate, InverseDepthState, MapChanges, MapPoint, MeasurementInfo, MeasurementStatus, scale_std,
};
use super::measurement::{self, Parametrization};
use super::motion::R;
use super::slam::Slam;
use super::update::Measurement;
#[allow(unused_imports)]
use crate::prelude::*;
use nalgebra::SMatrix;

impl Slam {
    /// Feature `i` of the state as a map point, in XYZ.
    pub(super) fn map_point(&self, i: usize) -> MapPoint {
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

    /// RMS of `z − h(x)` over the coordinates of the measured features, after the update.
    pub(super) fn reprojection_rms(&self, accepted: &[Measurement]) -> Option<f64> {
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

    /// The estimate after the frame, from the state after map management: `infos` are every
    /// observation of the frame, `accepted` the measurements of the update and `nis` its NIS.
    pub(super) fn estimate(
        &self,
        frame: u32,
        infos: Vec<MeasurementInfo>,
        accepted: &[Measurement],
        nis: f64,
        reprojection_rms: Option<f64>,
        changes: MapChanges,
    ) -> FrameEstimate {
        let MapChanges { initialised, converted, deleted, recoveries } = changes;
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
        let p_rr = self.state.p.fixed_view::<3, 3>(R, R).into_owned();
        FrameEstimate {
            frame,
            position: c.position.into(),
            rotation: c.rotation.to_array(),
            velocity: c.velocity.into(),
            angular_velocity: c.angular_velocity.into(),
            pose_covariance,
            scale_std: scale_std(&c.position, &self.config.initial_position, &p_rr),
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
            recoveries,
            nis: (!accepted.is_empty()).then_some(nis),
            nis_dof: 2 * accepted.len(),
            reprojection_rms,
            measurements: infos,
            map: self.map(),
            inverse_depth_states: self.inverse_depth_states(),
        }
    }

    /// Every inverse-depth feature's parameters and linearity index now.
    pub(super) fn inverse_depth_states(&self) -> Vec<InverseDepthState> {
        let travelled = self.travelled_direction();
        let features = self.state.features();
        (0..features.len())
            .filter(|&i| features[i].kind == Parametrization::InverseDepth)
            .map(|i| {
                let (inverse_depth_std, linearity_index) = self.linearity(i, travelled);
                let y = self.state.feature_mean(i);
                InverseDepthState {
                    id: features[i].id,
                    y: [y[0], y[1], y[2], y[3], y[4], y[5]],
                    inverse_depth_std,
                    linearity_index,
                }
            })
            .collect()
    }
}

fn rows3(m: &SMatrix<f64, 3, 3>) -> [[f64; 3]; 3] {
    [[m[(0, 0)], m[(0, 1)], m[(0, 2)]], [m[(1, 0)], m[(1, 1)], m[(1, 2)]], [m[(2, 0)], m[(2, 1)], m[(2, 2)]]]
}
