//! The two anatomical models, `data/models/full.json` and `data/models/trivial.json` (built by
//! the anatomy crate, `cargo xtask gen-models`; `data/models/README.md` explains them): their
//! structure and the numerics of their equilibria, not their agreement with cadavers.
//!
//! They load, with the study's structures and materials; they solve to a converged
//! equilibrium that Newton's test of the Hessian finds stable, in the study's three postures
//! under the study's loads (EDC, UI, RI and LU at 2.9 N and at 5.9 N), under each muscle
//! alone, at random postures and loads, and warm after a small change; no free node ends
//! inside a bone or its pulleys, and no element passes through one; the medial band stays on
//! the dorsal midline, each lateral band on its own side, the medial chain and the terminal
//! tendon dorsal to the joints they cross; with no muscle pulling nothing is taut (no
//! tenodesis); the restraints hold their nodes only laterally; the flexors run under their
//! pulleys; the trivial model joins no lateral band to the medial band, and its medial tendon
//! carries what the EDC pulls (an identity of frictionless strings, checked node by node).
//!
//! Every number checked is computed from the solved equilibrium or follows from the
//! statics of strings. How the models compare with cadaver experiments (tendon forces,
//! moment arms, band heights, ligament tensions) is tested against the published numbers of
//! experiments/validation/, read through `extensor_study::validation`, in the anatomy
//! crate's tests (crates/anatomy/tests/anatomy/evidence.rs) and the study crate's
//! (crates/study/tests/validation/models.rs).

use std::collections::{BTreeMap, HashMap, HashSet, VecDeque};
use std::path::Path;

use extensor_model::network::{Loads, Model, assemble};
use extensor_model::skeleton::{Body, Posture, Pulley, SkeletonPose};
use extensor_model::{Equilibrium, Scene, SceneSolver, SolverOptions, solve};
use nalgebra::{Point3, Vector3};

const FULL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/models/full.json");
const TRIVIAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/models/trivial.json"
);

/// The study's postures (MCP, PIP, DIP), docs/design.md "The study".
const POSTURES: [(&str, [f64; 3]); 3] = [
    ("extension", [10.0, 10.0, 10.0]),
    ("mid-flexion", [45.0, 45.0, 10.0]),
    ("flexion", [90.0, 90.0, 80.0]),
];
const STUDY_MUSCLES: [&str; 4] = ["EDC", "UI", "RI", "LU"];
const ALL_MUSCLES: [&str; 6] = ["EDC", "UI", "RI", "LU", "FDS", "FDP"];

const MEDIAL_CHAIN: [&str; 3] = ["edc_tendon", "extensor_medial_band", "medial_tendon"];
const LATERAL_BANDS: [(&str, f64); 2] =
    [("ulnar_lateral_band", 1.0), ("radial_lateral_band", -1.0)];
/// The restraints: guides, one long element from a band node to a far anchor
/// (`data/models/README.md`, "Restraints"), whose E and A only set a lateral stiffness.
/// (The transverse retinacular ligament was one until the anatomy's revision against the
/// cadaver experiments; it is now a ligament from the band to the flexor sheath, of the
/// ligaments' material.)
const RESTRAINTS: [&str; 3] = ["sagittal_band", "midline_restraint", "flexor_sheath"];

