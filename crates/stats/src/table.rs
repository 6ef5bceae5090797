//! The two-way ANOVA table as text, laid out as R's `summary(aov(y ~ A * B))` prints it.

use std::fmt;

use crate::anova::{RESIDUAL_TERM, TwoWayAnova};
use crate::r_format::{format_pval, format_real, round, stars, zapsmall};

/// R's significance legend, printed under the table when a star is shown.
const LEGEND: &str = "Signif. codes:  0 ‘***’ 0.001 ‘**’ 0.01 ‘*’ 0.05 ‘.’ 0.1 ‘ ’ 1";

/// The table as R 4's `print(summary(aov(y ~ A * B)))` prints it (with R's default
/// `options(digits = 7)`, so 4 significant digits).
///
/// Columns `Df`, `Sum Sq`, `Mean Sq`, `F value`, `Pr(>F)` and, when some p < 0.1, the
/// significance stars (`***` p ≤ 0.001, `**` ≤ 0.01, `*` ≤ 0.05, `.` ≤ 0.1) and R's legend.
/// Sums of squares and mean squares are rounded as R's `zapsmall` does, F to 3 decimals,
/// p-values below machine epsilon print as `<2e-16`. Term names are padded to the longest;
/// the residual row is labelled `Residuals`, as R labels it. Every line ends with `\n`.
/// Unlike R, lines are never wrapped at 80 columns.
pub fn format_anova_table(anova: &TwoWayAnova) -> String {
    let rows: Vec<RowView> = anova
        .rows
        .iter()
        .map(|r| RowView {
            name: if r.term == RESIDUAL_TERM && r.f.is_none() {
                "Residuals"
            } else {
                r.term.as_str()
            },
            df: r.df,
            sum_sq: r.sum_sq,
            mean_sq: r.mean_sq,
            f: r.f,
            p: r.p,
        })
        .collect();
    format_rows(&rows)
}

/// One row of a table laid out by [`format_rows`].
pub(crate) struct RowView<'a> {
    /// The row's label.
    pub name: &'a str,
    /// Degrees of freedom.
    pub df: f64,
    /// Sum of squares.
    pub sum_sq: f64,
    /// Mean square.
    pub mean_sq: f64,
    /// F, if the row is tested.
    pub f: Option<f64>,
    /// p, if the row is tested.
    pub p: Option<f64>,
}

/// The rows laid out as R's `print.summary.aov` lays out one table (see
/// [`format_anova_table`]), with the legend when a star is shown.
pub(crate) fn format_rows(rows: &[RowView]) -> String {
    let names: Vec<&str> = rows.iter().map(|r| r.name).collect();

    let column = |values: Vec<f64>, zap: bool| {
        let values = if zap { zapsmall(&values, 4) } else { values };
        format_real(&values.into_iter().map(Some).collect::<Vec<_>>(), 4)
    };
    let df = column(rows.iter().map(|r| r.df).collect(), false);
    let sum_sq = column(rows.iter().map(|r| r.sum_sq).collect(), true);
    let mean_sq = column(rows.iter().map(|r| r.mean_sq).collect(), true);
    let f_values: Vec<Option<f64>> = rows.iter().map(|r| r.f.map(|f| round(f, 3))).collect();
    let f_value: Vec<String> = format_real(&f_values, 4)
        .into_iter()
        .zip(&f_values)
        .map(|(s, f)| if f.is_some() { s } else { String::new() })
        .collect();
    let mut p_value = vec![String::new(); rows.len()];
    let tested: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].p.is_some()).collect();
    let ps: Vec<f64> = tested.iter().filter_map(|&i| rows[i].p).collect();
    for (&i, s) in tested.iter().zip(format_pval(&ps, 3, f64::EPSILON)) {
        p_value[i] = s;
    }

    let mut columns: Vec<(&str, Vec<String>)> = vec![
        ("Df", df),
        ("Sum Sq", sum_sq),
        ("Mean Sq", mean_sq),
        ("F value", f_value),
        ("Pr(>F)", p_value),
    ];
    let show_stars = ps.iter().any(|&p| p < 0.1);
    if show_stars {
        let signif: Vec<&str> = rows.iter().map(|r| r.p.map_or("", stars)).collect();
        let width = signif.iter().map(|s| s.len()).max().unwrap_or(0);
        columns.push(("", signif.iter().map(|s| format!("{s:<width$}")).collect()));
    }
    let mut out = layout(&names, &columns);
    if show_stars {
        out.push_str("---\n");
        out.push_str(LEGEND);
        out.push('\n');
    }
    out
}

/// Row labels left-aligned and padded to the longest, then each column right-aligned to
/// its widest cell or header, one space apart; a header line first; every line ends with
/// `\n`.
pub(crate) fn layout(names: &[&str], columns: &[(&str, Vec<String>)]) -> String {
    let name_width = names.iter().map(|s| s.chars().count()).max().unwrap_or(0);
    let widths: Vec<usize> = columns
        .iter()
        .map(|(header, cells)| {
            cells
                .iter()
                .map(|s| s.chars().count())
                .chain([header.chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = format!("{:name_width$}", "");
    for ((header, _), width) in columns.iter().zip(&widths) {
        out.push_str(&format!(" {header:>width$}"));
    }
    out.push('\n');
    for (i, name) in names.iter().enumerate() {
        out.push_str(&format!("{name:<name_width$}"));
        for ((_, cells), width) in columns.iter().zip(&widths) {
            out.push_str(&format!(" {:>width$}", cells[i]));
        }
        out.push('\n');
    }
    out
}

impl fmt::Display for TwoWayAnova {
    /// The table as [`format_anova_table`] lays it out.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&format_anova_table(self))
    }
}
