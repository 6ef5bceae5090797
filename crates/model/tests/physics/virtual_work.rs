//! Virtual work on the real models, for each muscle pulling alone at the three study
//! postures.
//!
//! With the muscle force F constant, the equilibrium energy is E* = U + F d (d: distance from
//! the muscle's origin to its node, the muscle-tendon length up to a constant; U: elastic and
//! contact energy), and the torque on joint k is -dE*/dtheta_k (envelope theorem). So
//! - tau/F = -(1/F) dE*/dtheta exactly: checked to 0.5 % of the muscle's largest moment arm,
//!   everywhere (central differences of the equilibrium, 0.25 deg);
//! - tau/F = -dd/dtheta - (1/F) dU/dtheta: the tendon-excursion moment arm differs from the
//!   torque one by the change of stored energy. Where each muscle's force runs along one
//!   chain (the trivial model) that change is small; it is checked to 5 % there. In the full
//!   model the hood and fibres store energy as the joints turn (up to 12 % of the arm,
//!   measured), so only the exact identity is asserted.

use std::path::Path;

use extensor_model::SolverOptions;
use extensor_model::moment_arm::moment_arms;
use extensor_model::network::Model;
use extensor_model::skeleton::Posture;

#[test]
fn torque_is_the_derivative_of_the_equilibrium_energy() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    let opts = SolverOptions {
        tolerance: 1e-8,
        ..Default::default()
    };
    let joints = ["mcp_flexion", "pip_flexion", "dip_flexion"];
    let mut checked = 0;
    for name in ["full", "trivial"] {
        let model = Model::load(&dir.join(format!("{name}.json"))).unwrap();
        let muscles: Vec<String> = model.file.muscles.iter().map(|m| m.name.clone()).collect();
        for posture in [
            Posture::new(10.0, 10.0, 10.0),
            Posture::new(45.0, 45.0, 10.0),
            Posture::new(90.0, 90.0, 80.0),
        ] {
            for m in &muscles {
                let arms = moment_arms(&model, posture, m, 2.9, &joints, 0.25, &opts)
                    .unwrap_or_else(|e| panic!("{name} {m} at {posture:?}: {e}"));
                // Tolerances relative to the muscle's largest moment arm at this posture: a
                // joint the muscle barely moves has an arm too small for a relative test.
                let scale = arms
                    .iter()
                    .map(|a| a.by_torque_mm.abs())
                    .fold(0.0, f64::max);
                for a in arms {
                    assert!(
                        (a.by_torque_mm - a.by_energy_mm).abs() <= 5e-3 * scale,
                        "{name} {m} {} at {posture:?}: torque/force {:.5} mm, -dE/dtheta/F {:.5} mm",
                        a.joint,
                        a.by_torque_mm,
                        a.by_energy_mm
                    );
                    if name == "trivial" {
                        assert!(
                            (a.by_torque_mm - a.by_excursion_mm).abs() <= 0.05 * scale,
                            "{name} {m} {} at {posture:?}: torque/force {:.4} mm, -dL/dtheta {:.4} mm",
                            a.joint,
                            a.by_torque_mm,
                            a.by_excursion_mm
                        );
                    }
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 2 * 3 * 6 * 3);
}
