//! The two-way ANOVA against published worked examples, to 1e-6 relative (it agrees to
//! ~1e-12), and its printed table against R's, character for character.
//!
//! The expected digits come from two independent implementations that agree with each
//! other to ~1e-13 relative: R 4.2.2 (Debian r-base-core, `summary(aov(y ~ A * B))`) and
//! statsmodels 0.15.0 (`anova_lm(ols("y ~ C(A)*C(B)", df).fit(), typ=2)`, pandas 3.1.2,
//! numpy 2.4.6). `scripts/reference/reference.R` and `reference.py` print them again from
//! the same data (their README says how to run them). Rerun with those versions, R gives
//! the warpbreaks and battery digits below bit for bit (the battery's residual SS, held as
//! the book's exact 18230.75, to 1e-15) and statsmodels to 3e-14; on the study's shape both
//! agree with the digits below to 1e-13 on SS and F and to 1.2e-11 on the p-values.

use extensor_stats::{RESIDUAL_TERM, TwoWayAnova, format_anova_table, two_way_anova};

use crate::common::{BATTERY, WARPBREAKS, assert_rel, battery_factors, warpbreaks_factors};

/// (term, df, sum_sq, mean_sq, F, p) of a reference table.
type Expected = [(&'static str, f64, f64, f64, Option<f64>, Option<f64>); 4];

fn check(anova: &TwoWayAnova, expected: &Expected, tol: f64) {
    assert_eq!(anova.rows.len(), 4);
    for (row, &(term, df, ss, ms, f, p)) in anova.rows.iter().zip(expected) {
        assert_eq!(row.term, term);
        assert_eq!(row.df, df, "{term} df");
        assert_rel(row.sum_sq, ss, tol, &format!("{term} sum_sq"));
        assert_rel(row.mean_sq, ms, tol, &format!("{term} mean_sq"));
        match (row.f, f, row.p, p) {
            (Some(rf), Some(f), Some(rp), Some(p)) => {
                assert_rel(rf, f, tol, &format!("{term} F"));
                assert_rel(rp, p, tol, &format!("{term} p"));
            }
            (None, None, None, None) => {}
            other => panic!("{term}: F and p presence differ: {other:?}"),
        }
    }
}

/// R's `warpbreaks` (datasets package; `?warpbreaks`, from Tippett, L. H. C. (1950)
/// Technological Applications of Statistics, Wiley, p. 106), the example of R's `?aov`:
/// `summary(aov(breaks ~ wool * tension, data = warpbreaks))`. Expected values from R 4.2.2;
/// statsmodels 0.15.0 gives the same to 1e-13.
#[test]
fn warpbreaks_matches_r() {
    let (wool, tension) = warpbreaks_factors();
    let anova = two_way_anova(&WARPBREAKS, &wool, &tension, "wool", "tension").unwrap();
    let expected: Expected = [
        (
            "wool",
            1.0,
            450.6666666666669,
            450.6666666666669,
            Some(3.765288361118633),
            Some(0.05821297595955979),
        ),
        (
            "tension",
            2.0,
            2034.259259259258,
            1017.129629629629,
            Some(8.498046648358017),
            Some(0.0006926209367134451),
        ),
        (
            "wool:tension",
            2.0,
            1002.7777777777762,
            501.3888888888881,
            Some(4.189068966851035),
            Some(0.02104419072786319),
        ),
        (
            RESIDUAL_TERM,
            48.0,
            5745.111111111113,
            119.68981481481485,
            None,
            None,
        ),
    ];
    check(&anova, &expected, 1e-6);
    check(&anova, &expected, 1e-11);
    assert_eq!(anova.levels_a, ["A", "B"]);
    assert_eq!(anova.levels_b, ["L", "M", "H"]);
    assert_eq!(anova.n_per_cell, 9);
    // Exact rationals: the grand mean is 1520/54, the residual SS 51706/9.
    assert_rel(anova.grand_mean, 1520.0 / 54.0, 1e-14, "grand mean");
    assert_rel(anova.rows[3].sum_sq, 51706.0 / 9.0, 1e-13, "SS_E");
    // Cell mean of (A, L): (26+30+54+25+70+52+51+26+67)/9 = 401/9.
    assert_rel(anova.cell_means[0][0], 401.0 / 9.0, 1e-14, "mean of A, L");
}

/// Montgomery, D. C., Design and Analysis of Experiments (Wiley), Chapter 5, Example 5.1:
/// the battery design experiment, effective life (h) by material type x temperature, 3 x 3
/// with 4 replicates. The book's ANOVA table gives SS 10,683.72 / 39,118.72 / 9,613.78 /
/// 18,230.75 (total 77,646.97), F 7.91 / 28.97 / 3.56 and P 0.0020 / < 0.0001 / 0.0186;
/// the full digits checked here are R 4.2.2's (statsmodels 0.15.0 agrees to 1e-13).
#[test]
fn montgomery_battery_matches_book_and_r() {
    let (material, temperature) = battery_factors();
    let anova =
        two_way_anova(&BATTERY, &material, &temperature, "material", "temperature").unwrap();
    let expected: Expected = [
        (
            "material",
            2.0,
            10683.722222222206,
            5341.861111111103,
            Some(7.911372269380028),
            Some(0.0019760825909075305),
        ),
        (
            "temperature",
            2.0,
            39118.72222222224,
            19559.36111111112,
            Some(28.967691949042184),
            Some(1.908595897433173e-07),
        ),
        (
            "material:temperature",
            4.0,
            9613.777777777774,
            2403.4444444444434,
            Some(3.5595354003538002),
            Some(0.018611168188941686),
        ),
        (RESIDUAL_TERM, 27.0, 18230.75, 675.2129629629623, None, None),
    ];
    check(&anova, &expected, 1e-6);
    check(&anova, &expected, 1e-11);
    // The book's rounded figures.
    let book_ss = [10683.72, 39118.72, 9613.78, 18230.75];
    for (row, ss) in anova.rows.iter().zip(book_ss) {
        assert!(
            (row.sum_sq - ss).abs() < 0.005,
            "{}: {}",
            row.term,
            row.sum_sq
        );
    }
    assert!((anova.total_sum_sq - 77646.97).abs() < 0.005);
    let book_f = [7.91, 28.97, 3.56];
    for (row, f) in anova.rows.iter().zip(book_f) {
        assert!((row.f.unwrap() - f).abs() < 0.005, "{}", row.term);
    }
    assert!((anova.rows[0].p.unwrap() - 0.0020).abs() < 0.00005);
    assert!(anova.rows[1].p.unwrap() < 0.0001);
    assert!((anova.rows[2].p.unwrap() - 0.0186).abs() < 0.00005);
}

/// `print(summary(aov(breaks ~ wool * tension, data = warpbreaks)))`, R 4.2.2, UTF-8
/// locale, default options; copied from R's output.
#[test]
fn warpbreaks_table_prints_as_r() {
    let (wool, tension) = warpbreaks_factors();
    let anova = two_way_anova(&WARPBREAKS, &wool, &tension, "wool", "tension").unwrap();
    let r = "             Df Sum Sq Mean Sq F value   Pr(>F)    \n\
             wool          1    451   450.7   3.765 0.058213 .  \n\
             tension       2   2034  1017.1   8.498 0.000693 ***\n\
             wool:tension  2   1003   501.4   4.189 0.021044 *  \n\
             Residuals    48   5745   119.7                     \n\
             ---\n\
             Signif. codes:  0 ‘***’ 0.001 ‘**’ 0.01 ‘*’ 0.05 ‘.’ 0.1 ‘ ’ 1\n";
    assert_eq!(format_anova_table(&anova), r);
    assert_eq!(anova.to_string(), r);
}

/// R 4.2.2's print of the battery table: integers after `zapsmall`, a p-value in scientific
/// notation printed apart from the fixed ones.
#[test]
fn battery_table_prints_as_r() {
    let (material, temperature) = battery_factors();
    let anova =
        two_way_anova(&BATTERY, &material, &temperature, "material", "temperature").unwrap();
    let r = "                     Df Sum Sq Mean Sq F value   Pr(>F)    \n\
             material              2  10684    5342   7.911  0.00198 ** \n\
             temperature           2  39119   19559  28.968 1.91e-07 ***\n\
             material:temperature  4   9614    2403   3.560  0.01861 *  \n\
             Residuals            27  18231     675                     \n\
             ---\n\
             Signif. codes:  0 ‘***’ 0.001 ‘**’ 0.01 ‘*’ 0.05 ‘.’ 0.1 ‘ ’ 1\n";
    assert_eq!(format_anova_table(&anova), r);
}

/// The study's shape: 4 bundles x 3 postures x 60 parameter sets (720 observations, 12
/// cells, residual df 708), mean forces ~0.8 N with differences of a few hundredths and a
/// deterministic "noise". Main-effect p-values far below 1e-16 (where `1 - cdf` would give
/// 0) and a null interaction. Expected digits from statsmodels 0.15.0; rerun by
/// `scripts/reference/reference.py` it gives them to 3e-14 on SS and F and to 6e-12 on the
/// p-values (not bit for bit: its sums run in another order), and R 4.2.2
/// (`reference.R`) to 1e-13 and 1.2e-11 (the p of 1e-121).
#[test]
fn study_shape_matches_statsmodels_and_r() {
    let bundles = ["ui_medial", "ri_medial", "ue_lateral", "re_lateral"];
    let postures = ["extension", "mid-flexion", "flexion"];
    let (mut y, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..60 {
        for (j, posture) in postures.iter().enumerate() {
            for (i, bundle) in bundles.iter().enumerate() {
                let (kf, i, j) = (k as f64, i as f64, j as f64);
                y.push(
                    0.8 + 0.02 * i
                        + 0.05 * j
                        + 0.004 * i * j
                        + 0.05 * (kf * 1.3 + i * 0.7 + j * 0.4).sin()
                        + 0.03 * (((k * k) as f64) * 0.37).cos(),
                );
                a.push(*bundle);
                b.push(*posture);
            }
        }
    }
    let anova = two_way_anova(&y, &a, &b, "bundle", "posture").unwrap();
    let expected = [
        (
            "bundle",
            3.0,
            0.5023916739320734,
            94.6187509636577,
            1.6833706059786256e-51,
        ),
        (
            "posture",
            2.0,
            1.4952046520761835,
            422.4026908344836,
            1.8044525654502535e-121,
        ),
        (
            "bundle:posture",
            6.0,
            0.008382697560584625,
            0.7893844723587696,
            0.5783735088718681,
        ),
    ];
    for (row, (term, df, ss, f, p)) in anova.rows.iter().zip(expected) {
        assert_eq!((row.term.as_str(), row.df), (term, df));
        assert_rel(row.sum_sq, ss, 1e-10, &format!("{term} SS"));
        assert_rel(row.f.unwrap(), f, 1e-10, &format!("{term} F"));
        assert_rel(row.p.unwrap(), p, 1e-8, &format!("{term} p"));
    }
    assert_eq!(anova.rows[3].df, 708.0);
    assert_rel(anova.rows[3].sum_sq, 1.2530754616863307, 1e-10, "SS_E");
    // R 4.2.2: `d$bundle`, `d$posture` factors in this order, then
    // `print(summary(aov(y ~ bundle * posture, data = d)))`.
    let r = "                Df Sum Sq Mean Sq F value Pr(>F)    \n\
             bundle           3 0.5024  0.1675  94.619 <2e-16 ***\n\
             posture          2 1.4952  0.7476 422.403 <2e-16 ***\n\
             bundle:posture   6 0.0084  0.0014   0.789  0.578    \n\
             Residuals      708 1.2531  0.0018                   \n\
             ---\n\
             Signif. codes:  0 ‘***’ 0.001 ‘**’ 0.01 ‘*’ 0.05 ‘.’ 0.1 ‘ ’ 1\n";
    assert_eq!(format_anova_table(&anova), r);
}
