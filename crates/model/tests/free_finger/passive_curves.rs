//! The passive moment curves: their derivative against its analytic form and against finite
//! differences, the relaxed angles against the roots of the published cubics, the linear
//! continuation outside the used range, and the refusal of curves that are not restoring.

use extensor_model::ModelError;
use extensor_model::passive::{Curve, Outside, PassiveJoint, PassiveModel};

use super::common::*;

/// Kamper, Hornby, Rymer 2002, J Biomech 35:1581, table 2 (as transcribed in
/// data/passive/kamper2002.json): c3, c2, c1, c0 in N·m with θ in rad.
const KAMPER: [[f64; 4]; 3] = [
    [-0.071, 0.145, -0.154, 0.029],
    [0.056, 0.016, -0.132, 0.015],
    [-0.103, 0.102, -0.052, -0.019],
];

/// The real root of c3 t³ + c2 t² + c1 t + c0 nearest `t0`, by Newton's method on the
/// polynomial itself (independent of the crate's code).
fn cubic_root(c: [f64; 4], mut t: f64) -> f64 {
    for _ in 0..100 {
        let f = ((c[0] * t + c[1]) * t + c[2]) * t + c[3];
        let d = (3.0 * c[0] * t + 2.0 * c[1]) * t + c[2];
        t -= f / d;
    }
    t
}

#[test]
fn the_derivative_is_the_analytic_one_and_matches_finite_differences() {
    let passive = kamper();
    let knutson = PassiveJoint {
        // Knutson et al. 2000, J Biomech 33:1675: the MCP's intrinsic component, medians.
        curve: Curve::DoubleExponential {
            a1: 1.4,
            k1: 0.068,
            theta1: -18.0,
            a2: 1.6,
            k2: 0.092,
            theta2: 79.4,
        },
        range: (-30f64.to_radians(), 90f64.to_radians()),
        range_deg: (-30.0, 90.0),
        fit_range_deg: (-30.0, 90.0),
    };
    for (k, joint) in passive.joints.iter().enumerate() {
        let c = KAMPER[k];
        for deg in [-5.0, 0.0, 12.0, 30.0, 38.0] {
            let t: f64 = f64::to_radians(deg);
            // d/dθ (c3 θ³ + c2 θ² + c1 θ + c0) = 3 c3 θ² + 2 c2 θ + c1, N·m -> N·mm.
            let analytic = 1e3 * (3.0 * c[0] * t * t + 2.0 * c[1] * t + c[2]);
            let (_, slope) = joint.moment(t);
            assert!(
                (slope - analytic).abs() < 1e-9,
                "joint {k} at {deg}: {slope} vs {analytic}"
            );
            let h = 1e-5;
            let fd = (joint.moment(t + h).0 - joint.moment(t - h).0) / (2.0 * h);
            assert!(
                (fd - slope).abs() < 1e-5,
                "joint {k} at {deg}: {fd} vs {slope}"
            );
        }
    }
    for deg in [-20.0, 0.0, 45.0, 80.0] {
        let t: f64 = f64::to_radians(deg);
        // dM/dθ = (−k1 A1 e^(−k1 (θ−θ1)) − k2 A2 e^(k2 (θ−θ2))) N·cm/deg, x 10 x 180/π.
        let per_deg = -0.068 * 1.4 * (-0.068 * (deg + 18.0)).exp()
            - 0.092 * 1.6 * (0.092 * (deg - 79.4)).exp();
        let analytic = per_deg * 10.0 * 180.0 / std::f64::consts::PI;
        let (_, slope) = knutson.moment(t);
        assert!((slope - analytic).abs() < 1e-9 * analytic.abs().max(1.0));
        let h = 1e-5;
        let fd = (knutson.moment(t + h).0 - knutson.moment(t - h).0) / (2.0 * h);
        assert!(
            (fd - slope).abs() < 1e-5 * slope.abs().max(1.0),
            "{fd} vs {slope}"
        );
    }
    // The energy is the moment's potential: dU/dθ = −τ, inside and outside the used range.
    for joint in passive.joints.iter().chain([&knutson]) {
        for deg in [-40.0, -12.0, 0.0, 25.0, 50.0, 95.0] {
            let t: f64 = f64::to_radians(deg);
            let h = 1e-5;
            let du = (joint.energy(t + h) - joint.energy(t - h)) / (2.0 * h);
            let tau = joint.moment(t).0;
            assert!(
                (du + tau).abs() < 1e-5 * tau.abs().max(1.0),
                "{deg}: {du} vs {tau}"
            );
        }
    }
    // At θ = θ1 the first term vanishes: M = −A2 (e^(k2 (θ1 − θ2)) − 1) N·cm.
    let at_theta1 = knutson.moment(f64::to_radians(-18.0)).0;
    let expected = -1.6 * ((0.092f64 * (-18.0 - 79.4)).exp() - 1.0) * 10.0;
    assert!(
        (at_theta1 - expected).abs() < 1e-9,
        "{at_theta1} vs {expected}"
    );
}

