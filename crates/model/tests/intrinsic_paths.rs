//! The intrinsic tendons' paths over the MCP and along the proximal phalanx, in both
//! anatomical models (`data/models/full.json`, `data/models/trivial.json`;
//! data/models/README.md, "Pulleys a and f").
//!
//! Before, nothing held the interossei and the lumbrical near the joint in the trivial model:
//! they ran in a straight line from the palm to the PIP, with MCP moment arms of up to 39 mm,
//! and in the full model the interossei's arm jumped from 4 to 13.5 mm between MCP 80 and 90
//! degrees. Now pulley a (the deep transverse metacarpal ligament) holds the interossei and
//! pulley f (the superficial one) the lumbrical, in both models (`data/models/README.md`,
//! "Restraints"). These tests check, on both models:
//!
//! - over the moment-arm sweep of `cargo xtask moment-arms` (each muscle alone at 2.9 N, one
//!   joint swept at a time from the study's extension posture), every muscle's moment arm is
//!   continuous, and no larger than a force delivered inside the finger can make it;
//! - the intrinsics' MCP moment arms agree between the models (how they compare with
//!   cadavers, An et al. 1983's bands, is the anatomy's evidence test:
//!   crates/anatomy/tests/anatomy/evidence.rs);
//! - the lateral bands stay beside the proximal phalanx in the study's postures;
//! - no restraint and no pulley takes an intrinsic muscle's force along its path (the
//!   tenodesis that short ligaments to bone points caused before);
//! - the two moment-arm points that did not converge once (UI alone at DIP 80 degrees, RI
//!   alone at DIP 50 degrees) converge.

use std::collections::{HashMap, HashSet, VecDeque};
use std::path::Path;

use extensor_model::moment_arm::moment_arms;
use extensor_model::network::{Loads, Model, assemble};
use extensor_model::skeleton::{Body, Posture, SkeletonPose};
use extensor_model::{Equilibrium, Scene, SolverOptions, solve};
use nalgebra::Vector3;

const FULL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/models/full.json");
const TRIVIAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/models/trivial.json"
);
const MODELS: [(&str, &str); 2] = [(FULL, "full"), (TRIVIAL, "trivial")];

/// The study's postures (MCP, PIP, DIP), docs/design.md "The study".
const POSTURES: [(&str, [f64; 3]); 3] = [
    ("extension", [10.0, 10.0, 10.0]),
    ("mid-flexion", [45.0, 45.0, 10.0]),
    ("flexion", [90.0, 90.0, 80.0]),
];
const MUSCLES: [&str; 6] = ["EDC", "UI", "RI", "LU", "FDS", "FDP"];
const INTRINSICS: [&str; 3] = ["UI", "RI", "LU"];
/// The force of a muscle pulling alone, as `cargo xtask moment-arms` (N).
const FORCE: f64 = 2.9;

