//! The power of an F test and how many subjects (Monte Carlo parameter sets) make a
//! conclusion hold with a given power.
//!
//! The power of the test of a term with d1 and d2 degrees of freedom at level α is
//! P(F'(d1, d2, λ) > F_{1−α}(d1, d2)), F' the noncentral F ([`noncentral_f_sf`]) and F_{1−α}
//! the central F's quantile (statrs). For a term of either ANOVA the noncentrality grows
//! with the number of subjects N as λ(N) = N ν, ν its noncentrality per subject (the term's
//! effect over its error variance), and its error degrees of freedom as c (N − 1): c = the
//! term's df in the repeated-measures design (term x subject), c = the number of cells in
//! the between-subjects one. Without sphericity both degrees of freedom and λ are scaled
//! by ε (Muller and Barton 1989, J. Am. Stat. Assoc. 84:549-555).
//!
//! ν is estimated from the F observed on n subjects by the method of moments: E[F'] =
//! d2 (d1 + λ) / (d1 (d2 − 2)), so λ̂ = max(0, d1 (F (d2 − 2) / d2 − 1)) and ν̂ = λ̂ / n
//! ([`noncentrality_per_subject`]). (λ̂ = d1 F, the "observed power" plug-in, is biased
//! upward by about d1.)

use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use crate::error::StatsError;
use crate::noncentral_f::noncentral_f_sf;

/// The largest number of subjects the searches of [`sets_needed`] consider.
pub const MAX_SETS: usize = 10_000_000;

/// Power of the F test with `d1`, `d2` degrees of freedom at level `alpha` when the
/// noncentrality is `ncp`: P(F'(d1, d2, ncp) > F_{1−alpha}(d1, d2)), in [0, 1]. With
/// `ncp` = 0 it is `alpha`.
///
/// # Errors
///
/// `alpha` outside (0, 1); degrees of freedom or noncentrality out of their domain.
pub fn f_test_power(d1: f64, d2: f64, ncp: f64, alpha: f64) -> Result<f64, StatsError> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(StatsError::OutOfDomain {
            what: "the significance level",
            value: alpha,
            expected: "must be in (0, 1), e.g. 0.001",
        });
    }
    let central = FisherSnedecor::new(d1, d2).map_err(|e| StatsError::FDistribution {
        d1,
        d2,
        message: e.to_string(),
    })?;
    let critical = central.inverse_cdf(1.0 - alpha);
    noncentral_f_sf(critical, d1, d2, ncp)
}

/// The noncentrality per subject of a term whose F on `d1` and `d2` degrees of freedom was
/// observed on `subjects` subjects: max(0, d1 (F (d2 − 2)/d2 − 1)) / subjects (see the
/// [module docs](self)); dimensionless.
///
/// # Errors
///
/// `d2` ≤ 2 (the moment estimate needs a finite mean of F), `f` negative or not finite,
/// `subjects` 0.
pub fn noncentrality_per_subject(
    f: f64,
    d1: f64,
    d2: f64,
    subjects: usize,
) -> Result<f64, StatsError> {
    if d2.is_nan() || d2 <= 2.0 {
        return Err(StatsError::OutOfDomain {
            what: "the error degrees of freedom",
            value: d2,
            expected: "must exceed 2 for the moment estimate of the noncentrality",
        });
    }
    if !(f >= 0.0 && f.is_finite()) {
        return Err(StatsError::OutOfDomain {
            what: "the F value",
            value: f,
            expected: "must be finite and at least 0",
        });
    }
    if subjects == 0 {
        return Err(StatsError::OutOfDomain {
            what: "the number of subjects",
            value: 0.0,
            expected: "must be at least 1",
        });
    }
    Ok((d1 * (f * (d2 - 2.0) / d2 - 1.0)).max(0.0) / subjects as f64)
}

/// A term's test as it is sized: its degrees of freedom, how its error degrees of freedom
/// grow with the subjects, its noncentrality per subject and its sphericity correction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TermSizing {
    /// The term's degrees of freedom d1.
    pub df: f64,
    /// c in the error degrees of freedom c (N − 1).
    pub error_df_per_subject: f64,
    /// ν: the noncentrality is N ν (dimensionless).
    pub ncp_per_subject: f64,
    /// ε scaling d1, d2 and λ (1 under sphericity and in a between-subjects design).
    pub epsilon: f64,
}

impl TermSizing {
    /// Power of the term's test at level `alpha` with `subjects` subjects (at least 2).
    ///
    /// # Errors
    ///
    /// As [`f_test_power`].
    pub fn power(&self, subjects: usize, alpha: f64) -> Result<f64, StatsError> {
        let nf = subjects as f64;
        let e = self.epsilon;
        f_test_power(
            e * self.df,
            e * self.error_df_per_subject * (nf - 1.0),
            e * nf * self.ncp_per_subject,
            alpha,
        )
    }
}

/// How many subjects make a term's conclusion hold with the power asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SetsNeeded {
    /// The conclusion: significant at the level (true) or not.
    pub significant: bool,
    /// Significant: the fewest subjects (≥ 2) at which the test finds the effect with at
    /// least the power asked; `None` beyond [`MAX_SETS`] (or a zero effect). Not
    /// significant: the most subjects at which it still misses the effect with at least
    /// that probability (0 when not even 2 do); `None` when that holds up to [`MAX_SETS`]
    /// (a zero effect estimate holds at any number).
    pub sets: Option<usize>,
}

/// The number of subjects at which `term`'s conclusion (`significant` at level `alpha`,
/// or not) holds with probability `power` (0.9 for 90 %); see [`SetsNeeded`]. The power
/// grows with the subjects, so the searches double and then bisect.
///
/// # Errors
///
/// `power` outside (0, 1); `alpha` outside (0, 1); a term whose degrees of freedom or
/// noncentrality are out of their domain.
pub fn sets_needed(
    term: &TermSizing,
    significant: bool,
    alpha: f64,
    power: f64,
) -> Result<SetsNeeded, StatsError> {
    if !(power > 0.0 && power < 1.0) {
        return Err(StatsError::OutOfDomain {
            what: "the power",
            value: power,
            expected: "must be in (0, 1), e.g. 0.9",
        });
    }
    let holds = |n: usize| -> Result<bool, StatsError> {
        let p = term.power(n, alpha)?;
        Ok(if significant {
            p >= power
        } else {
            1.0 - p >= power
        })
    };
    // Significant: find the first n where it holds; not: the last.
    let sets = if significant {
        if term.ncp_per_subject == 0.0 {
            None
        } else if holds(2)? {
            Some(2)
        } else {
            // holds(lo) false, holds(hi) true.
            let (mut lo, mut hi) = (2usize, 4usize);
            while !holds(hi)? {
                if hi >= MAX_SETS {
                    return Ok(SetsNeeded {
                        significant,
                        sets: None,
                    });
                }
                lo = hi;
                hi = (hi * 2).min(MAX_SETS);
            }
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if holds(mid)? { hi = mid } else { lo = mid }
            }
            Some(hi)
        }
    } else if term.ncp_per_subject == 0.0 {
        None
    } else if !holds(2)? {
        Some(0)
    } else {
        // holds(lo) true, holds(hi) false.
        let (mut lo, mut hi) = (2usize, 4usize);
        while holds(hi)? {
            if hi >= MAX_SETS {
                return Ok(SetsNeeded {
                    significant,
                    sets: None,
                });
            }
            lo = hi;
            hi = (hi * 2).min(MAX_SETS);
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if holds(mid)? { lo = mid } else { hi = mid }
        }
        Some(lo)
    };
    Ok(SetsNeeded { significant, sets })
}
