//! The experiment-file features of the validation, on small networks whose answers follow
//! from statics: a ratio switch swept over the share of one total input (`sweep_of:
//! share`), a stiffness relative to another segment's (`relative_to`), a quantity that needs
//! one of a list of structures (`requires`), and a quantity that tests only the study's
//! skeleton (`tests: skeleton`). The numbers here are made up for the tests.

use extensor_study::validation::{Experiment, Outcome, Tests};

use super::common::{experiment_text, model, parse, run, values};

const ANGLES: &str = r#"{"p0": [0, 0, 0]}"#;

/// Three independent straight strings clear of the bones (they list no obstacles): the EDC's
/// to the middle phalanx (`medial_tendon`), the UI's to the distal phalanx
/// (`terminal_tendon`), the RI's to the distal phalanx too but as another structure
/// (`radial_band`); each muscle pulls along its string, whose insertion then takes the
/// muscle's whole force (to the solver's tolerance). E A = 100 N each.
fn three_strings() -> extensor_model::network::Model {
    model(
        r#"[{"name": "edc.end", "body": "metacarpal", "local": [-30, 8, 0]},
            {"name": "mid", "body": "proximal", "local": [10, 8, 0]},
            {"name": "p2.ins", "body": "middle", "local": [10, 8, 0], "fixed": true},
            {"name": "ui.end", "body": "metacarpal", "local": [-30, -9, 3]},
            {"name": "p3.ins", "body": "distal", "local": [5, -9, 3], "fixed": true},
            {"name": "ri.end", "body": "metacarpal", "local": [-30, -9, -3]},
            {"name": "p3.ins_r", "body": "distal", "local": [5, -9, -3], "fixed": true}]"#,
        r#"[{"name": "edc", "structure": "medial_tendon", "path": ["edc.end", "mid", "p2.ins"],
             "youngs_modulus": 100.0, "area": 1.0, "pre_strain": 0.0, "obstacles": []},
            {"name": "ui", "structure": "terminal_tendon", "path": ["ui.end", "p3.ins"],
             "youngs_modulus": 100.0, "area": 1.0, "pre_strain": 0.0, "obstacles": []},
            {"name": "ri", "structure": "radial_band", "path": ["ri.end", "p3.ins_r"],
             "youngs_modulus": 50.0, "area": 1.0, "pre_strain": 0.0, "obstacles": []}]"#,
        r#"[{"name": "EDC", "node": "edc.end", "origin": [-60, 8, 0]},
            {"name": "UI", "node": "ui.end", "origin": [-60, -9, 3]},
            {"name": "RI", "node": "ri.end", "origin": [-60, -9, -3]}]"#,
    )
}

