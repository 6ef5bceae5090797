//! The statistics stage on small tables: the ANOVA per load, the sets a failed solve leaves
//! out, the percentiles, the terms' names, and errors that name the table and the group.

use extensor_montecarlo::{BundleMean, FiberForce};
use extensor_study::stats::{self, Source, StatsStageError, Term};

/// Two bundles x two postures x `sets` sets at each load of `loads`.
fn bundle_means(sets: usize, loads: &[f64]) -> Vec<BundleMean> {
    let mut rows = Vec::new();
    for &load_n in loads {
        for set_id in 0..sets {
            for (bundle, base) in [("lateral", 1.0), ("medial", 2.0)] {
                for (posture, shift) in [("extension", 0.0), ("flexion", 0.1)] {
                    rows.push(BundleMean {
                        set_id,
                        posture: posture.into(),
                        load_n,
                        bundle: bundle.into(),
                        mean_force_n: load_n * (base + shift) + 0.01 * (set_id as f64).sin(),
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
