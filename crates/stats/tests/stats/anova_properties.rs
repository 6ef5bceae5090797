//! Properties every two-way ANOVA table must have: the sums of squares add up to the
//! total; shifting the response changes only the grand mean; scaling it by c scales the
//! sums of squares by c² and leaves F and p alone; the order of the observations does not
//! matter; and no input, however malformed, panics.

use extensor_stats::{TwoWayAnova, two_way_anova};
use proptest::prelude::*;

use crate::common::{BATTERY, WARPBREAKS, assert_rel, battery_factors, warpbreaks_factors};

fn warpbreaks() -> TwoWayAnova {
    let (wool, tension) = warpbreaks_factors();
    two_way_anova(&WARPBREAKS, &wool, &tension, "wool", "tension").unwrap()
}

fn sum_of_terms(anova: &TwoWayAnova) -> f64 {
    anova.rows.iter().map(|r| r.sum_sq).sum()
}

/// Compares two tables row by row: df exactly, SS and MS to `tol` relative to the total, F
/// and p to `tol` relative.
fn assert_same_table(x: &TwoWayAnova, y: &TwoWayAnova, ss_scale: f64, tol: f64) {
    for (r, s) in x.rows.iter().zip(&y.rows) {
        assert_eq!(r.term, s.term);
        assert_eq!(r.df, s.df);
        let abs = tol * x.total_sum_sq * ss_scale;
        assert!((r.sum_sq * ss_scale - s.sum_sq).abs() <= abs, "{}", r.term);
        assert!(
            (r.mean_sq * ss_scale - s.mean_sq).abs() <= abs,
            "{}",
            r.term
        );
        if let (Some(f), Some(g)) = (r.f, s.f) {
            assert_rel(g, f, tol, &format!("{} F", r.term));
            assert_rel(s.p.unwrap(), r.p.unwrap(), tol, &format!("{} p", r.term));
        } else {
            assert_eq!((r.f, r.p, s.f, s.p), (None, None, None, None));
        }
    }
}

#[test]
fn sums_of_squares_add_up_to_the_total() {
    let anova = warpbreaks();
    assert_rel(
        sum_of_terms(&anova),
        anova.total_sum_sq,
        1e-13,
        "warpbreaks",
    );
    let (m, t) = battery_factors();
    let anova = two_way_anova(&BATTERY, &m, &t, "m", "t").unwrap();
    assert_rel(sum_of_terms(&anova), anova.total_sum_sq, 1e-13, "battery");
}

#[test]
fn adding_a_constant_changes_only_the_grand_mean() {
    let (wool, tension) = warpbreaks_factors();
    let base = warpbreaks();
    for shift in [-1000.0, 0.5, 1e6] {
        let y: Vec<f64> = WARPBREAKS.iter().map(|v| v + shift).collect();
        let shifted = two_way_anova(&y, &wool, &tension, "wool", "tension").unwrap();
        // A shift of 1e6 costs ~log10(1e6 / 30) digits of the deviations.
        assert_same_table(&base, &shifted, 1.0, 1e-8);
        assert_rel(shifted.total_sum_sq, base.total_sum_sq, 1e-8, "total");
        assert_rel(
            shifted.grand_mean,
            base.grand_mean + shift,
            1e-14,
            "grand mean",
        );
    }
}

/// Forces of a few newtons that differ in the fourth digit, offset by 1e4: the two-pass
/// computation keeps the table to ~1e-9 (a one-pass Σy² − (Σy)²/n would lose all of it).
#[test]
fn small_differences_on_a_large_offset_keep_their_precision() {
    let (wool, tension) = warpbreaks_factors();
    let small: Vec<f64> = WARPBREAKS.iter().map(|v| 3.0 + v * 1e-4).collect();
    let offset: Vec<f64> = small.iter().map(|v| v + 1e4).collect();
    let a = two_way_anova(&small, &wool, &tension, "wool", "tension").unwrap();
    let b = two_way_anova(&offset, &wool, &tension, "wool", "tension").unwrap();
    assert_same_table(&a, &b, 1.0, 1e-6);
    assert_same_table(&warpbreaks(), &a, 1e-8, 1e-9);
}

#[test]
fn scaling_scales_sums_of_squares_by_c_squared() {
    let (wool, tension) = warpbreaks_factors();
    let base = warpbreaks();
    for c in [-3.7, 1e-3, 2.0, 1e5] {
        let y: Vec<f64> = WARPBREAKS.iter().map(|v| v * c).collect();
        let scaled = two_way_anova(&y, &wool, &tension, "wool", "tension").unwrap();
        assert_same_table(&base, &scaled, c * c, 1e-12);
        assert_rel(
            scaled.total_sum_sq,
            base.total_sum_sq * c * c,
            1e-12,
            "total",
        );
        assert_rel(scaled.grand_mean, base.grand_mean * c, 1e-14, "grand mean");
    }
}

