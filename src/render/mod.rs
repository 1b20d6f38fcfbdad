//! A renderer with ground truth: the scene's camera path as grey images of textured surfaces,
//! from the scene file's `"render"` section, so that the whole pipeline (images → tracker →
//! filter) can be scored against the truth.
//!
//! ```json
//! "render": {
//!   "surfaces": [
//!     {"box": {"min": [-4, -3, 0], "max": [4, 3, 2.5]}, "texture": {"seed": 1, "cell": 0.5}},
//!     {"quad": {"corner": [1, -1, 0], "u": [0, 2, 0], "v": [0, 0, 1]}, "texture": {"seed": 2}}
//!   ],
//!   "supersampling": 2, "background": 0,
//!   "sensor_noise": {"std": 2, "seed": 7},
//!   "exposure_time": 0.5,
//!   "exposure_change": {"amplitude": 0.2, "period_s": 4}
//! }
//! ```
//!
//! - A **box** is axis-aligned; from inside (a room) its inner faces are seen, from outside its
//!   outer ones. A **quad** is the parallelogram `corner + a u + b v`, `a, b ∈ [0, 1]`, seen from
//!   both sides. The nearest surface along each ray is drawn.
//! - A **texture** is procedural: [`OCTAVES`] grids of cells, the coarsest `cell` metres (default
//!   0.5), each finer one half the size, turned and shifted by its own angle from `seed`; each cell
//!   a random grey, the octaves summed with amplitudes falling by [`PERSISTENCE`] — corners at every
//!   scale, for the tracker. A surface's texture coordinates are metres along it (a box face's two
//!   other axes from `min`, each face 100 m further along the texture than the one before; a
//!   quad's `a |u|, b |v|`).
//! - **Anti-aliasing**: `supersampling²` rays a pixel (default 2 × 2), box-filtered, and each
//!   octave faded out where a sample covers its cells (its footprint on the surface, from the
//!   distance and the angle of incidence, above a quarter of the cell): the texture is
//!   band-limited before it is sampled.
//! - The rays go through the *distorted* pixels ([`crate::geometry::Camera::unproject`]), so the
//!   images carry the camera's lens distortion, as a real camera's do.
//! - **Motion blur**: with `exposure_time` `e` (a fraction of the frame interval), each of a
//!   pixel's samples is taken at its own time in `[−e/2, e/2]` of a frame about the frame's time
//!   (stratified, in an order hashed per pixel), on the path interpolated between frames.
//! - **Exposure change**: the grey is multiplied by `1 + amplitude · sin(2π t / period_s)`.
//! - **Sensor noise**: Gaussian, `std` grey levels, from `seed` and the frame number.
//!
//! Deterministic (integer hashes and the seeded [`crate::rng::Rng`]; `libm` for the few sines), so
//! native and wasm images are the same bytes.

#[cfg(test)]
mod tests;

use crate::geometry::{Pose, interpolate_pose};
use crate::json::{SpecError, finite, non_negative, positive, vector3};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::spec::render::RenderSpec;
use nalgebra::Vector3;

/// Octaves of a procedural texture.
pub const OCTAVES: usize = 7;
/// Each octave's amplitude relative to the one before.
pub const PERSISTENCE: f64 = 0.6;
/// The largest `supersampling`.
pub const MAX_SUPERSAMPLING: u32 = 8;
/// The largest number of surfaces.
pub const MAX_SURFACES: usize = 10_000;

/// A surface's shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// An axis-aligned box.
    Box {
        /// Lower corner.
        min: Vector3<f64>,
        /// Upper corner.
        max: Vector3<f64>,
    },
    /// The parallelogram `corner + a u + b v`.
    Quad {
        /// A corner.
        corner: Vector3<f64>,
        /// The first edge.
        u: Vector3<f64>,
        /// The second edge.
        v: Vector3<f64>,
    },
}

/// One octave of a procedural texture: its grid's rotation and offset.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Octave {
    cos: f64,
    sin: f64,
    offset: [f64; 2],
}

/// A procedural texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Seed of its cells' greys.
    pub seed: u64,
    /// The coarsest cells' side, metres.
    pub cell: f64,
    /// Contrast, 0–1.
    pub contrast: f64,
    octaves: [Octave; OCTAVES],
}

impl Texture {
    /// A texture from its seed, coarsest cell (metres) and contrast.
    pub fn new(seed: u64, cell: f64, contrast: f64) -> Texture {
        let mut rng = Rng::new(seed ^ 0x7e57_u64.rotate_left(40));
        let octaves = std::array::from_fn(|_| {
            let angle = std::f64::consts::PI * rng.uniform();
            Octave { cos: libm::cos(angle), sin: libm::sin(angle), offset: [rng.uniform(), rng.uniform()] }
        });
        Texture { seed, cell, contrast, octaves }
    }

