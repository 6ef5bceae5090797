//! Joint torques and the fingertip force: a string wrapped on a joint head gives torque F r;
//! the Jacobian is the derivative of the fingertip position; tau = J^T f round-trips; the
//! forces the network puts on the bones balance the muscle pulls.

use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;

use extensor_model::geometry::Shape;
use extensor_model::network::{Model, assemble};
use extensor_model::scene::{SceneFingertip, SceneJoint};
use extensor_model::skeleton::{Posture, SkeletonPose};
use extensor_model::wrench::{fingertip_force, position_jacobian};
use extensor_model::{SolverOptions, solve};
use nalgebra::{DVector, Point3, Vector3};

use crate::common::{Builder, arc, segment};

#[test]
fn string_hugging_a_joint_head_gives_torque_f_times_r() {
    // A sphere of radius r on the joint centre (the head of the proximal bone); the string
    // comes along +x over its top and turns down to a node fixed on the distal bone.
    let (r, f) = (5.4, 2.9);
    for wrap_deg in [30.0f64, 60.0, 90.0] {
        let end = FRAC_PI_2 - wrap_deg.to_radians();
        let mut b = Builder::new(2000.0);
        let exit = [r * end.cos(), r * end.sin(), 0.0];
        let tangent = [end.sin(), -end.cos(), 0.0];
        let anchor = [
            exit[0] + 15.0 * tangent[0],
            exit[1] + 15.0 * tangent[1],
            0.0,
        ];
        let muscle = b.node([-25.0, r, 0.0], false);
        let fixed = b.node(anchor, true);
        b.scene.nodes[fixed].body = Some("distal".into());
        let mut pts = segment([-25.0, r, 0.0], [0.0, r, 0.0], 100);
        pts.push([0.0, r, 0.0]);
        pts.extend(arc([0.0; 3], r, FRAC_PI_2, end, (wrap_deg / 2.0) as usize));
        pts.push(exit);
        pts.extend(segment(exit, anchor, 60));
        b.chain(muscle, fixed, &pts, 0.245, 50.0);
        let o = b.obstacle(
            "pip_head",
            "proximal",
            Shape::Sphere {
                center: [0.0; 3],
                radius: r,
            },
        );
        b.contact_all(o);
        b.load("M", muscle, f, [-300.0, r, 0.0]);
        b.scene.joints.push(SceneJoint {
            name: "pip_flexion".into(),
            center: [0.0; 3],
            axis: [0.0, 0.0, -1.0],
            distal_bodies: vec!["distal".into()],
        });
        let eq = solve(
            &b.scene,
            &SolverOptions {
                tolerance: 1e-9,
                ..Default::default()
            },
        )
        .unwrap();
        let tau = eq.readout.joint_torques["pip_flexion"];
        // The string over the dorsum extends the joint: the torque is -F r. The tension on
        // the wrap exceeds F by the node-contact discretisation (see analytic_cases), here
        // (s/r)^2/2 ~ 0.1 %.
        let tension = eq.readout.tensions.last().unwrap();
        assert!((tension - f).abs() < 2e-3 * f);
        assert!(
            (tau + tension * r).abs() < 2e-3 * f * r,
            "wrap {wrap_deg}: torque {tau}, F r = {}",
            f * r
        );
    }
}

fn skeleton() -> extensor_model::skeleton::SkeletonSpec {
    serde_json::from_str(include_str!("../../../../data/skeleton/middle_finger.json")).unwrap()
}

#[test]
fn jacobian_is_the_derivative_of_the_fingertip_position() {
    let sk = skeleton();
    for posture in [
        Posture::new(10.0, 10.0, 10.0),
        Posture {
            mcp: 45.0,
            pip: 45.0,
            dip: 10.0,
            abd: 12.0,
        },
    ] {
        let pose = SkeletonPose::new(&sk, posture);
        let joints: Vec<_> = pose
            .joints()
            .into_iter()
            .map(|j| (j.center, j.axis))
            .collect();
        let jac = position_jacobian(&joints, &pose.fingertip());
        let h = 1e-4;
        let bump = |k: usize, d: f64| {
            let mut p = posture;
            match k {
                0 => p.mcp += d,
                1 => p.abd += d,
                2 => p.pip += d,
                _ => p.dip += d,
            }
            SkeletonPose::new(&sk, p).fingertip()
        };
        for k in 0..4 {
            let fd = (bump(k, h) - bump(k, -h)) / (2.0 * h.to_radians());
            let col = jac.column(k);
            for r in 0..3 {
                assert!(
                    (fd[r] - col[r]).abs() < 1e-6,
                    "joint {k}: {fd:?} vs {col:?}"
                );
            }
        }
    }
}

#[test]
fn planar_three_link_round_trip() {
    // Three links in the x-y plane, all axes along -z: tau = J^T f and back.
    let centers = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(44.6, -7.7, 0.0),
        Point3::new(70.0, -16.0, 0.0),
    ];
    let tip = Point3::new(85.0, -25.0, 0.0);
    let joints: Vec<_> = centers.iter().map(|c| (*c, -Vector3::z())).collect();
    let jac = position_jacobian(&joints, &tip);
    let mut scene = Builder::new(1.0).scene;
    for (i, c) in centers.iter().enumerate() {
        scene.joints.push(SceneJoint {
            name: format!("j{i}"),
            center: (*c).into(),
            axis: [0.0, 0.0, -1.0],
            distal_bodies: vec![],
        });
    }
    scene.fingertip = Some(SceneFingertip {
        point: tip.into(),
        body: "distal".into(),
    });
    let f = Vector3::new(1.5, -4.0, 0.0);
    let tau = jac.transpose() * DVector::from_column_slice(f.as_slice());
    let by_name: BTreeMap<String, f64> = (0..3).map(|i| (format!("j{i}"), tau[i])).collect();
    let back = fingertip_force(&scene, &by_name).unwrap();
    assert!((back.force - f).norm() < 1e-10, "{:?}", back.force);
    assert!(back.torque_residual < 1e-9);
    // Pressing palmarly (toward -y) with the fingertip takes a flexion torque at every joint.
    let press = jac.transpose() * DVector::from_column_slice(&[0.0, -1.0, 0.0]);
    assert!(press.iter().all(|t| *t > 0.0), "{press:?}");
}

#[test]
fn forces_on_the_bones_balance_the_muscle_pulls() {
    let model = Model::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/models/demo.json"
    )))
    .unwrap();
    for posture in [
        Posture::new(10.0, 10.0, 10.0),
        Posture::new(30.0, 20.0, 0.0),
    ] {
        let loads = [("EDC".to_string(), 2.9)].into_iter().collect();
        let scene = assemble(&model, posture, &loads).unwrap();
        let eq = solve(&scene, &SolverOptions::default()).unwrap();
        // The muscles pull the network toward their origins; the network passes the pull
        // on to the bones. With the muscles' reactions at their origins (minus the pulls) the
        // forces on the skeleton sum to zero, up to the residual force on each free node.
        let on_bones: Vector3<f64> = eq.readout.body_loads.values().map(|b| b.resultant()).sum();
        let pulls: Vector3<f64> = eq.readout.muscle_forces.iter().sum();
        let free = scene.nodes.iter().filter(|n| !n.fixed).count() as f64;
        assert!(
            (on_bones - pulls).norm() < 1e-6 * free,
            "{on_bones:?} vs {pulls:?}"
        );
        assert!(pulls.norm() > 2.8);
    }
}
