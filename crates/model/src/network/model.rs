use std::collections::{HashMap, HashSet, VecDeque};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{ModelError, read_json};
use crate::skeleton::{Body, Posture, SkeletonSpec};

/// A named node of a model: a fixed attachment, a junction of strings, a muscle end or a
/// drape waypoint. Its position is given in the local frame of a bone (the initial drape),
/// so one file serves every posture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelNode {
    /// Unique name.
    pub name: String,
    /// The bone whose frame `local` is given in.
    pub body: Body,
    /// Position in that bone's local frame (mm).
    pub local: [f64; 3],
    /// Fixed to the bone (an attachment), or free.
    #[serde(default)]
    pub fixed: bool,
    /// What the node is, anatomically.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// A string: a chain of tension-only linear elastic elements through named nodes.
///
/// Between consecutive named nodes the string is divided into elements of about
/// `element_length`; the interior nodes start on the straight chord pushed out of the bones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelString {
    /// Unique name.
    pub name: String,
    /// Anatomical structure, e.g. `radial_lateral_band` (DESIGN.md lists the names).
    pub structure: String,
    /// Fibre number within a bundle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fiber: Option<u32>,
    /// Named nodes the string passes through, in order (at least two).
    pub path: Vec<String>,
    /// Young's modulus E (MPa).
    pub youngs_modulus: f64,
    /// Cross-section A (mm²).
    pub area: f64,
    /// Rest length of the whole string (mm). Exactly one of this and `pre_strain`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_length: Option<f64>,
    /// Strain of the drape at the reference posture: rest length = drape length / (1 + this).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pre_strain: Option<f64>,
    /// Target element length (mm); defaults to the model's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub element_length: Option<f64>,
    /// Obstacles the string's nodes contact, by scene obstacle name; all when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<Vec<String>>,
    /// What the string is, anatomically.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// A muscle: it pulls its node toward its origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMuscle {
    /// Name: EDC, RI, UI, LU, FDS, FDP (or any).
    pub name: String,
    /// The free node it pulls.
    pub node: String,
    /// Origin in the metacarpal (global) frame (mm).
    pub origin: [f64; 3],
    /// What it is.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// A model file (`data/models/*.json`, schema `extensor-model/1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// `extensor-model/1`.
    pub schema: String,
    /// Short name, e.g. `full`.
    pub name: String,
    /// What the model is.
    #[serde(default)]
    pub description: String,
    /// Skeleton file, relative to the model file.
    pub skeleton: String,
    /// Contact penalty stiffness (N/mm).
    pub kappa: f64,
    /// Default target element length (mm).
    pub element_length: f64,
    /// Posture at which `pre_strain` is measured (rest lengths do not depend on posture).
    #[serde(default)]
    pub reference_posture: Posture,
    /// Named nodes.
    pub nodes: Vec<ModelNode>,
    /// Strings.
    pub strings: Vec<ModelString>,
    /// Muscles.
    pub muscles: Vec<ModelMuscle>,
}

/// A loaded and validated model with its skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The model description.
    pub file: ModelFile,
    /// The skeleton it is draped over.
    pub skeleton: SkeletonSpec,
    /// Where the model was read from (for messages).
    pub source: String,
}

impl ModelFile {
    /// Schema name of model files.
    pub const SCHEMA: &'static str = "extensor-model/1";
}

