//! A track's first appearance, aligned into each later frame under an affine warp: the check of
//! Shi & Tomasi ("Good features to track", CVPR 1994) and the inverse compositional algorithm of
//! Baker & Matthews ("Lucas-Kanade 20 years on", IJCV 2004), used here also to correct the track.
//!
//! Lucas-Kanade follows a track from frame to frame by a translation of its window. Where the
//! image of the patch scales or turns (the camera moving toward a wall, or rolling), the window's
//! best translation is not the corner's, and the error adds up along the track: about 0.1 px a
//! frame on the rendered V1_02 walls (docs/pipeline.md). Aligning the patch as it was first seen
//! (the template) to the new frame, from Lucas-Kanade's position and the last frame's warp, puts
//! the track back on its corner. The alignment's residual, with the patch's brightness and contrast
//! matched to the template's and divided by the template's contrast, is Shi and Tomasi's
//! dissimilarity: a track whose patch no longer looks like its first appearance (occluded, on a
//! depth edge, slid onto another corner) is dropped.
//!
//! Pure f32/f64 arithmetic without fused operations: the same frames give the same warps, bit for
//! bit, natively and in WebAssembly.

use image::GrayImage;
use nalgebra::{Matrix6, Vector6};

/// Most Gauss-Newton iterations of one alignment.
const MAX_ITERATIONS: usize = 10;
/// An alignment stops once its step moves the patch's centre less than this, pixels (the L1 norm
/// of the step's translation; Lucas-Kanade's own stopping rule is 0.01 px)...
const CONVERGED_PX: f64 = 0.02;
/// ... and its deformation moves the patch's edge less than this, pixels (L1 over the linear
/// part's four entries, times half the patch's side).
const CONVERGED_DEFORM_PX: f64 = 0.1;
/// A warp whose area ratio (the determinant of its linear part) leaves `[1/MAX_AREA_RATIO,
/// MAX_AREA_RATIO]` is taken as lost: the patch was first seen at another scale by a factor of 3.
const MAX_AREA_RATIO: f64 = 9.0;

/// How one alignment ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Alignment {
    /// The patch's centre is at `pos`; `dissimilarity` is the normalised residual.
    Aligned { pos: (f32, f32), dissimilarity: f64 },
    /// Part of the warped patch lies outside the image: no alignment this frame.
    Outside,
    /// The warp degenerated (an area ratio beyond [`MAX_AREA_RATIO`], a patch of no contrast).
    Degenerate,
}

/// A track's template: its patch as first seen, zero-mean, with the inverse compositional
/// algorithm's steepest-descent images and inverse Hessian, and the warp into the last frame.
#[derive(Clone, Debug)]
pub(crate) struct Template {
    half: i32,
    /// Per pixel, row by row (`(2 half + 1)²`): the patch's value minus their mean and its
    /// gradient (Tx, Ty), from which the steepest-descent images ∇T · ∂W/∂p at the identity,
    /// (Tx x, Ty x, Tx y, Ty y, Tx, Ty), are made as they are summed. f32: a pass reads 12 bytes a
    /// pixel.
    pixels: Vec<[f32; 3]>,
    hessian_inverse: Matrix6<f64>,
    /// Σ SD(x) and Σ SD(x) T(x) over the patch.
    steepest_sum: Vector6<f64>,
    steepest_template: Vector6<f64>,
    /// Σ T(x) (zero but for rounding) and Σ T(x)² of the stored values.
    values_sum: f64,
    values_sq: f64,
    /// The template's standard deviation, grey levels.
    contrast: f64,
    /// The warp's linear part, row by row: template offsets to image offsets.
    linear: [f64; 4],
}

