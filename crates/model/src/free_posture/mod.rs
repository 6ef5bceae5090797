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

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use serde::Serialize;

use crate::equilibrium::{Equilibrium, SceneSolver};
use crate::error::ModelError;
use crate::network::{Loads, Model, assemble};
use crate::passive::{Outside, PassiveModel};
use crate::scene::Scene;
use crate::skeleton::{Joint, Posture};
use crate::solver::SolverOptions;

pub(crate) use carry::carry_to_posture;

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

/// A free finger: a model under loads with passive moments, whose residual torques can be
/// evaluated at any posture and solved for their zero.
pub struct FreeFinger<'a> {
    model: Model,
    loads: FreeFingerLoads,
    passive: &'a PassiveModel,
    opts: FreePostureOptions,
    solver: Option<SceneSolver>,
    inner_solves: usize,
}

/// Whether the step from `cur` to `next` is taken: the finger's energy falls by at least a
/// ten-thousandth of the fall its gradient predicts, r · Δq (an Armijo condition on the
/// energy: the free finger moves downhill, through unstable regions where |r| grows before it
/// falls); or, near the rest, where the energy's fall (~|r|²/K) is lost in its rounding, |r|
/// falls by a ten-thousandth and the energy does not rise beyond that rounding.
fn accepts(cur: &Evaluation, next: &Evaluation, norm: f64) -> bool {
    let dq = (degrees(&next.posture) - degrees(&cur.posture)).map(f64::to_radians);
    let predicted = cur.residual().dot(&dq);
    let fall = cur.energy_nmm - next.energy_nmm;
    let rounding = 1e-12 * cur.energy_nmm.abs().max(1.0);
    (predicted > 0.0 && fall >= 1e-4 * predicted && fall > rounding)
        || (next.residual().norm() <= (1.0 - 1e-4) * norm && fall > -rounding)
}

fn angles_rad(p: &Posture) -> [f64; 3] {
    [p.mcp.to_radians(), p.pip.to_radians(), p.dip.to_radians()]
}

fn with_angles(p: Posture, q: Vector3<f64>) -> Posture {
    Posture {
        mcp: q[0],
        pip: q[1],
        dip: q[2],
        abd: p.abd,
    }
}

fn degrees(p: &Posture) -> Vector3<f64> {
    Vector3::new(p.mcp, p.pip, p.dip)
}

/// The network's energy at its equilibrium `eq` of `scene` (N·mm): elastic and contact
/// energy plus every muscle's F |x − origin|, whose derivative with respect to a joint angle
/// is minus the joint's torque (the envelope theorem, see [`crate::moment_arm`]).
fn network_energy(solver: &SceneSolver, scene: &Scene, eq: &Equilibrium) -> f64 {
    let sys = solver.system();
    let free: Vec<Point3<f64>> = sys.node_of_free.iter().map(|&i| eq.positions[i]).collect();
    let loads: f64 = scene
        .loads
        .iter()
        .map(|l| l.force * (eq.positions[l.node] - Point3::from(l.origin)).norm())
        .sum();
    sys.energy(&free, &free) + loads
}

