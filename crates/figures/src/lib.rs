//! The study's figures and the model pictures: one drawing layer over plotters, each picture
//! written as an SVG and a PNG of the same size.
//!
//! - [`plot`]: the drawing layer: palette, fonts, convex hull, panel layout, legends, number
//!   formats and the writing of both files;
//! - [`figures`]: the study's figures, each from plain-data input structs;
//! - [`picture`]: pictures of a model at equilibrium (the `draw` command's), from a
//!   [`picture::Picture`] laid out by the caller.
//!
//! Nothing here reads the study's files or knows its folders: the callers pass the data and
//! the output paths in.

pub mod figures;
pub mod picture;
pub mod plot;