fn load(path: &str) -> Model {
    Model::load(Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn posture(angles: [f64; 3]) -> Posture {
    Posture::new(angles[0], angles[1], angles[2])
}

fn study_loads(force: f64) -> Loads {
    STUDY_MUSCLES
        .iter()
        .map(|m| (m.to_string(), force))
        .collect()
}

fn alone(muscle: &str, force: f64) -> Loads {
    Loads::from([(muscle.to_string(), force)])
}

/// A model solved at one posture under one set of loads.
struct Solved {
    label: String,
    scene: Scene,
    eq: Equilibrium,
    pose: SkeletonPose,
    loads: Loads,
    /// String names of the elements at each node.
    strings_at: Vec<HashSet<String>>,
}

impl Solved {
    fn new(
        model: &Model,
        name: &str,
        posture_name: &str,
        angles: [f64; 3],
        loads: &Loads,
    ) -> Solved {
        Solved::at(model, name, posture_name, posture(angles), loads)
    }

    fn at(model: &Model, name: &str, posture_name: &str, p: Posture, loads: &Loads) -> Solved {
        let label = format!("{name} at {posture_name} under {loads:?}");
        let scene = assemble(model, p, loads).unwrap_or_else(|e| panic!("{label}: {e}"));
        let eq =
            solve(&scene, &SolverOptions::default()).unwrap_or_else(|e| panic!("{label}: {e}"));
        let mut strings_at = vec![HashSet::new(); scene.nodes.len()];
        for e in &scene.elements {
            let s = e.string.clone().unwrap_or_default();
            strings_at[e.a].insert(s.clone());
            strings_at[e.b].insert(s);
        }
        Solved {
            label,
            scene,
            eq,
            pose: SkeletonPose::new(&model.skeleton, p),
            loads: loads.clone(),
            strings_at,
        }
    }

    fn total_load(&self) -> f64 {
        self.loads.values().sum()
    }

    fn node(&self, name: &str) -> usize {
        self.scene
            .nodes
            .iter()
            .position(|n| n.name == name)
            .unwrap_or_else(|| panic!("{}: no node {name}", self.label))
    }

    /// A scene joint's centre and unit flexion axis.
    fn joint(&self, name: &str) -> (Point3<f64>, Vector3<f64>) {
        let j = self
            .scene
            .joints
            .iter()
            .find(|j| j.name == name)
            .unwrap_or_else(|| panic!("{}: no joint {name}", self.label));
        (Point3::from(j.center), Vector3::from(j.axis).normalize())
    }

    fn pos(&self, i: usize) -> Point3<f64> {
        self.eq.positions[i]
    }

    /// Largest tension among the elements of a string (N).
    fn string_tension(&self, string: &str) -> f64 {
        self.scene
            .elements
            .iter()
            .zip(&self.eq.readout.tensions)
            .filter(|(e, _)| e.string.as_deref() == Some(string))
            .map(|(_, &t)| t)
            .fold(0.0, f64::max)
    }

    /// The bone nearest to `p`, `p` in its frame, and its angle from the sagittal plane
    /// (deg): [`SkeletonPose::nearest_bone`].
    fn over(&self, p: &Point3<f64>) -> (Body, Point3<f64>, f64) {
        self.pose.nearest_bone(p)
    }
}

// ------------------------------------------------------------------------------------------
// The checks, each on one solved case.
// ------------------------------------------------------------------------------------------

/// Converged below the design's 1e-6 N (docs/design.md, "The solver"), and a minimum of the
/// energy, not a saddle. The solves here are Newton's (`SolverOptions::default()`), which
/// tests the exact Hessian at the solution and says `stable: Some(true)` or `Some(false)`;
/// `None` (what L-BFGS returns, which does not test it) is not a pass: a stability nobody
/// checked is unknown.
fn check_converged(s: &Solved) {
    check_stable_minimum(&s.eq.minimum, &s.label);
}

/// See [`check_converged`].
fn check_stable_minimum(m: &extensor_model::solver::Minimum, label: &str) {
    assert!(m.converged() && m.max_residual < 1e-6, "{label}: {m:?}");
    assert_eq!(
        m.stable,
        Some(true),
        "{label}: the equilibrium is not known to be stable (Some(false): a saddle, some band \
         balancing on a crest; None: not checked, a solver that does not test the Hessian)"
    );
}

/// No free node inside a bone, or inside a pulley its string is held by, deeper than the
/// penalty tolerance: the depth at which the contact would push with all the muscles' force
/// together (F / kappa). No element passes through one either: its midpoint is no deeper
/// than the sagitta of a chord of its length across that obstacle, plus the same tolerance.
fn check_not_inside(s: &Solved) {
    let kappa = s.scene.kappa;
    let tol = s.total_load() / kappa + 1e-9;
    let mut pulleys_of: Vec<HashSet<usize>> = vec![HashSet::new(); s.scene.nodes.len()];
    for (&[n, o], f) in s.scene.contacts.iter().zip(&s.eq.readout.contact_forces) {
        let depth = s.scene.obstacles[o]
            .shape
            .penetration(&s.pos(n))
            .map_or(0.0, |p| p.depth);
        // The contact force is the penalty force, kappa times the depth.
        assert!(
            (f.norm() - kappa * depth).abs() <= 1e-9 * (1.0 + f.norm()),
            "{}: contact force of {} on {}",
            s.label,
            s.scene.nodes[n].name,
            s.scene.obstacles[o].name
        );
        if s.scene.obstacles[o].name.starts_with("pulley_") {
            pulleys_of[n].insert(o);
        }
    }
    let is_bone = |o: usize| !s.scene.obstacles[o].name.starts_with("pulley_");
    for (i, n) in s.scene.nodes.iter().enumerate() {
        if n.fixed {
            continue;
        }
        for (o, ob) in s.scene.obstacles.iter().enumerate() {
            if !(is_bone(o) || pulleys_of[i].contains(&o)) {
                continue; // a pulley holds only the strings that list it
            }
            let depth = ob.shape.penetration(&s.pos(i)).map_or(0.0, |p| p.depth);
            assert!(
                depth <= tol,
                "{}: {} is {depth:.3e} mm inside {} (tolerance {tol:.1e} mm)",
                s.label,
                n.name,
                ob.name
            );
        }
    }
    for e in &s.scene.elements {
        let (a, b) = (s.pos(e.a), s.pos(e.b));
        let l = (b - a).norm();
        if l > 100.0 {
            continue; // a guide to a far anchor: it touches nothing (see the README)
        }
        let mid = Point3::from((a.coords + b.coords) * 0.5);
        for (o, ob) in s.scene.obstacles.iter().enumerate() {
            let held = |i: usize| s.scene.nodes[i].fixed || pulleys_of[i].contains(&o);
            if !(is_bone(o) || (held(e.a) && held(e.b))) {
                continue;
            }
            let r = ob.shape.radius();
            let half = 0.5 * l;
            let sagitta = if half < r {
                r - (r * r - half * half).sqrt()
            } else {
                r
            };
            let depth = ob.shape.penetration(&mid).map_or(0.0, |p| p.depth);
            assert!(
                depth <= sagitta + tol,
                "{}: the element {} - {} passes {depth:.3} mm inside {}",
                s.label,
                s.scene.nodes[e.a].name,
                s.scene.nodes[e.b].name,
                ob.name
            );
        }
    }
}

/// The medial band, where it is taut, stays within `limit` degrees of the dorsal midline. (A
/// slack stretch of it, as between the EDC and the P1 base when the EDC does not pull, lies
/// wherever the fibres leave it.)
fn check_medial_band(s: &Solved, limit: f64) {
    let mut taut = vec![false; s.scene.nodes.len()];
    for (e, &t) in s.scene.elements.iter().zip(&s.eq.readout.tensions) {
        if e.string.as_deref() == Some("extensor_medial_band") && t > 1e-3 {
            taut[e.a] = true;
            taut[e.b] = true;
        }
    }
    for (i, n) in s.scene.nodes.iter().enumerate() {
        if n.fixed || !taut[i] {
            continue;
        }
        let (body, q, angle) = s.over(&s.pos(i));
        assert!(
            angle <= limit,
            "{}: the medial band at {} is {angle:.1} deg off the midline ({body} frame {q})",
            s.label,
            n.name
        );
    }
}

/// Each loaded lateral band stays on its own side (ulnar at z > 0) as far as the triangular
/// ligament's distal row (beyond, the bands converge on the midline into the terminal tendon).
/// No posture here has MCP ab/adduction, so every bone's z axis is the global one.
fn check_lateral_bands(s: &Solved) {
    for (band, side) in LATERAL_BANDS {
        if s.string_tension(band) < 1e-3 {
            continue; // a slack band lies wherever
        }
        for (i, strings) in s.strings_at.iter().enumerate() {
            if !strings.contains(band) || s.scene.nodes[i].name == "terminal_tendon.start" {
                continue;
            }
            let (body, q, _) = s.over(&s.pos(i));
            if body == Body::Distal || (body == Body::Middle && q.x > 15.0) {
                continue;
            }
            assert!(
                side * s.pos(i).z >= -1e-9,
                "{}: {} of the {band} is on the other side (z = {:.3} mm)",
                s.label,
                s.scene.nodes[i].name,
                s.pos(i).z
            );
        }
    }
}

/// Moment arm (mm) about the joint's flexion axis of a pull along the element from its distal
/// end `b` toward its proximal end `a`, on the distal bone: negative when the element passes
/// dorsal to the joint (an extensor).
fn moment_arm(s: &Solved, joint: &str, a: usize, b: usize) -> f64 {
    let (c, axis) = s.joint(joint);
    let (pa, pb) = (s.pos(a), s.pos(b));
    (pb - c).cross(&((pa - pb) / (pa - pb).norm())).dot(&axis)
}

/// The medial chain and the terminal tendon stay on the dorsal side of the joints they
/// cross: the EDC and medial band over the MCP, the medial band and the medial tendon over
/// the PIP, the terminal tendon over the DIP. Each taut element of theirs within `reach` mm
/// of the joint centre has a negative moment arm (strings run from proximal to distal in the
/// model files). That is the side, a matter of structure (a band that slid off its head to
/// the palmar side would flex the joint); how far dorsal is the cadavers' to say, and the
/// anatomy's tests compare it with them (crates/anatomy/tests/anatomy/evidence.rs: An et al.
/// 1983, Lee et al. 2008b, Nimbarte et al. 2008, Garcia-Elias et al. 1991a). The lateral
/// bands are not in the list: over the flexed PIP they lie palmar of its centre
/// (Garcia-Elias et al. 1991a, experiments/validation/garcia_elias1991_geometry.json: -0.7
/// (0.62) mm at the study's flexion), so their side of the PIP is not a matter of structure.
fn check_dorsal(s: &Solved) {
    let checks: [(&str, f64, &[&str]); 3] = [
        ("mcp_flexion", 7.0, &["edc_tendon", "extensor_medial_band"]),
        (
            "pip_flexion",
            7.0,
            &["extensor_medial_band", "medial_tendon"],
        ),
        ("dip_flexion", 6.0, &["terminal_tendon"]),
    ];
    for (joint, reach, strings) in checks {
        let (c, _) = s.joint(joint);
        for (e, &t) in s.scene.elements.iter().zip(&s.eq.readout.tensions) {
            let Some(string) = e.string.as_deref() else {
                continue;
            };
            if !strings.contains(&string) || t < 1e-3 {
                continue;
            }
            let mid = Point3::from((s.pos(e.a).coords + s.pos(e.b).coords) * 0.5);
            if (mid - c).norm() > reach {
                continue;
            }
            let arm = moment_arm(s, joint, e.a, e.b);
            assert!(
                arm < 0.0,
                "{}: the {string} passes {arm:.2} mm from the {joint} axis, not dorsal to it",
                s.label
            );
        }
    }
}

/// Margin on a flexor's pull reaching its insertion. A discretised string's tension changes
/// a little where it meets or leaves a joint head or a pulley: the contact pushes a node
/// along the obstacle's normal, not along the bisector of its two elements. Round the 2 mm
/// pulleys, which the flexors wrap by up to 90 deg over a few 1.5 mm elements, by up to 6 %
/// (T h^2 / (4 r^2) at each edge of a wrap, h the element length and r the radius:
/// data/models/README.md, "Discretisation and size").
const DISCRETISATION: f64 = 0.1;

/// Limit on the taut medial band's angle from the midline (deg); it stays below 2 deg.
const MEDIAL_LIMIT_DEG: f64 = 3.0;

/// All the checks of one solved case.
fn check_all(s: &Solved) {
    check_converged(s);
    check_not_inside(s);
    check_medial_band(s, MEDIAL_LIMIT_DEG);
    check_lateral_bands(s);
    check_dorsal(s);
}

// ------------------------------------------------------------------------------------------
// The trivial model's medial tendon.
// ------------------------------------------------------------------------------------------

/// The EDC's path in the trivial model, from the EDC's muscle node to the medial tendon's
/// insertion: nodes in order, and the element between each pair.
fn medial_chain(s: &Solved) -> (Vec<usize>, Vec<usize>) {
    let mut next: HashMap<usize, Vec<(usize, usize)>> = HashMap::new();
    for (k, e) in s.scene.elements.iter().enumerate() {
        if MEDIAL_CHAIN.contains(&e.string.as_deref().unwrap_or("")) {
            next.entry(e.a).or_default().push((e.b, k));
            next.entry(e.b).or_default().push((e.a, k));
        }
    }
    let edc = s
        .scene
        .loads
        .iter()
        .find(|l| l.muscle == "EDC")
        .expect("an EDC");
    let mut nodes = vec![edc.node];
    let mut elements = Vec::new();
    loop {
        let here = *nodes.last().expect("a node");
        let came = nodes.len().checked_sub(2).map(|i| nodes[i]);
        let onward: Vec<_> = next[&here]
            .iter()
            .filter(|(n, _)| Some(*n) != came)
            .collect();
        match onward.as_slice() {
            [] => break,
            [(n, k)] => {
                nodes.push(*n);
                elements.push(*k);
            }
            _ => panic!(
                "{}: the EDC's path branches at {}",
                s.label, s.scene.nodes[here].name
            ),
        }
    }
    assert!(
        s.scene.nodes[*nodes.last().expect("a node")].fixed,
        "{}: the EDC's path ends at a free node",
        s.label
    );
    (nodes, elements)
}

/// In the trivial model nothing but the medial tendon takes the EDC's force. Along a
/// frictionless string the tension changes only where another force has a component along
/// it; at node i of the chain, with u and v the unit vectors toward its two neighbours and f
/// the other forces on it (contacts, restraints), the balance T_in u + T_out v + f = R (R the
/// residual, |R| <= 1e-6 N) gives exactly
///     T_out - T_in = 2 (R - f) . w / |v - u|,   w = (v - u) / |v - u|.
/// We check this identity over the whole path to the bound that the residual allows, and
/// that the medial tendon carries the EDC's force to 1 %: the contacts' part of the change is
/// there only because a node of a discretised string is pushed along the normal of the head
/// it sits on rather than along the bisector of its two elements (~0.1 %). Returns the
/// restraints' part, which by their design is nil
/// (`restraints_hold_their_nodes_only_laterally` checks it).
fn check_medial_tendon_carries_the_edc(s: &Solved) -> f64 {
    let (nodes, elements) = medial_chain(s);
    let t = &s.eq.readout.tensions;
    let edc = s.loads["EDC"];
    let residual = s.eq.minimum.max_residual;
    let chain: HashSet<usize> = elements.iter().copied().collect();
    let mut contact_at: HashMap<usize, Vector3<f64>> = HashMap::new();
    for (&[n, _], f) in s.scene.contacts.iter().zip(&s.eq.readout.contact_forces) {
        *contact_at.entry(n).or_default() += f;
    }
    // The muscle node: its only element balances the EDC's pull (it touches nothing).
    assert!(contact_at.get(&nodes[0]).is_none_or(|f| f.norm() <= 0.0));
    assert!(
        (t[elements[0]] - edc).abs() <= residual + 1e-12,
        "{}",
        s.label
    );
    let (mut by_contacts, mut by_restraints, mut bound) = (0.0, 0.0, residual);
    for k in 1..nodes.len() - 1 {
        let i = nodes[k];
        let x = s.pos(i);
        let u = (s.pos(nodes[k - 1]) - x).normalize();
        let v = (s.pos(nodes[k + 1]) - x).normalize();
        let vu = (v - u).norm();
        let w = (v - u) / vu;
        let contact = contact_at.get(&i).copied().unwrap_or_default();
        let mut restraint = Vector3::zeros();
        for (j, e) in s.scene.elements.iter().enumerate() {
            if chain.contains(&j) || (e.a != i && e.b != i) {
                continue;
            }
            let other = if e.a == i { e.b } else { e.a };
            restraint += (s.pos(other) - x).normalize() * t[j];
        }
        by_contacts -= 2.0 * contact.dot(&w) / vu;
        by_restraints -= 2.0 * restraint.dot(&w) / vu;
        bound += 2.0 * residual / vu;
    }
    let medial = s.eq.readout.attachment_forces[nodes.last().expect("a node")].norm();
    assert!(
        (t[*elements.last().expect("an element")] - medial).abs() < 1e-12,
        "{}: the insertion has one element",
        s.label
    );
    let change = medial - t[elements[0]];
    assert!(
        (change - by_contacts - by_restraints).abs() <= bound + 1e-9,
        "{}: tension change along the EDC {change:.3e} N, explained {:.3e} N (bound {bound:.1e})",
        s.label,
        by_contacts + by_restraints
    );
    assert!(
        (medial - edc).abs() <= 0.01 * edc,
        "{}: the medial tendon carries {medial:.4} N of the EDC's {edc} N",
        s.label
    );
    by_restraints
}

// ------------------------------------------------------------------------------------------
// The tests.
// ------------------------------------------------------------------------------------------

#[test]
fn both_models_load_with_the_study_structures_and_materials() {
    let full = load(FULL);
    let trivial = load(TRIVIAL);
    let structures = |m: &Model| -> HashSet<String> {
        m.file.strings.iter().map(|s| s.structure.clone()).collect()
    };
    let (fs, ts) = (structures(&full), structures(&trivial));
    let shared = [
        "extensor_medial_band",
        "radial_lateral_band",
        "ulnar_lateral_band",
        "terminal_tendon",
        "medial_tendon",
        "transverse_retinacular_ligament",
        "triangular_ligament",
        "fds",
        "fdp",
        "sagittal_band",
    ];
    let joining = [
        "extensor_hood",
        "radial_interosseous_medial_fibers",
        "ulnar_interosseous_medial_fibers",
        "radial_extensor_lateral_fibers",
        "ulnar_extensor_lateral_fibers",
    ];
    for s in shared {
        assert!(fs.contains(s) && ts.contains(s), "{s}");
    }
    for s in joining {
        assert!(fs.contains(s), "full lacks {s}");
        assert!(!ts.contains(s), "trivial has {s}");
    }
    for m in [&full, &trivial] {
        let muscles: BTreeMap<&str, &str> = m
            .file
            .muscles
            .iter()
            .map(|x| (x.name.as_str(), x.node.as_str()))
            .collect();
        for name in ALL_MUSCLES {
            assert!(
                muscles.contains_key(name),
                "{}: no muscle {name}",
                m.file.name
            );
        }
        for s in &m.file.strings {
            let guide = RESTRAINTS.contains(&s.structure.as_str());
            let fibre = s.structure.ends_with("_fibers");
            let flexor = ["fds", "fdp"].contains(&s.structure.as_str());
            if !(guide || fibre || flexor) {
                // Bands, tendons, hood, ligaments: inside the identification's starting
                // ranges, E 65-157 MPa and 0.3-1.8 mm^2 (docs/design.md "The study").
                assert!((65.0..=157.1).contains(&s.youngs_modulus), "{}", s.name);
                assert!((0.3..=1.8).contains(&s.area), "{}", s.name);
            }
        }
    }
    // Five numbered fibres per bundle, all of one material: a bundle is one structure to
    // the identification, the Monte Carlo and the ANOVA, which perturb and read it as a
    // whole. The study gave each fibre 0.01 mm^2 (docs/design.md "The study"); the
    // anatomy's revision against the cadaver experiments gave them the cross-sections that
    // Garcia-Elias et al. 1991b's bundle-to-lateral-band stiffness ratios ask for
    // (crates/anatomy/src/models/full.rs), which the validation checks against the paper
    // (experiments/validation/garcia_elias1991_stiffness.json,
    // crates/study/tests/validation/models.rs). Whatever their size, a fibre is thinner
    // than any band: the study's bands start at 0.3 mm^2.
    for bundle in joining.iter().filter(|b| b.ends_with("_fibers")) {
        let strings: Vec<_> = full
            .file
            .strings
            .iter()
            .filter(|s| s.structure == *bundle)
            .collect();
        let mut fibres: Vec<u32> = strings
            .iter()
            .map(|s| s.fiber.expect("a fibre number"))
            .collect();
        fibres.sort_unstable();
        assert_eq!(fibres, vec![1, 2, 3, 4, 5], "{bundle}");
        let first = strings[0];
        for s in &strings {
            assert!(
                s.youngs_modulus == first.youngs_modulus && s.area == first.area,
                "{bundle}: {} is not of the bundle's material (E {} MPa, A {} mm^2)",
                s.name,
                first.youngs_modulus,
                first.area
            );
            assert!(s.area > 0.0 && s.area < 0.3, "{}: {} mm^2", s.name, s.area);
        }
    }
}

/// The network's graph, cut at the fixed nodes (a force reaching an attachment goes into the
/// bone, not on to another string): is any lateral band node in the same piece as the EDC,
/// the medial band or the medial tendon?
fn lateral_band_reaches_medial_band(scene: &Scene) -> bool {
    let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); scene.nodes.len()];
    for e in &scene.elements {
        if !scene.nodes[e.a].fixed && !scene.nodes[e.b].fixed {
            adjacent[e.a].push(e.b);
            adjacent[e.b].push(e.a);
        }
    }
    let of = |structures: &[&str]| -> HashSet<usize> {
        scene
            .elements
            .iter()
            .filter(|e| structures.contains(&e.structure.as_str()))
            .flat_map(|e| [e.a, e.b])
            .filter(|&i| !scene.nodes[i].fixed)
            .collect()
    };
    let medial = of(&MEDIAL_CHAIN);
    let lateral = of(&LATERAL_BANDS.map(|(b, _)| b));
    let mut seen: HashSet<usize> = medial.clone();
    let mut queue: VecDeque<usize> = medial.into_iter().collect();
    while let Some(i) = queue.pop_front() {
        if lateral.contains(&i) {
            return true;
        }
        for &j in &adjacent[i] {
            if seen.insert(j) {
                queue.push_back(j);
            }
        }
    }
    false
}

