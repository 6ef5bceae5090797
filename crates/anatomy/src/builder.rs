//! The model builder: named nodes at landmarks, strings of structures through them, muscles
//! and guides, collected into a model file ([`ModelFile`]).

use std::collections::HashMap;

use extensor_model::network::{ModelFile, ModelMuscle, ModelNode, ModelString};
use extensor_model::skeleton::{Body, Posture, SkeletonSpec};

use crate::error::AnatomyError;
use crate::landmark::{GroundPoint, Joint, Landmark, Placement, Side};
use crate::material::{Contacts, Material, Rest, Structure};

/// A model's settings that are not nodes, strings or muscles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header<'a> {
    /// Short name, e.g. `full`.
    pub name: &'a str,
    /// What the model is.
    pub description: &'a str,
    /// The skeleton file the model file names, relative to the model file.
    pub skeleton_file: &'a str,
    /// Contact penalty stiffness (N/mm).
    pub kappa: f64,
    /// Default target element length (mm).
    pub element_length: f64,
    /// The posture at which pre-strains are measured and [`Landmark::Toward`] and
    /// [`Landmark::OverPulleyOnHead`] are placed (deg).
    pub reference_posture: Posture,
}

/// A guide: a restraint that holds a node on its line while letting it glide along it.
///
/// One element from the node to a fixed far anchor `length` mm away along the lateral (z)
/// axis of a bone. It pulls the node back when the node leaves its line, with a stiffness
/// E A / L, and its length changes by only d² / (2 L) when the node moves a distance d in
/// the sagittal plane, so it hardly notices the gliding. Its rest length is the distance to
/// the anchor from the farthest point of the node's expected course (d_max from the anchor's
/// foot in the sagittal plane): sqrt(L² + d_max²), slack anywhere on that course.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guide<'a> {
    /// The structure its strings belong to, e.g. `sagittal_band`.
    pub structure: &'a str,
    /// Its material (see [`Material::of_guide`]).
    pub material: Material,
    /// The distance to the far anchor, L (mm); also the guide's element length.
    pub length: f64,
}

/// Node positions and muscle origins are written rounded to this many decimals of a mm
/// (0.1 µm), as the Python script that wrote them before this crate did: shorter files and
/// numbers a reader can check by hand.
pub const DECIMALS: usize = 4;

/// The step of that rounding (mm): a rounded position is within half of it of the exact one.
pub const ROUNDING_STEP: f64 = 1e-4;

/// `v` rounded to [`DECIMALS`] decimals: to the nearest multiple of 1e-4 of its exact binary
/// value, ties to even, as Python's `round(v, 4)` does (the decimal text is then read back,
/// so the result is the double nearest to that decimal).
pub fn round4(v: f64) -> f64 {
    format!("{v:.DECIMALS$}")
        .parse()
        .expect("a formatted finite number parses")
}

/// Builds one model file from a skeleton: every node is placed at a landmark resolved on
/// that skeleton, every string is made of a [`Structure`].
///
/// The methods record the first error (a landmark the skeleton cannot hold, a repeated
/// name) and [`ModelBuilder::finish`] returns it, so that the anatomy reads as a list of
/// places and strings without error handling on every line.
pub struct ModelBuilder<'s> {
    skeleton: &'s SkeletonSpec,
    file: ModelFile,
    /// Each node's bone and unrounded position, for landmarks placed relative to it.
    placed: HashMap<String, (Body, [f64; 3])>,
    error: Option<AnatomyError>,
}

impl<'s> ModelBuilder<'s> {
    /// A model with no nodes yet, on `skeleton`.
    pub fn new(skeleton: &'s SkeletonSpec, header: &Header) -> ModelBuilder<'s> {
        ModelBuilder {
            skeleton,
            file: ModelFile {
                schema: ModelFile::SCHEMA.to_string(),
                name: header.name.to_string(),
                description: header.description.to_string(),
                skeleton: header.skeleton_file.into(),
                kappa: header.kappa,
                element_length: header.element_length,
                reference_posture: header.reference_posture,
                nodes: Vec::new(),
                strings: Vec::new(),
                muscles: Vec::new(),
            },
            placed: HashMap::new(),
            error: None,
        }
    }

    /// The skeleton the model is built on.
    pub fn skeleton(&self) -> &'s SkeletonSpec {
        self.skeleton
    }

