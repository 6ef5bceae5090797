//! What every repeated-measures table must satisfy: a one-way case computed by hand; a
//! within factor with two levels has both epsilons 1 and an F equal to the square of the
//! paired t over the subjects; the strata add up to the total sum of squares; effect sizes
//! and p-values are in [0, 1], the Greenhouse-Geisser epsilon in [1/df, 1], and Holm's
//! p-values never below the raw ones, on random tables.

use extensor_stats::{WithinTable, holm, paired_contrasts, repeated_measures_anova};
use proptest::prelude::*;

use crate::common::assert_rel;
use crate::rm_common::{REACTION_TIMES, one_way, reaction_times};

/// Four subjects x three conditions, by hand. Condition means 2, 5, 8, subject means 4, 6,
/// 5, 5, grand mean 5:
///
/// - SS_condition = 4 (3² + 0² + 3²) = 72 on 2 df; SS_subject = 3 (1 + 1 + 0 + 0) = 6 on 3;
///   the total Σ (y − 5)² = 11 + 29 + 26 + 18 = 84, so SS_error = 84 − 72 − 6 = 6 on 6 df;
/// - F = 36 / 1 = 36, and for F(2, d) the tail is (1 + 2F/d)^(−d/2) = 13^(−3) = 1/2197;
/// - partial η² = 72/78 = 12/13, generalised η² = 72/(72 + 6 + 6) = 6/7;
/// - the columns' covariance is M / 3 with M = [[2, −1, 2], [−1, 2, 2], [2, 2, 8]]; Box's
///   ε = k²(s̄_d − s̄)² / ((k − 1)(Σ s_ij² − 2k Σ s̄_i² + k² s̄²)) is scale-free, and on M
///   (s̄_d = 4, s̄ = 2, row means 1, 1, 4, Σ s_ij² = 90) it is 9 · 4 / (2 (90 − 6 · 18 +
///   9 · 4)) = 36/36 = 1: the contrasts' covariance is a multiple of the identity, so W = 1,
///   χ² = 0 and p = 1;
/// - Huynh-Feldt uncapped: ((ν + 1) p ε − 2) / (p (ν − p ε)) = (4·2 − 2)/(2 (3 − 2)) = 3.
#[test]
fn a_one_way_case_by_hand() {
    let l = one_way(&[
        [2.0, 4.0, 6.0],
        [3.0, 5.0, 10.0],
        [1.0, 6.0, 8.0],
        [2.0, 5.0, 8.0],
    ]);
    let a = l.a();
    let anova = repeated_measures_anova(&l.y, &l.subject(), &[("condition", &a)]).unwrap();
    let t = &anova.terms[0];
    assert_rel(t.sum_sq, 72.0, 1e-14, "SS condition");
    assert_rel(anova.subject_sum_sq, 6.0, 1e-14, "SS subject");
    assert_rel(t.error_sum_sq, 6.0, 1e-13, "SS error");
    assert_rel(anova.total_sum_sq, 84.0, 1e-14, "total");
    assert_eq!((t.df, t.error_df, anova.subject_df), (2.0, 6.0, 3.0));
    assert_rel(t.f, 36.0, 1e-13, "F");
    assert_rel(t.p, 1.0 / 2197.0, 1e-11, "p");
    assert_rel(t.partial_eta_sq, 12.0 / 13.0, 1e-14, "partial eta^2");
    assert_rel(t.generalized_eta_sq, 6.0 / 7.0, 1e-14, "generalised eta^2");
    let s = &t.sphericity;
    assert_rel(s.gg_epsilon, 1.0, 1e-14, "GG");
    assert_rel(s.hf_epsilon, 3.0, 1e-13, "HF uncapped");
    let m = s.mauchly.as_ref().unwrap();
    assert_rel(m.w, 1.0, 1e-14, "W");
    assert!(m.chi_sq.abs() < 1e-12 && (m.p - 1.0).abs() < 1e-12, "{m:?}");
    assert_rel(s.gg_p, 1.0 / 2197.0, 1e-9, "GG p");
    assert_rel(s.hf_p, 1.0 / 2197.0, 1e-9, "HF p");
    assert_eq!(anova.cell_means, [2.0, 5.0, 8.0]);
}