fn load(path: &str) -> Model {
    Model::load(Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn alone(muscle: &str) -> Loads {
    Loads::from([(muscle.to_string(), FORCE)])
}

fn solved(model: &Model, posture: Posture, loads: &Loads) -> (Scene, Equilibrium) {
    let label = || format!("{} at {posture:?} under {loads:?}", model.file.name);
    let scene = assemble(model, posture, loads).unwrap_or_else(|e| panic!("{}: {e}", label()));
    let eq =
        solve(&scene, &SolverOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", label()));
    (scene, eq)
}

// ------------------------------------------------------------------------------------------
// The moment-arm sweep.
// ------------------------------------------------------------------------------------------

/// A swept joint: its scene name, the range swept from 0 (deg), and the posture angle it sets.
#[derive(Clone, Copy)]
struct Sweep {
    joint: &'static str,
    max_deg: f64,
}

/// The sweeps of `cargo xtask moment-arms`: MCP 0-90, PIP 0-90, DIP 0-80 deg, 10 deg apart,
/// the other joints at the study's extension posture (10, 10, 10).
const SWEEPS: [Sweep; 3] = [
    Sweep {
        joint: "mcp_flexion",
        max_deg: 90.0,
    },
    Sweep {
        joint: "pip_flexion",
        max_deg: 90.0,
    },
    Sweep {
        joint: "dip_flexion",
        max_deg: 80.0,
    },
];
const STEP_DEG: f64 = 10.0;
const BASE: [f64; 3] = [10.0, 10.0, 10.0];

impl Sweep {
    fn posture(&self, deg: f64) -> Posture {
        let mut a = BASE;
        match self.joint {
            "mcp_flexion" => a[0] = deg,
            "pip_flexion" => a[1] = deg,
            _ => a[2] = deg,
        }
        Posture::new(a[0], a[1], a[2])
    }
}

/// Moment arm (mm, positive flexes) of `muscle` pulling alone about the swept joint at `deg`:
/// the joint torque at equilibrium over the muscle's force (the torque method of
/// `cargo xtask moment-arms`).
fn moment_arm(model: &Model, muscle: &str, sweep: Sweep, deg: f64) -> f64 {
    arm_and_delivery(model, muscle, sweep, deg).arm
}

/// A point of a sweep: the moment arm, and how much of the muscle's force the network
/// delivers to the bones the joint moves.
#[derive(Clone, Copy)]
struct ArmPoint {
    /// Swept angle (deg).
    deg: f64,
    /// Torque over the muscle's force (mm, positive flexes).
    arm: f64,
    /// The forces at the attachments on the bones distal to the joint (the insertions and
    /// ligaments' insertions there), summed, over the muscle's force; at least 1.
    delivery: f64,
}

/// [`moment_arm`] with the delivery (see [`ArmPoint`]).
fn arm_and_delivery(model: &Model, muscle: &str, sweep: Sweep, deg: f64) -> ArmPoint {
    let (scene, eq) = solved(model, sweep.posture(deg), &alone(muscle));
    let joint = scene
        .joints
        .iter()
        .find(|j| j.name == sweep.joint)
        .expect("the swept joint");
    let delivered: f64 = eq
        .readout
        .attachment_forces
        .iter()
        .filter(|(i, _)| {
            scene.nodes[**i]
                .body
                .as_ref()
                .is_some_and(|b| joint.distal_bodies.contains(b))
        })
        .map(|(_, f)| f.norm())
        .sum();
    ArmPoint {
        deg,
        arm: eq.readout.joint_torques[sweep.joint] / FORCE,
        delivery: (delivered / FORCE).max(1.0),
    }
}

/// How far the finger reaches from a joint's axis, from the skeleton's dimensions (mm).
struct Reach {
    /// Palmar: the palmar surface of the most palmar structure of the skeleton at the joint.
    palmar: f64,
    /// Dorsal: the joint's head, plus the thickness of a band lying on it.
    dorsal: f64,
}

/// A band's thickness, which the strings lack (mm): bands of 1.1-1.5 mm² (the study's
/// starting cross-sections) are about 1 mm thick.
const BAND_THICKNESS: f64 = 1.0;

/// The reach of the finger at each swept joint, from `data/skeleton/middle_finger.json`:
///
/// - MCP: palmar, pulley f (the palmar aponeurosis's transverse fibres, under the skin of the
///   palm): its centre's depth below the metacarpal's axis plus its radius, 15.05 + 3 =
///   18.05 mm; the flexors, which have no A1 pulley and bowstring across the palm, come to
///   15.9 mm. Dorsal, the MCP head, 5 mm.
/// - PIP: palmar, pulley d (A3, at the distal end of P1), 7.2 + 2 = 9.2 mm. Dorsal, the PIP
///   head, 5.4 mm.
/// - DIP: palmar, pulley e (A4, on P2), 6.5 + 2 = 8.5 mm. Dorsal, the DIP head, 4 mm.
///
/// Plus `BAND_THICKNESS` dorsally. A muscle's line of action crossing the joint farther out
/// would pass outside the finger (the models before pulleys a and f had a 38 mm arm at the
/// MCP).
///
/// The reach bounds the torque per newton of whatever pulls on the distal bones along a line
/// inside the finger. For a muscle whose tendon alone reaches them that is its moment arm.
/// A network can deliver more than its muscle pulls: where a string is anchored on a bone
/// on its way (the transverse retinacular ligament holds the lateral band to P2's volar
/// plate), the string beyond the anchor carries the muscle's pull and the anchor's, and the
/// torque per newton of the muscle is the reach times that ratio at most (the full model's
/// EDC alone at DIP 80 deg, PIP 10 deg: the terminal tendon carries 3.76 N of the EDC's 2.9
/// N, a torque of 5.2 mm per newton over a 5.0 mm reach). So the bound is the reach times
/// the delivery ([`ArmPoint`]), which is 1 for a single tendon.
fn reach(model: &Model, joint: &str) -> Reach {
    let sk = &model.skeleton;
    let pulley = |name: &str| {
        let p = sk
            .pulleys
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("no pulley {name}"));
        -p.center[1] + p.radius
    };
    let head = |b: Body| sk.dims(b).and_then(|d| d.head_radius).expect("a head");
    let (palmar, head) = match joint {
        "mcp_flexion" => (pulley("f"), head(Body::Metacarpal)),
        "pip_flexion" => (pulley("d"), head(Body::Proximal)),
        _ => (pulley("e"), head(Body::Middle)),
    };
    Reach {
        palmar,
        dorsal: head + BAND_THICKNESS,
    }
}

/// The largest change of a moment arm between two angles `step_rad` apart that is not a
/// jump (mm): `rate` (mm/rad) times the step, plus `DISCRETISATION_MM`.
///
/// A tendon wrapping a joint head keeps its moment arm; one whose line of action pivots on
/// a point of its path at distance d from the axis (a contact on the bones or a pulley, or
/// its attachment) changes its moment arm by at most d per radian of joint rotation (the arm
/// is d sin(phi), and phi turns with the joint). The points the muscles pivot on here are no
/// farther from the axis than the finger reaches (`reach`), so the rate is the larger reach.
fn jump_bound(rate: f64, step_rad: f64) -> f64 {
    rate * step_rad + DISCRETISATION_MM
}

/// Moment arms change in small steps where a string of 1 mm elements meets or leaves a head
/// or a pulley: the contact passes from one node to the next (mm).
const DISCRETISATION_MM: f64 = 0.5;

/// The step is halved where the code sees a jump, down to this (deg): a real snap stays a
/// jump at any step; a steep but smooth change does not.
const FINEST_STEP_DEG: f64 = 1.25;

/// A jump of a moment arm between two angles at the finest step.
struct Jump {
    from_deg: f64,
    to_deg: f64,
    change_mm: f64,
}

/// The sweep of one muscle about one joint, refined where neighbouring angles differ by more
/// than `jump_bound`.
struct Refined {
    /// The points, in increasing angle.
    points: Vec<ArmPoint>,
    /// The jumps left at the finest step.
    jumps: Vec<Jump>,
}

fn refined_sweep(model: &Model, muscle: &str, sweep: Sweep, rate: f64) -> Refined {
    let n = (sweep.max_deg / STEP_DEG).round() as usize;
    let mut points: Vec<ArmPoint> = (0..=n)
        .map(|k| arm_and_delivery(model, muscle, sweep, k as f64 * STEP_DEG))
        .collect();
    let mut jumps = Vec::new();
    let mut k = 0;
    while k + 1 < points.len() {
        let (
            ArmPoint {
                deg: a, arm: ra, ..
            },
            ArmPoint {
                deg: b, arm: rb, ..
            },
        ) = (points[k], points[k + 1]);
        if (rb - ra).abs() <= jump_bound(rate, (b - a).to_radians()) {
            k += 1;
        } else if b - a > FINEST_STEP_DEG {
            let m = 0.5 * (a + b);
            points.insert(k + 1, arm_and_delivery(model, muscle, sweep, m));
        } else {
            jumps.push(Jump {
                from_deg: a,
                to_deg: b,
                change_mm: rb - ra,
            });
            k += 1;
        }
    }
    Refined { points, jumps }
}

/// Every muscle's moment arm over the sweeps, continuous, and within the finger's reach times
/// the delivery (see [`reach`]).
fn check_moment_arms(path: &str) {
    let model = load(path);
    let name = &model.file.name;
    let mut failures = Vec::new();
    for sweep in SWEEPS {
        let r = reach(&model, sweep.joint);
        let rate = r.palmar.max(r.dorsal);
        for muscle in MUSCLES {
            let refined = refined_sweep(&model, muscle, sweep, rate);
            for j in refined.jumps {
                failures.push(format!(
                    "{name}: {muscle} about {}: the moment arm jumps by {:+.2} mm between {} and {} deg",
                    sweep.joint, j.change_mm, j.from_deg, j.to_deg
                ));
            }
            for ArmPoint { deg, arm, delivery } in refined.points {
                let (dorsal, palmar) = (r.dorsal * delivery, r.palmar * delivery);
                if !(-dorsal..=palmar).contains(&arm) {
                    failures.push(format!(
                        "{name}: {muscle} about {} at {deg} deg: moment arm {arm:.2} mm, outside the finger ({:.2} dorsal to {:.2} palmar) times the delivery {delivery:.3}",
                        sweep.joint, r.dorsal, r.palmar
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn full_model_moment_arms_are_continuous_and_inside_the_finger() {
    check_moment_arms(FULL);
}

#[test]
fn trivial_model_moment_arms_are_continuous_and_inside_the_finger() {
    check_moment_arms(TRIVIAL);
}

// ------------------------------------------------------------------------------------------
// The intrinsics' MCP moment arms in the two models.
// ------------------------------------------------------------------------------------------

/// How far the two models' intrinsic MCP moment arms may differ (mm). Their paths over the
/// MCP are the same structures (pulleys a and f, the bones), so the arms would be equal but
/// for what only the full model has: the hood's oblique fibres and the interosseous medial
/// fibres hold the lateral band nearer the P1 shaft than it hangs from pulley a in the
/// trivial model (at mid-flexion 1.0 mm from the shaft against 3.8 mm, UI alone:
/// `lateral_bands_stay_beside_the_proximal_phalanx`), and the line of action across the MCP
/// moves with it, by up to 1.7 mm where the interosseous tendon is off pulley a (MCP 20-80
/// deg). The bound allows that, not more: before, the arms differed by up to 25 mm.
const MODELS_AGREE_MM: f64 = 2.0;

/// The intrinsics' MCP moment arms agree between the models at every MCP angle of the sweep.
/// (Whether they agree with cadavers is An et al. 1983's to say, whose bands
/// experiments/validation/an1983_moment_arms.json gives: crates/anatomy/tests/anatomy/
/// evidence.rs checks both models against them. The ranges this test used to hold them in,
/// 2-10 and 5-15 mm, were recalled from memory.)
#[test]
fn intrinsic_mcp_moment_arms_agree_between_the_models() {
    let full = load(FULL);
    let trivial = load(TRIVIAL);
    let sweep = SWEEPS[0];
    let mut failures = Vec::new();
    for muscle in INTRINSICS {
        for k in 0..=(sweep.max_deg / STEP_DEG).round() as usize {
            let deg = k as f64 * STEP_DEG;
            let f = moment_arm(&full, muscle, sweep, deg);
            let t = moment_arm(&trivial, muscle, sweep, deg);
            if (f - t).abs() > MODELS_AGREE_MM {
                failures.push(format!(
                    "{muscle} at MCP {deg} deg: full {f:.2} mm, trivial {t:.2} mm"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ------------------------------------------------------------------------------------------
// The lateral bands beside the proximal phalanx.
// ------------------------------------------------------------------------------------------

/// How far from the proximal phalanx's shaft a loaded lateral band may lie over it (mm):
/// within the finger, whose palmar side the flexor sheath marks, pulley c's palmar surface
/// 8 + 2 = 10 mm from P1's axis, 6 mm from the shaft of radius 4. (Before, the trivial
/// model's bands ran up to 8 mm palmar of the shaft.)
fn band_limit(model: &Model) -> f64 {
    let c = model
        .skeleton
        .pulleys
        .iter()
        .find(|p| p.name == "c")
        .expect("pulley c");
    -c.center[1] + c.radius - model.skeleton.proximal.radius
}

/// The part of P1 the check covers (mm from the MCP centre along P1): from the P1 base,
/// where the band leaves the interosseous tendon (E, 8 mm), to the P1 neck, where the PIP
/// head begins (44.6 - 5.4 mm).
const OVER_P1: (f64, f64) = (8.0, 39.2);

/// The study's loads, and each intrinsic muscle alone.
fn band_cases() -> Vec<Loads> {
    let mut cases: Vec<Loads> = [2.9, 5.9]
        .iter()
        .map(|&f| {
            ["EDC", "UI", "RI", "LU"]
                .iter()
                .map(|m| (m.to_string(), f))
                .collect()
        })
        .collect();
    cases.extend(INTRINSICS.iter().map(|m| alone(m)));
    cases
}

#[test]
fn lateral_bands_stay_beside_the_proximal_phalanx() {
    let mut failures = Vec::new();
    for (path, name) in MODELS {
        let model = load(path);
        let limit = band_limit(&model);
        let r1 = model.skeleton.proximal.radius;
        for (posture_name, a) in POSTURES {
            let posture = Posture::new(a[0], a[1], a[2]);
            let pose = SkeletonPose::new(&model.skeleton, posture);
            for loads in band_cases() {
                let (scene, eq) = solved(&model, posture, &loads);
                let mut worst = (0.0_f64, String::new());
                for (e, &t) in scene.elements.iter().zip(&eq.readout.tensions) {
                    let band = e.string.as_deref().unwrap_or("");
                    if !band.ends_with("_lateral_band") || t < 1e-3 {
                        continue;
                    }
                    for i in [e.a, e.b] {
                        let q = pose
                            .pose(Body::Proximal)
                            .inverse_transform_point(&eq.positions[i]);
                        if !(OVER_P1.0..=OVER_P1.1).contains(&q.x) {
                            continue;
                        }
                        let off = q.y.hypot(q.z) - r1;
                        if off > worst.0 {
                            worst = (off, format!("{} ({band})", scene.nodes[i].name));
                        }
                    }
                }
                if worst.0 > limit {
                    failures.push(format!(
                        "{name} at {posture_name} under {loads:?}: {} is {:.2} mm from the P1 shaft (limit {limit} mm)",
                        worst.1, worst.0
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ------------------------------------------------------------------------------------------
// No restraint takes an intrinsic muscle's force along its path.
// ------------------------------------------------------------------------------------------

/// The strings an intrinsic muscle's force follows to the terminal tendon's insertion.
fn path_strings(muscle: &str) -> [&'static str; 3] {
    match muscle {
        "UI" => [
            "ulnar_interosseous_tendon",
            "ulnar_lateral_band",
            "terminal_tendon",
        ],
        "RI" => [
            "radial_interosseous_tendon",
            "radial_lateral_band",
            "terminal_tendon",
        ],
        _ => ["lumbrical_tendon", "radial_lateral_band", "terminal_tendon"],
    }
}

/// The muscle's path, from its node to the terminal tendon's insertion along `path_strings`:
/// nodes in order and the element between each pair.
fn muscle_path(scene: &Scene, muscle: &str) -> (Vec<usize>, Vec<usize>) {
    let strings = path_strings(muscle);
    let mut next: HashMap<usize, Vec<(usize, usize)>> = HashMap::new();
    for (k, e) in scene.elements.iter().enumerate() {
        if strings.contains(&e.string.as_deref().unwrap_or("")) {
            next.entry(e.a).or_default().push((e.b, k));
            next.entry(e.b).or_default().push((e.a, k));
        }
    }
    let start = scene
        .loads
        .iter()
        .find(|l| l.muscle == muscle)
        .expect("the muscle")
        .node;
    let end = scene
        .nodes
        .iter()
        .position(|n| n.name == "terminal_tendon.ins")
        .expect("the terminal tendon's insertion");
    let mut came: HashMap<usize, (usize, usize)> = HashMap::new();
    let mut queue = VecDeque::from([start]);
    let mut seen = HashSet::from([start]);
    while let Some(i) = queue.pop_front() {
        for &(j, k) in next.get(&i).into_iter().flatten() {
            if seen.insert(j) {
                came.insert(j, (i, k));
                queue.push_back(j);
            }
        }
    }
    let (mut nodes, mut elements) = (vec![end], Vec::new());
    while let Some(&(i, k)) = came.get(nodes.last().expect("a node")) {
        nodes.push(i);
        elements.push(k);
    }
    assert_eq!(
        nodes.last(),
        Some(&start),
        "{muscle}: no path to the insertion"
    );
    nodes.reverse();
    elements.reverse();
    (nodes, elements)
}

/// What changes the tension along a muscle's path, by source (N, summed over the path's
/// nodes, each node's share taken positive): along a frictionless string the tension changes
/// only where another force has a component along it; at node i, with u and v the unit
/// vectors toward its neighbours on the path and f another force on it, that force changes
/// the tension by -2 f . w / |v - u|, w = (v - u) / |v - u| (the identity of
/// `anatomical_models.rs`, `check_medial_tendon_carries_the_edc`). Sources: each restraint
/// structure, each pulley, the bones together, and each other string.
fn tension_changes(scene: &Scene, eq: &Equilibrium, muscle: &str) -> HashMap<String, f64> {
    let (nodes, elements) = muscle_path(scene, muscle);
    let on_path: HashSet<usize> = elements.iter().copied().collect();
    let t = &eq.readout.tensions;
    let mut out: HashMap<String, f64> = HashMap::new();
    for k in 1..nodes.len() - 1 {
        let i = nodes[k];
        let x = eq.positions[i];
        let u = (eq.positions[nodes[k - 1]] - x).normalize();
        let v = (eq.positions[nodes[k + 1]] - x).normalize();
        let vu = (v - u).norm();
        let w = (v - u) / vu;
        let mut add = |source: String, f: Vector3<f64>| {
            *out.entry(source).or_default() += (2.0 * f.dot(&w) / vu).abs();
        };
        for (&[n, o], f) in scene.contacts.iter().zip(&eq.readout.contact_forces) {
            if n == i && f.norm() > 0.0 {
                let name = &scene.obstacles[o].name;
                let source = if name.starts_with("pulley_") {
                    name.clone()
                } else {
                    "bones".to_string()
                };
                add(source, *f);
            }
        }
        for (j, e) in scene.elements.iter().enumerate() {
            if on_path.contains(&j) || (e.a != i && e.b != i) || t[j] <= 0.0 {
                continue;
            }
            let other = if e.a == i { e.b } else { e.a };
            add(
                e.structure.clone(),
                (eq.positions[other] - x).normalize() * t[j],
            );
        }
    }
    out
}

/// The restraints (elements to far anchors, `data/models/README.md`): none may take an
/// intrinsic muscle's force along its path. The transverse retinacular ligament is not one
/// since the anatomy's revision against the cadaver experiments: it is a ligament from the
/// lateral band to the flexor sheath on P2's volar plate, and in flexion it takes part of
/// the band's pull by design (it pulls the bands volarly over the PIP, Wheeless
/// [SECONDARY]; taut in flexion,
/// experiments/validation/colzani2016_retinacular_ligaments.json and
/// crates/anatomy/tests/anatomy/ligaments.rs), like the triangular ligament, which was
/// never in this list.
const RESTRAINTS: [&str; 3] = ["sagittal_band", "midline_restraint", "flexor_sheath"];

/// The most a restraint may change the tension along an intrinsic muscle's path, as a
/// fraction of the muscle's force. A restraint of a band that glides along its course takes
/// nothing along it; what it does take is the share of its lateral pull that falls along a
/// band crossing its line obliquely: the midline restraint at the start of the terminal
/// tendon, where a lateral band arrives from its side (up to 3.1 % measured). (Tenodesis,
/// what this guards against, showed as whole multiples of the load: a 7 N terminal tendon
/// under one 2.9 N muscle.)
const RESTRAINT_FRACTION: f64 = 0.05;

/// The most pulleys a and f may change it. They are frictionless, but a node of a wrapped
/// string is pushed along the pulley's normal, not along the bisector of its two elements;
/// where the string meets and where it leaves the pulley that changes the tension by about
/// T h^2 / (4 r^2): with h = 0.5 mm elements on pulleys of r = 3 mm, 0.7 % at each edge
/// (0.6 % measured over a whole wrap).
const PULLEY_FRACTION: f64 = 0.02;

#[test]
fn no_restraint_takes_an_intrinsic_muscles_force_along_its_path() {
    let mut failures = Vec::new();
    for (path, name) in MODELS {
        let model = load(path);
        for (posture_name, a) in POSTURES {
            for muscle in INTRINSICS {
                let (scene, eq) = solved(&model, Posture::new(a[0], a[1], a[2]), &alone(muscle));
                for (source, change) in tension_changes(&scene, &eq, muscle) {
                    let limit = if RESTRAINTS.contains(&source.as_str()) {
                        RESTRAINT_FRACTION
                    } else if source == "pulley_a" || source == "pulley_f" {
                        PULLEY_FRACTION
                    } else {
                        continue;
                    };
                    if change > limit * FORCE {
                        failures.push(format!(
                            "{name} at {posture_name}, {muscle} alone: {source} changes the tension along its path by {change:.3} N"
                        ));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ------------------------------------------------------------------------------------------
// The moment-arm points that did not converge once.
// ------------------------------------------------------------------------------------------

/// `cargo xtask moment-arms` once failed on two points of the full model's DIP sweep: UI
/// alone at DIP 80 deg and RI alone at DIP 50 deg (an equilibrium and its +-0.5 deg
/// neighbours, solved warm). Both converge now, in both models, and there the torque equals
/// minus the derivative of the equilibrium energy over the force (the envelope theorem,
/// `moment_arm.rs`) to within the central difference's error and the solver's 1e-6 N
/// tolerance, far below `ENVELOPE_MM`.
const ENVELOPE_MM: f64 = 0.01;

#[test]
fn the_moment_arm_points_that_did_not_converge_converge() {
    for (path, _) in MODELS {
        let model = load(path);
        for (muscle, dip) in [("UI", 80.0), ("RI", 50.0)] {
            let posture = Posture::new(BASE[0], BASE[1], dip);
            let arms = moment_arms(
                &model,
                posture,
                muscle,
                FORCE,
                &extensor_model::skeleton::Joint::FLEXION,
                0.5,
                &SolverOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{}: {muscle} at DIP {dip}: {e}", model.file.name));
            for a in arms {
                assert!(
                    (a.by_torque_mm - a.by_energy_mm).abs() < ENVELOPE_MM,
                    "{}: {muscle} at DIP {dip} about {}: torque {:.4} mm, energy {:.4} mm",
                    model.file.name,
                    a.joint,
                    a.by_torque_mm,
                    a.by_energy_mm
                );
            }
        }
    }
}
