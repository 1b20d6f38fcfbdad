//! The filter's state: the mean `x = (x_c, y_1, …, y_N)`, the dense covariance `P`, and the
//! bookkeeping of which feature lives where.
//!
//! `P` is kept exactly symmetric: every operation writes a block and its mirror image.

use super::inverse_depth::{InverseDepth, NewFeature, to_xyz_with_jacobian};
use super::measurement::Parametrization;
use super::motion::{self, CAMERA_DIM, CameraState, MotionJacobian, Q, R};
use super::observability;
use crate::geometry::quaternion::d_normalized;
use nalgebra::{DMatrix, DVector, Matrix4, SMatrix, Vector3};
use std::collections::HashMap;

/// A feature in the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feature {
    /// Its track id.
    pub id: u32,
    /// Inverse depth or XYZ.
    pub kind: Parametrization,
    /// Index of its first entry in `x`.
    pub offset: usize,
    /// The frame it was initialised in.
    pub first_frame: u32,
    /// The last frame it was measured in (its initialisation frame until then).
    pub last_measured: u32,
    /// How many updates it took part in.
    pub times_measured: u32,
    /// In how many frames it was observed and predicted (whether the update then used it or not).
    pub times_predicted: u32,
    /// Its first estimate (the mean when initialised, or when converted to XYZ; first
    /// [`Parametrization::dim`] entries), where first-estimates Jacobians are taken
    /// ([`crate::spec::filter::Linearization::FirstEstimates`]).
    pub first_estimate: [f64; 6],
}

/// The prior of the inverse depth `ρ` of new features (`filter.relative_inverse_depth`): its
/// mean is each feature's `y[5]`; what is uncertain about it, and how it moves with the scale of
/// the world (the carried basis of [`super::observability`]), depends on its kind.
#[derive(Clone, Debug, PartialEq)]
pub enum DepthPrior {
    /// `ρ₀ ± σ` independently for each feature (Civera et al. 2008). Each is a statement about
    /// metric depth: many of them pin the scale to where they agree, whatever the truth. The
    /// carried basis leaves them out of the scale (its `ρ` rows 0).
    Independent {
        /// σ², (1/m)².
        variance: f64,
    },
    /// `ρᵢ = λ + eᵢ` for the features added together: one unknown depth `λ ± σ_λ` of the scene
    /// they share, and each its own spread `eᵢ ± σ_e` about it. The batch then carries the
    /// information of one depth prior, not of as many as there are features; it scales with the
    /// world (`ρ` rows `−ρ`), so what it says of the scale is kept (not discarded by the
    /// transport).
    Shared {
        /// σ_e², (1/m)².
        variance: f64,
        /// σ_λ², (1/m)².
        shared_variance: f64,
    },
    /// `ρ = ι̅(x) + e`: a function of the state (the mean inverse distance of the measured
    /// features, [`State::mean_inverse_distance`]) plus an independent part. The new feature's
    /// depth is then relative to the map's, correlated with it: it tells nothing of the scale,
    /// and its `ρ` row of the carried basis is `gᵀN`.
    Relative {
        /// σ_e², (1/m)².
        variance: f64,
        /// `∂ι̅/∂x` as `(index into x, value)` pairs, summed when repeated.
        gradient: Vec<(usize, f64)>,
    },
}

impl DepthPrior {
    /// The variance of each feature's own part.
    fn variance(&self) -> f64 {
        match self {
            DepthPrior::Independent { variance }
            | DepthPrior::Shared { variance, .. }
            | DepthPrior::Relative { variance, .. } => *variance,
        }
    }

    fn gradient(&self) -> &[(usize, f64)] {
        match self {
            DepthPrior::Relative { gradient, .. } => gradient,
            _ => &[],
        }
    }
}

/// The mean, covariance and feature list.
#[derive(Clone, Debug)]
pub struct State {
    /// The mean.
    pub x: DVector<f64>,
    /// The covariance, symmetric.
    pub p: DMatrix<f64>,
    features: Vec<Feature>,
    by_id: HashMap<u32, usize>,
    /// `G Q Gᵀ` of the last prediction (zero before the first), for [`State::inflate_process_noise`].
    last_process_noise: MotionJacobian,
    /// For the observability-constrained filter: the gauge origin and the basis of the
    /// unobservable directions the covariance carries (see [`super::observability`]).
    unobservable: Option<(Vector3<f64>, DMatrix<f64>)>,
    /// For first-estimates Jacobians: the camera as the last prediction gave it (the first
    /// estimate of the current pose), `None` before the first prediction and otherwise.
    first_camera: Option<CameraState>,
    /// Whether the motion model's Jacobian is taken at the previous prediction
    /// ([`State::use_first_estimates`]).
    first_estimates: bool,
}

