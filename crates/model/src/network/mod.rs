//! String networks: model files, parameter files, validation, and assembly into scenes.

mod assemble;
mod model;
mod params;

pub use assemble::{Loads, assemble};
pub use model::{Model, ModelFile, ModelMuscle, ModelNode, ModelString};
pub use params::{BoneParams, Params, PulleyParams, StringParams};
