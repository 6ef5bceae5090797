//! Lesions of the network: a structure ruptured, lengthened, weakened or stuck to a bone,
//! as a typed specification (one line, `rupture:terminal_tendon@0.5`, or a lesion file,
//! `extensor-lesions/1`) and one function that applies a list of them to a model.
//!
//! ```
//! use extensor_model::lesion::{Lesion, apply};
//! use extensor_model::network::Model;
//! use extensor_model::skeleton::Posture;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models/full.json");
//! let model = Model::load(&path)?;
//! let mallet = Lesion::parse("rupture:terminal_tendon")?;
//! assert_eq!(mallet.to_string(), "rupture:terminal_tendon@0.5");
//! let lesioned = apply(&model, &[mallet], Posture::new(10.0, 10.0, 10.0))?;
//! // Cut between the conjoined lateral bands and the DIP head: what is left of the
//! // tendon lies on the DIP and its insertion, and joins nothing the muscles pull.
//! let f = &lesioned.model.file;
//! assert!(!f.strings.iter().any(|s| s.name == "terminal_tendon"));
//! let left = f.strings.iter().find(|s| s.name == "terminal_tendon.distal").unwrap();
//! assert_eq!(left.path, ["terminal_tendon.dip", "terminal_tendon.ins"]);
//! assert!(lesioned.record.detached_muscles.is_empty());
//! # Ok(()) }
//! ```
//!
//! - [`spec`]: [`Lesion`], its spec form ([`Lesion::parse`], `Display`) and [`LesionFile`];
//! - [`apply`](mod@apply): [`apply()`], the lesioned model and its [`LesionRecord`].

pub mod apply;
pub mod spec;

pub use apply::{ADHESION_REACH_MM, Effect, LesionRecord, Lesioned, apply, matched_strings};
pub use spec::{DEFAULT_RUPTURE_FRACTION, Lesion, LesionFile, LesionSpecError, SPEC_FORMS};
