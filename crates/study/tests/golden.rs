//! The golden comparison: drifts beyond the tolerances are named, changes inside them pass,
//! the allowances per standard error widen them; the committed files read into the typed
//! record and write back byte for byte.

use std::path::Path;

use extensor_study::files::{self, ResultFile};
use extensor_study::golden::{self, Golden, GoldenArea, GoldenF, GoldenParameter, compare};
use extensor_study::stats::Term;

fn golden() -> Golden {
    let mut g = Golden::new(
        "demo",
        vec![GoldenParameter {
            name: "E(x)".into(),
            standard_error: None,
            value: 90.0,
        }],
        vec![GoldenF {
            change_per_standard_error: None,
            df: 3.0,
            f: 185.0,
            load_n: 2.9,
            term: Term::Bundle,
        }],
        vec![GoldenArea {
            fingertip_area_n2: 0.9,
            fingertip_change_per_standard_error: None,
            load_n: 2.9,
            model: "full".into(),
            posture: "flexion".into(),
            tendon_area_n2: 19.1,
            tendon_change_per_standard_error: None,
        }],
        1e-10,
    );
    g.tolerances.parameter_standard_errors = 0.0;
    g.tolerances.f_parameter_standard_errors = 0.0;
    g.tolerances.area_parameter_standard_errors = 0.0;
    g
}

/// A record compared with itself has no drift; one F value 1 % off, a parameter 0.1 % off
/// and an area 1e-4 off are each reported once, naming what moved, by how much and the
/// tolerance; changes inside the tolerances are not.
#[test]
fn golden_drifts_are_named_and_small_changes_pass() {
    let g = golden();
    assert!(compare(&g, &g).is_empty());
    let mut n = g.clone();
    n.anova[0].f = 185.0 * 1.01;
    n.parameters[0].value = 90.0 * 1.001;
    n.areas[0].tendon_area_n2 = 19.1 * (1.0 + 1e-4);
    n.areas[0].fingertip_area_n2 = 0.9 * (1.0 + 1e-6);
    let d = compare(&g, &n);
    assert_eq!(d.len(), 3, "{d:?}");
    assert!(
        d.iter()
            .any(|l| l.contains("F of \"bundle\" at 2.9 N") && l.contains("tolerance 1.0e-4")),
        "{d:?}"
    );
    assert!(d.iter().any(|l| l.contains("parameter \"E(x)\"")), "{d:?}");
    assert!(
        d.iter()
            .any(|l| l.contains("tendon area, \"full\" \"flexion\" 2.9 N")),
        "{d:?}"
    );
    let mut with_se = g.clone();
    with_se.tolerances.parameter_standard_errors = 3.0;
    with_se.parameters[0].standard_error = Some(0.1);
    let mut inside = with_se.clone();
    inside.parameters[0].value = 90.0 + 0.29;
    assert!(compare(&with_se, &inside).is_empty());
    let mut outside = with_se.clone();
    outside.parameters[0].value = 90.0 - 0.31;
    let d = compare(&with_se, &outside);
    assert!(
        d.len() == 1 && d[0].contains("tolerance 3.3e-3"),
        "3 standard errors of 0.1 about 90 are 3.3e-3 relative: {d:?}"
    );
    let mut with_f = g.clone();
    with_f.tolerances.f_parameter_standard_errors = 5.0;
    with_f.anova[0].change_per_standard_error = Some(0.1);
    let mut inside = with_f.clone();
    inside.anova[0].f = 185.0 + 0.49;
    assert!(compare(&with_f, &inside).is_empty());
    let mut outside = with_f.clone();
    outside.anova[0].f = 185.0 - 0.51;
    let d = compare(&with_f, &outside);
    assert!(
        d.len() == 1 && d[0].contains("tolerance 2.7e-3"),
        "5 changes of 0.1 about 185 are 2.7e-3 relative: {d:?}"
    );
    let mut with_area = g.clone();
    with_area.tolerances.area_parameter_standard_errors = 5.0;
    with_area.areas[0].tendon_change_per_standard_error = Some(0.001);
    let mut inside = with_area.clone();
    inside.areas[0].tendon_area_n2 = 19.1 + 0.0049;
    assert!(compare(&with_area, &inside).is_empty());
    inside.areas[0].fingertip_area_n2 = 0.9 + 0.0049;
    let d = compare(&with_area, &inside);
    assert!(
        d.len() == 1 && d[0].contains("fingertip area") && d[0].contains("tolerance 1.0e-5"),
        "the fingertip area has no allowance of its own: {d:?}"
    );
    let mut m = g.clone();
    m.areas.clear();
    assert!(
        compare(&g, &m)
            .iter()
            .any(|l| l.contains("number of hull records"))
    );
}

