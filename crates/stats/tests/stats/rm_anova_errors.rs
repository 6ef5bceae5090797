//! A table a repeated-measures ANOVA cannot use is refused with a message that says what is
//! wrong: which subject lacks which cell, a subject seen twice in a cell, a single subject,
//! a non-finite response, a term whose error is 0.

use extensor_stats::{StatsError, repeated_measures_anova};

use crate::rm_common::reaction_times;

fn without(k: &[usize]) -> (Vec<f64>, Vec<String>, Vec<String>, Vec<String>) {
    let l = reaction_times();
    let keep = |i: &usize| !k.contains(i);
    (
        (0..l.y.len()).filter(keep).map(|i| l.y[i]).collect(),
        (0..l.y.len())
            .filter(keep)
            .map(|i| l.subject[i].clone())
            .collect(),
        (0..l.y.len())
            .filter(keep)
            .map(|i| l.a[i].clone())
            .collect(),
        (0..l.y.len())
            .filter(keep)
            .map(|i| l.b[i].clone())
            .collect(),
    )
}

fn run(y: &[f64], s: &[String], a: &[String], b: &[String]) -> Result<(), StatsError> {
    let s: Vec<&str> = s.iter().map(String::as_str).collect();
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let b: Vec<&str> = b.iter().map(String::as_str).collect();
    repeated_measures_anova(y, &s, &[("angle", &a), ("noise", &b)]).map(|_| ())
}

#[test]
fn a_missing_cell_names_the_subject_and_the_cell() {
    // Subject 3's (8, present) is observation 2 * 6 + 5.
    let (y, s, a, b) = without(&[17]);
    let err = run(&y, &s, &a, &b).unwrap_err();
    assert_eq!(
        err.to_string(),
        "subject 3 has no observation in cell (angle = 8, noise = present); a repeated-measures \
         ANOVA needs every subject observed once in every cell"
    );
    // Two cells of subject 5 and one of subject 9.
    let (y, s, a, b) = without(&[24, 25, 48]);
    let err = run(&y, &s, &a, &b).unwrap_err();
    assert_eq!(
        err,
        StatsError::MissingCell {
            subject: "5".into(),
            cells: vec![
                "(angle = 0, noise = absent)".into(),
                "(angle = 4, noise = absent)".into()
            ],
            others: 1
        }
    );
    assert!(
        err.to_string()
            .contains("(and 1 other subject(s) lack cells too)"),
        "{err}"
    );
}

#[test]
fn a_cell_observed_twice_is_refused() {
    let l = reaction_times();
    let (mut y, mut s, mut a, mut b) = (l.y, l.subject, l.a, l.b);
    y.push(500.0);
    s.push("2".into());
    a.push("4".into());
    b.push("absent".into());
    let err = run(&y, &s, &a, &b).unwrap_err();
    assert_eq!(
        err.to_string(),
        "subject 2 is observed 2 times in cell (angle = 4, noise = absent); a repeated-measures \
         ANOVA needs every subject observed once in every cell (average the replicates first)"
    );
}

#[test]
fn a_single_subject_is_refused() {
    let (y, s, a, b) = without(&(6..60).collect::<Vec<_>>());
    let err = run(&y, &s, &a, &b).unwrap_err();
    assert_eq!(
        err.to_string(),
        "every observation belongs to subject 1: a repeated-measures ANOVA needs at least 2 subjects"
    );
}

#[test]
fn a_non_finite_response_names_the_observation() {
    let l = reaction_times();
    let mut y = l.y.clone();
    y[11] = f64::NAN;
    let err = run(&y, &l.subject, &l.a, &l.b).unwrap_err();
    assert!(
        matches!(err, StatsError::NonFiniteObservation { index: 11, .. }),
        "{err}"
    );
}

#[test]
fn lengths_factor_counts_and_levels_are_checked() {
    let l = reaction_times();
    let s: Vec<&str> = l.subject.iter().map(String::as_str).collect();
    let a: Vec<&str> = l.a.iter().map(String::as_str).collect();
    let err = repeated_measures_anova(&l.y, &s[1..], &[("angle", &a)]).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("factor `the subject column` has 59 labels"),
        "{err}"
    );
    let err = repeated_measures_anova(&l.y, &s, &[]).unwrap_err();
    assert_eq!(err, StatsError::WithinFactorCount { factors: 0 });
    let err = repeated_measures_anova(&l.y, &s, &[("a", &a), ("b", &a), ("c", &a)]).unwrap_err();
    assert_eq!(err, StatsError::WithinFactorCount { factors: 3 });
    let one = vec!["x"; 60];
    let err = repeated_measures_anova(&l.y, &s, &[("angle", &one)]).unwrap_err();
    assert!(matches!(err, StatsError::TooFewLevels { .. }));
    assert_eq!(
        repeated_measures_anova(&[], &[], &[("angle", &[])]).unwrap_err(),
        StatsError::Empty {
            what: "the response"
        }
    );
}

/// Every subject shows the same effect of the factor (y = subject + level): the error term
/// is 0 and F undefined.
#[test]
fn a_term_without_error_variance_is_refused() {
    let (mut y, mut s, mut a) = (vec![], vec![], vec![]);
    for subject in 0..4 {
        for level in 0..3 {
            y.push(subject as f64 * 10.0 + level as f64);
            s.push(["p", "q", "r", "t"][subject]);
            a.push(["x", "y", "z"][level]);
        }
    }
    let err = repeated_measures_anova(&y, &s, &[("dose", &a)]).unwrap_err();
    assert_eq!(
        err,
        StatsError::ZeroErrorVariance {
            term: "dose".into()
        }
    );
}
