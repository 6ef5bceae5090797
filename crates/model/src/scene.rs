//! The `extensor-scene/1` document: one network flattened to global coordinates.
//!
//! See docs/design.md, "The energy" and "Scene files". A scene is everything a solver
//! needs: nodes, elements, obstacles, the (node, obstacle) contact pairs, muscle loads, and
//! for the read-outs the joints and the fingertip. Extra keys are kept when a scene is read
//! and written back, and ignored otherwise.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::ModelError;
use crate::files::{read_text, write_atomically};
use crate::geometry::Shape;
use crate::json::parse_json_typed;
use crate::network::MAX_LENGTH_MM;

/// Most nodes (and elements, loads) a scene may have.
pub const MAX_SCENE_NODES: usize = 1_000_000;
/// Most obstacles (and joints) a scene may have.
pub const MAX_SCENE_OBSTACLES: usize = 10_000;
/// Most contact pairs a scene may have.
pub const MAX_SCENE_CONTACTS: usize = 10_000_000;
/// Largest contact stiffness accepted (N/mm).
pub const MAX_KAPPA: f64 = 1e7;
/// Largest element stiffness accepted (N/mm).
pub const MAX_STIFFNESS: f64 = 1e9;
/// Largest muscle force accepted (N): a hundred times any finger muscle's.
pub const MAX_FORCE: f64 = 1e4;

/// A node of the network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneNode {
    /// Unique name, e.g. `edc.0`.
    pub name: String,
    /// Position (mm, global); for a free node, the starting guess.
    pub position: [f64; 3],
    /// Fixed nodes do not move: attachments to bones, ligament insertions.
    pub fixed: bool,
    /// For a fixed node, the bone it is attached to (`ground` for none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
}

/// A tension-only linear elastic element between two nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneElement {
    /// Anatomical structure, e.g. `extensor_medial_band`.
    pub structure: String,
    /// Index of the first node.
    pub a: usize,
    /// Index of the second node.
    pub b: usize,
    /// Rest length L (mm).
    pub rest_length: f64,
    /// Stiffness k = E A / L (N/mm).
    pub stiffness: f64,
    /// Fibre number within a bundle, where the element belongs to one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fiber: Option<u32>,
    /// Name of the model string the element belongs to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub string: Option<String>,
}

/// An obstacle: a bone shaft, a joint head or a pulley, in global coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneObstacle {
    /// Unique name, e.g. `pip_head`.
    pub name: String,
    /// The bone it belongs to (`ground` for none).
    pub body: String,
    /// Its shape.
    #[serde(flatten)]
    pub shape: Shape,
}

/// A muscle pulling a node toward its origin with a constant force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneLoad {
    /// Muscle name, e.g. `EDC`.
    pub muscle: String,
    /// Index of the loaded (free) node.
    pub node: usize,
    /// Force magnitude (N), at least 0.
    pub force: f64,
    /// The point the muscle pulls toward (mm, global).
    pub origin: [f64; 3],
}

/// A joint, for the torque read-out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneJoint {
    /// `mcp_flexion`, `mcp_abduction`, `pip_flexion` or `dip_flexion` (or any name).
    pub name: String,
    /// Joint centre (mm, global).
    pub center: [f64; 3],
    /// Axis; the torque is the moment about it (right-hand rule). Need not be unit.
    pub axis: [f64; 3],
    /// The bodies whose forces count toward this joint's torque.
    pub distal_bodies: Vec<String>,
}

/// The fingertip, for the fingertip-force read-out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneFingertip {
    /// Position (mm, global).
    pub point: [f64; 3],
    /// The body it belongs to (normally `distal`).
    pub body: String,
}

