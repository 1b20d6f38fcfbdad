//! The filter's state: the mean `x = (x_c, y_1, …, y_N)`, the dense covariance `P`, and the
//! bookkeeping of which feature lives where.
//!
//! `P` is kept exactly symmetric: every operation writes a block and its mirror image.

use super::inverse_depth::{InverseDepth, NewFeature, to_xyz_with_jacobian};
use super::measurement::Parametrization;
use super::motion::{self, CAMERA_DIM, CameraState, MotionJacobian, Q, R};
use super::observability;
use crate::geometry::quaternion::d_normalized;
#[allow(unused_imports)]
use crate::prelude::*;
use alloc::collections::BTreeMap;
use nalgebra::{DMatrix, DVector, Matrix4, SMatrix, Vector3};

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

/// The mean, covariance and feature list.
#[derive(Clone, Debug)]
pub struct State {
    /// The mean.
    pub x: DVector<f64>,
    /// The covariance, symmetric.
    pub p: DMatrix<f64>,
    features: Vec<Feature>,
    by_id: BTreeMap<u32, usize>,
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
            by_id: BTreeMap::new(),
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

    /// The magnitudes of the covariance's correlations, `|Pᵢⱼ| / √(Pᵢᵢ Pⱼⱼ)` (0 where a variance
    /// is 0), row-major n×n as f32: the picture of what the filter believes goes with what.
    pub fn correlations(&self) -> Vec<f32> {
        let n = self.dim();
        let std: Vec<f64> = (0..n).map(|i| self.p[(i, i)].max(0.0).sqrt()).collect();
        let mut out = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let d = std[i] * std[j];
                out.push(if d > 0.0 { (self.p[(i, j)].abs() / d).min(1.0) as f32 } else { 0.0 });
            }
        }
        out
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
        self.x = core::mem::replace(&mut self.x, DVector::zeros(0)).resize_vertically(n_new, 0.0);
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

mod depth_prior;
pub use depth_prior::DepthPrior;

#[cfg(test)]
mod tests;
