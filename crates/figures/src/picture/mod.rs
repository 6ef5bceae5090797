//! Pictures of a model at equilibrium: two panels that share the x scale, the dorsal view on
//! top (looking from +y onto the x-z plane, radial up) and the lateral view below (the x-y
//! plane seen from the ulnar side, dorsal up), both at equal aspect.
//!
//! The caller lays a scene out as a [`Picture`] (bones as outlines, strings as segments with
//! their structure and tension, fixed nodes, muscle ends, labels; each panel's items farthest
//! first) with the projections and outlines of [`geometry`]; [`render`] draws it with
//! plotters: bones translucent, strings coloured by structure with a line width that grows
//! with tension, fixed nodes as black squares, muscle ends as circles with an arrow toward
//! the muscle's origin and the line of action dashed, and a legend of the structures, the
//! tension scale and the loads. Colours, fonts and the panel layout are the drawing layer's
//! ([`crate::plot`]), scaled with the width.

pub mod geometry;
pub mod render;
pub mod scene;
pub(crate) mod tension;

use self::geometry::{Bounds, P2, View};

/// Something drawn in a panel, in depth order.
#[derive(Debug, Clone)]
pub enum Item {
    /// A bone shaft, joint head or pulley outline.
    Bone {
        /// Closed outline (mm, picture plane).
        outline: Vec<P2>,
        /// Pulleys are drawn darker than bones.
        pulley: bool,
    },
    /// One element of the network.
    Segment {
        /// Ends (mm, picture plane).
        a: P2,
        /// Ends (mm, picture plane).
        b: P2,
        /// Index into [`Picture::structures`].
        structure: usize,
        /// Tension (N).
        tension: f64,
    },
}

/// A muscle's end and origin in one view.
#[derive(Debug, Clone)]
pub struct MuscleMark {
    /// Muscle name.
    pub name: String,
    /// Force (N).
    pub force: f64,
    /// The loaded node at equilibrium (mm, picture plane).
    pub node: P2,
    /// The origin it pulls toward (mm, picture plane).
    pub origin: P2,
}

/// One view of the equilibrium.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Which view.
    pub view: View,
    /// Everything in it, farthest first.
    pub items: Vec<Item>,
    /// Fixed nodes (mm, picture plane).
    pub fixed: Vec<P2>,
    /// Muscle ends and their lines of action.
    pub muscles: Vec<MuscleMark>,
    /// Bone labels (text, where).
    pub labels: Vec<(String, P2)>,
    /// Box holding every bone, free node and near fixed node (mm, picture plane), with a
    /// margin.
    pub bounds: Bounds,
    /// How many far anchors (fixed nodes far from the finger) are left out.
    pub off_view: usize,
}

/// One structure of the network, for the legend.
#[derive(Debug, Clone)]
pub struct StructureInfo {
    /// Structure name.
    pub name: String,
    /// How many elements it has.
    pub elements: usize,
    /// Its largest element tension (N).
    pub max_tension: f64,
}

/// Everything the renderer needs.
#[derive(Debug, Clone)]
pub struct Picture {
    /// Title lines: the first is the heading.
    pub title: Vec<String>,
    /// The dorsal and lateral panels.
    pub panels: Vec<Panel>,
    /// Structures in legend order.
    pub structures: Vec<StructureInfo>,
    /// The largest tension of any element (N).
    pub max_tension: f64,
    /// Muscle loads: name, force (N), origin (mm, global).
    pub loads: Vec<(String, f64, [f64; 3])>,
}