/// The solution block written after a solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneSolution {
    /// Equilibrium position of every node, in node order (fixed nodes unchanged), mm.
    pub positions: Vec<[f64; 3]>,
    /// Tension of every element (N).
    pub tensions: Vec<f64>,
    /// Strain max(0, l - L)/L of every element.
    #[serde(default)]
    pub strains: Vec<f64>,
    /// Force of every contact pair on its node, kappa x penetration along the outward normal (N).
    pub contact_forces: Vec<[f64; 3]>,
    /// Force the network puts on each fixed node's body, by node name (N).
    #[serde(default)]
    pub attachment_forces: BTreeMap<String, [f64; 3]>,
    /// Largest free-node residual force (N).
    pub max_residual: f64,
    /// Minimiser iterations.
    pub iterations: usize,
    /// Whether `max_residual` is below the tolerance.
    pub converged: bool,
    /// Which minimiser produced the solution.
    #[serde(default)]
    pub method: String,
    /// Whether the equilibrium is stable (a minimum, not a saddle), where it was checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stable: Option<bool>,
    /// Torque of the network about each joint axis (N·mm), by joint name.
    #[serde(default)]
    pub joint_torques: BTreeMap<String, f64>,
    /// Force the fingertip exerts on the world (N), where the scene has a fingertip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingertip_force: Option<[f64; 3]>,
    /// The free nodes whose position the equilibrium does not determine, by name: nodes of
    /// slack chains, which no taut element, loaded muscle or obstacle holds
    /// ([`crate::readout::Readout::undetermined`]). The solver leaves them where the start
    /// put them; every force of the solution is the same wherever they lie.
    #[serde(default)]
    pub undetermined_nodes: Vec<String>,
}

/// One network, flattened to global coordinates (the `extensor-scene/1` format).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// `extensor-scene/1`.
    pub schema: String,
    /// Contact penalty stiffness kappa (N/mm).
    pub kappa: f64,
    /// Nodes.
    pub nodes: Vec<SceneNode>,
    /// Elements.
    pub elements: Vec<SceneElement>,
    /// Obstacles.
    pub obstacles: Vec<SceneObstacle>,
    /// `[node, obstacle]` pairs the contact penalty sums over.
    pub contacts: Vec<[usize; 2]>,
    /// Muscle loads.
    pub loads: Vec<SceneLoad>,
    /// Joints, for torques.
    #[serde(default)]
    pub joints: Vec<SceneJoint>,
    /// Fingertip, for the fingertip force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingertip: Option<SceneFingertip>,
    /// The solution, after a solve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solution: Option<SceneSolution>,
}

/// A scene document as [`Scene::read`] parses it: the scene, and the top-level entries that
/// are not [`Scene::KEYS`] (kept to be written back), in one pass over the text. The
/// scene's fields are read as its derived `Deserialize` reads them (the same types, the same
/// defaults for `joints`, `fingertip` and `solution`, the same errors for a missing or
/// repeated key), so only where the other keys go differs: a second scan of the text for
/// them took about a quarter of a scene's reading time (docs/speed.md, "Reading and writing
/// scenes").
struct SceneDocument {
    scene: Scene,
    extra: serde_json::Map<String, serde_json::Value>,
}

impl<'de> Deserialize<'de> for SceneDocument {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(SceneDocumentVisitor)
    }
}

struct SceneDocumentVisitor;

impl<'de> serde::de::Visitor<'de> for SceneDocumentVisitor {
    type Value = SceneDocument;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("struct Scene")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> Result<SceneDocument, A::Error> {
        use serde::de::Error;
        let (mut schema, mut kappa, mut nodes, mut elements) = (None, None, None, None);
        let (mut obstacles, mut contacts, mut loads, mut joints) = (None, None, None, None);
        let (mut fingertip, mut solution) = (None, None);
        let mut extra = serde_json::Map::new();
        // A repeated key is refused before its value is parsed, as the derived impl does.
        macro_rules! field {
            ($slot:ident) => {{
                if $slot.is_some() {
                    return Err(A::Error::duplicate_field(stringify!($slot)));
                }
                $slot = Some(map.next_value()?);
            }};
        }
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "schema" => field!(schema),
                "kappa" => field!(kappa),
                "nodes" => field!(nodes),
                "elements" => field!(elements),
                "obstacles" => field!(obstacles),
                "contacts" => field!(contacts),
                "loads" => field!(loads),
                "joints" => field!(joints),
                "fingertip" => field!(fingertip),
                "solution" => field!(solution),
                _ => {
                    let value = map.next_value()?;
                    extra.insert(key, value);
                }
            }
        }
        let scene = Scene {
            schema: schema.ok_or_else(|| A::Error::missing_field("schema"))?,
            kappa: kappa.ok_or_else(|| A::Error::missing_field("kappa"))?,
            nodes: nodes.ok_or_else(|| A::Error::missing_field("nodes"))?,
            elements: elements.ok_or_else(|| A::Error::missing_field("elements"))?,
            obstacles: obstacles.ok_or_else(|| A::Error::missing_field("obstacles"))?,
            contacts: contacts.ok_or_else(|| A::Error::missing_field("contacts"))?,
            loads: loads.ok_or_else(|| A::Error::missing_field("loads"))?,
            joints: joints.unwrap_or_default(),
            fingertip: fingertip.unwrap_or_default(),
            solution: solution.unwrap_or_default(),
        };
        Ok(SceneDocument { scene, extra })
    }
}

