//! The tracker on synthetic frames whose motion is known exactly: each frame is rendered from the
//! same smooth texture (seeded Gaussian blobs) at a sub-pixel shift or a rotation, so the true
//! position of every corner in the next frame is known.

use super::*;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

const W: u32 = 320;
const H: u32 = 240;

/// Seeded blobs `(x, y, σ, amplitude)`.
fn blobs(seed: u64) -> Vec<(f64, f64, f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut unit = || (rng.next_u32() as f64) / (u32::MAX as f64);
    (0..400)
        .map(|_| {
            let sign = if unit() < 0.5 { -1.0 } else { 1.0 };
            (unit() * 360.0 - 20.0, unit() * 280.0 - 20.0, 2.0 + 3.0 * unit(), sign * (30.0 + 50.0 * unit()))
        })
        .collect()
}

/// The frame whose pixel `(x, y)` shows the texture at `map(x, y)`.
fn render(blobs: &[(f64, f64, f64, f64)], map: impl Fn(f64, f64) -> (f64, f64)) -> Vec<u8> {
    let mut out = Vec::with_capacity((W * H) as usize);
    for y in 0..H {
        for x in 0..W {
            let (sx, sy) = map(f64::from(x), f64::from(y));
            let mut value = 128.0;
            for &(bx, by, s, a) in blobs {
                let d2 = (sx - bx) * (sx - bx) + (sy - by) * (sy - by);
                if d2 < 25.0 * s * s {
                    value += a * libm::exp(-d2 / (2.0 * s * s));
                }
            }
            out.push(libm::round(value.clamp(0.0, 255.0)) as u8);
        }
    }
    out
}

/// Tracks frame 0 then frame 1 and returns, per track seen in both, (start, end).
fn track_pair(first: &[u8], second: &[u8]) -> Vec<((f64, f64), (f64, f64))> {
    let mut t = Tracker::new(TrackerConfig::default(), W, H, None).unwrap();
    let a: Vec<Observation> = t.track(first).unwrap().to_vec();
    let b: Vec<Observation> = t.track(second).unwrap().to_vec();
    b.iter().filter_map(|o| a.iter().find(|p| p.feature == o.feature).map(|p| ((p.u, p.v), (o.u, o.v)))).collect()
}

#[test]
fn a_sub_pixel_shift_is_recovered_within_five_hundredths_of_a_pixel() {
    let b = blobs(1);
    let (dx, dy) = (1.37, -0.62);
    let first = render(&b, |x, y| (x, y));
    // The texture moves by (dx, dy): the second frame shows at x what the first showed at x − d.
    let second = render(&b, |x, y| (x - dx, y - dy));
    let pairs = track_pair(&first, &second);
    assert!(pairs.len() >= 50, "{} tracks followed", pairs.len());
    let mut worst: f64 = 0.0;
    for ((u0, v0), (u1, v1)) in &pairs {
        let e = ((u1 - u0 - dx).powi(2) + (v1 - v0 - dy).powi(2)).sqrt();
        worst = worst.max(e);
    }
    assert!(worst < 0.05, "worst error {worst} px over {} tracks", pairs.len());
}

#[test]
fn a_rotation_is_recovered_within_five_hundredths_of_a_pixel() {
    let b = blobs(2);
    // A window's translation is the model: a rotation turns the window as well, which biases it by
    // about θ × half a window (0.08 px at 0.5°, 0.24 px at 1.5°, measured): 0.25° (7.5°/s at
    // 30 frames/s) with a shift, up to 1.6 px of motion at the corners.
    let (c, s) = (libm::cos(0.25f64.to_radians()), libm::sin(0.25f64.to_radians()));
    let (cx, cy, tx, ty) = (160.0, 120.0, 0.83, -0.41);
    let first = render(&b, |x, y| (x, y));
    // Rotated by +0.25° about the centre, then shifted by t: pixel p of the second frame shows
    // the texture at R⁻¹ (p − t − c) + c.
    let second = render(&b, |x, y| {
        let (x, y) = (x - tx - cx, y - ty - cy);
        (cx + c * x + s * y, cy - s * x + c * y)
    });
    let pairs = track_pair(&first, &second);
    assert!(pairs.len() >= 50, "{} tracks followed", pairs.len());
    let mut errors: Vec<f64> = pairs
        .iter()
        .map(|((u0, v0), (u1, v1))| {
            let (eu, ev) = (cx + tx + c * (u0 - cx) - s * (v0 - cy), cy + ty + s * (u0 - cx) + c * (v0 - cy));
            ((u1 - eu).powi(2) + (v1 - ev).powi(2)).sqrt()
        })
        .collect();
    errors.sort_by(f64::total_cmp);
    let worst = errors[errors.len() - 1];
    assert!(worst < 0.05, "worst error {worst} px over {} tracks; median {}", errors.len(), errors[errors.len() / 2]);
}

