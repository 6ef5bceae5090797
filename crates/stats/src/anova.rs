//! Two-way analysis of variance with interaction, for balanced designs.
//!
//! The model is y_ijk = mu + alpha_i + beta_j + (alpha beta)_ij + e_ijk with factor A at `a`
//! levels, factor B at `b` levels and `n` observations in every cell. With cell means ȳ_ij.,
//! level means ȳ_i.. and ȳ_.j. and grand mean ȳ:
//!
//! ```text
//! SS_A  = b n Σ_i (ȳ_i.. − ȳ)²                       df = a − 1
//! SS_B  = a n Σ_j (ȳ_.j. − ȳ)²                       df = b − 1
//! SS_AB = n Σ_ij (ȳ_ij. − ȳ_i.. − ȳ_.j. + ȳ)²         df = (a − 1)(b − 1)
//! SS_E  = Σ_ijk (y_ijk − ȳ_ij.)²                     df = a b (n − 1)
//! F = MS_effect / MS_E,  p = P(F(df_effect, df_E) > F)
//! ```
//!
//! This is the table of R's `summary(aov(y ~ A * B))` and of statsmodels'
//! `anova_lm(ols("y ~ C(A) * C(B)"), typ=2)`; in a balanced design the sums of squares of
//! types I, II and III coincide. The p-value is the F distribution's survival function
//! (statrs' `sf`), which keeps its relative accuracy for large F where `1 - cdf` rounds to 0.
//!
//! # Numerics
//!
//! The cell means are computed first (with a correction pass), then every sum of squares from
//! deviations about those means, so a response with a large common offset and small
//! differences (forces of a few newtons differing in the fourth digit) loses no precision.
//! The total sum of squares Σ (y − ȳ)² is computed directly, and equals
//! SS_A + SS_B + SS_AB + SS_E to rounding.
//!
//! # Degenerate data
//!
//! If every cell is constant, SS_E = 0 and the F ratios are undefined:
//! [`StatsError::ZeroResidualVariance`]. If only some cells are constant nothing special
//! happens: they contribute 0 to SS_E and the other cells give the residual variance. If an
//! effect's sum of squares is 0 (e.g. identical level means), its F is 0 and its p is 1.

use std::collections::{HashMap, HashSet};

use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use crate::error::StatsError;

/// The term name of the residual row of a [`TwoWayAnova`].
pub const RESIDUAL_TERM: &str = "residual";

/// One row of an ANOVA table: a term (an effect or the residual) and its test.
#[derive(Debug, Clone, PartialEq)]
pub struct AnovaRow {
    /// Term name: factor A's name, factor B's name, `"A:B"` for the interaction, or
    /// [`RESIDUAL_TERM`].
    pub term: String,
    /// Degrees of freedom.
    pub df: f64,
    /// Sum of squares, in the response's units squared (N² for forces).
    pub sum_sq: f64,
    /// Mean square `sum_sq / df`, in the response's units squared.
    pub mean_sq: f64,
    /// F ratio `mean_sq / MS_E` (dimensionless); `None` for the residual row.
    pub f: Option<f64>,
    /// p-value of the F test, P(F(df, df_E) > f); `None` for the residual row.
    pub p: Option<f64>,
}

/// The result of [`two_way_anova`]: the table and the design it was computed on.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoWayAnova {
    /// Rows in order: A, B, A:B, residual.
    pub rows: Vec<AnovaRow>,
    /// Levels of factor A, in order of first appearance in the input.
    pub levels_a: Vec<String>,
    /// Levels of factor B, in order of first appearance in the input.
    pub levels_b: Vec<String>,
    /// Number of observations in every cell.
    pub n_per_cell: usize,
    /// Cell means ȳ_ij., indexed `[i][j]` by the positions in `levels_a` and `levels_b`, in
    /// the response's units.
    pub cell_means: Vec<Vec<f64>>,
    /// Total sum of squares Σ (y − ȳ)², in the response's units squared.
    pub total_sum_sq: f64,
    /// Grand mean ȳ, in the response's units.
    pub grand_mean: f64,
}

