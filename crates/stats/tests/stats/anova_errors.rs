//! Every way a two-way ANOVA input can be wrong gives an error that names what is wrong,
//! never a panic or a table of NaNs.

use extensor_stats::{StatsError, two_way_anova};

/// A balanced 2 x 3 design with 2 observations per cell: labels and a response.
fn design() -> (Vec<f64>, Vec<&'static str>, Vec<&'static str>) {
    let a = vec!["x", "x", "x", "x", "x", "x", "y", "y", "y", "y", "y", "y"];
    let b = vec!["p", "p", "q", "q", "r", "r", "p", "p", "q", "q", "r", "r"];
    let y = vec![1.0, 1.5, 2.0, 2.2, 3.0, 3.9, 1.1, 1.2, 2.8, 2.5, 3.3, 3.4];
    (y, a, b)
}

#[test]
fn the_reference_design_is_valid() {
    let (y, a, b) = design();
    assert!(two_way_anova(&y, &a, &b, "A", "B").is_ok());
}

#[test]
fn factor_length_mismatch_names_the_factor() {
    let (y, a, b) = design();
    let err = two_way_anova(&y, &a[..11], &b, "bundle", "posture").unwrap_err();
    assert_eq!(
        err,
        StatsError::FactorLengthMismatch {
            factor: "bundle".into(),
            labels: 11,
            observations: 12
        }
    );
    assert_eq!(
        err.to_string(),
        "factor `bundle` has 11 labels but the response has 12 observations"
    );
    let err = two_way_anova(&y, &a, &b[..3], "bundle", "posture").unwrap_err();
    assert!(err.to_string().starts_with("factor `posture` has 3 labels"));
    let err = two_way_anova(&y[..5], &a, &b, "bundle", "posture").unwrap_err();
    assert!(matches!(
        err,
        StatsError::FactorLengthMismatch {
            labels: 12,
            observations: 5,
            ..
        }
    ));
}

#[test]
fn empty_input_is_an_error() {
    let err = two_way_anova(&[], &[], &[], "A", "B").unwrap_err();
    assert_eq!(err.to_string(), "the response is empty");
}

#[test]
fn non_finite_response_names_the_observation() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (mut y, a, b) = design();
        y[7] = bad;
        let err = two_way_anova(&y, &a, &b, "A", "B").unwrap_err();
        assert!(matches!(
            err,
            StatsError::NonFiniteObservation { index: 7, .. }
        ));
        assert!(
            err.to_string()
                .starts_with("observation 7 of the response is ")
        );
    }
}

#[test]
fn a_factor_with_one_level_is_an_error() {
    let (y, _, b) = design();
    let a = vec!["only"; 12];
    let err = two_way_anova(&y, &a, &b, "bundle", "posture").unwrap_err();
    assert_eq!(
        err.to_string(),
        "factor `bundle` has 1 level(s) (only); a two-way ANOVA needs at least 2 levels per factor"
    );
    let (y, a, _) = design();
    let b = vec!["flexion"; 12];
    let err = two_way_anova(&y, &a, &b, "bundle", "posture").unwrap_err();
    assert!(matches!(err, StatsError::TooFewLevels { ref factor, .. } if factor == "posture"));
}

#[test]
fn an_empty_cell_names_both_levels() {
    let (y, a, mut b) = design();
    // Cell (y, r) loses both observations to (y, q).
    b[10] = "q";
    b[11] = "q";
    let err = two_way_anova(&y, &a, &b, "bundle", "posture").unwrap_err();
    assert_eq!(
        err.to_string(),
        "cell (bundle = y, posture = r) has no observation"
    );
}

#[test]
fn an_unbalanced_design_names_the_cell_and_counts() {
    let (y, a, mut b) = design();
    // Cell (x, q) gets 3 observations, (x, r) 1.
    b[4] = "q";
    let err = two_way_anova(&y, &a, &b, "bundle", "posture").unwrap_err();
    assert_eq!(
        err.to_string(),
        "unbalanced design: cell (bundle = x, posture = q) has 3 observations but cell \
         (bundle = x, posture = p) has 2; every cell must have the same number"
    );
}

