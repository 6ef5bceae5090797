//! The noncentral F distribution against scipy 1.17.1's `ncf` (Boost.Math's non_central_f)
//! to 1e-11 and R 4.2.2's `pf(q, df1, df2, ncp)` to the 1e-9 that R's `pnbeta` sums to (its
//! `errmax`, src/nmath/pnbeta.c), both tails; the power of an F test against
//! `power.anova.test`; and the number of sets a conclusion needs against the power it is
//! defined by. `scripts/reference/noncentral_f.py` and `repeated_measures.R` print the
//! reference digits.

use extensor_stats::{
    SetsNeeded, TermSizing, f_test_power, noncentral_f_cdf, noncentral_f_sf,
    noncentrality_per_subject, sets_needed,
};
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use crate::common::assert_rel;

/// (q, df1, df2, ncp, lower, upper) printed by `scripts/reference/repeated_measures.R`
/// (R's `pf`).
const PF: [[f64; 6]; 9] = [
    [1.5, 3.0, 12.0, 0.0, 0.7354051636782509, 0.26459483632174907],
    [1.5, 3.0, 12.0, 2.5, 0.466151237670314, 0.533848762329686],
    [4.0, 2.0, 18.0, 10.0, 0.3108421578083641, 0.6891578421916359],
    [
        0.2,
        6.0,
        708.0,
        1.0,
        0.015152820365592424,
        0.9848471796344076,
    ],
    [
        3.2,
        3.0,
        177.0,
        40.0,
        0.00033075616520167984,
        0.9996692438347983,
    ],
    [8.0, 2.0, 118.0, 300.0, 7.211053287259448e-43, 1.0],
    [
        2.5,
        6.0,
        354.0,
        0.5,
        0.9666590374465615,
        0.033340962553438595,
    ],
    [
        25.0,
        5.0,
        10.0,
        100.0,
        0.5925907973675619,
        0.4074092026324381,
    ],
    [1.2, 1.0, 9.0, 0.01, 0.6959613676991464, 0.3040386323008536],
];

/// The same grid from `scripts/reference/noncentral_f.py` (scipy's `ncf`; `f` at ncp 0).
const SCIPY: [[f64; 2]; 9] = [
    [0.7354051636782509, 0.264594836321749],
    [0.46615123797897307, 0.5338487620210269],
    [0.3108421579285558, 0.6891578420714443],
    [0.015152820407176094, 0.984847179592824],
    [0.00033075625121419244, 0.9996692437487859],
    [1.7260126729247424e-38, 1.0],
    [0.9666590374891606, 0.03334096251083933],
    [0.592590797924514, 0.4074092020754863],
    [0.6959613680081882, 0.3040386319918118],
];

#[test]
fn noncentral_f_matches_scipy_and_r_in_both_tails() {
    for ([q, d1, d2, ncp, r_lower, r_upper], [lower, upper]) in PF.into_iter().zip(SCIPY) {
        let what = format!("pf({q}, {d1}, {d2}, {ncp})");
        let cdf = noncentral_f_cdf(q, d1, d2, ncp).unwrap();
        let sf = noncentral_f_sf(q, d1, d2, ncp).unwrap();
        // Each tail from its own series keeps its relative precision, even at 1.7e-38.
        assert_rel(cdf, lower, 1e-11, &format!("{what} lower, scipy"));
        assert_rel(sf, upper, 1e-11, &format!("{what} upper, scipy"));
        assert!(
            (cdf + sf - 1.0).abs() < 1e-12,
            "{what}: tails add to {}",
            cdf + sf
        );
        assert!(
            (cdf - r_lower).abs() < 1e-9,
            "{what}: R's lower {r_lower}, ours {cdf}"
        );
        assert!(
            (sf - r_upper).abs() < 1e-9,
            "{what}: R's upper {r_upper}, ours {sf}"
        );
    }
    // Far in the lower tail R's sum, stopped at an absolute 1e-9, is 4 orders off.
    assert!(PF[5][4] < 1e-42 && SCIPY[5][0] > 1e-38);
}

