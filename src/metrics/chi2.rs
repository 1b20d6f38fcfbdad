//! χ² distribution: CDF through the regularised lower incomplete gamma function, and quantiles
//! by bisection (for consistency bands of NIS and NEES).

#[allow(unused_imports)]
use crate::prelude::*;
/// `P(a, x)`, the regularised lower incomplete gamma function (series for `x < a + 1`, continued
/// fraction otherwise; Numerical Recipes §6.2).
fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let ln_prefactor = a * libm::log(x) - x - libm::lgamma(a);
    if x < a + 1.0 {
        let (mut sum, mut term, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        sum * libm::exp(ln_prefactor)
    } else {
        // Lentz's method for the continued fraction of Q(a, x).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        1.0 - libm::exp(ln_prefactor) * h
    }
}

/// The 95 % quantile of χ² with 2 degrees of freedom (5.991 464 5…, to the 4 decimals Civera's
/// code writes): the gate on a pixel measurement's `νᵀ S⁻¹ ν`, the filter's default `gate_chi2`
/// and the 1-point RANSAC rescue's gate when `gate_chi2` is off.
pub const CHI2_95_2DOF: f64 = 5.9915;

/// The χ² CDF with `dof` degrees of freedom.
pub fn chi2_cdf(x: f64, dof: f64) -> f64 {
    gamma_p(dof / 2.0, x / 2.0)
}

/// The `p`-quantile of χ² with `dof` degrees of freedom (`0 < p < 1`).
pub fn chi2_quantile(p: f64, dof: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, dof.max(1.0));
    while chi2_cdf(hi, dof) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chi2_cdf(mid, dof) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The two-sided 95 % band of the mean of `n` independent χ²(`dof`) values:
/// `[χ²₀.₀₂₅(n·dof), χ²₀.₉₇₅(n·dof)] / n`.
pub fn mean_band_95(dof: f64, n: usize) -> (f64, f64) {
    let n = n.max(1) as f64;
    (chi2_quantile(0.025, n * dof) / n, chi2_quantile(0.975, n * dof) / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_tables() {
        // Standard table values.
        for (p, dof, q) in [
            (0.95, 2.0, 5.991_464_547),
            (0.999, 2.0, 13.815_510_558),
            (0.975, 3.0, 9.348_403_604),
            (0.025, 3.0, 0.215_795_283),
            (0.5, 10.0, 9.341_817_766),
            (0.975, 60.0, 83.297_674_89),
            (0.025, 60.0, 40.481_748_54),
        ] {
            let got = chi2_quantile(p, dof);
            assert!((got - q).abs() < 1e-6 * q, "χ²({dof}) {p}: {got} vs {q}");
        }
    }

    #[test]
    fn the_civera_gate_is_the_95_percent_quantile_of_2_dof() {
        assert!((chi2_quantile(0.95, 2.0) - CHI2_95_2DOF).abs() < 1e-4);
    }

    #[test]
    fn band_of_the_mean_narrows_with_n() {
        let (lo1, hi1) = mean_band_95(3.0, 1);
        let (lo20, hi20) = mean_band_95(3.0, 20);
        assert!(lo1 < lo20 && hi20 < hi1 && lo20 < 3.0 && 3.0 < hi20);
        assert!((lo20 - 2.024).abs() < 1e-3 && (hi20 - 4.165).abs() < 1e-3, "{lo20} {hi20}");
    }
}