#[test]
fn the_trivial_model_joins_no_lateral_band_to_the_medial_band() {
    let loads = study_loads(2.9);
    let full = assemble(&load(FULL), posture(POSTURES[0].1), &loads).expect("full");
    let trivial = assemble(&load(TRIVIAL), posture(POSTURES[0].1), &loads).expect("trivial");
    for e in &trivial.elements {
        assert!(
            e.structure != "extensor_hood" && !e.structure.ends_with("_fibers"),
            "trivial: an element of {}",
            e.structure
        );
    }
    // No node is shared by a lateral band and the EDC's path, and no path of elements leads
    // from one to the other; the same check finds the hood and fibres of the full model.
    assert!(!lateral_band_reaches_medial_band(&trivial));
    assert!(lateral_band_reaches_medial_band(&full));
}

fn study_loads_case(path: &str, name: &str) {
    let model = load(path);
    for (posture_name, angles) in POSTURES {
        for force in [2.9, 5.9] {
            let loads = study_loads(force);
            let s = Solved::new(&model, name, posture_name, angles, &loads);
            check_all(&s);
            if name == "trivial" {
                check_medial_tendon_carries_the_edc(&s);
            }
        }
    }
}

/// The largest tension among the five fibres `{prefix}_fiber_1` .. `_5` (e.g. prefix
/// `ulnar_extensor_lateral`).
fn most_in_fibres(s: &Solved, prefix: &str) -> f64 {
    (1..=5)
        .map(|i| s.string_tension(&format!("{prefix}_fiber_{i}")))
        .fold(0.0, f64::max)
}

