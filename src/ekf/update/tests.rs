use super::*;
use crate::ekf::motion::{CameraState, MotionJacobian};
use crate::geometry::Quat;
use nalgebra::{DMatrix, DVector, Vector3};

/// A state with a random-ish SPD covariance and 4 features (2 inverse depth, 2 XYZ offsets).
fn state(n_features: usize) -> State {
    let c = CameraState {
        position: Vector3::zeros(),
        rotation: Quat::IDENTITY,
        velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
    };
    let mut s = State::new(&c, &MotionJacobian::identity());
    let n = 13 + 6 * n_features;
    s.x = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
    let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) as f64 * 0.11).sin());
    s.p = &a * a.transpose() / n as f64 + DMatrix::identity(n, n) * 0.1;
    s
}

fn measurement(id: u32, offset: usize, kind: Parametrization, seed: f64) -> Measurement {
    Measurement {
        feature_id: id,
        offset,
        kind,
        z: Vector2::new(seed.sin(), seed.cos()),
        h: Vector2::new(0.1, -0.2),
        d_camera: SMatrix::from_fn(|i, j| ((i + 2 * j) as f64 + seed).cos()),
        d_feature: SMatrix::from_fn(|i, j| ((3 * i + j) as f64 * seed).sin()),
        extra_noise: Matrix2::zeros(),
    }
}

/// The textbook dense update, for comparison.
fn dense(s: &State, ms: &[Measurement], var: f64) -> (DVector<f64>, DMatrix<f64>, f64) {
    let n = s.dim();
    let mut h = DMatrix::zeros(2 * ms.len(), n);
    let mut nu = DVector::zeros(2 * ms.len());
    for (i, m) in ms.iter().enumerate() {
        h.view_mut((2 * i, 0), (2, 7)).copy_from(&m.d_camera);
        h.view_mut((2 * i, m.offset), (2, m.dim())).copy_from(&m.d_feature.columns(0, m.dim()));
        nu.rows_mut(2 * i, 2).copy_from(&m.innovation());
    }
    let s_mat = &h * &s.p * h.transpose() + DMatrix::identity(2 * ms.len(), 2 * ms.len()) * var;
    let s_inv = s_mat.clone().try_inverse().unwrap();
    let k = &s.p * h.transpose() * &s_inv;
    let x = &s.x + &k * &nu;
    let p = &s.p - &k * &s_mat * k.transpose();
    let nis = (nu.transpose() * &s_inv * &nu)[0];
    (x, p, nis)
}

#[test]
fn the_sparse_update_equals_the_dense_one() {
    // Big enough for several column blocks of the rank-k update.
    for n_features in [3, 40] {
        let s0 = state(n_features);
        let ms: Vec<Measurement> = (0..n_features.min(12))
            .map(|i| {
                let kind = if i % 3 == 2 { Parametrization::Xyz } else { Parametrization::InverseDepth };
                measurement(i as u32, 13 + 6 * i, kind, 0.3 + i as f64)
            })
            .collect();
        let (x, p, nis) = dense(&s0, &ms, 0.5);
        let mut s = s0.clone();
        let got = update(&mut s, &ms, 0.5, &mut Workspace::default(), false).unwrap();
        assert!((got - nis).abs() < 1e-9 * nis.max(1.0), "nis {got} vs {nis}");
        assert!((&s.x - &x).norm() < 1e-10 * x.norm(), "x differs");
        assert!((&s.p - &p).norm() < 1e-10 * p.norm(), "P differs by {}", (&s.p - &p).norm());
        assert_eq!(s.p, s.p.transpose(), "P exactly symmetric");
    }
}

#[test]
fn innovation_blocks_match_the_dense_s_and_are_reused() {
    let s0 = state(5);
    let ms: Vec<Measurement> =
        (0..5).map(|i| measurement(i, 13 + 6 * i as usize, Parametrization::InverseDepth, 1.0 + i as f64)).collect();
    let mut ws = Workspace::default();
    let blocks = innovation_covariances(&s0, &ms, 0.5, &mut ws);
    let n = s0.dim();
    for (i, m) in ms.iter().enumerate() {
        let mut h = DMatrix::zeros(2, n);
        h.view_mut((0, 0), (2, 7)).copy_from(&m.d_camera);
        h.view_mut((0, m.offset), (2, 6)).copy_from(&m.d_feature);
        let expected = &h * &s0.p * h.transpose() + DMatrix::identity(2, 2) * 0.5;
        assert!((DMatrix::from_column_slice(2, 2, blocks[i].as_slice()) - expected).norm() < 1e-12);
    }
    let mut a = s0.clone();
    let mut b = s0.clone();
    update(&mut a, &ms, 0.5, &mut ws, true).unwrap();
    update(&mut b, &ms, 0.5, &mut Workspace::default(), false).unwrap();
    assert_eq!(a.x, b.x);
}