/// What happens to one feature when the state is restructured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    /// Stays as it is.
    Keep,
    /// Inverse depth becomes XYZ.
    Convert,
    /// Leaves the state.
    Delete,
}

impl State {
    /// A state with only the camera, its covariance `p_cc` (13×13).
    pub fn new(camera: &CameraState, p_cc: &MotionJacobian) -> Self {
        let x = DVector::from_column_slice(camera.to_vector().as_slice());
        let mut p = DMatrix::zeros(CAMERA_DIM, CAMERA_DIM);
        p.copy_from(p_cc);
        State {
            x,
            p,
            features: Vec::new(),
            by_id: HashMap::new(),
            last_process_noise: MotionJacobian::zeros(),
            unobservable: None,
            first_camera: None,
            first_estimates: false,
        }
    }

    /// From here on the prediction's Jacobian `F` (and `G`) are taken at the previous prediction
    /// rather than at the updated mean (first-estimates Jacobians).
    pub fn use_first_estimates(&mut self) {
        self.first_estimates = true;
    }

    /// The camera as the last prediction gave it, before the frame's updates (the current camera
    /// before the first prediction).
    pub fn predicted_camera(&self) -> CameraState {
        self.first_camera.unwrap_or_else(|| self.camera())
    }

    /// Tracks the unobservable directions about the gauge origin (the camera's position now) from
    /// here on, for [`State::constrain_observability`].
    pub fn track_unobservable_directions(&mut self) {
        let origin = self.camera().position;
        self.unobservable = Some((origin, observability::unobservable_directions(self, &origin)));
    }

    /// The basis of the unobservable directions the covariance carries, if they are tracked.
    pub fn unobservable_basis(&self) -> Option<&DMatrix<f64>> {
        self.unobservable.as_ref().map(|(_, b)| b)
    }

    /// Transports the covariance from the unobservable directions it carries onto those at the
    /// current mean ([`observability::transport`]); nothing when they are not tracked. Returns
    /// whether `P` changed.
    pub fn constrain_observability(&mut self) -> bool {
        let Some((origin, from)) = self.unobservable.take() else {
            return false;
        };
        let to = observability::unobservable_directions(self, &origin);
        let changed = observability::transport(&mut self.p, &from, &to);
        self.unobservable = Some((origin, to));
        changed
    }

    /// Size of the state.
    pub fn dim(&self) -> usize {
        self.x.len()
    }

    /// The camera part of the mean.
    pub fn camera(&self) -> CameraState {
        CameraState::from_slice(&self.x.as_slice()[..CAMERA_DIM])
    }

    /// The features, in state order.
    pub fn features(&self) -> &[Feature] {
        &self.features
    }

    /// Mutable bookkeeping of feature `i` (not its mean or covariance).
    pub fn feature_mut(&mut self, i: usize) -> &mut Feature {
        &mut self.features[i]
    }

