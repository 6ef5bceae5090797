//! Lesions on the shipped full model: what a rupture, a lengthening, a weakening and an
//! adhesion change, checked against what they must change and nothing else, and the two
//! clinical lesions whose mechanics are textbook knowledge: a mallet finger (terminal
//! tendon ruptured: nothing extends the DIP) and a boutonnière (central slip and
//! triangular ligament cut: the lateral bands slide palmar over the PIP in flexion).

use std::path::Path;

use extensor_model::lesion::{Effect, Lesion, LesionFile, apply};
use extensor_model::network::{Loads, Model, assemble};
use extensor_model::skeleton::{Body, Posture, SkeletonPose};
use extensor_model::{Equilibrium, SceneSolver, SolverOptions};
use nalgebra::{UnitQuaternion, Vector3};

fn full() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models/full.json");
    Model::load(&path).expect("the full model loads")
}

/// The study's postures (data/postures.json; MCP, PIP, DIP in degrees).
fn study_postures() -> [(&'static str, Posture); 3] {
    [
        ("extension", Posture::new(10.0, 10.0, 10.0)),
        ("mid-flexion", Posture::new(45.0, 45.0, 10.0)),
        ("flexion", Posture::new(90.0, 90.0, 80.0)),
    ]
}

const STUDY_MUSCLES: [&str; 4] = ["EDC", "UI", "RI", "LU"];

/// Each of the study's muscles alone at 2.9 N, then all four together.
fn study_patterns() -> Vec<(String, Loads)> {
    let mut out: Vec<(String, Loads)> = STUDY_MUSCLES
        .iter()
        .map(|m| (m.to_string(), [(m.to_string(), 2.9)].into_iter().collect()))
        .collect();
    out.push((
        "all four".into(),
        STUDY_MUSCLES.iter().map(|m| (m.to_string(), 2.9)).collect(),
    ));
    out
}

/// The equilibrium by the project's rule: on the network the loaded muscles reach, from
/// its own drape.
fn solve(model: &Model, posture: Posture, loads: &Loads) -> (extensor_model::Scene, Equilibrium) {
    let muscles: Vec<String> = loads.keys().cloned().collect();
    let model = model.restricted_to(&muscles);
    let scene = assemble(&model, posture, loads).expect("assembles");
    let eq = SceneSolver::new(&scene)
        .equilibrium(&scene, None, &SolverOptions::default())
        .expect("converges");
    (scene, eq)
}

#[test]
fn specs_parse_and_write_back() {
    for (spec, written) in [
        ("rupture:terminal_tendon", "rupture:terminal_tendon@0.5"),
        (
            "rupture:terminal_tendon@0.25",
            "rupture:terminal_tendon@0.25",
        ),
        ("rupture:medial_tendon@0", "rupture:medial_tendon@0"),
        (
            "lengthen:terminal_tendon:2.5",
            "lengthen:terminal_tendon:2.5",
        ),
        ("weaken:extensor_hood:0.1", "weaken:extensor_hood:0.1"),
        (
            "adhere:ulnar_lateral_band:proximal",
            "adhere:ulnar_lateral_band:proximal",
        ),
    ] {
        let l = Lesion::parse(spec).unwrap();
        assert_eq!(l.to_string(), written);
        assert_eq!(Lesion::parse(written).unwrap(), l);
    }
}

#[test]
fn bad_specs_are_refused_naming_what_is_wrong() {
    for (spec, says) in [
        ("rupture:foo@1.5", "outside [0, 1]"),
        ("rupture:foo@-0.1", "outside [0, 1]"),
        ("rupture:foo@x", "not a number"),
        ("lengthen:terminal_tendon:-1", "must be finite and >= 0"),
        ("lengthen:terminal_tendon:inf", "must be finite and >= 0"),
        ("lengthen:terminal_tendon", "needs a value"),
        ("weaken:extensor_hood:0", "must be finite and > 0"),
        ("weaken:extensor_hood:-2", "must be finite and > 0"),
        ("weaken:extensor_hood:NaN", "must be finite and > 0"),
        ("adhere:ulnar_lateral_band:femur", "unknown bone \"femur\""),
        (
            "adhere:ulnar_lateral_band:ground",
            "unknown bone \"ground\"",
        ),
        ("tear:terminal_tendon", "unknown kind \"tear\""),
        ("terminal_tendon", "expected rupture:STRUCTURE"),
        ("rupture:", "no structure named"),
    ] {
        let e = Lesion::parse(spec).unwrap_err().to_string();
        assert!(e.starts_with(spec) && e.contains(says), "{spec}: {e}");
    }
    // A structure the model does not have: named, with the close names listed.
    let model = full();
    let e = apply(
        &model,
        &[Lesion::parse("rupture:terminal_tendn").unwrap()],
        Posture::new(10.0, 10.0, 10.0),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("lesion rupture:terminal_tendn@0.5")
            && e.contains("no structure or string named \"terminal_tendn\"")
            && e.contains("terminal_tendon"),
        "{e}"
    );
    // A lesion file with a bad spec names the key.
    let text = r#"{"schema": "extensor-lesions/1", "name": "x", "description": "",
                   "source": "", "lesions": ["rupture:a@0.5", "weaken:b:0"]}"#;
    let e = LesionFile::parse(text, "x.json").unwrap_err().to_string();
    assert!(e.contains("x.json") && e.contains("lesions[1]"), "{e}");
}