impl Template {
    /// The patch of `image` within `half` pixels of `pos` (bilinear where `pos` is not on a pixel,
    /// clamped at the image's edges). `None` if it has no texture to align (a singular Hessian).
    pub(crate) fn new(image: &GrayImage, pos: (f32, f32), half: i32) -> Option<Template> {
        let side = (2 * half + 1) as usize;
        let outer = side + 2;
        let (x0, y0) = (f64::from(pos.0), f64::from(pos.1));
        let mut patch = vec![0f64; outer * outer];
        for (j, row) in patch.chunks_exact_mut(outer).enumerate() {
            for (i, value) in row.iter_mut().enumerate() {
                let x = x0 + (i as f64 - f64::from(half) - 1.0);
                let y = y0 + (j as f64 - f64::from(half) - 1.0);
                *value = sample_clamped(image, x, y);
            }
        }
        let at = |i: usize, j: usize| patch[(j + 1) * outer + i + 1];
        let n = (side * side) as f64;
        let mut mean = 0.0;
        for j in 0..side {
            for i in 0..side {
                mean += at(i, j);
            }
        }
        mean /= n;
        let mut pixels = Vec::with_capacity(side * side);
        let mut hessian = Matrix6::<f64>::zeros();
        let (mut steepest_sum, mut steepest_template) = (Vector6::<f64>::zeros(), Vector6::<f64>::zeros());
        for j in 0..side {
            for i in 0..side {
                // Central differences on the patch with its one-pixel border.
                let tx = 0.5 * (patch[(j + 1) * outer + i + 2] - patch[(j + 1) * outer + i]);
                let ty = 0.5 * (patch[(j + 2) * outer + i + 1] - patch[j * outer + i + 1]);
                let stored = [(at(i, j) - mean) as f32, tx as f32, ty as f32];
                pixels.push(stored);
                // The sums of the stored values.
                let [v, tx, ty] = stored.map(f64::from);
                let (x, y) = (i as f64 - f64::from(half), j as f64 - f64::from(half));
                let s = Vector6::new(tx * x, ty * x, tx * y, ty * y, tx, ty);
                hessian += s * s.transpose();
                steepest_sum += s;
                steepest_template += s * v;
            }
        }
        let values_sum = pixels.iter().map(|p| f64::from(p[0])).sum::<f64>();
        let values_sq = pixels.iter().map(|p| f64::from(p[0]) * f64::from(p[0])).sum::<f64>();
        let contrast = (values_sq / n).sqrt();
        let hessian_inverse = hessian.try_inverse()?;
        (contrast > 0.0 && hessian_inverse.iter().all(|v| v.is_finite())).then_some(Template {
            half,
            pixels,
            hessian_inverse,
            steepest_sum,
            steepest_template,
            values_sum,
            values_sq,
            contrast,
            linear: [1.0, 0.0, 0.0, 1.0],
        })
    }

    /// The warp's linear part (template offsets to image offsets), row by row.
    #[cfg(test)]
    pub(crate) fn linear(&self) -> [f64; 4] {
        self.linear
    }

    /// Aligns the template into `image`, starting with its centre at `guess` and the last frame's
    /// linear part. On success the warp is kept for the next frame.
    pub(crate) fn align(&mut self, image: &GrayImage, guess: (f32, f32)) -> Alignment {
        let (w, h) = (f64::from(image.width()), f64::from(image.height()));
        let half = self.half;
        let n = f64::from((2 * half + 1) * (2 * half + 1));
        let mut a = self.linear;
        let mut t = [f64::from(guess.0), f64::from(guess.1)];
        let mut dissimilarity = f64::INFINITY;

        for _ in 0..MAX_ITERATIONS {
            // The patch's corners are the farthest warped pixels: all inside (with their right and
            // lower neighbours, for the bilinear samples), or no alignment.
            let reach_x = (a[0].abs() + a[1].abs()) * f64::from(half);
            let reach_y = (a[2].abs() + a[3].abs()) * f64::from(half);
            if !(t[0] - reach_x >= 0.0 && t[1] - reach_y >= 0.0 && t[0] + reach_x < w - 1.0 && t[1] + reach_y < h - 1.0)
            {
                return Alignment::Outside;
            }
            let sums = self.sums(image, a, t);
            let mean = sums.sum / n;
            let variance = sums.sum_sq / n - mean * mean;
            if !(variance > 1e-9 * self.contrast * self.contrast) {
                return Alignment::Degenerate;
            }
            // The error e = (I(W(x)) − mean) gain − T(x), the image's patch brought to the
            // template's brightness and contrast; its steepest-descent sums Σ SD e without a
            // second pass, the template being zero-mean.
            let gain = self.contrast / variance.sqrt();
            let b = (sums.steepest - self.steepest_sum * mean) * gain - self.steepest_template;
            let residual =
                gain * gain * n * variance - 2.0 * gain * (sums.template - mean * self.values_sum) + self.values_sq;
            dissimilarity = (residual.max(0.0) / n).sqrt() / self.contrast;
            let d = self.hessian_inverse * b;
            // W ← W ∘ ΔW⁻¹, ΔW = [[1 + d0, d2, d4], [d1, 1 + d3, d5]].
            let (b00, b01, b10, b11) = (1.0 + d[0], d[2], d[1], 1.0 + d[3]);
            let det = b00 * b11 - b01 * b10;
            if !(det.is_finite() && det.abs() > 1e-9) {
                return Alignment::Degenerate;
            }
            let inv = [b11 / det, -b01 / det, -b10 / det, b00 / det];
            let it = [-(inv[0] * d[4] + inv[1] * d[5]), -(inv[2] * d[4] + inv[3] * d[5])];
            t = [a[0] * it[0] + a[1] * it[1] + t[0], a[2] * it[0] + a[3] * it[1] + t[1]];
            a = [
                a[0] * inv[0] + a[1] * inv[2],
                a[0] * inv[1] + a[1] * inv[3],
                a[2] * inv[0] + a[3] * inv[2],
                a[2] * inv[1] + a[3] * inv[3],
            ];
            let area = a[0] * a[3] - a[1] * a[2];
            let sane = area.is_finite() && t[0].is_finite() && t[1].is_finite();
            if !(sane && (1.0 / MAX_AREA_RATIO..=MAX_AREA_RATIO).contains(&area)) {
                return Alignment::Degenerate;
            }
            let shift = d[4].abs() + d[5].abs();
            let deform = f64::from(half) * (d[0].abs() + d[1].abs() + d[2].abs() + d[3].abs());
            if shift < CONVERGED_PX && deform < CONVERGED_DEFORM_PX {
                break;
            }
        }
        self.linear = a;
        Alignment::Aligned { pos: (t[0] as f32, t[1] as f32), dissimilarity }
    }

