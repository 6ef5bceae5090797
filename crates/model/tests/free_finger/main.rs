//! The free finger's tests (crates/model/src/free_posture.rs and passive.rs), linked into
//! one binary.

mod common;
mod lesions;
mod no_restoring_torque;
mod passive_curves;
mod round_trip;
mod stiffness;