    /// The grey (0–1) at texture coordinates `(s, t)` metres, band-limited for a sample covering
    /// `footprint` metres.
    pub fn grey(&self, s: f64, t: f64, footprint: f64) -> f64 {
        let mut value = 0.5;
        let mut amplitude = 0.5 * self.contrast * (1.0 - PERSISTENCE) / (1.0 - PERSISTENCE.powi(OCTAVES as i32));
        let mut size = self.cell;
        for (k, o) in self.octaves.iter().enumerate() {
            // Full weight where a sample covers under a quarter of a cell, none from a half.
            let weight = (2.0 - 4.0 * footprint / size).clamp(0.0, 1.0);
            if weight == 0.0 {
                break;
            }
            let a = (o.cos * s - o.sin * t) / size + o.offset[0];
            let b = (o.sin * s + o.cos * t) / size + o.offset[1];
            let h = hash(self.seed, k as u64, a.floor() as i64, b.floor() as i64);
            value += weight * amplitude * (2.0 * h - 1.0);
            amplitude *= PERSISTENCE;
            size *= 0.5;
        }
        value
    }
}

/// A uniform number in `[0, 1)` from a seed, an octave and a cell.
fn hash(seed: u64, octave: u64, i: i64, j: i64) -> f64 {
    let mut x = seed ^ octave.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^= (i as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    x ^= (j as u64).wrapping_mul(0x1656_67B1_9E37_79F9).rotate_left(31);
    (splitmix(x) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A textured surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Its shape.
    pub shape: Shape,
    /// Its texture.
    pub texture: Texture,
}

/// Where a ray meets a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray, metres.
    pub distance: f64,
    /// Texture coordinates, metres.
    pub st: [f64; 2],
    /// `|cos|` of the angle of incidence.
    pub cos_incidence: f64,
}

/// Each face of a box takes its texture this far (metres) along from the face before, so that
/// no two faces look alike.
const FACE_SHIFT: f64 = 100.0;

/// Rays closer than this to their origin (metres) miss: the camera is never inside a surface.
const MIN_DISTANCE: f64 = 1e-6;

impl Shape {
    /// The ray `origin + λ dir` (`dir` a unit vector) meets the shape at its nearest `λ > 0`.
    pub fn intersect(&self, origin: &Vector3<f64>, dir: &Vector3<f64>) -> Option<Hit> {
        match *self {
            Shape::Box { min, max } => {
                let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
                let (mut near_axis, mut far_axis) = (0, 0);
                for a in 0..3 {
                    let inv = 1.0 / dir[a];
                    let (t1, t2) = ((min[a] - origin[a]) * inv, (max[a] - origin[a]) * inv);
                    let (lo, hi) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
                    if lo > near {
                        (near, near_axis) = (lo, a);
                    }
                    if hi < far {
                        (far, far_axis) = (hi, a);
                    }
                }
                if !(far >= near) || far <= MIN_DISTANCE {
                    return None;
                }
                let (distance, axis) = if near > MIN_DISTANCE { (near, near_axis) } else { (far, far_axis) };
                let p = origin + dir * distance - min;
                let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
                // Each of the six faces its own stretch of the texture: 100 m apart.
                let side = if p[axis] > 0.5 * (max[axis] - min[axis]) { 1.0 } else { 0.0 };
                let shift = FACE_SHIFT * (2.0 * axis as f64 + side);
                Some(Hit { distance, st: [p[i] + shift, p[j]], cos_incidence: dir[axis].abs() })
            }
            Shape::Quad { corner, u, v } => {
                let n = u.cross(&v);
                let n_norm = n.norm();
                let denom = n.dot(dir);
                if !(denom.abs() > 1e-12 * n_norm) {
                    return None;
                }
                let distance = n.dot(&(corner - origin)) / denom;
                if !(distance > MIN_DISTANCE) {
                    return None;
                }
                let w = origin + dir * distance - corner;
                let (uu, uv, vv) = (u.dot(&u), u.dot(&v), v.dot(&v));
                let det = uu * vv - uv * uv;
                let (wu, wv) = (w.dot(&u), w.dot(&v));
                let a = (vv * wu - uv * wv) / det;
                let b = (uu * wv - uv * wu) / det;
                if !((0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b)) {
                    return None;
                }
                Some(Hit { distance, st: [a * uu.sqrt(), b * vv.sqrt()], cos_incidence: (denom / n_norm).abs() })
            }
        }
    }
}

/// The render section, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Render {
    /// The surfaces.
    pub surfaces: Vec<Surface>,
    /// Rays per pixel side.
    pub supersampling: u32,
    /// Grey (0–255) where nothing is hit.
    pub background: f64,
    /// Sensor noise σ (grey levels) and its seed.
    pub sensor_noise: (f64, u64),
    /// The shutter's open time, a fraction of the frame interval.
    pub exposure_time: f64,
    /// The exposure's change: relative amplitude and period (seconds).
    pub exposure_change: Option<(f64, f64)>,
}