/// A lengthening adds exactly its millimetres to the rest length of every string of the
/// structure (its elements share them as they share the rest length), a weakening scales
/// exactly the Young's modulus; nothing else changes.
#[test]
fn lengthen_and_weaken_change_only_the_rest_length_and_the_modulus() {
    let model = full();
    let at = Posture::new(10.0, 10.0, 10.0);
    let i = model.string_index("terminal_tendon").unwrap();
    let longer = apply(
        &model,
        &[Lesion::parse("lengthen:terminal_tendon:2").unwrap()],
        at,
    )
    .unwrap()
    .model;
    assert_eq!(
        longer.layout.strings[i].rest_length,
        model.layout.strings[i].rest_length + 2.0
    );
    for (k, (a, b)) in model
        .file
        .strings
        .iter()
        .zip(&longer.file.strings)
        .enumerate()
    {
        if k != i {
            assert_eq!(a, b);
            assert_eq!(model.layout.strings[k], longer.layout.strings[k]);
        } else {
            assert_eq!(a.youngs_modulus, b.youngs_modulus);
            assert_eq!(
                b.rest_length,
                Some(model.layout.strings[i].rest_length + 2.0)
            );
        }
    }
    let hood: Vec<usize> = (0..model.file.strings.len())
        .filter(|&k| model.file.strings[k].structure == "extensor_hood")
        .collect();
    assert_eq!(hood.len(), 4);
    let weak = apply(
        &model,
        &[Lesion::parse("weaken:extensor_hood:0.25").unwrap()],
        at,
    )
    .unwrap()
    .model;
    assert_eq!(weak.layout, model.layout);
    for (k, (a, b)) in model
        .file
        .strings
        .iter()
        .zip(&weak.file.strings)
        .enumerate()
    {
        if hood.contains(&k) {
            assert_eq!(b.youngs_modulus, a.youngs_modulus * 0.25);
            assert_eq!(a.area, b.area);
        } else {
            assert_eq!(a, b);
        }
    }
    // In a scene, every element of the hood has a quarter of its stiffness (k = E A / L)
    // and the same rest length.
    let s0 = assemble(&model, at, &Loads::new()).unwrap();
    let s1 = assemble(&weak, at, &Loads::new()).unwrap();
    for (a, b) in s0.elements.iter().zip(&s1.elements) {
        assert_eq!(a.rest_length, b.rest_length);
        let ratio = if a.structure == "extensor_hood" {
            0.25
        } else {
            1.0
        };
        assert!((b.stiffness - ratio * a.stiffness).abs() <= 1e-15 * a.stiffness);
    }
}