#[test]
fn the_joint_test_of_a_subset_is_the_dense_one() {
    let s0 = state(6);
    let ms: Vec<Measurement> = (0..6)
        .map(|i| {
            let kind = if i % 2 == 1 { Parametrization::Xyz } else { Parametrization::InverseDepth };
            let mut m = measurement(i, 13 + 6 * i as usize, kind, 0.7 + i as f64);
            m.extra_noise = Matrix2::new(0.2, 0.05, 0.05, 0.1) * f64::from(i);
            m
        })
        .collect();
    let mut ws = Workspace::default();
    innovation_covariances(&s0, &ms, 0.5, &mut ws);
    let subset = [1, 2, 4];
    let picked: Vec<Measurement> = subset.iter().map(|&i| ms[i]).collect();
    let var = 0.5;
    // The dense NIS with each measurement's extra noise on its block.
    let n = s0.dim();
    let k = 2 * picked.len();
    let mut h = DMatrix::zeros(k, n);
    let mut nu = DVector::zeros(k);
    let mut r = DMatrix::identity(k, k) * var;
    for (i, m) in picked.iter().enumerate() {
        h.view_mut((2 * i, 0), (2, 7)).copy_from(&m.d_camera);
        h.view_mut((2 * i, m.offset), (2, m.dim())).copy_from(&m.d_feature.columns(0, m.dim()));
        nu.rows_mut(2 * i, 2).copy_from(&m.innovation());
        let block = r.view((2 * i, 2 * i), (2, 2)) + m.extra_noise;
        r.view_mut((2 * i, 2 * i), (2, 2)).copy_from(&block);
    }
    let s_mat = &h * &s0.p * h.transpose() + &r;
    let expected = (nu.transpose() * s_mat.clone().try_inverse().unwrap() * &nu)[0];
    let got = joint_test(&mut ws, n, &ms, &subset, var).unwrap();
    assert!((got.nis - expected).abs() < 1e-9 * expected, "joint NIS {} vs {expected}", got.nis);
    // Leave-one-out, the long way: update the state with all the others (dense EKF), then
    // the NIS of the one left out against that state.
    let loo = (0..picked.len())
        .map(|i| {
            let others: Vec<usize> = (0..k).filter(|&r| r / 2 != i).collect();
            let mine = [2 * i, 2 * i + 1];
            let h_o = h.select_rows(&others);
            let s_o = &h_o * &s0.p * h_o.transpose() + r.select_rows(&others).select_columns(&others);
            let gain = &s0.p * h_o.transpose() * s_o.try_inverse().unwrap();
            let p_o = &s0.p - &gain * &h_o * &s0.p;
            let dx = &gain * nu.select_rows(&others);
            let h_i = h.select_rows(&mine);
            let nu_i = nu.select_rows(&mine) - &h_i * dx;
            let s_i = &h_i * &p_o * h_i.transpose() + r.select_rows(&mine).select_columns(&mine);
            (nu_i.transpose() * s_i.try_inverse().unwrap() * &nu_i)[0]
        })
        .fold(0.0, f64::max);
    assert!(loo > 0.1, "the test must see something: {loo}");
    assert!((got.max_leave_one_out - loo).abs() < 1e-9 * loo, "leave-one-out {} vs {loo}", got.max_leave_one_out);
    assert_eq!(joint_test(&mut ws, n, &ms, &subset, -1e6), None, "an indefinite S");
}

#[test]
fn one_mismatch_among_many_fails_the_leave_one_out_part_not_the_joint_nis() {
    let s0 = state(20);
    let mut ms: Vec<Measurement> =
        (0..20).map(|i| measurement(i, 13 + 6 * i as usize, Parametrization::InverseDepth, 0.3 + i as f64)).collect();
    for m in &mut ms {
        m.z = m.h; // every innovation zero…
    }
    let mut ws = Workspace::default();
    let all: Vec<usize> = (0..20).collect();
    innovation_covariances(&s0, &ms, 0.5, &mut ws);
    let clean = joint_test(&mut ws, s0.dim(), &ms, &all, 0.5).unwrap();
    assert_eq!((clean.nis, clean.max_leave_one_out), (0.0, 0.0));
    assert!(clean.passes(0.99, 20));
    // …but one, shifted until its NIS is 30: with the others at zero its leave-one-out NIS is
    // the joint NIS, under the 40-dof quantile (63.7) and over the Bonferroni bound (15.2).
    let one = {
        let mut shifted = ms.clone();
        shifted[7].z += Vector2::new(1.0, 0.5);
        let t = joint_test(&mut ws, s0.dim(), &shifted, &all, 0.5).unwrap();
        let k = (30.0 / t.nis).sqrt();
        shifted[7].z = ms[7].h + Vector2::new(1.0, 0.5) * k;
        joint_test(&mut ws, s0.dim(), &shifted, &all, 0.5).unwrap()
    };
    assert!((one.nis - 30.0).abs() < 1e-9 && (one.max_leave_one_out - 30.0).abs() < 1e-9, "{one:?}");
    assert!(one.nis <= crate::metrics::chi2::chi2_quantile(0.99, 40.0), "the joint NIS alone lets it in");
    assert!(!one.passes(0.99, 20), "the leave-one-out part does not");
}

