//! The anatomy against the published cadaver experiments, claim by claim: what the model
//! tests used to check with bounds of their own (tendon forces above zero, moment arms
//! below -0.5 mm, intrinsic arms in ranges recalled from memory) is checked here against the
//! sourced numbers and bands of experiments/validation/, read and measured through
//! `extensor_study::validation` (each file gives the citation, where every number was read,
//! and why its band is what it is). No number of a paper is written here.
//!
//! - the intrinsics' MCP moment arms, both models: An et al. 1983 (J Biomech 16:419);
//! - the EDC's terminal share in the nine postures and over them, the full model: Lee et al.
//!   2008a (J Biomech Eng 130:051014); the trivial model joins nothing to the lateral bands,
//!   so its EDC sends nothing to the terminal tendon (r = 0 by its topology);
//! - the EDC alone extends every joint in every study posture, the full model: Nimbarte et
//!   al. 2008 (J Orthop Surg Res 3:27);
//! - the lateral bands' heights over the PIP and their palmar migration, both models:
//!   Garcia-Elias et al. 1991a (J Hand Surg Am 16:1130), and the bands dorsal over P2 in
//!   flexion (the anatomy references of colzani2016_retinacular_ligaments.json).
//!
//! Rows a file marks `tests: skeleton` (a joint head's radius or shape in the study's
//! skeleton) are not among these. The whole of every file on the full model is
//! crates/study/tests/validation/models.rs; here each claim fails on its own, naming its rows.

use extensor_model::network::Model;
use extensor_study::validation::{
    Experiment, ModelValidation, Outcome, Row, RunOptions, Tests, validate,
};

use crate::common::repo;

