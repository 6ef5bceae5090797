use std::collections::{HashMap, HashSet, VecDeque};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::layout::{Layout, MAX_LENGTH_MM, check_length};
use crate::error::ModelError;
use crate::json::read_json;
use crate::skeleton::{Body, Posture, SkeletonPose, SkeletonSpec};

/// Most named nodes, strings or muscles a model file may have.
pub const MAX_NAMED: usize = 100_000;

/// How deep a fixed node may lie inside a bone, pulley or head at the reference posture (mm):
/// an attachment lies on the surface.
pub(crate) const FIXED_NODE_DEPTH_TOLERANCE: f64 = 1e-6;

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
    /// Fixed to the bone (an attachment), or free. Written only when fixed.
    #[serde(default, skip_serializing_if = "is_false")]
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
    /// Anatomical structure, e.g. `radial_lateral_band` (docs/design.md, "The network",
    /// lists the names).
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
    /// The skeleton: a skeleton file's path, relative to the model file's folder, or the
    /// skeleton itself (a self-contained model).
    pub skeleton: SkeletonRef,
    /// Contact penalty stiffness (N/mm).
    pub kappa: f64,
    /// Default target element length (mm).
    pub element_length: f64,
    /// Posture at which `pre_strain` is measured (rest lengths do not depend on posture).
    /// Written without `abd` when it is +0, the reader's default.
    #[serde(default, serialize_with = "write_reference_posture")]
    pub reference_posture: Posture,
    /// Named nodes.
    pub nodes: Vec<ModelNode>,
    /// Strings.
    pub strings: Vec<ModelString>,
    /// Muscles.
    pub muscles: Vec<ModelMuscle>,
}

/// Where a model file's skeleton is: the `skeleton` key holds either the path of a skeleton
/// file (`extensor-skeleton/1`), relative to the model file's folder, or the skeleton's
/// object itself, which makes the model file self-contained.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SkeletonRef {
    /// A skeleton file, relative to the folder of the model file that names it.
    Path(String),
    /// The skeleton, inlined in the model file.
    Inline(Box<SkeletonSpec>),
}

impl From<&str> for SkeletonRef {
    fn from(path: &str) -> SkeletonRef {
        SkeletonRef::Path(path.to_string())
    }
}

/// Reads a string as [`SkeletonRef::Path`] and an object as [`SkeletonRef::Inline`], so that
/// an error inside an inlined skeleton names its key (an untagged enum would only say that
/// neither form matched).
impl<'de> Deserialize<'de> for SkeletonRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<SkeletonRef, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = SkeletonRef;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a skeleton file's path, or a skeleton object (extensor-skeleton/1)")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<SkeletonRef, E> {
                Ok(SkeletonRef::Path(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<SkeletonRef, A::Error> {
                SkeletonSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(|s| SkeletonRef::Inline(Box::new(s)))
            }
        }
        d.deserialize_any(Visitor)
    }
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
    /// How its strings are divided into elements, and their rest lengths (mm): fixed when the
    /// model is loaded, changed by parameter files only in the rest lengths.
    pub layout: Layout,
}

impl ModelFile {
    /// Schema name of model files.
    pub const SCHEMA: &'static str = "extensor-model/1";
}

/// `skip_serializing_if` for a flag whose default is `false`.
fn is_false(b: &bool) -> bool {
    !*b
}

/// A model file's reference posture as it is written: MCP, PIP and DIP, and the
/// ab/adduction only when it is not +0 (the reader's default), so that a model file written
/// by a program has the keys a hand-written one has.
fn write_reference_posture<S: serde::Serializer>(p: &Posture, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeStruct;
    let with_abd = p.abd.to_bits() != 0;
    let mut st = s.serialize_struct("Posture", if with_abd { 4 } else { 3 })?;
    st.serialize_field("mcp", &p.mcp)?;
    st.serialize_field("pip", &p.pip)?;
    st.serialize_field("dip", &p.dip)?;
    if with_abd {
        st.serialize_field("abd", &p.abd)?;
    }
    st.end()
}

/// Reads a skeleton file (`extensor-skeleton/1`) and validates it: errors name the file and
/// the key.
pub fn read_skeleton(path: &Path) -> Result<SkeletonSpec, ModelError> {
    let skeleton: SkeletonSpec = read_json(path)?;
    validate_skeleton(&skeleton, &path.display().to_string())?;
    Ok(skeleton)
}