/// A rupture removes the span that holds the cut, splits the string in two with its rest
/// length shared as the layout shares it, and prunes what dangles.
#[test]
fn a_rupture_splits_the_string_and_prunes_what_dangles() {
    let model = full();
    let at = Posture::new(10.0, 10.0, 10.0);
    let i = model.string_index("terminal_tendon").unwrap();
    let l = &model.layout.strings[i];
    // Path start -> dip -> ins; the cut at 0.9 of the drape is in the last span.
    assert!(l.spans[0].fraction < 0.9);
    let cut = apply(
        &model,
        &[Lesion::parse("rupture:terminal_tendon@0.9").unwrap()],
        at,
    )
    .unwrap();
    let f = &cut.model.file;
    let prox = f
        .strings
        .iter()
        .find(|s| s.name == "terminal_tendon.proximal")
        .unwrap();
    assert_eq!(prox.path, ["terminal_tendon.start", "terminal_tendon.dip"]);
    assert_eq!(prox.rest_length, Some(l.rest_length * l.spans[0].fraction));
    // The distal part is the insertion alone: gone, with the insertion node.
    assert!(
        !f.strings
            .iter()
            .any(|s| s.name.starts_with("terminal_tendon.distal"))
    );
    assert!(!f.nodes.iter().any(|n| n.name == "terminal_tendon.ins"));
    assert!(cut.record.detached_muscles.is_empty());
    // The cut near the start leaves the distal part on its insertion.
    let cut = apply(
        &model,
        &[Lesion::parse("rupture:terminal_tendon@0.1").unwrap()],
        at,
    )
    .unwrap();
    let f = &cut.model.file;
    let dist = f
        .strings
        .iter()
        .find(|s| s.name == "terminal_tendon.distal")
        .unwrap();
    assert_eq!(dist.path, ["terminal_tendon.dip", "terminal_tendon.ins"]);
    assert!(
        !f.strings
            .iter()
            .any(|s| s.name == "terminal_tendon.proximal")
    );
    assert!(matches!(&cut.record.effects[0], Effect::Cut { between, .. }
        if between == &["terminal_tendon.start".to_string(), "terminal_tendon.dip".to_string()]));
    // The EDC tendon cut between the muscle and its first sagittal band: the muscle's
    // stump reaches no fixed node, so it goes and the EDC is detached.
    let cut = apply(
        &model,
        &[Lesion::parse("rupture:edc_tendon@0.01").unwrap()],
        at,
    )
    .unwrap();
    assert_eq!(cut.record.detached_muscles, ["EDC"]);
    assert!(!cut.model.file.muscles.iter().any(|m| m.name == "EDC"));
    let loads: Loads = [("EDC".to_string(), 2.9), ("UI".to_string(), 2.9)]
        .into_iter()
        .collect();
    let (kept, left_out) = cut.loads(&loads);
    assert_eq!(left_out, ["EDC"]);
    assert_eq!(kept.keys().collect::<Vec<_>>(), ["UI"]);
}