    /// The bone and unrounded position (mm, in that bone's frame) of a node placed so far.
    pub fn position(&self, name: &str) -> Option<(Body, [f64; 3])> {
        self.placed.get(name).copied()
    }

    fn fail(&mut self, e: AnatomyError) {
        if self.error.is_none() {
            self.error = Some(e);
        }
    }

    fn place(&mut self, name: &str, at: &Landmark, fixed: bool, note: &str) {
        if self.placed.contains_key(name) {
            let model = self.file.name.clone();
            return self.fail(AnatomyError::Duplicate {
                model,
                kind: "node",
                name: name.to_string(),
            });
        }
        let placement = Placement {
            skeleton: self.skeleton,
            reference_posture: self.file.reference_posture,
            nodes: &self.placed,
        };
        match placement.resolve(at) {
            Ok((body, local)) => {
                self.placed.insert(name.to_string(), (body, local));
                self.file.nodes.push(ModelNode {
                    name: name.to_string(),
                    body,
                    local,
                    fixed,
                    note: note.to_string(),
                });
            }
            Err(source) => {
                let model = self.file.name.clone();
                self.fail(AnatomyError::Landmark {
                    model,
                    node: name.to_string(),
                    source,
                })
            }
        }
    }

    /// A free node `name` at landmark `at`: a junction of strings, a drape waypoint or a
    /// muscle end. `note` says what it is and cites its source.
    pub fn node(&mut self, name: &str, at: Landmark, note: &str) -> &mut Self {
        self.place(name, &at, false, note);
        self
    }

    /// A node `name` fixed to its bone at landmark `at`: an attachment.
    pub fn fixed(&mut self, name: &str, at: Landmark, note: &str) -> &mut Self {
        self.place(name, &at, true, note);
        self
    }

    fn push_string(&mut self, s: ModelString) {
        if self.file.strings.iter().any(|t| t.name == s.name) {
            let model = self.file.name.clone();
            return self.fail(AnatomyError::Duplicate {
                model,
                kind: "string",
                name: s.name,
            });
        }
        self.file.strings.push(s);
    }

    fn make_string<S: AsRef<str>>(
        name: &str,
        structure: &Structure,
        fiber: Option<u32>,
        path: &[S],
        note: &str,
    ) -> ModelString {
        let (rest_length, pre_strain) = match structure.rest {
            Rest::Length(l) => (Some(l), None),
            Rest::PreStrain(e) => (None, Some(e)),
        };
        ModelString {
            name: name.to_string(),
            structure: structure.name.to_string(),
            fiber,
            path: path.iter().map(|n| n.as_ref().to_string()).collect(),
            youngs_modulus: structure.material.youngs_modulus,
            area: structure.material.area,
            rest_length,
            pre_strain,
            element_length: structure.element_length,
            obstacles: match structure.contacts {
                Contacts::All => None,
                Contacts::Only(list) => Some(list.iter().map(|o| o.to_string()).collect()),
            },
            note: note.to_string(),
        }
    }

    /// A string `name` of `structure` through the named nodes `path`, in order (proximal to
    /// distal by convention).
    pub fn string<S: AsRef<str>>(
        &mut self,
        name: &str,
        structure: &Structure,
        path: &[S],
        note: &str,
    ) -> &mut Self {
        self.push_string(Self::make_string(name, structure, None, path, note));
        self
    }

    /// Fibre number `fiber` of a bundle (`structure`), a string through `path`.
    pub fn fiber<S: AsRef<str>>(
        &mut self,
        name: &str,
        structure: &Structure,
        fiber: u32,
        path: &[S],
        note: &str,
    ) -> &mut Self {
        self.push_string(Self::make_string(name, structure, Some(fiber), path, note));
        self
    }

    /// A muscle `name` that pulls the node `node` toward `origin`.
    pub fn muscle(&mut self, name: &str, node: &str, origin: GroundPoint, note: &str) -> &mut Self {
        if self.file.muscles.iter().any(|m| m.name == name) {
            let model = self.file.name.clone();
            self.fail(AnatomyError::Duplicate {
                model,
                kind: "muscle",
                name: name.to_string(),
            });
            return self;
        }
        self.file.muscles.push(ModelMuscle {
            name: name.to_string(),
            node: node.to_string(),
            origin: origin.resolve(self.skeleton),
            note: note.to_string(),
        });
        self
    }

