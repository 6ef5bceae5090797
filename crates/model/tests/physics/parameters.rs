//! Parameter files on the real models: the layout (element counts, rest lengths) is fixed by
//! the model, a patched scene equals an assembled one, attachments follow a bone whose
//! dimensions change, and geometry no finger has is refused before any solve.

use std::path::Path;

use extensor_model::network::{
    BoneParams, Loads, Model, Params, PulleyParams, ScenePatch, StringParams, assemble,
};
use extensor_model::skeleton::{Body, Posture};

fn model(name: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    Model::load(&dir.join(format!("{name}.json"))).unwrap()
}

fn params() -> Params {
    Params::none()
}

fn loads() -> Loads {
    ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|m| (m.to_string(), 2.9))
        .collect()
}

/// A parameter file that changes materials, rest lengths, a pulley and kappa: the element
/// counts stay the model's, the changed string's rest length is the file's, and the other
/// strings' rest lengths do not move with the pulley (they are fixed on the model's own
/// skeleton).
#[test]
fn parameters_change_numbers_not_the_layout() {
    let base = model("full");
    let mut p = params();
    p.kappa = Some(1500.0);
    p.structures.insert(
        "extensor_medial_band".into(),
        StringParams {
            youngs_modulus: Some(140.0),
            ..Default::default()
        },
    );
    let i = base.string_index("ulnar_lateral_band").unwrap();
    let rest = base.layout.strings[i].rest_length + 1.2;
    p.strings.insert(
        "ulnar_lateral_band".into(),
        StringParams {
            rest_length: Some(rest),
            ..Default::default()
        },
    );
    p.pulleys
        .insert("b".into(), PulleyParams { radius: Some(2.6) });
    let changed = p.apply(&base, "p.json").unwrap();
    for (a, b) in base.layout.strings.iter().zip(&changed.layout.strings) {
        let counts = |l: &extensor_model::network::StringLayout| {
            l.spans.iter().map(|s| s.elements).collect::<Vec<_>>()
        };
        assert_eq!(counts(a), counts(b));
    }
    assert_eq!(changed.layout.strings[i].rest_length, rest);
    for (k, (a, b)) in base
        .layout
        .strings
        .iter()
        .zip(&changed.layout.strings)
        .enumerate()
    {
        if k != i {
            assert_eq!(
                a.rest_length, b.rest_length,
                "string {k} moved with the pulley"
            );
        }
    }
    let posture = Posture::new(45.0, 45.0, 10.0);
    let s0 = assemble(&base, posture, &loads()).unwrap();
    let s1 = assemble(&changed, posture, &loads()).unwrap();
    assert_eq!(s0.nodes.len(), s1.nodes.len());
    assert_eq!(s0.elements.len(), s1.elements.len());
    let total: f64 = s1
        .elements
        .iter()
        .filter(|e| e.string.as_deref() == Some("ulnar_lateral_band"))
        .map(|e| e.rest_length)
        .sum();
    assert!((total - rest).abs() < 1e-9 * rest, "{total} vs {rest}");
}

/// A scene patched with other parameters equals one assembled with them, element by
/// element and obstacle by obstacle, bit for bit.
#[test]
fn a_patched_scene_equals_an_assembled_one() {
    for name in ["full", "trivial"] {
        let base = model(name);
        let posture = Posture::new(90.0, 90.0, 80.0);
        let mut scene = assemble(&base, posture, &loads()).unwrap();
        let patch = ScenePatch::new(&base, &scene).unwrap();
        let mut p = params();
        p.kappa = Some(800.0);
        p.structures.insert(
            "terminal_tendon".into(),
            StringParams {
                youngs_modulus: Some(70.0),
                area: Some(0.7),
                ..Default::default()
            },
        );
        p.strings.insert(
            "extensor_medial_band".into(),
            StringParams {
                pre_strain: Some(0.01),
                ..Default::default()
            },
        );
        p.pulleys
            .insert("b".into(), PulleyParams { radius: Some(1.4) });
        let changed = p.apply(&base, "p.json").unwrap();
        patch.apply(&changed, &mut scene).unwrap();
        let fresh = assemble(&changed, posture, &loads()).unwrap();
        assert_eq!(scene.elements, fresh.elements, "{name}");
        assert_eq!(scene.obstacles, fresh.obstacles, "{name}");
        assert_eq!(scene.kappa, fresh.kappa);
        // A bone change cannot be patched.
        let mut q = params();
        q.bones.insert(
            Body::Middle,
            BoneParams {
                length: Some(27.0),
                ..Default::default()
            },
        );
        let moved = q.apply(&base, "q.json").unwrap();
        assert!(patch.apply(&moved, &mut scene).is_err());
    }
}

