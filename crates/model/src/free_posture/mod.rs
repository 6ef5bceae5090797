//! The free finger: the joint angles at which the network's torques balance the joints'
//! passive moments (and an external fingertip force, if one is applied).
//!
//! # What is solved
//!
//! The unknowns are the MCP, PIP and DIP flexion angles q (MCP ab/adduction stays at the
//! start's value). At each posture the network is solved for its equilibrium (the inner
//! solve, [`crate::SceneSolver`]), and the residual torque of each joint k is
//!
//! ```text
//! r_k(q) = tau_network,k(q) + tau_passive,k(q_k) + tau_external,k(q) + offset_k      (N·mm)
//! ```
//!
//! - `tau_network`: the read-out's joint torque ([`crate::readout::Readout::joint_torques`]),
//!   the moment about the joint's flexion axis of every force the network puts on the bones
//!   distal to it; positive flexes.
//! - `tau_passive`: the joint's passive moment ([`crate::passive`]), the moment its tissues
//!   exert on the distal bones; positive flexes.
//! - `tau_external`: the moment of a force F applied *on* the fingertip by the world
//!   (N, global frame, fixed to the metacarpal): J_kᵀ F = (a_k × (p − c_k)) · F, with a_k
//!   the joint's flexion axis, c_k its centre and p the fingertip. This F is the opposite of
//!   the read-out's [`crate::wrench::FingertipForce::force`], which is the force the
//!   fingertip presses on the world when it holds the network's torques.
//! - `offset`: a constant torque per joint (N·mm), for a user's own extra moment.
//!
//! The finger is at rest where r(q) = 0: converged when every |r_k| is below
//! [`FreePostureOptions::tolerance_nmm`].
//!
//! # How
//!
//! An outer damped Newton iteration on the three residuals around the inner equilibrium
//! solve. Its Jacobian is −K, with K = −dr/dq the joints' stiffness with the network
//! re-equilibrated, by forward differences of [`FreePostureOptions::difference_step_deg`]
//! (each difference a warm inner solve from the iterate's equilibrium carried to the moved
//! posture, so that a derivative follows one equilibrium's branch). The step q += K⁻¹ r is
//! capped at [`FreePostureOptions::max_step_deg`] per joint; each trial's inner solve is
//! warm-started from the last accepted equilibrium carried to the trial posture (the nodes
//! move with the bone they lie on). Where K's symmetric part is not positive definite the
//! step uses its eigenvalues clamped to the floor [`FreePostureOptions::min_stiffness_nmm_per_rad`].
//! A step is taken when the finger's energy ([`Evaluation::energy_nmm`], whose gradient is
//! −r) falls by a ten-thousandth of what r · Δq predicts: the free finger moves downhill, also
//! through the flexed region where the network's torques destabilise the joints and |r|
//! grows before it falls (a merit of |r| alone stalled there from 15 of 48 starts of the
//! full model under the study's loads). Where it does not, the step is damped
//! (Levenberg-Marquardt: (K + mu I)⁻¹ r, mu growing fourfold), turning it toward r itself, each
//! joint moved the way its residual torque pushes it.
//!
//! # One equilibrium per question
//!
//! The network's equilibrium at the posture found must be the question's: the one the
//! inner solver reaches from the drape at that posture (docs/design.md, "One equilibrium per
//! question"), not the branch the warm starts followed. So once the residuals meet the
//! tolerance, the network is solved cold at that posture ([`crate::SceneSolver::equilibrium`],
//! the warm branch as its fallback only if the drape's solve fails) and the residual is
//! checked again; if it moved above the tolerance, the Newton iteration continues from the
//! cold equilibrium, at most [`FreePostureOptions::max_cold_rounds`] times. The reported
//! equilibrium is that cold solve.
//!
//! # Stability and refusals
//!
//! At the answer K is computed again by central differences, and its symmetric part's
//! eigenvalues are reported: the equilibrium is stable when all are positive. (The network
//! under constant muscle forces, the passive moments and a constant fingertip force are all
//! conservative, so K is a Hessian and symmetric up to the differences' error;
//! [`Stiffness::asymmetry`] reports how far.) An error, never a guess, names the joint when
//! it has no restoring torque at the rest (|K_kk| below the floor, so its angle is not
//! determined: the residual of a joint nothing acts on is zero at every angle, so the
//! iteration converges and only the stiffness tells), when it would leave
//! [`FreePostureOptions::range_deg`], or when the iteration does not converge.

mod carry;
mod finger;
mod iteration;