#[test]
fn full_model_under_the_study_loads() {
    study_loads_case(FULL, "full");
}

#[test]
fn trivial_model_under_the_study_loads() {
    study_loads_case(TRIVIAL, "trivial");
}

/// Nothing in the network is stretched by a posture alone (no tenodesis): with every muscle
/// at 0 N the energy's minimum is 0 wherever the strings can all lie slack, and then no
/// element carries tension. A string too short for a posture (a ligament that the joint's
/// flexion stretches, a band pinned to bones on both sides of a joint) would carry tension
/// with no muscle pulling and press a passive torque on the joints. Slack elements carry
/// exactly 0 N; a taut one left at the solver's tolerance carries at most about the residual
/// it leaves, 1e-6 N. In the study's three postures, both models.
#[test]
fn no_posture_alone_stretches_the_network() {
    for (path, name) in [(FULL, "full"), (TRIVIAL, "trivial")] {
        let model = load(path);
        let none: Loads = ALL_MUSCLES.iter().map(|m| (m.to_string(), 0.0)).collect();
        for (posture_name, angles) in POSTURES {
            let s = Solved::new(&model, name, posture_name, angles, &none);
            check_converged(&s);
            check_not_inside(&s);
            for (e, &t) in s.scene.elements.iter().zip(&s.eq.readout.tensions) {
                assert!(
                    t <= 1e-6,
                    "{}: with no muscle pulling, {} carries {t:.3e} N",
                    s.label,
                    e.string.as_deref().unwrap_or(&e.structure)
                );
            }
        }
    }
}

