//! String networks: model files, parameter files, validation, and assembly into scenes.

mod assemble;
mod layout;
mod model;
mod params;
mod patch;
mod relay;

pub use assemble::{Loads, assemble};
pub use layout::{
    Layout, MAX_ELEMENTS, MAX_ELEMENTS_PER_STRING, MAX_LENGTH_MM, SpanLayout, StringLayout,
};
pub use model::{
    Model, ModelFile, ModelMuscle, ModelNode, ModelString, SkeletonRef, parse_skeleton,
    read_skeleton,
};
pub use params::{
    BoneParams, Params, PulleyParams, StringParams, carry_positions, morph_bone, morph_point,
};
pub use patch::{ScenePatch, set_loads};
pub use relay::REBUILT_SURFACE_TOLERANCE;
