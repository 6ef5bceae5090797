//! The free finger's stiffness K = −dr/dq: against central differences of the residual with
//! another step, symmetric (the network under constant muscle forces, the passive moments
//! and a constant fingertip force are conservative, so K is the Hessian of one energy), its
//! passive part the curves' analytic derivative, its external part the analytic derivative
//! of Jᵀ F; and the external torque's sign convention.

use extensor_model::free_posture::{Evaluation, FreeFinger, FreeFingerLoads, FreePostureOptions};
use extensor_model::skeleton::{Posture, SkeletonPose};
use nalgebra::Vector3;

use super::common::*;

fn moved(at: &Evaluation, j: usize, d: f64) -> Posture {
    let mut p = at.posture;
    match j {
        0 => p.mcp += d,
        1 => p.pip += d,
        _ => p.dip += d,
    }
    p
}

#[test]
fn the_stiffness_matches_finite_differences_of_the_residual() {
    let passive = kamper();
    let model = model("full");
    // A force on the fingertip pad pushing it dorsally and proximally (N, global frame).
    let force = [-0.5, 1.0, 0.0];
    let loads = FreeFingerLoads {
        muscles: study(2.9),
        fingertip_force_n: Some(force),
        ..Default::default()
    };
    let opts = FreePostureOptions::default();
    let mut finger = FreeFinger::new(&model, &loads, &passive, opts).unwrap();
    let q = Posture::new(30.0, 30.0, 20.0);
    let at = finger.evaluate(q, None).unwrap();
    let k = finger.stiffness(&at, opts.difference_step_deg).unwrap();
    // Central differences of the whole residual with a step four times as long, each side a
    // warm solve from the equilibrium at q (so both follow its branch).
    let h: f64 = 1.0;
    for j in 0..3 {
        let plus = finger.evaluate(moved(&at, j, h), Some(&at)).unwrap();
        let minus = finger.evaluate(moved(&at, j, -h), Some(&at)).unwrap();
        for i in 0..3 {
            let fd = -(plus.residual_nmm[i] - minus.residual_nmm[i]) / (2.0 * h.to_radians());
            let got = k.total[i][j];
            // Truncation of a central difference is h²/6 τ''' ~ (0.017 rad)² x 1e3 N·mm/rad³
            // ~ 0.05 N·mm/rad; contacts that open or close within the step add more. 2 % of
            // the largest entry or 1 N·mm/rad.
            let tol = (0.02 * k.eigenvalues[2]).max(1.0);
            assert!(
                (fd - got).abs() < tol,
                "K[{i}][{j}] = {got}, differences {fd}"
            );
        }
    }
    // The energy's derivative is −r (the envelope theorem for the network, the passive
    // moments' integral, −F·p and −offset·q): central differences of the same step.
    for j in 0..3 {
        let plus = finger.evaluate(moved(&at, j, h), Some(&at)).unwrap();
        let minus = finger.evaluate(moved(&at, j, -h), Some(&at)).unwrap();
        let de = (plus.energy_nmm - minus.energy_nmm) / (2.0 * h.to_radians());
        // Truncation h²/6 Φ''' with Φ''' ~ dK/dq ~ 1e3 N·mm/rad²: ~0.05 N·mm.
        assert!(
            (de + at.residual_nmm[j]).abs() < 0.2 + 0.01 * at.residual_nmm[j].abs(),
            "joint {j}: dE/dq {de}, residual {}",
            at.residual_nmm[j]
        );
    }
    // Symmetric to the differences' error.
    assert!(k.asymmetry < 0.02 * k.eigenvalues[2], "{:?}", k.total);
    // Passive part: −dτ/dθ of each curve, on the diagonal.
    let angles = [q.mcp, q.pip, q.dip].map(f64::to_radians);
    for (i, &angle) in angles.iter().enumerate() {
        for j in 0..3 {
            let want = if i == j {
                -passive.joints[i].moment(angle).1
            } else {
                0.0
            };
            assert_eq!(k.passive[i][j], want);
        }
    }
    // External part. With all flexion axes parallel (no ab/adduction), a_k x (p − c_k) is
    // the column J_k; turning joint j moves p, and c_k when j < k, about a_j, so
    // d(p − c_k)/dq_j = a_j x (p − c_k) for j <= k and a_j x (p − c_j) for j > k, and
    // K_ext[k][j] = −F · (a_k x d(p − c_k)/dq_j).
    let pose = SkeletonPose::new(&model.skeleton, q);
    let joints: Vec<_> = pose
        .joints()
        .into_iter()
        .filter(|j| j.name != "mcp_abduction")
        .collect();
    let p = pose.fingertip();
    let f = Vector3::from(force);
    for kk in 0..3 {
        for j in 0..3 {
            let arm = if j <= kk {
                p - joints[kk].center
            } else {
                p - joints[j].center
            };
            let d = joints[j].axis.cross(&arm);
            let want = -f.dot(&joints[kk].axis.cross(&d));
            assert!(
                (k.external[kk][j] - want).abs() < 1e-3 * want.abs().max(1.0),
                "K_ext[{kk}][{j}] {} vs {want}",
                k.external[kk][j]
            );
        }
    }
}

#[test]
fn a_force_pushing_the_fingertip_dorsally_extends_every_joint() {
    let passive = kamper();
    let model = model("full");
    let q = Posture::new(0.0, 0.0, 0.0);
    let base = FreeFingerLoads {
        muscles: edc(2.9),
        ..Default::default()
    };
    let pushed = FreeFingerLoads {
        fingertip_force_n: Some([0.0, 1.0, 0.0]),
        ..base.clone()
    };
    let opts = FreePostureOptions::default();
    let at = FreeFinger::new(&model, &pushed, &passive, opts)
        .unwrap()
        .evaluate(q, None)
        .unwrap();
    // In the straight finger J_k = a_k x (p − c_k) = (−z) x (L_k x) = −L_k y, with L_k the
    // distance from joint k to the tip along x, so Jᵀ F = −L_k F_y: 1 N dorsal gives
    // −L_k N·mm.
    let pose = SkeletonPose::new(&model.skeleton, q);
    let tip = pose.fingertip();
    let centers: Vec<_> = pose
        .joints()
        .into_iter()
        .filter(|j| j.name != "mcp_abduction")
        .map(|j| j.center)
        .collect();
    for (k, center) in centers.iter().enumerate() {
        let want = -(tip.x - center.x);
        assert!(
            (at.external_nmm[k] - want).abs() < 1e-9,
            "{} vs {want}",
            at.external_nmm[k]
        );
    }
    // And the free finger pushed so rests more extended at every joint than unpushed.
    let free = |loads: &FreeFingerLoads| {
        FreeFinger::new(&model, loads, &passive, opts)
            .unwrap()
            .solve(Posture::new(10.0, 10.0, 10.0))
            .unwrap()
            .evaluation
            .posture
    };
    let (a, b) = (free(&base), free(&pushed));
    assert!(
        b.mcp < a.mcp && b.pip < a.pip && b.dip < a.dip,
        "{a:?} then {b:?}"
    );
}
