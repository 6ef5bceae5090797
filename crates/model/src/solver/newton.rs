//! Damped Newton's method with the analytic sparse Hessian.
//!
//! Each iteration solves (H + tau I) p = -g by a sparse Cholesky factorisation whose symbolic
//! analysis is shared by all iterations (and all solves of the same network). tau is the
//! smallest shift (times 10) that makes the matrix positive definite, remembered between
//! iterations and relaxed each time (Hessian modification). Two changes to H keep the
//! shift small far from the solution: each contact keeps only as much of its negative
//! curvature as leaves its node's own block positive semidefinite (the exact Hessian near a
//! stable equilibrium), and slack elements get a small axial stiffness so that a slack chain
//! follows the muscle that pulls it. The step is cut so that no node moves more than
//! `max_step`, then a backtracking line search on the cancellation-free energy accepts it.
//!
//! ## References
//! J. Nocedal and S. J. Wright, *Numerical Optimization*, 2nd ed., Springer 2006,
//! ch. 3.4 (Newton's method with Hessian modification) and 3.5 (step-length selection).

use nalgebra::{Point3, Vector3};

use super::line_search::backtrack;
use super::sparse::SparseHessian;
use super::{Method, Minimum, SolverOptions, Termination};
use crate::energy::{ContactCurvature, System};

/// A Newton minimiser bound to one network topology (it keeps the Hessian's pattern and
/// symbolic factorisation between solves).
pub struct Newton {
    hessian: SparseHessian,
    n_free: usize,
}

impl Newton {
    /// Prepares the sparse pattern and symbolic factorisation for `system`.
    pub fn new(system: &System) -> Newton {
        Newton {
            hessian: SparseHessian::new(system),
            n_free: system.n_free(),
        }
    }

    /// Whether `x` is a stable equilibrium: the exact Hessian (slack elements contributing
    /// nothing) plus a shift of `opts.regularization` times its largest diagonal entry is
    /// positive definite. A saddle (a band balanced on the crest of a bone, that a nudge
    /// would send sliding off) fails this test.
    pub fn is_stable(&mut self, system: &System, x: &[Point3<f64>], opts: &SolverOptions) -> bool {
        self.hessian
            .assemble(system, x, ContactCurvature::Exact, 0.0);
        let scale = self.hessian.max_diagonal().max(1e-12);
        self.hessian
            .add_to_diagonal(opts.regularization.max(1e-9) * scale);
        self.hessian.factorize()
    }

    /// The sparse Hessian (pattern size, factor size).
    pub fn hessian(&self) -> &SparseHessian {
        &self.hessian
    }

    /// Minimises the energy of `system` from `x0`. `system` must have the topology this
    /// solver was built for.
    pub fn minimize(
        &mut self,
        system: &System,
        x0: Vec<Point3<f64>>,
        opts: &SolverOptions,
    ) -> Minimum {
        assert_eq!(
            system.n_free(),
            self.n_free,
            "Newton solver built for another network"
        );
        let mut x = x0;
        let mut g = Vec::new();
        let mut g_trial = Vec::new();
        let mut dir = vec![Vector3::zeros(); self.n_free];
        let mut history = Vec::new();
        let finish = |x: Vec<Point3<f64>>, it: usize, res: f64, t: Termination, history| Minimum {
            x,
            iterations: it,
            max_residual: res,
            termination: t,
            method: Method::Newton,
            residual_history: history,
            stable: None,
        };
        // The diagonal shift of the last iteration (N/mm).
        let mut tau_memory: f64 = 0.0;
        for it in 0..=opts.max_iterations {
            system.gradient(&x, &mut g);
            let res = System::max_residual(&g);
            history.push(res);
            if !res.is_finite() {
                return finish(x, it, res, Termination::NonFinite, history);
            }
            if res < opts.tolerance {
                let stable = self.is_stable(system, &x, opts);
                let mut m = finish(x, it, res, Termination::Converged, history);
                m.stable = Some(stable);
                return m;
            }
            if it == opts.max_iterations {
                return finish(x, it, res, Termination::MaxIterations, history);
            }
            // The exact Hessian (near-quadratic convergence), shifted by tau I until it is
            // positive definite; tau is remembered between iterations and relaxed by 10 each
            // time. A saddle (a band balanced on the crest of a bone) has a negative
            // eigenvalue: the shift then just exceeds it and the step runs along that
            // direction, cut to `max_step`, which is how the saddle is left.
            self.hessian.assemble(
                system,
                &x,
                ContactCurvature::Convexified,
                opts.slack_coupling,
            );
            let scale = self.hessian.max_diagonal().max(1e-12);
            let floor = opts.regularization * scale;
            let mut tau = (tau_memory * 0.1).max(floor);
            self.hessian.add_to_diagonal(tau);
            let mut step = None;
            let mut factorized_once = false;
            for attempt in 0..40 {
                if self.hessian.factorize() {
                    factorized_once = true;
                    for (d, gi) in dir.iter_mut().zip(&g) {
                        *d = -gi;
                    }
                    self.hessian.solve(&mut dir);
                    let longest = dir.iter().map(|d| d.norm()).fold(0.0, f64::max);
                    if longest.is_finite() && (longest <= opts.max_step || attempt >= 30) {
                        let alpha0 = if longest > opts.max_step {
                            opts.max_step / longest
                        } else {
                            1.0
                        };
                        step = backtrack(system, &x, &g, &dir, alpha0, &mut g_trial);
                        if step.is_some() {
                            break;
                        }
                    } else if longest.is_finite() {
                        // Some node would move more than max_step: a node that little holds
                        // (a slack fibre, a muscle end on a slack string). Damp (Levenberg-
                        // Marquardt) rather than shorten the whole step, which would stall
                        // every other node with it.
                        let more = (tau * 3.0).max(res / opts.max_step);
                        self.hessian.add_to_diagonal(more);
                        tau += more;
                        continue;
                    }
                }
                // Not positive definite, or no decrease along the direction: shift more.
                let more = (tau * 9.0).max(1e-8 * scale);
                self.hessian.add_to_diagonal(more);
                tau += more;
            }
            tau_memory = tau;
            match step {
                Some(s) => x = s.x,
                None => {
                    let why = if factorized_once {
                        Termination::LineSearchFailed
                    } else {
                        Termination::FactorizationFailed
                    };
                    return finish(x, it, res, why, history);
                }
            }
        }
        unreachable!("the loop returns at max_iterations")
    }
}