impl Render {
    /// Validates a render section; errors name `render.…` keys.
    pub fn from_spec(spec: &RenderSpec) -> Result<Render, SpecError> {
        if spec.surfaces.is_empty() {
            return Err(SpecError::new("render.surfaces", "needs at least one surface (a box or a quad)"));
        }
        if spec.surfaces.len() > MAX_SURFACES {
            return Err(SpecError::new(
                "render.surfaces",
                format!("at most {MAX_SURFACES} surfaces, found {}", spec.surfaces.len()),
            ));
        }
        let mut surfaces = Vec::with_capacity(spec.surfaces.len());
        for (i, s) in spec.surfaces.iter().enumerate() {
            let key = |f: &str| format!("render.surfaces[{i}].{f}");
            let shape = match (&s.aabb, &s.quad) {
                (Some(b), None) => {
                    let (min, max) = (vector3(&key("box.min"), b.min)?, vector3(&key("box.max"), b.max)?);
                    if !(0..3).all(|a| max[a] > min[a]) {
                        return Err(SpecError::new(key("box"), "max must exceed min on every axis"));
                    }
                    Shape::Box { min, max }
                }
                (None, Some(q)) => {
                    let corner = vector3(&key("quad.corner"), q.corner)?;
                    let (u, v) = (vector3(&key("quad.u"), q.u)?, vector3(&key("quad.v"), q.v)?);
                    if !(u.cross(&v).norm() > 1e-9 * (u.norm() * v.norm()).max(1e-300)) {
                        return Err(SpecError::new(
                            key("quad"),
                            "u and v must span a parallelogram (not parallel, not zero)",
                        ));
                    }
                    Shape::Quad { corner, u, v }
                }
                _ => {
                    return Err(SpecError::new(
                        format!("render.surfaces[{i}]"),
                        "give exactly one of \"box\" and \"quad\"",
                    ));
                }
            };
            let t =
                s.texture.clone().unwrap_or(crate::spec::render::TextureSpec { seed: 0, cell: None, contrast: None });
            let cell = positive(&key("texture.cell"), t.cell.unwrap_or(0.5))?;
            let contrast = t.contrast.unwrap_or(1.0);
            if !(0.0..=1.0).contains(&contrast) {
                return Err(SpecError::new(
                    key("texture.contrast"),
                    format!("must be between 0 and 1, found {contrast}"),
                ));
            }
            surfaces.push(Surface { shape, texture: Texture::new(t.seed, cell, contrast) });
        }
        let supersampling = spec.supersampling.unwrap_or(2);
        if !(1..=MAX_SUPERSAMPLING).contains(&supersampling) {
            return Err(SpecError::new(
                "render.supersampling",
                format!("must be 1 to {MAX_SUPERSAMPLING} rays a pixel side, found {supersampling}"),
            ));
        }
        let background = finite("render.background", spec.background.unwrap_or(0.0))?;
        if !(0.0..=255.0).contains(&background) {
            return Err(SpecError::new("render.background", format!("must be a grey level 0–255, found {background}")));
        }
        let sensor_noise = match &spec.sensor_noise {
            None => (0.0, 0),
            Some(n) => (non_negative("render.sensor_noise.std", n.std)?, n.seed),
        };
        let exposure_time = non_negative("render.exposure_time", spec.exposure_time.unwrap_or(0.0))?;
        if exposure_time > 1.0 {
            return Err(SpecError::new(
                "render.exposure_time",
                format!("at most 1 frame interval, found {exposure_time}"),
            ));
        }
        let exposure_change = match &spec.exposure_change {
            None => None,
            Some(c) => {
                if !(0.0..=1.0).contains(&c.amplitude) {
                    return Err(SpecError::new(
                        "render.exposure_change.amplitude",
                        format!("must be 0 to 1, found {}", c.amplitude),
                    ));
                }
                Some((c.amplitude, positive("render.exposure_change.period_s", c.period_s)?))
            }
        };
        Ok(Render { surfaces, supersampling, background, sensor_noise, exposure_time, exposure_change })
    }

