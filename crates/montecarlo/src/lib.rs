//! The study's robustness experiment: perturbed parameter sets of the extensor network,
//! each solved in the study's postures under its loads, and every fibre's force read out.
//!
//! - [`experiment`]: the experiment file (sets, seed, ranges, postures, loads, bundles);
//! - [`perturb`]: what is perturbed and the draws of one set (seeded per set);
//! - [`geometry`]: how a set's model follows its bones (rebuilt on them, or morphed);
//! - [`study`]: the nominal solutions, the solves (rayon, each from its own drape), the
//!   read-outs;
//! - [`feasible`]: every muscle pattern's equilibrium (the feasible force sets' points).
//!
//! Results are plain rows; writing them is the caller's (xtask's) job.

mod error;
pub mod experiment;
pub mod feasible;
pub mod geometry;
pub mod perturb;
pub mod study;

pub use error::MonteCarloError;
pub use experiment::{MonteCarloExperiment, Ranges};
pub use geometry::{Geometry, Rebuilder};
pub use perturb::{Perturbable, Perturbed, Quantity, Sampler};
pub use study::{
    BundleMean, CaseFailure, CaseStats, Fiber, FiberForce, SetResult, Study, find_fibers,
};
