//! The free finger at one posture: its torques, its energy and its stiffness, each a
//! network solve (or a few) at that posture.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

use super::{Evaluation, FreeFingerLoads, FreePostureOptions, Stiffness, carry_to_posture};
use crate::equilibrium::{Equilibrium, SceneSolver};
use crate::error::ModelError;
use crate::network::{Model, assemble};
use crate::passive::PassiveModel;
use crate::scene::Scene;
use crate::skeleton::{Joint, Posture};

/// A free finger: a model under loads with passive moments, whose residual torques can be
/// evaluated at any posture and solved for their zero.
pub struct FreeFinger<'a> {
    pub(super) model: Model,
    pub(super) loads: FreeFingerLoads,
    pub(super) passive: &'a PassiveModel,
    pub(super) opts: FreePostureOptions,
    pub(super) solver: Option<SceneSolver>,
    pub(super) inner_solves: usize,
}

pub(super) fn angles_rad(p: &Posture) -> [f64; 3] {
    [p.mcp.to_radians(), p.pip.to_radians(), p.dip.to_radians()]
}

pub(super) fn with_angles(p: Posture, q: Vector3<f64>) -> Posture {
    Posture {
        mcp: q[0],
        pip: q[1],
        dip: q[2],
        abd: p.abd,
    }
}

pub(super) fn degrees(p: &Posture) -> Vector3<f64> {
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
        let restricted = if opts.whole_network {
            model.clone()
        } else {
            model.restricted_to(&loaded)
        };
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
    pub(super) fn evaluate_cold(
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
    pub(super) fn network_stiffness(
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

    pub(super) fn assemble_stiffness(
        &self,
        at: &Evaluation,
        network: Matrix3<f64>,
        h: f64,
    ) -> Stiffness {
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
}
