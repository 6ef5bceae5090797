//! The second minimiser (L-BFGS) must find the same equilibrium as Newton on the same scenes.

use std::f64::consts::FRAC_PI_2;

use extensor_model::geometry::Shape;
use extensor_model::{Method, SolverOptions, solve};

use crate::common::{Builder, arc, segment};

#[test]
fn lbfgs_agrees_with_newton_on_a_wrapped_junction() {
    let r = 4.0;
    let mut b = Builder::new(1000.0);
    let fixed = b.node([-15.0, r, 0.0], true);
    let j = b.node([r, 0.0, 0.0], false);
    let m1 = b.node([r, -15.0, 3.0], false);
    let m2 = b.node([r + 5.0, -12.0, -4.0], false);
    let mut pts = segment([-15.0, r, 0.0], [0.0, r, 0.0], 12);
    pts.push([0.0, r, 0.0]);
    pts.extend(arc([0.0; 3], r, FRAC_PI_2, 0.0, 8));
    b.chain(fixed, j, &pts, 0.95, 120.0);
    b.chain(
        j,
        m1,
        &segment([r, 0.0, 0.0], [r, -15.0, 3.0], 12),
        1.2,
        100.0,
    );
    b.chain(
        j,
        m2,
        &segment([r, 0.0, 0.0], [r + 5.0, -12.0, -4.0], 12),
        1.0,
        60.0,
    );
    let o = b.obstacle(
        "rod",
        "ground",
        Shape::Cylinder {
            start: [0.0, 0.0, -8.0],
            end: [0.0, 0.0, 8.0],
            radius: r,
        },
    );
    b.contact_all(o);
    b.load("A", m1, 2.9, [r, -100.0, 10.0]);
    b.load("B", m2, 1.0, [40.0, -80.0, -20.0]);
    let newton = solve(
        &b.scene,
        &SolverOptions {
            tolerance: 1e-9,
            ..Default::default()
        },
    )
    .unwrap();
    let lbfgs = solve(
        &b.scene,
        &SolverOptions {
            method: Method::Lbfgs,
            tolerance: 1e-7,
            max_iterations: 200_000,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(lbfgs.minimum.method, Method::Lbfgs);
    assert!(lbfgs.minimum.max_residual < 1e-7);
    for (a, c) in newton.positions.iter().zip(&lbfgs.positions) {
        assert!((a - c).norm() < 1e-5, "positions differ: {a} vs {c}");
    }
    for (a, c) in newton.readout.tensions.iter().zip(&lbfgs.readout.tensions) {
        assert!((a - c).abs() < 1e-5, "tensions differ: {a} vs {c}");
    }
}
