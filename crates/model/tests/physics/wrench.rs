//! The fingertip force and wrench (`extensor_model::wrench`) against cases solved on paper
//! and against least-squares solves done here independently of the crate's SVD: the
//! Jacobian from finite differences of the chain's forward kinematics (rotating the tip
//! about each joint's axis), the force from the normal equations by Cholesky.
//!
//! The statics: a force f that the fingertip at p exerts on the world is balanced by the
//! joint torques tau_k = a_k . ((p - c_k) x f), the moment of f about joint k's axis; a
//! moment m at the tip adds a_k . m.

use std::collections::BTreeMap;

use extensor_model::scene::{SceneFingertip, SceneJoint};
use extensor_model::wrench::{distal_axis_sagittal, fingertip_force, sagittal_frame};
use nalgebra::{DMatrix, DVector, Matrix2, Point3, Rotation3, Unit, Vector2, Vector3};

use crate::common::Builder;

/// A scene with only joints (name, centre mm, axis) and a fingertip (mm).
fn chain(joints: &[(&str, [f64; 3], [f64; 3])], tip: [f64; 3]) -> extensor_model::Scene {
    let mut b = Builder::new(1.0);
    b.scene.joints = joints
        .iter()
        .map(|(name, center, axis)| SceneJoint {
            name: (*name).into(),
            center: *center,
            axis: *axis,
            distal_bodies: vec![],
        })
        .collect();
    b.scene.fingertip = Some(SceneFingertip {
        point: tip,
        body: "distal".into(),
    });
    b.scene
}

fn torques(names: &[&str], tau: &[f64]) -> BTreeMap<String, f64> {
    names
        .iter()
        .map(|n| n.to_string())
        .zip(tau.iter().copied())
        .collect()
}

#[track_caller]
fn assert_close(got: &[f64], expected: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), expected.len(), "{what}");
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!(
            (g - e).abs() <= tol,
            "{what}[{k}]: got {g}, expected {e} (tolerance {tol})"
        );
    }
}

/// The 3 x n position Jacobian by central differences: the tip rotated by +-h about each
/// joint's axis through its centre (exact for a rotation to O(h^2) of |p - c|: 1e-9 mm/rad
/// here with h = 1e-5 and lengths under 100 mm).
fn jacobian_by_rotation(joints: &[(&str, [f64; 3], [f64; 3])], tip: [f64; 3]) -> DMatrix<f64> {
    let h = 1e-5;
    let p = Point3::from(tip);
    let mut j = DMatrix::zeros(3, joints.len());
    for (k, (_, c, a)) in joints.iter().enumerate() {
        let c = Point3::from(*c);
        let axis = Unit::new_normalize(Vector3::from(*a));
        let turned = |t: f64| c + Rotation3::from_axis_angle(&axis, t) * (p - c);
        j.set_column(k, &((turned(h) - turned(-h)) / (2.0 * h)));
    }
    j
}

/// Two links in a plane tilted about the global x axis: every flexion axis is
/// n = (0, -0.6, -0.8) (given 2.5 times too long: the read-out normalises it), so the sagittal
/// axes are ey = (0, 0.8, -0.6) (+y less its component along n) and ex = n x ey = (1, 0, 0),
/// and a positive (flexing) turn about n takes ex to -ey, distal to palmar. With the MCP at
/// the origin, the PIP at 30 ex and the tip at 30 ex - 20 ey (PIP flexed 90 degrees), a
/// force (fx, fy) in the plane has moments -20 fx - 30 fy about the MCP and -20 fx about the
/// PIP. Flexing torques of 100 and 40 N mm are balanced by fx = -2 N and
/// fy = (100 - 40) / -30 = -2 N, exactly, with no residual: the tip pushes proximally and
/// palmarly, globally (-2, -1.6, 1.2) N. The component along n moves no joint, so the
/// least-squares (minimum-norm) answer has none. Two joints cannot hold a moment in three
/// dimensions, so there is no full wrench.
#[test]
fn two_link_chain_balances_the_force_solved_on_paper() {
    let n = [0.0, -1.5, -2.0];
    let (ex, ey) = (Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.8, -0.6));
    let pip: Vector3<f64> = ex * 30.0;
    let tip: Vector3<f64> = pip - ey * 20.0;
    let scene = chain(
        &[("mcp_flexion", [0.0; 3], n), ("pip_flexion", pip.into(), n)],
        tip.into(),
    );
    let out = fingertip_force(
        &scene,
        &torques(&["mcp_flexion", "pip_flexion"], &[100.0, 40.0]),
    )
    .unwrap();
    assert_close(out.force.as_slice(), &[-2.0, -1.6, 1.2], 1e-12, "force (N)");
    assert_close(&out.sagittal, &[-2.0, -2.0], 1e-12, "sagittal force (N)");
    assert!(out.torque_residual < 1e-11, "{}", out.torque_residual);
    assert_eq!(out.wrench, None);
}

