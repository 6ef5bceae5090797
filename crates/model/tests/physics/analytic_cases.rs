//! Equilibria whose answers follow from statics alone: a pulled chain, a string turning
//! 90 degrees around a frictionless cylinder and sphere, two muscles joined at a junction
//! (one of them switched off), and the balance of all external forces on every network.

use std::f64::consts::FRAC_PI_2;

use extensor_model::geometry::Shape;
use extensor_model::{Equilibrium, ModelError, Scene, SolverOptions, solve};
use nalgebra::{Point3, Vector3};

use crate::common::{Builder, arc, p, segment};

fn tight() -> SolverOptions {
    SolverOptions {
        tolerance: 1e-9,
        ..SolverOptions::default()
    }
}

/// Muscle pulls + attachment reactions + contact forces on the network sum to zero.
pub fn assert_global_balance(scene: &Scene, eq: &Equilibrium, tol: f64) {
    let r = &eq.readout;
    let muscles: Vector3<f64> = r.muscle_forces.iter().sum();
    let contacts: Vector3<f64> = r.contact_forces.iter().sum();
    // attachment_forces are what the network puts on the bones; the bones put the opposite
    // on the network.
    let attachments: Vector3<f64> = r.attachment_forces.values().map(|f| -f).sum();
    let free = scene.nodes.iter().filter(|n| !n.fixed).count() as f64;
    let total = muscles + contacts + attachments;
    assert!(
        total.norm() <= tol * free,
        "external forces do not balance: {total:?} (muscles {muscles:?}, contacts {contacts:?}, attachments {attachments:?})"
    );
}

#[test]
fn straight_chain_carries_the_muscle_force() {
    let (f, k, rest, n) = (2.9, 150.0, 1.0, 20);
    let mut b = Builder::new(1000.0);
    let a = b.node([0.0, 0.0, 0.0], true);
    let m = b.node([n as f64, 0.0, 0.0], false);
    b.chain(a, m, &segment([0.0; 3], [n as f64, 0.0, 0.0], n), rest, k);
    b.load("EDC", m, f, [100.0, 0.0, 0.0]);
    let eq = solve(&b.scene, &tight()).unwrap();
    for t in &eq.readout.tensions {
        assert!((t - f).abs() < 1e-8, "tension {t} != {f}");
    }
    for s in &eq.readout.strains {
        assert!((s - f / k / rest).abs() < 1e-10);
    }
    // Each element stretches by F/k; the whole chain by n F/k.
    let length = eq.positions[m].x;
    assert!((length - n as f64 * (rest + f / k)).abs() < 1e-8);
    let reaction = eq.readout.attachment_forces[&a];
    assert!((reaction - Vector3::new(f, 0.0, 0.0)).norm() < 1e-8);
    assert_global_balance(&b.scene, &eq, 1e-9);
}

/// A string from a fixed node along +x, over the top of an obstacle of radius r centred on
/// the origin, turning 90 degrees to leave along -y to a muscle. Elements of rest length
/// `rest` (about 1.5 % shorter than the drape spacing).
fn quarter_wrap(shape: Shape, r: f64, f: f64, rest: f64) -> (Scene, Equilibrium) {
    let k = 200.0 * 0.25 / rest;
    let s = rest * 1.015;
    let straight = (20.0 / s).round() as usize;
    let on_arc = ((FRAC_PI_2 * r) / s).round() as usize;
    let mut b = Builder::new(2000.0);
    let fixed = b.node([-20.0, r, 0.0], true);
    let muscle = b.node([r, -20.0, 0.0], false);
    let mut pts = segment([-20.0, r, 0.0], [0.0, r, 0.0], straight);
    pts.push([0.0, r, 0.0]);
    pts.extend(arc([0.0; 3], r, FRAC_PI_2, 0.0, on_arc));
    pts.push([r, 0.0, 0.0]);
    pts.extend(segment([r, 0.0, 0.0], [r, -20.0, 0.0], straight));
    b.chain(fixed, muscle, &pts, rest, k);
    let o = b.obstacle("wrap", "ground", shape);
    b.contact_all(o);
    b.load("M", muscle, f, [r, -200.0, 0.0]);
    let eq = solve(&b.scene, &tight()).unwrap();
    (b.scene, eq)
}