#[test]
fn trivial_medial_tendon_carries_what_the_edc_pulls_alone() {
    let model = load(TRIVIAL);
    for (posture_name, angles) in POSTURES {
        let loads = alone("EDC", 2.9);
        let s = Solved::new(&model, "trivial", posture_name, angles, &loads);
        check_all(&s);
        check_medial_tendon_carries_the_edc(&s);
    }
}

/// Each flexor crosses the mid-plane of each of its pulleys between the pulley and the bone
/// (dorsal to the pulley's axis), and takes its muscle's force to its insertion.
fn pulley<'a>(model: &'a Model, name: &str) -> &'a Pulley {
    model
        .skeleton
        .pulley(name)
        .unwrap_or_else(|| panic!("no pulley {name}"))
}

fn check_flexor(s: &Solved, model: &Model, string: &str, pulleys: &[&str], insertion: &str) {
    let mut chain: Vec<usize> = Vec::new();
    for e in s
        .scene
        .elements
        .iter()
        .filter(|e| e.string.as_deref() == Some(string))
    {
        if chain.last() != Some(&e.a) {
            chain.push(e.a);
        }
        chain.push(e.b);
    }
    for name in pulleys {
        let p = pulley(model, name);
        let frame = s.pose.pose(p.body);
        let local: Vec<Point3<f64>> = chain
            .iter()
            .map(|&i| frame.inverse_transform_point(&s.pos(i)))
            .collect();
        // Where the flexor crosses the plane through the pulley's axis perpendicular to the
        // bone, near the bone (other parts of a curled finger's flexor may cross it far off).
        let crossings: Vec<f64> = local
            .windows(2)
            .filter(|w| {
                (w[0].x - p.center[0]) * (w[1].x - p.center[0]) <= 0.0
                    && (w[1].x - w[0].x).abs() > 1e-12
            })
            .map(|w| {
                let t = (p.center[0] - w[0].x) / (w[1].x - w[0].x);
                w[0].y + t * (w[1].y - w[0].y)
            })
            .filter(|y| (y - p.center[1]).abs() < 3.0 * p.radius)
            .collect();
        assert!(
            !crossings.is_empty(),
            "{}: {string} never reaches pulley {name}",
            s.label
        );
        for y in crossings {
            // Dorsal to the pulley's axis: between the pulley and the bone (a bowstrung
            // tendon would pass palmar to the pulley, below its axis by more than its radius).
            assert!(
                y > p.center[1],
                "{}: {string} passes pulley {name} at y = {y:.2} mm, palmar to its axis at {:.2}",
                s.label,
                p.center[1]
            );
        }
    }
    let force = s.eq.readout.attachment_forces[&s.node(insertion)].norm();
    let pull = s.total_load();
    assert!(
        (force - pull).abs() <= DISCRETISATION * pull,
        "{}: {string} takes {force:.3} N of its {pull} N to its insertion",
        s.label
    );
}

