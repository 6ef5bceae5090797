//! Damped Newton's method with the analytic sparse Hessian.
//!
//! Each iteration solves (H + shift I) p = -g by a sparse LDL^T factorisation whose symbolic
//! analysis is shared by all iterations (and all solves of the same network), caps the step
//! so that no node moves more than `max_step`, and backtracks along p until the energy
//! decreases enough. The contact blocks drop their negative curvature term (a Gauss-Newton
//! model), which keeps H positive semidefinite; near the solution that term is of order
//! (node spacing / radius)^2 of the string stiffness, so convergence stays near-quadratic.
//!
//! ## References
//! J. Nocedal and S. J. Wright, *Numerical Optimization*, 2nd ed., Springer 2006,
//! ch. 3.4 (Newton's method with Hessian modification) and 3.5 (step-length selection).

use nalgebra::{Point3, Vector3};

use super::line_search::backtrack;
use super::sparse::SparseHessian;
use super::{Method, Minimum, SolverOptions, Termination};
use crate::energy::System;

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
        };
        // Levenberg-Marquardt damping carried over from the last iteration (N/mm).
        let mut damping = 0.0;
        for it in 0..=opts.max_iterations {
            system.gradient(&x, &mut g);
            let res = System::max_residual(&g);
            history.push(res);
            if !res.is_finite() {
                return finish(x, it, res, Termination::NonFinite, history);
            }
            if res < opts.tolerance {
                return finish(x, it, res, Termination::Converged, history);
            }
            if it == opts.max_iterations {
                return finish(x, it, res, Termination::MaxIterations, history);
            }
            // Exact Hessian first (near-quadratic convergence); the Gauss-Newton contact
            // model (positive semidefinite) if the exact one gives no usable direction.
            let mut step = None;
            for exact in [true, false] {
                self.hessian.assemble(system, &x, exact);
                let scale = self.hessian.max_diagonal().max(1e-12);
                damping *= 0.1;
                let mut shift = opts.regularization * scale + damping;
                self.hessian.add_to_diagonal(shift);
                for _attempt in 0..12 {
                    // Pivots below epsilon (negative curvature) are replaced by a stiff
                    // positive value: no step is taken along such directions.
                    if self.hessian.factorize(1e-12 * scale, 1e-2 * scale) {
                        for (d, gi) in dir.iter_mut().zip(&g) {
                            *d = -gi;
                        }
                        self.hessian.solve(&mut dir);
                        let longest = dir.iter().map(|d| d.norm()).fold(0.0, f64::max);
                        if longest.is_finite() && longest <= opts.max_step {
                            step = backtrack(system, &x, &g, &dir, 1.0, &mut g_trial);
                            if step.is_some() {
                                damping = shift - opts.regularization * scale;
                                break;
                            }
                        }
                        if longest.is_finite() && longest > opts.max_step {
                            // Levenberg-Marquardt damping: a node that nothing holds in some
                            // direction (a muscle end on a slack string) would otherwise
                            // take the whole step.
                            let more = (shift * 9.0).max(res / opts.max_step);
                            self.hessian.add_to_diagonal(more);
                            shift += more;
                            continue;
                        }
                    }
                    let more = (shift * 99.0).max(1e-6 * scale);
                    self.hessian.add_to_diagonal(more);
                    shift += more;
                }
                if step.is_some() {
                    break;
                }
            }
            match step {
                Some(s) => x = s.x,
                None => return finish(x, it, res, Termination::LineSearchFailed, history),
            }
        }
        unreachable!("the loop returns at max_iterations")
    }
}
