//! The lesion report on a mallet finger at the study's extension: the comparison puts the
//! lesions in its result file, which reads back as written, and shows what a terminal
//! tendon rupture must show (nothing reaches P3; the DIP is extended by nothing, and rests
//! flexed beyond the intact finger's rest: the extension lag).

use extensor_model::SolverOptions;
use extensor_model::lesion::{Lesion, apply};
use extensor_model::network::Model;
use extensor_model::passive::PassiveModel;
use extensor_model::skeleton::Posture;
use extensor_study::files::{Provenance, read_result, write_result};
use extensor_study::lesion::{Figures, LesionInputs, LesionReport, compare, free_postures};

#[test]
fn a_mallet_report_records_its_lesions_and_reads_back() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/models/full.json");
    let intact = Model::load(path.as_ref()).unwrap();
    let lesions = [Lesion::parse("rupture:terminal_tendon").unwrap()];
    let lesioned = apply(&intact, &lesions, Posture::new(10.0, 10.0, 10.0)).unwrap();
    let postures = [("extension".to_string(), Posture::new(10.0, 10.0, 10.0))];
    let muscles: Vec<String> = ["EDC", "UI", "RI", "LU"].map(String::from).to_vec();
    let inputs = LesionInputs {
        intact: &intact,
        lesioned: &lesioned,
        postures: &postures,
        muscles: &muscles,
        load_n: 2.9,
        medial: "medial_tendon",
        terminal: "terminal_tendon",
        options: SolverOptions::default(),
    };
    let c = compare(&inputs, &|_, _| {}).unwrap();
    assert!(c.failures.is_empty(), "{:?}", c.failures);
    // Each muscle alone and all four.
    assert_eq!(c.patterns.len(), 5);
    for row in &c.patterns {
        let (i, l) = (row.intact.as_ref().unwrap(), row.lesioned.as_ref().unwrap());
        // The intact terminal tendon carries force to P3; the ruptured one none.
        assert!(i.terminal_n > 1.0, "{}: {}", row.pattern, i.terminal_n);
        assert_eq!(l.terminal_n, 0.0, "{}", row.pattern);
        // And the DIP: extended intact, not by the lesioned network (bound as in the
        // model crate's mallet test: the solver's residual moves a torque < 1e-4 N·mm).
        assert!(i.torques_nmm["dip_flexion"] < -1.0);
        assert!(l.torques_nmm["dip_flexion"] >= -1e-4);
    }
    let provenance = Provenance {
        git_revision: "test".into(),
        command: "test".into(),
        lesions: lesions.iter().map(ToString::to_string).collect(),
    };
    // The deformity: with nothing of the network left on P3, the DIP rests at the passive
    // curve's own zero (the model crate's mallet test derives it), flexed beyond the intact
    // rest, which the terminal tendon's extension torque holds more extended; no other
    // joint's rest is asked for here.
    let passive_path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/passive/kamper2002.json"
    );
    let passive = PassiveModel::read(passive_path.as_ref()).unwrap();
    let free = free_postures(&inputs, &passive, Posture::new(10.0, 10.0, 10.0));
    assert!(free.failures.is_empty(), "{:?}", free.failures);
    assert_eq!(free.rows.len(), 6, "2 load cases x 3 joints");
    let zero = passive.joints[2].relaxed_angle().unwrap().to_degrees();
    for r in free.rows.iter().filter(|r| r.joint == "dip_flexion") {
        assert!(r.deformity_deg > 1.0, "{}: a DIP lag, {r:?}", r.muscles);
        assert!((r.lesioned_deg - zero).abs() < 0.05, "{r:?} vs {zero}");
    }
    let mut report = c.report(
        "mallet",
        "",
        "",
        "full",
        &lesioned.record,
        &inputs,
        Vec::new(),
        provenance,
    );
    report.free_posture = free.rows;
    report.free_posture_note = free.note;
    assert_eq!(report.lesions.lesions, lesions);
    assert_eq!(report.provenance.lesions, ["rupture:terminal_tendon@0.5"]);
    let dir = std::env::temp_dir().join(format!("extensor-lesion-{}", std::process::id()));
    let file = dir.join("lesion.json");
    write_result(&file, &report).unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("\"rupture:terminal_tendon@0.5\""));
    let back: LesionReport = read_result(&file).unwrap();
    assert_eq!(back, report);
    std::fs::remove_dir_all(&dir).unwrap();
    let md = report.markdown(&Figures::default());
    assert!(md.contains("`rupture:terminal_tendon@0.5`") && md.contains("## Free posture"));
    assert!(md.contains("| EDC | dip_flexion |"), "{md}");
}
