//! Type-7 percentiles against hand-computed order statistics and against numpy.
//!
//! numpy values: numpy 2.4.6, `np.quantile(d, q)` (default `method="linear"`), printed
//! again, bit for bit, by `scripts/reference/reference.py`; R 4.2.2's
//! `quantile(d, q, type = 7)` (`scripts/reference/reference.R`) agrees to 4e-16 (it
//! evaluates the interpolation differently, so the last bit can differ: 7.999999999999997
//! for numpy's 8.0 and 0.13000000000000003 for 0.13 below).

use extensor_stats::{StatsError, percentile, percentiles};

use crate::common::assert_rel;

/// Unsorted, with a tie (7.25 twice) and negative values.
const D: [f64; 9] = [3.2, -1.5, 7.25, 0.1, 7.25, 2.0, 11.0, -4.75, 0.3];

#[test]
fn hand_computed_order_statistics() {
    // Sorted: -4.75 -1.5 0.1 0.3 2.0 3.2 7.25 7.25 11.0; h = 8 q.
    let cases = [
        (0.0, -4.75),               // minimum
        (0.05, -4.75 + 0.4 * 3.25), // h = 0.4
        (0.25, 0.1),                // h = 2, an order statistic
        (0.5, 2.0),                 // median, h = 4
        (0.75, 7.25),               // h = 6
        (0.8125, 7.25),             // h = 6.5, between the tied values
        (0.9, 7.25 + 0.2 * 3.75),   // h = 7.2
        (0.95, 7.25 + 0.6 * 3.75),  // h = 7.6
        (1.0, 11.0),                // maximum
    ];
    for (q, expected) in cases {
        assert_rel(
            percentile(&D, q).unwrap(),
            expected,
            1e-14,
            &format!("q = {q}"),
        );
    }
}

/// Bit for bit against `np.quantile(D, q)`, numpy 2.4.6.
#[test]
fn matches_numpy() {
    let numpy = [
        (0.05, -3.45),
        (0.1, -2.15),
        (0.25, 0.1),
        (0.5, 2.0),
        (0.9, 8.0),
        (0.95, 9.499999999999998),
    ];
    for (q, expected) in numpy {
        assert_eq!(percentile(&D, q).unwrap(), expected, "q = {q}");
    }
    // x = sin(1.7 k) * 3 + 5, k = 0..59: np.quantile(x, [0.05, 0.5, 0.95]).
    let x: Vec<f64> = (0..60)
        .map(|k| (k as f64 * 1.7).sin() * 3.0 + 5.0)
        .collect();
    let got = percentiles(&x, &[0.05, 0.5, 0.95]).unwrap();
    let expected = [2.083688977414542, 4.878021348291815, 7.957710573121174];
    for (g, e) in got.iter().zip(expected) {
        assert_rel(*g, e, 1e-15, "sine data");
    }
    // np.quantile([1.0, 2.0], 0.3) = 1.3, np.quantile([0.1, 0.7], 0.05) = 0.13.
    assert_rel(percentile(&[1.0, 2.0], 0.3).unwrap(), 1.3, 1e-15, "n = 2");
    assert_rel(
        percentile(&[0.7, 0.1], 0.05).unwrap(),
        0.13,
        1e-15,
        "n = 2 reversed",
    );
}

#[test]
fn small_samples() {
    // n = 1: every quantile is the value.
    for q in [0.0, 0.05, 0.5, 1.0] {
        assert_eq!(percentile(&[4.2], q).unwrap(), 4.2);
    }
    // n = 2: linear between the two.
    assert_eq!(percentile(&[3.0, 1.0], 0.0).unwrap(), 1.0);
    assert_eq!(percentile(&[3.0, 1.0], 0.5).unwrap(), 2.0);
    assert_eq!(percentile(&[3.0, 1.0], 0.25).unwrap(), 1.5);
    assert_eq!(percentile(&[3.0, 1.0], 1.0).unwrap(), 3.0);
    // All ties: the value, exactly, at every q.
    for q in [0.0, 0.05, 0.33, 0.5, 0.95, 1.0] {
        assert_eq!(percentile(&[0.1; 7], q).unwrap(), 0.1);
    }
}

#[test]
fn percentiles_agree_with_percentile() {
    let qs = [0.95, 0.05, 0.5, 0.0, 1.0];
    let all = percentiles(&D, &qs).unwrap();
    for (q, v) in qs.iter().zip(all) {
        assert_eq!(v, percentile(&D, *q).unwrap());
    }
    assert_eq!(percentiles(&D, &[]).unwrap(), Vec::<f64>::new());
}

#[test]
fn bad_input_is_an_error() {
    assert_eq!(
        percentile(&[], 0.5).unwrap_err().to_string(),
        "the data is empty"
    );
    assert_eq!(
        percentiles(&[], &[0.5]).unwrap_err(),
        StatsError::Empty { what: "the data" }
    );
    let err = percentile(&[1.0, 2.0, f64::NAN], 0.5).unwrap_err();
    assert!(matches!(err, StatsError::NonFiniteData { index: 2, .. }));
    assert_eq!(
        err.to_string(),
        "data value 2 is NaN; percentiles need finite values"
    );
    let err = percentile(&[f64::NEG_INFINITY, 2.0], 0.5).unwrap_err();
    assert!(matches!(err, StatsError::NonFiniteData { index: 0, .. }));
    for q in [-0.01, 1.01, f64::NAN, f64::INFINITY, 5.0] {
        let err = percentile(&D, q).unwrap_err();
        assert!(
            matches!(err, StatsError::QuantileOutOfRange { .. }),
            "q = {q}"
        );
    }
    assert_eq!(
        percentile(&D, 95.0).unwrap_err().to_string(),
        "quantile 95 is not in [0, 1] (give 0.05 for the 5th percentile)"
    );
    assert!(matches!(
        percentiles(&D, &[0.5, -1.0, 2.0]).unwrap_err(),
        StatsError::QuantileOutOfRange { q } if q == -1.0
    ));
}

mod properties {
    //! Random data: quantiles are monotone in q, lie between the minimum and the maximum,
    //! hit them at q = 0 and 1, and nothing panics on NaN or infinities.

    use extensor_stats::{percentile, percentiles};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn monotone_and_bounded(
            data in prop::collection::vec(-1e6f64..1e6, 1..50),
            mut qs in prop::collection::vec(0.0f64..=1.0, 1..10),
        ) {
            qs.sort_by(f64::total_cmp);
            let values = percentiles(&data, &qs).unwrap();
            let min = data.iter().copied().fold(f64::INFINITY, f64::min);
            let max = data.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for w in values.windows(2) {
                prop_assert!(w[0] <= w[1]);
            }
            prop_assert!(values.iter().all(|&v| (min..=max).contains(&v)));
            prop_assert_eq!(percentile(&data, 0.0).unwrap(), min);
            prop_assert_eq!(percentile(&data, 1.0).unwrap(), max);
        }

        #[test]
        fn never_panics(
            data in prop::collection::vec(prop::num::f64::ANY, 0..20),
            q in prop::num::f64::ANY,
        ) {
            let _ = percentile(&data, q);
            let _ = percentiles(&data, &[q, 0.5]);
        }
    }
}