#[test]
fn one_observation_per_cell_leaves_no_residual_df() {
    let y = [1.0, 2.0, 3.0, 4.0];
    let err = two_way_anova(&y, &["a", "a", "b", "b"], &["c", "d", "c", "d"], "A", "B");
    assert_eq!(err.unwrap_err(), StatsError::NoResidualDf);
}

#[test]
fn every_cell_constant_is_an_error() {
    let (_, a, b) = design();
    // Constant cells with different means: SS_E = 0, F undefined. The values 0.1, 0.2, 0.3
    // are chosen so that a naive mean would not reproduce them exactly.
    let y = [0.1, 0.1, 0.2, 0.2, 0.3, 0.3, 0.7, 0.7, 0.1, 0.1, 0.3, 0.3];
    let err = two_way_anova(&y, &a, &b, "A", "B").unwrap_err();
    assert_eq!(err, StatsError::ZeroResidualVariance);
    assert!(
        err.to_string()
            .contains("F statistics and p-values are undefined")
    );
    // A constant response too.
    let err = two_way_anova(&[2.5; 12], &a, &b, "A", "B").unwrap_err();
    assert_eq!(err, StatsError::ZeroResidualVariance);
}

#[test]
fn some_constant_cells_are_fine() {
    let (mut y, a, b) = design();
    y[0] = 4.0;
    y[1] = 4.0;
    y[2] = 4.0;
    y[3] = 4.0;
    let anova = two_way_anova(&y, &a, &b, "A", "B").unwrap();
    // Cells (x, p) and (x, q) hold 4.0 twice each: they add nothing to SS_E, which is the
    // four other cells' sum of (y - mean)^2, each pair contributing (y1 - y2)^2 / 2:
    // (3.0 - 3.9)^2 / 2 + (1.1 - 1.2)^2 / 2 + (2.8 - 2.5)^2 / 2 + (3.3 - 3.4)^2 / 2 = 0.46.
    let ss_e = [(3.0, 3.9), (1.1, 1.2), (2.8, 2.5), (3.3, 3.4)]
        .iter()
        .map(|(p, q): &(f64, f64)| (p - q).powi(2) / 2.0)
        .sum::<f64>();
    assert!((ss_e - 0.46).abs() < 1e-12);
    assert!(
        (anova.rows[3].sum_sq - ss_e).abs() < 1e-12,
        "{}",
        anova.rows[3].sum_sq
    );
    assert_eq!(anova.rows[3].df, 6.0);
    for row in &anova.rows[..3] {
        let f = row.mean_sq / (ss_e / 6.0);
        assert!((row.f.unwrap() - f).abs() < 1e-9 * f, "{}", row.term);
        assert!((0.0..=1.0).contains(&row.p.unwrap()), "{}", row.term);
    }
}

#[test]
fn zero_effect_gives_f_zero_and_p_one() {
    // Both levels of A have the same mean in every column: SS_A = SS_AB = 0.
    let a = ["x", "x", "y", "y", "x", "x", "y", "y"];
    let b = ["p", "p", "p", "p", "q", "q", "q", "q"];
    let y = [1.0, 3.0, 3.0, 1.0, 5.0, 7.0, 7.0, 5.0];
    let anova = two_way_anova(&y, &a, &b, "A", "B").unwrap();
    assert_eq!(anova.rows[0].sum_sq, 0.0);
    assert_eq!(anova.rows[0].f, Some(0.0));
    assert_eq!(anova.rows[0].p, Some(1.0));
    assert_eq!(anova.rows[2].p, Some(1.0));
}

#[test]
fn huge_values_overflow_into_an_error() {
    let (y, a, b) = design();
    let y: Vec<f64> = y.iter().map(|v| v * 1e300).collect();
    let err = two_way_anova(&y, &a, &b, "A", "B").unwrap_err();
    assert!(matches!(err, StatsError::SumOfSquaresOverflow { .. }));
}

#[test]
fn all_distinct_labels_fail_fast_without_a_quadratic_table() {
    // 200,000 observations, each its own level of both factors: 4e10 cells if allocated.
    let n = 200_000;
    let labels: Vec<String> = (0..n).map(|k| k.to_string()).collect();
    let a: Vec<&str> = labels.iter().map(String::as_str).collect();
    let y = vec![1.0; n];
    let err = two_way_anova(&y, &a, &a, "A", "B").unwrap_err();
    assert_eq!(err.to_string(), "cell (A = 0, B = 1) has no observation");
}
