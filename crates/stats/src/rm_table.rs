//! The repeated-measures ANOVA as text: its strata as R's
//! `summary(aov(y ~ A * B + Error(subject / (A * B))))` prints them, then the sphericity
//! tests and corrections and the effect sizes.

use std::fmt::Write as _;

use crate::r_format::{format_pval, format_real};
use crate::rm_anova::RepeatedMeasuresAnova;
use crate::table::{RowView, format_rows, layout};

/// The strata of `anova` exactly as R 4's `print(summary(aov(y ~ A * B + Error(subject /
/// (A * B)))))` prints them (each preceded by an empty line and `Error: STRATUM`, the
/// stratum named by `subject` and the term, `subject:A`), with R's default 4 significant
/// digits; every line ends with `\n`.
pub fn format_rm_strata(anova: &RepeatedMeasuresAnova, subject: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "\nError: {subject}");
    out.push_str(&format_rows(&[RowView {
        name: "Residuals",
        df: anova.subject_df,
        sum_sq: anova.subject_sum_sq,
        mean_sq: anova.subject_sum_sq / anova.subject_df,
        f: None,
        p: None,
    }]));
    for t in &anova.terms {
        let _ = writeln!(out, "\nError: {subject}:{}", t.term);
        out.push_str(&format_rows(&[
            RowView {
                name: &t.term,
                df: t.df,
                sum_sq: t.sum_sq,
                mean_sq: t.mean_sq,
                f: Some(t.f),
                p: Some(t.p),
            },
            RowView {
                name: "Residuals",
                df: t.error_df,
                sum_sq: t.error_sum_sq,
                mean_sq: t.error_mean_sq,
                f: None,
                p: None,
            },
        ]));
    }
    out
}

/// The whole repeated-measures table: [`format_rm_strata`], then Mauchly's tests (terms
/// with more than one degree of freedom), the Greenhouse-Geisser and Huynh-Feldt epsilons
/// with their corrected p-values, and the partial and generalised η², numbers with 4
/// significant digits and p-values as R's `format.pval` shows them.
pub fn format_rm_anova(anova: &RepeatedMeasuresAnova, subject: &str) -> String {
    let mut out = format_rm_strata(anova, subject);
    let col = |v: Vec<f64>| format_real(&v.into_iter().map(Some).collect::<Vec<_>>(), 4);
    let pcol = |v: Vec<f64>| format_pval(&v, 3, f64::EPSILON);

    let tested: Vec<_> = anova
        .terms
        .iter()
        .filter_map(|t| t.sphericity.mauchly.as_ref().map(|m| (t.term.as_str(), m)))
        .collect();
    out.push_str("\nMauchly's test of sphericity\n");
    if tested.is_empty() {
        out.push_str("(every term has one degree of freedom, so it is spherical)\n");
    } else {
        let names: Vec<&str> = tested.iter().map(|(n, _)| *n).collect();
        out.push_str(&layout(
            &names,
            &[
                ("W", col(tested.iter().map(|(_, m)| m.w).collect())),
                (
                    "Chi-sq",
                    col(tested.iter().map(|(_, m)| m.chi_sq).collect()),
                ),
                ("Df", col(tested.iter().map(|(_, m)| m.df).collect())),
                (
                    "Pr(>Chi-sq)",
                    pcol(tested.iter().map(|(_, m)| m.p).collect()),
                ),
            ],
        ));
    }

    let names: Vec<&str> = anova.terms.iter().map(|t| t.term.as_str()).collect();
    let s: Vec<_> = anova.terms.iter().map(|t| &t.sphericity).collect();
    out.push_str("\nGreenhouse-Geisser and Huynh-Feldt corrections\n");
    out.push_str(&layout(
        &names,
        &[
            ("Pr(>F)", pcol(anova.terms.iter().map(|t| t.p).collect())),
            ("GG eps", col(s.iter().map(|s| s.gg_epsilon).collect())),
            ("Pr(>F[GG])", pcol(s.iter().map(|s| s.gg_p).collect())),
            ("HF eps", col(s.iter().map(|s| s.hf_epsilon).collect())),
            ("Pr(>F[HF])", pcol(s.iter().map(|s| s.hf_p).collect())),
        ],
    ));

    out.push_str("\nEffect sizes\n");
    out.push_str(&layout(
        &names,
        &[
            (
                "partial eta^2",
                col(anova.terms.iter().map(|t| t.partial_eta_sq).collect()),
            ),
            (
                "generalised eta^2",
                col(anova.terms.iter().map(|t| t.generalized_eta_sq).collect()),
            ),
        ],
    ));
    out
}
