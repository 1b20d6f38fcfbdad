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

/// Tracks `frames` frames in which the texture zooms in by `zoom` and turns by `turn_deg` a frame
/// about the image's centre, and returns each track's errors against where its corner truly went,
/// at the last frame, for tracks that lived at least `min_age` frames.
fn zoom_errors(config: TrackerConfig, frames: u32, zoom: f64, turn_deg: f64, min_age: u32) -> (Vec<f64>, TrackerStats) {
    let b = blobs(7);
    let (cx, cy) = (f64::from(W) / 2.0, f64::from(H) / 2.0);
    // Frame k: the texture scaled by s_k and turned by θ_k about the centre; pixel p shows the
    // texture at c + R(−θ_k) (p − c) / s_k.
    let pose = |k: u32| (zoom.powi(k as i32), (turn_deg * f64::from(k)).to_radians());
    let mut t = Tracker::new(config, W, H, None).unwrap();
    let mut first: std::collections::BTreeMap<u32, (u32, f64, f64)> = Default::default();
    let mut last = Vec::new();
    for k in 0..frames {
        let (s, th) = pose(k);
        let (c, sn) = (libm::cos(th), libm::sin(th));
        let frame = render(&b, |x, y| {
            let (x, y) = (x - cx, y - cy);
            (cx + (c * x + sn * y) / s, cy + (-sn * x + c * y) / s)
        });
        last = t.track(&frame).unwrap().to_vec();
        for o in &last {
            first.entry(o.feature).or_insert((k, o.u, o.v));
        }
    }
    let (s1, th1) = pose(frames - 1);
    let errors = last
        .iter()
        .filter_map(|o| {
            let &(k0, u0, v0) = &first[&o.feature];
            (frames - 1 - k0 >= min_age).then(|| {
                // The texture point seen at (u0, v0) in frame k0, and where frame k1 shows it.
                let (s0, th0) = pose(k0);
                let (x, y) = (u0 - cx, v0 - cy);
                let (qx, qy) =
                    ((libm::cos(th0) * x + libm::sin(th0) * y) / s0, (-libm::sin(th0) * x + libm::cos(th0) * y) / s0);
                let (eu, ev) = (
                    cx + s1 * (libm::cos(th1) * qx - libm::sin(th1) * qy),
                    cy + s1 * (libm::sin(th1) * qx + libm::cos(th1) * qy),
                );
                ((o.u - eu).powi(2) + (o.v - ev).powi(2)).sqrt()
            })
        })
        .collect::<Vec<f64>>();
    (errors, t.stats())
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

#[test]
fn the_affine_check_keeps_tracks_on_their_corners_while_the_image_zooms_and_turns() {
    // 2 % closer and 0.5° of roll a frame, 24 frames: the patches grow by 1.6 and turn by 11.5°.
    // Measured: frame to frame the tracks of 20 frames and more are 1.69 px off their corners
    // (median), aligned 0.017 px.
    let frame_to_frame = TrackerConfig { affine_dissimilarity: None, ..TrackerConfig::default() };
    let affine = TrackerConfig { affine_dissimilarity: Some(0.5), ..TrackerConfig::default() };
    let (drifting, _) = zoom_errors(frame_to_frame, 24, 1.02, 0.5, 20);
    let (aligned, stats) = zoom_errors(affine, 24, 1.02, 0.5, 20);
    assert!(drifting.len() >= 20 && aligned.len() >= 20, "{} and {} old tracks", drifting.len(), aligned.len());
    let (d, a) = (median(drifting), median(aligned.clone()));
    assert!(a < 0.05, "aligned: median error {a} px after 20 frames ({stats:?})");
    assert!(d > 4.0 * a, "frame to frame {d} px, aligned {a} px");
}

#[test]
fn a_template_aligns_to_a_scaled_turned_and_brightened_patch() {
    // The patch about (150, 110), seen again 10 % larger, turned by 3°, centred at (153.4, 108.7),
    // at 80 % of the contrast and 30 grey levels brighter; the search starts 0.7 px off.
    let b = blobs(10);
    let first = render(&b, |x, y| (x, y));
    let (s, th) = (1.1, 3f64.to_radians());
    let (c0, c1) = ((150.0, 110.0), (153.4, 108.7));
    let second: Vec<u8> = render(&b, |x, y| {
        let (x, y) = (x - c1.0, y - c1.1);
        (c0.0 + (th.cos() * x + th.sin() * y) / s, c0.1 + (-th.sin() * x + th.cos() * y) / s)
    })
    .iter()
    .map(|&v| (0.8 * f64::from(v) + 30.0).round() as u8)
    .collect();
    let image = |v: Vec<u8>| GrayImage::from_raw(W, H, v).unwrap();
    let mut template = affine::Template::new(&image(first), (150.0, 110.0), 10).unwrap();
    let guess = ((c1.0 + 0.7) as f32, (c1.1 - 0.4) as f32);
    let affine::Alignment::Aligned { pos, dissimilarity } = template.align(&image(second), guess) else {
        panic!("not aligned");
    };
    let error = (f64::from(pos.0) - c1.0).hypot(f64::from(pos.1) - c1.1);
    // Measured 0.027 px: the patch re-quantised at 80 % of its contrast, and the alignment stopping
    // once a step is under 0.02 px.
    assert!(error < 0.03, "centre {pos:?}, {error} px off");
    assert!(dissimilarity < 0.05, "dissimilarity {dissimilarity}");
    let a = template.linear();
    let expected = [s * th.cos(), -s * th.sin(), s * th.sin(), s * th.cos()];
    assert!(a.iter().zip(expected).all(|(a, e)| (a - e).abs() < 0.01), "linear part {a:?}, expected {expected:?}");
}

/// A frame of value noise: seeded grey levels on a lattice `cell` pixels apart, bilinear between.
fn noise_frame(seed: u64, cell: f64) -> Vec<u8> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (cols, rows) = ((f64::from(W) / cell) as usize + 2, (f64::from(H) / cell) as usize + 2);
    let lattice: Vec<f64> = (0..cols * rows).map(|_| f64::from(rng.next_u32() % 256)).collect();
    let mut out = Vec::with_capacity((W * H) as usize);
    for y in 0..H {
        for x in 0..W {
            let (fx, fy) = (f64::from(x) / cell, f64::from(y) / cell);
            let (i, j) = (fx as usize, fy as usize);
            let (ax, ay) = (fx - i as f64, fy - j as f64);
            let at = |i: usize, j: usize| lattice[j * cols + i];
            let top = at(i, j) + ax * (at(i + 1, j) - at(i, j));
            let bottom = at(i, j + 1) + ax * (at(i + 1, j + 1) - at(i, j + 1));
            out.push(libm::round(top + ay * (bottom - top)) as u8);
        }
    }
    out
}