impl TwoWayAnova {
    /// The row of the term named `term` (e.g. `"posture"`, `"bundle:posture"`,
    /// [`RESIDUAL_TERM`]), if there is one.
    pub fn row(&self, term: &str) -> Option<&AnovaRow> {
        self.rows.iter().find(|r| r.term == term)
    }
}

/// Two-way ANOVA with interaction of response `y` on factors `a` and `b` (balanced design).
///
/// Factor levels are given as labels (any strings), one per observation; level order = first
/// appearance. `name_a` and `name_b` name the factors in the table and in error messages. The
/// sums of squares are in the units of `y` squared; see the [module docs](self) for the
/// formulas.
///
/// # Errors
///
/// A factor whose length differs from `y`'s, an empty `y`, a NaN or infinite observation, a
/// factor with fewer than 2 levels, an empty cell, an unbalanced design, one observation per
/// cell (no residual degrees of freedom), every cell constant (F undefined), sums of squares
/// that overflow.
pub fn two_way_anova(
    y: &[f64],
    a: &[&str],
    b: &[&str],
    name_a: &str,
    name_b: &str,
) -> Result<TwoWayAnova, StatsError> {
    for (factor, labels) in [(name_a, a), (name_b, b)] {
        if labels.len() != y.len() {
            return Err(StatsError::FactorLengthMismatch {
                factor: factor.to_owned(),
                labels: labels.len(),
                observations: y.len(),
            });
        }
    }
    if y.is_empty() {
        return Err(StatsError::Empty {
            what: "the response",
        });
    }
    if let Some((index, &value)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(StatsError::NonFiniteObservation { index, value });
    }

    let (levels_a, idx_a) = levels(a);
    let (levels_b, idx_b) = levels(b);
    for (factor, levels) in [(name_a, &levels_a), (name_b, &levels_b)] {
        if levels.len() < 2 {
            return Err(StatsError::TooFewLevels {
                factor: factor.to_owned(),
                levels: levels.iter().map(|s| s.to_string()).collect(),
            });
        }
    }
    let (na, nb) = (levels_a.len(), levels_b.len());

    let cell_name =
        |i: usize, j: usize| format!("{name_a} = {}, {name_b} = {}", levels_a[i], levels_b[j]);
    if na.saturating_mul(nb) > y.len() {
        // Some cell is empty; find the first without allocating na x nb cells (labels that
        // are all distinct would make that quadratic in the number of observations).
        let occupied: HashSet<(usize, usize)> =
            idx_a.iter().copied().zip(idx_b.iter().copied()).collect();
        let (i, j) = (0..na)
            .flat_map(|i| (0..nb).map(move |j| (i, j)))
            .find(|cell| !occupied.contains(cell))
            .unwrap_or((0, 0));
        return Err(StatsError::EmptyCell {
            cell: cell_name(i, j),
        });
    }

    // Observations grouped by cell, row-major (i * nb + j).
    let mut cells: Vec<Vec<f64>> = vec![Vec::new(); na * nb];
    for ((&v, &i), &j) in y.iter().zip(&idx_a).zip(&idx_b) {
        cells[i * nb + j].push(v);
    }
    if let Some(c) = cells.iter().position(Vec::is_empty) {
        return Err(StatsError::EmptyCell {
            cell: cell_name(c / nb, c % nb),
        });
    }
    let n = cells[0].len();
    if let Some(c) = cells.iter().position(|cell| cell.len() != n) {
        return Err(StatsError::Unbalanced {
            cell: cell_name(c / nb, c % nb),
            count: cells[c].len(),
            first_cell: cell_name(0, 0),
            expected: n,
        });
    }
    if n < 2 {
        return Err(StatsError::NoResidualDf);
    }
    if cells.iter().all(|cell| cell.iter().all(|&v| v == cell[0])) {
        return Err(StatsError::ZeroResidualVariance);
    }

    // Pass 1: cell means; then level and grand means as means of cell means (balanced).
    let cell_means: Vec<f64> = cells.iter().map(|cell| mean(cell)).collect();
    let grand_mean = mean(&cell_means);
    let mean_a: Vec<f64> = (0..na)
        .map(|i| mean(&cell_means[i * nb..(i + 1) * nb]))
        .collect();
    let mean_b: Vec<f64> = (0..nb)
        .map(|j| mean(&(0..na).map(|i| cell_means[i * nb + j]).collect::<Vec<_>>()))
        .collect();

    // Pass 2: sums of squared deviations.
    let nf = n as f64;
    let (af, bf) = (na as f64, nb as f64);
    let ss_a = bf * nf * sum_sq_dev(&mean_a, grand_mean);
    let ss_b = af * nf * sum_sq_dev(&mean_b, grand_mean);
    let ss_ab = nf
        * (0..na * nb)
            .map(|c| {
                let d = cell_means[c] - mean_a[c / nb] - mean_b[c % nb] + grand_mean;
                d * d
            })
            .sum::<f64>();
    let ss_e: f64 = cells
        .iter()
        .zip(&cell_means)
        .map(|(cell, &m)| sum_sq_dev(cell, m))
        .sum();
    let total_sum_sq = sum_sq_dev(y, grand_mean);
    if !total_sum_sq.is_finite() || ![ss_a, ss_b, ss_ab, ss_e].iter().all(|s| s.is_finite()) {
        return Err(StatsError::SumOfSquaresOverflow { total_sum_sq });
    }
    if ss_e <= 0.0 {
        // Not reachable with finite data unless every cell is constant (checked above), but
        // never divide by zero.
        return Err(StatsError::ZeroResidualVariance);
    }

    let df_a = af - 1.0;
    let df_b = bf - 1.0;
    let df_ab = df_a * df_b;
    let df_e = af * bf * (nf - 1.0);
    let ms_e = ss_e / df_e;
    let effect = |term: String, df: f64, ss: f64| -> Result<AnovaRow, StatsError> {
        let mean_sq = ss / df;
        let f = mean_sq / ms_e;
        Ok(AnovaRow {
            term,
            df,
            sum_sq: ss,
            mean_sq,
            f: Some(f),
            p: Some(f_survival(f, df, df_e)?),
        })
    };
    let rows = vec![
        effect(name_a.to_owned(), df_a, ss_a)?,
        effect(name_b.to_owned(), df_b, ss_b)?,
        effect(format!("{name_a}:{name_b}"), df_ab, ss_ab)?,
        AnovaRow {
            term: RESIDUAL_TERM.to_owned(),
            df: df_e,
            sum_sq: ss_e,
            mean_sq: ms_e,
            f: None,
            p: None,
        },
    ];

    Ok(TwoWayAnova {
        rows,
        levels_a: levels_a.iter().map(|s| s.to_string()).collect(),
        levels_b: levels_b.iter().map(|s| s.to_string()).collect(),
        n_per_cell: n,
        cell_means: cell_means.chunks(nb).map(<[f64]>::to_vec).collect(),
        total_sum_sq,
        grand_mean,
    })
}