/// Noise has two levels: one contrast, ε = 1 exactly, and F equals the square of the paired
/// t of each subject's noise effect (mean over the angles of present − absent).
#[test]
fn two_levels_have_epsilon_one_and_f_equal_to_t_squared() {
    let l = reaction_times();
    let (a, b) = (l.a(), l.b());
    let anova =
        repeated_measures_anova(&l.y, &l.subject(), &[("angle", &a), ("noise", &b)]).unwrap();
    let noise = anova.term("noise").unwrap();
    assert_eq!(noise.sphericity.gg_epsilon, 1.0);
    assert_eq!(noise.sphericity.hf_epsilon, 1.0);
    assert_eq!(noise.sphericity.gg_p, noise.p);
    let d: Vec<f64> = REACTION_TIMES
        .iter()
        .map(|r| (r[3] + r[4] + r[5] - r[0] - r[1] - r[2]) / 3.0)
        .collect();
    let n = d.len() as f64;
    let m = d.iter().sum::<f64>() / n;
    let sd = (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let t = m / (sd / n.sqrt());
    assert_rel(noise.f, t * t, 1e-12, "F = t^2");

    // A one-way design with two levels: the same, and the one contrast's paired t is the
    // contrast function's.
    let pairs: Vec<[f64; 2]> = REACTION_TIMES.iter().map(|r| [r[0], r[3]]).collect();
    let l = one_way(&pairs);
    let a = l.a();
    let table = WithinTable::new(&l.y, &l.subject(), &[("noise", &a)]).unwrap();
    let anova = repeated_measures_anova(&l.y, &l.subject(), &[("noise", &a)]).unwrap();
    let c = paired_contrasts(&table, 0.95).unwrap();
    assert_eq!(c.len(), 1);
    assert_rel(anova.terms[0].f, c[0].t * c[0].t, 1e-12, "F = t^2, one way");
    assert_rel(anova.terms[0].p, c[0].p, 1e-9, "same p");
    assert_eq!(anova.terms[0].sphericity.hf_epsilon, 1.0);
}

#[test]
fn holm_matches_its_definition_and_never_lowers_a_p_value() {
    // p.adjust(c(0.01, 0.04, 0.03, 0.5), "holm") = 0.04 0.09 0.09 0.5 in R: sorted 0.01,
    // 0.03, 0.04, 0.5 times 4, 3, 2, 1 = 0.04, 0.09, 0.08 -> 0.09 (running max), 0.5.
    let h = holm(&[0.01, 0.04, 0.03, 0.5]);
    for (x, want) in h.iter().zip([0.04, 0.09, 0.09, 0.5]) {
        assert!((x - want).abs() < 1e-15, "{h:?}");
    }
    assert_eq!(holm(&[0.6, 0.7]), [1.0, 1.0]);
    assert!(holm(&[f64::NAN, 0.01])[0].is_nan());
    assert_eq!(holm(&[f64::NAN, 0.01])[1], 0.01);
}

/// A random balanced table: n subjects x a x b cells, values from `v`.
fn table(
    n: usize,
    a: usize,
    b: usize,
    v: &[f64],
) -> (Vec<f64>, Vec<String>, Vec<String>, Vec<String>) {
    let (mut y, mut s, mut fa, mut fb) = (vec![], vec![], vec![], vec![]);
    let mut k = 0;
    for subject in 0..n {
        for i in 0..a {
            for j in 0..b {
                y.push(v[k % v.len()] + (k / v.len()) as f64 * 0.37);
                k += 1;
                s.push(format!("s{subject}"));
                fa.push(format!("a{i}"));
                fb.push(format!("b{j}"));
            }
        }
    }
    (y, s, fa, fb)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_tables_keep_every_bound(
        n in 2usize..9, a in 2usize..5, b in 2usize..4,
        v in prop::collection::vec(-50.0f64..50.0, 7..40),
    ) {
        let (y, s, fa, fb) = table(n, a, b, &v);
        let sr: Vec<&str> = s.iter().map(String::as_str).collect();
        let ar: Vec<&str> = fa.iter().map(String::as_str).collect();
        let br: Vec<&str> = fb.iter().map(String::as_str).collect();
        let Ok(anova) = repeated_measures_anova(&y, &sr, &[("A", &ar), ("B", &br)]) else {
            // A term whose error is 0 is refused (checked in rm_anova_errors.rs).
            return Ok(());
        };
        let parts = anova.subject_sum_sq
            + anova.terms.iter().map(|t| t.sum_sq + t.error_sum_sq).sum::<f64>();
        prop_assert!((parts - anova.total_sum_sq).abs() <= 1e-9 * anova.total_sum_sq.max(1.0));
        for t in &anova.terms {
            for x in [t.partial_eta_sq, t.generalized_eta_sq, t.p, t.sphericity.gg_p, t.sphericity.hf_p] {
                prop_assert!((0.0..=1.0).contains(&x), "{} {x}", t.term);
            }
            prop_assert!(t.generalized_eta_sq <= t.partial_eta_sq + 1e-15);
            let eps = t.sphericity.gg_epsilon;
            prop_assert!(eps >= 1.0 / t.df - 1e-12 && eps <= 1.0, "{} GG {eps}", t.term);
            // Past the body of the distribution fewer degrees of freedom make the test less
            // significant (near F = 1 they need not).
            if t.f > 3.0 {
                prop_assert!(t.sphericity.gg_p >= t.p * (1.0 - 1e-9));
                prop_assert!(t.sphericity.gg_p >= t.sphericity.hf_p * (1.0 - 1e-9));
            }
            if let Some(m) = &t.sphericity.mauchly {
                prop_assert!(m.w > 0.0 && m.w <= 1.0 + 1e-12 && (0.0..=1.0).contains(&m.p));
            }
        }
        let table = WithinTable::new(&y, &sr, &[("A", &ar), ("B", &br)]).unwrap();
        for c in paired_contrasts(&table, 0.95).unwrap() {
            prop_assert!(c.p_holm >= c.p && c.p_holm <= 1.0);
            prop_assert!(c.ci_low <= c.mean_difference && c.mean_difference <= c.ci_high);
        }
    }
}

/// The generalised η² does not depend on the design (Olejnik and Algina 2003 built it so):
/// with one observation per subject and cell, the between-subjects residual pools the
/// subjects and every term x subject error, which is the repeated-measures denominator
/// less the effect, so the repeated-measures generalised η² equals the between-subjects
/// partial (= generalised) η² of the same observations.
#[test]
fn generalised_eta_squared_is_the_same_in_both_designs() {
    use extensor_stats::{between_effect_sizes, two_way_anova};
    let l = reaction_times();
    let (a, b) = (l.a(), l.b());
    let rm = repeated_measures_anova(&l.y, &l.subject(), &[("angle", &a), ("noise", &b)]).unwrap();
    let between = two_way_anova(&l.y, &a, &b, "angle", "noise").unwrap();
    for (t, e) in rm.terms.iter().zip(between_effect_sizes(&between)) {
        assert_eq!(t.term, e.term);
        assert_rel(t.generalized_eta_sq, e.generalized_eta_sq, 1e-13, &t.term);
        assert_rel(e.generalized_eta_sq, e.partial_eta_sq, 0.0, &t.term);
    }
    // Angle: 289920 / (289920 + 453240), the residual 292140 + 64080 + 76140 + 20880.
    assert_rel(
        rm.terms[0].generalized_eta_sq,
        289920.0 / 743160.0,
        1e-13,
        "angle",
    );
}
