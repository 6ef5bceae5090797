//! The statistics stage on small tables: the ANOVA per load, the sets a failed solve leaves
//! out, the percentiles, the terms' names, and errors that name the table and the group;
//! the repeated-measures ANOVA with the sets as subjects beside it (the stats crate's on
//! the same rows, its contrasts and its sizing).

use extensor_montecarlo::{BundleMean, FiberForce};
use extensor_study::stats::{self, Source, StatsStageError, Term};

/// Two bundles x two postures x `sets` sets at each load of `loads`.
fn bundle_means(sets: usize, loads: &[f64]) -> Vec<BundleMean> {
    let mut rows = Vec::new();
    for &load_n in loads {
        for set_id in 0..sets {
            for (i, (bundle, base)) in [("lateral", 1.0), ("medial", 2.0)].into_iter().enumerate() {
                for (j, (posture, shift)) in [("extension", 0.0), ("flexion", 0.1)]
                    .into_iter()
                    .enumerate()
                {
                    // A set's own level, and a little of its own in each cell (so that each
                    // term's interaction with the sets, its error term, is not 0).
                    let own = 0.003 * (set_id as f64 * 3.0 + i as f64 * 1.7 + j as f64 * 0.9).cos();
                    rows.push(BundleMean {
                        set_id,
                        posture: posture.into(),
                        load_n,
                        bundle: bundle.into(),
                        mean_force_n: load_n * (base + shift) + 0.01 * (set_id as f64).sin() + own,
                    });
                }
            }
        }
    }
    rows
}

#[test]
fn one_anova_per_load_in_order_with_its_terms() {
    let rows = bundle_means(4, &[5.9, 2.9]);
    let s = stats::run(&rows, &[]).unwrap();
    assert_eq!(
        s.anovas.iter().map(|l| l.load_n).collect::<Vec<_>>(),
        [5.9, 2.9]
    );
    let typed = s.rows();
    assert_eq!(typed.len(), 8);
    assert_eq!(
        typed[..4].iter().map(|r| r.term).collect::<Vec<_>>(),
        Term::ALL
    );
    assert!(typed[3].f.is_none() && typed[3].p.is_none());
    assert!(s.anovas[0].f(Term::Bundle) > 100.0);
    assert!(s.dropped_sets().is_empty());
    assert!(s.anova_text().contains("load 5.9 N, 16 observations:"));
    assert!(s.f_summary().starts_with("5.9 N: F(bundle) "));
    assert_eq!(s.bundles.len(), 8);
    assert_eq!(s.bundles[0].bundle, "lateral");
}

#[test]
fn a_set_missing_a_posture_is_left_out_and_named() {
    let mut rows = bundle_means(4, &[2.9]);
    rows.retain(|r| !(r.set_id == 2 && r.posture == "flexion" && r.bundle == "medial"));
    let s = stats::run(&rows, &[]).unwrap();
    assert_eq!(s.anovas[0].dropped_sets, [2]);
    assert_eq!(s.anovas[0].observations, 12);
    assert_eq!(s.dropped_sets()[0].sets, [2]);
    assert!(s.anova_text().contains("(sets [2] left out"));
}

#[test]
fn fibre_percentiles_are_type_7() {
    let fibers: Vec<FiberForce> = (0..5)
        .map(|set_id| FiberForce {
            set_id,
            posture: "flexion".into(),
            load_n: 2.9,
            structure: "lateral".into(),
            fiber: 1,
            force_n: set_id as f64,
        })
        .collect();
    let s = stats::run(&bundle_means(3, &[2.9]), &fibers).unwrap();
    let f = &s.fibers[0];
    assert_eq!((f.p05_n, f.median_n, f.p95_n), (0.2, 2.0, 3.8));
}

#[test]
fn a_table_that_makes_no_anova_names_the_load_and_the_table() {
    let rows: Vec<BundleMean> = bundle_means(3, &[2.9])
        .into_iter()
        .filter(|r| r.bundle == "lateral")
        .collect();
    let e = stats::run(&rows, &[]).unwrap_err();
    assert!(matches!(e, StatsStageError::Anova { .. }));
    assert_eq!(e.table(), Source::BundleMeans);
    assert!(e.to_string().starts_with("load 2.9 N: "), "{e}");
}

#[test]
fn terms_print_and_parse_by_one_name() {
    for t in Term::ALL {
        assert_eq!(t.to_string().parse::<Term>().unwrap(), t);
        assert_eq!(
            serde_json::to_string(&t).unwrap(),
            format!("\"{}\"", t.name())
        );
    }
    assert_eq!(Term::Interaction.to_string(), "bundle:posture");
    assert!("bundle*posture".parse::<Term>().is_err());
}