impl<'a> FreeFinger<'a> {
    /// The free finger of `model` under `loads` with `passive` moments. The network is the
    /// one the loaded muscles reach ([`Model::restricted_to`]), as for every question.
    pub fn new(
        model: &Model,
        loads: &FreeFingerLoads,
        passive: &'a PassiveModel,
        opts: FreePostureOptions,
    ) -> Result<FreeFinger<'a>, ModelError> {
        let bad = |loc: &str, msg: String| ModelError::invalid("free posture", loc, msg);
        if !(opts.tolerance_nmm > 0.0
            && opts.difference_step_deg > 0.0
            && opts.max_step_deg > 0.0
            && opts.min_stiffness_nmm_per_rad > 0.0)
        {
            return Err(bad(
                "options",
                "tolerance, difference step, largest step and stiffness floor must be > 0".into(),
            ));
        }
        if let Some(f) = loads.fingertip_force_n
            && !f.iter().all(|v| v.is_finite())
        {
            return Err(bad(
                "fingertip force",
                format!("{f:?}: components must be finite (N)"),
            ));
        }
        if !loads.offset_nmm.iter().all(|v| v.is_finite()) {
            return Err(bad("offset", "torque offsets must be finite (N·mm)".into()));
        }
        let loaded: Vec<String> = loads
            .muscles
            .iter()
            .filter(|(_, f)| **f > 0.0)
            .map(|(m, _)| m.clone())
            .collect();
        // Check the loads against the whole model (so an unknown muscle is named), then
        // keep what they reach.
        assemble(model, model.file.reference_posture, &loads.muscles)?;
        let restricted = model.restricted_to(&loaded);
        let muscles = loads
            .muscles
            .iter()
            .filter(|(m, _)| restricted.file.muscles.iter().any(|x| &&x.name == m))
            .map(|(m, f)| (m.clone(), *f))
            .collect();
        Ok(FreeFinger {
            model: restricted,
            loads: FreeFingerLoads {
                muscles,
                ..loads.clone()
            },
            passive,
            opts,
            solver: None,
            inner_solves: 0,
        })
    }

    /// Inner solves done so far.
    pub fn inner_solves(&self) -> usize {
        self.inner_solves
    }

    /// The residual torques at `posture`, the network solved cold from its drape
    /// (`warm` = `None`, the question's equilibrium, with no fallback) or from `warm`, an
    /// earlier evaluation whose equilibrium is carried to `posture`.
    pub fn evaluate(
        &mut self,
        posture: Posture,
        warm: Option<&Evaluation>,
    ) -> Result<Evaluation, ModelError> {
        let scene = assemble(&self.model, posture, &self.loads.muscles)?;
        let solver = self.solver.get_or_insert_with(|| SceneSolver::new(&scene));
        self.inner_solves += 1;
        let eq = match warm {
            Some(w) => {
                let start = carry_to_posture(
                    &self.model.skeleton,
                    &w.equilibrium.positions,
                    w.posture,
                    posture,
                );
                solver.solve(&scene, Some(&start), &self.opts.solver)?
            }
            None => solver.solve(&scene, None, &self.opts.solver)?,
        };
        let network_energy = network_energy(solver, &scene, &eq);
        Ok(self.torques(posture, &scene, eq, network_energy))
    }

    /// The cold solve at `posture` by the rule of one equilibrium per question, with the
    /// equilibrium of `branch` carried over as the fallback (see the module docs).
    fn evaluate_cold(
        &mut self,
        posture: Posture,
        branch: &Evaluation,
    ) -> Result<(Evaluation, Scene), ModelError> {
        let scene = assemble(&self.model, posture, &self.loads.muscles)?;
        let fallback = carry_to_posture(
            &self.model.skeleton,
            &branch.equilibrium.positions,
            branch.posture,
            posture,
        );
        let solver = self.solver.get_or_insert_with(|| SceneSolver::new(&scene));
        self.inner_solves += 1;
        let eq = solver.equilibrium(&scene, Some(&fallback), &self.opts.solver)?;
        let network_energy = network_energy(solver, &scene, &eq);
        Ok((self.torques(posture, &scene, eq, network_energy), scene))
    }

    fn torques(
        &self,
        posture: Posture,
        scene: &Scene,
        eq: Equilibrium,
        network_energy: f64,
    ) -> Evaluation {
        let network_nmm: [f64; 3] = std::array::from_fn(|k| {
            eq.readout
                .joint_torques
                .get(Joint::FLEXION[k].name())
                .copied()
                .unwrap_or(0.0)
        });
        let passive_nmm = self.passive.moments(angles_rad(&posture));
        let external_nmm = self.external(scene);
        let offset_nmm = self.loads.offset_nmm;
        let residual_nmm = std::array::from_fn(|k| {
            network_nmm[k] + passive_nmm[k] + external_nmm[k] + offset_nmm[k]
        });
        let angles = angles_rad(&posture);
        let tip_work = match (self.loads.fingertip_force_n, scene.fingertip.as_ref()) {
            (Some(f), Some(tip)) => Vector3::from(f).dot(&Vector3::from(tip.point)),
            _ => 0.0,
        };
        let offset_work: f64 = (0..3).map(|k| offset_nmm[k] * angles[k]).sum();
        let energy_nmm = network_energy + self.passive.energy(angles) - tip_work - offset_work;
        Evaluation {
            posture,
            network_nmm,
            passive_nmm,
            external_nmm,
            offset_nmm,
            residual_nmm,
            energy_nmm,
            equilibrium: eq,
        }
    }

    /// The moments of the applied fingertip force about the joints of `scene` (N·mm).
    fn external(&self, scene: &Scene) -> [f64; 3] {
        let (Some(f), Some(tip)) = (self.loads.fingertip_force_n, scene.fingertip.as_ref()) else {
            return [0.0; 3];
        };
        let f = Vector3::from(f);
        let p = Point3::from(tip.point);
        std::array::from_fn(|k| {
            scene
                .joints
                .iter()
                .find(|j| j.name == Joint::FLEXION[k].name())
                .map(|j| {
                    let a = Vector3::from(j.axis).normalize();
                    a.cross(&(p - Point3::from(j.center))).dot(&f)
                })
                .unwrap_or(0.0)
        })
    }

    /// The moments of the applied fingertip force at `posture` (N·mm), from the kinematics
    /// alone.
    fn external_at(&self, posture: Posture) -> Vector3<f64> {
        if self.loads.fingertip_force_n.is_none() {
            return Vector3::zeros();
        }
        let pose = crate::skeleton::SkeletonPose::new(&self.model.skeleton, posture);
        let p = pose.fingertip();
        let f = Vector3::from(self.loads.fingertip_force_n.expect("checked"));
        let joints = pose.joints();
        Vector3::from_fn(|k, _| {
            joints
                .iter()
                .find(|j| j.name == Joint::FLEXION[k].name())
                .map(|j| j.axis.cross(&(p - j.center)).dot(&f))
                .unwrap_or(0.0)
        })
    }

    /// −d(network torque)/dq at `at` (N·mm/rad), each column by a difference of warm
    /// solves `h` deg either side (`central`) or one side (forward, backward at the top of
    /// the range); a side that would leave [`FreePostureOptions::range_deg`] is not taken.
    fn network_stiffness(
        &mut self,
        at: &Evaluation,
        h: f64,
        central: bool,
    ) -> Result<Matrix3<f64>, ModelError> {
        let mut k = Matrix3::zeros();
        let q = degrees(&at.posture);
        for j in 0..3 {
            let (lo, hi) = self.opts.range_deg[j];
            let up = q[j] + h <= hi;
            let down = q[j] - h >= lo;
            let (a, b) = match (central, up, down) {
                (true, true, true) => (h, -h),
                (_, true, _) => (h, 0.0),
                (_, false, true) => (0.0, -h),
                (_, false, false) => {
                    return Err(ModelError::invalid(
                        "free posture",
                        "options",
                        format!(
                            "the difference step of {h} deg is wider than the range of {}",
                            Joint::FLEXION[j]
                        ),
                    ));
                }
            };
            let mut side = |d: f64| -> Result<Vector3<f64>, ModelError> {
                if d == 0.0 {
                    return Ok(Vector3::from(at.network_nmm));
                }
                let mut dq = Vector3::zeros();
                dq[j] = d;
                let e = self.evaluate(with_angles(at.posture, q + dq), Some(at))?;
                Ok(Vector3::from(e.network_nmm))
            };
            let col = (side(a)? - side(b)?) / (a - b).to_radians();
            k.set_column(j, &-col);
        }
        Ok(k)
    }

    /// The whole stiffness at `at` (see [`Stiffness`]), the network's by central
    /// differences of `h` deg.
    pub fn stiffness(&mut self, at: &Evaluation, h: f64) -> Result<Stiffness, ModelError> {
        let network = self.network_stiffness(at, h, true)?;
        Ok(self.assemble_stiffness(at, network, h))
    }

    fn assemble_stiffness(&self, at: &Evaluation, network: Matrix3<f64>, h: f64) -> Stiffness {
        let passive = Matrix3::from_diagonal(&Vector3::from(
            self.passive.stiffnesses(angles_rad(&at.posture)),
        ));
        let mut external = Matrix3::zeros();
        if self.loads.fingertip_force_n.is_some() {
            let q = degrees(&at.posture);
            for j in 0..3 {
                let mut dq = Vector3::zeros();
                dq[j] = h;
                let d = (self.external_at(with_angles(at.posture, q + dq))
                    - self.external_at(with_angles(at.posture, q - dq)))
                    / (2.0 * h.to_radians());
                external.set_column(j, &-d);
            }
        }
        let total = network + passive + external;
        let sym = (total + total.transpose()) * 0.5;
        let mut eigenvalues: Vec<f64> = SymmetricEigen::new(sym)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        eigenvalues.sort_by(f64::total_cmp);
        let asymmetry = ((total - total.transpose()) * 0.5).amax();
        let arr = |m: Matrix3<f64>| -> [[f64; 3]; 3] {
            std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
        };
        Stiffness {
            total: arr(total),
            network: arr(network),
            passive: arr(passive),
            external: arr(external),
            eigenvalues: [eigenvalues[0], eigenvalues[1], eigenvalues[2]],
            asymmetry,
        }
    }

    fn failure(
        &self,
        joint: Option<Joint>,
        reason: String,
        at: &Evaluation,
        iterations: usize,
    ) -> ModelError {
        ModelError::FreePosture(Box::new(FreePostureFailure {
            joint,
            reason,
            posture: at.posture,
            residual_nmm: Some(at.residual_nmm),
            iterations,
        }))
    }

    /// The joint whose stiffness |K_kk| is below the floor, with an error that says why.
    fn check_restoring(
        &self,
        k: &Matrix3<f64>,
        network: &Matrix3<f64>,
        at: &Evaluation,
        iterations: usize,
    ) -> Result<(), ModelError> {
        let passive = self.passive.stiffnesses(angles_rad(&at.posture));
        for j in 0..3 {
            if k[(j, j)].abs() < self.opts.min_stiffness_nmm_per_rad {
                return Err(self.failure(
                    Some(Joint::FLEXION[j]),
                    format!(
                        "no restoring torque: its stiffness is {:.3e} N·mm/rad (network {:.3e}, \
                         passive {:.3e}), below the floor of {} N·mm/rad, so nothing determines \
                         its angle; give the joint a passive moment or load a muscle that \
                         crosses it",
                        k[(j, j)],
                        network[(j, j)],
                        passive[j],
                        self.opts.min_stiffness_nmm_per_rad
                    ),
                    at,
                    iterations,
                ));
            }
        }
        Ok(())
    }

    /// The damped Newton step (K + mu I)⁻¹ r (deg), K's symmetric part with its eigenvalues
    /// clamped to the floor where it is not positive definite: with mu = 0 the Newton step,
    /// with mu large r / mu, each joint turned the way its residual torque pushes it (the
    /// steepest descent of the finger's energy, whose gradient is −r).
    fn damped_step(&self, k: &Matrix3<f64>, r: &Vector3<f64>, mu: f64) -> Vector3<f64> {
        let floor = self.opts.min_stiffness_nmm_per_rad;
        let sym = (k + k.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym);
        let step_rad = if eig.eigenvalues.iter().all(|&l| l > floor)
            && let Some(inv) = (k + Matrix3::identity() * mu).try_inverse()
        {
            inv * r
        } else {
            let clamped = eig.eigenvalues.map(|l| 1.0 / (l.max(floor) + mu));
            eig.eigenvectors * Matrix3::from_diagonal(&clamped) * eig.eigenvectors.transpose() * r
        };
        step_rad.map(f64::to_degrees)
    }

    /// Solves for the rest from `start` (see the module docs).
    pub fn solve(&mut self, start: Posture) -> Result<FreePosture, ModelError> {
        let opts = self.opts;
        for (k, joint) in Joint::FLEXION.iter().enumerate() {
            let (lo, hi) = opts.range_deg[k];
            let v = joint.angle(&start);
            if !(v >= lo && v <= hi) {
                return Err(ModelError::invalid(
                    "free posture",
                    "start",
                    format!(
                        "{joint} = {v} deg is outside the range the solve keeps to ({lo} to {hi} deg)"
                    ),
                ));
            }
        }
        let mut cur = self.evaluate(start, None)?;
        let mut iterations = 0;
        let mut cold_checks = 0;
        let mut history = Vec::new();
        let h = opts.difference_step_deg;
        // The Levenberg-Marquardt damping of the Newton step (N·mm/rad).
        let mut mu = 0.0;
        let (final_eval, scene) = loop {
            while cur.max_residual_nmm() >= opts.tolerance_nmm {
                if iterations >= opts.max_iterations {
                    return Err(self.failure(
                        None,
                        format!(
                            "no convergence: {} Newton iterations did not bring every residual \
                             below {} N·mm",
                            opts.max_iterations, opts.tolerance_nmm
                        ),
                        &cur,
                        iterations,
                    ));
                }
                let network = self.network_stiffness(&cur, h, false)?;
                let k = self.assemble_stiffness(&cur, network, h);
                let total = Matrix3::from_fn(|r, c| k.total[r][c]);
                let r = cur.residual();
                let q = degrees(&cur.posture);
                let norm = r.norm();
                let scale = (total.trace() / 3.0).max(opts.min_stiffness_nmm_per_rad);
                let mut accepted = None;
                let mut last_error = None;
                let mut blocked = None;
                let mut fraction = 1.0;
                for _ in 0..16 {
                    let mut step = self.damped_step(&total, &r, mu);
                    let largest = step.amax();
                    if largest > opts.max_step_deg {
                        step *= opts.max_step_deg / largest;
                    }
                    // The largest fraction of the step that stays within the range.
                    fraction = 1.0;
                    blocked = None;
                    for j in 0..3 {
                        let (lo, hi) = opts.range_deg[j];
                        let to = q[j] + step[j];
                        let limit = if to > hi {
                            Some((hi - q[j]) / step[j])
                        } else if to < lo {
                            Some((lo - q[j]) / step[j])
                        } else {
                            None
                        };
                        if let Some(f) = limit
                            && f < fraction
                        {
                            fraction = f.max(0.0);
                            blocked = Some(j);
                        }
                    }
                    if fraction > 1e-6 {
                        let trial = with_angles(cur.posture, q + step * fraction);
                        match self.evaluate(trial, Some(&cur)) {
                            Ok(e) if accepts(&cur, &e, norm) => {
                                accepted = Some(e);
                                break;
                            }
                            Ok(_) => {}
                            Err(e) => last_error = Some(e),
                        }
                    }
                    mu = if mu == 0.0 { 0.1 * scale } else { mu * 4.0 };
                }
                iterations += 1;
                let Some(next) = accepted else {
                    if let Some(j) = blocked {
                        let (lo, hi) = opts.range_deg[j];
                        return Err(self.failure(
                            Some(Joint::FLEXION[j]),
                            format!(
                                "the torques do not balance within {lo} to {hi} deg: the \
                                 iteration pushes the joint beyond its range (network {:.3} \
                                 N·mm, passive {:.3} N·mm there)",
                                cur.network_nmm[j], cur.passive_nmm[j]
                            ),
                            &cur,
                            iterations,
                        ));
                    }
                    let why = match last_error {
                        Some(e) => format!("; the last inner solve failed: {e}"),
                        None => String::new(),
                    };
                    return Err(self.failure(
                        None,
                        format!("no convergence: no damped Newton step reduces the residual{why}"),
                        &cur,
                        iterations,
                    ));
                };
                mu = if mu < 1e-3 * scale { 0.0 } else { mu / 4.0 };
                history.push(Step {
                    posture: next.posture,
                    max_residual_nmm: next.max_residual_nmm(),
                    fraction,
                });
                cur = next;
            }
            cold_checks += 1;
            let (cold, scene) = self.evaluate_cold(cur.posture, &cur)?;
            if cold.max_residual_nmm() < opts.tolerance_nmm {
                break (cold, scene);
            }
            if cold_checks > opts.max_cold_rounds {
                return Err(self.failure(
                    None,
                    format!(
                        "the network's equilibrium from its drape at the posture found is not \
                         the one the iteration followed, {} times over (its residual is \
                         {:.3e} N·mm): the rest depends on the equilibrium's branch",
                        cold_checks,
                        cold.max_residual_nmm()
                    ),
                    &cold,
                    iterations,
                ));
            }
            cur = cold;
        };
        let stiffness = self.stiffness(&final_eval, h)?;
        let network = Matrix3::from_fn(|r, c| stiffness.network[r][c]);
        let total = Matrix3::from_fn(|r, c| stiffness.total[r][c]);
        self.check_restoring(&total, &network, &final_eval, iterations)?;
        let angles = angles_rad(&final_eval.posture);
        let passive_warnings = Joint::FLEXION
            .iter()
            .enumerate()
            .filter_map(|(k, &joint)| {
                let pj = &self.passive.joints[k];
                pj.outside(angles[k]).map(|outside| PassiveWarning {
                    joint,
                    angle_deg: angles[k].to_degrees(),
                    outside,
                    range_deg: [pj.range_deg.0, pj.range_deg.1],
                    fit_range_deg: [pj.fit_range_deg.0, pj.fit_range_deg.1],
                })
            })
            .collect();
        Ok(FreePosture {
            start,
            evaluation: final_eval,
            scene,
            stiffness,
            iterations,
            inner_solves: self.inner_solves,
            cold_checks,
            history,
            passive_warnings,
            tolerance_nmm: opts.tolerance_nmm,
        })
    }
}