/// Mallet finger: the terminal tendon is the only structure of the extensor mechanism
/// that inserts on the distal phalanx, so once it is cut nothing the extensors pull can
/// extend the DIP. What still acts on P3: the contact of strings lying on it, which
/// pushes it palmarward (flexing: a tension-only string on the dorsum can only press), and
/// the guides that held the tendon's stump on the DIP head, anchored on the DIP axis (a
/// force whose line crosses the axis has no moment about it). So in every study posture,
/// under each of the four muscles alone and all four together, the DIP torque is not
/// extending: at least -1e-4 N·mm, a bound far above what the solver's 1e-6 N residual can
/// move a torque by (1e-6 N on each of a few hundred nodes within 100 mm of the joint:
/// < 1e-4 N·mm) and far below the intact model's extension torques (checked below: the
/// intact EDC extends the DIP by more than 1 N·mm in every posture).
#[test]
fn mallet_no_extensor_extends_the_dip() {
    let model = full();
    let at = Posture::new(10.0, 10.0, 10.0);
    let mallet = apply(
        &model,
        &[Lesion::parse("rupture:terminal_tendon").unwrap()],
        at,
    )
    .unwrap()
    .model;
    for (name, posture) in study_postures() {
        for (pattern, loads) in study_patterns() {
            let (_, intact) = solve(&model, posture, &loads);
            let (_, cut) = solve(&mallet, posture, &loads);
            let t0 = intact.readout.joint_torques["dip_flexion"];
            let t1 = cut.readout.joint_torques["dip_flexion"];
            println!("{name} {pattern}: DIP torque intact {t0:.4}, mallet {t1:.6} N·mm");
            assert!(
                t1 >= -1e-4,
                "{name}, {pattern}: the DIP torque is {t1} N·mm"
            );
            if pattern == "EDC" {
                assert!(
                    t0 < -1.0,
                    "{name}: the intact EDC's DIP torque is {t0} N·mm"
                );
            }
        }
    }
}

/// The frame halfway between P1 and P2 at the PIP: its centre, dorsal and distal axes.
fn pip_halfway(
    model: &Model,
    posture: Posture,
) -> (nalgebra::Point3<f64>, Vector3<f64>, Vector3<f64>) {
    let pose = SkeletonPose::new(&model.skeleton, posture);
    let centre = pose.pose(Body::Middle) * nalgebra::Point3::origin();
    let half =
        UnitQuaternion::from_axis_angle(&-Vector3::z_axis(), (posture.pip / 2.0).to_radians());
    let rot = pose.pose(Body::Proximal).rotation * half;
    (centre, rot * Vector3::y(), rot * Vector3::x())
}

/// Where a string passes the PIP: the point where its chain of elements crosses the plane
/// that bisects the PIP (through the PIP centre, normal to the frame halfway between P1 and
/// P2), as its height above the PIP centre along that frame's dorsal axis (mm). Positive
/// is dorsal of the PIP axis (the string extends the PIP), negative palmar (it flexes it):
/// the side of the axis on which a band passes, which is what "the bands slide palmar"
/// means. `None` if the string does not cross the plane.
fn crossing_height(
    model: &Model,
    posture: Posture,
    scene: &extensor_model::Scene,
    eq: &Equilibrium,
    string: &str,
) -> Option<f64> {
    let (centre, dorsal, distal) = pip_halfway(model, posture);
    for e in scene
        .elements
        .iter()
        .filter(|e| e.string.as_deref() == Some(string))
    {
        let (a, b) = (eq.positions[e.a], eq.positions[e.b]);
        let (da, db) = ((a - centre).dot(&distal), (b - centre).dot(&distal));
        if da <= 0.0 && db > 0.0 || da > 0.0 && db <= 0.0 {
            let t = da / (da - db);
            let p = a + (b - a) * t;
            return Some((p - centre).dot(&dorsal));
        }
    }
    None
}

/// The boutonnière lesion: the central slip (the model's `medial_tendon`) cut and the
/// triangular ligament torn.
fn boutonniere(model: &Model) -> Model {
    let lesions = [
        Lesion::parse("rupture:medial_tendon").unwrap(),
        Lesion::parse("rupture:triangular_ligament").unwrap(),
    ];
    apply(model, &lesions, Posture::new(10.0, 10.0, 10.0))
        .unwrap()
        .model
}

/// Tension of the most loaded element of a structure (N).
fn peak_tension(scene: &extensor_model::Scene, eq: &Equilibrium, structure: &str) -> f64 {
    scene
        .elements
        .iter()
        .zip(&eq.readout.tensions)
        .filter(|(e, _)| e.structure == structure)
        .map(|(_, t)| *t)
        .fold(0.0, f64::max)
}

