//! The round trip: at an intact model's posture q0 under the study's loads, a constant torque
//! offset makes q0 a rest (offset = −(network + passive)(q0), the network solved from its
//! drape at q0); the free-posture solve from q0 ± 20° on every joint must return q0. What it
//! pins: the outer Newton iteration converges from starts 20° away, and its last cold solve
//! is the question's equilibrium (the one the offset was computed on), so the rest is q0
//! itself and not a neighbour on another branch of the network's equilibria.

use extensor_model::free_posture::{FreeFinger, FreeFingerLoads, FreePostureOptions};
use extensor_model::skeleton::Posture;

use super::common::*;

#[test]
fn the_solve_returns_the_posture_its_offset_balances() {
    let passive = kamper();
    let model = model("full");
    let q0 = Posture::new(30.0, 40.0, 20.0);
    let opts = FreePostureOptions::default();
    let mut loads = FreeFingerLoads {
        muscles: study(2.9),
        ..Default::default()
    };
    let at_q0 = FreeFinger::new(&model, &loads, &passive, opts)
        .unwrap()
        .evaluate(q0, None)
        .unwrap();
    loads.offset_nmm = std::array::from_fn(|k| -(at_q0.network_nmm[k] + at_q0.passive_nmm[k]));
    // The stiffness at q0 is at least ~50 N·mm/rad on every eigenvector (the free finger's
    // smallest eigenvalue over the study's rests), so a residual below the tolerance of
    // 1e-3 N·mm leaves each angle within 1e-3 / 50 rad = 1.2e-3 deg of q0: 0.01 deg is ten
    // times that.
    let tolerance_deg = 0.01;
    for d in [
        [20.0, 20.0, 20.0],
        [-20.0, -20.0, -20.0],
        [20.0, -20.0, 20.0],
        [-20.0, 20.0, -20.0],
    ] {
        let start = Posture::new(q0.mcp + d[0], q0.pip + d[1], q0.dip + d[2]);
        let mut finger = FreeFinger::new(&model, &loads, &passive, opts).unwrap();
        let rest = finger.solve(start).unwrap();
        let p = rest.evaluation.posture;
        for (got, want, joint) in [
            (p.mcp, q0.mcp, "mcp"),
            (p.pip, q0.pip, "pip"),
            (p.dip, q0.dip, "dip"),
        ] {
            assert!(
                (got - want).abs() < tolerance_deg,
                "from {start:?}: {joint} {got} deg, expected {want} deg"
            );
        }
        assert!(rest.evaluation.max_residual_nmm() < opts.tolerance_nmm);
        assert!(rest.stiffness.stable(), "{:?}", rest.stiffness.eigenvalues);
        assert!(rest.iterations >= 1, "it moved from {start:?}");
    }
}

/// Reliability of the outer iteration: from starts at the corners of a box spanning the
/// finger's working range (MCP and PIP 0 or 90°, DIP 0 or 60°), through the flexed region
/// where the network's torques destabilise the joints (the interossei's MCP flexion torque
/// grows with flexion, the DIP's extension torque with extension), the full model under the
/// study's loads reaches one rest. (Over a 4 x 4 x 3 grid of starts, 0-90°, 0-90°, 0-60°, on
/// both models under the EDC alone and under the study's set, all 192 solves converged to
/// their model's rest within 0.0024°; that takes a minute, this an eighth of it.)
#[test]
fn it_converges_from_the_corners_of_the_range_to_one_rest() {
    let passive = kamper();
    let model = model("full");
    let loads = FreeFingerLoads {
        muscles: study(2.9),
        ..Default::default()
    };
    let opts = FreePostureOptions::default();
    let mut rests = Vec::new();
    for mcp in [0.0, 90.0] {
        for pip in [0.0, 90.0] {
            for dip in [0.0, 60.0] {
                let start = Posture::new(mcp, pip, dip);
                let rest = FreeFinger::new(&model, &loads, &passive, opts)
                    .unwrap()
                    .solve(start)
                    .unwrap_or_else(|e| panic!("from {start:?}: {e}"));
                assert!(rest.stiffness.stable());
                rests.push(rest.evaluation.posture);
            }
        }
    }
    // Each rest lies within tolerance / smallest eigenvalue (1e-3 N·mm / 50 N·mm/rad,
    // 1.2e-3 deg) of the exact one, so two within 2.4e-3 deg: 0.01 deg allows four times that.
    for p in &rests {
        for (a, b) in [
            (p.mcp, rests[0].mcp),
            (p.pip, rests[0].pip),
            (p.dip, rests[0].dip),
        ] {
            assert!((a - b).abs() < 0.01, "{p:?} vs {:?}", rests[0]);
        }
    }
}
