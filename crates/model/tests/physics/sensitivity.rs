//! The exact sensitivities of an equilibrium (H dx/dp = -dg/dp), checked two ways: against
//! closed forms on strings whose equilibrium follows from statics, and against central
//! finite differences of full re-solves on a small scene and on both anatomical models.
//!
//! Finite differences: a re-solve to a residual of 1e-10 N (the full model's floor in double
//! precision is about 2e-11 N) leaves each output with an error of about 1e-10 N; with
//! steps h the difference (y+ - y-)/2h then errs by ~1e-10/h from the solves plus
//! h^2 y'''/6 from truncation. With the steps below (1e-2 MPa, 1e-3 mm, 1e-3 N, 1e-4 mm,
//! relative steps of 1e-4 to 1e-5) both are below 1e-5 of the derivatives compared, so a
//! relative agreement of 1e-4 (of the largest derivative of the output group) leaves a wide
//! margin and still fails for any wrong term, which changes derivatives at the 1e-2 level.

use std::path::Path;

use extensor_model::geometry::Shape;
use extensor_model::network::{Loads, Model, Params, StringParams, assemble};
use extensor_model::sensitivity::{Derivative, Parameter, SceneDirection, structure_strain};
use extensor_model::{Equilibrium, Scene, SceneSolver, SolverOptions};
use nalgebra::Vector3;

use crate::common::{Builder, segment};

fn tight() -> SolverOptions {
    SolverOptions {
        tolerance: 1e-10,
        ..SolverOptions::default()
    }
}

fn solve(scene: &Scene) -> (SceneSolver, Equilibrium) {
    let mut solver = SceneSolver::new(scene);
    let eq = solver.solve(scene, None, &tight()).expect("solves");
    (solver, eq)
}