    /// The nearest surface along a ray, and its texture's grey there for a sample of angular
    /// size `angle` (radians).
    pub fn trace(&self, origin: &Vector3<f64>, dir: &Vector3<f64>, angle: f64) -> Option<(f64, f64)> {
        let mut best: Option<(Hit, &Surface)> = None;
        for s in &self.surfaces {
            if let Some(h) = s.shape.intersect(origin, dir)
                && best.is_none_or(|(b, _)| h.distance < b.distance)
            {
                best = Some((h, s));
            }
        }
        let (h, s) = best?;
        let footprint = h.distance * angle / h.cos_incidence.max(0.05);
        Some((h.distance, s.texture.grey(h.st[0], h.st[1], footprint)))
    }
}

/// Renders a scene's frames: the rays of every sample of every pixel are computed once (keep it
/// for every frame: they cost about a fifth of a frame).
pub struct Renderer {
    scene: Scene,
    render: Render,
    /// Each sample's unit ray in the camera frame (`None` where the lens model has no ray),
    /// pixel by pixel, `supersampling²` samples each.
    rays: Vec<Option<Vector3<f32>>>,
    /// A sample's angular size, radians.
    angle: f64,
}

impl Renderer {
    /// The renderer of `scene`'s camera and path (both copied).
    pub fn new(scene: &Scene, render: &Render) -> Renderer {
        let c = &scene.camera;
        let n = render.supersampling;
        let mut rays = Vec::with_capacity((c.width * c.height * n * n) as usize);
        for y in 0..c.height {
            for x in 0..c.width {
                for j in 0..n {
                    for i in 0..n {
                        let px = f64::from(x) - 0.5 + (f64::from(i) + 0.5) / f64::from(n);
                        let py = f64::from(y) - 0.5 + (f64::from(j) + 0.5) / f64::from(n);
                        let ray = c.unproject(&nalgebra::Vector2::new(px, py)).map(|r| r.normalize().cast::<f32>());
                        rays.push(ray);
                    }
                }
            }
        }
        let angle = 1.0 / (c.fx.min(c.fy) * f64::from(n));
        Renderer { scene: scene.clone(), render: render.clone(), rays, angle }
    }

    /// The scene rendered.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.scene.poses.len()
    }

    /// The camera's pose `offset` frames (a fraction, either sign) from frame `k`, on the path
    /// interpolated between frames (held at its ends).
    fn pose_at(&self, k: usize, offset: f64) -> Pose {
        let poses = &self.scene.poses;
        let t = (k as f64 + offset).clamp(0.0, (poses.len() - 1) as f64);
        let i = (libm::floor(t) as usize).min(poses.len() - 1);
        match poses.get(i + 1) {
            Some(next) => interpolate_pose(&poses[i], next, t - i as f64),
            None => poses[i],
        }
    }

    /// Frame `k`'s image, grey bytes row by row (`width × height`).
    pub fn frame(&self, k: usize) -> Vec<u8> {
        let c = &self.scene.camera;
        let r = &self.render;
        let n = (r.supersampling * r.supersampling) as usize;
        // The samples' times: stratified over the exposure; one pose each.
        let offsets: Vec<f64> = (0..n).map(|s| r.exposure_time * ((s as f64 + 0.5) / n as f64 - 0.5)).collect();
        let poses: Vec<(Vector3<f64>, nalgebra::Matrix3<f64>)> = offsets
            .iter()
            .map(|&o| {
                let p = if r.exposure_time > 0.0 { self.pose_at(k, o) } else { self.scene.poses[k] };
                (p.position, p.world_from_camera.to_rotation_matrix())
            })
            .collect();
        let time = k as f64 / self.scene.fps;
        let gain = r
            .exposure_change
            .map_or(1.0, |(a, period)| 1.0 + a * libm::sin(2.0 * std::f64::consts::PI * time / period));
        let mut rng = Rng::new(r.sensor_noise.1 ^ splitmix(k as u64 ^ 0x5e45_0a11));
        let mut image = Vec::with_capacity((c.width * c.height) as usize);
        for (pixel, samples) in self.rays.chunks_exact(n).enumerate() {
            let mut sum = 0.0;
            // Which sample takes which time: a per-pixel rotation of the strata.
            let turn =
                if r.exposure_time > 0.0 { (splitmix(pixel as u64 ^ (k as u64) << 32) % n as u64) as usize } else { 0 };
            for (s, ray) in samples.iter().enumerate() {
                let grey = ray.and_then(|ray| {
                    let (origin, rot) = &poses[(s + turn) % n];
                    let dir = rot * ray.cast::<f64>();
                    r.trace(origin, &dir, self.angle).map(|(_, g)| 255.0 * g)
                });
                sum += grey.unwrap_or(r.background);
            }
            let noise = if r.sensor_noise.0 > 0.0 { r.sensor_noise.0 * rng.standard_normal() } else { 0.0 };
            image.push((gain * sum / n as f64 + noise).round().clamp(0.0, 255.0) as u8);
        }
        image
    }

    /// The world point seen at pixel `(u, v)` (distorted pixel coordinates) of frame `k`, without
    /// blur: the truth the tracker's pixels are scored against.
    pub fn surface_point(&self, k: usize, pixel: &nalgebra::Vector2<f64>) -> Option<Vector3<f64>> {
        let pose = self.scene.poses.get(k)?;
        let dir = pose.world_from_camera.rotate(&self.scene.camera.unproject(pixel)?.normalize());
        let (distance, _) = self.render.trace(&pose.position, &dir, self.angle)?;
        Some(pose.position + dir * distance)
    }
}