#[test]
fn the_affine_check_drops_a_track_whose_patch_changed() {
    // The right half of the frame replaced by other texture: the forward-backward check (here
    // disabled) is all that stops Lucas-Kanade from following some of those tracks onto whatever
    // corner is near, but none of them looks like its first appearance.
    let config = TrackerConfig { affine_dissimilarity: Some(0.5), fb_threshold: 1000.0, ..TrackerConfig::default() };
    let mut t = Tracker::new(config, W, H, None).unwrap();
    let first = noise_frame(8, 3.0);
    let before: Vec<Observation> = t.track(&first).unwrap().to_vec();
    let other = noise_frame(9, 3.0);
    let mut frame = first.clone();
    for y in 0..H as usize {
        for x in (W as usize / 2)..W as usize {
            frame[y * W as usize + x] = other[y * W as usize + x];
        }
    }
    let after: Vec<Observation> = t.track(&frame).unwrap().to_vec();
    let old = |o: &&Observation| before.iter().any(|b| b.feature == o.feature);
    let half = f64::from(W) / 2.0;
    let right = after.iter().filter(old).filter(|o| o.u > half + 15.0).count();
    // Far enough from the edit that the pyramid's coarsest level (8 px a pixel) does not see it.
    let left = after.iter().filter(old).filter(|o| o.u < half - 40.0).count();
    let left_before = before.iter().filter(|o| o.u < half - 40.0).count();
    assert_eq!(right, 0, "{:?}", t.stats());
    assert!(left_before > 20 && left == left_before, "{left} of {left_before} kept on the left: {:?}", t.stats());
    assert!(t.stats().lost_dissimilar > 10, "{:?}", t.stats());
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
    let live = |id, pos| Live { id, pos, template: None };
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
            (Live { id: i as u32, pos: image(p + Vector2::new(6.0, 0.0)), template: None }, image(p))
        })
        .collect();
    let p = Vector2::new(500.0, 300.0);
    kept.push((Live { id: 7, pos: image(p + Vector2::new(6.0, 3.0)), template: None }, image(p)));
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

#[test]
fn points_added_to_the_last_frame_are_followed_with_their_templates() {
    // Nothing before the first frame; then points of frame 0 (one outside it) followed into a
    // shifted frame 1 and a frame 2 shifted again, their templates made from frame 0.
    let b = blobs(11);
    let (dx, dy) = (1.37, -0.62);
    let mut t = Tracker::new(TrackerConfig::default(), W, H, None).unwrap();
    assert_eq!(t.add_points(&[(10.0, 10.0)]), vec![None]);
    t.track(&render(&b, |x, y| (x, y))).unwrap();
    let starts: Vec<(f32, f32)> =
        t.observations().iter().take(5).map(|o| (o.u as f32 + 0.3, o.v as f32 - 0.2)).collect();
    let mut points = starts.clone();
    points.push((-1.0, 5.0));
    let ids = t.add_points(&points);
    assert!(ids[..5].iter().all(Option::is_some) && ids[5].is_none(), "{ids:?}");
    assert!(t.live.iter().filter(|l| ids.contains(&Some(l.id))).all(|l| l.template.is_some()));
    for k in 1..=2 {
        let k = f64::from(k);
        let obs = t.track(&render(&b, |x, y| (x - k * dx, y - k * dy))).unwrap().to_vec();
        for (id, start) in ids[..5].iter().zip(&starts) {
            let o = obs.iter().find(|o| Some(o.feature) == *id).expect("followed");
            let e = (o.u - f64::from(start.0) - k * dx).hypot(o.v - f64::from(start.1) - k * dy);
            assert!(e < 0.05, "frame {k}: track {id:?} {e} px off");
        }
    }
}