#[test]
fn flexors_run_under_their_pulleys() {
    let model = load(TRIVIAL);
    for (posture_name, angles) in POSTURES {
        for (muscle, string, pulleys, insertion) in [
            ("FDS", "fds", &["c", "d"][..], "fds.ins"),
            ("FDP", "fdp", &["c", "d", "e"][..], "fdp.ins"),
        ] {
            let loads = alone(muscle, 2.9);
            let s = Solved::new(&model, "trivial", posture_name, angles, &loads);
            check_all(&s);
            check_flexor(&s, &model, string, pulleys, insertion);
        }
    }
}

/// With the MCP ab/adducted a flexor is pulled sideways, toward its forearm origin. The
/// pulleys are cylinders it lies against, not rings: without the flexor sheath guides it slid
/// along pulley c and off its end, where the penalty energy is discontinuous and has no
/// equilibrium (MCP 7, PIP 34, DIP 48 deg, abduction -5.7 deg, EDC 3.9 N, FDP 1.7 N, LU 1.6 N
/// was such a case: the solver stopped at 24 N). Now each waypoint stays between the ends
/// of its pulley, and both models converge to a stable equilibrium.
#[test]
fn flexors_stay_under_their_pulleys_with_the_mcp_abducted() {
    for (path, name) in [(FULL, "full"), (TRIVIAL, "trivial")] {
        let model = load(path);
        for abd in [-10.0, -5.7, 10.0] {
            let mut p = Posture::new(7.0, 34.0, 48.0);
            p.abd = abd;
            let loads: Loads = [("EDC", 3.9), ("FDP", 1.7), ("LU", 1.6), ("FDS", 2.0)]
                .iter()
                .map(|&(m, f)| (m.to_string(), f))
                .collect();
            let s = Solved::at(&model, name, &format!("abduction {abd}"), p, &loads);
            check_converged(&s);
            for (node, name_of_pulley) in [
                ("fds.pulley_c", "c"),
                ("fds.pulley_d", "d"),
                ("fdp.pulley_c", "c"),
                ("fdp.pulley_d", "d"),
                ("fdp.pulley_e", "e"),
            ] {
                let p = pulley(&model, name_of_pulley);
                let local = s
                    .pose
                    .pose(p.body)
                    .inverse_transform_point(&s.pos(s.node(node)));
                let half = 0.5 * p.length;
                assert!(
                    (local.z - p.center[2]).abs() < half - 0.5,
                    "{}: {node} at z = {:.2} mm, pulley {name_of_pulley} spans {:.1} +- {half}",
                    s.label,
                    local.z,
                    p.center[2]
                );
            }
        }
    }
}

