//! What to check of an anatomical model solved at a posture under loads: the read-outs that
//! say whether the network sits where the anatomy puts it and carries what it should
//! (`cargo xtask check-models` prints them; crates/model/tests/anatomical_models.rs asserts
//! the same things).

use std::collections::{BTreeMap, HashMap, HashSet};

use extensor_model::skeleton::{Body, Posture, SkeletonPose, SkeletonSpec};
use extensor_model::{Equilibrium, Scene};
use nalgebra::{Point3, Vector3};

/// A tension below this (N) counts as slack when the medial band's course is judged.
const TAUT_N: f64 = 1e-3;
/// A lateral band whose largest tension is below this (N) is unloaded: where it lies is not
/// judged.
const LOADED_N: f64 = 1e-2;
/// The lateral bands' PIP moment arm is read from their elements whose midpoint lies within
/// this distance of the PIP centre (mm).
const PIP_REACH_MM: f64 = 7.0;
/// Beyond this distance distal of the PIP (mm, in P2's frame) the lateral bands converge on
/// the midline into the terminal tendon, past the triangular ligament's distal row: their
/// side is judged only proximal of it.
const CONVERGENCE_MM: f64 = 15.0;
/// A node this far (mm) on the other side of the midline counts as being there.
const SIDE_TOLERANCE_MM: f64 = 1e-6;

/// The two lateral bands: string name and the sign of z on its side.
const LATERAL_BANDS: [(&str, f64); 2] =
    [("ulnar_lateral_band", 1.0), ("radial_lateral_band", -1.0)];

/// A free node inside an obstacle that it is not in contact with.
#[derive(Debug, Clone, PartialEq)]
pub struct Penetration {
    /// How deep (mm).
    pub depth_mm: f64,
    /// The node's name.
    pub node: String,
    /// The obstacle's name.
    pub obstacle: String,
}

/// The read-outs of one solved case (forces in N, lengths in mm, angles in degrees).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseReport {
    /// Newton iterations.
    pub iterations: usize,
    /// Largest residual force on a free node (N).
    pub max_residual_n: f64,
    /// Force at the medial tendon's insertion, `medial_tendon.ins` (N; 0 without one).
    pub medial_tendon_n: f64,
    /// Force at the terminal tendon's insertion, `terminal_tendon.ins` (N; 0 without one).
    pub terminal_tendon_n: f64,
    /// Each muscle's force (N).
    pub loads_n: BTreeMap<String, f64>,
    /// The largest element tension of each structure (N).
    pub structure_tension_n: BTreeMap<String, f64>,
    /// The largest element tension of each string (N).
    pub string_tension_n: BTreeMap<String, f64>,
    /// The largest angle of a node of the taut medial band from the dorsal midline, seen
    /// from the nearest point of its bone's axis (deg; 0 when the band is slack).
    pub medial_band_angle_deg: f64,
    /// The nodes of loaded lateral bands that lie on the other side of the midline (proximal
    /// of where the bands converge).
    pub wrong_side: Vec<String>,
    /// Each loaded lateral band's largest moment arm about the PIP flexion axis over its
    /// elements near the PIP (mm; negative: the band passes dorsal to the axis, extending).
    pub pip_arm_mm: BTreeMap<String, f64>,
    /// The largest depth of a free node in an obstacle it is in contact with, beyond the
    /// penalty's own tolerance (its contact force / kappa) (mm; 0 if none).
    pub contact_excess_mm: f64,
    /// The deepest free node in a bone it is not in contact with (pulleys hold only the
    /// strings that list them, so they are not counted).
    pub deepest_uncontacted: Option<Penetration>,
}

impl CaseReport {
    /// The largest tension of the structure `name` (N; 0 if the model has none).
    pub fn structure(&self, name: &str) -> f64 {
        self.structure_tension_n.get(name).copied().unwrap_or(0.0)
    }

    /// The largest tension of any fibre (a string whose name has `fiber` in it) (N).
    pub fn largest_fiber_n(&self) -> f64 {
        self.string_tension_n
            .iter()
            .filter(|(k, _)| k.contains("fiber"))
            .map(|(_, &t)| t)
            .fold(0.0, f64::max)
    }

    /// The medial tendon's force less the EDC's (N): nil in the trivial model.
    pub fn medial_less_edc_n(&self) -> f64 {
        self.medial_tendon_n - self.loads_n.get("EDC").copied().unwrap_or(0.0)
    }

    /// The larger of the loaded lateral bands' PIP moment arms (mm), if one is loaded.
    pub fn largest_pip_arm_mm(&self) -> Option<f64> {
        self.pip_arm_mm.values().copied().reduce(f64::max)
    }
}