    /// The index (into [`State::features`]) of the feature with track id `id`.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.by_id.get(&id).copied()
    }

    /// The mean of feature `i`.
    pub fn feature_mean(&self, i: usize) -> &[f64] {
        let f = &self.features[i];
        &self.x.as_slice()[f.offset..f.offset + f.kind.dim()]
    }

    /// The Euclidean position of feature `i` and its 3×3 covariance (through the conversion
    /// Jacobian for inverse depth; infinite position when ρ = 0).
    pub fn feature_xyz(&self, i: usize) -> (Vector3<f64>, SMatrix<f64, 3, 3>) {
        let f = &self.features[i];
        let y = self.feature_mean(i);
        match f.kind {
            Parametrization::Xyz => {
                let cov = self.p.fixed_view::<3, 3>(f.offset, f.offset).into_owned();
                (Vector3::new(y[0], y[1], y[2]), cov)
            }
            Parametrization::InverseDepth => {
                let (p, j) = to_xyz_with_jacobian(&InverseDepth::from_column_slice(y));
                let cov = j * self.p.fixed_view::<6, 6>(f.offset, f.offset) * j.transpose();
                (p, cov)
            }
        }
    }

    /// The EKF prediction over `dt` seconds: the camera moves (see [`motion`]); only the camera rows
    /// and columns of `P` change, `P_cc ← F P_cc Fᵀ + G Q Gᵀ`, `P_cy ← F P_cy`.
    pub fn predict(&mut self, dt: f64, linear_accel_std: f64, angular_accel_std: f64) {
        let (next, mut f, mut g) = motion::predict(&self.camera(), dt);
        if let (true, Some(first)) = (self.first_estimates, &self.first_camera) {
            (_, f, g) = motion::predict(first, dt);
        }
        self.first_camera = Some(next);
        let q = motion::process_noise(&g, linear_accel_std, angular_accel_std, dt);
        self.x.rows_mut(0, CAMERA_DIM).copy_from(&next.to_vector());
        let p_cc: MotionJacobian = self.p.fixed_view::<CAMERA_DIM, CAMERA_DIM>(0, 0).into_owned();
        self.last_process_noise = q;
        if let Some((_, basis)) = &mut self.unobservable {
            observability::predict_rows(basis, &f);
        }
        let new_cc = f * p_cc * f.transpose() + q;
        let new_cc = (new_cc + new_cc.transpose()) * 0.5;
        self.p.fixed_view_mut::<CAMERA_DIM, CAMERA_DIM>(0, 0).copy_from(&new_cc);
        let n = self.dim();
        for j in CAMERA_DIM..n {
            let col = f * self.p.fixed_view::<CAMERA_DIM, 1>(0, j);
            self.p.fixed_view_mut::<CAMERA_DIM, 1>(0, j).copy_from(&col);
            self.p.fixed_view_mut::<1, CAMERA_DIM>(j, 0).copy_from(&col.transpose());
        }
    }

    /// As if the last prediction had used `variance_factor` times its process noise `Q`: since
    /// `P' = F P Fᵀ + G Q Gᵀ`, that is `P_cc += (variance_factor − 1) G Q Gᵀ` (the mean and the
    /// other blocks do not depend on `Q`).
    pub fn inflate_process_noise(&mut self, variance_factor: f64) {
        // Symmetrised as in the prediction: G Q Gᵀ is not bit-symmetric, and P must stay so.
        let q = self.last_process_noise;
        let extra = (q + q.transpose()) * (0.5 * (variance_factor - 1.0));
        let mut cc = self.p.fixed_view_mut::<CAMERA_DIM, CAMERA_DIM>(0, 0);
        cc += extra;
    }

    /// Normalises `q` and applies the Jacobian of the normalisation to `P`.
    pub fn normalize_quaternion(&mut self) {
        let q = crate::geometry::Quat::from_vector(&self.x.fixed_rows::<4>(Q).into_owned());
        let j: Matrix4<f64> = d_normalized(q);
        let unit = q.normalized().expect("the quaternion of a finite state is non-zero");
        self.x.fixed_rows_mut::<4>(Q).copy_from(&unit.to_vector());
        let n = self.dim();
        // Rows A = J P[q, :]; its q columns become J P_qq Jᵀ; then write rows and mirrored columns.
        let mut a = DMatrix::zeros(4, n);
        a.gemm(1.0, &j, &self.p.rows(Q, 4), 0.0);
        let qq = a.fixed_view::<4, 4>(0, Q) * j.transpose();
        let qq = (qq + qq.transpose()) * 0.5;
        a.fixed_view_mut::<4, 4>(0, Q).copy_from(&qq);
        self.p.rows_mut(Q, 4).copy_from(&a);
        self.p.columns_mut(Q, 4).copy_from(&a.transpose());
        if let Some((_, basis)) = &mut self.unobservable {
            let rows = j * basis.rows(Q, 4);
            basis.rows_mut(Q, 4).copy_from(&rows);
        }
    }

    /// Sets every negative inverse depth `ρ` of the mean to 0, the covariance unchanged: the
    /// projection of the mean onto `ρ ≥ 0` one coordinate at a time (estimate projection with
    /// the identity weight, which moves no other entry; Simon, IET CTA 2010). The truth lies in
    /// that convex set, so the projected mean is never farther from it. Returns how many were set.
    pub fn project_inverse_depths(&mut self) -> usize {
        let mut count = 0;
        for f in self.features.iter().filter(|f| f.kind == Parametrization::InverseDepth) {
            let rho = &mut self.x[f.offset + 5];
            if *rho < 0.0 {
                *rho = 0.0;
                count += 1;
            }
        }
        count
    }

    /// Appends new inverse-depth features initialised in `frame`, augmenting `P` with
    /// `P_yy = J_c P_cc J_cᵀ + J_z diag(σ_px², σ_px², σ_ρ²) J_zᵀ` and `P_y· = J_c P_c·`
    /// (Civera et al. 2008, eq. 10).
    pub fn add_features(&mut self, new: &[(u32, NewFeature)], pixel_var: f64, prior: &DepthPrior, frame: u32) {
        if new.is_empty() {
            return;
        }
        let n = self.dim();
        let n_new = n + 6 * new.len();
        self.x = std::mem::replace(&mut self.x, DVector::zeros(0)).resize_vertically(n_new, 0.0);
        self.p.resize_mut(n_new, n_new, 0.0);
        let noise = SMatrix::<f64, 3, 3>::from_diagonal(&Vector3::new(pixel_var, pixel_var, prior.variance()));
        let gradient = prior.gradient();
        if let Some((_, basis)) = &mut self.unobservable {
            // A new feature moves with the camera along every direction: rows J_c N[(r, q), :];
            // its ρ as its prior says.
            let camera_rows = basis.rows(R, 7).into_owned();
            let mut rho_row = nalgebra::RowDVector::zeros(basis.ncols());
            for &(i, g) in gradient {
                rho_row += basis.row(i) * g;
            }
            basis.resize_vertically_mut(n_new, 0.0);
            for (k, (_, f)) in new.iter().enumerate() {
                basis.rows_mut(n + 6 * k, 6).copy_from(&(f.d_camera * &camera_rows));
                let mut row = basis.row_mut(n + 6 * k + 5);
                row += &rho_row;
                if let DepthPrior::Shared { .. } = prior {
                    row[0] = -f.y[5];
                }
            }
        }
        // gᵀ P over the state before this call, the same for every feature of it.
        let mut g_p = nalgebra::RowDVector::zeros(n);
        for &(i, g) in gradient {
            g_p += self.p.view((i, 0), (1, n)) * g;
        }
        for (k, (id, f)) in new.iter().enumerate() {
            let off = n + 6 * k;
            self.x.fixed_rows_mut::<6>(off).copy_from(&f.y);
            // Cross-covariance with everything already in the state (including features added
            // before it in this call): J P[·, :], J = J_c on (r, q) and gᵀ in ρ's row.
            // (By hand: nalgebra hands a product this size to matrixmultiply, whose x86 kernels fuse
            // multiply-adds where wasm cannot, and the native and page runs then part.)
            let mut rows = DMatrix::zeros(6, off);
            for c in 0..off {
                let column = self.p.fixed_view::<7, 1>(R, c);
                for i in 0..6 {
                    rows[(i, c)] = (0..7).fold(0.0, |sum, k| sum + f.d_camera[(i, k)] * column[k]);
                }
            }
            if !gradient.is_empty() {
                let mut rho = rows.row_mut(5);
                let mut before = rho.columns_mut(0, n);
                before += &g_p;
                for c in n..off {
                    rho[c] += gradient.iter().map(|&(i, g)| g * self.p[(i, c)]).sum::<f64>();
                }
            }
            if let DepthPrior::Shared { shared_variance, .. } = prior {
                for j in 0..k {
                    rows[(5, n + 6 * j + 5)] += shared_variance;
                }
            }
            self.p.view_mut((off, 0), (6, off)).copy_from(&rows);
            self.p.view_mut((0, off), (off, 6)).copy_from(&rows.transpose());
            // J P Jᵀ = (J P) Jᵀ: the rows' camera columns times J_cᵀ, and their reference columns
            // times g into ρ's column.
            let mut block = rows.fixed_view::<6, 7>(0, R) * f.d_camera.transpose();
            for &(i, g) in gradient {
                let mut col = block.column_mut(5);
                col += rows.fixed_view::<6, 1>(0, i) * g;
            }
            let mut block = block + f.d_measurement * noise * f.d_measurement.transpose();
            if let DepthPrior::Shared { shared_variance, .. } = prior {
                block[(5, 5)] += shared_variance;
            }
            let block = (block + block.transpose()) * 0.5;
            self.p.fixed_view_mut::<6, 6>(off, off).copy_from(&block);
            self.by_id.insert(*id, self.features.len());
            self.features.push(Feature {
                id: *id,
                kind: Parametrization::InverseDepth,
                offset: off,
                first_frame: frame,
                last_measured: frame,
                times_measured: 0,
                times_predicted: 0,
                first_estimate: f.y.into(),
            });
        }
    }

    /// The mean inverse distance `ι̅ = (1/K) Σ 1/‖p_k − r‖` of features `indices` (into
    /// [`State::features`]) from the camera's position `r`, and its gradient with respect to the
    /// state (sparse: `(index into x, ∂ι̅/∂x)`, repeated indices to be summed). `None` for no
    /// features or a zero mean. For an inverse-depth feature `1/‖p − r‖ = ρ / ‖ρ(a − r) + m‖`,
    /// finite at `ρ = 0`.
    pub fn mean_inverse_distance(&self, indices: &[usize]) -> Option<(f64, Vec<(usize, f64)>)> {
        if indices.is_empty() {
            return None;
        }
        let x = self.x.as_slice();
        let r = Vector3::new(x[R], x[R + 1], x[R + 2]);
        let k = indices.len() as f64;
        let (mut sum, mut gradient) = (0.0, Vec::with_capacity(indices.len() * 7 + 3));
        let mut d_r = Vector3::zeros();
        for &i in indices {
            let f = &self.features[i];
            let o = f.offset;
            let a = Vector3::new(x[o], x[o + 1], x[o + 2]);
            match f.kind {
                Parametrization::Xyz => {
                    let d = a - r;
                    let n = d.norm();
                    sum += 1.0 / n;
                    let g = -d / (n * n * n);
                    for j in 0..3 {
                        gradient.push((o + j, g[j] / k));
                    }
                    d_r -= g;
                }
                Parametrization::InverseDepth => {
                    let (theta, phi, rho) = (x[o + 3], x[o + 4], x[o + 5]);
                    let m = super::inverse_depth::direction(theta, phi);
                    let (dm_dtheta, dm_dphi) = super::inverse_depth::direction_derivatives(theta, phi);
                    let w = (a - r) * rho + m;
                    let n = w.norm();
                    sum += rho / n;
                    // ι = ρ/‖w‖: ∂ι/∂w = −ρ w/‖w‖³.
                    let d_w = -w * (rho / (n * n * n));
                    for j in 0..3 {
                        gradient.push((o + j, d_w[j] * rho / k));
                    }
                    d_r -= d_w * rho;
                    gradient.push((o + 3, d_w.dot(&dm_dtheta) / k));
                    gradient.push((o + 4, d_w.dot(&dm_dphi) / k));
                    gradient.push((o + 5, (1.0 / n + d_w.dot(&(a - r))) / k));
                }
            }
        }
        for j in 0..3 {
            gradient.push((R + j, d_r[j] / k));
        }
        let mean = sum / k;
        (mean > 0.0 && mean.is_finite()).then_some((mean, gradient))
    }

    /// Deletes and converts features in one pass: `x ← g(x)`, `P ← J P Jᵀ` with `J` the identity
    /// on the camera and kept features, the conversion Jacobian ([`to_xyz_with_jacobian`]) on
    /// converted ones, and no rows for deleted ones. `fates[i]` is the fate of feature `i`.
    pub fn restructure(&mut self, fates: &[Fate]) {
        assert_eq!(fates.len(), self.features.len(), "one fate per feature");
        if fates.iter().all(|f| *f == Fate::Keep) {
            return;
        }
        // Each output block: (source offset, source dim, optional 3×6 conversion Jacobian).
        let mut blocks: Vec<(usize, usize, Option<SMatrix<f64, 3, 6>>)> = vec![(0, CAMERA_DIM, None)];
        let mut new_x: Vec<f64> = self.x.as_slice()[..CAMERA_DIM].to_vec();
        let mut features = Vec::with_capacity(self.features.len());
        for (f, fate) in self.features.iter().zip(fates) {
            let y = &self.x.as_slice()[f.offset..f.offset + f.kind.dim()];
            let offset = new_x.len();
            match fate {
                Fate::Delete => continue,
                Fate::Keep => {
                    blocks.push((f.offset, f.kind.dim(), None));
                    new_x.extend_from_slice(y);
                    features.push(Feature { offset, ..*f });
                }
                Fate::Convert => {
                    assert_eq!(f.kind, Parametrization::InverseDepth, "only inverse-depth features convert");
                    let (p, j) = to_xyz_with_jacobian(&InverseDepth::from_column_slice(y));
                    blocks.push((f.offset, 6, Some(j)));
                    new_x.extend_from_slice(p.as_slice());
                    let mut first_estimate = [0.0; 6];
                    first_estimate[..3].copy_from_slice(p.as_slice());
                    features.push(Feature { offset, kind: Parametrization::Xyz, first_estimate, ..*f });
                }
            }
        }
        let n_old = self.dim();
        let n_new = new_x.len();
        // A = P Jᵀ (n_old × n_new), then P' = J A.
        let mut a = DMatrix::zeros(n_old, n_new);
        let mut col = 0;
        for (src, dim, j) in &blocks {
            match j {
                None => a.columns_mut(col, *dim).copy_from(&self.p.columns(*src, *dim)),
                Some(j) => a.columns_mut(col, 3).copy_from(&(self.p.columns(*src, 6) * j.transpose())),
            }
            col += if j.is_some() { 3 } else { *dim };
        }
        let mut p = restructured_rows(&a, &blocks, n_new);
        mirror_upper(&mut p);
        self.p = p;
        if let Some((_, basis)) = &mut self.unobservable {
            *basis = restructured_rows(basis, &blocks, n_new);
        }
        self.x = DVector::from_vec(new_x);
        self.by_id = features.iter().enumerate().map(|(i, f)| (f.id, i)).collect();
        self.features = features;
    }
}