#[test]
fn ids_never_repeat_and_the_count_stays_within_max_features() {
    let b = blobs(3);
    let config = TrackerConfig { max_features: 60, ..TrackerConfig::default() };
    let mut t = Tracker::new(config, W, H, None).unwrap();
    // A texture sliding left 6 px per frame: tracks leave on the left, new ones start on the right.
    for k in 0..25 {
        let shift = 6.0 * f64::from(k);
        let frame = render(&b, |x, y| (x + shift, y));
        let obs = t.track(&frame).unwrap();
        assert!(obs.len() <= 60 && obs.len() >= 30, "frame {k}: {} tracks", obs.len());
        assert!(obs.windows(2).all(|w| w[0].feature < w[1].feature));
    }
    let tracks = t.tracks();
    let s = tracks.stats();
    assert_eq!(s.features as u64, t.stats().started, "every started track has its own id");
    // Each id's frames are consecutive: an id lost is never given again.
    let mut by_id: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
    for o in tracks.observations() {
        by_id.entry(o.feature).or_default().push(o.frame);
    }
    assert!(by_id.values().all(|f| f.windows(2).all(|w| w[1] == w[0] + 1)));
    assert!(t.stats().started > 80, "tracks were replenished: {:?}", t.stats());
}

#[test]
fn a_new_frame_of_other_content_loses_the_tracks_and_starts_new_ones() {
    let first = render(&blobs(4), |x, y| (x, y));
    let other = render(&blobs(5), |x, y| (x, y));
    let mut t = Tracker::new(TrackerConfig::default(), W, H, None).unwrap();
    let ids0: Vec<u32> = t.track(&first).unwrap().iter().map(|o| o.feature).collect();
    let ids1: Vec<u32> = t.track(&other).unwrap().iter().map(|o| o.feature).collect();
    let survived = ids1.iter().filter(|i| ids0.contains(i)).count();
    assert!(survived * 10 < ids0.len(), "{survived} of {} survived a change of scene", ids0.len());
    let s = t.stats();
    assert!(s.lost_forward_backward + s.lost_out_or_diverged + s.lost_low_texture > 0, "{s:?}");
}

#[test]
fn the_undistorted_gate_drops_a_track_that_moves_against_the_rest() {
    let camera = Camera::pinhole(W, H, 300.0, 300.0, 160.0, 120.0);
    let live = |id, pos| Live { id, pos };
    let mut kept: Vec<(Live, (f32, f32))> =
        (0..8).map(|i| (live(i, (50.0 + 20.0 * i as f32 + 2.0, 60.0)), (50.0 + 20.0 * i as f32, 60.0))).collect();
    kept.push((live(8, (100.0, 130.0)), (100.0, 100.0)));
    gate_undistorted(&mut kept, &camera, 10.0);
    assert_eq!(kept.iter().map(|(l, _)| l.id).collect::<Vec<_>>(), (0..8).collect::<Vec<_>>());
}

