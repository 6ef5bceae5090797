//! The drawing layer of the model pictures and the study figures: one palette ([`palette`]),
//! one font and its sizes ([`text`]), one convex hull ([`hull`]), one panel layout
//! ([`panels`]), legend strips ([`legend`]), number formats ([`numbers`]) and one way to
//! write a picture to SVG and PNG ([`output`]).

pub mod hull;
pub mod legend;
pub mod numbers;
pub mod output;
pub mod palette;
pub mod panels;
pub mod text;
