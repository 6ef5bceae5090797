//! The extensor mechanism of a finger as a network of tension-only elastic strings draped
//! over the bones: skeleton and postures, string networks, the equilibrium solver, scene
//! files and read-outs.
//!
//! # Example
//!
//! Load the full model, put it at a posture under a muscle force, solve the equilibrium and
//! read what it transmits:
//!
//! ```
//! use extensor_model::network::{Loads, Model, assemble};
//! use extensor_model::skeleton::Posture;
//! use extensor_model::{SolverOptions, solve};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models/full.json");
//! // path: data/models/full.json (its skeleton is found from the file's own folder)
//! let model = Model::load(&path)?;
//! let posture = Posture { mcp: 0.0, pip: 0.0, dip: 0.0, abd: 0.0 };
//! let loads: Loads = [("EDC".to_string(), 2.9)].into_iter().collect();
//! let scene = assemble(&model, posture, &loads)?;
//! let eq = solve(&scene, &SolverOptions::default())?;
//!
//! // Tension of every element (N), joint torques (N·mm, positive flexes) and the force the
//! // fingertip would press on the world to balance them (N).
//! let largest_n = eq.readout.tensions.iter().cloned().fold(0.0, f64::max);
//! let torques = &eq.readout.joint_torques;
//! println!("largest tension {largest_n:.3} N, torques {torques:?} N·mm");
//! // The extensor alone extends all three joints.
//! for joint in ["mcp_flexion", "pip_flexion", "dip_flexion"] {
//!     assert!(torques[joint] < 0.0, "{joint}");
//! }
//! // The muscle pulls its node with the force it was given.
//! assert!((eq.readout.muscle_forces[0].norm() - 2.9).abs() < 1e-9);
//! if let Some(tip) = &eq.readout.fingertip {
//!     println!("fingertip force {:?} N", tip.force);
//! }
//! # Ok(()) }
//! ```
//!
//! # Units
//!
//! Millimetres, newtons, N/mm for stiffness, MPa (= N/mm²) for Young's moduli, N·mm for
//! torques. Angles are degrees in files and on the command line, radians inside.
//!
//! # Frames
//!
//! One right-handed global frame, fixed to the metacarpal, with its origin at the centre of
//! the MCP joint. It is drawn for a right hand, palm down:
//!
//! ```text
//!        +y dorsal
//!         |
//!         |      metacarpal          P1             P2        P3
//!   ======|====================(MCP)=========(PIP)=======(DIP)=====> +x distal
//!         |                      origin
//!        /
//!      +z ulnar (toward the little finger; -z radial, toward the thumb)
//! ```
//!
//! Every bone has a local frame with the same axes at zero posture. The metacarpal's frame
//! is the global frame (the bone runs along -x from its base to the MCP centre). The
//! proximal, middle and distal phalanges have their origin at their proximal joint centre
//! and run along their local +x to the next joint centre (the distal phalanx to the
//! fingertip).
//!
//! A posture is (MCP flexion, PIP, DIP, MCP ab/adduction) in degrees. Flexion is positive:
//! it is a rotation about the local -z axis of the joint (right-hand rule), which turns the
//! distal bones toward -y, the palm. MCP ab/adduction is a rotation about the metacarpal's +y
//! axis applied before MCP flexion; positive turns the finger toward -z, the radial side. So
//! P1 = Ry(abd) Rz(-mcp), P2 = P1 Rz(-pip), P3 = P2 Rz(-dip).
//!
//! Each joint's axis in a scene is the axis of positive flexion (positive rotation = flexion),
//! so a positive joint torque flexes the joint and a negative one extends it; for
//! `mcp_abduction` a positive torque deviates the finger radially.

//!
//! # One equilibrium per question
//!
//! A scene can have more than one stable equilibrium (a band on either side of a head), and
//! a solve finds the one nearest its start. The equilibrium of a question is the one reached
//! from its own drape, a cold solve; batches apply the rule through
//! [`SceneSolver::equilibrium`], so no answer depends on what was solved before it. Nodes of
//! slack chains, which no force places, are listed in [`readout::Readout::undetermined`].
//! The [`equilibrium`] module gives the rule and why.

#![warn(missing_docs)]

pub mod energy;
pub mod equilibrium;
pub mod error;
pub mod files;
pub mod free_posture;
pub mod geometry;
pub mod json;
pub mod lesion;
pub mod moment_arm;
pub mod network;
pub mod passive;
pub mod readout;
pub mod scene;
pub mod sensitivity;
pub mod skeleton;
pub mod solver;
pub mod wrench;

pub use equilibrium::{Equilibrium, SceneSolver, Start, Stated, solve};
pub use error::ModelError;
pub use scene::Scene;
pub use solver::{Method, SolverOptions};