/// Contact acts on nodes only, so on the wrap each element is a chord that turns by
/// dphi = s/r at each node. Where the string leaves the surface, the last contact node
/// balances a chord on one side against an element that makes an angle of at most dphi
/// with the local tangent on the other: T_arc cos(dphi) <= T_straight. The tension on the
/// wrap therefore exceeds the muscle force by at most 1/cos(s/r) - 1, (s/r)^2/2 to leading
/// order: 0.2 % for 1 mm elements on a 5 mm head.
fn discretisation_bound(s: f64, r: f64) -> f64 {
    1.0 / (s / r).cos() - 1.0
}

fn check_quarter_wrap(
    scene: &Scene,
    eq: &Equilibrium,
    f: f64,
    bound: f64,
    center: Point3<f64>,
    axis: Option<Vector3<f64>>,
) {
    // Frictionless contact: the tension is the same all along the string, up to the
    // discretisation bound.
    let mut worst: f64 = 0.0;
    for t in &eq.readout.tensions {
        worst = worst.max((t - f).abs() / f);
    }
    assert!(
        worst <= bound + 1e-9,
        "tension varies by {worst:e} of F, bound {bound:e}"
    );
    // The contact forces balance the two straight ends: magnitude 2 F sin(45 deg), pointing
    // into the corner (toward +x, +y).
    let resultant: Vector3<f64> = eq.readout.contact_forces.iter().sum();
    let expected = 2.0 * f * (45f64).to_radians().sin();
    assert!(
        (resultant.norm() - expected).abs() <= (bound + 1e-9) * expected,
        "resultant {resultant:?}"
    );
    let dir = Vector3::new(1.0, 1.0, 0.0).normalize();
    assert!((resultant.normalize() - dir).norm() <= bound + 1e-9);
    // Every contact force is normal to the surface, so none has a moment about the axis
    // (cylinder) or about the centre (sphere).
    let moment: Vector3<f64> = scene
        .contacts
        .iter()
        .zip(&eq.readout.contact_forces)
        .map(|(&[n, _], f)| (eq.positions[n] - center).cross(f))
        .sum();
    match axis {
        Some(a) => assert!(
            moment.dot(&a).abs() < 1e-9,
            "moment about the axis {moment:?}"
        ),
        None => assert!(moment.norm() < 1e-9, "moment about the centre {moment:?}"),
    }
    assert_global_balance(scene, eq, 1e-9);
}

