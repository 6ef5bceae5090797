//! The model crate's integration tests, linked into one binary (one link step).

mod analytic_cases;
mod bad_input;
mod common;
mod cross_check;
mod derivatives;
mod one_equilibrium;
mod parameters;
mod relaid;
mod sensitivity;
mod slack_chains;
mod torques;
mod virtual_work;
mod wrench;