use nalgebra::Vector3;
use serde::Serialize;

use crate::equilibrium::Equilibrium;
use crate::error::ModelError;
use crate::network::{Loads, Model};
use crate::passive::{Outside, PassiveModel};
use crate::scene::Scene;
use crate::skeleton::{Joint, Posture};
use crate::solver::SolverOptions;

pub(crate) use carry::carry_to_posture;
pub use finger::FreeFinger;

/// What loads the free finger besides its passive moments.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FreeFingerLoads {
    /// Muscle forces (N).
    pub muscles: Loads,
    /// Force the world applies on the fingertip (N, global frame), if any: the opposite of
    /// the read-out's fingertip force (see the module docs).
    pub fingertip_force_n: Option<[f64; 3]>,
    /// A constant torque added at MCP, PIP and DIP (N·mm, positive flexes).
    pub offset_nmm: [f64; 3],
}

/// Settings of the free-posture solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreePostureOptions {
    /// Converged when every joint's residual torque is below this (N·mm). With the passive
    /// stiffnesses of tens of N·mm/rad, 1e-3 N·mm leaves the angles uncertain by ~1e-3 deg.
    pub tolerance_nmm: f64,
    /// Most Newton iterations (over all the rounds of cold checks).
    pub max_iterations: usize,
    /// Step of the forward differences of the Newton Jacobian and of the central differences
    /// of the reported stiffness (deg).
    pub difference_step_deg: f64,
    /// Largest change of any joint angle in one Newton step (deg).
    pub max_step_deg: f64,
    /// A joint whose stiffness |K_kk| is below this (N·mm/rad) has no restoring torque: its
    /// angle is not determined (the tolerance would leave it uncertain by more than
    /// tolerance / stiffness rad). Also the eigenvalue floor of the Newton step.
    pub min_stiffness_nmm_per_rad: f64,
    /// How often the Newton iteration may restart from a cold solve whose residual moved
    /// above the tolerance (see the module docs).
    pub max_cold_rounds: usize,
    /// The range each of MCP, PIP, DIP may take while solving (deg): narrower than
    /// [`Posture::RANGES`], the range a finger can be put in, because a finger that rests
    /// near the end of its range rests on its bones and capsule, which the model has not.
    pub range_deg: [(f64, f64); 3],
    /// The inner (network) solves.
    pub solver: SolverOptions,
    /// Solve on the whole model, not on the network the loaded muscles reach
    /// ([`crate::network::Model::restricted_to`], the rule of every other question). An
    /// adhesion needs it: a band stuck to one bone and inserted on another is stretched by
    /// the posture alone, though no loaded muscle pulls it (see
    /// [`crate::lesion::LesionRecord::has_adhesion`]).
    pub whole_network: bool,
}

impl Default for FreePostureOptions {
    fn default() -> Self {
        FreePostureOptions {
            tolerance_nmm: 1e-3,
            max_iterations: 60,
            difference_step_deg: 0.25,
            max_step_deg: 10.0,
            min_stiffness_nmm_per_rad: 1.0,
            max_cold_rounds: 3,
            range_deg: [(-30.0, 100.0), (-20.0, 110.0), (-30.0, 90.0)],
            solver: SolverOptions::default(),
            whole_network: false,
        }
    }
}

/// The torques at one posture (N·mm per joint, MCP, PIP, DIP; positive flexes).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The posture (deg).
    pub posture: Posture,
    /// The network's torques.
    pub network_nmm: [f64; 3],
    /// The passive moments.
    pub passive_nmm: [f64; 3],
    /// The external fingertip force's moments.
    pub external_nmm: [f64; 3],
    /// The constant offsets.
    pub offset_nmm: [f64; 3],
    /// Their sum, the residual.
    pub residual_nmm: [f64; 3],
    /// The free finger's energy (N·mm), whose gradient with respect to the angles (rad) is
    /// −residual: the network's elastic and contact energy at its equilibrium plus the
    /// muscles' F |x − origin|, the passive moments' energy, −F·p of the fingertip force and
    /// −offset·q. The Newton steps are accepted by its decrease.
    pub energy_nmm: f64,
    /// The network's equilibrium at the posture.
    pub equilibrium: Equilibrium,
}

impl Evaluation {
    /// The largest |residual| (N·mm).
    pub fn max_residual_nmm(&self) -> f64 {
        self.residual_nmm.iter().fold(0.0, |m, r| m.max(r.abs()))
    }

