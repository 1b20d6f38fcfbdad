use super::*;

fn line(frame: u32, measured: usize, rejected: usize) -> FrameReport {
    FrameReport {
        features_in_state: 10,
        measured,
        rejected,
        rejected_by_gate: rejected,
        nis_dof: 2 * measured,
        ..FrameReport::blank(frame)
    }
}

#[test]
fn blind_stretches_are_named_with_their_frames() {
    let mut run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
    run[0].measured = 0; // the first frame only initialises: not blind
    for f in &mut run[10..13] {
        f.measured = 0;
        f.rejected = 21;
    }
    run[20].measured = 0;
    run[20].rejected = 0;
    let h = assess(&run, Some(1.0), None);
    assert_eq!(h.blind_frames, 4);
    assert!(!h.trusted);
    assert_eq!(h.warnings.len(), 2, "{:?}", h.warnings);
    assert_eq!(h.warnings[0].frames, [10, 12]);
    assert!(
        h.warnings[0].message.starts_with("frames 10–12: no measurement passed the gate"),
        "{}",
        h.warnings[0].message
    );
    assert!(h.warnings[1].message.starts_with("frame 20: no feature of the state was observed"));
}

#[test]
fn a_healthy_run_is_trusted_and_run_wide_problems_are_warned() {
    let run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
    let h = assess(&run, Some(1.1), None);
    assert!(h.trusted && h.warnings.is_empty(), "{h:?}");
    assert!((h.rejected_share.unwrap() - 30.0 / 630.0).abs() < 1e-12);
    let h = assess(&run, Some(4.0), Some("frame 29: the filter diverged"));
    let kinds: Vec<WarningKind> = h.warnings.iter().map(|w| w.kind).collect();
    assert_eq!(kinds, vec![WarningKind::Inconsistent, WarningKind::Failed]);
    let noisy: Vec<FrameReport> = (0..30).map(|f| line(f, 10, 10)).collect();
    assert_eq!(assess(&noisy, None, None).warnings[0].kind, WarningKind::Rejections);
}

#[test]
fn a_window_of_large_innovations_and_rejections_fails_the_run() {
    // 20 measured a frame (40 dof), NIS/dof 1: consistent.
    let consistent = |f| FrameReport { nis: Some(40.0), ..line(f, 20, 2) };
    let mut run: Vec<FrameReport> = (0..100).map(consistent).collect();
    assert!(worst_window(&run).is_none());
    assert!(assess(&run, Some(1.0), None).trusted);
    // Frames 40–69: NIS/dof 1.2 (bound over 30 · 40 dof: 1 + 3.72 √(2/1200) = 1.152) with a
    // third rejected.
    for f in &mut run[40..70] {
        f.nis = Some(48.0);
        f.rejected = 10;
    }
    let w = worst_window(&run).expect("the window fails");
    assert_eq!(w.frames, [40, 69]);
    assert_eq!(w.dof, 1200);
    assert!((w.nis_per_dof - 1.2).abs() < 1e-12 && (w.bound - (1.0 + 3.72 * (2.0f64 / 1200.0).sqrt())).abs() < 1e-12);
    assert!((w.rejected_share - 1.0 / 3.0).abs() < 1e-12);
    let h = assess(&run, Some(1.05), None);
    assert!(!h.trusted);
    assert_eq!((h.warnings[0].kind, h.warnings[0].frames), (WarningKind::Lost, [40, 69]));
    assert!(h.warnings[0].message.starts_with("frames 40–69: the innovations are larger"), "{}", h.warnings[0].message);
    // The same innovations with few rejections, or the rejections with consistent
    // innovations, pass: each alone is what a healthy run shows now and then.
    for f in &mut run[40..70] {
        f.rejected = 5;
    }
    assert!(worst_window(&run).is_none());
    for f in &mut run[40..70] {
        f.rejected = 10;
        f.nis = Some(44.0);
    }
    assert!(worst_window(&run).is_none(), "1.1 is inside the bound");
}

