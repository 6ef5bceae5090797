//! The sensitivity stage: its output names, its summary file.

use extensor_model::network::Model;
use extensor_model::sensitivity::Parameter;
use extensor_model::skeleton::Posture;
use extensor_study::files::{read_result, write_result};
use extensor_study::sensitivity::{
    Axis, Output, SensitivityInputs, SensitivitySummary, Tendon, sensitivity,
};

/// Every output prints as the name the tables use and parses back; other names are
/// refused; the ranking floor follows the output's unit.
#[test]
fn outputs_print_and_parse_by_their_names() {
    let cases = [
        (Output::TendonForce(Tendon::Medial), "medial_tendon_n", 0.05),
        (
            Output::TendonForce(Tendon::Terminal),
            "terminal_tendon_n",
            0.05,
        ),
        (
            Output::JointTorque("pip_flexion".into()),
            "pip_flexion_torque_nmm",
            0.5,
        ),
        (Output::TipSagittal(Axis::X), "tip_sagittal_x_n", 0.05),
        (Output::TipSagittal(Axis::Y), "tip_sagittal_y_n", 0.05),
        (
            Output::Strain("terminal_tendon".into()),
            "strain_terminal_tendon",
            1e-4,
        ),
        (
            Output::BundleMean("ulnar_extensor_lateral_fibers".into()),
            "ulnar_extensor_lateral_fibers_mean_n",
            0.05,
        ),
    ];
    for (o, name, floor) in cases {
        assert_eq!(o.to_string(), name);
        assert_eq!(name.parse::<Output>().unwrap(), o);
        assert_eq!(o.ranking_floor(), floor, "{name}");
    }
    for bad in ["", "strain_", "_mean_n", "tip_n"] {
        assert!(bad.parse::<Output>().is_err(), "{bad:?}");
    }
}

/// The summary of a sensitivity of the trivial model round-trips: written, read back,
/// equal.
#[test]
fn the_summary_round_trips() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/models/trivial.json"
    );
    let model = Model::load(path.as_ref()).unwrap();
    let loads = [("EDC".to_string(), 2.9), ("LU".to_string(), 2.9)]
        .into_iter()
        .collect();
    let posture = Posture::new(45.0, 45.0, 10.0);
    let s = sensitivity(&SensitivityInputs {
        model: &model,
        posture,
        loads: &loads,
        parameters: None,
        options: Default::default(),
    })
    .unwrap();
    assert!(s.parameters.contains(&Parameter::MuscleForce("LU".into())));
    assert_eq!(s.rows.len(), s.parameters.len() * s.outputs.len());
    assert_eq!(s.elasticities().len(), s.outputs.len());
    let summary = s.summary(
        "data/models/trivial.json".into(),
        posture,
        loads,
        extensor_study::files::Provenance {
            git_revision: "r".into(),
            command: "c".into(),
            lesions: Vec::new(),
        },
    );
    assert!(!summary.largest.is_empty());
    let d = std::env::temp_dir().join(format!("extensor-sensitivity-{}", std::process::id()));
    let p = d.join("trivial.json");
    write_result(&p, &summary).unwrap();
    let back: SensitivitySummary = read_result(&p).unwrap();
    assert_eq!(back, summary);
    std::fs::remove_dir_all(d).unwrap();
}