#[test]
fn rows_round_trip_through_json() {
    let s = stats::run(&bundle_means(3, &[2.9]), &[]).unwrap();
    let rows = s.rows();
    let text = serde_json::to_string(&rows).unwrap();
    assert!(text.contains("\"f\":null"));
    let back: Vec<stats::TermRow> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, rows);
    let p = &s.bundles;
    let back: Vec<stats::BundlePercentiles> =
        serde_json::from_str(&serde_json::to_string(p).unwrap()).unwrap();
    assert_eq!(&back, p);
}

/// The stage's repeated-measures ANOVA is the stats crate's on the same rows with the sets
/// as subjects; its rows, contrasts and sizing are there for every term and load.
#[test]
fn the_sets_as_subjects_beside_the_study_anova() {
    use extensor_stats::repeated_measures_anova;
    use extensor_study::stats::Design;
    let rows = bundle_means(5, &[2.9, 5.9]);
    let s = stats::run(&rows, &[]).unwrap();
    assert_eq!(s.repeated.len(), 2);
    let at: Vec<&BundleMean> = rows.iter().filter(|r| r.load_n == 2.9).collect();
    let y: Vec<f64> = at.iter().map(|r| r.mean_force_n).collect();
    let sets: Vec<String> = at.iter().map(|r| r.set_id.to_string()).collect();
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let b: Vec<&str> = at.iter().map(|r| r.bundle.as_str()).collect();
    let p: Vec<&str> = at.iter().map(|r| r.posture.as_str()).collect();
    let direct = repeated_measures_anova(&y, &sets, &[("bundle", &b), ("posture", &p)]).unwrap();
    assert_eq!(s.repeated[0].anova, direct);
    let rm = s.repeated_rows();
    assert_eq!(rm.len(), 6);
    assert_eq!(rm[0].term, Term::Bundle);
    assert_eq!((rm[0].df, rm[0].error_df), (1.0, 4.0));
    // Two levels each: every term is spherical by construction.
    assert!(
        rm.iter()
            .all(|r| r.gg_epsilon == 1.0 && r.mauchly_w.is_none())
    );
    assert_eq!(s.subject_rows()[0].sets, 5);
    // 2 bundles x 2 postures: one pair within each level of the other factor, 4 a load.
    assert_eq!(s.contrast_rows().len(), 8);
    // Two designs x three terms a load.
    let z = s.sizing_rows();
    assert_eq!(z.len(), 12);
    assert_eq!(z[0].design, Design::Between);
    assert_eq!(z[3].design, Design::RepeatedMeasures);
    // The bundles differ by ~1 N against mN of noise: significant, and a handful of sets
    // find it with power 0.9 (2 do not: F(1, 1) has a critical value of 4e5 at 0.001 and
    // a denominator that is often small). The number is the first at which the power of
    // the test it sizes reaches 0.9.
    assert!(z[3].significant, "{:?}", z[3]);
    let n = z[3].sets.unwrap();
    let sizing = extensor_stats::TermSizing {
        df: 1.0,
        error_df_per_subject: 1.0,
        ncp_per_subject: z[3].ncp_per_set,
        epsilon: 1.0,
    };
    assert!((2..=5).contains(&n), "{n}");
    assert!(sizing.power(n, stats::SIZING_ALPHA).unwrap() >= stats::SIZING_POWER);
    if n > 2 {
        assert!(sizing.power(n - 1, stats::SIZING_ALPHA).unwrap() < stats::SIZING_POWER);
    }
    assert!(s.repeated_text().contains("Error: set:bundle:posture"));
    assert!(s.repeated_f_summary().starts_with("2.9 N: F(bundle) "));
    let e = s.effect_rows();
    assert!(e.iter().all(|e| (0.0..=1.0).contains(&e.partial_eta_sq)));
}

/// Every set with the same bundle effect: the bundle's error term (bundle x set) is 0 and
/// the repeated-measures ANOVA is refused, naming the load.
#[test]
fn a_table_without_set_by_bundle_variation_is_refused_by_name() {
    let mut rows = bundle_means(4, &[2.9]);
    for r in &mut rows {
        let b = if r.bundle == "medial" { 1.0 } else { 0.0 };
        let p = if r.posture == "flexion" { 0.3 } else { 0.0 };
        r.mean_force_n = b + p + 0.1 * (r.set_id as f64);
    }
    let e = stats::run(&rows, &[]).unwrap_err();
    assert!(matches!(e, StatsStageError::RepeatedMeasures { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with("load 2.9 N, the sets as subjects: the error term of `bundle`"),
        "{e}"
    );
}
