//! Minimisers of the network energy: damped Newton (the default) and L-BFGS (a cross-check).

mod lbfgs;
mod line_search;
mod newton;
mod ordering;
mod sparse;

use std::fmt;

pub use lbfgs::Lbfgs;
pub use newton::Newton;
pub use sparse::SparseHessian;

use nalgebra::Point3;

/// Which minimiser to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Damped Newton with the analytic sparse Hessian (block Cholesky), an active-set model of
    /// the contacts and a backtracking line search.
    #[default]
    Newton,
    /// Limited-memory BFGS with a backtracking line search (slow; a cross-check).
    Lbfgs,
}

impl Method {
    /// Name used in results.
    pub fn name(self) -> &'static str {
        match self {
            Method::Newton => "newton",
            Method::Lbfgs => "lbfgs",
        }
    }
}

/// Settings of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Minimiser.
    pub method: Method,
    /// Converged when the largest free-node residual force is below this (N).
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Largest displacement of any node in one step (mm); also how far from a node the
    /// Newton step looks for contact pairs that may close.
    pub max_step: f64,
    /// Relative diagonal regularisation of the Newton system: the shift is this times the
    /// largest diagonal entry. It fixes the position of slack nodes, which the energy
    /// leaves undetermined, without moving determined ones measurably.
    pub regularization: f64,
    /// Axial stiffness given to slack elements in the Newton matrix (not in the energy), as a
    /// fraction of their own: it makes a slack chain follow its loaded end (see
    /// [`crate::energy::System::hessian_blocks`]). 0 turns it off. Cold and warm solves use
    /// the same: 1e-3 took 12 % fewer iterations than 1e-2 over 324 warm solves sampled from
    /// the identification's swarm, and 14 % fewer over the 66 cold solves of
    /// scripts/cold-solves.sh (a stiff coupling slows the steps of the taut network).
    pub slack_coupling: f64,
    /// The slack coupling is used while the largest residual force exceeds this (N); below
    /// it the slack chains have found their muscles and the exact Hessian converges faster
    /// (the coupling's stiffness, absent from the energy, makes convergence linear). Kept
    /// further down (1e-5 N), it saved another 15 % of the warm iterations but, solved to
    /// 1e-9 N, the trivial model's terminal force then depended on the EDC by 5e-4 N, which by
    /// that model's structure it cannot: a point off the equilibrium along a direction only
    /// the weak guides hold.
    pub slack_coupling_until: f64,
    /// What the Newton solver's diagonal shift is multiplied by from one iteration to the
    /// next after a step the line search took whole (after one it had to cut the shift
    /// grows 3x, and within an iteration 10x when a step fails); the stages of a cold
    /// solve's contact continuation use [`crate::equilibrium::COLD_SHIFT_RELAXATION`]
    /// instead.
    pub shift_relaxation: f64,
    /// Start a cold Newton solve with softer contacts (see
    /// [`crate::SceneSolver::solve`]); the answer is that of the scene's own kappa.
    pub contact_continuation: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            method: Method::Newton,
            tolerance: 1e-6,
            max_iterations: 5000,
            max_step: 3.0,
            regularization: 1e-10,
            slack_coupling: 1e-3,
            slack_coupling_until: 1e-3,
            shift_relaxation: 0.1,
            contact_continuation: true,
        }
    }
}

/// Why a minimiser stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The residual fell below the tolerance.
    Converged,
    /// The iteration limit was reached.
    MaxIterations,
    /// The line search found no decrease along the search direction.
    LineSearchFailed,
    /// The linear system could not be factorised.
    FactorizationFailed,
    /// The energy or a gradient became non-finite.
    NonFinite,
}

impl fmt::Display for Termination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Termination::Converged => "converged",
            Termination::MaxIterations => "iteration limit reached",
            Termination::LineSearchFailed => "line search found no decrease",
            Termination::FactorizationFailed => "Newton system could not be factorised",
            Termination::NonFinite => "energy became non-finite",
        })
    }
}

/// The result of a minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// Free node positions (mm).
    pub x: Vec<Point3<f64>>,
    /// Iterations taken.
    pub iterations: usize,
    /// Largest free-node residual force at `x` (N).
    pub max_residual: f64,
    /// Why the minimiser stopped.
    pub termination: Termination,
    /// Which minimiser.
    pub method: Method,
    /// Largest residual force at the start of each iteration (N).
    pub residual_history: Vec<f64>,
    /// For a converged Newton solve: whether the equilibrium is stable (a minimum, not a
    /// saddle); `None` where it was not checked.
    pub stable: Option<bool>,
}

impl Minimum {
    /// Whether the tolerance was met.
    pub fn converged(&self) -> bool {
        self.termination == Termination::Converged
    }
}

/// A solve that stopped before meeting the tolerance: what it reached, and why it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct NotConverged {
    /// The minimiser's last state.
    pub last: Minimum,
    /// The tolerance that was asked for (N).
    pub tolerance: f64,
    /// The node with the largest residual force at the last state (its name) and that force
    /// (N); `None` where the minimiser was called without a scene.
    pub worst_node: Option<(String, f64)>,
    /// What the scene's geometry says about the failure, where it says something: a node
    /// caught on the end face of a finite cylinder, where the contact energy is discontinuous.
    pub hint: Option<String>,
}

impl fmt::Display for NotConverged {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "equilibrium not found: {} stopped after {} iterations ({}) with a residual force of {:.3e} N, above the tolerance of {:.1e} N",
            self.last.method.name(),
            self.last.iterations,
            self.last.termination,
            self.last.max_residual,
            self.tolerance
        )?;
        if let Some((node, force)) = &self.worst_node {
            write!(f, "; the largest is {force:.3e} N at node {node}")?;
        }
        if let Some(hint) = &self.hint {
            write!(f, "; {hint}")?;
        }
        Ok(())
    }
}