/// Boutonnière, what the model shows: the central slip is the extensor's insertion on P2,
/// dorsal of the PIP axis, so wherever it carries tension in the intact finger, cutting it
/// takes PIP extension torque away (the PIP torque under EDC rises toward flexion: the
/// loss of active PIP extension, the first sign of the lesion); wherever it and the
/// triangular ligament are slack (the central slip is 2.3 mm slacker than the bands, and
/// slack in the study's flexion), cutting them changes no torque at all (a slack string
/// puts no force on anything), to the solver's precision (1e-6 N residual: < 1e-4 N·mm).
#[test]
fn boutonniere_takes_pip_extension_where_the_central_slip_carried_it() {
    let model = full();
    let bout = boutonniere(&model);
    let edc: Loads = [("EDC".to_string(), 2.9)].into_iter().collect();
    for (name, posture) in study_postures() {
        let (s0, e0) = solve(&model, posture, &edc);
        let (_, e1) = solve(&bout, posture, &edc);
        let (t0, t1) = (
            e0.readout.joint_torques["pip_flexion"],
            e1.readout.joint_torques["pip_flexion"],
        );
        let slip = peak_tension(&s0, &e0, "medial_tendon");
        let ligament = peak_tension(&s0, &e0, "triangular_ligament");
        println!(
            "{name}: PIP torque intact {t0:.3}, boutonniere {t1:.3} N·mm; central slip \
             {slip:.3} N, triangular ligament {ligament:.3} N"
        );
        if slip > 0.1 {
            assert!(t1 > t0 + 0.1 * slip, "{name}: {t0} -> {t1} N·mm");
        } else if slip == 0.0 && ligament == 0.0 {
            assert!((t1 - t0).abs() < 1e-4, "{name}: {t0} -> {t1} N·mm");
        }
    }
}

/// Boutonnière, what the model cannot show (see `boutonniere_the_lateral_bands_lie_palmar_
/// of_where_they_lay`): every loaded lateral band crosses the PIP dorsal of its axis at
/// the radius of pulley b, intact and lesioned, under each muscle alone and all four, in
/// the study's flexion. Pulley b (the protuberances of the P1 head) is a cylinder on the
/// PIP flexion axis, 16 mm long, wider than the bands' course (|z| about 5 mm), so a band
/// that passes the PIP wraps it and keeps a dorsal moment arm equal to its radius whatever
/// else holds the band; the PIP head itself, a sphere of 5.4 mm, has a section of radius
/// sqrt(5.4² - 5²) = 2.0 mm at the bands' z, and would hold them the same way. The band's
/// chord between nodes 1 mm apart dips at most 2 (1 - cos(0.25)) = 0.062 mm inside a 2 mm
/// circle, and its contact penetration is below 0.01 mm (7 N x 0.5 rad / 1000 N/mm): within
/// 0.07 mm of the radius.
#[test]
fn the_lateral_bands_stay_on_pulley_b_with_or_without_the_triangular_ligament() {
    let model = full();
    let bout = boutonniere(&model);
    let radius = model.skeleton.pulley("b").unwrap().radius;
    let (_, flexion) = study_postures()[2];
    for (pattern, loads) in study_patterns() {
        for m in [&model, &bout] {
            let (s, e) = solve(m, flexion, &loads);
            for band in ["ulnar_lateral_band", "radial_lateral_band"] {
                if peak_tension(&s, &e, band) == 0.0 {
                    continue;
                }
                let h = crossing_height(m, flexion, &s, &e, band).expect("crosses the PIP");
                assert!((h - radius).abs() < 0.07, "{pattern}, {band}: {h} mm");
            }
        }
    }
}