/// The experiment experiments/validation/`name`.json.
pub fn experiment(name: &str) -> Experiment {
    let path = repo(&format!("experiments/validation/{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    Experiment::parse(&text, &path.display().to_string()).unwrap_or_else(|e| panic!("{e}"))
}

/// `exp` with only its quantities `names` (each must exist: a renamed quantity fails here,
/// not silently).
pub fn only(exp: &Experiment, names: &[&str]) -> Experiment {
    for n in names {
        assert!(
            exp.quantities.iter().any(|q| q.name == *n),
            "{}: no quantity {n}",
            exp.name
        );
    }
    let mut out = exp.clone();
    out.quantities.retain(|q| names.contains(&q.name.as_str()));
    out
}

/// The shipped model data/models/`name`.json.
pub fn shipped(name: &str) -> Model {
    let path = repo(&format!("data/models/{name}.json"));
    Model::load(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"))
}

/// The rows of `exps` on `model`, every solve converged.
pub fn rows(exps: &[Experiment], model: &Model) -> ModelValidation {
    let v = validate(exps, model, None, &RunOptions::default(), &|_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(v.solver.failures, 0, "{}: a solve failed", v.model);
    v
}

/// Every row of `v` applies, tests the network, and lies within its band; `expected` rows.
fn assert_all_within(v: &ModelValidation, expected: usize) {
    let all: Vec<&Row> = v.rows().collect();
    assert_eq!(all.len(), expected, "{}: {} rows", v.model, all.len());
    let bad: Vec<String> = all
        .iter()
        .filter(|r| !r.within_band() || r.tests != Tests::Network)
        .map(|r| r.to_string())
        .collect();
    assert!(
        bad.is_empty(),
        "{} model, outside the cadavers' bands:\n{}",
        v.model,
        bad.join("\n")
    );
}

/// The interossei's and the lumbrical's MCP flexion moment arms, averaged over MCP 0-90 deg
/// as the file defines them, lie in An et al. 1983's bands (mean +- 2 SD of their
/// specimens) in both models: the two share the intrinsics' path over the MCP (pulleys a
/// and f), which this tests.
#[test]
fn intrinsic_mcp_moment_arms_lie_in_an_1983s_bands_in_both_models() {
    let exp = only(
        &experiment("an1983_moment_arms"),
        &["ui_mcp_flexion", "ri_mcp_flexion", "lu_mcp_flexion"],
    );
    for name in ["full", "trivial"] {
        assert_all_within(&rows(std::slice::from_ref(&exp), &shipped(name)), 3);
    }
}

/// The EDC alone (11.8 N) splits its force between the terminal tendon and the central slip
/// as Lee et al. 2008a's specimens did, r = T / (T + C) within their band at each of the
/// nine postures and over them (the full model; with every joint extended it is the one
/// calibrated number, `lee_2008s_terminal_share_with_every_joint_extended_is_the_calibrated_one`,
/// the other postures are predictions). The trivial model joins no structure to the lateral
/// bands: its EDC reaches the central slip alone, r = 0 exactly, whatever the posture.
#[test]
fn the_edcs_terminal_share_lies_in_lee_2008s_band_in_every_posture() {
    let exp = only(&experiment("lee2008_slip_forces"), &["r_each", "r_mean"]);
    assert_all_within(&rows(std::slice::from_ref(&exp), &shipped("full")), 10);
    let trivial = rows(&[exp], &shipped("trivial"));
    for r in trivial.rows() {
        assert_eq!(r.model_value, Some(0.0), "{}", r);
    }
}

/// The EDC pulling alone at 2.9 N extends the MCP, the PIP and the DIP (a torque per newton
/// below the file's -0.5 mm threshold of no action, flexion positive) in each of the study's
/// three postures, as Nimbarte et al. 2008 saw it extend all three joints of their
/// specimens (the full model).
#[test]
fn the_edc_alone_extends_every_joint_in_every_study_posture() {
    let exp = only(
        &experiment("nimbarte2008_joint_actions"),
        &["edc_mcp", "edc_pip", "edc_dip"],
    );
    for q in &exp.quantities {
        let loads = exp.loads_of(q).expect("the file gives the loads");
        assert_eq!(loads.muscles.len(), 1, "{}: the EDC alone", q.name);
        assert_eq!(loads.muscles.get("EDC"), Some(&2.9), "{}", q.name);
        assert_eq!(
            q.postures.as_deref(),
            Some(&["extension", "mid-flexion", "flexion"].map(String::from)[..]),
            "{}: the study's postures",
            q.name
        );
    }
    let study = extensor_model::skeleton::PostureFile::read(&repo("data/postures.json")).unwrap();
    for (name, p) in &study.postures {
        assert_eq!(
            exp.angles(name),
            Some([p.mcp, p.pip, p.dip]),
            "{name}: the file's posture is the study's"
        );
    }
    let v = rows(&[exp], &shipped("full"));
    assert_all_within(&v, 9);
    assert!(v.rows().all(|r| r.model_value.is_some_and(|t| t < 0.0)));
}

/// Where the lateral bands lie: their heights over the PIP centre in the study's three
/// postures and their palmar migration from extension to flexion (Garcia-Elias et al.
/// 1991a), dorsal of the PIP over P2 in flexion (the triangular ligament's anatomy, Colzani
/// et al. 2016 via an anatomy reference), and, with the triangular and transverse
/// retinacular ligaments removed, still migrating palmarly (Harris and Rutledge 1972, J Bone
/// Joint Surg Am 54:713). Both models, which differ in what holds the bands over P1 only.
#[test]
fn the_lateral_bands_lie_where_the_cadavers_put_them_in_both_models() {
    let exps = [
        only(
            &experiment("garcia_elias1991_geometry"),
            &[
                "lateral_band_height_extension",
                "lateral_band_height_mid_flexion",
                "lateral_band_height_flexion",
                "lateral_band_palmar_migration",
            ],
        ),
        only(
            &experiment("colzani2016_retinacular_ligaments"),
            &["lateral_bands_dorsal_over_p2_in_flexion"],
        ),
        only(
            &experiment("harris_rutledge1972_ligaments"),
            &["bands_migrate_without_ligaments"],
        ),
    ];
    for name in ["full", "trivial"] {
        let v = rows(&exps, &shipped(name));
        assert!(v.rows().all(|r| !matches!(r.outcome, Outcome::Failed(_))));
        assert_all_within(&v, 6);
    }
}
