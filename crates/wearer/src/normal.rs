//! The standard normal density `phi` and distribution function `Phi`, to double precision.
//!
//! `Phi(z) = (1 + erf(z / sqrt 2)) / 2`. For `|t| = |z| / sqrt 2 < 2`, `erf` is summed from
//! the series of positive terms `erf(t) = 2/sqrt(pi) e^(-t^2) sum_n 2^n t^(2n+1) / (2n+1)!!`
//! (Abramowitz & Stegun 7.1.6), which has no cancellation; further out the lower tail is
//! `erfc(t) / 2` from its continued fraction (A&S 7.1.14), evaluated by the modified Lentz
//! method, so the tail keeps its relative precision.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Where the series hands over to the continued fraction (in `t = z / sqrt 2`).
const SERIES_LIMIT: f64 = 2.0;
/// Relative size of the last term (or the last correction) that still counts.
const EPS: f64 = 1e-17;
/// Enough for either expansion on its side of `SERIES_LIMIT` (about 60 are used at the limit).
const MAX_TERMS: usize = 500;

/// `phi(z) = exp(-z^2 / 2) / sqrt(2 pi)`.
pub fn pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * PI).sqrt()
}

/// `Phi(z)`, the probability that a standard normal draw is below `z`.
pub fn cdf(z: f64) -> f64 {
    if z.is_nan() {
        return f64::NAN;
    }
    let t = z * FRAC_1_SQRT_2;
    if t.abs() < SERIES_LIMIT {
        return 0.5 + 0.5 * erf_series(t);
    }
    if z.is_infinite() {
        return if z > 0.0 { 1.0 } else { 0.0 };
    }
    // `e^(-t^2)` from `z` (`z^2 / 2` rounds once): `t^2` would carry `t`'s rounding, 10 ulps at z = -5.
    let tail = 0.5 * (-0.5 * z * z).exp() / (PI.sqrt() * erfc_continued_fraction(t.abs()));
    if z < 0.0 {
        tail
    } else {
        1.0 - tail
    }
}

/// `erf(t)` for small `|t|` (odd in `t`).
fn erf_series(t: f64) -> f64 {
    let t2 = t * t;
    let (mut term, mut sum) = (t, t);
    for n in 0..MAX_TERMS {
        term *= 2.0 * t2 / (2 * n + 3) as f64;
        sum += term;
        if term.abs() <= EPS * sum.abs() {
            break;
        }
    }
    2.0 / PI.sqrt() * (-t2).exp() * sum
}

/// The continued fraction `t + (1/2)/(t + 1/(t + (3/2)/(t + 2/(t + ...))))` for `t >=
/// SERIES_LIMIT`, so that `erfc(t) = e^(-t^2) / (sqrt(pi) cf(t))`.
fn erfc_continued_fraction(t: f64) -> f64 {
    // Modified Lentz on b0 + a1/(b1 + a2/(b2 + ...)), b_k = t, a_k = k / 2.
    let tiny = 1e-300;
    let mut f = t;
    let (mut c, mut d) = (t, 0.0);
    for k in 1..MAX_TERMS {
        let a = 0.5 * k as f64;
        d = t + a * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = t + a / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() <= EPS {
            break;
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values of `Phi` (mpmath, 30 digits, rounded to double).
    const TABLE: [(f64, f64); 9] = [
        (0.0, 0.5),
        (0.5, 0.6914624612740131),
        (1.0, 0.8413447460685429),
        (-1.0, 0.15865525393145705),
        (1.96, 0.9750021048517795),
        (-2.5, 0.006209665325776135),
        (-3.0, 0.0013498980316300946),
        (-5.0, 2.866515718791939e-7),
        (-10.0, 7.619853024160525e-24),
    ];

    #[test]
    fn cdf_matches_reference_values_to_a_few_ulps_or_1e_16() {
        // The lower tail inside the series' range, `(1 - erf) / 2`, keeps its absolute precision
        // only (all the expected drive needs); beyond it the continued fraction keeps the relative.
        for (z, want) in TABLE {
            let got = cdf(z);
            assert!((got - want).abs() <= (4.0 * f64::EPSILON * want).max(1e-16), "Phi({z}) = {got:e}, want {want:e}");
        }
        for (z, want) in [(-5.0, 2.866515718791939e-7), (-10.0, 7.619853024160525e-24)] {
            assert!((cdf(z) - want).abs() <= 8.0 * f64::EPSILON * want, "Phi({z}) = {:e}, relative error {:e}", cdf(z), (cdf(z) - want) / want);
        }
    }

    #[test]
    fn cdf_is_symmetric_and_continuous_where_the_expansions_meet() {
        for i in -800..=800 {
            let z = i as f64 * 0.01;
            assert!((cdf(z) + cdf(-z) - 1.0).abs() < 3e-16, "z = {z}");
        }
        let edge = SERIES_LIMIT * std::f64::consts::SQRT_2;
        for z in [edge, -edge] {
            let (below, above) = (cdf(z - 1e-12), cdf(z + 1e-12));
            assert!((above - below - 2e-12 * pdf(z)).abs() < 3e-16, "jump at {z}: {:e}", above - below - 2e-12 * pdf(z));
        }
        assert_eq!((cdf(f64::INFINITY), cdf(f64::NEG_INFINITY), cdf(-40.0)), (1.0, 0.0, 0.0));
        assert!(cdf(f64::NAN).is_nan());
    }

    #[test]
    fn the_derivative_of_cdf_is_pdf() {
        let h = 1e-5;
        for i in -60..=60 {
            let z = i as f64 * 0.1;
            let fd = (cdf(z + h) - cdf(z - h)) / (2.0 * h);
            // Central differences are off by h^2 phi''(z) / 6 (under 1e-9 relative here).
            // and by the rounding of Phi near 1 over 2h (3e-11).
            assert!((fd - pdf(z)).abs() < 1e-8 * pdf(z) + 3e-11, "z = {z}: {fd} vs {}", pdf(z));
        }
    }
}