/// A chain of n elements (rest L, stiffness k) from a fixed node along +x to a muscle
/// pulling with F along +x: every tension is F, the muscle node sits at n (L + F/k), each
/// strain is F/(k L). So dT/dF = 1, dx_m/dF = n/k, dx_m/dk (all k together) = -n F/k^2,
/// dx_m/dL (all L together) = n, and d strain/dL = -F/(k L^2).
#[test]
fn a_pulled_chain_has_the_closed_form_derivatives() {
    let (f, k, rest, n) = (2.9, 150.0, 1.0, 10);
    let mut b = Builder::new(1000.0);
    let a = b.node([0.0; 3], true);
    let m = b.node([n as f64, 0.0, 0.0], false);
    b.chain(a, m, &segment([0.0; 3], [n as f64, 0.0, 0.0], n), rest, k);
    b.load("EDC", m, f, [1000.0, 0.0, 0.0]);
    let scene = b.scene;
    let (mut solver, eq) = solve(&scene);
    let all: Vec<usize> = (0..scene.elements.len()).collect();
    let dirs = [
        SceneDirection {
            force: vec![(0, 1.0)],
            ..Default::default()
        },
        SceneDirection {
            stiffness: all.iter().map(|&e| (e, 1.0)).collect(),
            ..Default::default()
        },
        SceneDirection {
            rest_length: all.iter().map(|&e| (e, 1.0)).collect(),
            ..Default::default()
        },
    ];
    let s = solver.sensitivities(&scene, &eq, &dirs, &tight()).unwrap();
    let [df, dk, dl] = [&s.derivatives[0], &s.derivatives[1], &s.derivatives[2]];
    let nf = n as f64;
    for (e, &t) in df.tensions.iter().enumerate() {
        assert!((t - 1.0).abs() < 1e-9, "dT{e}/dF = {t}");
    }
    assert!((df.positions[m].x - nf / k).abs() < 1e-10);
    assert!((dk.positions[m].x + nf * f / (k * k)).abs() < 1e-10);
    assert!((dl.positions[m].x - nf).abs() < 1e-9);
    for s in &dl.strains {
        assert!((s + f / (k * rest * rest)).abs() < 1e-9);
    }
    for t in &dk.tensions {
        assert!(t.abs() < 1e-9, "tension does not depend on k: {t}");
    }
    let da = df.structure_attachment_forces["test"];
    // The chain pulls its attachment toward the muscle, along +x.
    assert!((da - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-9, "{da:?}");
}

/// A string over a cylinder of radius r (axis z) from a fixed node to a muscle, the two
/// straight parts at right angles (over a ball it would be a saddle, free to slide off
/// sideways): the bone takes the resultant of the two pulls, |F u1 + F u2| =
/// sqrt(2) F, so its derivative with respect to F has length sqrt(2) and the resultant's
/// direction (the bisector); the torque about the ball's centre stays zero (frictionless).
/// The node-contact discretisation changes the tension over the wrap by at most
/// 1/cos(s/2r) - 1 = 0.5 % for 1 mm elements on a 5 mm ball (see analytic_cases.rs).
#[test]
fn the_force_on_a_wrapped_bone_grows_as_sqrt_2_per_newton() {
    let r = 5.0;
    let mut b = Builder::new(1000.0);
    let ball = b.obstacle(
        "head",
        "proximal",
        Shape::Cylinder {
            start: [0.0, 0.0, -10.0],
            end: [0.0, 0.0, 10.0],
            radius: r,
        },
    );
    let a = b.node([-30.0, r, 0.0], true);
    let m = b.node([r, -30.0, 0.0], false);
    let mut pts = segment([-30.0, r + 0.1, 0.0], [0.0, r + 0.1, 0.0], 30);
    pts.push([0.0, r + 0.1, 0.0]);
    for k in 1..8 {
        let t = std::f64::consts::FRAC_PI_2 * k as f64 / 8.0;
        pts.push([(r + 0.1) * t.sin(), (r + 0.1) * t.cos(), 0.0]);
    }
    pts.push([r + 0.1, 0.0, 0.0]);
    pts.extend(segment([r + 0.1, 0.0, 0.0], [r, -30.0, 0.0], 30));
    b.chain(a, m, &pts, 0.999, 150.0);
    b.contact_all(ball);
    b.load("EDC", m, 2.9, [r, -1000.0, 0.0]);
    b.scene.joints.push(extensor_model::scene::SceneJoint {
        name: "j".into(),
        center: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        distal_bodies: vec!["proximal".into()],
    });
    let scene = b.scene;
    let (mut solver, eq) = solve(&scene);
    let dir = SceneDirection {
        force: vec![(0, 1.0)],
        ..Default::default()
    };
    let s = solver.sensitivities(&scene, &eq, &[dir], &tight()).unwrap();
    let d = &s.derivatives[0];
    let on_ball: Vector3<f64> = eq.readout.contact_forces.iter().map(|f| -f).sum();
    let d_on_ball: Vector3<f64> = d.contact_forces.iter().map(|(_, f)| -f).sum();
    assert!((on_ball.norm() / 2.9 - 2f64.sqrt()).abs() < 0.005 * 2f64.sqrt());
    assert!(
        (d_on_ball.norm() - 2f64.sqrt()).abs() < 0.005 * 2f64.sqrt(),
        "{d_on_ball:?}"
    );
    // Pressed from its upper right: toward the axis along the bisector (-1, -1).
    let bisector = Vector3::new(-1.0, -1.0, 0.0).normalize();
    assert!(
        (d_on_ball.normalize() - bisector).norm() < 0.005,
        "{d_on_ball:?}"
    );
    assert!(d.joint_torques["j"].abs() < 1e-6, "{:?}", d.joint_torques);
}

/// Outputs compared by finite differences: every element's tension, the two tendons'
/// attachment forces, the joint torques, the fingertip force and three structure strains.
struct Outputs {
    groups: Vec<(&'static str, Vec<f64>)>,
}

fn outputs(scene: &Scene, eq: &Equilibrium) -> Outputs {
    let r = &eq.readout;
    let attach = |s: &str| {
        r.structure_attachment_forces
            .get(s)
            .copied()
            .unwrap_or_default()
    };
    let mut groups = vec![("tensions", r.tensions.clone())];
    let mut forces = Vec::new();
    for s in ["medial_tendon", "terminal_tendon", "test"] {
        forces.extend(attach(s).iter().copied());
    }
    groups.push(("attachment forces", forces));
    groups.push(("joint torques", r.joint_torques.values().copied().collect()));
    if let Some(f) = &r.fingertip {
        groups.push(("fingertip force", f.force.iter().copied().collect()));
    }
    let strains: Vec<f64> = [
        "extensor_medial_band",
        "ulnar_lateral_band",
        "terminal_tendon",
        "test",
    ]
    .iter()
    .filter_map(|s| structure_strain(scene, &r.strains, s))
    .collect();
    groups.push(("structure strains", strains));
    Outputs { groups }
}

fn analytic(scene: &Scene, eq: &Equilibrium, d: &Derivative) -> Outputs {
    let attach = |s: &str| {
        d.structure_attachment_forces
            .get(s)
            .copied()
            .unwrap_or_default()
    };
    let mut groups = vec![("tensions", d.tensions.clone())];
    let mut forces = Vec::new();
    for s in ["medial_tendon", "terminal_tendon", "test"] {
        forces.extend(attach(s).iter().copied());
    }
    groups.push(("attachment forces", forces));
    groups.push(("joint torques", d.joint_torques.values().copied().collect()));
    if let Some((f, _)) = &d.fingertip_force {
        groups.push(("fingertip force", f.iter().copied().collect()));
    }
    let strains: Vec<f64> = [
        "extensor_medial_band",
        "ulnar_lateral_band",
        "terminal_tendon",
        "test",
    ]
    .iter()
    .filter_map(|s| d.structure_strain(scene, &eq.readout.strains, s))
    .collect();
    groups.push(("structure strains", strains));
    Outputs { groups }
}

/// Asserts that the central difference (plus - minus) / 2h of every output group agrees
/// with the analytic derivative to `rel` of the group's largest derivative (or of `floor`).
fn assert_agree(
    what: &str,
    plus: &Outputs,
    minus: &Outputs,
    h: f64,
    an: &Outputs,
    rel: f64,
    floor: f64,
) {
    for (((name, p), (_, m)), (_, a)) in plus.groups.iter().zip(&minus.groups).zip(&an.groups) {
        assert_eq!(p.len(), a.len(), "{what}: {name}");
        let scale = a.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(floor);
        for (k, ((p, m), a)) in p.iter().zip(m).zip(a).enumerate() {
            let fd = (p - m) / (2.0 * h);
            assert!(
                (fd - a).abs() <= rel * scale,
                "{what}: {name}[{k}]: finite difference {fd:.9e}, analytic {a:.9e} (scale {scale:.3e})"
            );
        }
    }
}

/// The small scene: a string from a fixed node over a ball to a muscle, and a second muscle
/// joined at a junction partway, so that the junction's position depends on both forces.
fn small_scene() -> Scene {
    let r = 5.0;
    let mut b = Builder::new(1000.0);
    let ball = b.obstacle(
        "ball",
        "proximal",
        Shape::Sphere {
            center: [0.0; 3],
            radius: r,
        },
    );
    let a = b.node([-20.0, r + 1.0, 0.0], true);
    let j = b.node([0.0, r + 0.5, 1.0], false);
    let m1 = b.node([20.0, 0.0, 0.0], false);
    let m2 = b.node([5.0, 10.0, 10.0], false);
    b.chain(
        a,
        j,
        &segment([-20.0, r + 1.0, 0.0], [0.0, r + 0.5, 1.0], 10),
        2.0,
        80.0,
    );
    b.chain(
        j,
        m1,
        &segment([0.0, r + 0.5, 1.0], [20.0, 0.0, 0.0], 10),
        2.0,
        60.0,
    );
    b.chain(
        j,
        m2,
        &segment([0.0, r + 0.5, 1.0], [5.0, 10.0, 10.0], 6),
        2.0,
        40.0,
    );
    b.contact_all(ball);
    b.load("A", m1, 3.0, [100.0, -40.0, 0.0]);
    b.load("B", m2, 1.5, [10.0, 40.0, 60.0]);
    b.scene.joints.push(extensor_model::scene::SceneJoint {
        name: "j".into(),
        center: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        distal_bodies: vec!["proximal".into()],
    });
    for e in &mut b.scene.elements {
        e.rest_length *= 0.99;
    }
    b.scene
}

/// Every scene-level kind (stiffness, rest length, force, obstacle radius) on the small
/// scene against central differences of re-solves.
#[test]
fn every_scene_level_kind_matches_finite_differences_on_a_small_scene() {
    let scene = small_scene();
    let (mut solver, eq) = solve(&scene);
    let first: Vec<usize> = (0..10).collect();
    type Perturb = Box<dyn Fn(&mut Scene, f64)>;
    let cases: Vec<(&str, SceneDirection, Perturb, f64)> = vec![
        (
            "stiffness of the first chain",
            SceneDirection {
                stiffness: first.iter().map(|&e| (e, 1.0)).collect(),
                ..Default::default()
            },
            Box::new(|s: &mut Scene, h| {
                for e in &mut s.elements[..10] {
                    e.stiffness += h;
                }
            }),
            1e-2,
        ),
        (
            "rest length of the first chain",
            SceneDirection {
                rest_length: first.iter().map(|&e| (e, 1.0)).collect(),
                ..Default::default()
            },
            Box::new(|s: &mut Scene, h| {
                for e in &mut s.elements[..10] {
                    e.rest_length += h;
                }
            }),
            1e-4,
        ),
        (
            "force of muscle B",
            SceneDirection {
                force: vec![(1, 1.0)],
                ..Default::default()
            },
            Box::new(|s: &mut Scene, h| s.loads[1].force += h),
            1e-3,
        ),
        (
            "radius of the ball",
            SceneDirection {
                radius: vec![(0, 1.0)],
                ..Default::default()
            },
            Box::new(|s: &mut Scene, h| {
                if let Shape::Sphere { radius, .. } = &mut s.obstacles[0].shape {
                    *radius += h;
                }
            }),
            1e-4,
        ),
    ];
    let dirs: Vec<SceneDirection> = cases.iter().map(|c| c.1.clone()).collect();
    let sens = solver.sensitivities(&scene, &eq, &dirs, &tight()).unwrap();
    assert!(sens.kinks.is_empty(), "{:?}", sens.kinks);
    for ((what, _, perturb, h), d) in cases.iter().zip(&sens.derivatives) {
        let mut at = |sign: f64| {
            let mut s = scene.clone();
            perturb(&mut s, sign * h);
            let e = solver.solve(&s, Some(&eq.positions), &tight()).unwrap();
            outputs(&s, &e)
        };
        assert_agree(
            what,
            &at(1.0),
            &at(-1.0),
            *h,
            &analytic(&scene, &eq, d),
            1e-4,
            1e-6,
        );
    }
}

fn model(name: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    Model::load(&dir.join(format!("{name}.json"))).unwrap()
}

fn study_loads(n: f64) -> Loads {
    ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|m| (m.to_string(), n))
        .collect()
}

/// A parameter file changing one model-level parameter by `h` from `model`'s value.
fn shifted(model: &Model, p: &Parameter, h: f64) -> (Model, Option<(String, f64)>) {
    let mut params = Params::none();
    let mut load = None;
    match p {
        Parameter::StructureModulus(s) => {
            let e = model
                .file
                .strings
                .iter()
                .find(|x| &x.structure == s)
                .unwrap()
                .youngs_modulus;
            params.structures.insert(
                s.clone(),
                StringParams {
                    youngs_modulus: Some(e + h),
                    ..Default::default()
                },
            );
        }
        Parameter::StringRestLength(s) => {
            let i = model.string_index(s).unwrap();
            params.strings.insert(
                s.clone(),
                StringParams {
                    rest_length: Some(model.layout.strings[i].rest_length + h),
                    ..Default::default()
                },
            );
        }
        Parameter::PulleyRadius(n) => {
            let r = model
                .skeleton
                .pulleys
                .iter()
                .find(|q| &q.name == n)
                .unwrap()
                .radius;
            params.pulleys.insert(
                n.clone(),
                extensor_model::network::PulleyParams {
                    radius: Some(r + h),
                },
            );
        }
        Parameter::MuscleForce(m) => load = Some((m.clone(), h)),
        _ => unreachable!(),
    }
    (params.apply(model, "test").unwrap(), load)
}

/// Which elements are taut and which contacts press, at an equilibrium: the smooth piece of
/// the energy it lies on. Above 1e-9 N: an element of a slack chain sits at its rest length
/// to rounding (|l - L| ~ 1e-15 mm, a tension below 1e-12 N) and is slack on either side.
fn active_set(eq: &Equilibrium) -> (Vec<bool>, Vec<bool>) {
    let r = &eq.readout;
    (
        r.tensions.iter().map(|&t| t > 1e-9).collect(),
        r.contact_forces.iter().map(|f| f.norm() > 1e-9).collect(),
    )
}

/// The first element or contact whose state differs between two active sets, named.
fn first_change(
    scene: &Scene,
    a: &(Vec<bool>, Vec<bool>),
    b: &(Vec<bool>, Vec<bool>),
) -> Option<String> {
    if let Some(k) = (0..a.0.len()).find(|&k| a.0[k] != b.0[k]) {
        let e = &scene.elements[k];
        return Some(format!(
            "element {k} of {} ({} - {})",
            e.string.as_deref().unwrap_or(&e.structure),
            scene.nodes[e.a].name,
            scene.nodes[e.b].name
        ));
    }
    (0..a.1.len()).find(|&k| a.1[k] != b.1[k]).map(|k| {
        let [n, o] = scene.contacts[k];
        format!(
            "contact of {} with {}",
            scene.nodes[n].name, scene.obstacles[o].name
        )
    })
}

/// How many times a central difference's step may be divided by 4 to keep both re-solves on
/// the equilibrium's smooth piece (down to 1/256 of the step in the table: the solves' error
/// of ~1e-10 N over the step stays below 1e-4 of the derivatives compared).
const STEP_CUTS: usize = 4;

/// Every model-level kind on both anatomical models in extension and flexion: each
/// derivative against central differences of the whole pipeline (parameter file, assembly,
/// warm re-solve).
///
/// The derivative is that of the smooth piece of the energy the equilibrium lies on (an
/// element taut or slack, a contact pressing or not: the module docs); a difference whose
/// re-solves land on another piece measures something else. In the full model in flexion
/// (since the anatomy's revision against the cadaver experiments) a node of the ulnar
/// interosseous tendon lies against pulley a without pressing on it, and a 1e-3 mm change
/// of the terminal tendon's rest length makes it press: the difference then mixes two
/// pieces (3e-4 off the derivative). So a step is cut by 4 until both re-solves have the
/// equilibrium's own active set, at most `STEP_CUTS` times.
#[test]
fn model_level_kinds_match_finite_differences_on_both_models() {
    let parameters = [
        (
            Parameter::StructureModulus("extensor_medial_band".into()),
            1e-2,
        ),
        (
            Parameter::StructureModulus("ulnar_lateral_band".into()),
            1e-2,
        ),
        (Parameter::StringRestLength("terminal_tendon".into()), 1e-3),
        (
            Parameter::StringRestLength("radial_lateral_band".into()),
            1e-3,
        ),
        (Parameter::MuscleForce("EDC".into()), 1e-3),
        (Parameter::MuscleForce("LU".into()), 1e-3),
        (Parameter::PulleyRadius("b".into()), 1e-4),
    ];
    for name in ["full", "trivial"] {
        let base = model(name);
        for (pname, posture) in [
            (
                "extension",
                extensor_model::skeleton::Posture::new(10.0, 10.0, 10.0),
            ),
            (
                "flexion",
                extensor_model::skeleton::Posture::new(90.0, 90.0, 80.0),
            ),
        ] {
            let loads = study_loads(2.9);
            let scene = assemble(&base, posture, &loads).unwrap();
            let (mut solver, eq) = solve(&scene);
            let dirs: Vec<SceneDirection> = parameters
                .iter()
                .map(|(p, _)| p.direction(&base, &scene).unwrap())
                .collect();
            let sens = solver.sensitivities(&scene, &eq, &dirs, &tight()).unwrap();
            let piece = active_set(&eq);
            for ((p, h0), d) in parameters.iter().zip(&sens.derivatives) {
                let mut at = |step: f64| {
                    let (m, load) = shifted(&base, p, step);
                    let mut l = loads.clone();
                    if let Some((muscle, dh)) = load {
                        *l.get_mut(&muscle).unwrap() += dh;
                    }
                    let s = assemble(&m, posture, &l).unwrap();
                    let e = solver.solve(&s, Some(&eq.positions), &tight()).unwrap();
                    (outputs(&s, &e), active_set(&e))
                };
                let what = format!("{name} {pname} {p}");
                let mut h = *h0;
                for cut in 0..=STEP_CUTS {
                    let ((plus, on_plus), (minus, on_minus)) = (at(h), at(-h));
                    let changed = first_change(&scene, &piece, &on_plus)
                        .or_else(|| first_change(&scene, &piece, &on_minus));
                    match changed {
                        None => {
                            assert_agree(
                                &what,
                                &plus,
                                &minus,
                                h,
                                &analytic(&scene, &eq, d),
                                1e-4,
                                1e-6,
                            );
                            break;
                        }
                        Some(c) if cut == STEP_CUTS => panic!(
                            "{what}: a step of {h:.1e} still changes the {c}: the equilibrium is at a kink"
                        ),
                        Some(_) => h /= 4.0,
                    }
                }
            }
        }
    }
}

/// Right after a solve, the solver reuses the exact Hessian that its test of stability
/// assembled at the solution: the derivatives are bit for bit those of a solver that
/// assembles it afresh. A different scene at the same positions (another load) is not
/// mistaken for the solved one: its derivatives are its own, also bit for bit.
#[test]
fn derivatives_after_a_solve_reuse_its_hessian_bit_for_bit() {
    let base = model("full");
    let posture = extensor_model::skeleton::Posture::new(90.0, 90.0, 80.0);
    let scene = assemble(&base, posture, &study_loads(2.9)).unwrap();
    let (mut solver, eq) = solve(&scene);
    let other = assemble(&base, posture, &study_loads(3.1)).unwrap();
    let dirs: Vec<SceneDirection> = [
        Parameter::StructureModulus("terminal_tendon".into()),
        Parameter::PulleyRadius("b".into()),
        Parameter::MuscleForce("EDC".into()),
    ]
    .iter()
    .map(|p| p.direction(&base, &scene).unwrap())
    .collect();
    let fresh = |s: &Scene| {
        SceneSolver::new(s)
            .position_derivatives(s, &eq.positions, &dirs, &tight(), true)
            .unwrap()
    };
    assert!(solver.holds_hessian_of(&scene, &eq.positions));
    assert!(!solver.holds_hessian_of(&other, &eq.positions));
    let reused = solver
        .position_derivatives(&scene, &eq.positions, &dirs, &tight(), true)
        .unwrap();
    assert_eq!(reused, fresh(&scene));
    // And again: the saved Hessian outlives a factorisation with the derivatives' shift.
    let again = solver
        .position_derivatives(&scene, &eq.positions, &dirs, &tight(), false)
        .unwrap();
    let loose = SceneSolver::new(&scene)
        .position_derivatives(&scene, &eq.positions, &dirs, &tight(), false)
        .unwrap();
    assert_eq!(again, loose);
    assert!(solver.holds_hessian_of(&scene, &eq.positions));
    let theirs = solver
        .position_derivatives(&other, &eq.positions, &dirs, &tight(), true)
        .unwrap();
    assert_eq!(theirs, fresh(&other));
    assert!(
        !solver.holds_hessian_of(&scene, &eq.positions),
        "assembled since"
    );
    assert_ne!(theirs, reused, "a 7 % larger load moves the derivatives");
}

/// A muscle that pulls a slack string has no derivative (its node moves a finite distance
/// for any force): an error naming the node, not a number.
#[test]
fn a_parameter_acting_on_a_slack_node_is_an_error() {
    let base = model("trivial");
    let mut loads = study_loads(2.9);
    loads.insert("FDS".into(), 0.0);
    let scene = assemble(
        &base,
        extensor_model::skeleton::Posture::new(10.0, 10.0, 10.0),
        &loads,
    )
    .unwrap();
    let (mut solver, eq) = solve(&scene);
    let dir = Parameter::MuscleForce("FDS".into())
        .direction(&base, &scene)
        .unwrap();
    let err = solver
        .sensitivities(&scene, &eq, &[dir], &tight())
        .unwrap_err()
        .to_string();
    assert!(err.contains("nothing holds"), "{err}");
}

/// Parameters parse back from their names, and bad names are errors that say what is
/// expected.
#[test]
fn parameter_names_round_trip() {
    for p in [
        Parameter::StructureModulus("extensor_medial_band".into()),
        Parameter::StringModulus("edc_tendon".into()),
        Parameter::StructureRestLength("ulnar_lateral_band".into()),
        Parameter::StringRestLength("terminal_tendon".into()),
        Parameter::MuscleForce("EDC".into()),
        Parameter::PulleyRadius("b".into()),
        Parameter::ObstacleRadius("pip_head".into()),
    ] {
        assert_eq!(p.to_string().parse::<Parameter>().unwrap(), p);
    }
    assert!(
        "E.nothing"
            .parse::<Parameter>()
            .unwrap_err()
            .contains("expected")
    );
    assert!(
        "L.string."
            .parse::<Parameter>()
            .unwrap_err()
            .contains("no name")
    );
}
