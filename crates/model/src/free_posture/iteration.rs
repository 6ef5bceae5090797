//! The outer iteration: damped Newton steps on the three joint residuals, accepted by the
//! fall of the finger's energy, and the cold check at the rest (see the module docs of
//! [`super`]).

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::finger::{angles_rad, degrees, with_angles};
use super::{Evaluation, FreeFinger, FreePosture, FreePostureFailure, PassiveWarning, Step};
use crate::error::ModelError;
use crate::skeleton::{Joint, Posture};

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

impl FreeFinger<'_> {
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
