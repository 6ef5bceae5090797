//! The feasible-set stage: its experiment file, its summary file and its bands.

use std::collections::BTreeMap;
use std::path::PathBuf;

use extensor_montecarlo::feasible::{PatternFailure, PatternPoint, PatternSet};
use extensor_study::feasible::{
    FeasibleExperiment, FeasibleResult, FeasibleSummary, GeometryRule, Group, ModelGeometry,
    PerturbedSet,
};
use extensor_study::files::{read_result, write_result};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("extensor-feasible-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn experiment() -> FeasibleExperiment {
    FeasibleExperiment::read(&root().join("experiments/feasible.json")).unwrap()
}

/// The study's experiment file reads; with a key it does not know, it is refused naming the
/// file and the key.
#[test]
fn an_unknown_key_in_the_experiment_is_named_with_its_file() {
    let exp = experiment();
    assert_eq!(exp.models, ["full", "trivial"]);
    assert_eq!(exp.patterns(), 16);
    let d = temp_dir("unknown-key");
    let p = d.join("feasible.json");
    let mut v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("experiments/feasible.json")).unwrap(),
    )
    .unwrap();
    v["load_newtons"] = serde_json::json!([2.9]);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let e = FeasibleExperiment::read(&p).unwrap_err().to_string();
    assert!(
        e.contains(p.to_str().unwrap()) && e.contains("load_newtons"),
        "{e}"
    );
    v.as_object_mut().unwrap().remove("load_newtons");
    v["loads_n"][1] = serde_json::json!(-5.9);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let e = FeasibleExperiment::read(&p).unwrap_err().to_string();
    assert!(
        e.contains(p.to_str().unwrap()) && e.contains("key `loads_n[1]`"),
        "{e}"
    );
    std::fs::remove_dir_all(d).unwrap();
}

/// A group of model `model` whose tendon hull is a square of area `area`, with the patterns
/// `failed` failed.
fn group(model: &str, area: f64, failed: &[&str]) -> Group {
    let side = area.sqrt();
    let point = |pattern: &str, m: f64, t: f64| PatternPoint {
        pattern: pattern.parse().unwrap(),
        medial_n: m,
        terminal_n: t,
        tip_n: [0.0; 3],
        tip_sagittal_n: [m, t],
        torques_nmm: BTreeMap::new(),
        iterations: 1,
        max_residual_n: 0.0,
        start: extensor_model::Start::Drape,
        undetermined_nodes: 0,
    };
    let set = PatternSet {
        points: vec![
            point("11", side, side),
            point("10", side, 0.0),
            point("01", 0.0, side),
            point("00", 0.0, 0.0),
        ],
        all_on: None,
        failures: failed
            .iter()
            .map(|p| PatternFailure {
                pattern: p.parse().unwrap(),
                reason: "did not converge".into(),
            })
            .collect(),
        distal_axis: Some([1.0, 0.0]),
    };
    Group::of(model, "extension", 2.9, &set).unwrap()
}

fn small_experiment() -> FeasibleExperiment {
    FeasibleExperiment {
        postures: vec!["extension".into()],
        loads_n: vec![2.9],
        muscles: vec!["EDC".into(), "LU".into()],
        ..experiment()
    }
}

/// A perturbed set with a failed pattern is listed in `set_failed_patterns`, counted in
/// `sets_left_out` and left out of the bands and the ratio bands.
#[test]
fn sets_with_failed_patterns_are_listed_and_left_out_of_the_bands() {
    let exp = small_experiment();
    let set = |k, full: Group| PerturbedSet {
        set_id: k,
        groups: vec![full, group("trivial", 1.0, &[])],
    };
    let result = FeasibleResult {
        nominal: vec![group("full", 4.0, &[]), group("trivial", 1.0, &[])],
        sets: vec![
            set(0, group("full", 4.0, &[])),
            // Its hulls lack a point: were it kept, its ratio (100) would move the band.
            set(1, group("full", 100.0, &["10"])),
            set(2, group("full", 9.0, &[])),
        ],
        solves: 0,
    };
    let s = result.summary(
        &exp,
        BTreeMap::new(),
        vec![extensor_study::files::InputFile::of_text(
            "model", "full", "{}",
        )],
        extensor_study::files::Provenance {
            git_revision: "test".into(),
            command: "test".into(),
            lesions: Vec::new(),
        },
    );
    assert_eq!((s.sets, s.sets_left_out), (3, 1));
    assert_eq!(s.set_failed_patterns.len(), 1);
    let f = &s.set_failed_patterns[0];
    assert_eq!(
        (f.set_id, f.model.as_str(), f.posture.as_str(), f.load_n),
        (1, "full", "extension", 2.9)
    );
    assert_eq!(
        (f.pattern.to_string(), f.reason.as_str()),
        ("10".into(), "did not converge")
    );
    let band = s.bands[0].tendon_area_n2.as_ref().unwrap();
    assert_eq!(band.sets, 2, "{band:?}");
    assert!(band.p95 <= 9.0 + 1e-9, "{band:?}");
    let ratio = s.comparisons[0].tendon_area_ratio_band.as_ref().unwrap();
    assert_eq!(ratio.sets, 2, "{ratio:?}");
    assert!(ratio.p95 <= 9.0 + 1e-9, "{ratio:?}");
    assert_eq!(s.comparisons[0].tendon_area_ratio, Some(4.0));
}

/// The summary file round-trips: written, read back, equal; its booleans and missing
/// values are JSON booleans and nulls.
#[test]
fn the_summary_round_trips() {
    let exp = small_experiment();
    let mut trivial = group("trivial", 1.0, &["01"]);
    trivial.record.full_loading_angle_deg = None;
    let result = FeasibleResult {
        nominal: vec![group("full", 4.0, &[]), trivial],
        sets: vec![PerturbedSet {
            set_id: 0,
            groups: vec![group("full", 4.0, &[]), group("trivial", 0.0, &[])],
        }],
        solves: 6,
    };
    let geometry = BTreeMap::from([(
        "full".to_string(),
        ModelGeometry {
            rule: GeometryRule::Rebuilt,
            why: "a built-in model".into(),
        },
    )]);
    let s = result.summary(
        &exp,
        geometry,
        vec![extensor_study::files::InputFile::of_text(
            "experiment",
            "x",
            "",
        )],
        extensor_study::files::Provenance {
            git_revision: "r".into(),
            command: "c".into(),
            lesions: Vec::new(),
        },
    );
    let d = temp_dir("roundtrip");
    let p = d.join("areas.json");
    write_result(&p, &s).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("\"rule\": \"rebuilt\""), "{text}");
    assert!(text.contains("\"full_loading_angle_deg\": null"), "{text}");
    assert!(text.contains("\"pattern\": \"01\""), "{text}");
    let back: FeasibleSummary = read_result(&p).unwrap();
    assert_eq!(back, s);
    std::fs::remove_dir_all(d).unwrap();
}
