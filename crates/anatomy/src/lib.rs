//! The anatomy of the finger's extensor mechanism written as code: the model files of
//! data/models/ (`full`, `trivial`, `demo`) built on a skeleton, so that a reviewer reads
//! each number once, beside its source, and a changed skeleton (a longer phalanx, a thicker
//! shaft) moves every node that the anatomy ties to it.
//!
//! # How a model is written
//!
//! A [`ModelBuilder`] collects, in order:
//!
//! - **nodes**, each at a [`Landmark`]: a point given in a bone's frame as a fraction of its
//!   length or so many mm from a joint centre ([`Along`]), at an angle around its axis
//!   ([`Around`]: 0° dorsal, 90° mid-lateral toward the node's [`Side`], 180° palmar), with a
//!   clearance over its shaft or a joint head ([`Surface`]); or on a joint head, over a
//!   pulley, between a bone and its pulley, on a joint's flexion axis, offset from another
//!   landmark, or on a muscle's line of pull. Fixed nodes are attachments;
//! - **strings** through named nodes, each of a [`Structure`]: its name, [`Material`] (E in
//!   MPa, A in mm²), [`Rest`] length (pre-strain or mm), element length and the obstacles it
//!   touches ([`Contacts`]);
//! - **muscles**, each pulling a node toward an origin in the ground frame
//!   ([`GroundPoint`]);
//! - **guides** ([`Guide`]): restraints that hold a node on its line and let it glide.
//!
//! [`ModelBuilder::finish`] resolves nothing more: every landmark is placed on the skeleton
//! when its node is added, and the model file comes out with node positions and muscle
//! origins rounded to 1e-4 mm ([`round4`]).
//!
//! [`full()`] is the anatomy, [`trivial()`] is `full` without the hood and the intercrossing
//! fibres ([`models::trivial::JOINING_STRUCTURES`]), [`demo()`] a tiny example. To add a
//! structure to the full model, add its nodes and strings to `models/full.rs` in the
//! section where it belongs, each number as a named constant with its source tag, then
//! regenerate with `cargo xtask gen-models` (data/models/README.md).
//!
//! # Source tags
//!
//! Every number's comment names where it comes from:
//!
//! - **\[D\]** the study's design as docs/design.md restates it: the skeleton's
//!   dimensions, the structure names, the identification's starting ranges (E 65-157 MPa,
//!   cross-sections 0.3-1.8 mm² for bands and 0.01 mm² per fibre), the postures and loads;
//! - **\[R§n\]** the 2017 simulator of the study's authors, as described in
//!   data/models/README.md (section n of our notes on it; the README says what is taken from
//!   each);
//! - **\[A\]** our own anatomical or modelling reasoning, which the comment (and the README)
//!   gives.
//!
//! # Frames
//!
//! The model crate's (`extensor_model`): the global frame is the metacarpal's, origin at the
//! MCP centre, +x distal, +y dorsal, +z ulnar (right hand); each phalanx's frame has its
//! origin at its proximal joint centre with the bone along +x; flexion turns the distal bones
//! about -z, toward -y. The 2017 simulator's frame has its origin at the metacarpal base, z
//! distal, y dorsal, x ulnar \[R§1.2\], so ours = (their z - 64.6, their y, their x).
//!
//! [`check`] holds the read-outs that `cargo xtask check-models` prints for a solved model,
//! [`compare`] the value-by-value comparison of a built model file with a committed one.

#![warn(missing_docs)]

mod builder;
pub mod check;
pub mod compare;
mod error;
mod landmark;
mod material;
pub mod models;

pub use builder::{DECIMALS, Guide, Header, ModelBuilder, ROUNDING_STEP, round4};
pub use error::AnatomyError;
pub use landmark::{Along, Around, GroundPoint, Joint, Landmark, LandmarkError, Side, Surface};
pub use material::{Contacts, Material, Rest, Structure};
pub use models::{demo, full, full_p1, trivial, trivial_p1};