/// A ratio switch over shares s of a 2 N input: the EDC (the reference muscle) at (1 - s) 2
/// N, each of the two scaled muscles (UI, RI) at s 2 / 2 N. With the EDC's string to the
/// central slip and only the UI's to the terminal tendon, T / C = (s / 2) / (1 - s): 0 at s =
/// 0, 1/6 at 0.25, 1/2 at 0.5, 3/2 at 0.75, +inf at 1 (no force on the central slip). The
/// ends lie on either side of 1: the order reverses. (Were the reference muscle left at 2 N,
/// T / C would be s / 2; were each scaled muscle given s 2 N, s / (1 - s).)
#[test]
fn a_sweep_of_shares_splits_one_input_between_the_reference_and_the_scaled_muscles() {
    let q = r#""name": "switch", "kind": "ratio_switch", "terminal": ["terminal_tendon"], "central": ["medial_tendon"],
        "reference_muscle": "EDC", "scaled_muscles": ["UI", "RI"], "sweep_of": "share",
        "ratios": [0, 0.25, 0.5, 0.75, 1],
        "loads": {"muscles": {"EDC": 2.0}, "source": {"tag": "CHOICE", "where": "t"}},
        "postures": ["p0"], "statistic": "each""#;
    let exp = parse(&experiment_text(ANGLES, "", &[(q, r#""lo": 1, "hi": 1"#)]));
    let v = run(&[exp], &three_strings());
    assert_eq!(values(&v, "switch"), [1.0], "the order reverses");
    let row = v.rows().next().unwrap();
    let shares = [0.0, 0.25, 0.5, 0.75, 1.0];
    assert_eq!(row.samples.len(), shares.len());
    for (sample, s) in row.samples.iter().zip(shares) {
        assert_eq!(sample.x, Some(s));
        assert_eq!(sample.label, format!("share={s}"));
        let want = (s / 2.0) / (1.0 - s);
        if s == 1.0 {
            assert_eq!(sample.value, f64::INFINITY, "no force on the central slip");
        } else {
            // The residual tolerance is 1e-6 N on forces of 0.25 to 2 N.
            assert!(
                (sample.value - want).abs() < 1e-5,
                "share {s}: T / C = {}, expected {want}",
                sample.value
            );
        }
    }
}

/// A share is a fraction of the input: a ratio above 1 in a sweep of shares is refused
/// before any solve, with the key path of the offending ratio.
#[test]
fn a_share_above_one_is_refused_with_its_key_path() {
    let q = r#""name": "switch", "kind": "ratio_switch", "terminal": ["terminal_tendon"], "central": ["medial_tendon"],
        "reference_muscle": "EDC", "scaled_muscles": ["UI"], "sweep_of": "share",
        "ratios": [0, 0.5, 1.5],
        "loads": {"muscles": {"EDC": 2.0}, "source": {"tag": "CHOICE", "where": "t"}},
        "postures": ["p0"], "statistic": "each""#;
    let text = experiment_text(ANGLES, "", &[(q, r#""lo": 1, "hi": 1"#)]);
    let file = "experiments/validation/test.json";
    let e = Experiment::parse(&text, file).unwrap_err().to_string();
    for needle in [file, "quantities[0].ratios[2]", "within [0, 1]", "1.5"] {
        assert!(e.contains(needle), "{needle:?} not in: {e}");
    }
    // The same ratios read as ratios (the default) are fine.
    let plain = text.replace(r#""sweep_of": "share","#, "");
    Experiment::parse(&plain, file).unwrap();
}

/// A stiffness relative to another segment is the ratio of the two structural stiffnesses:
/// each segment's elements in series, E A / L each, so a segment of rest length L1 over one
/// of L2 of the same string (same E A) is L2 / L1, and a whole string over another string is
/// (E1 A1 / R1) / (E2 A2 / R2). The rest lengths are the layout's (each span's share of the
/// string's rest length); the ratio is dimensionless.
#[test]
fn a_relative_stiffness_is_the_ratio_of_e_a_over_l() {
    let m = three_strings();
    let edc = &m.layout.strings[m.string_index("edc").unwrap()];
    let (r_edc, f0, f1) = (
        edc.rest_length,
        edc.spans[0].fraction,
        edc.spans[1].fraction,
    );
    let r_ri = m.layout.strings[m.string_index("ri").unwrap()].rest_length;
    let qs = [
        r#""name": "first_over_second", "kind": "stiffness", "strings": ["edc"], "from_node": "edc.end", "to_node": "mid",
           "relative_to": {"strings": ["edc"], "from_node": "mid", "to_node": "p2.ins"}, "statistic": "each""#,
        r#""name": "edc_over_ri", "kind": "stiffness", "strings": ["edc"],
           "relative_to": {"strings": ["ri"]}, "statistic": "each""#,
    ];
    let qs: Vec<(&str, &str)> = qs.iter().map(|q| (*q, r#""lo": 0"#)).collect();
    let v = run(&[parse(&experiment_text(ANGLES, "", &qs))], &m);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let segments = values(&v, "first_over_second")[0];
    assert!(close(segments, f1 / f0), "{segments} vs {}", f1 / f0);
    let strings = values(&v, "edc_over_ri")[0];
    let want = (100.0 / r_edc) / (50.0 / r_ri);
    assert!(close(strings, want), "{strings} vs {want}");
    assert!(v.rows().all(|r| r.unit == "1"), "a ratio is dimensionless");
}

/// A quantity that requires one of a list of structures applies when the model has any of
/// them, and otherwise is not applicable, its rows saying which structures it needed.
#[test]
fn a_quantity_without_any_structure_it_requires_is_not_applicable_and_names_them() {
    let base = r#""kind": "transmission", "structures": ["medial_tendon"], "postures": ["p0"], "statistic": "each""#;
    let missing =
        format!(r#""name": "missing", {base}, "requires": ["extensor_p1_attachment", "capsule"]"#);
    let present = format!(r#""name": "present", {base}, "requires": ["capsule", "medial_tendon"]"#);
    let exp = parse(&experiment_text(
        ANGLES,
        r#"{"EDC": 2.0}"#,
        &[(&missing, r#""lo": 0"#), (&present, r#""lo": 0"#)],
    ));
    let v = run(&[exp], &three_strings());
    let row = |name: &str| v.rows().find(|r| r.quantity == name).unwrap();
    match &row("missing").outcome {
        Outcome::NotApplicable(why) => {
            for needle in [
                "none of the structures",
                "\"extensor_p1_attachment\"",
                "\"capsule\"",
            ] {
                assert!(why.contains(needle), "{needle:?} not in: {why}");
            }
        }
        o => panic!("{o:?}"),
    }
    assert_eq!(row("missing").model_value, None);
    assert!(row("present").outcome.applies());
    let c = row("present").model_value.unwrap();
    assert!((c - 1.0).abs() < 1e-5, "the EDC's string takes it all: {c}");
}

/// A quantity marked `tests: skeleton` is reported like any other (its row, value and
/// outcome, and the mark) but left out of "every quantity of the network within its band"
/// (`network_within`), and counted in "every quantity within its band" (`all_within`).
#[test]
fn a_skeleton_quantity_is_out_of_network_within_and_in_all_within() {
    let q = |name: &str, tests: &str| {
        format!(
            r#""name": "{name}", "kind": "transmission", "structures": ["medial_tendon"], "postures": ["p0"],
               "statistic": "each"{tests}"#
        )
    };
    let (network, skeleton) = (q("network", ""), q("skeleton", r#", "tests": "skeleton""#));
    // c = 1 (the EDC's string takes its whole force): the band [0.5, 1.5] holds it, [2, 3]
    // does not.
    let (inside, outside) = (r#""lo": 0.5, "hi": 1.5"#, r#""lo": 2, "hi": 3"#);
    let validation = |network_band: &str, skeleton_band: &str| {
        let exp = parse(&experiment_text(
            ANGLES,
            r#"{"EDC": 2.0}"#,
            &[(&network, network_band), (&skeleton, skeleton_band)],
        ));
        run(&[exp], &three_strings())
    };
    let v = validation(inside, outside);
    let row = v.rows().find(|r| r.quantity == "skeleton").unwrap();
    assert_eq!(row.tests, Tests::Skeleton);
    assert_eq!(row.outcome, Outcome::Outside);
    assert!(row.model_value.is_some());
    assert_eq!(
        v.rows().find(|r| r.quantity == "network").unwrap().tests,
        Tests::Network,
        "the default"
    );
    assert!(v.network_within(), "the skeleton's row is left out");
    assert!(!v.all_within(), "but counts among all");
    let v = validation(outside, inside);
    assert!(!v.network_within() && !v.all_within());
    let v = validation(inside, inside);
    assert!(v.network_within() && v.all_within());
}