#[test]
fn an_indefinite_s_is_an_error_and_leaves_the_state_alone() {
    let mut s = state(2);
    let before = s.clone();
    let ms = [measurement(0, 13, Parametrization::InverseDepth, 0.4)];
    assert_eq!(
        update(&mut s, &ms, -1e6, &mut Workspace::default(), false),
        Err(UpdateError::InnovationNotPositiveDefinite)
    );
    assert_eq!(s.x, before.x);
    assert_eq!(s.p, before.p);
}

#[test]
fn the_iterated_update_converges_to_the_map_estimate() {
    // A camera looking at two inverse-depth features, a prior far from the truth, and
    // measurements of the truth: at convergence the MAP cost
    // (x − x₀)ᵀ P⁻¹ (x − x₀) + |z − h(x)|² / σ² has zero gradient, P⁻¹(x − x₀) = Hᵀ(z − h(x))/σ².
    use crate::ekf::inverse_depth::from_xyz;
    use crate::ekf::measurement::predict;
    use crate::geometry::Camera;
    let cam = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
    let truth_points = [Vector3::new(0.3, -0.2, 3.0), Vector3::new(-0.5, 0.4, 2.0)];
    let anchor = Vector3::new(-0.1, 0.0, 0.0);
    let mut s = state(2);
    s.x.fill(0.0);
    s.x[3] = 1.0; // identity rotation
    let r_true = Vector3::new(0.05, 0.0, 0.0);
    for (i, p) in truth_points.iter().enumerate() {
        let mut y = from_xyz(&anchor, p);
        y[5] = 0.1; // prior inverse depth far from the truth (≈ 0.3 and 0.5)
        s.x.rows_mut(13 + 6 * i, 6).copy_from(&y);
    }
    let mut p0 = DMatrix::identity(s.dim(), s.dim()) * 1e-4;
    for i in 0..2 {
        p0[(13 + 6 * i + 5, 13 + 6 * i + 5)] = 0.25;
    }
    p0[(0, 0)] = 1e-2;
    s.p = p0.clone();
    let z: Vec<Vector2<f64>> = truth_points.iter().map(|p| cam.project(&(p - r_true)).unwrap()).collect();
    let measure = |x: &DVector<f64>| -> Vec<Measurement> {
        let r = Vector3::new(x[0], x[1], x[2]);
        let q = Quat::new(x[3], x[4], x[5], x[6]);
        (0..2)
            .map(|i| {
                let off = 13 + 6 * i;
                let pr = predict(&cam, Parametrization::InverseDepth, &x.as_slice()[off..off + 6], &r, q).unwrap();
                Measurement {
                    feature_id: i as u32,
                    offset: off,
                    kind: Parametrization::InverseDepth,
                    z: z[i],
                    h: pr.pixel,
                    d_camera: pr.d_camera,
                    d_feature: pr.d_feature,
                    extra_noise: Matrix2::zeros(),
                }
            })
            .collect()
    };
    let x0 = s.x.clone();
    let ms = measure(&x0);
    let var = 0.01;
    let mut relin = |x: &DVector<f64>| Some(measure(x));
    iterated_update(&mut s, &ms, var, &mut Workspace::default(), false, 50, &mut relin).unwrap();
    let at = measure(&s.x);
    let mut h = DMatrix::zeros(4, s.dim());
    let mut nu = DVector::zeros(4);
    for (i, m) in at.iter().enumerate() {
        h.view_mut((2 * i, 0), (2, 7)).copy_from(&m.d_camera);
        h.view_mut((2 * i, m.offset), (2, 6)).copy_from(&m.d_feature);
        nu.rows_mut(2 * i, 2).copy_from(&m.innovation());
    }
    let prior_term = p0.clone().try_inverse().unwrap() * (&s.x - &x0);
    let data_term = h.transpose() * nu / var;
    let gradient = &prior_term - &data_term;
    assert!(gradient.norm() < 1e-6 * data_term.norm().max(1.0), "gradient {} vs {}", gradient.norm(), data_term.norm());
    // One EKF step alone is not at the optimum here: the problem is strongly nonlinear.
    let mut single = s.clone();
    single.x = x0.clone();
    single.p = p0.clone();
    update(&mut single, &ms, var, &mut Workspace::default(), false).unwrap();
    assert!((&single.x - &s.x).norm() > 1e-3);
}

#[test]
fn mahalanobis_of_a_known_case() {
    let s = Matrix2::new(4.0, 0.0, 0.0, 1.0);
    assert_eq!(mahalanobis(&Vector2::new(2.0, 1.0), &s), Some(2.0));
    assert_eq!(mahalanobis(&Vector2::new(1.0, 1.0), &Matrix2::new(1.0, 2.0, 2.0, 1.0)), None);
}