/// Postures and loads the study never uses, drawn at random (seeded): MCP 0-90, PIP 0-100,
/// DIP 0-80, ab/adduction -10 to 10 deg, each of the six muscles off (a quarter of the
/// time) or at 0-6 N. Every one converges to a stable equilibrium with nothing inside a bone,
/// cold from the drape and warm after a 5 % change of the loads: a user's experiment should
/// not find the solver's limits. (A sweep of 100 such cases per model, run when this test
/// was written: mean cold iterations 144 and 134, warm 8 and 5, none failed; before the
/// flexor sheath guides 3 and 2 failed, see the test above.)
#[test]
fn random_postures_and_loads_converge() {
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};
    for (path, name) in [(FULL, "full"), (TRIVIAL, "trivial")] {
        let model = load(path);
        let mut rng = ChaCha8Rng::seed_from_u64(2026);
        for case in 0..12 {
            let mut p = Posture::new(
                rng.random_range(0.0..90.0),
                rng.random_range(0.0..100.0),
                rng.random_range(0.0..80.0),
            );
            p.abd = rng.random_range(-10.0..10.0);
            let loads: Loads = ALL_MUSCLES
                .iter()
                .map(|m| {
                    let off = rng.random_range(0.0..1.0) < 0.25;
                    (
                        m.to_string(),
                        if off { 0.0 } else { rng.random_range(0.0..6.0) },
                    )
                })
                .collect();
            let s = Solved::at(&model, name, &format!("case {case}, {p:?}"), p, &loads);
            check_converged(&s);
            check_not_inside(&s);
            let nearby: Loads = loads.iter().map(|(m, f)| (m.clone(), f * 1.05)).collect();
            let scene = assemble(&model, p, &nearby).expect("assembled once already");
            let warm = SceneSolver::new(&scene)
                .solve(&scene, Some(&s.eq.positions), &SolverOptions::default())
                .unwrap_or_else(|e| panic!("{}, warm: {e}", s.label));
            check_stable_minimum(&warm.minimum, &format!("{}, warm", s.label));
        }
    }
}

/// Each extensor alone in the full model, in the three postures: every check, and which
/// layer of fibres carries the muscle's pull between the bands. A fibre is stretched when
/// the band at one of its ends is pulled proximally and the band at the other is held
/// distally. The EDC alone pulls the medial band proximally, and the terminal tendon holds
/// the lateral bands to P3: when the terminal tendon carries force, the extensor lateral
/// fibres, which run from the medial band distally into the lateral bands, carry it. An
/// interosseous or the lumbrical alone pulls its lateral band proximally, and the medial
/// tendon (the central slip) holds the medial band to P2: when the medial tendon carries
/// force, the interosseous medial fibres of that side, which run from the lateral band
/// distally into the medial band, carry it. (With the central slip 2.3 mm slacker than the
/// rest since the anatomy's revision against the cadaver experiments, it is not taut under
/// every single muscle at 2.9 N, so the claim is conditional.) "Carries force" is above
/// 1e-3 N, a thousand times the solver's residual tolerance; each muscle meets the
/// condition in at least one posture, so each claim is tested.
#[test]
fn each_extensor_alone_in_the_full_model() {
    let model = load(FULL);
    for muscle in STUDY_MUSCLES {
        let mut tested = 0;
        for (posture_name, angles) in POSTURES {
            let loads = alone(muscle, 2.9);
            let s = Solved::new(&model, "full", posture_name, angles, &loads);
            check_all(&s);
            let tendon = |n: &str| s.eq.readout.attachment_forces[&s.node(n)].norm();
            let (holding, fibres) = match muscle {
                "EDC" => (
                    "terminal_tendon.ins",
                    vec!["ulnar", "radial"]
                        .into_iter()
                        .map(|side| format!("{side}_extensor_lateral"))
                        .collect::<Vec<_>>(),
                ),
                "UI" => (
                    "medial_tendon.ins",
                    vec!["ulnar_interosseous_medial".to_string()],
                ),
                _ => (
                    "medial_tendon.ins",
                    vec!["radial_interosseous_medial".to_string()],
                ),
            };
            if tendon(holding) <= TAUT_N {
                continue;
            }
            tested += 1;
            let most = fibres
                .iter()
                .map(|f| most_in_fibres(&s, f))
                .fold(0.0, f64::max);
            assert!(
                most > TAUT_N,
                "{}: {holding} carries {:.3} N, but no fibre of {fibres:?} is taut",
                s.label,
                tendon(holding)
            );
        }
        assert!(
            tested > 0,
            "{muscle}: the holding tendon never carries force"
        );
    }
}

/// Every muscle alone, both models, all three postures (36 solves; the full model's extensors
/// alone also run in `each_extensor_alone_in_the_full_model`, the flexors alone in
/// `flexors_run_under_their_pulleys`). About 3 s in a debug build; if the solver gets slower,
/// this is the test to `#[ignore]`.
#[test]
fn each_muscle_alone_exhaustive() {
    for (path, name) in [(FULL, "full"), (TRIVIAL, "trivial")] {
        let model = load(path);
        for (posture_name, angles) in POSTURES {
            for muscle in ALL_MUSCLES {
                let loads = alone(muscle, 2.9);
                let s = Solved::new(&model, name, posture_name, angles, &loads);
                check_all(&s);
                if name == "trivial" && muscle == "EDC" {
                    check_medial_tendon_carries_the_edc(&s);
                }
            }
        }
    }
}