#[test]
fn quarter_turn_around_a_cylinder() {
    let (r, f) = (5.0, 2.9);
    let cyl = Shape::Cylinder {
        start: [0.0, 0.0, -10.0],
        end: [0.0, 0.0, 10.0],
        radius: r,
    };
    for rest in [0.25, 1.0] {
        let (scene, eq) = quarter_wrap(cyl.clone(), r, f, rest);
        let bound = discretisation_bound(rest * 1.03, r);
        check_quarter_wrap(&scene, &eq, f, bound, Point3::origin(), Some(Vector3::z()));
        // The wrapped nodes sit on the surface, sunk by their contact force over kappa.
        for (&[n, _], c) in scene.contacts.iter().zip(&eq.readout.contact_forces) {
            if c.norm() > 0.0 {
                let radial = Vector3::new(eq.positions[n].x, eq.positions[n].y, 0.0).norm();
                assert!((r - radial - c.norm() / scene.kappa).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn quarter_turn_around_a_sphere() {
    let (r, f) = (5.4, 5.9);
    for rest in [0.25, 1.0] {
        let (scene, eq) = quarter_wrap(
            Shape::Sphere {
                center: [0.0; 3],
                radius: r,
            },
            r,
            f,
            rest,
        );
        let bound = discretisation_bound(rest * 1.03, r);
        check_quarter_wrap(&scene, &eq, f, bound, Point3::origin(), None);
        // The string stays in its plane (z = 0): a great circle is where a string on a
        // sphere rests.
        for x in &eq.positions {
            assert!(x.z.abs() < 1e-9);
        }
    }
}

/// Two muscles pull one junction, which a third string ties to a fixed node.
fn junction(f1: f64, f2: f64) -> (Scene, Equilibrium, [usize; 3]) {
    let mut b = Builder::new(1000.0);
    let anchor = b.node([0.0, 0.0, 0.0], true);
    let j = b.node([10.0, 0.0, 0.0], false);
    let m1 = b.node([20.0, 5.0, 0.0], false);
    let m2 = b.node([20.0, -5.0, 0.0], false);
    b.chain(
        anchor,
        j,
        &segment([0.0; 3], [10.0, 0.0, 0.0], 10),
        0.99,
        150.0,
    );
    b.chain(
        j,
        m1,
        &segment([10.0, 0.0, 0.0], [20.0, 5.0, 0.0], 10),
        1.1,
        80.0,
    );
    b.chain(
        j,
        m2,
        &segment([10.0, 0.0, 0.0], [20.0, -5.0, 0.0], 10),
        1.1,
        80.0,
    );
    b.load("M1", m1, f1, [200.0, 80.0, 0.0]);
    b.load("M2", m2, f2, [200.0, -60.0, 10.0]);
    let eq = solve(&b.scene, &tight()).unwrap();
    (b.scene, eq, [j, m1, m2])
}

#[test]
fn two_muscles_balance_at_their_junction() {
    let (f1, f2) = (2.9, 5.9);
    let (scene, eq, [j, _, _]) = junction(f1, f2);
    let t = &eq.readout.tensions;
    // Elements 0..10 tie the junction to the anchor, 10..20 go to M1, 20..30 to M2.
    for &ti in &t[10..20] {
        assert!((ti - f1).abs() < 1e-8);
    }
    for &ti in &t[20..30] {
        assert!((ti - f2).abs() < 1e-8);
    }
    // At the junction the two branches are straight lines to the muscle origins (each
    // branch is in line with its pull), so the anchor string carries their vector sum.
    let xj = eq.positions[j];
    let u1 = (Point3::new(200.0, 80.0, 0.0) - xj).normalize();
    let u2 = (Point3::new(200.0, -60.0, 10.0) - xj).normalize();
    let expected = (u1 * f1 + u2 * f2).norm();
    for &ti in &t[..10] {
        assert!(
            (ti - expected).abs() < 1e-8,
            "anchor tension {ti}, expected {expected}"
        );
    }
    assert_global_balance(&scene, &eq, 1e-9);
}

#[test]
fn a_switched_off_muscle_leaves_its_branch_slack() {
    let (scene, eq, _) = junction(2.9, 0.0);
    assert!(eq.minimum.converged());
    let t = &eq.readout.tensions;
    // The branch starts taut and relaxes to its rest length; what is left is below what
    // the residual tolerance can resolve.
    for &ti in &t[20..30] {
        assert!(ti < 1e-9, "the branch of the muscle at 0 N carries {ti} N");
    }
    for &ti in t[..10].iter().chain(&t[10..20]) {
        assert!((ti - 2.9).abs() < 1e-8);
    }
    assert_global_balance(&scene, &eq, 1e-9);
}

#[test]
fn warm_start_from_a_nearby_equilibrium_converges_faster() {
    let (scene, eq, _) = junction(2.9, 5.9);
    let mut scene2 = scene.clone();
    for l in &mut scene2.loads {
        l.force *= 1.05;
    }
    let mut solver = extensor_model::SceneSolver::new(&scene2);
    let cold = solver.solve(&scene2, None, &tight()).unwrap();
    let warm = solver
        .solve(&scene2, Some(&eq.positions), &tight())
        .unwrap();
    assert!(warm.minimum.iterations < cold.minimum.iterations);
    for (a, b) in warm.positions.iter().zip(&cold.positions) {
        assert!((a - b).norm() < 1e-7);
    }
    let _ = p([0.0; 3]);
}

#[test]
fn a_string_over_a_sphere_is_a_saddle_until_restrained() {
    // Any plane through the two ends of a string wrapped on a ball cuts the ball (the chord
    // passes through it); tilted away from the centre, the plane cuts a smaller circle, so
    // the string is shorter there: the symmetric wrap is a saddle, a band that slides off a
    // joint head (docs/design.md, "Lateral stability"). On a cylinder the same slide
    // changes nothing (neutral), and two side restraints make the ball stable.
    let (r, f) = (5.0, 2.9);
    let cyl = Shape::Cylinder {
        start: [0.0, 0.0, -10.0],
        end: [0.0, 0.0, 10.0],
        radius: r,
    };
    let (_, on_cylinder) = quarter_wrap(cyl, r, f, 0.5);
    assert_eq!(on_cylinder.minimum.stable, Some(true));
    let ball = Shape::Sphere {
        center: [0.0; 3],
        radius: r,
    };
    let (scene, on_ball) = quarter_wrap(ball, r, f, 0.5);
    assert_eq!(on_ball.minimum.stable, Some(false));
    // Restrain the node at the middle of the wrap with two ligaments to fixed nodes on
    // either side of the ball.
    let mut b = Builder { scene };
    let mid = b
        .scene
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, n)| !n.fixed)
        .min_by(|(_, p), (_, q)| {
            let d = |n: &extensor_model::scene::SceneNode| {
                (n.position[0] - n.position[1]).abs()
                    + (n.position[0].hypot(n.position[1]) - r).abs()
            };
            d(p).total_cmp(&d(q))
        })
        .map(|(i, _)| i)
        .unwrap();
    let m = b.scene.nodes[mid].position;
    for side in [-1.0, 1.0] {
        let anchor = b.node([0.3 * m[0], 0.3 * m[1], side * 8.0], true);
        let d = ((m[0] - 0.3 * m[0]).powi(2) + (m[1] - 0.3 * m[1]).powi(2) + 64.0).sqrt();
        b.element(mid, anchor, 0.98 * d, 50.0);
    }
    let restrained = solve(&b.scene, &tight()).unwrap();
    assert_eq!(restrained.minimum.stable, Some(true));
}

/// The penalty counts only between a cylinder's ends (docs/design.md, "The energy"), so the
/// energy jumps where a node crosses an end face, and a string pulled across that edge may
/// have no equilibrium (a flexor slipping off the end of a pulley in an ab/adducted finger
/// was such a case). When a solve stops there, the error names the node with the largest
/// residual and says that a node is caught on the end face of which obstacle. Here the
/// solve is stopped at its start (no iterations allowed), with a node 0.005 mm inside a
/// rod's end face.
#[test]
fn a_node_caught_on_a_cylinder_end_face_is_named() {
    let mut b = Builder::new(1000.0);
    let a = b.node([-5.0, 0.5, 9.995], true);
    let m = b.node([0.0, 0.5, 9.995], false);
    let c = b.node([5.0, 0.5, 14.0], true);
    b.element(a, m, 4.0, 50.0);
    b.element(m, c, 4.0, 50.0);
    let o = b.obstacle(
        "rod",
        "ground",
        Shape::Cylinder {
            start: [0.0, 0.0, 0.0],
            end: [0.0, 0.0, 10.0],
            radius: 1.0,
        },
    );
    b.contact_all(o);
    let opts = SolverOptions {
        max_iterations: 0,
        ..SolverOptions::default()
    };
    let err = solve(&b.scene, &opts).expect_err("no iterations allowed");
    let text = err.to_string();
    assert!(text.contains("at node n1"), "{text}");
    assert!(
        text.contains("node n1 is caught on an end face of obstacle rod"),
        "{text}"
    );
    let ModelError::NotConverged(nc) = err else {
        panic!("{text}")
    };
    assert_eq!(
        nc.last.iterations, 0,
        "the stages share the iteration budget"
    );
}
