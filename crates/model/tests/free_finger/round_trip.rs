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