/// P(X > f) for X ~ F(d1, d2), by the survival function (accurate where `1 - cdf` is 0).
pub(crate) fn f_survival(f: f64, d1: f64, d2: f64) -> Result<f64, StatsError> {
    let dist = FisherSnedecor::new(d1, d2).map_err(|e| StatsError::FDistribution {
        d1,
        d2,
        message: e.to_string(),
    })?;
    Ok(if f.is_nan() {
        f64::NAN
    } else if f == f64::INFINITY {
        0.0
    } else if f <= 0.0 {
        1.0
    } else {
        dist.sf(f)
    })
}

/// Distinct labels in order of first appearance, and each label's level index.
fn levels<'a>(labels: &[&'a str]) -> (Vec<&'a str>, Vec<usize>) {
    let mut order: Vec<&str> = Vec::new();
    let mut index: HashMap<&str, usize> = HashMap::new();
    let idx = labels
        .iter()
        .map(|&label| {
            *index.entry(label).or_insert_with(|| {
                order.push(label);
                order.len() - 1
            })
        })
        .collect();
    (order, idx)
}

/// Mean with one correction pass (the mean of the deviations from the first estimate).
fn mean(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let m = values.iter().sum::<f64>() / n;
    m + values.iter().map(|v| v - m).sum::<f64>() / n
}

/// Σ (v − m)².
fn sum_sq_dev(values: &[f64], m: f64) -> f64 {
    values.iter().map(|v| (v - m) * (v - m)).sum()
}