/// A tracker's pixels scored against the rendered truth ([`score_tracks`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackScore {
    /// Tracks (feature ids) scored: those whose first pixel sees a surface.
    pub tracks: usize,
    /// Observations after each track's first, scored.
    pub observations: usize,
    /// Median pixel error of those, px.
    pub median_px: f64,
    /// 95th percentile, px.
    pub p95_px: f64,
    /// RMS over the observations within [`MISMATCH_PX`], px.
    pub rms_inliers_px: f64,
    /// Observations more than [`MISMATCH_PX`] off their truth (drifted, jumped or occluded).
    pub mismatches: usize,
    /// Tracks with at least one such observation.
    pub mismatched_tracks: usize,
}

/// An observation further than this (pixels) from its truth is a mismatch.
pub const MISMATCH_PX: f64 = 3.0;

/// Scores tracks of the rendered frames (frame ids the renderer's): each track's first pixel is
/// taken as right and cast onto the surfaces ([`Renderer::surface_point`]); every later pixel of
/// the track is compared with that point's projection in its frame. So the error is the tracker's
/// drift and jumps from where it started (a corner detected half a pixel off counts once, in no
/// frame); a point hidden later by a nearer surface counts against the track that followed it.
pub fn score_tracks(renderer: &Renderer, tracks: &crate::tracks::Tracks) -> TrackScore {
    use std::collections::HashMap;
    let camera = &renderer.scene.camera;
    // Each track's first frame and the surface point its pixel there sees.
    let mut first: HashMap<u32, (u32, Option<Vector3<f64>>)> = HashMap::new();
    let mut errors = Vec::new();
    let mut bad_tracks = std::collections::HashSet::new();
    let mut observations = tracks.observations().to_vec();
    observations.sort_by_key(|o| (o.frame, o.feature));
    for o in &observations {
        let pixel = nalgebra::Vector2::new(o.u, o.v);
        let (frame0, point) =
            *first.entry(o.feature).or_insert_with(|| (o.frame, renderer.surface_point(o.frame as usize, &pixel)));
        let (Some(point), Some(pose)) = (point, renderer.scene.poses.get(o.frame as usize)) else {
            continue;
        };
        if o.frame == frame0 {
            continue;
        }
        let error = match camera.project_world(pose, &point) {
            Ok(truth) => (truth - pixel).norm(),
            Err(_) => f64::INFINITY,
        };
        if error > MISMATCH_PX {
            bad_tracks.insert(o.feature);
        }
        errors.push(error);
    }
    let tracks_scored = first.values().filter(|(_, p)| p.is_some()).count();
    let mut sorted = errors.clone();
    sorted.sort_by(f64::total_cmp);
    let at =
        |q: f64| if sorted.is_empty() { f64::NAN } else { sorted[((sorted.len() - 1) as f64 * q).round() as usize] };
    let inliers: Vec<f64> = errors.iter().copied().filter(|e| *e <= MISMATCH_PX).collect();
    let rms = if inliers.is_empty() {
        f64::NAN
    } else {
        (inliers.iter().map(|e| e * e).sum::<f64>() / inliers.len() as f64).sqrt()
    };
    TrackScore {
        tracks: tracks_scored,
        observations: errors.len(),
        median_px: at(0.5),
        p95_px: at(0.95),
        rms_inliers_px: rms,
        mismatches: errors.iter().filter(|e| **e > MISMATCH_PX).count(),
        mismatched_tracks: bad_tracks.len(),
    }
}