/// When a bone grows, what is attached to it follows: the medial tendon's insertion on P2
/// stays on the shaft's surface when the shaft's radius changes and keeps its fraction of
/// the bone's length when its length does; pulley d (on P1) keeps its gap to the shaft.
#[test]
fn attachments_follow_their_bone() {
    let base = model("full");
    let mut p = params();
    p.bones.insert(
        Body::Middle,
        BoneParams {
            length: Some(28.0),
            radius: Some(3.4),
            head_radius: None,
        },
    );
    p.bones.insert(
        Body::Proximal,
        BoneParams {
            radius: Some(3.6),
            ..Default::default()
        },
    );
    let m = p.apply(&base, "p.json").unwrap();
    let node = |m: &Model, n: &str| m.file.nodes.iter().find(|x| x.name == n).unwrap().local;
    let before = node(&base, "medial_tendon.ins");
    let after = node(&m, "medial_tendon.ins");
    let radial = |v: [f64; 3]| (v[1] * v[1] + v[2] * v[2]).sqrt();
    assert!((radial(before) - base.skeleton.middle.radius).abs() < 1e-9);
    assert!((radial(after) - 3.4).abs() < 1e-9, "{after:?}");
    assert!((after[0] / 28.0 - before[0] / base.skeleton.middle.length).abs() < 1e-12);
    let pulley = |m: &Model, n: &str| {
        m.skeleton
            .pulleys
            .iter()
            .find(|q| q.name == n)
            .unwrap()
            .clone()
    };
    let gap = |m: &Model| {
        radial(pulley(m, "d").center) - pulley(m, "d").radius - m.skeleton.proximal.radius
    };
    assert!(
        (gap(&m) - gap(&base)).abs() < 1e-9,
        "{} vs {}",
        gap(&m),
        gap(&base)
    );
    // And the finger still solves.
    let scene = assemble(&m, Posture::new(45.0, 45.0, 10.0), &loads()).unwrap();
    extensor_model::solve(&scene, &extensor_model::SolverOptions::default()).unwrap();
}

/// Geometry no finger has is refused when the parameters are applied, naming the part: a
/// phalanx shorter than its joint heads, a shaft thicker than its head, a pulley thicker
/// than its bone or outside it, a rest length beyond any finger.
#[test]
fn impossible_geometry_is_refused_at_load_time() {
    let base = model("full");
    let cases: Vec<(Params, &str)> = vec![
        (
            {
                let mut p = params();
                p.bones.insert(
                    Body::Proximal,
                    BoneParams {
                        length: Some(0.001),
                        ..Default::default()
                    },
                );
                p
            },
            "proximal.length",
        ),
        (
            {
                let mut p = params();
                p.bones.insert(
                    Body::Proximal,
                    BoneParams {
                        radius: Some(30.0),
                        ..Default::default()
                    },
                );
                p
            },
            "proximal.radius",
        ),
        (
            {
                let mut p = params();
                p.pulleys
                    .insert("b".into(), PulleyParams { radius: Some(40.0) });
                p
            },
            "\"b\".radius",
        ),
        (
            {
                let mut p = params();
                p.pulleys
                    .insert("b".into(), PulleyParams { radius: Some(1e6) });
                p
            },
            "\"b\".radius",
        ),
        (
            {
                let mut p = params();
                p.strings.insert(
                    "terminal_tendon".into(),
                    StringParams {
                        rest_length: Some(1e9),
                        ..Default::default()
                    },
                );
                p
            },
            "terminal_tendon",
        ),
    ];
    for (p, key) in cases {
        let e = p.apply(&base, "bad.json").unwrap_err().to_string();
        assert!(e.contains("bad.json") && e.contains(key), "{key}: {e}");
    }
}

/// Leaving out the parts of the network that no loaded muscle reaches (the unloaded
/// flexors) leaves every force where it was: with no force on them their elements are all
/// slack at equilibrium, so they put nothing on the bones. Tendon forces and joint torques
/// agree to the solver's tolerance (1e-6 N per node, ~1e-5 N and 1e-4 N·mm here), and the
/// flexors' strings, nodes and muscles are gone.
#[test]
fn leaving_out_what_no_muscle_pulls_changes_no_force() {
    let study: Vec<String> = ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for name in ["full", "trivial"] {
        let base = model(name);
        let small = base.restricted_to(&study);
        assert!(
            small
                .file
                .strings
                .iter()
                .all(|s| s.structure != "fds" && s.structure != "fdp")
        );
        assert!(small.file.muscles.iter().all(|m| study.contains(&m.name)));
        assert_eq!(small.layout.strings.len(), small.file.strings.len());
        assert!(small.file.strings.len() < base.file.strings.len());
        small.validate().unwrap();
        for posture in [
            Posture::new(10.0, 10.0, 10.0),
            Posture::new(90.0, 90.0, 80.0),
        ] {
            let a = assemble(&base, posture, &loads()).unwrap();
            let b = assemble(&small, posture, &loads()).unwrap();
            assert!(b.nodes.len() < a.nodes.len());
            let opts = extensor_model::SolverOptions::default();
            let ea = extensor_model::solve(&a, &opts).unwrap();
            let eb = extensor_model::solve(&b, &opts).unwrap();
            for s in ["medial_tendon", "terminal_tendon"] {
                let fa = ea.readout.structure_attachment_forces[s];
                let fb = eb.readout.structure_attachment_forces[s];
                assert!(
                    (fa - fb).norm() < 1e-5,
                    "{name} {posture:?} {s}: {fa:?} vs {fb:?}"
                );
            }
            for (j, t) in &ea.readout.joint_torques {
                assert!(
                    (t - eb.readout.joint_torques[j]).abs() < 1e-4,
                    "{name} {j}: {t} vs {}",
                    eb.readout.joint_torques[j]
                );
            }
        }
    }
}

