//! Tests of [`super::tune`] on the simulated room.

use super::*;
use crate::scene::{Scene, simulate};

/// The room scene without its `"filter"` section (so the filter's defaults), pixel noise σ.
fn room(pixel_std: f64) -> (Tracks, Config) {
    let mut scene: serde_json::Value = serde_json::from_str(crate::scene::builtin_scene("room").unwrap()).unwrap();
    scene.as_object_mut().unwrap().remove("filter");
    scene["noise"]["pixel_std"] = pixel_std.into();
    let text = scene.to_string();
    let sim = simulate(&Scene::from_json(&text).unwrap());
    (sim.tracks, Config::from_json(&text).unwrap())
}

#[test]
fn the_expected_nis_is_the_mean_of_a_truncated_chi2() {
    assert_eq!(expected_nis_per_dof(None), 1.0);
    // 95 % gate: E[χ²₂ | χ²₂ < 5.9915] / 2 = 1 − 2.996 · 0.05 / 0.95.
    let e = expected_nis_per_dof(Some(5.9915));
    assert!((e - (1.0 - 2.99575 * 0.05 / 0.95)).abs() < 1e-4, "{e}");
    assert!(expected_nis_per_dof(Some(1e3)) > 0.999999);
}

#[test]
fn the_suggested_pixel_noise_is_near_the_simulated_one_and_the_search_is_deterministic() {
    let (tracks, config) = room(2.0);
    // A coarser grid over 60 frames keeps the test short.
    let options = TuneOptions {
        accel_stds: vec![2.0, 8.0, 32.0],
        pixel_stds: vec![1.414, 2.0, 2.828],
        max_frames: Some(60),
        ..TuneOptions::default()
    };
    let mut calls = Vec::new();
    let t = tune(&tracks, &config, &options, &mut |d, n| calls.push((d, n))).unwrap();
    let c = t.choice();
    assert!(t.admissible(), "{:#?}", t.candidates);
    assert!(
        (c.pixel_std / 2.0).ln().abs() <= 1.5f64.ln() + 1e-9,
        "pixel_std {} for σ = 2 px: {:#?}",
        c.pixel_std,
        t.candidates
    );
    // 1.4 px is too small for 2 px noise: too many rejected, or NIS/dof far above 1.
    let small_px = t.candidates.iter().find(|c| c.stage == 1 && c.pixel_std == 1.414).unwrap();
    assert!(!small_px.admissible || small_px.score.unwrap() > c.score.unwrap() + 0.3, "{small_px:?}");
    // Only the noises change; every candidate ran 60 frames; progress reaches its total.
    assert_eq!(
        FilterConfig { linear_accel_std: 8.0, angular_accel_std: 8.0, pixel_std: 1.0, ..t.filter.clone() },
        config.filter
    );
    assert_eq!((t.filter.linear_accel_std, t.filter.pixel_std), (c.accel_std, c.pixel_std));
    assert!(t.candidates.iter().all(|c| c.frames == 60));
    assert_eq!(calls.last(), Some(&(t.candidates.len(), t.candidates.len())));
    assert!(t.candidates.len() < 2 * options.pixel_stds.len() + options.accel_stds.len(), "repeats are not run again");

    let small = TuneOptions { accel_stds: vec![4.0, 8.0], pixel_stds: vec![1.0, 2.0], max_frames: Some(30), ..options };
    let a = tune(&tracks, &config, &small, &mut |_, _| {}).unwrap();
    let b = tune(&tracks, &config, &small, &mut |_, _| {}).unwrap();
    assert_eq!(a, b);
}

#[test]
fn tracks_without_observations_are_an_error() {
    let (_, config) = room(1.0);
    let e = tune(&Tracks::default(), &config, &TuneOptions::default(), &mut |_, _| {}).unwrap_err();
    assert_eq!(e, RunError::NoObservations);
}

/// A candidate of stage 2 with the given σ_a, score and admissibility.
fn candidate(accel_std: f64, score: f64, admissible: bool) -> Candidate {
    Candidate {
        stage: 2,
        accel_std,
        pixel_std: 1.0,
        frames: 100,
        mean_nis: Some(0.843 * score.exp()),
        rejected_share: 0.05,
        blind_frames: 0,
        lost_frames: usize::from(!admissible),
        reprojection_rms: Some(1.0),
        error: None,
        admissible,
        score: Some(score),
    }
}

#[test]
fn the_process_noise_stays_the_configs_unless_the_innovations_ask_for_another() {
    let (_, config) = room(1.0);
    let (tracks, options) = (Tracks::default(), TuneOptions::default());
    let pick = |cands: Vec<Candidate>, a0: f64| {
        let mut progress = |_: usize, _: usize| {};
        let search = Search {
            tracks: &tracks,
            config: &config,
            options: &options,
            first: 0,
            expected: 0.843,
            total: cands.len(),
            candidates: cands,
            progress: &mut progress,
        };
        let all: Vec<usize> = (0..search.candidates.len()).collect();
        search.candidates[search.pick_accel(&all, &[a0, 8.0])].accel_std
    };
    // 4 and 8 tie (within 0.1): the config's 8 is kept, not the smaller 4.
    let tied = || vec![candidate(2.0, 0.5, false), candidate(4.0, 0.02, true), candidate(8.0, 0.08, true)];
    assert_eq!(pick(tied(), 8.0), 8.0);
    // A config value outside the tie (or not admissible) gives way to the default's (8), then
    // to the smallest tied one.
    assert_eq!(pick(tied(), 2.0), 8.0);
    let spread = vec![candidate(2.0, 0.01, false), candidate(4.0, 0.02, true), candidate(16.0, 0.05, true)];
    assert_eq!(pick(spread, 2.0), 4.0);
    assert_eq!(pick(vec![candidate(4.0, 0.02, true), candidate(8.0, 0.3, true)], 8.0), 4.0);
    assert_eq!(pick(vec![candidate(8.0, 0.01, false), candidate(16.0, 0.05, true)], 8.0), 16.0);
}