/// Three links flexed 20, 50 and 30 degrees about -z, toward -y (lengths 45, 27 and 20 mm;
/// the sagittal axes are then x and y), carry three
/// torques that no force in the plane balances exactly (three equations, two unknowns).
/// The read-out's force must be the least-squares one: checked against the normal equations
/// (J J^T) f = J tau solved by Cholesky in the plane, with J from finite differences of the
/// forward kinematics, and its residual must be |J^T f - tau| of that f, orthogonal to
/// the columns of J^T (the least-squares condition J (J^T f - tau) = 0).
#[test]
fn three_link_chain_force_is_the_least_squares_one_of_the_normal_equations() {
    let z = [0.0, 0.0, -1.0];
    let (lengths, angles) = ([45.0, 27.0, 20.0], [20f64, 50.0, 30.0]);
    let mut points = vec![[0.0; 3]];
    let mut heading = 0.0;
    for (l, a) in lengths.iter().zip(angles) {
        heading -= a.to_radians();
        let last = points[points.len() - 1];
        points.push([
            last[0] + l * heading.cos(),
            last[1] + l * heading.sin(),
            0.0,
        ]);
    }
    let names = ["mcp_flexion", "pip_flexion", "dip_flexion"];
    let joints: Vec<_> = (0..3).map(|k| (names[k], points[k], z)).collect();
    let scene = chain(&joints, points[3]);
    let tau = [120.0, 60.0, 15.0];
    let out = fingertip_force(&scene, &torques(&names, &tau)).unwrap();
    // Torques that name only two of the three joints give no force (not a panic).
    assert!(fingertip_force(&scene, &torques(&names[..2], &tau[..2])).is_none());

    let j = jacobian_by_rotation(&joints, points[3]);
    assert!(
        j.row(2).norm() < 1e-9,
        "a planar chain moves its tip in the plane"
    );
    let jp = j.rows(0, 2).into_owned(); // 2 x 3
    let t = DVector::from_column_slice(&tau);
    let normal: Matrix2<f64> = (&jp * jp.transpose()).fixed_view::<2, 2>(0, 0).into_owned();
    let rhs: Vector2<f64> = (&jp * &t).fixed_rows::<2>(0).into_owned();
    let f = normal
        .cholesky()
        .expect("J J^T is positive definite")
        .solve(&rhs);
    let residual = jp.transpose() * DVector::from_column_slice(f.as_slice()) - &t;

    // J is good to 1e-9 mm/rad, so f to ~1e-9 relative; forces are ~1 N.
    assert_close(out.force.as_slice(), &[f.x, f.y, 0.0], 1e-8, "force (N)");
    assert_close(&out.sagittal, &[f.x, f.y], 1e-8, "sagittal force (N)");
    assert!(residual.norm() > 1.0, "the torques are not balanceable");
    assert!(
        (out.torque_residual - residual.norm()).abs() < 1e-7 * residual.norm(),
        "residual {} against {}",
        out.torque_residual,
        residual.norm()
    );
    assert!((&jp * &residual).norm() < 1e-7 * tau[0] * lengths[0]);
}