impl Scene {
    /// The schema name this crate reads and writes.
    pub const SCHEMA: &'static str = "extensor-scene/1";

    /// The top-level keys of a scene document this crate reads and writes.
    pub const KEYS: [&'static str; 10] = [
        "schema",
        "kappa",
        "nodes",
        "elements",
        "obstacles",
        "contacts",
        "loads",
        "joints",
        "fingertip",
        "solution",
    ];

    /// Reads and validates a scene file. Returns the scene and the document's other
    /// top-level keys, as a JSON object (so that they can be written back).
    pub fn read(path: &Path) -> Result<(Scene, serde_json::Value), ModelError> {
        let file = path.display().to_string();
        let text = read_text(path)?;
        let SceneDocument { scene, extra } = parse_json_typed(&text, &file)?;
        scene.validate(&file)?;
        Ok((scene, serde_json::Value::Object(extra)))
    }

    /// Parses and validates a scene from JSON text.
    pub fn from_json(text: &str) -> Result<Scene, ModelError> {
        let scene: Scene = parse_json_typed(text, "<scene>")?;
        scene.validate("<scene>")?;
        Ok(scene)
    }

    /// The scene as pretty JSON (arrays of numbers on one line), keeping the keys of `raw`
    /// (if given) that a scene does not have, except a stale `solution`.
    pub fn to_json(&self, raw: Option<&serde_json::Value>) -> String {
        let extra: Vec<(&String, &serde_json::Value)> = match raw {
            Some(serde_json::Value::Object(orig)) => orig
                .iter()
                .filter(|(k, _)| !Self::KEYS.contains(&k.as_str()))
                .collect(),
            _ => Vec::new(),
        };
        let mut text = if extra.is_empty() {
            crate::json::layout::to_string(self).expect("a scene serialises")
        } else {
            let mut value = serde_json::to_value(self).expect("a scene serialises");
            if let serde_json::Value::Object(new) = &mut value {
                for (k, v) in extra {
                    new.insert(k.clone(), v.clone());
                }
            }
            crate::json::layout::to_string(&value).expect("JSON")
        };
        text.push('\n');
        text
    }

    /// Writes the scene to `path` atomically.
    pub fn write(&self, path: &Path, raw: Option<&serde_json::Value>) -> Result<(), ModelError> {
        write_atomically(path, self.to_json(raw).as_bytes())
    }