#[test]
fn permuting_observations_leaves_the_table_unchanged() {
    let (wool, tension) = warpbreaks_factors();
    let base = warpbreaks();
    // A fixed permutation: k -> 23 k mod 54 (23 is prime to 54), and the reversal.
    let perms: [Vec<usize>; 2] = [
        (0..54).map(|k| (23 * k) % 54).collect(),
        (0..54).rev().collect(),
    ];
    for perm in perms {
        let y: Vec<f64> = perm.iter().map(|&k| WARPBREAKS[k]).collect();
        let a: Vec<&str> = perm.iter().map(|&k| wool[k]).collect();
        let b: Vec<&str> = perm.iter().map(|&k| tension[k]).collect();
        let permuted = two_way_anova(&y, &a, &b, "wool", "tension").unwrap();
        assert_same_table(&base, &permuted, 1.0, 1e-12);
        // Levels come in order of first appearance, the same set either way.
        let mut levels = permuted.levels_b.clone();
        levels.sort();
        assert_eq!(levels, ["H", "L", "M"]);
        assert_rel(permuted.grand_mean, base.grand_mean, 1e-14, "grand mean");
    }
}

#[test]
fn level_order_is_first_appearance() {
    let (wool, tension) = warpbreaks_factors();
    let y: Vec<f64> = WARPBREAKS.iter().rev().copied().collect();
    let a: Vec<&str> = wool.iter().rev().copied().collect();
    let b: Vec<&str> = tension.iter().rev().copied().collect();
    let anova = two_way_anova(&y, &a, &b, "wool", "tension").unwrap();
    assert_eq!(anova.levels_a, ["B", "A"]);
    assert_eq!(anova.levels_b, ["H", "M", "L"]);
    // cell_means[i][j] follows that order: (B, H) is the mean of the last 9 values.
    let bh: f64 = WARPBREAKS[45..].iter().sum::<f64>() / 9.0;
    assert_rel(anova.cell_means[0][0], bh, 1e-14, "mean of B, H");
}

/// A balanced design of `na` x `nb` levels and `n` per cell, from per-observation values,
/// with the observations shuffled by `order`.
fn balanced(
    na: usize,
    nb: usize,
    n: usize,
    values: &[f64],
    order: &[usize],
) -> (Vec<f64>, Vec<String>, Vec<String>) {
    let total = na * nb * n;
    let mut idx: Vec<usize> = (0..total).collect();
    idx.sort_by_key(|&k| order.get(k).copied().unwrap_or(0));
    let y = idx.iter().map(|&k| values[k % values.len()]).collect();
    let a = idx.iter().map(|&k| format!("a{}", k / (nb * n))).collect();
    let b = idx.iter().map(|&k| format!("b{}", (k / n) % nb)).collect();
    (y, a, b)
}