/// Dividing the strings more coarsely or finely changes the element counts and moves the
/// torques only by the discretisation error, which shrinks with the elements. A polygon of
/// chords h long on a bone of radius R stands off the arc by at most h^2 / (8 R): with the
/// coarse division's ~1.8 mm on the ~5 mm dorsal radii that is 0.08 mm, about 1 % of a
/// ~8 mm moment arm. Against a division 0.35 times the model's, the largest torque error
/// (relative to the largest torque) falls at every step of 2.5, 1.78, 1, 0.7 and 0.5 times
/// the model's element length, the model's own is within 1 % and the 1.78 division's within
/// 3 %, and the observed order (the least-squares slope of ln error against ln h) is that
/// of the h^2 standoff: between 1.5 and 3.5 (the reference's own error, 0.35^2 of the
/// model's in that rule, steepens the fine end). Seen: 3.7e-2, 1.0e-2, 7.2e-3, 1.6e-3,
/// 4.6e-4 in extension (order 2.5), 4.3e-2, 2.4e-2, 8.4e-3, 5.1e-3, 1.9e-3 in flexion
/// (1.9). The error is not monotone at every scale (1.25 times the model's gives 1.2e-2 in
/// extension, more than 1.78's): where the nodes fall on the wraps changes with the count.
#[test]
fn the_torques_converge_as_the_elements_shrink() {
    use extensor_model::{SolverOptions, solve};
    let base = model("full");
    let scaled = |k: f64| base.with_element_lengths_scaled(k).unwrap();
    let count = |m: &Model| {
        m.layout
            .strings
            .iter()
            .flat_map(|s| &s.spans)
            .map(|s| s.elements)
            .sum::<usize>()
    };
    let scales = [2.5, 1.78, 1.0, 0.7, 0.5];
    let models: Vec<Model> = scales.iter().map(|&k| scaled(k)).collect();
    let reference_model = scaled(0.35);
    for w in models.windows(2) {
        assert!(count(&w[1]) > count(&w[0]));
    }
    assert!(count(&reference_model) > count(&models[4]));
    assert_eq!(scaled(1.0).layout, base.layout);
    // The study's extension and flexion (data/postures.json).
    for posture in [
        Posture::new(10.0, 10.0, 10.0),
        Posture::new(90.0, 90.0, 80.0),
    ] {
        let torques = |m: &Model| {
            let scene = assemble(m, posture, &loads()).unwrap();
            solve(&scene, &SolverOptions::default())
                .unwrap()
                .readout
                .joint_torques
        };
        let reference = torques(&reference_model);
        let largest = reference.values().fold(0.0f64, |a, t| a.max(t.abs()));
        let errors: Vec<f64> = models
            .iter()
            .map(|m| {
                let t = torques(m);
                reference
                    .iter()
                    .map(|(j, r)| (t[j] - r).abs() / largest)
                    .fold(0.0f64, f64::max)
            })
            .collect();
        assert!(
            errors.windows(2).all(|w| w[1] < w[0]),
            "{posture:?}: errors {errors:?} at {scales:?}"
        );
        assert!(
            errors[2] < 0.01,
            "{posture:?}: model's division off by {}",
            errors[2]
        );
        assert!(
            errors[1] < 0.03,
            "{posture:?}: 1.78 division off by {}",
            errors[1]
        );
        let (xs, ys): (Vec<f64>, Vec<f64>) = scales
            .iter()
            .zip(&errors)
            .map(|(h, e)| (h.ln(), e.ln()))
            .unzip();
        let (mx, my) = (
            xs.iter().sum::<f64>() / xs.len() as f64,
            ys.iter().sum::<f64>() / ys.len() as f64,
        );
        let order = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        assert!(
            (1.5..3.5).contains(&order),
            "{posture:?}: observed order {order} (errors {errors:?})"
        );
    }
    assert!(base.with_element_lengths_scaled(0.0).is_err());
    assert!(base.with_element_lengths_scaled(f64::NAN).is_err());
}
