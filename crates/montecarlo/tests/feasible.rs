//! The feasible force sets' points on the real models and on a network whose answer is known:
//! the trivial model's tendon-force set is a rectangle (its medial tendon depends on the EDC
//! alone, its terminal tendon on the intrinsics alone), the full-loading point and the
//! origin are vertices of the hulls, and a linear network's set scales as the load squared.

use std::path::Path;

use extensor_model::SolverOptions;
use extensor_model::network::{Model, ModelFile};
use extensor_model::skeleton::{Posture, SkeletonSpec};
use extensor_montecarlo::feasible::{Pattern, PatternSet, solve_patterns};
use extensor_stats::{convex_hull, polygon_area};

fn model(name: &str) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/models");
    Model::load(&dir.join(format!("{name}.json"))).unwrap()
}

fn study_muscles() -> Vec<String> {
    ["EDC", "UI", "RI", "LU"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

fn patterns(m: &Model, posture: Posture, load: f64, tolerance: f64) -> PatternSet {
    let opts = SolverOptions {
        tolerance,
        ..SolverOptions::default()
    };
    let set = solve_patterns(
        m,
        posture,
        load,
        &study_muscles(),
        "medial_tendon",
        "terminal_tendon",
        &opts,
        None,
    )
    .unwrap();
    assert!(set.failures.is_empty(), "{:?}", set.failures);
    assert_eq!(set.points.len(), 16);
    set
}

/// In the trivial model no structure joins a lateral band to the medial band, so the medial
/// tendon carries the EDC's force whatever the intrinsics do, and the terminal tendon the
/// intrinsics' whatever the EDC does: the 16 points lie on two vertical lines (medial = 0
/// and medial = m) with the same terminal forces on both, and the hull is the rectangle
/// m x t_max. "The same" is to the solver's tolerance: solved to 1e-9 N (each pattern from
/// its own drape), the forces agree to 1e-6 N. (At the default 1e-6 N they may differ
/// by up to 5e-4 N: the lateral bands' position along pulley b is held only by the weak
/// guides, so a residual of 1e-6 N leaves them 1e-3 mm from where they would rest.)
#[test]
fn the_trivial_models_tendon_set_is_a_rectangle() {
    let m = model("trivial");
    for posture in [
        Posture::new(10.0, 10.0, 10.0),
        Posture::new(90.0, 90.0, 80.0),
    ] {
        let set = patterns(&m, posture, 2.9, 1e-9);
        let by = |p: &str| {
            let p: Pattern = p.parse().unwrap();
            set.points.iter().find(|x| x.pattern == p).unwrap()
        };
        let m_edc = by("1000").medial_n;
        assert!(m_edc > 2.0, "{m_edc}");
        for p in &set.points {
            let edc_on = p.pattern.is_on(0);
            let want = if edc_on { m_edc } else { 0.0 };
            assert!(
                (p.medial_n - want).abs() < 1e-6,
                "{}: medial {} vs {want}",
                p.pattern,
                p.medial_n
            );
            let partner = format!(
                "{}{}",
                if edc_on { '0' } else { '1' },
                &p.pattern.to_string()[1..]
            );
            let q = by(&partner);
            assert!(
                (p.terminal_n - q.terminal_n).abs() < 1e-6,
                "{} vs {partner}: {} vs {}",
                p.pattern,
                p.terminal_n,
                q.terminal_n
            );
        }
        let t_max = set.points.iter().map(|p| p.terminal_n).fold(0.0, f64::max);
        let pts: Vec<[f64; 2]> = set
            .points
            .iter()
            .map(|p| [p.medial_n, p.terminal_n])
            .collect();
        let area = polygon_area(&convex_hull(&pts));
        assert!(
            (area - m_edc * t_max).abs() < 1e-6 * area,
            "{area} vs {}",
            m_edc * t_max
        );
    }
}

/// For both models at the study's three postures: the full-loading point is the far corner
/// of the tendon set, no pattern's medial plus terminal force above its own (to the
/// solver's 1e-6 N on each: every muscle adds tension to the tendons it reaches), and a
/// vertex of both hulls (tendon and fingertip), not a point inside them; and the origin
/// (all muscles off) is a vertex of the tendon hull (no pattern pulls a tendon below zero,
/// every force is a tension).
#[test]
fn the_full_loading_point_is_a_vertex_of_every_hull_and_the_origin_too() {
    for name in ["full", "trivial"] {
        let m = model(name);
        for posture in [
            Posture::new(10.0, 10.0, 10.0),
            Posture::new(45.0, 45.0, 10.0),
            Posture::new(90.0, 90.0, 80.0),
        ] {
            let set = patterns(&m, posture, 2.9, 1e-6);
            let full = set.points.iter().find(|p| p.pattern.is_all_on()).unwrap();
            let tendon: Vec<[f64; 2]> = set
                .points
                .iter()
                .map(|p| [p.medial_n, p.terminal_n])
                .collect();
            let tip: Vec<[f64; 2]> = set.points.iter().map(|p| p.tip_sagittal_n).collect();
            let th = convex_hull(&tendon);
            let fh = convex_hull(&tip);
            let sum = full.medial_n + full.terminal_n;
            for p in &set.points {
                assert!(
                    p.medial_n + p.terminal_n <= sum + 2e-6,
                    "{name} {posture:?}: pattern {} pulls the tendons harder than all four",
                    p.pattern
                );
            }
            assert!(
                th.contains(&[full.medial_n, full.terminal_n]),
                "{name} {posture:?}: full loading not a vertex of {th:?}"
            );
            assert!(
                fh.contains(&full.tip_sagittal_n),
                "{name} {posture:?}: full loading not a vertex of {fh:?}"
            );
            assert!(
                th.contains(&[0.0, 0.0]),
                "{name} {posture:?}: origin not a vertex of {th:?}"
            );
        }
    }
}

/// Two muscles, each pulling its own straight string to its own attachment (one named
/// `medial_tendon`, one `terminal_tendon`): each tendon's force is its muscle's, exactly
/// linear, so the four points are (0, 0), (F, 0), (0, F), (F, F), the area F^2, and doubling
/// the load scales the area by 4. Each force is the muscle's to the residual tolerance
/// (1e-6 N), so the area is F^2 to 2 F 1e-6 and the ratio 4 to 4 x 2e-6 / F.
#[test]
fn a_linear_networks_area_scales_with_the_load_squared() {
    let file: ModelFile = serde_json::from_value(serde_json::json!({
        "schema": "extensor-model/1", "name": "linear", "skeleton": "unused",
        "kappa": 1000.0, "element_length": 2.0,
        "nodes": [
            {"name": "a.end", "body": "ground", "local": [-100.0, 30.0, 20.0]},
            {"name": "a.ins", "body": "ground", "local": [-80.0, 30.0, 20.0], "fixed": true},
            {"name": "b.end", "body": "ground", "local": [-100.0, 30.0, -20.0]},
            {"name": "b.ins", "body": "ground", "local": [-80.0, 30.0, -20.0], "fixed": true}
        ],
        "strings": [
            {"name": "medial_tendon", "structure": "medial_tendon", "path": ["a.end", "a.ins"],
             "youngs_modulus": 100.0, "area": 1.0, "pre_strain": -0.001, "obstacles": []},
            {"name": "terminal_tendon", "structure": "terminal_tendon", "path": ["b.end", "b.ins"],
             "youngs_modulus": 100.0, "area": 1.0, "pre_strain": -0.001, "obstacles": []}
        ],
        "muscles": [
            {"name": "A", "node": "a.end", "origin": [-200.0, 30.0, 20.0]},
            {"name": "B", "node": "b.end", "origin": [-200.0, 30.0, -20.0]}
        ]
    }))
    .unwrap();
    let skeleton: SkeletonSpec =
        serde_json::from_str(include_str!("../../../data/skeleton/middle_finger.json")).unwrap();
    let m = Model::from_parts(file, skeleton).unwrap();
    let muscles = vec!["A".to_string(), "B".to_string()];
    let area = |load: f64| {
        let set = solve_patterns(
            &m,
            Posture::default(),
            load,
            &muscles,
            "medial_tendon",
            "terminal_tendon",
            &SolverOptions::default(),
            None,
        )
        .unwrap();
        assert_eq!(set.points.len(), 4);
        let pts: Vec<[f64; 2]> = set
            .points
            .iter()
            .map(|p| [p.medial_n, p.terminal_n])
            .collect();
        polygon_area(&convex_hull(&pts))
    };
    let (a1, a2) = (area(3.0), area(6.0));
    assert!((a1 - 9.0).abs() < 2.0 * 3.0 * 1e-6, "{a1}");
    assert!((a2 / a1 - 4.0).abs() < 4.0 * 2e-6 / 3.0, "{a2} / {a1}");
}