#[test]
fn the_undistorted_gate_sees_through_a_radial_tangential_lens() {
    // EuRoC's cam0: the same motion in undistorted pixels, (6, 0), is 4–6 px in the image (barrel
    // distortion shrinks it towards the corners), and one track moves (6, 3) instead.
    let camera = Camera {
        width: 752,
        height: 480,
        fx: 458.654,
        fy: 457.296,
        cx: 367.215,
        cy: 248.375,
        distortion: crate::geometry::Distortion::RadialTangential {
            k1: -0.28340811,
            k2: 0.07395907,
            p1: 0.00019359,
            p2: 1.76187114e-05,
            k3: 0.0,
        },
    };
    let image = |p: Vector2<f64>| {
        let d = camera.distortion.distort(&camera.intrinsics(), &p).unwrap();
        (d.x as f32, d.y as f32)
    };
    let starts =
        [(-150.0, -90.0), (0.0, 0.0), (890.0, 560.0), (40.0, 500.0), (700.0, -60.0), (367.0, 248.0), (200.0, 100.0)];
    let mut kept: Vec<(Live, (f32, f32))> = starts
        .iter()
        .enumerate()
        .map(|(i, &(u, v))| {
            let p = Vector2::new(u, v);
            (Live { id: i as u32, pos: image(p + Vector2::new(6.0, 0.0)) }, image(p))
        })
        .collect();
    let p = Vector2::new(500.0, 300.0);
    kept.push((Live { id: 7, pos: image(p + Vector2::new(6.0, 3.0)) }, image(p)));
    let mut without_lens = kept.clone();
    gate_undistorted(&mut kept, &camera, 1.0);
    assert_eq!(kept.iter().map(|(l, _)| l.id).collect::<Vec<_>>(), (0..7).collect::<Vec<_>>());
    // In raw pixels the corners' motion looks wrong too.
    gate_undistorted(&mut without_lens, &Camera { distortion: crate::geometry::Distortion::None, ..camera }, 1.0);
    assert!(without_lens.len() < 7, "{} kept", without_lens.len());
}

#[test]
fn bad_sizes_and_lengths_are_errors() {
    let c = TrackerConfig::default();
    assert!(matches!(Tracker::new(c.clone(), 0, 10, None), Err(TrackerError::BadSize { .. })));
    assert!(matches!(Tracker::new(c.clone(), MAX_SIDE + 1, 1, None), Err(TrackerError::BadSize { .. })));
    assert!(matches!(Tracker::new(c.clone(), 8000, 8000, None), Err(TrackerError::BadSize { .. })));
    let camera = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
    assert!(Tracker::new(c.clone(), 320, 240, Some(camera)).is_err());
    let mut t = Tracker::new(c.clone(), 4, 3, None).unwrap();
    let e = t.track(&[0; 11]).unwrap_err();
    assert_eq!(e.to_string(), "frame 0: 11 bytes, but a 4×3 grayscale frame has 12");
    assert!(t.track_rgba(&[0; 12]).is_err());
    // Tiny and flat frames track nothing, without failing.
    assert!(t.track(&[7; 12]).unwrap().is_empty());
    let mut one = Tracker::new(c, 1, 1, None).unwrap();
    assert!(one.track(&[0]).unwrap().is_empty() && one.track(&[255]).unwrap().is_empty());
}

#[test]
fn rgba_frames_give_the_tracks_of_their_grey() {
    let b = blobs(6);
    let frames: Vec<Vec<u8>> = (0..3).map(|k| render(&b, |x, y| (x - 0.8 * f64::from(k), y))).collect();
    let mut gray = Tracker::new(TrackerConfig::default(), W, H, None).unwrap();
    let mut rgba = Tracker::new(TrackerConfig::default(), W, H, None).unwrap();
    for f in &frames {
        // Grey g as RGB (g, g, g): the formula's weights sum to 256, so it gives g back.
        let bytes: Vec<u8> = f.iter().flat_map(|&g| [g, g, g, 255]).collect();
        assert_eq!(gray.track(f).unwrap(), rgba.track_rgba(&bytes).unwrap());
    }
    assert_eq!(gray_from_rgb(255, 255, 255), 255);
    assert_eq!(gray_from_rgb(255, 0, 0), 77);
}
