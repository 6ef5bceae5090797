//! The free finger after the two classic lesions of the extensor mechanism, made with the
//! lesion module (`common::without`: `rupture:S` of each structure), under the EDC alone and
//! under the study's set (EDC, UI, RI, LU), all at 2.9 N, from the study's extension.
//!
//! - Mallet finger: the terminal tendon ruptured. With it goes everything of the network
//!   that reaches P3, so the network puts no torque on the DIP, and the DIP rests where its
//!   passive moment alone is zero, the passive curve's relaxed angle θ0. Intact, the
//!   terminal tendon's extension torque T (< 0) holds the DIP at θi, where the passive moment
//!   takes it up: τp(θi) = −T. The extension lag is θ0 − θi > 0, about −T / k for a passive
//!   stiffness k (data/passive/kamper2002.json: k ≈ 97 N·mm/rad below −10°), and the test
//!   finds θi from T and the passive curve alone.
//! - Boutonnière: the central slip (`medial_tendon`) and the triangular ligament cut. The
//!   medial tendon carries the EDC's and the intrinsics' extension torque to P2, so without
//!   it the PIP rests flexed further than intact.

use extensor_model::free_posture::{
    FreeFingerLoads, FreePosture, FreePostureOptions, solve_free_posture,
};
use extensor_model::network::{Loads, Model};
use extensor_model::passive::PassiveModel;
use extensor_model::skeleton::Posture;

use super::common::*;

fn rest(model: &Model, loads: &Loads, passive: &PassiveModel) -> FreePosture {
    let loads = FreeFingerLoads {
        muscles: loads.clone(),
        ..Default::default()
    };
    solve_free_posture(
        model,
        &loads,
        passive,
        Posture::new(10.0, 10.0, 10.0),
        &FreePostureOptions::default(),
    )
    .unwrap()
}

/// The angle (rad) at which the DIP's passive moment is `tau` (N·mm), by bisection.
fn passive_angle(passive: &PassiveModel, tau: f64) -> f64 {
    let (mut a, mut b) = (-1.5f64, 1.5f64);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if passive.joints[2].moment(m).0 > tau {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn mallet_finger_the_dip_rests_at_its_passive_zero_flexed_beyond_intact() {
    let passive = kamper();
    let intact = model("full");
    let mallet = without(&intact, &["terminal_tendon"]);
    let theta0 = passive.joints[2].relaxed_angle().unwrap().to_degrees();
    for loads in [edc(2.9), study(2.9)] {
        let healthy = rest(&intact, &loads, &passive);
        let lesioned = rest(&mallet, &loads, &passive);
        // Nothing reaches P3.
        assert_eq!(lesioned.evaluation.network_nmm[2], 0.0);
        let dip = lesioned.evaluation.posture.dip;
        // The tolerance (1e-3 N·mm) over the DIP's passive stiffness (97 N·mm/rad there):
        // 6e-4 deg.
        assert!(
            (dip - theta0).abs() < 0.01,
            "{loads:?}: DIP {dip} deg, passive zero {theta0}"
        );
        // Intact: the terminal tendon's torque T holds the DIP where τp(θi) = −T.
        let t = healthy.evaluation.network_nmm[2];
        assert!(t < 0.0, "the intact network extends the DIP: {t}");
        let theta_i = passive_angle(&passive, -t).to_degrees();
        let intact_dip = healthy.evaluation.posture.dip;
        assert!(
            (intact_dip - theta_i).abs() < 0.01,
            "{intact_dip} vs {theta_i}"
        );
        let lag = dip - intact_dip;
        assert!(
            lag > 0.0,
            "{loads:?}: the DIP droops: intact {intact_dip}, mallet {dip}"
        );
        assert!((lag - (theta0 - theta_i)).abs() < 0.02);
        eprintln!(
            "mallet {loads:?}: intact {:?}, mallet {:?}: lag {lag:.2} deg (T = {t:.2} N·mm)",
            healthy.evaluation.posture, lesioned.evaluation.posture
        );
    }
}

#[test]
fn boutonniere_the_pip_rests_flexed_further_than_intact() {
    let passive = kamper();
    let intact = model("full");
    let cut = without(&intact, &["medial_tendon", "triangular_ligament"]);
    for loads in [edc(2.9), study(2.9)] {
        let healthy = rest(&intact, &loads, &passive);
        let lesioned = rest(&cut, &loads, &passive);
        let (a, b) = (healthy.evaluation.posture, lesioned.evaluation.posture);
        assert!(
            b.pip > a.pip,
            "{loads:?}: PIP intact {} deg, boutonniere {} deg",
            a.pip,
            b.pip
        );
        eprintln!(
            "boutonniere {loads:?}: intact {a:?}, lesioned {b:?}; PIP torques {:.2} -> {:.2} N·mm, DIP {:.2} -> {:.2} N·mm",
            healthy.evaluation.network_nmm[1],
            lesioned.evaluation.network_nmm[1],
            healthy.evaluation.network_nmm[2],
            lesioned.evaluation.network_nmm[2]
        );
    }
}
