//! Moment arms of a muscle about the joints, two ways: torque over force at equilibrium, and
//! by virtual work, minus the derivative of the muscle-tendon path length with respect to
//! the joint angle (the tendon excursion method).
//!
//! With the muscle pulling with a constant force F, the network's equilibrium energy is
//! E*(theta) = U + F d, where d is the distance from the muscle's origin to its node (the
//! muscle-tendon path length up to a constant: the tendon's own length changes only by its
//! stretch) and U the elastic and contact energy. The torque on joint k is -dE*/dtheta_k
//! (the envelope theorem: the free nodes are at a minimum), so the moment arm tau_k/F equals
//! -dd/dtheta_k - (1/F) dU/dtheta_k. The second term is the change of stored elastic energy;
//! for tendons much stiffer than the load it is small, and the two moment arms agree.
//!
//! The posture's equilibrium is the question's, by the rule of one equilibrium per question
//! (from its drape: [`crate::equilibrium`]); the two postures a step either side start from
//! it, because a derivative follows that equilibrium along its branch (solved from their own
//! drapes they could land on another, and the difference would not be a derivative).

use nalgebra::Point3;

use crate::energy::System;
use crate::equilibrium::SceneSolver;
use crate::error::ModelError;
use crate::network::{Loads, Model, assemble};
use crate::skeleton::{Joint, Posture};
use crate::solver::SolverOptions;

/// One muscle's moment arm about one joint at one posture (mm; positive flexes).
#[derive(Debug, Clone, PartialEq)]
pub struct MomentArm {
    /// Muscle name.
    pub muscle: String,
    /// The joint.
    pub joint: Joint,
    /// Posture.
    pub posture: Posture,
    /// Joint torque over muscle force at equilibrium (mm).
    pub by_torque_mm: f64,
    /// Minus the derivative of the muscle-tendon path length, by central differences (mm).
    pub by_excursion_mm: f64,
    /// Minus the derivative of the equilibrium energy over F, by central differences (mm):
    /// equal to `by_torque_mm` up to the difference error (the envelope theorem).
    pub by_energy_mm: f64,
}

/// Moment arms of `muscle` (pulling alone with `force` N) about every joint in `joints` at
/// `posture`, differentiating with steps of `step_deg` degrees.
pub fn moment_arms(
    model: &Model,
    posture: Posture,
    muscle: &str,
    force: f64,
    joints: &[Joint],
    step_deg: f64,
    opts: &SolverOptions,
) -> Result<Vec<MomentArm>, ModelError> {
    let loads: Loads = [(muscle.to_string(), force)].into_iter().collect();
    let scene = assemble(model, posture, &loads)?;
    let load = scene
        .loads
        .iter()
        .find(|l| l.muscle == muscle)
        .expect("assemble checked the muscle")
        .clone();
    let mut solver = SceneSolver::new(&scene);
    let eq = solver.solve(&scene, None, opts)?;
    let state = |positions: &[Point3<f64>], sys: &System| {
        let d = (positions[load.node] - Point3::from(load.origin)).norm();
        let free: Vec<Point3<f64>> = sys.node_of_free.iter().map(|&i| positions[i]).collect();
        (d, sys.energy(&free, &free) + force * d)
    };
    let mut out = Vec::new();
    for &joint in joints {
        let h = step_deg.to_radians();
        let mut sample = |delta: f64| -> Result<(f64, f64), ModelError> {
            let s = assemble(
                model,
                joint.with_angle(posture, joint.angle(&posture) + delta),
                &loads,
            )?;
            let e = solver.solve(&s, Some(&eq.positions), opts)?;
            Ok(state(&e.positions, solver.system()))
        };
        let (d_plus, e_plus) = sample(step_deg)?;
        let (d_minus, e_minus) = sample(-step_deg)?;
        out.push(MomentArm {
            muscle: muscle.to_string(),
            joint,
            posture,
            by_torque_mm: eq
                .readout
                .joint_torques
                .get(joint.name())
                .copied()
                .unwrap_or(f64::NAN)
                / force,
            by_excursion_mm: -(d_plus - d_minus) / (2.0 * h),
            by_energy_mm: -(e_plus - e_minus) / (2.0 * h) / force,
        });
    }
    Ok(out)
}