    fn residual(&self) -> Vector3<f64> {
        Vector3::from(self.residual_nmm)
    }
}

/// The stiffness K = −dr/dq of the free finger (N·mm/rad; row: residual of a joint, column:
/// angle of a joint, MCP, PIP, DIP), and its parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stiffness {
    /// The whole: network + passive + external.
    pub total: [[f64; 3]; 3],
    /// The network's, re-equilibrated at every difference (central differences).
    pub network: [[f64; 3]; 3],
    /// The passive moments' (diagonal, analytic).
    pub passive: [[f64; 3]; 3],
    /// The external fingertip force's (central differences of the kinematics).
    pub external: [[f64; 3]; 3],
    /// Eigenvalues of the symmetric part of `total`, ascending (N·mm/rad).
    pub eigenvalues: [f64; 3],
    /// Largest |K − Kᵀ| / 2 entry (N·mm/rad): zero for exact derivatives of a conservative
    /// system, so a measure of the differences' error.
    pub asymmetry: f64,
}

impl Stiffness {
    /// Whether every eigenvalue of the symmetric part is positive: a stable rest.
    pub fn stable(&self) -> bool {
        self.eigenvalues.iter().all(|&l| l > 0.0)
    }
}

/// A passive curve evaluated outside its ranges at the answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PassiveWarning {
    /// The joint.
    pub joint: Joint,
    /// Its angle (deg).
    pub angle_deg: f64,
    /// Outside which range.
    pub outside: Outside,
    /// The range the curve is used over (deg).
    pub range_deg: [f64; 2],
    /// The range it was fitted over (deg).
    pub fit_range_deg: [f64; 2],
}

/// One accepted Newton step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Step {
    /// The posture reached (deg).
    pub posture: Posture,
    /// Its largest |residual| (N·mm).
    pub max_residual_nmm: f64,
    /// The fraction of the Newton step taken.
    pub fraction: f64,
}

/// The free finger's rest.
#[derive(Debug, Clone, PartialEq)]
pub struct FreePosture {
    /// Where the solve started (deg).
    pub start: Posture,
    /// The torques at the rest, with the network's equilibrium from the drape (a cold
    /// solve; see the module docs).
    pub evaluation: Evaluation,
    /// The scene of that equilibrium.
    pub scene: Scene,
    /// The stiffness at the rest, its eigenvalues and whether it is stable.
    pub stiffness: Stiffness,
    /// Newton iterations.
    pub iterations: usize,
    /// Inner (network) solves, cold and warm, the stiffness's included.
    pub inner_solves: usize,
    /// Cold solves at postures the iteration converged at (1 when the first agreed).
    pub cold_checks: usize,
    /// The accepted steps, in order.
    pub history: Vec<Step>,
    /// Passive curves evaluated outside their ranges at the rest.
    pub passive_warnings: Vec<PassiveWarning>,
    /// The tolerance met (N·mm).
    pub tolerance_nmm: f64,
}

/// Why a free posture was not found.
#[derive(Debug, Clone, PartialEq)]
pub struct FreePostureFailure {
    /// The joint at fault, where one is.
    pub joint: Option<Joint>,
    /// What went wrong.
    pub reason: String,
    /// The last posture reached (deg).
    pub posture: Posture,
    /// Its residuals (N·mm), where they were computed.
    pub residual_nmm: Option<[f64; 3]>,
    /// Newton iterations done.
    pub iterations: usize,
}

impl std::fmt::Display for FreePostureFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "free posture not found: ")?;
        if let Some(j) = self.joint {
            write!(f, "{j}: ")?;
        }
        write!(
            f,
            "{} (at MCP {:.2}, PIP {:.2}, DIP {:.2} deg after {} Newton iterations",
            self.reason, self.posture.mcp, self.posture.pip, self.posture.dip, self.iterations
        )?;
        if let Some(r) = self.residual_nmm {
            write!(
                f,
                "; residual torques {:.3e}, {:.3e}, {:.3e} N·mm",
                r[0], r[1], r[2]
            )?;
        }
        write!(f, ")")
    }
}

/// Solves for the free finger's rest (see the module docs): `model` (intact or lesioned)
/// under `loads`, with `passive` moments, from `start`.
pub fn solve_free_posture(
    model: &Model,
    loads: &FreeFingerLoads,
    passive: &PassiveModel,
    start: Posture,
    opts: &FreePostureOptions,
) -> Result<FreePosture, ModelError> {
    FreeFinger::new(model, loads, passive, *opts)?.solve(start)
}