/// `J src`, `J` the restructuring of [`State::restructure`] given as its output blocks (source
/// offset, source dim, optional 3×6 conversion Jacobian): `n_new` rows of `src`'s width.
fn restructured_rows(
    src: &DMatrix<f64>,
    blocks: &[(usize, usize, Option<SMatrix<f64, 3, 6>>)],
    n_new: usize,
) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(n_new, src.ncols());
    let mut row = 0;
    for (from, dim, j) in blocks {
        match j {
            None => out.rows_mut(row, *dim).copy_from(&src.rows(*from, *dim)),
            Some(j) => out.rows_mut(row, 3).copy_from(&(j * src.rows(*from, 6))),
        }
        row += if j.is_some() { 3 } else { *dim };
    }
    out
}

/// Copies the upper triangle onto the lower one, tile by tile for cache locality.
pub fn mirror_upper(p: &mut DMatrix<f64>) {
    const TILE: usize = 32;
    let n = p.nrows();
    let data = p.as_mut_slice();
    for jb in (0..n).step_by(TILE) {
        for ib in (jb..n).step_by(TILE) {
            // Lower tile rows ib.., columns jb..: element (i, j) with i > j takes (j, i).
            for j in jb..(jb + TILE).min(n) {
                for i in ib.max(j + 1)..(ib + TILE).min(n) {
                    data[j * n + i] = data[i * n + j];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ekf::inverse_depth::initialise;
    use crate::geometry::{Camera, Quat};
    use nalgebra::Vector2;

    fn camera_state() -> CameraState {
        CameraState {
            position: Vector3::new(0.1, 0.0, 1.0),
            rotation: Quat::from_rotation_vector(&Vector3::new(-1.5, 0.1, 0.2)),
            velocity: Vector3::new(0.3, 0.0, 0.0),
            angular_velocity: Vector3::new(0.0, 0.1, 0.0),
        }
    }

    #[test]
    fn negative_inverse_depths_are_set_to_zero_and_nothing_else_moves() {
        let mut s = state_with_features();
        s.restructure(&[Fate::Keep, Fate::Convert, Fate::Keep]);
        let (a, b, xyz) = (s.features()[0].offset + 5, s.features()[2].offset + 5, s.features()[1].offset);
        s.x[a] = -0.2;
        s.x[b] = 0.4;
        s.x[xyz + 2] = -3.0; // an XYZ point may lie at a negative coordinate
        let (x, p) = (s.x.clone(), s.p.clone());
        assert_eq!(s.project_inverse_depths(), 1);
        assert_eq!(s.x[a], 0.0);
        assert!((0..x.len()).filter(|&i| i != a).all(|i| s.x[i] == x[i]), "only the negative ρ moves");
        assert_eq!(s.p, p, "the covariance is unchanged");
        assert_eq!(s.project_inverse_depths(), 0);
    }

    fn state_with_features() -> State {
        let mut p = MotionJacobian::identity() * 1e-4;
        p[(0, 1)] = 2e-5;
        p[(1, 0)] = 2e-5;
        let mut s = State::new(&camera_state(), &p);
        let cam = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
        let c = s.camera();
        let new: Vec<(u32, NewFeature)> = [(10, (100.0, 200.0)), (11, (400.0, 50.0)), (12, (320.0, 400.0))]
            .iter()
            .map(|&(id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), 0.3)))
            .collect();
        s.add_features(&new, 1.0, &crate::ekf::state::DepthPrior::Independent { variance: 0.25 }, 0);
        s.predict(1.0 / 30.0, 1.0, 1.0);
        s
    }

    fn assert_symmetric(p: &DMatrix<f64>) {
        assert_eq!(p, &p.transpose(), "P must be exactly symmetric");
    }

    #[test]
    fn added_features_have_the_augmented_covariance_of_the_dense_formula() {
        let s = state_with_features();
        assert_eq!(s.dim(), 13 + 18);
        assert_symmetric(&s.p);
        assert_eq!(s.index_of(11), Some(1));
        // P' = J P Jᵀ + J_z R J_zᵀ over the whole state, computed densely, agrees.
        let mut p0 = MotionJacobian::identity() * 1e-4;
        p0[(0, 1)] = 2e-5;
        p0[(1, 0)] = 2e-5;
        let mut dense = State::new(&camera_state(), &p0);
        let cam = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
        let c = dense.camera();
        let f = initialise(&cam, &c.position, c.rotation, &Vector2::new(100.0, 200.0), 0.3);
        let mut j = DMatrix::zeros(19, 13);
        j.view_mut((0, 0), (13, 13)).fill_with_identity();
        j.view_mut((13, 0), (6, 7)).copy_from(&f.d_camera);
        let r = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.25));
        let mut expected = &j * &dense.p * j.transpose();
        let noise = f.d_measurement * r * f.d_measurement.transpose();
        let mut block = expected.view_mut((13, 13), (6, 6));
        block += noise;
        dense.add_features(&[(10, f)], 1.0, &DepthPrior::Independent { variance: 0.25 }, 0);
        assert!((dense.p - expected).norm() < 1e-15);
    }

    /// The dense gradient of [`State::mean_inverse_distance`] (repeated indices summed).
    fn dense_gradient(s: &State, indices: &[usize]) -> DVector<f64> {
        let mut g = DVector::zeros(s.dim());
        for (i, v) in s.mean_inverse_distance(indices).unwrap().1 {
            g[i] += v;
        }
        g
    }

    #[test]
    fn the_mean_inverse_distance_and_its_gradient_agree_with_finite_differences() {
        let mut s = state_with_features();
        s.restructure(&[Fate::Keep, Fate::Convert, Fate::Keep]);
        let indices = [0, 1, 2];
        let (mean, _) = s.mean_inverse_distance(&indices).unwrap();
        let expected: f64 = (0..3).map(|i| 1.0 / (s.feature_xyz(i).0 - s.camera().position).norm()).sum::<f64>() / 3.0;
        assert!((mean - expected).abs() < 1e-12, "{mean} against {expected}");
        let g = dense_gradient(&s, &indices);
        let h = 1e-6;
        for i in 0..s.dim() {
            let mut plus = s.clone();
            plus.x[i] += h;
            let mut minus = s.clone();
            minus.x[i] -= h;
            let fd = (plus.mean_inverse_distance(&indices).unwrap().0
                - minus.mean_inverse_distance(&indices).unwrap().0)
                / (2.0 * h);
            assert!((fd - g[i]).abs() < 1e-7, "entry {i}: {} analytic, {fd} by differences", g[i]);
        }
        assert!(g.rows(0, 3).norm() > 0.0 && g[s.features()[0].offset + 5] > 0.0);
        // ρ = 0 is a point at infinity: no reference for a depth.
        let rho = s.features()[0].offset + 5;
        s.x[rho] = 0.0;
        assert_eq!(s.mean_inverse_distance(&[0]), None, "a zero mean is no reference");
        assert_eq!(s.mean_inverse_distance(&[]), None);
    }

    #[test]
    fn a_shared_depth_prior_correlates_the_features_added_together() {
        // ρᵢ = λ + eᵢ: the dense formula of the independent prior plus σ_λ² on every pair of ρ.
        let s = state_with_features();
        let cam = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
        let c = s.camera();
        let new: Vec<(u32, NewFeature)> = [(20, (200.0, 300.0)), (21, (500.0, 100.0))]
            .iter()
            .map(|&(id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), 0.1)))
            .collect();
        let (variance, shared) = (0.0025, 0.25);
        let mut independent = s.clone();
        independent.add_features(&new, 1.0, &DepthPrior::Independent { variance }, 0);
        let mut t = s.clone();
        t.add_features(&new, 1.0, &DepthPrior::Shared { variance, shared_variance: shared }, 0);
        let n = s.dim();
        let mut expected = independent.p.clone();
        for a in [n + 5, n + 11] {
            for b in [n + 5, n + 11] {
                expected[(a, b)] += shared;
            }
        }
        assert_symmetric(&t.p);
        assert!((&t.p - &expected).amax() < 1e-15, "{}", (&t.p - &expected).amax());
    }

    #[test]
    fn a_relative_depth_prior_augments_like_the_dense_formula() {
        // ρ_new = ι̅(x) + e for two features added together: P' = J P Jᵀ + J_z R J_zᵀ with ρ's
        // rows of J the gradient gᵀ (so the two are correlated through ι̅).
        let s = state_with_features();
        let (mean, gradient) = s.mean_inverse_distance(&[0, 2]).unwrap();
        let g = dense_gradient(&s, &[0, 2]);
        let cam = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
        let c = s.camera();
        let new: Vec<(u32, NewFeature)> = [(20, (200.0, 300.0)), (21, (500.0, 100.0))]
            .iter()
            .map(|&(id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), mean)))
            .collect();
        let n = s.dim();
        let mut j = DMatrix::zeros(n + 12, n);
        j.view_mut((0, 0), (n, n)).fill_with_identity();
        let variance = 0.04;
        let r = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, variance));
        for (k, (_, f)) in new.iter().enumerate() {
            j.view_mut((n + 6 * k, R), (6, 7)).copy_from(&f.d_camera);
            j.row_mut(n + 6 * k + 5).copy_from(&g.transpose());
        }
        let mut expected = &j * &s.p * j.transpose();
        for (k, (_, f)) in new.iter().enumerate() {
            let mut block = expected.view_mut((n + 6 * k, n + 6 * k), (6, 6));
            block += f.d_measurement * r * f.d_measurement.transpose();
        }
        let mut t = s.clone();
        t.add_features(&new, 1.0, &DepthPrior::Relative { variance, gradient }, 0);
        assert_symmetric(&t.p);
        let off = (&t.p - &expected).amax();
        assert!(off < 1e-15 * expected.amax().max(1.0), "off by {off}");
        assert!(t.p[(n + 5, n + 11)] > 0.0, "the two depths are correlated through the map's");
        assert_eq!((t.x[n + 5], t.x[n + 11]), (mean, mean));
    }

    #[test]
    fn restructure_deletes_and_converts_like_the_dense_jacobian() {
        let s = state_with_features();
        let mut t = s.clone();
        t.restructure(&[Fate::Convert, Fate::Delete, Fate::Keep]);
        assert_eq!(t.dim(), 13 + 3 + 6);
        assert_symmetric(&t.p);
        assert_eq!(t.features()[0].kind, Parametrization::Xyz);
        assert_eq!(t.index_of(12), Some(1));
        assert_eq!(t.index_of(11), None);
        // Dense J: camera identity, feature 10 → 3×6 conversion, feature 12 identity.
        let (_, jc) = to_xyz_with_jacobian(&InverseDepth::from_column_slice(s.feature_mean(0)));
        let mut j = DMatrix::zeros(22, 31);
        j.view_mut((0, 0), (13, 13)).fill_with_identity();
        j.view_mut((13, 13), (3, 6)).copy_from(&jc);
        j.view_mut((16, 25), (6, 6)).fill_with_identity();
        let expected = &j * &s.p * j.transpose();
        assert!((&t.p - &expected).norm() < 1e-14 * expected.norm());
        let (p_before, _) = s.feature_xyz(0);
        assert!((t.feature_xyz(0).0 - p_before).norm() < 1e-12);
    }

    #[test]
    fn prediction_changes_only_camera_rows_and_columns() {
        let s = state_with_features();
        let mut t = s.clone();
        t.predict(0.05, 2.0, 2.0);
        assert_symmetric(&t.p);
        assert_eq!(t.p.view((13, 13), (18, 18)), s.p.view((13, 13), (18, 18)));
        // P_cy' = F P_cy.
        let (_, f, _) = motion::predict(&s.camera(), 0.05);
        let expected = f * s.p.view((0, 13), (13, 18));
        assert!((t.p.view((0, 13), (13, 18)) - expected).norm() < 1e-15);
    }

    #[test]
    fn normalisation_projects_the_quaternion_covariance() {
        let mut s = state_with_features();
        s.x.fixed_rows_mut::<4>(Q).scale_mut(1.01);
        let q = Quat::from_vector(&s.x.fixed_rows::<4>(Q).into_owned());
        let j = d_normalized(q);
        let expected_qq = j * s.p.fixed_view::<4, 4>(Q, Q) * j.transpose();
        s.normalize_quaternion();
        assert!((s.camera().rotation.norm() - 1.0).abs() < 1e-15);
        assert_symmetric(&s.p);
        assert!((s.p.fixed_view::<4, 4>(Q, Q) - expected_qq).norm() < 1e-15);
    }

    #[test]
    fn first_estimates_take_the_motion_jacobian_at_the_previous_prediction() {
        let (dt, sa) = (1.0 / 30.0, 2.0);
        let mut s = state_with_features();
        s.use_first_estimates();
        s.predict(dt, sa, sa);
        let predicted = s.camera();
        assert_eq!(s.predicted_camera(), predicted);
        // An update moves the mean; the next F and G are still those at the prediction.
        let mut moved = predicted;
        moved.angular_velocity += Vector3::new(0.3, -0.2, 0.1);
        moved.rotation = Quat::from_rotation_vector(&Vector3::new(0.05, 0.0, 0.0)) * moved.rotation;
        s.x.rows_mut(0, CAMERA_DIM).copy_from(&moved.to_vector());
        let before = s.p.clone();
        s.predict(dt, sa, sa);
        let (next, _, _) = motion::predict(&moved, dt);
        let (_, f, g) = motion::predict(&predicted, dt);
        assert_eq!(s.camera(), next, "the mean moves from the updated estimate");
        let p_cc: MotionJacobian = before.fixed_view::<CAMERA_DIM, CAMERA_DIM>(0, 0).into_owned();
        let want = f * p_cc * f.transpose() + motion::process_noise(&g, sa, sa, dt);
        let got = s.p.fixed_view::<CAMERA_DIM, CAMERA_DIM>(0, 0);
        assert!((got - (want + want.transpose()) * 0.5).norm() < 1e-15, "P_cc with F, G at the prediction");
        let (_, f_now, _) = motion::predict(&moved, dt);
        assert!((f_now - f).norm() > 1e-3, "the two linearisation points differ");
        assert_eq!(s.predicted_camera(), next);
    }

    #[test]
    fn mirror_copies_the_upper_triangle() {
        let n = 70;
        let mut p = DMatrix::from_fn(n, n, |i, j| if i <= j { (i * 100 + j) as f64 } else { -1.0 });
        mirror_upper(&mut p);
        assert_symmetric(&p);
        assert_eq!(p[(5, 3)], 305.0);
    }
}