#[test]
fn relaxed_angles_are_the_roots_of_the_published_cubics() {
    let passive = kamper();
    // MCP and PIP: the cubics' roots lie inside their used ranges.
    for k in [0, 1] {
        let root = cubic_root(KAMPER[k], 0.1);
        let relaxed = passive.joints[k].relaxed_angle().expect("a zero");
        assert!(
            (relaxed - root).abs() < 1e-9,
            "joint {k}: {relaxed} vs {root}"
        );
    }
    assert!((cubic_root(KAMPER[0], 0.1).to_degrees() - 13.40).abs() < 0.01);
    assert!((cubic_root(KAMPER[1], 0.1).to_degrees() - 6.64).abs() < 0.01);
    // DIP: the cubic's root, -13.37 deg, lies below the range (from -10 deg), so the model's
    // zero is the tangent's at -10 deg: θ = −10° − τ(−10°)/τ'(−10°).
    let c = KAMPER[2];
    assert!((cubic_root(c, -0.2).to_degrees() + 13.37).abs() < 0.01);
    let t = f64::to_radians(-10.0);
    let tau = ((c[0] * t + c[1]) * t + c[2]) * t + c[3];
    let slope = (3.0 * c[0] * t + 2.0 * c[1]) * t + c[2];
    let tangent_zero = t - tau / slope;
    let relaxed = passive.joints[2].relaxed_angle().expect("a zero");
    assert!(
        (relaxed - tangent_zero).abs() < 1e-9,
        "{relaxed} vs {tangent_zero}"
    );
    assert_eq!(passive.joints[2].outside(relaxed), Some(Outside::FitRange));
}

#[test]
fn outside_the_used_range_the_moment_continues_along_its_tangent() {
    let passive = kamper();
    let pip = &passive.joints[1];
    let end = f64::to_radians(40.0);
    let (tau, slope) = pip.moment(end);
    assert!(slope < 0.0, "restoring at the end of the range");
    for beyond in [45.0, 60.0, 90.0] {
        let t = f64::to_radians(beyond);
        let (m, s) = pip.moment(t);
        assert!((m - (tau + slope * (t - end))).abs() < 1e-9);
        assert_eq!(s, slope);
    }
    assert_eq!(pip.outside(f64::to_radians(50.0)), Some(Outside::UsedRange));
    assert_eq!(pip.outside(f64::to_radians(70.0)), Some(Outside::FitRange));
    assert_eq!(pip.outside(f64::to_radians(20.0)), None);
    // Continuous in value at both ends.
    for edge in [-10.0, 40.0] {
        let t = f64::to_radians(edge);
        let (a, _) = pip.moment(t - 1e-9);
        let (b, _) = pip.moment(t + 1e-9);
        assert!((a - b).abs() < 1e-6);
    }
}

fn parse(text: &str) -> Result<PassiveModel, ModelError> {
    PassiveModel::parse(text, "test.json")
}

fn file_with(pip_range: &str, extra: &str) -> String {
    format!(
        r#"{{"schema": "extensor-passive/1", "name": "t", "joints": {{
        "mcp_flexion": {{"curve": {{"kind": "none"}}, "fit_range_deg": [-10, 60], "range_deg": [-10, 60], "source": "s"}},
        "pip_flexion": {{"curve": {{"kind": "cubic", "c3": 0.056, "c2": 0.016, "c1": -0.132, "c0": 0.015}},
                        "fit_range_deg": [-10, 60], "range_deg": {pip_range}, "source": "s"}}
        {extra}}}}}"#
    )
}

const DIP: &str = r#", "dip_flexion": {"curve": {"kind": "none"}, "fit_range_deg": [-10, 60], "range_deg": [-10, 60], "source": "s"}"#;

#[test]
fn a_curve_that_is_not_restoring_in_its_range_is_refused() {
    assert!(parse(&file_with("[-10, 40]", DIP)).is_ok());
    // The PIP cubic's slope turns positive at 45.6 deg, inside its fit.
    let e = parse(&file_with("[-10, 60]", DIP)).unwrap_err().to_string();
    assert!(
        e.contains("joints.pip_flexion.range_deg") && e.contains("not restoring"),
        "{e}"
    );
    let e = parse(&file_with("[-10, 70]", DIP)).unwrap_err().to_string();
    assert!(
        e.contains("beyond the range the curve was fitted over"),
        "{e}"
    );
    let e = parse(&file_with("[-10, 40]", "")).unwrap_err().to_string();
    assert!(
        e.contains("joints.dip_flexion") && e.contains("missing"),
        "{e}"
    );
    let extra = format!(
        "{DIP}, \"mcp_abduction\": {{\"curve\": {{\"kind\": \"none\"}}, \"fit_range_deg\": [0, 1], \"range_deg\": [0, 1], \"source\": \"s\"}}"
    );
    let e = parse(&file_with("[-10, 40]", &extra))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joints.mcp_abduction") && e.contains("not a flexion joint"),
        "{e}"
    );
    let e = parse(&file_with("[40, -10]", DIP)).unwrap_err().to_string();
    assert!(e.contains("ordered"), "{e}");
    let e = parse(&file_with("[-10, 40]", DIP).replace("extensor-passive/1", "x/1"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("schema"), "{e}");
    let e = parse(&file_with("[-10, 40]", DIP).replace("\"c3\"", "\"c4\""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("test.json") && e.contains("c4"), "{e}");
}
