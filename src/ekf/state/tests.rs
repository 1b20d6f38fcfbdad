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
        .map(|&(id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), 0.3).unwrap()))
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
    let f = initialise(&cam, &c.position, c.rotation, &Vector2::new(100.0, 200.0), 0.3).unwrap();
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
        let fd = (plus.mean_inverse_distance(&indices).unwrap().0 - minus.mean_inverse_distance(&indices).unwrap().0)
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
        .map(|&(id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), 0.1).unwrap()))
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
        .map(|&(id, (u, v))| (id, initialise(&cam, &c.position, c.rotation, &Vector2::new(u, v), mean).unwrap()))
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

#[test]
fn the_correlations_are_the_covariance_scaled_by_its_standard_deviations() {
    let c = camera_state();
    let mut p = MotionJacobian::zeros();
    p[(0, 0)] = 4.0;
    p[(1, 1)] = 9.0;
    (p[(0, 1)], p[(1, 0)]) = (-3.0, -3.0);
    p[(7, 7)] = 1e-6;
    let state = State::new(&c, &p);
    let r = state.correlations();
    let n = state.dim();
    assert_eq!(r.len(), n * n);
    assert_eq!((r[0], r[n + 1], r[1], r[n]), (1.0, 1.0, 0.5, 0.5));
    assert_eq!(r[7 * n + 7], 1.0);
    // A variance of zero (r_z, known exactly) gives a row and a column of zeros.
    assert!((0..n).all(|j| r[2 * n + j] == 0.0 && r[j * n + 2] == 0.0));
}