#[test]
fn zero_noncentrality_is_the_central_f_and_edges_are_exact() {
    let central = FisherSnedecor::new(4.0, 30.0).unwrap();
    for q in [0.1, 1.0, 2.7, 9.0] {
        assert_rel(
            noncentral_f_sf(q, 4.0, 30.0, 0.0).unwrap(),
            central.sf(q),
            1e-13,
            "sf",
        );
        assert_rel(
            noncentral_f_cdf(q, 4.0, 30.0, 0.0).unwrap(),
            central.cdf(q),
            1e-13,
            "cdf",
        );
    }
    assert_eq!(noncentral_f_cdf(0.0, 2.0, 5.0, 3.0).unwrap(), 0.0);
    assert_eq!(noncentral_f_sf(f64::INFINITY, 2.0, 5.0, 3.0).unwrap(), 0.0);
    assert!(noncentral_f_cdf(1.0, 0.0, 5.0, 3.0).is_err());
    assert!(noncentral_f_cdf(1.0, 2.0, 5.0, -1.0).is_err());
    assert!(noncentral_f_sf(f64::NAN, 2.0, 5.0, 1.0).is_err());
    // The CDF falls as the noncentrality grows (the distribution moves right).
    let c: Vec<f64> = [0.0, 1.0, 5.0, 20.0]
        .iter()
        .map(|&l| noncentral_f_cdf(2.0, 3.0, 20.0, l).unwrap())
        .collect();
    assert!(c.windows(2).all(|w| w[1] < w[0]), "{c:?}");
}

/// power.anova.test(groups = g, n, between.var, within.var, sig.level)$power is the power
/// of the F test on g − 1 and g (n − 1) df with noncentrality (g − 1) n between / within.
#[test]
fn power_matches_r_power_anova_test() {
    for [g, n, between, within, alpha, power] in [
        [4.0, 5.0, 1.0, 3.0, 0.05, 0.35355942381530236],
        [3.0, 20.0, 0.2, 1.0, 0.001, 0.18550568908319623],
        [4.0, 60.0, 0.05, 1.0, 0.001, 0.2142512359027368],
    ] {
        let ncp = (g - 1.0) * n * between / within;
        let got = f_test_power(g - 1.0, g * (n - 1.0), ncp, alpha).unwrap();
        assert_rel(got, power, 1e-8, &format!("power of g {g}, n {n}"));
        // The same through a term's sizing: c = g cells, ν = (g − 1) between / within.
        let term = TermSizing {
            df: g - 1.0,
            error_df_per_subject: g,
            ncp_per_subject: (g - 1.0) * between / within,
            epsilon: 1.0,
        };
        assert_rel(
            term.power(n as usize, alpha).unwrap(),
            power,
            1e-8,
            "sizing",
        );
    }
    assert_rel(
        f_test_power(2.0, 20.0, 0.0, 0.01).unwrap(),
        0.01,
        1e-9,
        "power at ncp 0",
    );
    assert!(f_test_power(2.0, 20.0, 1.0, 1.5).is_err());
}

/// R: power.anova.test(groups = 3, between.var = 0.2, within.var = 1, sig.level = 0.001,
/// power = 0.9)$n = 61.85992653414501, so 62 per group is the fewest whole number.
#[test]
fn sets_needed_for_a_significant_conclusion_match_r() {
    let term = TermSizing {
        df: 2.0,
        error_df_per_subject: 3.0,
        ncp_per_subject: 2.0 * 0.2,
        epsilon: 1.0,
    };
    let s = sets_needed(&term, true, 0.001, 0.9).unwrap();
    assert_eq!(
        s,
        SetsNeeded {
            significant: true,
            sets: Some(62)
        }
    );
    assert!(term.power(62, 0.001).unwrap() >= 0.9 && term.power(61, 0.001).unwrap() < 0.9);
    // Not significant: the most sets at which the test still misses with probability 0.9.
    let s = sets_needed(&term, false, 0.001, 0.9).unwrap();
    let n = s.sets.unwrap();
    assert!(1.0 - term.power(n, 0.001).unwrap() >= 0.9);
    assert!(1.0 - term.power(n + 1, 0.001).unwrap() < 0.9);
    // No effect: significance never comes, and non-significance holds at any number.
    let zero = TermSizing {
        ncp_per_subject: 0.0,
        ..term
    };
    assert_eq!(sets_needed(&zero, true, 0.001, 0.9).unwrap().sets, None);
    assert_eq!(sets_needed(&zero, false, 0.001, 0.9).unwrap().sets, None);
    assert!(sets_needed(&term, true, 0.001, 1.0).is_err());
}

/// The moment estimate of the noncentrality: E[F'] = d2 (d1 + λ) / (d1 (d2 − 2)), so an F
/// at its expectation gives λ back.
#[test]
fn the_noncentrality_estimate_inverts_the_mean_of_f() {
    let (d1, d2, lambda, n) = (3.0, 177.0, 45.0, 60);
    let mean_f = d2 * (d1 + lambda) / (d1 * (d2 - 2.0));
    let nu = noncentrality_per_subject(mean_f, d1, d2, n).unwrap();
    assert_rel(nu * n as f64, lambda, 1e-12, "lambda");
    assert_eq!(noncentrality_per_subject(0.5, d1, d2, n).unwrap(), 0.0);
    assert!(noncentrality_per_subject(1.0, d1, 2.0, n).is_err());
}