impl Model {
    /// Reads a model file and the skeleton it names, and validates both.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let (file, _): (ModelFile, _) = read_json(path)?;
        let skeleton_path: PathBuf = path.parent().unwrap_or(Path::new(".")).join(&file.skeleton);
        let (skeleton, _): (SkeletonSpec, _) = read_json(&skeleton_path)?;
        validate_skeleton(&skeleton, &skeleton_path.display().to_string())?;
        let model = Model {
            file,
            skeleton,
            source: path.display().to_string(),
        };
        model.validate()?;
        Ok(model)
    }

    /// Builds a model from in-memory parts, and validates it.
    pub fn from_parts(file: ModelFile, skeleton: SkeletonSpec) -> Result<Model, ModelError> {
        validate_skeleton(&skeleton, "<skeleton>")?;
        let model = Model {
            file,
            skeleton,
            source: "<model>".into(),
        };
        model.validate()?;
        Ok(model)
    }

    /// Checks names, numbers and connectivity; errors name the string or node at fault.
    pub fn validate(&self) -> Result<(), ModelError> {
        let f = &self.file;
        let bad = |loc: String, msg: String| Err(ModelError::invalid(&self.source, loc, msg));
        if f.schema != ModelFile::SCHEMA {
            return bad(
                "schema".into(),
                format!("is {:?}; expected {:?}", f.schema, ModelFile::SCHEMA),
            );
        }
        if !(f.kappa.is_finite() && f.kappa > 0.0) {
            return bad(
                "kappa".into(),
                format!("must be finite and > 0, is {}", f.kappa),
            );
        }
        if !(f.element_length.is_finite() && f.element_length > 0.0) {
            return bad(
                "element_length".into(),
                format!("must be finite and > 0, is {}", f.element_length),
            );
        }
        let mut nodes: HashMap<&str, &ModelNode> = HashMap::new();
        for n in &f.nodes {
            if n.local.iter().any(|v| !v.is_finite()) {
                return bad(
                    format!("node {:?}", n.name),
                    "local position is not finite".into(),
                );
            }
            if n.fixed && n.body == Body::Ground {
                // Allowed: fixed in the global frame.
            }
            if nodes.insert(n.name.as_str(), n).is_some() {
                return bad(format!("node {:?}", n.name), "is defined twice".into());
            }
        }
        let obstacle_names: HashSet<String> = self
            .skeleton
            .local_obstacles()
            .into_iter()
            .map(|(n, _, _)| n)
            .collect();
        let mut string_names = HashSet::new();
        let mut used: HashSet<&str> = HashSet::new();
        let mut adjacency: HashMap<&str, Vec<&str>> = HashMap::new();
        for s in &f.strings {
            let loc = format!("string {:?}", s.name);
            if !string_names.insert(s.name.as_str()) {
                return bad(loc, "is defined twice".into());
            }
            if s.path.len() < 2 {
                return bad(loc, "path must name at least two nodes".into());
            }
            for (k, name) in s.path.iter().enumerate() {
                if !nodes.contains_key(name.as_str()) {
                    return bad(
                        format!("{loc}, path[{k}]"),
                        format!("unknown node {name:?}"),
                    );
                }
                if k > 0 && s.path[k - 1] == *name {
                    return bad(
                        format!("{loc}, path[{k}]"),
                        format!("node {name:?} follows itself"),
                    );
                }
                used.insert(name.as_str());
                if k > 0 {
                    adjacency
                        .entry(s.path[k - 1].as_str())
                        .or_default()
                        .push(name.as_str());
                    adjacency
                        .entry(name.as_str())
                        .or_default()
                        .push(s.path[k - 1].as_str());
                }
            }
            for (key, v) in [("youngs_modulus", s.youngs_modulus), ("area", s.area)] {
                if !(v.is_finite() && v > 0.0) {
                    return bad(
                        format!("{loc}, {key}"),
                        format!("must be finite and > 0, is {v}"),
                    );
                }
            }
            match (s.rest_length, s.pre_strain) {
                (Some(l), None) if !(l.is_finite() && l > 0.0) => {
                    return bad(
                        format!("{loc}, rest_length"),
                        format!("must be finite and > 0, is {l}"),
                    );
                }
                (None, Some(e)) if !(e.is_finite() && e > -1.0) => {
                    return bad(
                        format!("{loc}, pre_strain"),
                        format!("must be finite and > -1, is {e}"),
                    );
                }
                (Some(_), Some(_)) | (None, None) => {
                    return bad(
                        loc,
                        "needs exactly one of rest_length and pre_strain".into(),
                    );
                }
                _ => {}
            }
            if let Some(l) = s.element_length
                && !(l.is_finite() && l > 0.0)
            {
                return bad(
                    format!("{loc}, element_length"),
                    format!("must be finite and > 0, is {l}"),
                );
            }
            if let Some(obs) = &s.obstacles {
                for o in obs {
                    if !obstacle_names.contains(o) {
                        let mut known: Vec<_> = obstacle_names.iter().cloned().collect();
                        known.sort();
                        return bad(
                            format!("{loc}, obstacles"),
                            format!(
                                "unknown obstacle {o:?} (the skeleton has {})",
                                known.join(", ")
                            ),
                        );
                    }
                }
            }
        }
        for n in &f.nodes {
            if !used.contains(n.name.as_str()) {
                return bad(
                    format!("node {:?}", n.name),
                    if n.fixed {
                        "is on no string".into()
                    } else {
                        "is a free node that no string reaches".into()
                    },
                );
            }
        }
        let mut muscle_names = HashSet::new();
        for m in &f.muscles {
            let loc = format!("muscle {:?}", m.name);
            if !muscle_names.insert(m.name.as_str()) {
                return bad(loc, "is defined twice".into());
            }
            let Some(node) = nodes.get(m.node.as_str()) else {
                return bad(format!("{loc}, node"), format!("unknown node {:?}", m.node));
            };
            if node.fixed {
                return bad(
                    format!("{loc}, node"),
                    format!("node {:?} is fixed; a muscle pulls a free node", m.node),
                );
            }
            if m.origin.iter().any(|v| !v.is_finite()) {
                return bad(format!("{loc}, origin"), "is not finite".into());
            }
            // The muscle's force must reach an attachment through the strings.
            let mut seen: HashSet<&str> = HashSet::from([m.node.as_str()]);
            let mut queue = VecDeque::from([m.node.as_str()]);
            let mut anchored = false;
            while let Some(n) = queue.pop_front() {
                if nodes[n].fixed {
                    anchored = true;
                    break;
                }
                for &next in adjacency.get(n).into_iter().flatten() {
                    if seen.insert(next) {
                        queue.push_back(next);
                    }
                }
            }
            if !anchored {
                return bad(
                    loc,
                    format!(
                        "its node {:?} reaches no fixed attachment through the strings",
                        m.node
                    ),
                );
            }
        }
        Ok(())
    }
}