/// The read-outs of `eq`, the equilibrium of `scene`, a model on `skeleton` assembled at
/// `posture`.
pub fn report(
    scene: &Scene,
    eq: &Equilibrium,
    skeleton: &SkeletonSpec,
    posture: Posture,
) -> CaseReport {
    let pose = SkeletonPose::new(skeleton, posture);
    let pos = &eq.positions;
    let tensions = &eq.readout.tensions;
    let attachment = |name: &str| {
        scene
            .nodes
            .iter()
            .position(|n| n.name == name)
            .and_then(|i| eq.readout.attachment_forces.get(&i))
            .map_or(0.0, |f| f.norm())
    };
    let mut structure_tension_n: BTreeMap<String, f64> = BTreeMap::new();
    let mut string_tension_n: BTreeMap<String, f64> = BTreeMap::new();
    for (e, &t) in scene.elements.iter().zip(tensions) {
        let s = structure_tension_n
            .entry(e.structure.clone())
            .or_insert(0.0);
        *s = s.max(t);
        if let Some(name) = &e.string {
            let s = string_tension_n.entry(name.clone()).or_insert(0.0);
            *s = s.max(t);
        }
    }

    // Penetrations.
    let mut contact_force: HashMap<(usize, usize), f64> = HashMap::new();
    for (&[n, o], f) in scene.contacts.iter().zip(&eq.readout.contact_forces) {
        contact_force.insert((n, o), f.norm());
    }
    let mut contact_excess_mm: f64 = 0.0;
    let mut deepest_uncontacted: Option<Penetration> = None;
    for (i, n) in scene.nodes.iter().enumerate() {
        if n.fixed {
            continue;
        }
        for (j, ob) in scene.obstacles.iter().enumerate() {
            let Some(p) = ob.shape.penetration(&pos[i]) else {
                continue;
            };
            let d = p.depth;
            if d <= 0.0 {
                continue;
            }
            if let Some(f) = contact_force.get(&(i, j)) {
                contact_excess_mm = contact_excess_mm.max(d - f / scene.kappa);
            } else if d > deepest_uncontacted.as_ref().map_or(0.0, |p| p.depth_mm)
                && !ob.name.starts_with("pulley_")
            {
                deepest_uncontacted = Some(Penetration {
                    depth_mm: d,
                    node: n.name.clone(),
                    obstacle: ob.name.clone(),
                });
            }
        }
    }

    // Where the bands lie.
    let over = |p: &Point3<f64>| pose.nearest_bone(p);
    let mut strings_at: Vec<HashSet<&str>> = vec![HashSet::new(); scene.nodes.len()];
    for e in &scene.elements {
        if let Some(s) = e.string.as_deref() {
            strings_at[e.a].insert(s);
            strings_at[e.b].insert(s);
        }
    }
    let mut taut_medial = vec![false; scene.nodes.len()];
    for (e, &t) in scene.elements.iter().zip(tensions) {
        if e.string.as_deref() == Some("extensor_medial_band") && t > TAUT_N {
            taut_medial[e.a] = true;
            taut_medial[e.b] = true;
        }
    }
    let loaded = |band: &str| string_tension_n.get(band).copied().unwrap_or(0.0) > LOADED_N;
    let mut medial_band_angle_deg: f64 = 0.0;
    let mut wrong_side = Vec::new();
    for (i, n) in scene.nodes.iter().enumerate() {
        if taut_medial[i] && !n.fixed {
            medial_band_angle_deg = medial_band_angle_deg.max(over(&pos[i]).2);
        }
        for (band, sign) in LATERAL_BANDS {
            if !(strings_at[i].contains(band) && loaded(band)) {
                continue;
            }
            let (body, q, _) = over(&pos[i]);
            if body == Body::Distal || (body == Body::Middle && q.x > CONVERGENCE_MM) {
                continue;
            }
            if sign * q.z < -SIDE_TOLERANCE_MM {
                wrong_side.push(n.name.clone());
            }
        }
    }

    // The lateral bands' moment arm about the PIP: for their elements near the PIP centre,
    // the moment about the flexion axis of a unit pull on the distal bone along the element
    // toward its proximal end.
    let centre = pose.pose(Body::Middle) * Point3::origin();
    let axis = pose.pose(Body::Middle).rotation * -Vector3::z();
    let mut pip_arm_mm: BTreeMap<String, f64> = BTreeMap::new();
    for e in &scene.elements {
        let Some(band) = e.string.as_deref() else {
            continue;
        };
        if !LATERAL_BANDS.iter().any(|(b, _)| *b == band) || !loaded(band) {
            continue;
        }
        let (a, b) = (pos[e.a], pos[e.b]);
        let mid = Point3::from((a.coords + b.coords) * 0.5);
        if (mid - centre).norm() < PIP_REACH_MM {
            let u = (a - b) / (a - b).norm();
            let m = (b - centre).cross(&u).dot(&axis);
            let arm = pip_arm_mm
                .entry(band.to_string())
                .or_insert(f64::NEG_INFINITY);
            *arm = arm.max(m);
        }
    }

    CaseReport {
        iterations: eq.minimum.iterations,
        max_residual_n: eq.minimum.max_residual,
        medial_tendon_n: attachment("medial_tendon.ins"),
        terminal_tendon_n: attachment("terminal_tendon.ins"),
        loads_n: scene
            .loads
            .iter()
            .map(|l| (l.muscle.clone(), l.force))
            .collect(),
        structure_tension_n,
        string_tension_n,
        medial_band_angle_deg,
        wrong_side,
        pip_arm_mm,
        contact_excess_mm,
        deepest_uncontacted,
    }
}