#[test]
fn a_window_of_far_too_large_innovations_fails_the_run_without_rejections() {
    let consistent = |f| FrameReport { nis: Some(40.0), ..line(f, 20, 0) };
    let mut run: Vec<FrameReport> = (0..100).map(consistent).collect();
    // Frames 10–39: NIS/dof 1.35 over 1200 dof, 8.6 standard deviations (√(2/1200) = 0.041)
    // above 1: past the lost test's bound, but nothing rejected, and under ten.
    for f in &mut run[10..40] {
        f.nis = Some(54.0);
    }
    assert!(overconfident_window(&run).is_none() && worst_window(&run).is_none());
    assert!(assess(&run, Some(1.05), None).trusted);
    // NIS/dof 1.5: 12.2 standard deviations.
    for f in &mut run[10..40] {
        f.nis = Some(60.0);
    }
    let w = overconfident_window(&run).expect("the window fails");
    assert_eq!((w.frames, w.dof), ([10, 39], 1200));
    assert!((w.bound - (1.0 + 10.0 * (2.0f64 / 1200.0).sqrt())).abs() < 1e-12 && w.rejected_share == 0.0);
    let h = assess(&run, Some(1.05), None);
    assert!(!h.trusted);
    assert_eq!((h.warnings.len(), h.warnings[0].kind, h.warnings[0].frames), (1, WarningKind::Overconfident, [10, 39]));
    assert!(
        h.warnings[0].message.starts_with("frames 10–39: the innovations are far larger than the filter's covariance allows (NIS/dof 1.50 over 1200 dof, above 1.41: 12 standard deviations"),
        "{}",
        h.warnings[0].message
    );
    // With a third rejected the window is lost, which says it all: one warning, not two.
    for f in &mut run[10..40] {
        f.rejected = 10;
    }
    let h = assess(&run, Some(1.05), None);
    let kinds: Vec<(WarningKind, [u32; 2])> = h.warnings.iter().map(|w| (w.kind, w.frames)).collect();
    assert_eq!(kinds, vec![(WarningKind::Lost, [10, 39])]);
    // With 100 measured a frame (6000 dof a window) ten standard deviations are 1.18, and the
    // bound is the ratio's: NIS/dof 1.3 (16 standard deviations) passes, 1.45 fails.
    let mut run: Vec<FrameReport> = (0..100).map(|f| FrameReport { nis: Some(200.0), ..line(f, 100, 0) }).collect();
    for f in &mut run[50..80] {
        f.nis = Some(260.0);
    }
    assert!(overconfident_window(&run).is_none() && assess(&run, Some(1.05), None).trusted);
    for f in &mut run[50..80] {
        f.nis = Some(290.0);
    }
    let w = overconfident_window(&run).expect("the window fails");
    assert_eq!((w.frames, w.dof, w.bound), ([50, 79], 6000, NIS_OVERCONFIDENT_RATIO));
    assert!(!assess(&run, Some(1.05), None).trusted);
}

#[test]
fn a_full_state_is_said_with_its_frames_and_does_not_spoil_the_trust() {
    let mut run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
    for f in &mut run[12..20] {
        f.features_in_state = crate::spec::filter::MAX_STATE_FEATURES;
    }
    let h = assess(&run, Some(1.0), None);
    assert!(h.trusted, "{h:?}");
    assert_eq!((h.warnings.len(), h.warnings[0].kind, h.warnings[0].frames), (2, WarningKind::StateLimit, [12, 19]));
    // 6013² · 40 operations a step: slow too.
    assert_eq!((h.warnings[1].kind, h.warnings[1].frames), (WarningKind::SlowSteps, [12, 19]));
    assert!(h.warnings[0].message.starts_with("frames 12–19: the state held its limit of 1000 features"));
}

#[test]
fn the_step_cost_is_n_squared_m_and_over_budget_steps_are_said() {
    // n = 613 (100 inverse-depth features), 50 measured: 613 · 614 · 100.
    assert_eq!(estimated_step_flops(100, 50), 613.0 * 614.0 * 100.0);
    assert!(estimated_step_flops(100, 50) < STEP_FLOP_BUDGET, "the default cap is within the budget");
    assert!(estimated_step_flops(200, 60) < STEP_FLOP_BUDGET);
    let mut run: Vec<FrameReport> = (0..30).map(|f| line(f, 20, 1)).collect();
    assert!(assess(&run, Some(1.0), None).warnings.is_empty(), "20 features, 20 measured");
    for (i, f) in run[10..16].iter_mut().enumerate() {
        f.features_in_state = 400 + 50 * i;
        f.measured = 300;
    }
    // Within the budget just below it: 13 + 6·191 = 1159, 1159 · 1160 · 2 · 74 ≈ 1.99·10⁸.
    run[20].features_in_state = 191;
    run[20].measured = 74;
    assert!(estimated_step_flops(191, 74) < STEP_FLOP_BUDGET && estimated_step_flops(191, 75) > STEP_FLOP_BUDGET);
    let h = assess(&run, Some(1.0), None);
    assert!(h.trusted, "{h:?}");
    assert_eq!((h.warnings.len(), h.warnings[0].kind, h.warnings[0].frames), (1, WarningKind::SlowSteps, [10, 15]));
    let m = &h.warnings[0].message;
    assert!(m.starts_with("frames 10–15: 6 steps cost more than 2e8 operations each (up to 9.2e9 at frame 15, 650 features in the state, 300 measured"), "{m}");
    run[21].features_in_state = 191;
    run[21].measured = 75;
    assert_eq!(assess(&run, Some(1.0), None).warnings[0].frames, [10, 21], "one more over the budget");
}