/// Checks the numbers of a skeleton file.
pub(crate) fn validate_skeleton(s: &SkeletonSpec, file: &str) -> Result<(), ModelError> {
    let bad = |loc: String, msg: String| Err(ModelError::invalid(file, loc, msg));
    if s.schema != SkeletonSpec::SCHEMA {
        return bad(
            "schema".into(),
            format!("is {:?}; expected {:?}", s.schema, SkeletonSpec::SCHEMA),
        );
    }
    for body in Body::BONES {
        let d = s.dims(body).expect("bone");
        for (key, v) in [
            ("length", Some(d.length)),
            ("radius", Some(d.radius)),
            ("head_radius", d.head_radius),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return bad(
                    format!("{body}.{key}"),
                    format!("must be finite and > 0, is {v}"),
                );
            }
        }
    }
    let mut names = HashSet::new();
    for (i, p) in s.pulleys.iter().enumerate() {
        let loc = format!("pulleys[{i}] {:?}", p.name);
        if !names.insert(p.name.as_str()) {
            return bad(loc, "is defined twice".into());
        }
        if p.body == Body::Ground {
            return bad(format!("{loc}.body"), "a pulley is fixed to a bone".into());
        }
        for (key, v) in [("length", p.length), ("radius", p.radius)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(
                    format!("{loc}.{key}"),
                    format!("must be finite and > 0, is {v}"),
                );
            }
        }
        let norm = p.axis.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) || p.center.iter().any(|v| !v.is_finite()) {
            return bad(
                loc,
                "center must be finite and axis finite and non-zero".into(),
            );
        }
    }
    Ok(())
}