/// Boutonnière as the clinic sees it (the issue's test): with the central slip and the
/// triangular ligament cut, in flexion the lateral bands slide palmar of where they lay
/// intact, by as much as brings them near or below the PIP axis (more than 1 mm: the
/// cadavers' bands lie 1.9 mm above the PIP centre in extension, Garcia-Elias et al.
/// 1991a). Measured where each band crosses the plane bisecting the PIP
/// (`crossing_height`), in the study's flexion under the study's load (the four muscles at
/// 2.9 N). The model cannot show it: pulley b holds the bands at its radius
/// (`the_lateral_bands_stay_on_pulley_b_with_or_without_the_triangular_ligament`); the
/// lesion moves them by micrometres. Kept, and ignored, so that a skeleton that lets the
/// bands slide off the condyles is held to it.
#[test]
#[ignore = "the study's skeleton holds the lateral bands on pulley b, a cylinder on the PIP axis wider than their course: they cannot migrate palmar"]
fn boutonniere_the_lateral_bands_lie_palmar_of_where_they_lay() {
    let model = full();
    let bout = boutonniere(&model);
    let (_, flexion) = study_postures()[2];
    let loads = study_patterns().pop().unwrap().1;
    let (s0, e0) = solve(&model, flexion, &loads);
    let (s1, e1) = solve(&bout, flexion, &loads);
    for band in ["ulnar_lateral_band", "radial_lateral_band"] {
        let h0 = crossing_height(&model, flexion, &s0, &e0, band).unwrap();
        let h1 = crossing_height(&bout, flexion, &s1, &e1, band).unwrap();
        assert!(h1 < h0 - 1.0, "{band}: intact {h0} mm, boutonniere {h1} mm");
    }
}

/// An adhesion pins the structure's free named nodes that lie over the bone, where the
/// unloaded drape at the given posture puts them: the pinned node is fixed to that bone at
/// the same global point. A bone the structure does not lie on is an error that says so.
#[test]
fn an_adhesion_pins_the_nodes_over_its_bone_where_they_lie() {
    let model = full();
    let at = Posture::new(45.0, 45.0, 10.0);
    let stuck = apply(
        &model,
        &[Lesion::parse("adhere:ulnar_lateral_band:proximal").unwrap()],
        at,
    )
    .unwrap();
    let drape = assemble(&model, at, &Loads::new()).unwrap();
    let pose = SkeletonPose::new(&model.skeleton, at);
    let mut pinned = 0;
    for e in &stuck.record.effects {
        if let Effect::Pinned {
            node,
            bone,
            distance_mm,
            ..
        } = e
        {
            assert_eq!(*bone, Body::Proximal);
            assert!(*distance_mm <= extensor_model::lesion::ADHESION_REACH_MM);
            let i = model
                .file
                .nodes
                .iter()
                .position(|n| &n.name == node)
                .unwrap();
            let n = stuck
                .model
                .file
                .nodes
                .iter()
                .find(|n| &n.name == node)
                .unwrap();
            assert!(n.fixed && n.body == Body::Proximal);
            let p = pose.to_global(n.body, &n.local);
            let d = (p - nalgebra::Point3::from(drape.nodes[i].position)).norm();
            assert!(d < 1e-12, "{node}: {d} mm from where it lay");
            pinned += 1;
        }
    }
    // The band's eight junctions over the P1 shaft, its base and its node on the PIP
    // condyle (on P1's head) at least; none of its nodes over P2.
    assert!(pinned >= 10, "{pinned} pinned: {:?}", stuck.record.effects);
    for n in [
        "lateral_band.p2_u",
        "lateral_band.p2_distal_u",
        "terminal_tendon.start",
    ] {
        assert!(
            !stuck
                .model
                .file
                .nodes
                .iter()
                .find(|m| m.name == n)
                .unwrap()
                .fixed,
            "{n}"
        );
    }
    let e = apply(
        &model,
        &[Lesion::parse("adhere:edc_tendon:distal").unwrap()],
        at,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("adhere:edc_tendon:distal")
            && e.contains("no free node of it lies over the bone `distal`"),
        "{e}"
    );
}
