//! Statistics shared by the report, the sweep and the page: means, quantiles, bands over runs,
//! and the χ² bands that NIS and NEES are judged by.

use crate::metrics::chi2::chi2_quantile;
#[allow(unused_imports)]
use crate::prelude::*;
use alloc::collections::BTreeMap;

/// The mean of some values; `None` for none.
pub fn mean(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.into_iter().fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// The `p`-quantile of sorted values, by linear interpolation between the two nearest ranks
/// (`x = p (n − 1)`, `q = v⌊x⌋ (1 − t) + v⌊x⌋₊₁ t` with `t = x − ⌊x⌋`).
pub fn quantile_of_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let x = p.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (i, t) = (x.floor() as usize, x - x.floor());
    Some(if i + 1 < sorted.len() { sorted[i] * (1.0 - t) + sorted[i + 1] * t } else { sorted[i] })
}

/// Mean and the 5 % and 95 % quantiles of some values (the spread over seeds of a sweep).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Spread {
    /// The mean.
    pub mean: f64,
    /// The 5 % quantile.
    pub low: f64,
    /// The 95 % quantile.
    pub high: f64,
    /// How many values.
    pub n: usize,
}

/// The [`Spread`] of some values; `None` for none. Non-finite values are an error of the
/// caller's: they sort by [`f64::total_cmp`].
pub fn spread(values: &[f64]) -> Option<Spread> {
    let mut vs = values.to_vec();
    vs.sort_by(f64::total_cmp);
    Some(Spread {
        mean: mean(vs.iter().copied())?,
        low: quantile_of_sorted(&vs, 0.05)?,
        high: quantile_of_sorted(&vs, 0.95)?,
        n: vs.len(),
    })
}

/// Mean and the 5 % and 95 % quantiles, as a tuple.
pub fn mean_and_quantiles(values: &[f64]) -> Option<(f64, f64, f64)> {
    spread(values).map(|s| (s.mean, s.low, s.high))
}

/// Per-frame statistics over the seeds of one point of a sweep: the mean and the 5 % and 95 %
/// quantiles of a per-frame series, for the frames every seed has.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Band {
    /// Frame numbers.
    pub frames: Vec<u32>,
    /// Mean over seeds.
    pub mean: Vec<f64>,
    /// 5 % quantile over seeds.
    pub low: Vec<f64>,
    /// 95 % quantile over seeds.
    pub high: Vec<f64>,
}

/// The [`Band`] over runs of a per-frame value: each run lists its frames in order; a frame is
/// kept where every run has a value for it, at the same position in each list.
pub fn band<T>(runs: &[&[T]], frame: impl Fn(&T) -> u32, value: impl Fn(&T) -> Option<f64>) -> Band {
    let mut b = Band::default();
    let Some(first) = runs.first() else { return b };
    for (k, f) in first.iter().enumerate() {
        let at = frame(f);
        let vs: Vec<f64> = runs.iter().filter_map(|r| r.get(k).filter(|g| frame(g) == at).and_then(&value)).collect();
        if vs.len() != runs.len() {
            continue;
        }
        if let Some(s) = spread(&vs) {
            b.frames.push(at);
            b.mean.push(s.mean);
            b.low.push(s.low);
            b.high.push(s.high);
        }
    }
    b
}

/// Probability inside a consistency band: the two-sided 95 % band `[χ²₀.₀₂₅(dof), χ²₀.₉₇₅(dof)]`.
pub const BAND_PROBABILITY: f64 = 0.95;

/// The two-sided 95 % band of a χ² variable with `dof` degrees of freedom: a consistent filter's
/// NEES (or NIS) falls inside it 95 % of the time.
pub fn chi2_band(dof: usize) -> (f64, f64) {
    let tail = (1.0 - BAND_PROBABILITY) / 2.0;
    (chi2_quantile(tail, dof as f64), chi2_quantile(1.0 - tail, dof as f64))
}

/// [`chi2_band`] divided by `dof`, cached per dof: the band of NIS/dof (its dof changes with
/// the number of measurements of a frame).
#[derive(Clone, Debug, Default)]
pub struct Chi2Bands {
    per_dof: BTreeMap<usize, (f64, f64)>,
}

impl Chi2Bands {
    /// `[χ²₀.₀₂₅(dof)/dof, χ²₀.₉₇₅(dof)/dof]`; `dof ≥ 1`.
    pub fn per_dof(&mut self, dof: usize) -> (f64, f64) {
        *self.per_dof.entry(dof).or_insert_with(|| {
            let (low, high) = chi2_band(dof);
            (low / dof as f64, high / dof as f64)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_ranks() {
        let s = spread(&[4.0, 1.0, 3.0, 2.0, 5.0]).unwrap();
        // x = 0.05 · 4 = 0.2 → 1 + 0.2 (2 − 1); x = 3.8 → 4 + 0.8 (5 − 4).
        assert_eq!((s.mean, s.n), (3.0, 5));
        assert!((s.low - 1.2).abs() < 1e-12 && (s.high - 4.8).abs() < 1e-12, "{s:?}");
        assert_eq!(spread(&[]), None);
        assert_eq!(spread(&[7.0]).map(|s| (s.low, s.high)), Some((7.0, 7.0)));
    }

    #[test]
    fn the_nees_band_of_three_dof_is_the_textbook_one() {
        // Bar-Shalom, Li & Kirubarajan, Table: χ²₃ 2.5 % = 0.2158, 97.5 % = 9.3484.
        let (low, high) = chi2_band(3);
        assert!((low - 0.2158).abs() < 1e-3 && (high - 9.3484).abs() < 1e-3, "{low} {high}");
        let mut bands = Chi2Bands::default();
        let (l, h) = bands.per_dof(3);
        assert!((l - low / 3.0).abs() < 1e-15 && (h - high / 3.0).abs() < 1e-15);
    }

    #[test]
    fn a_band_keeps_the_frames_every_run_has() {
        let a = [(0, Some(1.0)), (1, Some(2.0)), (2, None)];
        let c = [(0, Some(3.0)), (1, Some(4.0)), (2, Some(1.0))];
        let b = band(&[&a[..], &c[..]], |f| f.0, |f| f.1);
        assert_eq!(b.frames, vec![0, 1]);
        assert_eq!(b.mean, vec![2.0, 3.0]);
    }
}