/// Six joints whose moments are read off by hand: three axes x, y, z through the tip
/// (tau = m_x, m_y, m_z: a force at the tip has no moment about them), two through a
/// point 10 mm behind it along x (axis y: m_y - 10 f_z; axis z: m_z + 10 f_y) and one
/// through a point 10 mm behind it along y (axis z: m_z - 10 f_x). The wrench
/// f = (1, -2, 3) N, m = (50, -20, 40) N mm needs tau = (50, -20, 40, -50, 20, 30), and
/// six independent rows determine it. The force alone (no moment allowed) is then only a
/// least-squares fit, checked against the normal equations of the finite-difference
/// Jacobian by Cholesky.
#[test]
fn six_joints_determine_the_wrench_solved_on_paper() {
    let tip = [10.0, 20.0, 5.0];
    let bx = [0.0, 20.0, 5.0];
    let by = [10.0, 10.0, 5.0];
    let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let names = ["mcp_flexion", "r1", "r2", "r3", "r4", "r5"];
    let joints = [
        (names[0], tip, z),
        (names[1], tip, x),
        (names[2], tip, y),
        (names[3], bx, y),
        (names[4], bx, z),
        (names[5], by, z),
    ];
    let scene = chain(&joints, tip);
    let tau = [40.0, 50.0, -20.0, -50.0, 20.0, 30.0];
    let out = fingertip_force(&scene, &torques(&names, &tau)).unwrap();
    let wrench = out.wrench.expect("six independent joints");
    // The 6 x 6 Jacobian's condition number is 10.2 (singular values 0.99-10.1); nalgebra's
    // SVD, iterated to its own convergence test, gives this wrench to ~1e-12 of its 50 N mm
    // (not the ~1e-14 that the conditioning alone would allow), so 1e-9 absolute.
    assert_close(
        &wrench,
        &[1.0, -2.0, 3.0, 50.0, -20.0, 40.0],
        1e-9,
        "wrench",
    );

    let j = jacobian_by_rotation(&joints, tip);
    let t = DVector::from_column_slice(&tau);
    let f = (&j * j.transpose())
        .cholesky()
        .expect("three independent force directions")
        .solve(&(&j * &t));
    assert_close(out.force.as_slice(), f.as_slice(), 1e-8, "force alone (N)");
    let residual = (j.transpose() * &f - &t).norm();
    assert!((out.torque_residual - residual).abs() < 1e-7 * residual);
    // A pure force (m = 0) is balanced exactly by the force read-out and the wrench alike:
    // tau = (0, 0, 0, -30, -20, -10) for f = (1, -2, 3).
    let tau = [0.0, 0.0, 0.0, -30.0, -20.0, -10.0];
    let out = fingertip_force(&scene, &torques(&names, &tau)).unwrap();
    assert_close(
        out.force.as_slice(),
        &[1.0, -2.0, 3.0],
        1e-11,
        "pure force (N)",
    );
    assert_close(
        &out.wrench.unwrap(),
        &[1.0, -2.0, 3.0, 0.0, 0.0, 0.0],
        1e-9,
        "pure force's wrench",
    );
    assert!(out.torque_residual < 1e-10);
}

/// The sagittal frame is normal to the joint named `mcp_flexion` wherever it is listed, and
/// to the first joint without one: for n = (0, -0.6, -0.8), ey is +y less its component
/// along n, (0, 0.64, -0.48) / 0.8 = (0, 0.8, -0.6), and ex = n x ey = (1, 0, 0). The distal
/// phalanx from the DIP at (5, 2, 1) to a tip 3 ex + 4 ey further is (0.6, 0.8) in it.
#[test]
fn sagittal_frame_is_normal_to_the_mcp_axis() {
    let n = [0.0, -0.6, -0.8];
    let dip = [5.0, 2.0, 1.0];
    let tip = [5.0 + 3.0, 2.0 + 4.0 * 0.8, 1.0 - 4.0 * 0.6];
    let scene = chain(
        &[
            ("mcp_abduction", [0.0; 3], [1.0, 0.0, 0.0]),
            ("mcp_flexion", [0.0; 3], n),
            ("dip_flexion", dip, [0.0, 0.0, 1.0]),
        ],
        tip,
    );
    let (ex, ey) = sagittal_frame(&scene).unwrap();
    assert_close(ex.as_slice(), &[1.0, 0.0, 0.0], 1e-15, "ex");
    assert_close(ey.as_slice(), &[0.0, 0.8, -0.6], 1e-15, "ey");
    assert_close(
        &distal_axis_sagittal(&scene).unwrap(),
        &[0.6, 0.8],
        1e-15,
        "distal axis",
    );

    let unnamed = chain(&[("a", [0.0; 3], n), ("b", [0.0; 3], [1.0, 0.0, 0.0])], tip);
    let (ex, ey) = sagittal_frame(&unnamed).unwrap();
    assert_close(
        ex.as_slice(),
        &[1.0, 0.0, 0.0],
        1e-15,
        "ex of the first joint",
    );
    assert_close(
        ey.as_slice(),
        &[0.0, 0.8, -0.6],
        1e-15,
        "ey of the first joint",
    );
    assert_eq!(distal_axis_sagittal(&unnamed), None, "no dip_flexion joint");
}