/// The restraints (sagittal bands, midline restraints, the flexor sheath) hold their nodes
/// laterally and take nothing along the strings (data/models/README.md, "Restraints"): each
/// is one element from its node to a far anchor on a lateral axis, one each side, whose rest
/// length is the distance to the anchor from the farthest point of the node's expected
/// course, so that it is slack anywhere on that course and taut only once the node is off its
/// line. A node beyond the end of its course has both guides taut, pulling it back toward
/// their line along its string: that is a restraint taking part of a muscle's force, which
/// the model must not do in the study's postures under the study's loads and each muscle
/// alone (the README's "Limitations": the courses were set for them). Checked two ways: no
/// guide pair is taut (above 1e-3 N, a thousand times the solver's tolerance) on both sides;
/// and in the trivial model, where the tension along the EDC's path changes only by the
/// forces on it (`check_medial_tendon_carries_the_edc`), the restraints' part of that change
/// is nil (below 1e-4 N, a few times what the residual allows along the path).
///
/// The flexors alone in flexion are left out, and why is a known defect of the flexors, not of
/// the restraints' courses: pulley c (A2) is a rod across P1's palmar side, and with the MCP
/// at 90° a flexor pulled toward the palm slides off it proximally (FDP's waypoint under the
/// pulley ends 21 mm palmar of P1's axis, 13 mm palmar of the pulley), and the sheath's guides
/// then hold 0.2 N (FDS) and 0.9 N (FDP) of it (data/models/README.md, "Limitations"). The
/// study loads no flexor.
#[test]
fn restraints_hold_their_nodes_only_laterally() {
    let mut failures = Vec::new();
    for (path, name) in [(FULL, "full"), (TRIVIAL, "trivial")] {
        let model = load(path);
        for (posture_name, angles) in POSTURES {
            let mut cases: Vec<Loads> = [2.9, 5.9].iter().map(|&f| study_loads(f)).collect();
            cases.extend(
                ALL_MUSCLES
                    .iter()
                    .filter(|m| !(posture_name == "flexion" && m.starts_with("FD")))
                    .map(|m| alone(m, 2.9)),
            );
            for loads in cases {
                let s = Solved::new(&model, name, posture_name, angles, &loads);
                let mut pairs: BTreeMap<String, Vec<f64>> = BTreeMap::new();
                for (e, &t) in s.scene.elements.iter().zip(&s.eq.readout.tensions) {
                    let string = e.string.as_deref().unwrap_or_default();
                    if let Some(node) = string.strip_suffix("_u").or(string.strip_suffix("_r"))
                        && RESTRAINTS.contains(&e.structure.as_str())
                    {
                        pairs.entry(node.to_string()).or_default().push(t);
                    }
                }
                for (guide, t) in &pairs {
                    if t.len() == 2 && t.iter().all(|&t| t > TAUT_N) {
                        failures.push(format!(
                            "{}: {guide} is taut on both sides ({:.4} and {:.4} N): its node is off the end of its course",
                            s.label, t[0], t[1]
                        ));
                    }
                }
                if name == "trivial" && loads.contains_key("EDC") {
                    let along = check_medial_tendon_carries_the_edc(&s);
                    if along.abs() > 1e-4 {
                        failures.push(format!(
                            "{}: the restraints take {along:.3e} N of the EDC's force along its path",
                            s.label
                        ));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The structures that carry the extensor mechanism's force to the middle and distal
/// phalanges, whose nodes must come back after a push.
const BANDS: [&str; 5] = [
    "ulnar_lateral_band",
    "radial_lateral_band",
    "extensor_medial_band",
    "medial_tendon",
    "terminal_tendon",
];

/// A tension distinguishable from none (N): a thousand times the solver's residual tolerance.
const TAUT_N: f64 = 1e-3;

/// The bands are held, not balanced: started 0.5 mm to the ulnar side of their equilibrium
/// (every free node moved), the solver comes back to the same equilibrium, in the flexed
/// postures where an unheld band slides off its head. Every node of the lateral bands, the
/// medial band and the medial and terminal tendons returns to where it was within 1e-3 mm,
/// a five-hundredth of the push (the weak guides hold a band's position along its course
/// only to ~1e-3 mm at the solver's 1e-6 N residual; seen here: within 1e-7 mm), and the
/// insertions take the same forces. Slack strings (the unloaded flexors, slack hood and
/// triangular ligament fibres) carry no force and have no position to come back to: they
/// stay up to the whole push aside and are not checked.
#[test]
fn bands_come_back_to_the_midline_when_pushed_aside() {
    for (path, name) in [(FULL, "full"), (TRIVIAL, "trivial")] {
        let model = load(path);
        for (posture_name, angles) in &POSTURES[1..] {
            let loads = study_loads(2.9);
            let s = Solved::new(&model, name, posture_name, *angles, &loads);
            let warm: Vec<Point3<f64>> =
                s.eq.positions
                    .iter()
                    .zip(&s.scene.nodes)
                    .map(|(p, n)| if n.fixed { *p } else { p + Vector3::z() * 0.5 })
                    .collect();
            let again = SceneSolver::new(&s.scene)
                .solve(&s.scene, Some(&warm), &SolverOptions::default())
                .unwrap_or_else(|e| panic!("{} (pushed aside): {e}", s.label));
            let moved =
                s.eq.positions
                    .iter()
                    .zip(&again.positions)
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max);
            let mut band_nodes = BTreeMap::new();
            for e in &s.scene.elements {
                if BANDS.contains(&e.structure.as_str()) {
                    for i in [e.a, e.b] {
                        if !s.scene.nodes[i].fixed {
                            band_nodes.insert(i, e.structure.as_str());
                        }
                    }
                }
            }
            for band in ["ulnar_lateral_band", "radial_lateral_band"] {
                assert!(
                    band_nodes.values().any(|b| *b == band),
                    "{}: no free node on {band}",
                    s.label
                );
            }
            for (&i, band) in &band_nodes {
                let back = (again.positions[i] - s.eq.positions[i]).norm();
                assert!(
                    back <= 1e-3,
                    "{}: {} ({band}) is {back:.3e} mm from its equilibrium after the push",
                    s.label,
                    s.scene.nodes[i].name
                );
            }
            for (i, n) in s.scene.nodes.iter().enumerate() {
                if n.name.ends_with(".ins") {
                    let (f0, f1) = (
                        s.eq.readout.attachment_forces[&i],
                        again.readout.attachment_forces[&i],
                    );
                    assert!(
                        (f0 - f1).norm() <= 1e-3 * (1.0 + f0.norm()),
                        "{}: {} takes {f1} after the push, {f0} before (nodes moved by up to {moved:.3} mm)",
                        s.label,
                        n.name
                    );
                }
            }
        }
    }
}
