//! The study's figures, each drawn to an SVG and a PNG of the same size.
//!
//! One module per figure, each with its plain-data input structs and a
//! `draw(stem, input)` that writes `STEM.svg` and `STEM.png`; the look they share (palette,
//! fonts, panel layout, legends) and the writing of both files are [`crate::plot`]'s.

pub mod feasible;
pub mod fibers;
pub mod moment_arms;
pub mod robustness;
pub mod sensitivity;
pub mod strain_fit;
/// The number format the study's report shares with the figures' labels.
pub mod style {
    pub use crate::plot::numbers::short_number;
}
pub mod validation;

#[cfg(test)]
mod tests;