    /// Checks every value a solver relies on; errors name the key.
    pub fn validate(&self, file: &str) -> Result<(), ModelError> {
        let bad = |loc: String, msg: String| Err(ModelError::invalid(file, loc, msg));
        if self.schema != Self::SCHEMA {
            return bad(
                "schema".into(),
                format!("is {:?}; expected {:?}", self.schema, Self::SCHEMA),
            );
        }
        if !(self.kappa.is_finite() && self.kappa > 0.0 && self.kappa <= MAX_KAPPA) {
            return bad(
                "kappa".into(),
                format!(
                    "must be finite, > 0 and <= {MAX_KAPPA} N/mm, is {}",
                    self.kappa
                ),
            );
        }
        for (what, count, max) in [
            ("nodes", self.nodes.len(), MAX_SCENE_NODES),
            ("elements", self.elements.len(), MAX_SCENE_NODES),
            ("obstacles", self.obstacles.len(), MAX_SCENE_OBSTACLES),
            ("contacts", self.contacts.len(), MAX_SCENE_CONTACTS),
            ("loads", self.loads.len(), MAX_SCENE_NODES),
            ("joints", self.joints.len(), MAX_SCENE_OBSTACLES),
        ] {
            if count > max {
                return bad(
                    what.into(),
                    format!("{count} entries, more than the limit of {max}"),
                );
            }
        }
        let within = |v: &[f64; 3]| v.iter().all(|x| x.is_finite() && x.abs() <= MAX_LENGTH_MM);
        let n = self.nodes.len();
        let mut names = std::collections::HashMap::new();
        for (i, node) in self.nodes.iter().enumerate() {
            if !within(&node.position) {
                return bad(
                    format!("nodes[{i}].position"),
                    format!("is not finite or beyond {MAX_LENGTH_MM} mm"),
                );
            }
            if let Some(prev) = names.insert(node.name.as_str(), i) {
                return bad(
                    format!("nodes[{i}].name"),
                    format!("{:?} is also the name of nodes[{prev}]", node.name),
                );
            }
        }
        let mut reached = vec![false; n];
        for (i, e) in self.elements.iter().enumerate() {
            for (key, idx) in [("a", e.a), ("b", e.b)] {
                if idx >= n {
                    return bad(
                        format!("elements[{i}].{key}"),
                        format!("node {idx} does not exist (the scene has {n} nodes)"),
                    );
                }
                reached[idx] = true;
            }
            if e.a == e.b {
                return bad(
                    format!("elements[{i}]"),
                    format!("joins node {} to itself", e.a),
                );
            }
            if !(e.rest_length.is_finite() && e.rest_length > 0.0 && e.rest_length <= MAX_LENGTH_MM)
            {
                return bad(
                    format!("elements[{i}].rest_length"),
                    format!(
                        "must be finite, > 0 and <= {MAX_LENGTH_MM} mm, is {}",
                        e.rest_length
                    ),
                );
            }
            if !(e.stiffness.is_finite() && e.stiffness > 0.0 && e.stiffness <= MAX_STIFFNESS) {
                return bad(
                    format!("elements[{i}].stiffness"),
                    format!(
                        "must be finite, > 0 and <= {MAX_STIFFNESS} N/mm, is {}",
                        e.stiffness
                    ),
                );
            }
        }
        if let Some(i) = (0..n).find(|&i| !self.nodes[i].fixed && !reached[i]) {
            return bad(
                format!("nodes[{i}]"),
                format!(
                    "free node {:?} is reached by no element",
                    self.nodes[i].name
                ),
            );
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let finite = within;
            let r = o.shape.radius();
            if !(r.is_finite() && r > 0.0 && r <= MAX_LENGTH_MM) {
                return bad(
                    format!("obstacles[{i}].radius"),
                    format!("must be finite, > 0 and <= {MAX_LENGTH_MM} mm, is {r}"),
                );
            }
            match &o.shape {
                Shape::Sphere { center, .. } if !finite(center) => {
                    return bad(format!("obstacles[{i}].center"), "is not finite".into());
                }
                Shape::Cylinder { start, end, .. } => {
                    if !finite(start) || !finite(end) {
                        return bad(
                            format!("obstacles[{i}]"),
                            "start or end is not finite".into(),
                        );
                    }
                    let len = (0..3)
                        .map(|k| (end[k] - start[k]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    if len < 1e-9 {
                        return bad(format!("obstacles[{i}]"), "start and end coincide".into());
                    }
                }
                _ => {}
            }
        }
        for (i, [node, obs]) in self.contacts.iter().enumerate() {
            if *node >= n {
                return bad(
                    format!("contacts[{i}][0]"),
                    format!("node {node} does not exist"),
                );
            }
            if *obs >= self.obstacles.len() {
                return bad(
                    format!("contacts[{i}][1]"),
                    format!("obstacle {obs} does not exist"),
                );
            }
        }
        for (i, l) in self.loads.iter().enumerate() {
            if l.node >= n {
                return bad(
                    format!("loads[{i}].node"),
                    format!("node {} does not exist", l.node),
                );
            }
            if self.nodes[l.node].fixed {
                return bad(
                    format!("loads[{i}].node"),
                    format!(
                        "node {:?} is fixed; a muscle must pull a free node",
                        self.nodes[l.node].name
                    ),
                );
            }
            if !(l.force.is_finite() && l.force >= 0.0 && l.force <= MAX_FORCE) {
                return bad(
                    format!("loads[{i}].force"),
                    format!("must be finite, >= 0 and <= {MAX_FORCE} N, is {}", l.force),
                );
            }
            if !within(&l.origin) {
                return bad(
                    format!("loads[{i}].origin"),
                    format!("is not finite or beyond {MAX_LENGTH_MM} mm"),
                );
            }
        }
        if let Some(tip) = &self.fingertip
            && !within(&tip.point)
        {
            return bad(
                "fingertip.point".into(),
                format!("is not finite or beyond {MAX_LENGTH_MM} mm"),
            );
        }
        for (i, j) in self.joints.iter().enumerate() {
            let norm = j.axis.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(norm.is_finite() && norm > 0.0 && within(&j.center)) {
                return bad(
                    format!("joints[{i}]"),
                    "center must be finite and axis finite and non-zero".into(),
                );
            }
        }
        Ok(())
    }
}