/// SS_A, SS_B, SS_AB and SS_E of a balanced na x nb design with n per cell, from the grand,
/// level and cell means: n nb sum (a_i - g)^2, n na sum (b_j - g)^2,
/// n sum (c_ij - a_i - b_j + g)^2 and sum (y - c_ij)^2.
fn balanced_sums_of_squares(
    y: &[f64],
    a: &[&str],
    b: &[&str],
    na: usize,
    nb: usize,
    n: usize,
) -> [f64; 4] {
    use std::collections::BTreeMap;
    let mut cells: BTreeMap<(&str, &str), Vec<f64>> = BTreeMap::new();
    for ((y, a), b) in y.iter().zip(a).zip(b) {
        cells.entry((*a, *b)).or_default().push(*y);
    }
    assert_eq!(cells.len(), na * nb);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let g = mean(y);
    let level_mean = |pick: &dyn Fn(&(&str, &str)) -> bool| {
        let v: Vec<f64> = cells
            .iter()
            .filter(|(k, _)| pick(k))
            .flat_map(|(_, v)| v.iter().copied())
            .collect();
        mean(&v)
    };
    let (mut ss_a, mut ss_b, mut ss_ab, mut ss_e) = (0.0, 0.0, 0.0, 0.0);
    let a_levels: std::collections::BTreeSet<&str> = cells.keys().map(|k| k.0).collect();
    let b_levels: std::collections::BTreeSet<&str> = cells.keys().map(|k| k.1).collect();
    let ma: BTreeMap<&str, f64> = a_levels
        .iter()
        .map(|&l| (l, level_mean(&|k| k.0 == l)))
        .collect();
    let mb: BTreeMap<&str, f64> = b_levels
        .iter()
        .map(|&l| (l, level_mean(&|k| k.1 == l)))
        .collect();
    for m in ma.values() {
        ss_a += (n * nb) as f64 * (m - g).powi(2);
    }
    for m in mb.values() {
        ss_b += (n * na) as f64 * (m - g).powi(2);
    }
    for ((ka, kb), v) in &cells {
        assert_eq!(v.len(), n);
        let c = mean(v);
        ss_ab += n as f64 * (c - ma[ka] - mb[kb] + g).powi(2);
        ss_e += v.iter().map(|y| (y - c).powi(2)).sum::<f64>();
    }
    [ss_a, ss_b, ss_ab, ss_e]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random balanced designs (2-5 x 2-5 levels, 2-6 per cell, values of forces with an
    /// offset): the decomposition holds, each sum of squares is the balanced design's
    /// formula over the level and cell means computed here, each F is its mean square over
    /// the residual's, and p is a probability.
    #[test]
    fn random_balanced_designs_decompose(
        na in 2usize..=5,
        nb in 2usize..=5,
        n in 2usize..=6,
        offset in -1e3f64..1e3,
        values in prop::collection::vec(0.1f64..10.0, 150),
        order in prop::collection::vec(any::<usize>(), 150),
    ) {
        let values: Vec<f64> = values.iter().map(|v| v + offset).collect();
        let (y, a, b) = balanced(na, nb, n, &values, &order);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let b: Vec<&str> = b.iter().map(String::as_str).collect();
        let anova = two_way_anova(&y, &a, &b, "A", "B").unwrap();
        let sum: f64 = anova.rows.iter().map(|r| r.sum_sq).sum();
        prop_assert!((sum - anova.total_sum_sq).abs() <= 1e-9 * anova.total_sum_sq.max(1e-300));
        prop_assert_eq!(anova.rows[3].df, (na * nb * (n - 1)) as f64);
        prop_assert_eq!(anova.n_per_cell, n);
        let expected = balanced_sums_of_squares(&y, &a, &b, na, nb, n);
        // Rounding: the sums run over values up to ~1e3 whose squares reach 1e6, so allow
        // 1e-9 of the total sum of squares about zero plus N y_max^2 eps.
        let y_max = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tol = 1e-9 * anova.total_sum_sq + (y.len() as f64) * y_max * y_max * 1e-14;
        for (row, ss) in anova.rows.iter().zip(expected) {
            prop_assert!(
                (row.sum_sq - ss).abs() <= tol,
                "{}: {} vs {} recomputed", row.term, row.sum_sq, ss
            );
            prop_assert!((row.mean_sq - row.sum_sq / row.df).abs() <= 1e-12 * row.mean_sq.abs());
        }
        let ms_e = anova.rows[3].mean_sq;
        for row in &anova.rows[..3] {
            let (f, p) = (row.f.unwrap(), row.p.unwrap());
            prop_assert!((f - row.mean_sq / ms_e).abs() <= 1e-12 * f.abs().max(1e-300));
            prop_assert!((0.0..=1.0).contains(&p));
        }
    }

    /// Arbitrary malformed input — random lengths, labels from a tiny alphabet (empty and
    /// unbalanced cells, single levels), NaN and infinities — never panics.
    #[test]
    fn no_input_panics(
        y in prop::collection::vec(
            prop_oneof![
                8 => -1e3f64..1e3,
                1 => Just(f64::NAN),
                1 => Just(f64::INFINITY),
                1 => prop::num::f64::ANY,
            ],
            0..40,
        ),
        a in prop::collection::vec(0u8..3, 0..40),
        b in prop::collection::vec(0u8..3, 0..40),
    ) {
        const LABELS: [&str; 3] = ["", "x", "yy"];
        let a: Vec<&str> = a.iter().map(|&k| LABELS[k as usize]).collect();
        let b: Vec<&str> = b.iter().map(|&k| LABELS[k as usize]).collect();
        if let Ok(anova) = two_way_anova(&y, &a, &b, "A", "B") {
            let _ = anova.to_string();
        }
        let n = y.len().min(a.len()).min(b.len());
        if let Ok(anova) = two_way_anova(&y[..n], &a[..n], &b[..n], "A", "B") {
            let _ = anova.to_string();
            // What it accepted, it decomposed: the terms' sums of squares add up to the total.
            let sum: f64 = anova.rows.iter().map(|r| r.sum_sq).sum();
            let y_max = y[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            prop_assert!(
                (sum - anova.total_sum_sq).abs()
                    <= 1e-9 * anova.total_sum_sq + (n as f64) * y_max * y_max * 1e-14,
                "{} vs total {}", sum, anova.total_sum_sq
            );
        }
    }
}
