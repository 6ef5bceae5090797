//! Virtual work on the real models, for each muscle pulling alone at the three study
//! postures.
//!
//! With the muscle force F constant, the equilibrium energy is E* = U + F d (d: distance from
//! the muscle's origin to its node, the muscle-tendon length up to a constant; U: elastic and
//! contact energy), and the torque on joint k is -dE*/dtheta_k (envelope theorem). So
//! - tau/F = -(1/F) dE*/dtheta exactly: checked to 0.5 % of the muscle's largest moment arm,
//!   everywhere (central differences of the equilibrium, 0.25 deg);
//! - tau/F = -dd/dtheta - (1/F) dU/dtheta: the tendon-excursion moment arm differs from the
//!   torque one by the change of stored energy. Where a muscle's force runs along one chain of
//!   stiff tendons and bands, the tension all along is about F and the energy stored,
//!   sum T^2 / 2k, changes little as the joints turn: checked to 5 % there, in the trivial
//!   model. A chain runs alone where no ligament branching off it carries force: the
//!   trivial model's ligaments (the transverse retinacular ligaments from the lateral bands
//!   to P2's volar plate, the triangular ligament between the bands) take part of a band's
//!   pull when taut and change the tension along the band beyond them, and the energy of both
//!   then changes with the joints (the intrinsics alone in flexion, where the transverse
//!   retinacular ligament is taut: UI at the DIP, torque 4.68 mm per newton against an
//!   excursion of 4.22 mm, measured). The EDC's and the flexors' chains have no ligament on
//!   them, so they are always checked. In the full model the hood and fibres store energy as
//!   the joints turn (up to 12 % of the arm, measured), so only the exact identity is
//!   asserted.

use std::path::Path;

use extensor_model::moment_arm::moment_arms;
use extensor_model::network::{Loads, Model, assemble};
use extensor_model::skeleton::Posture;
use extensor_model::{SolverOptions, solve};

/// The trivial model's ligaments: strings from a muscle's chain to a bone or to another chain.
const LIGAMENTS: [&str; 2] = ["transverse_retinacular_ligament", "triangular_ligament"];

/// Whether a ligament carries force with `muscle` pulling alone at `posture` (above 1e-3 N,
/// a thousand times the solver's residual tolerance).
fn a_ligament_is_taut(model: &Model, posture: Posture, muscle: &str, opts: &SolverOptions) -> bool {
    let loads: Loads = [(muscle.to_string(), 2.9)].into_iter().collect();
    let scene = assemble(model, posture, &loads).unwrap();
    let eq = solve(&scene, opts).unwrap();
    scene
        .elements
        .iter()
        .zip(&eq.readout.tensions)
        .any(|(e, &t)| LIGAMENTS.contains(&e.structure.as_str()) && t > 1e-3)
}

#[test]
fn torque_is_the_derivative_of_the_equilibrium_energy() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    let opts = SolverOptions {
        tolerance: 1e-8,
        ..Default::default()
    };
    let joints = extensor_model::skeleton::Joint::FLEXION;
    let (mut checked, mut by_excursion) = (0, 0);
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
                let one_chain = name == "trivial" && !a_ligament_is_taut(&model, posture, m, &opts);
                if name == "trivial" && ["EDC", "FDS", "FDP"].contains(&m.as_str()) {
                    assert!(one_chain, "{m}: no ligament is on its chain");
                }
                for a in arms {
                    assert!(
                        (a.by_torque_mm - a.by_energy_mm).abs() <= 5e-3 * scale,
                        "{name} {m} {} at {posture:?}: torque/force {:.5} mm, -dE/dtheta/F {:.5} mm",
                        a.joint,
                        a.by_torque_mm,
                        a.by_energy_mm
                    );
                    if one_chain {
                        by_excursion += 1;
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
    // At least the trivial model's EDC, FDS and FDP, in every posture about every joint.
    assert!(by_excursion >= 3 * 3 * 3, "{by_excursion} excursion checks");
}
