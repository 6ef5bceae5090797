//! The finger Jacobian and the fingertip force that balances the network's joint torques.
//!
//! With joint centres c_k, unit axes a_k (positive = flexion) and the fingertip at p, the
//! Jacobian of the fingertip position with respect to the joint angles (mm/rad) has columns
//! J_k = a_k x (p - c_k); the wrench Jacobian stacks a_k below them. If the network puts
//! torques tau on the joints and the finger is held still by a force at its tip, then
//! tau = J^T f, where f is the force the fingertip exerts on the world. So
//! f = (J^T)^+ tau (least squares when no force balances tau exactly; the residual is
//! reported).

use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::scene::Scene;

/// The fingertip force of an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct FingertipForce {
    /// Force the fingertip exerts on the world (N), global frame.
    pub force: Vector3<f64>,
    /// Sagittal projection (N): along the finger's sagittal x (distal at zero flexion) and y
    /// (dorsal) axes, in the plane normal to the MCP flexion axis.
    pub sagittal: [f64; 2],
    /// Full wrench (force N, moment N·mm about the fingertip) where the joints determine it
    /// (rank 6); `None` otherwise.
    pub wrench: Option<[f64; 6]>,
    /// |J^T f - tau| (N·mm): torque no fingertip force can balance.
    pub torque_residual: f64,
}

/// The 3 x n position Jacobian (mm/rad) for joints given as (centre, unit axis).
pub fn position_jacobian(
    joints: &[(Point3<f64>, Vector3<f64>)],
    tip: &Point3<f64>,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(3, joints.len());
    for (k, (c, a)) in joints.iter().enumerate() {
        j.set_column(k, &a.cross(&(tip - c)));
    }
    j
}

/// The 6 x n wrench Jacobian: linear rows (mm/rad) over angular rows (1/rad).
pub fn wrench_jacobian(joints: &[(Point3<f64>, Vector3<f64>)], tip: &Point3<f64>) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, joints.len());
    for (k, (c, a)) in joints.iter().enumerate() {
        let lin = a.cross(&(tip - c));
        for r in 0..3 {
            j[(r, k)] = lin[r];
            j[(r + 3, k)] = a[r];
        }
    }
    j
}

/// Least-squares solution of A x = b by SVD (the pseudo-inverse), and the rank of A.
fn pinv_solve(a: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, usize) {
    let svd = a.clone().svd(true, true);
    let tol = 1e-10 * svd.singular_values.max().max(1e-300);
    let rank = svd.singular_values.iter().filter(|s| **s > tol).count();
    let x = svd.solve(b, tol).expect("SVD with U and V");
    (x, rank)
}

/// The sagittal plane's axes (unit, global): the plane is normal to the MCP flexion axis (the
/// joint named `mcp_flexion`, else the first joint); its y axis is the global dorsal +y
/// projected into it, its x axis n x y (distal at zero flexion). `None` without joints.
pub fn sagittal_frame(scene: &Scene) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let j = scene
        .joints
        .iter()
        .find(|j| j.name == crate::skeleton::Joint::McpFlexion.name())
        .or(scene.joints.first())?;
    let n = Vector3::from(j.axis).normalize();
    let ey = (Vector3::y() - n * n.dot(&Vector3::y())).normalize();
    Some((n.cross(&ey), ey))
}

/// The long axis of the distal phalanx (from the DIP centre to the fingertip) in the
/// sagittal plane, as a unit vector (x distal, y dorsal); `None` if the scene has no
/// `dip_flexion` joint or fingertip.
pub fn distal_axis_sagittal(scene: &Scene) -> Option<[f64; 2]> {
    let (ex, ey) = sagittal_frame(scene)?;
    let dip = scene.joints.iter().find(|j| j.name == "dip_flexion")?;
    let tip = scene.fingertip.as_ref()?;
    let a = Vector3::from(tip.point) - Vector3::from(dip.center);
    let v = nalgebra::Vector2::new(a.dot(&ex), a.dot(&ey));
    (v.norm() > 0.0).then(|| {
        let u = v.normalize();
        [u.x, u.y]
    })
}

/// The fingertip force for `scene`'s joints and fingertip under joint torques `tau`
/// (N·mm, by joint name). `None` if the scene has no fingertip or no joints, or `tau` has
/// no torque for one of its joints.
pub fn fingertip_force(
    scene: &Scene,
    tau: &std::collections::BTreeMap<String, f64>,
) -> Option<FingertipForce> {
    let tip = Point3::from(scene.fingertip.as_ref()?.point);
    if scene.joints.is_empty() {
        return None;
    }
    let joints: Vec<(Point3<f64>, Vector3<f64>)> = scene
        .joints
        .iter()
        .map(|j| (Point3::from(j.center), Vector3::from(j.axis).normalize()))
        .collect();
    let t: Vec<f64> = scene
        .joints
        .iter()
        .map(|j| tau.get(&j.name).copied())
        .collect::<Option<_>>()?;
    let t = DVector::from_vec(t);
    let jp = position_jacobian(&joints, &tip);
    let (f, _) = pinv_solve(&jp.transpose(), &t);
    let force = Vector3::new(f[0], f[1], f[2]);
    let torque_residual = (jp.transpose() * &f - &t).norm();
    let jw = wrench_jacobian(&joints, &tip);
    let (w, rank) = pinv_solve(&jw.transpose(), &t);
    let wrench = (rank == 6).then(|| [w[0], w[1], w[2], w[3], w[4], w[5]]);
    let (ex, ey) = sagittal_frame(scene)?;
    Some(FingertipForce {
        force,
        sagittal: [force.dot(&ex), force.dot(&ey)],
        wrench,
        torque_residual,
    })
}