#[test]
fn changes_per_standard_error_sum_the_parameters_moves() {
    let g = golden::forward_difference(&[2.0, 5.0], &[1.0, 5.5], 0.5);
    assert_eq!(g, [2.0, -1.0]);
    let c = golden::changes_per_standard_error(&[g, vec![1.0, 1.0]], &[0.1, 0.2]);
    assert!(
        (c[0] - 0.4).abs() < 1e-15 && (c[1] - 0.3).abs() < 1e-15,
        "{c:?}"
    );
    let mut r = golden();
    r.set_changes(Some(vec![1.0, 2.0, 3.0]));
    assert_eq!(r.anova[0].change_per_standard_error, Some(1.0));
    assert_eq!(r.areas[0].tendon_change_per_standard_error, Some(2.0));
    assert_eq!(r.areas[0].fingertip_change_per_standard_error, Some(3.0));
    assert_eq!(r.parameter_dependent(), [185.0, 19.1, 0.9]);
    assert!(r.values_and_standard_errors().is_none());
}

/// Each committed golden file reads into [`Golden`] and writes back byte for byte.
#[test]
fn the_committed_golden_files_round_trip_byte_for_byte() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("extensor-golden-rt-{}", std::process::id()));
    for name in ["ci.json", "paper.json"] {
        let path = root.join("results/golden").join(name);
        let g: Golden = files::read_result(&path).unwrap();
        assert_eq!(g.schema, Golden::SCHEMA);
        let copy = dir.join(name);
        files::write_result(&copy, &g).unwrap();
        assert_eq!(
            std::fs::read_to_string(&copy).unwrap(),
            std::fs::read_to_string(&path).unwrap(),
            "{name}"
        );
        assert_eq!(files::read_result::<Golden>(&copy).unwrap(), g);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn an_unknown_key_or_term_in_a_golden_file_is_named() {
    let dir = std::env::temp_dir().join(format!("extensor-golden-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut v = serde_json::to_value(golden()).unwrap();
    v["anova"][0]["term"] = "bundle*posture".into();
    let p = dir.join("bad.json");
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    let e = files::read_result::<Golden>(&p).unwrap_err().to_string();
    assert!(e.contains("bad.json") && e.contains("anova[0].term"), "{e}");
    let mut v = serde_json::to_value(golden()).unwrap();
    v["tolerances"]["f_absolute"] = 1.0.into();
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    let e = files::read_result::<Golden>(&p).unwrap_err().to_string();
    assert!(e.contains("f_absolute"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

/// The repeated-measures F values: a drift is named as such, a file without them (from
/// before they were computed) differs from a rerun by their count, and their changes per
/// standard error come last in the order of `parameter_dependent`.
#[test]
fn repeated_measures_f_values_are_checked_and_ordered_last() {
    let rm = GoldenF {
        change_per_standard_error: None,
        df: 3.0,
        f: 42.0,
        load_n: 2.9,
        term: Term::Bundle,
    };
    let g = golden().with_repeated_measures(vec![rm]);
    assert!(compare(&g, &g).is_empty());
    let mut n = g.clone();
    n.repeated_measures[0].f = 42.0 * 1.01;
    let d = compare(&g, &n);
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(
        d[0].contains("repeated-measures F of \"bundle\" at 2.9 N"),
        "{d:?}"
    );
    let d = compare(&golden(), &g);
    assert!(
        d.iter()
            .any(|l| l.contains("number of repeated-measures F values: golden 0, now 1")),
        "{d:?}"
    );
    let mut r = g.clone();
    r.set_changes(Some(vec![1.0, 2.0, 3.0, 4.0]));
    assert_eq!(r.repeated_measures[0].change_per_standard_error, Some(4.0));
    assert_eq!(r.parameter_dependent(), [185.0, 19.1, 0.9, 42.0]);
    // A file without them reads, and writes without the key.
    let text = serde_json::to_string(&golden()).unwrap();
    assert!(!text.contains("repeated_measures"));
    assert_eq!(serde_json::from_str::<Golden>(&text).unwrap(), golden());
}