    /// One pass over the warped patch (which must lie inside the image, clear of its last row and
    /// column): the sums of its grey
    /// levels, their squares, their products with the steepest-descent images and with the
    /// template.
    fn sums(&self, image: &GrayImage, a: [f64; 4], t: [f64; 2]) -> Sums {
        let width = image.width() as usize;
        let raw = image.as_raw();
        let half = f64::from(self.half);
        let side = (2 * self.half + 1) as usize;
        let (mut sum, mut sum_sq, mut template) = (0.0, 0.0, 0.0);
        let (mut s0, mut s1, mut s2, mut s3, mut s4, mut s5) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for (j, row) in self.pixels.chunks_exact(side).enumerate() {
            // The row's first pixel; each next one is (a0, a2) farther.
            let y = j as f64 - half;
            let (mut px, mut py) = (-a[0] * half + a[1] * y + t[0], -a[2] * half + a[3] * y + t[1]);
            // Σ Tx v x, Σ Ty v x, Σ Tx v, Σ Ty v along the row; y is the row's.
            let (mut gxx, mut gyx, mut gx, mut gy) = (0.0, 0.0, 0.0, 0.0);
            for (i, p) in row.iter().enumerate() {
                // Non-negative: truncation is the floor (and no call to one).
                let (ix, iy) = (px as usize, py as usize);
                let k = iy * width + ix;
                let (ax, ay) = (px - ix as f64, py - iy as f64);
                let (p00, p10) = (f64::from(raw[k]), f64::from(raw[k + 1]));
                let (p01, p11) = (f64::from(raw[k + width]), f64::from(raw[k + width + 1]));
                let top = p00 + ax * (p10 - p00);
                let v = top + ay * (p01 + ax * (p11 - p01) - top);
                let x = i as f64 - half;
                sum += v;
                sum_sq += v * v;
                template += v * f64::from(p[0]);
                let (tv, uv) = (f64::from(p[1]) * v, f64::from(p[2]) * v);
                gxx += tv * x;
                gyx += uv * x;
                gx += tv;
                gy += uv;
                px += a[0];
                py += a[2];
            }
            s0 += gxx;
            s1 += gyx;
            s2 += gx * y;
            s3 += gy * y;
            s4 += gx;
            s5 += gy;
        }
        Sums { sum, sum_sq, steepest: Vector6::new(s0, s1, s2, s3, s4, s5), template }
    }
}

/// The sums of one pass over a warped patch.
struct Sums {
    sum: f64,
    sum_sq: f64,
    steepest: Vector6<f64>,
    template: f64,
}

/// Bilinear grey level at `(x, y)`, which must lie within the image.
fn sample(image: &GrayImage, x: f64, y: f64) -> f64 {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let (fx, fy) = (x.floor(), y.floor());
    let (ix, iy) = ((fx as usize).min(w - 1), (fy as usize).min(h - 1));
    let (ix1, iy1) = ((ix + 1).min(w - 1), (iy + 1).min(h - 1));
    let (ax, ay) = (x - fx, y - fy);
    let raw = image.as_raw();
    let p = |i: usize, j: usize| f64::from(raw[j * w + i]);
    let top = p(ix, iy) + ax * (p(ix1, iy) - p(ix, iy));
    let bottom = p(ix, iy1) + ax * (p(ix1, iy1) - p(ix, iy1));
    top + ay * (bottom - top)
}

/// As [`sample`], with `(x, y)` clamped into the image.
fn sample_clamped(image: &GrayImage, x: f64, y: f64) -> f64 {
    let (w, h) = (f64::from(image.width()), f64::from(image.height()));
    sample(image, x.clamp(0.0, w - 1.0), y.clamp(0.0, h - 1.0))
}