/// Parses a skeleton file's text (`extensor-skeleton/1`) and validates it; `source` names
/// it in errors.
pub fn parse_skeleton(text: &str, source: &str) -> Result<SkeletonSpec, ModelError> {
    let skeleton: SkeletonSpec = crate::json::parse_json_typed(text, source)?;
    validate_skeleton(&skeleton, source)?;
    Ok(skeleton)
}

impl Model {
    /// Reads a model file and its skeleton (the file its `skeleton` key names, relative to
    /// the model file's folder, or the skeleton inlined there), and validates both. A
    /// skeleton file that cannot be read is an error naming the model file, the key
    /// `skeleton` and the path it resolves to.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let file: ModelFile = read_json(path)?;
        let skeleton = match &file.skeleton {
            SkeletonRef::Path(p) => {
                let resolved: PathBuf = path.parent().unwrap_or(Path::new(".")).join(p);
                if let Err(e) = std::fs::metadata(&resolved) {
                    return Err(ModelError::invalid(
                        path.display().to_string(),
                        "key `skeleton`",
                        format!(
                            "{p:?} (relative to the model file's folder) is {}, which cannot \
                             be read: {e}",
                            resolved.display()
                        ),
                    ));
                }
                read_skeleton(&resolved)?
            }
            SkeletonRef::Inline(s) => {
                validate_skeleton(s, &format!("{} (its `skeleton`)", path.display()))?;
                (**s).clone()
            }
        };
        let mut model = Model {
            file,
            skeleton,
            source: path.display().to_string(),
            layout: Layout::default(),
        };
        model.validate()?;
        model.layout = Layout::of(&model)?;
        Ok(model)
    }

    /// Parses a model file's text whose skeleton is given (a built-in model, carried in
    /// memory with its skeleton), and validates both; `source` names it in errors and in
    /// [`Model::source`].
    pub fn from_text(
        text: &str,
        skeleton: SkeletonSpec,
        source: &str,
    ) -> Result<Model, ModelError> {
        let file: ModelFile = crate::json::parse_json_typed(text, source)?;
        validate_skeleton(&skeleton, &format!("{source} (its skeleton)"))?;
        let mut model = Model {
            file,
            skeleton,
            source: source.to_string(),
            layout: Layout::default(),
        };
        model.validate()?;
        model.layout = Layout::of(&model)?;
        Ok(model)
    }

    /// The model file with its skeleton inlined: a self-contained model file, which loads
    /// into the same model wherever it is saved.
    pub fn self_contained(&self) -> ModelFile {
        ModelFile {
            skeleton: SkeletonRef::Inline(Box::new(self.skeleton.clone())),
            ..self.file.clone()
        }
    }

    /// Builds a model from in-memory parts, and validates it.
    pub fn from_parts(file: ModelFile, skeleton: SkeletonSpec) -> Result<Model, ModelError> {
        validate_skeleton(&skeleton, "<skeleton>")?;
        let mut model = Model {
            file,
            skeleton,
            source: "<model>".into(),
            layout: Layout::default(),
        };
        model.validate()?;
        model.layout = Layout::of(&model)?;
        Ok(model)
    }

    /// The model with every string divided into elements `factor` times as long as its
    /// model file asks (the default `element_length` and each string's own): coarser and
    /// faster above 1, finer below, e.g. to check that a result does not depend on the
    /// division. A string that touches no obstacle (its `obstacles` empty) keeps its own
    /// element length: it is straight between its named nodes however it is divided. Rest lengths, named nodes and everything else stay; the layout is made
    /// again, so the new model's scenes are not warm starts for the old one's.
    pub fn with_element_lengths_scaled(&self, factor: f64) -> Result<Model, ModelError> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(ModelError::invalid(
                &self.source,
                "element_length",
                format!("a scale of {factor} is not a finite factor > 0"),
            ));
        }
        let mut out = self.clone();
        out.file.element_length *= factor;
        for s in &mut out.file.strings {
            // A string that touches nothing (`obstacles: []`, e.g. a guide to a far anchor) is
            // straight between its named nodes whatever its division: dividing it more adds
            // only free nodes with no stiffness across it, so its elements are left as they are.
            let touches_nothing = s.obstacles.as_ref().is_some_and(Vec::is_empty);
            if touches_nothing {
                continue;
            }
            if let Some(l) = &mut s.element_length {
                *l *= factor;
            }
        }
        out.validate()?;
        out.layout = Layout::of(&out)?;
        Ok(out)
    }

    /// The model without the strings that none of `muscles` can pull: those of every
    /// connected part of the network (strings joined through free nodes) that holds no node
    /// of one of these muscles, with their named nodes and their muscles. For a batch in
    /// which only `muscles` ever pull, this changes no result: with no force on it, a part
    /// that is attached to the bones at most at fixed nodes has all its elements slack at
    /// equilibrium (its free ends can always move to make them so), so it puts no force on
    /// anything; only its nodes' resting places, which nothing determines, go. Solves are
    /// faster without them (an unloaded flexor's slack chain costs a Newton solve tens of
    /// iterations). The layout of the strings that stay is unchanged.
    pub fn restricted_to(&self, muscles: &[String]) -> Model {
        let f = &self.file;
        let fixed: HashSet<&str> = f
            .nodes
            .iter()
            .filter(|n| n.fixed)
            .map(|n| n.name.as_str())
            .collect();
        // Union-find over strings: two strings are joined when they share a free node.
        let mut parent: Vec<usize> = (0..f.strings.len()).collect();
        fn find(p: &mut [usize], i: usize) -> usize {
            let mut r = i;
            while p[r] != r {
                r = p[r];
            }
            let mut j = i;
            while p[j] != r {
                let next = p[j];
                p[j] = r;
                j = next;
            }
            r
        }
        let mut owner: HashMap<&str, usize> = HashMap::new();
        for (i, s) in f.strings.iter().enumerate() {
            for n in s.path.iter().filter(|n| !fixed.contains(n.as_str())) {
                if let Some(&j) = owner.get(n.as_str()) {
                    let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                    parent[a] = b;
                } else {
                    owner.insert(n.as_str(), i);
                }
            }
        }
        let mut live: HashSet<usize> = HashSet::new();
        for m in f.muscles.iter().filter(|m| muscles.contains(&m.name)) {
            if let Some(&i) = owner.get(m.node.as_str()) {
                live.insert(find(&mut parent, i));
            }
        }
        let keep: Vec<bool> = (0..f.strings.len())
            .map(|i| live.contains(&find(&mut parent, i)))
            .collect();
        let mut out = self.clone();
        out.retain_strings(&keep);
        let used: HashSet<&str> = out
            .file
            .strings
            .iter()
            .flat_map(|s| s.path.iter().map(String::as_str))
            .collect();
        let used: HashSet<String> = used.into_iter().map(str::to_string).collect();
        out.file.nodes.retain(|n| used.contains(&n.name));
        out.file.muscles.retain(|m| used.contains(&m.node));
        out
    }

    /// Keeps the strings `keep` flags (one flag per string, in order) and their layouts.
    pub(crate) fn retain_strings(&mut self, keep: &[bool]) {
        let mut k = 0;
        self.file.strings.retain(|_| {
            k += 1;
            keep[k - 1]
        });
        let mut k = 0;
        self.layout.strings.retain(|_| {
            k += 1;
            keep[k - 1]
        });
    }

    /// Whether some string of the model belongs to the structure `name`.
    pub fn has_structure(&self, name: &str) -> bool {
        self.file.strings.iter().any(|s| s.structure == name)
    }

    /// The index of a string by name in the model file (and its layout).
    pub fn string_index(&self, name: &str) -> Option<usize> {
        self.file.strings.iter().position(|s| s.name == name)
    }

    /// Checks names, numbers and connectivity; errors name the string or node at fault.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.check_header()?;
        let nodes = self.check_nodes()?;
        let obstacle_names: HashSet<String> = self
            .skeleton
            .local_obstacles()
            .into_iter()
            .map(|(n, _, _)| n)
            .collect();
        let mut string_names = HashSet::new();
        let mut used: HashSet<&str> = HashSet::new();
        let mut adjacency: HashMap<&str, Vec<&str>> = HashMap::new();
        for s in &self.file.strings {
            let loc = format!("string {:?}", s.name);
            if !string_names.insert(s.name.as_str()) {
                return self.bad(loc, "is defined twice".into());
            }
            self.check_path(s, &loc, &nodes, &mut used, &mut adjacency)?;
            self.check_string_numbers(s, &loc, &obstacle_names)?;
        }
        self.check_every_node_used(&used)?;
        self.check_muscles(&nodes, &adjacency)?;
        self.check_fixed_nodes()
    }

    /// An error of this model's file at `loc`.
    fn bad<T>(&self, loc: String, msg: String) -> Result<T, ModelError> {
        Err(ModelError::invalid(&self.source, loc, msg))
    }

    /// The schema, the file-wide numbers and the sizes.
    fn check_header(&self) -> Result<(), ModelError> {
        let f = &self.file;
        let bad = |loc: String, msg: String| self.bad(loc, msg);
        if f.schema != ModelFile::SCHEMA {
            return bad(
                "schema".into(),
                format!("is {:?}; expected {:?}", f.schema, ModelFile::SCHEMA),
            );
        }
        if !(f.kappa.is_finite() && f.kappa > 0.0 && f.kappa <= MAX_KAPPA) {
            return bad(
                "kappa".into(),
                format!(
                    "must be finite, > 0 and <= {MAX_KAPPA} N/mm, is {}",
                    f.kappa
                ),
            );
        }
        if let Err(m) = check_length(f.element_length) {
            return bad("element_length".into(), m);
        }
        if let Err(m) = f.reference_posture.check() {
            return bad("reference_posture".into(), m);
        }
        for (what, count) in [
            ("nodes", f.nodes.len()),
            ("strings", f.strings.len()),
            ("muscles", f.muscles.len()),
        ] {
            if count > MAX_NAMED {
                return bad(
                    what.into(),
                    format!("{count} entries, more than the limit of {MAX_NAMED}"),
                );
            }
        }
        Ok(())
    }

    /// Every node's position, and no name twice; the nodes by name.
    fn check_nodes(&self) -> Result<HashMap<&str, &ModelNode>, ModelError> {
        let bad = |loc: String, msg: String| self.bad(loc, msg);
        let mut nodes: HashMap<&str, &ModelNode> = HashMap::new();
        for n in &self.file.nodes {
            if n.local.iter().any(|v| !v.is_finite()) {
                return bad(
                    format!("node {:?}", n.name),
                    "local position is not finite".into(),
                );
            }
            if n.local.iter().any(|v| v.abs() > MAX_LENGTH_MM) {
                return bad(
                    format!("node {:?}, local", n.name),
                    format!(
                        "{:?} is beyond the limit of {MAX_LENGTH_MM} mm from its bone",
                        n.local
                    ),
                );
            }
            if n.fixed && n.body == Body::Ground {
                // Allowed: fixed in the global frame.
            }
            if nodes.insert(n.name.as_str(), n).is_some() {
                return bad(format!("node {:?}", n.name), "is defined twice".into());
            }
        }
        Ok(nodes)
    }

    /// A string's path: known nodes, none following itself; records the nodes it uses and
    /// the neighbours along it.
    fn check_path<'a>(
        &self,
        s: &'a ModelString,
        loc: &str,
        nodes: &HashMap<&str, &ModelNode>,
        used: &mut HashSet<&'a str>,
        adjacency: &mut HashMap<&'a str, Vec<&'a str>>,
    ) -> Result<(), ModelError> {
        let bad = |loc: String, msg: String| self.bad(loc, msg);
        if s.path.len() < 2 {
            return bad(loc.to_string(), "path must name at least two nodes".into());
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
        Ok(())
    }

    /// A string's material, rest length, element length and obstacles.
    fn check_string_numbers(
        &self,
        s: &ModelString,
        loc: &str,
        obstacle_names: &HashSet<String>,
    ) -> Result<(), ModelError> {
        let bad = |loc: String, msg: String| self.bad(loc, msg);
        for (key, v, max) in [
            ("youngs_modulus", s.youngs_modulus, MAX_YOUNGS_MODULUS),
            ("area", s.area, MAX_AREA),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return bad(
                    format!("{loc}, {key}"),
                    format!("must be finite, > 0 and <= {max}, is {v}"),
                );
            }
        }
        match (s.rest_length, s.pre_strain) {
            (Some(l), None) if check_length(l).is_err() => {
                return bad(format!("{loc}, rest_length"), check_length(l).unwrap_err());
            }
            (None, Some(e)) if !(e.is_finite() && e > -0.9 && e < 10.0) => {
                return bad(
                    format!("{loc}, pre_strain"),
                    format!("must be finite, > -0.9 and < 10, is {e}"),
                );
            }
            (Some(_), Some(_)) | (None, None) => {
                return bad(
                    loc.to_string(),
                    "needs exactly one of rest_length and pre_strain".into(),
                );
            }
            _ => {}
        }
        if let Some(l) = s.element_length
            && let Err(m) = check_length(l)
        {
            return bad(format!("{loc}, element_length"), m);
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
        Ok(())
    }

    /// Every node is on a string.
    fn check_every_node_used(&self, used: &HashSet<&str>) -> Result<(), ModelError> {
        let bad = |loc: String, msg: String| self.bad(loc, msg);
        for n in &self.file.nodes {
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
        Ok(())
    }

    /// Every muscle: a unique name, a free node, a finite origin, and a path through the
    /// strings to a fixed attachment.
    fn check_muscles(
        &self,
        nodes: &HashMap<&str, &ModelNode>,
        adjacency: &HashMap<&str, Vec<&str>>,
    ) -> Result<(), ModelError> {
        let bad = |loc: String, msg: String| self.bad(loc, msg);
        let mut muscle_names = HashSet::new();
        for m in &self.file.muscles {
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
            if m.origin.iter().any(|v| v.abs() > MAX_LENGTH_MM) {
                return bad(
                    format!("{loc}, origin"),
                    format!("{:?} is beyond the limit of {MAX_LENGTH_MM} mm", m.origin),
                );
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

    /// No fixed node may lie inside a bone, head or pulley at the reference posture: an
    /// attachment is on the surface of its bone, and a node inside one would be pushed out
    /// by a penalty force that no anatomy has.
    fn check_fixed_nodes(&self) -> Result<(), ModelError> {
        let pose = SkeletonPose::new(&self.skeleton, self.file.reference_posture);
        let obstacles: Vec<_> = self
            .skeleton
            .local_obstacles()
            .into_iter()
            .map(|(name, body, shape)| (name, shape.transformed(pose.pose(body))))
            .collect();
        for n in self.file.nodes.iter().filter(|n| n.fixed) {
            let p = pose.to_global(n.body, &n.local);
            for (name, shape) in &obstacles {
                if let Some(pen) = shape.penetration(&p)
                    && pen.depth > FIXED_NODE_DEPTH_TOLERANCE
                {
                    return Err(ModelError::invalid(
                        &self.source,
                        format!("node {:?}", n.name),
                        format!(
                            "this fixed node lies {:.4} mm inside {name} at the reference posture",
                            pen.depth
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

pub use crate::scene::MAX_KAPPA;

/// Largest Young's modulus accepted (MPa): steel is 2e5.
pub const MAX_YOUNGS_MODULUS: f64 = 1e6;

/// Largest cross-section accepted (mm²).
pub const MAX_AREA: f64 = 1e4;

/// Largest bone length accepted (mm).
pub const MAX_BONE_LENGTH: f64 = 500.0;

/// Largest bone, head or pulley radius accepted (mm).
pub const MAX_RADIUS: f64 = 50.0;

/// Checks the numbers of a skeleton file, and that they make a finger: every dimension
/// finite, positive and below [`MAX_BONE_LENGTH`] / [`MAX_RADIUS`]; each bone longer than the
/// two joint heads at its ends (else they overlap: the MCP head, or the metacarpal's base cap,
/// at its proximal end, its own head or tip cap at the distal end); each shaft thinner than
/// the heads at its ends (which cover its end faces); each pulley thinner than the shaft of its bone, within its bone's
/// reach along the axis, and not buried inside the shaft.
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
        for (key, v, max) in [
            ("length", Some(d.length), MAX_BONE_LENGTH),
            ("radius", Some(d.radius), MAX_RADIUS),
            ("head_radius", d.head_radius, MAX_RADIUS),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0 && v <= max)
            {
                return bad(
                    format!("{body}.{key}"),
                    format!("must be finite, > 0 and <= {max} mm, is {v}"),
                );
            }
        }
    }
    // The head at each end of each bone: (radius, what it is).
    let head = |b: Body| {
        let d = s.dims(b).expect("bone");
        d.head_radius.unwrap_or(d.radius)
    };
    let ends = [
        (
            Body::Metacarpal,
            (s.metacarpal.radius, "its base cap"),
            (head(Body::Metacarpal), "the MCP head"),
        ),
        (
            Body::Proximal,
            (head(Body::Metacarpal), "the MCP head"),
            (head(Body::Proximal), "the PIP head"),
        ),
        (
            Body::Middle,
            (head(Body::Proximal), "the PIP head"),
            (head(Body::Middle), "the DIP head"),
        ),
        (
            Body::Distal,
            (head(Body::Middle), "the DIP head"),
            (s.distal.radius, "its tip cap"),
        ),
    ];
    for (body, (r0, n0), (r1, n1)) in ends {
        let d = s.dims(body).expect("bone");
        if d.length <= r0 + r1 {
            return bad(
                format!("{body}.length"),
                format!(
                    "{} mm is not longer than {n0} ({r0} mm) and {n1} ({r1} mm) together: they would overlap",
                    d.length
                ),
            );
        }
        for (r, name) in [(r0, n0), (r1, n1)] {
            if d.radius >= r && !name.ends_with("cap") {
                return bad(
                    format!("{body}.radius"),
                    format!(
                        "the shaft ({} mm) is not thinner than {name} ({r} mm) at its end: \
                         its end face would stand out of the joint, where the contact \
                         energy of a finite cylinder is discontinuous",
                        d.radius
                    ),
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
        for (key, v, max) in [
            ("length", p.length, MAX_BONE_LENGTH),
            ("radius", p.radius, MAX_RADIUS),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return bad(
                    format!("{loc}.{key}"),
                    format!("must be finite, > 0 and <= {max} mm, is {v}"),
                );
            }
        }
        let norm = p.axis.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0)
            || p.center
                .iter()
                .any(|v| !(v.is_finite() && v.abs() <= MAX_BONE_LENGTH))
        {
            return bad(
                loc,
                format!(
                    "center must be finite (within {MAX_BONE_LENGTH} mm of its bone) and axis finite and non-zero"
                ),
            );
        }
        let d = s.dims(p.body).expect("a bone");
        if p.radius >= d.radius {
            return bad(
                format!("{loc}.radius"),
                format!(
                    "{} mm is not thinner than the shaft of its bone, the {} ({} mm)",
                    p.radius, p.body, d.radius
                ),
            );
        }
        let (lo, hi) = if p.body == Body::Metacarpal {
            (-d.length, 0.0)
        } else {
            (0.0, d.length)
        };
        let x = p.center[0];
        let radial = (p.center[1].powi(2) + p.center[2].powi(2)).sqrt();
        let (_, (r0, _), (r1, _)) = ends[Body::BONES
            .iter()
            .position(|b| *b == p.body)
            .expect("a bone")];
        if x < lo - r0 || x > hi + r1 {
            return bad(
                format!("{loc}.center"),
                format!(
                    "x = {x} mm is beyond its bone, which with its heads reaches from {} to {} mm",
                    lo - r0,
                    hi + r1
                ),
            );
        }
        // Buried: both ends of its axis inside the shaft, deeper than its own radius.
        let half: Vec<f64> = p.axis.iter().map(|a| a / norm * 0.5 * p.length).collect();
        let buried = [1.0, -1.0].iter().all(|sign| {
            let e: Vec<f64> = (0..3).map(|k| p.center[k] + sign * half[k]).collect();
            let rho = (e[1] * e[1] + e[2] * e[2]).sqrt();
            e[0] > lo && e[0] < hi && rho + p.radius <= d.radius
        });
        if buried {
            return bad(
                loc.clone(),
                format!(
                    "lies inside the shaft of the {} ({radial:.2} mm from its axis, radius {} mm, shaft radius {} mm): no string can touch it",
                    p.body, p.radius, d.radius
                ),
            );
        }
    }
    Ok(())
}