    /// A guide `name` from `node` to a fixed anchor `name.anchor` at `anchor`, slack while the
    /// node stays within `d_max` mm of the anchor's foot in the sagittal plane.
    fn guide(
        &mut self,
        guide: &Guide,
        name: &str,
        node: &str,
        anchor: Landmark,
        d_max: f64,
        note: &str,
    ) {
        let anchor_name = format!("{name}.anchor");
        self.fixed(
            &anchor_name,
            anchor,
            &format!("far anchor of the guide {name} (a modelling device, see README) [A]"),
        );
        let structure = Structure {
            name: guide.structure,
            material: guide.material,
            rest: Rest::Length(guide.length.hypot(d_max)),
            element_length: Some(guide.length),
            contacts: Contacts::Only(&[]),
        };
        self.string(name, &structure, &[node, anchor_name.as_str()], note);
    }

    /// A guide for `node`, which glides along its bone's axis from `glide[0]` to `glide[1]` mm
    /// of where it is placed: anchored in the node's own bone's frame, toward `side`, abreast
    /// of the middle of that course.
    pub fn line_guide(
        &mut self,
        guide: &Guide,
        name: &str,
        node: &str,
        side: Side,
        glide: [f64; 2],
        note: &str,
    ) -> &mut Self {
        let centre = 0.5 * (glide[0] + glide[1]);
        let anchor = Landmark::node(node).offset([centre, 0.0, side.sign() * guide.length]);
        self.guide(guide, name, node, anchor, 0.5 * (glide[1] - glide[0]), note);
        self
    }

    /// A guide for a midline `node` that goes round `joint`'s head, never farther than
    /// `d_max` mm from its flexion axis: anchored on that axis, toward `side`, in the frame of
    /// `anchored_on` (a bone that meets the joint). Its length, the node's distance from the
    /// anchor, stays the same however far the node goes round the head.
    #[allow(clippy::too_many_arguments)]
    pub fn axis_guide(
        &mut self,
        guide: &Guide,
        name: &str,
        node: &str,
        joint: Joint,
        anchored_on: Body,
        side: Side,
        d_max: f64,
        note: &str,
    ) -> &mut Self {
        let anchor = Landmark::OnFlexionAxis {
            bone: anchored_on,
            joint,
            side,
            distance: guide.length,
        };
        self.guide(guide, name, node, anchor, d_max, note);
        self
    }

    /// The model file: node positions and muscle origins rounded by [`round4`]; the first
    /// error recorded, or a string or muscle that names a node the model does not have.
    pub fn finish(self) -> Result<ModelFile, AnatomyError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let mut file = self.file;
        let unknown = |user: String, node: &str| AnatomyError::UnknownNode {
            model: file.name.clone(),
            user,
            node: node.to_string(),
        };
        for s in &file.strings {
            if let Some(n) = s.path.iter().find(|n| !self.placed.contains_key(*n)) {
                return Err(unknown(format!("string {:?}", s.name), n));
            }
        }
        for m in &file.muscles {
            if !self.placed.contains_key(&m.node) {
                return Err(unknown(format!("muscle {:?}", m.name), &m.node));
            }
        }
        for n in &mut file.nodes {
            n.local = n.local.map(round4);
        }
        for m in &mut file.muscles {
            m.origin = m.origin.map(round4);
        }
        Ok(file)
    }
}

#[cfg(test)]
mod tests {
    use super::round4;

    /// Python's `round(v, 4)` on these values (Python 3.11): ties go to even on the exact
    /// binary value (0.03125 is exact), values just past a tie go the other way (1.00005 is
    /// 1.0000500000000001 in binary), and a negative value that rounds to zero keeps its sign.
    #[test]
    fn round4_is_pythons_round_to_four_decimals() {
        for (v, python) in [
            (0.03125, 0.0312),
            (-0.03125, -0.0312),
            (0.00015, 0.0001),
            (1.00005, 1.0001),
            (2.5e-5, 0.0),
            (5.260000000000001, 5.26),
            (20.499999999999996, 20.5),
            (-1.9999999999999996, -2.0),
        ] {
            assert_eq!(round4(v).to_bits(), f64::to_bits(python), "{v}");
        }
        assert_eq!(round4(-1e-17).to_bits(), (-0.0f64).to_bits());
    }
}
