//! Obstacles the strings are draped over: spheres and finite cylinders, and their penetration.

mod obstacle;

pub use obstacle::{CompiledShape, Penetration, Shape};
