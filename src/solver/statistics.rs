//! The chi-squared distribution of the tests that weigh a change by its covariance: a
//! Mahalanobis distance squared of `k` independent normal components is chi-squared with `k`
//! degrees of freedom. Only even counts occur (4 per axis, less 6 for a fitted frame), for
//! which the survival function has a closed form.

/// The probability that a chi-squared variable with `dof` degrees of freedom (even, as every
/// count here is: 4 per axis, less 6 for a fitted frame) exceeds `x`: e^(-x/2) times the
/// first dof/2 terms of the series of e^(x/2).
pub fn chi2_survival(x: f64, dof: u32) -> f64 {
    debug_assert!(dof.is_multiple_of(2) && dof > 0, "dof {dof}");
    if x <= 0.0 {
        return 1.0;
    }
    let half = x / 2.0;
    let (mut term, mut sum) = (1.0, 1.0);
    for i in 1..dof / 2 {
        term *= half / f64::from(i);
        sum += term;
    }
    ((-half).exp() * sum).min(1.0)
}

/// The `x` that a chi-squared variable with `dof` (even) degrees of freedom exceeds with
/// probability `p`, for `p` in (0, 1]; infinite for `p` of 0 or less (or NaN): no finite `x`
/// is exceeded that rarely.
pub fn chi2_quantile_above(p: f64, dof: u32) -> f64 {
    if p.is_nan() || p <= 0.0 {
        return f64::INFINITY;
    }
    let (mut low, mut high) = (0.0, 1.0);
    // Doubling brackets the quantile: for the smallest positive p it is below 2^11, and
    // f64::MAX_EXP doublings would reach infinity, so the loop always ends.
    for _ in 0..f64::MAX_EXP {
        if chi2_survival(high, dof) <= p {
            break;
        }
        low = high;
        high *= 2.0;
    }
    // A fixed count, not a bound: 200 halvings shrink any bracket to its rounding.
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if chi2_survival(mid, dof) > p {
            low = mid;
        } else {
            high = mid;
        }
    }
    0.5 * (low + high)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi_squared_of_even_degrees_of_freedom() {
        // Tabulated quantiles: 9.488 at 5%, 13.277 at 1%, 18.467 at 0.1% for 4 dof; 5.991 at
        // 5% for 2; 21.026 at 5% for 12.
        assert!((chi2_quantile_above(0.05, 4) - 9.4877).abs() < 1e-3);
        assert!((chi2_quantile_above(0.01, 4) - 13.2767).abs() < 1e-3);
        assert!((chi2_quantile_above(0.001, 4) - 18.4668).abs() < 1e-3);
        assert!((chi2_quantile_above(0.05, 2) - 5.9915).abs() < 1e-3);
        assert!((chi2_quantile_above(0.05, 12) - 21.0261).abs() < 1e-3);
        assert_eq!(chi2_survival(0.0, 4), 1.0);
        // The mean is the dof: the integral of the survival function.
        for dof in [2, 4, 10] {
            let mean: f64 = (0..400_000)
                .map(|k| chi2_survival(k as f64 * 1e-3, dof) * 1e-3)
                .sum();
            assert!((mean - f64::from(dof)).abs() < 1e-3, "{dof}: {mean}");
        }
    }

    #[test]
    fn a_quantile_beyond_every_finite_value_ends() {
        // p = 0 (or NaN) has no finite quantile; the doubling used to run forever on it.
        assert_eq!(chi2_quantile_above(0.0, 4), f64::INFINITY);
        assert_eq!(chi2_quantile_above(f64::NAN, 4), f64::INFINITY);
        let rarest = chi2_quantile_above(f64::MIN_POSITIVE, 42);
        assert!(rarest.is_finite() && rarest > 1000.0, "{rarest}");
        assert!(chi2_survival(rarest, 42) <= f64::MIN_POSITIVE * 1.01);
    }
}
