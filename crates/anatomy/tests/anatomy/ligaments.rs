//! The transverse retinacular ligament in the study's postures under the study's loads
//! (EDC, UI, RI and LU at 2.9 N), both models.
//!
//! What is sourced: in flexion the transverse retinacular ligaments pull the lateral bands
//! volarly over the PIP (Wheeless' Textbook of Orthopaedics, "Transverse and Oblique
//! Retinacular Ligament" [SECONDARY]); the quantity `transverse_retinacular_ligament_taut_in_flexion`
//! of experiments/validation/colzani2016_retinacular_ligaments.json reads that as the
//! ligament carrying at least 1 % of the muscles' pull in flexion. The same source says they
//! keep the bands from shifting dorsally as the PIP extends: so in extension a ligament is
//! not slack by any source (as the test was first worded), but its job there is to check a
//! shift, not to hold the bands down against the extensors' pull. What is tested beyond the
//! file is that the ligament is much less taut in extension than in flexion: its largest
//! tension in extension below a third of that in flexion. The third is our choice, a clear
//! margin that a ligament doing in extension what it does in flexion would not meet, not a
//! measured number.

use extensor_model::skeleton::PostureFile;
use extensor_study::validation::{Quantity, Statistic};

use crate::common::repo;
use crate::evidence::{experiment, only, rows, shipped};

/// The ligament's tension in extension may be at most this fraction of its tension in
/// flexion (our choice: see the module docs).
const EXTENSION_OVER_FLEXION: f64 = 1.0 / 3.0;

#[test]
fn the_transverse_retinacular_ligament_is_taut_in_flexion_and_much_less_in_extension() {
    let taut = only(
        &experiment("colzani2016_retinacular_ligaments"),
        &["transverse_retinacular_ligament_taut_in_flexion"],
    );
    // The same measurement (largest element tension over the sum of the muscle forces,
    // N/N) in both of the file's postures, the file's loads.
    let mut both = taut.clone();
    let q: &mut Quantity = &mut both.quantities[0];
    q.name = "transverse_retinacular_ligament_tension".into();
    q.postures = Some(vec!["extension".into(), "flexion".into()]);
    q.statistic = Statistic::Each;
    let study = PostureFile::read(&repo("data/postures.json")).unwrap();
    for name in ["extension", "flexion"] {
        let p = study.postures[name];
        assert_eq!(
            both.angles(name),
            Some([p.mcp, p.pip, p.dip]),
            "{name}: the file's posture is the study's"
        );
    }
    for name in ["full", "trivial"] {
        let model = shipped(name);
        let v = rows(std::slice::from_ref(&taut), &model);
        let row = v.rows().next().expect("one row");
        assert!(
            row.within_band(),
            "{name}: the ligament carries {:?} N/N of the pull in flexion, band from {:?}",
            row.model_value,
            row.band_lo
        );
        let v = rows(std::slice::from_ref(&both), &model);
        let value = |posture: &str| {
            v.rows()
                .find(|r| r.posture == posture)
                .and_then(|r| r.model_value)
                .unwrap_or_else(|| panic!("{name}: no value in {posture}"))
        };
        let (extension, flexion) = (value("extension"), value("flexion"));
        assert!(
            extension < EXTENSION_OVER_FLEXION * flexion,
            "{name}: {extension:.4} N/N in extension against {flexion:.4} in flexion"
        );
    }
}
