//! The one error type of the crate: what is wrong with the input, said precisely.

use thiserror::Error;

/// Why a statistic or a geometric quantity could not be computed.
///
/// Every function of the crate returns this instead of panicking; each message names the
/// offending observation, factor, level or cell.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StatsError {
    /// An input slice that must hold at least one value is empty.
    #[error("{what} is empty")]
    Empty {
        /// Which input, e.g. "the response" or "the data".
        what: &'static str,
    },

    /// A factor has a different number of labels than the response has observations.
    #[error(
        "factor `{factor}` has {labels} labels but the response has {observations} observations"
    )]
    FactorLengthMismatch {
        /// Name of the factor.
        factor: String,
        /// Number of labels given for the factor.
        labels: usize,
        /// Number of observations of the response.
        observations: usize,
    },

    /// An observation of the response is NaN or infinite.
    #[error("observation {index} of the response is {value}; every observation must be finite")]
    NonFiniteObservation {
        /// Index of the observation in the response slice (0-based).
        index: usize,
        /// The offending value.
        value: f64,
    },

    /// A factor has fewer than two levels, so it has no effect to test.
    #[error(
        "factor `{factor}` has {} level(s) ({}); a two-way ANOVA needs at least 2 levels per factor",
        .levels.len(),
        .levels.join(", ")
    )]
    TooFewLevels {
        /// Name of the factor.
        factor: String,
        /// The levels it has (in order of first appearance).
        levels: Vec<String>,
    },

    /// A combination of levels has no observation.
    #[error("cell ({cell}) has no observation")]
    EmptyCell {
        /// The cell, as `A = level, B = level` with the factors' names.
        cell: String,
    },

    /// The cells do not all hold the same number of observations.
    #[error(
        "unbalanced design: cell ({cell}) has {count} observations but cell ({first_cell}) has \
         {expected}; every cell must have the same number"
    )]
    Unbalanced {
        /// The first cell whose count differs, as `A = level, B = level`.
        cell: String,
        /// Number of observations in that cell.
        count: usize,
        /// The reference cell (first level of each factor), as `A = level, B = level`.
        first_cell: String,
        /// Number of observations in the reference cell.
        expected: usize,
    },

    /// Every cell has a single observation, so there are no residual degrees of freedom.
    #[error(
        "every cell has exactly 1 observation, which leaves no residual degrees of freedom; \
         the interaction model needs at least 2 observations per cell"
    )]
    NoResidualDf,

    /// Every cell is constant: the residual sum of squares is 0 and the F ratios are undefined.
    #[error(
        "every cell is constant (residual sum of squares = 0), so the F statistics and p-values \
         are undefined"
    )]
    ZeroResidualVariance,

    /// The sums of squares overflowed to infinity (response values too large in magnitude).
    #[error(
        "the sums of squares are not finite (total = {total_sum_sq}): the response values are too \
         large in magnitude"
    )]
    SumOfSquaresOverflow {
        /// The total sum of squares as computed.
        total_sum_sq: f64,
    },

    /// The F distribution could not be built for the given degrees of freedom.
    #[error("F distribution with ({d1}, {d2}) degrees of freedom: {message}")]
    FDistribution {
        /// Numerator degrees of freedom.
        d1: f64,
        /// Denominator degrees of freedom.
        d2: f64,
        /// What statrs reported.
        message: String,
    },

    /// A data value given to a percentile is NaN or infinite.
    #[error("data value {index} is {value}; percentiles need finite values")]
    NonFiniteData {
        /// Index of the value in the data slice (0-based).
        index: usize,
        /// The offending value.
        value: f64,
    },

    /// A requested quantile is NaN or outside [0, 1].
    #[error("quantile {q} is not in [0, 1] (give 0.05 for the 5th percentile)")]
    QuantileOutOfRange {
        /// The offending quantile.
        q: f64,
    },

    /// A point given to the convex hull has a NaN or infinite coordinate.
    #[error("point {index} is ({x}, {y}); hull points must be finite")]
    NonFinitePoint {
        /// Index of the point in the input slice (0-based).
        index: usize,
        /// Its first coordinate.
        x: f64,
        /// Its second coordinate.
        y: f64,
    },

    /// A vector given to an angle has a NaN or infinite component.
    #[error("vector `{which}` is ({x}, {y}); an angle needs finite vectors")]
    NonFiniteVector {
        /// Which argument, `u` or `v`.
        which: &'static str,
        /// Its first component.
        x: f64,
        /// Its second component.
        y: f64,
    },

    /// A vector given to an angle is zero, so it has no direction.
    #[error("vector `{which}` is zero; an angle needs two non-zero vectors")]
    ZeroVector {
        /// Which argument, `u` or `v`.
        which: &'static str,
    },
    /// A repeated-measures design was given no within-subject factor, or more than two.
    #[error(
        "a repeated-measures ANOVA here takes one or two within-subject factors, not {factors}"
    )]
    WithinFactorCount {
        /// How many factors were given.
        factors: usize,
    },

    /// Every observation belongs to one subject, so nothing varies between subjects and no
    /// within-subject error term exists.
    #[error(
        "every observation belongs to subject {subject}: a repeated-measures ANOVA needs at \
         least 2 subjects"
    )]
    SingleSubject {
        /// The one subject.
        subject: String,
    },

    /// A subject has no observation in some cell of the within-subject design.
    #[error(
        "subject {subject} has no observation in cell{} {}{}; a repeated-measures ANOVA needs \
         every subject observed once in every cell",
        if .cells.len() == 1 { "" } else { "s" },
        .cells.join(", "),
        if *.others == 0 { String::new() } else { format!(" (and {} other subject(s) lack cells too)", .others) }
    )]
    MissingCell {
        /// The first subject (in order of appearance) that lacks a cell.
        subject: String,
        /// Its missing cells, each as `(A = level, B = level)`.
        cells: Vec<String>,
        /// How many other subjects lack some cell.
        others: usize,
    },

    /// A subject is observed more than once in one cell of the within-subject design.
    #[error(
        "subject {subject} is observed {count} times in cell ({cell}); a repeated-measures \
         ANOVA needs every subject observed once in every cell (average the replicates first)"
    )]
    DuplicateCell {
        /// The subject.
        subject: String,
        /// The cell, as `A = level, B = level`.
        cell: String,
        /// How many times it is observed there.
        count: usize,
    },

    /// A within-subject term's error (term x subject) sum of squares is 0: its F is undefined.
    #[error(
        "the error term of `{term}` (its interaction with the subjects) has sum of squares 0: \
         every subject shows the same {term} effect, so its F statistic is undefined"
    )]
    ZeroErrorVariance {
        /// The term.
        term: String,
    },

    /// An argument of a distribution or power computation is out of its domain.
    #[error("{what} = {value}: {expected}")]
    OutOfDomain {
        /// Which argument (e.g. "the noncentrality").
        what: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
}
