//! The noncentral F distribution's CDF and survival function, which statrs does not have.
//!
//! F' = (χ'²(d1, λ) / d1) / (χ²(d2) / d2) with noncentrality λ is a Poisson mixture of
//! central F (beta) variables (Johnson, Kotz and Balakrishnan, Continuous Univariate
//! Distributions, Vol. 2, 2nd ed. 1995, ch. 30): with x = d1 f / (d1 f + d2) and
//! w_j = e^{−λ/2} (λ/2)^j / j!,
//!
//! ```text
//! P(F' ≤ f) = Σ_{j≥0} w_j I_x(d1/2 + j, d2/2)
//! P(F' > f) = Σ_{j≥0} w_j I_{1−x}(d2/2, d1/2 + j)
//! ```
//!
//! (I the regularised incomplete beta function, statrs' `beta_reg`). The survival function
//! is summed from its own series, not as 1 − CDF, so a small tail keeps its relative
//! precision. The sums start at the Poisson mode ⌊λ/2⌋ and run both ways, as R's `pnbeta`
//! does after Frick (1990, AS R84) on Lenth's AS 226 (1987), each stopping when the Poisson
//! mass it has not reached is below 1e-17 of the sum (every I is at most 1, so that bounds
//! what is left out). With λ = 0 it is the central F.

use statrs::function::beta::beta_reg;
use statrs::function::gamma::ln_gamma;

use crate::error::StatsError;

/// P(F' ≤ f) for the noncentral F with `d1`, `d2` degrees of freedom and noncentrality
/// `ncp` (R's `pf(f, d1, d2, ncp)`).
///
/// # Errors
///
/// `d1` or `d2` not positive and finite, `ncp` negative or not finite, `f` NaN.
pub fn noncentral_f_cdf(f: f64, d1: f64, d2: f64, ncp: f64) -> Result<f64, StatsError> {
    check(f, d1, d2, ncp)?;
    if f <= 0.0 {
        return Ok(0.0);
    }
    if f == f64::INFINITY {
        return Ok(1.0);
    }
    let x = d1 * f / (d1 * f + d2);
    Ok(mixture(ncp, |j| beta_reg(d1 / 2.0 + j, d2 / 2.0, x)).clamp(0.0, 1.0))
}

/// P(F' > f), the survival function of [`noncentral_f_cdf`]'s distribution (R's
/// `pf(f, d1, d2, ncp, lower.tail = FALSE)`).
///
/// # Errors
///
/// As [`noncentral_f_cdf`].
pub fn noncentral_f_sf(f: f64, d1: f64, d2: f64, ncp: f64) -> Result<f64, StatsError> {
    check(f, d1, d2, ncp)?;
    if f <= 0.0 {
        return Ok(1.0);
    }
    if f == f64::INFINITY {
        return Ok(0.0);
    }
    // 1 − x without cancellation.
    let one_minus_x = d2 / (d1 * f + d2);
    Ok(mixture(ncp, |j| beta_reg(d2 / 2.0, d1 / 2.0 + j, one_minus_x)).clamp(0.0, 1.0))
}

fn check(f: f64, d1: f64, d2: f64, ncp: f64) -> Result<(), StatsError> {
    for (what, v) in [
        ("the numerator degrees of freedom", d1),
        ("the denominator degrees of freedom", d2),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(StatsError::OutOfDomain {
                what,
                value: v,
                expected: "must be positive and finite",
            });
        }
    }
    if !(ncp >= 0.0 && ncp.is_finite()) {
        return Err(StatsError::OutOfDomain {
            what: "the noncentrality",
            value: ncp,
            expected: "must be finite and at least 0",
        });
    }
    if f.is_nan() {
        return Err(StatsError::OutOfDomain {
            what: "the F value",
            value: f,
            expected: "must be a number",
        });
    }
    Ok(())
}

/// Σ_j w_j term(j) with Poisson(λ/2) weights w_j, from the mode outward.
fn mixture(ncp: f64, term: impl Fn(f64) -> f64) -> f64 {
    let mu = ncp / 2.0;
    if mu == 0.0 {
        return term(0.0);
    }
    let weight = |j: f64| (-mu + j * mu.ln() - ln_gamma(j + 1.0)).exp();
    let mode = mu.floor();
    let mut sum = 0.0;
    // Upward from the mode: past it w_{j+1}/w_j = μ/(j+1) < 1, so the mass beyond j is at
    // most w_j r / (1 − r) with r = μ/(j + 1).
    let mut j = mode;
    loop {
        let w = weight(j);
        sum += w * term(j);
        let r = mu / (j + 1.0);
        if w * r / (1.0 - r) <= 1e-17 * sum.max(f64::MIN_POSITIVE) || j > mode + 1e7 {
            break;
        }
        j += 1.0;
    }
    // Downward: below the mode w_{j−1}/w_j = j/μ < 1 and falls, so the mass below j
    // is at most w_j r / (1 − r) with r = j/μ.
    let mut j = mode - 1.0;
    while j >= 0.0 {
        let w = weight(j);
        sum += w * term(j);
        let r = j / mu;
        if r < 1.0 && w * r / (1.0 - r) <= 1e-17 * sum.max(f64::MIN_POSITIVE) {
            break;
        }
        j -= 1.0;
    }
    sum
}
