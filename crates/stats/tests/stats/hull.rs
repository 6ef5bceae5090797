//! Convex hulls, areas, containment and angles on polygons whose answers are known by
//! hand.

use extensor_stats::{
    Point2, StatsError, angle_between_deg, convex_hull, hull_contains, polygon_area,
    try_convex_hull,
};

use crate::common::assert_rel;

const SQUARE: [Point2; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

#[test]
fn unit_square_with_interior_points_and_duplicates() {
    let points = [
        [0.5, 0.5],
        [1.0, 1.0],
        [0.0, 1.0],
        [0.25, 0.75],
        [1.0, 0.0],
        [0.0, 0.0],
        [1.0, 1.0],
        [0.0, 0.0],
        [0.9, 0.1],
        [-0.0, 1.0],
    ];
    let hull = convex_hull(&points);
    assert_eq!(hull, SQUARE);
    assert_eq!(polygon_area(&hull), 1.0);
}

#[test]
fn starts_at_the_lowest_then_leftmost_point() {
    // A diamond: the lowest point is (0, -1), not the leftmost (-1, 0).
    let hull = convex_hull(&[[-1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [0.0, -1.0]]);
    assert_eq!(hull, [[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]);
    // A flat bottom edge: the leftmost of the two lowest points.
    let hull = convex_hull(&[[2.0, 0.0], [1.0, 3.0], [0.0, 0.0]]);
    assert_eq!(hull, [[0.0, 0.0], [2.0, 0.0], [1.0, 3.0]]);
}

#[test]
fn collinear_points_give_the_two_extremes() {
    let line = [[1.0, 1.0], [3.0, 3.0], [2.0, 2.0], [0.0, 0.0], [3.0, 3.0]];
    let hull = convex_hull(&line);
    assert_eq!(hull, [[0.0, 0.0], [3.0, 3.0]]);
    assert_eq!(polygon_area(&hull), 0.0);
    // Vertical.
    let hull = convex_hull(&[[2.0, 5.0], [2.0, -1.0], [2.0, 0.0]]);
    assert_eq!(hull, [[2.0, -1.0], [2.0, 5.0]]);
    assert_eq!(polygon_area(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), 0.0);
}

#[test]
fn single_point_and_empty_input() {
    assert_eq!(convex_hull(&[[3.0, -2.0]]), [[3.0, -2.0]]);
    assert_eq!(convex_hull(&[[3.0, -2.0]; 5]), [[3.0, -2.0]]);
    assert_eq!(convex_hull(&[]), Vec::<Point2>::new());
    assert_eq!(polygon_area(&[]), 0.0);
    assert_eq!(polygon_area(&[[3.0, -2.0]]), 0.0);
}

#[test]
fn triangle() {
    let hull = convex_hull(&[[4.0, 0.0], [0.0, 3.0], [0.0, 0.0], [1.0, 1.0]]);
    assert_eq!(hull, [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]);
    assert_eq!(polygon_area(&hull), 6.0);
    // Clockwise order gives the negative area.
    assert_eq!(polygon_area(&[[0.0, 0.0], [0.0, 3.0], [4.0, 0.0]]), -6.0);
}

#[test]
fn regular_hexagon_has_area_3_sqrt3_over_2_r_squared() {
    let r = 2.5;
    let mut points: Vec<Point2> = (0..6)
        .map(|k| {
            let t = (k as f64 * 60.0 + 15.0).to_radians();
            [r * t.cos() + 10.0, r * t.sin() - 7.0]
        })
        .collect();
    points.push([10.0, -7.0]); // the centre
    let hull = convex_hull(&points);
    assert_eq!(hull.len(), 6);
    assert_rel(
        polygon_area(&hull),
        1.5 * 3f64.sqrt() * r * r,
        1e-14,
        "hexagon",
    );
}

#[test]
fn collinear_edge_points_are_dropped() {
    // A 4 x 2 rectangle with points along every edge, corners and an interior point.
    let mut points = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0], [2.0, 1.0]];
    for k in 1..4 {
        points.push([k as f64, 0.0]);
        points.push([k as f64, 2.0]);
    }
    points.push([0.0, 1.0]);
    points.push([4.0, 0.5]);
    let hull = convex_hull(&points);
    assert_eq!(hull, [[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]]);
    assert_eq!(polygon_area(&hull), 8.0);
}

#[test]
fn scaling_points_by_2_scales_the_area_by_4() {
    let points = [
        [0.3, 1.1],
        [2.7, 0.4],
        [3.9, 2.2],
        [1.4, 3.5],
        [-0.8, 2.0],
        [1.5, 1.5],
    ];
    let area = polygon_area(&convex_hull(&points));
    let doubled: Vec<Point2> = points.iter().map(|p| [2.0 * p[0], 2.0 * p[1]]).collect();
    assert_rel(
        polygon_area(&convex_hull(&doubled)),
        4.0 * area,
        1e-14,
        "scaled area",
    );
    assert!(area > 0.0);
}

#[test]
fn far_from_the_origin_keeps_its_area() {
    let far: Vec<Point2> = SQUARE.iter().map(|p| [p[0] + 1e8, p[1] - 1e8]).collect();
    assert_eq!(polygon_area(&convex_hull(&far)), 1.0);
}

#[test]
fn non_finite_points() {
    let points = [
        [0.0, 0.0],
        [f64::NAN, 1.0],
        [1.0, 0.0],
        [0.0, f64::INFINITY],
        [0.0, 1.0],
    ];
    // convex_hull skips them ...
    assert_eq!(convex_hull(&points), [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    // ... try_convex_hull reports the first.
    let err = try_convex_hull(&points).unwrap_err();
    assert!(matches!(err, StatsError::NonFinitePoint { index: 1, .. }));
    assert_eq!(
        err.to_string(),
        "point 1 is (NaN, 1); hull points must be finite"
    );
    assert_eq!(try_convex_hull(&SQUARE).unwrap(), SQUARE);
}

#[test]
fn containment_of_vertices_edges_interior_and_exterior() {
    let tol = 1e-9;
    for v in SQUARE {
        assert!(hull_contains(&SQUARE, v, tol), "vertex {v:?}");
        assert!(hull_contains(&SQUARE, v, 0.0), "vertex {v:?}, tol 0");
    }
    for m in [[0.5, 0.0], [1.0, 0.5], [0.5, 1.0], [0.0, 0.5]] {
        assert!(hull_contains(&SQUARE, m, tol), "edge midpoint {m:?}");
    }
    assert!(hull_contains(&SQUARE, [0.5, 0.5], tol));
    assert!(hull_contains(&SQUARE, [0.999, 0.001], 0.0));
    for p in [
        [1.5, 0.5],
        [-0.01, 0.5],
        [0.5, 1.001],
        [2.0, 2.0],
        [-1e-6, -1e-6],
    ] {
        assert!(!hull_contains(&SQUARE, p, tol), "exterior {p:?}");
    }
    // Within tol of the boundary, but not of the mitred corner.
    assert!(hull_contains(&SQUARE, [1.05, 0.5], 0.1));
    assert!(hull_contains(&SQUARE, [1.05, 1.05], 0.1)); // 0.0707 from the corner
    assert!(!hull_contains(&SQUARE, [1.09, 1.09], 0.1)); // 0.127 from the corner
    // Clockwise order works too.
    let clockwise: Vec<Point2> = SQUARE.iter().rev().copied().collect();
    assert!(hull_contains(&clockwise, [0.5, 0.5], 0.0));
    assert!(!hull_contains(&clockwise, [1.5, 0.5], 0.0));
}

#[test]
fn containment_in_degenerate_hulls() {
    assert!(!hull_contains(&[], [0.0, 0.0], 1.0));
    assert!(hull_contains(&[[1.0, 1.0]], [1.0, 1.05], 0.1));
    assert!(!hull_contains(&[[1.0, 1.0]], [1.0, 1.2], 0.1));
    let segment = [[0.0, 0.0], [2.0, 0.0]];
    assert!(hull_contains(&segment, [1.0, 0.0], 0.0));
    assert!(hull_contains(&segment, [1.0, 0.01], 0.02));
    assert!(!hull_contains(&segment, [2.1, 0.0], 0.05));
    assert!(!hull_contains(&SQUARE, [f64::NAN, 0.5], 1.0));
    assert!(hull_contains(&SQUARE, [0.5, 0.5], f64::NAN));
}

#[test]
fn angles_between_vectors() {
    let cases = [
        ([1.0, 0.0], [0.0, 1.0], 90.0),
        ([1.0, 0.0], [0.0, -1.0], 90.0),
        ([1.0, 0.0], [-1.0, 0.0], 180.0),
        ([2.0, 2.0], [5.0, 5.0], 0.0),
        ([1.0, 0.0], [1.0, 3f64.sqrt()], 60.0),
        ([-3.0, 0.0], [1.0, -1.0], 135.0),
        ([1e-300, 0.0], [0.0, 1e300], 90.0),
    ];
    for (u, v, expected) in cases {
        let got = angle_between_deg(u, v).unwrap();
        assert!((got - expected).abs() < 1e-12, "{u:?} {v:?}: {got}");
        assert_eq!(got, angle_between_deg(v, u).unwrap());
    }
    // Nearly parallel: 1e-8 rad, which acos(dot) would round to 0.
    let got = angle_between_deg([1.0, 0.0], [1.0, 1e-8]).unwrap();
    assert_rel(got, 1e-8f64.to_degrees(), 1e-8, "tiny angle");
}

#[test]
fn angle_errors_name_the_vector() {
    let err = angle_between_deg([0.0, 0.0], [1.0, 0.0]).unwrap_err();
    assert_eq!(err, StatsError::ZeroVector { which: "u" });
    assert_eq!(
        err.to_string(),
        "vector `u` is zero; an angle needs two non-zero vectors"
    );
    let err = angle_between_deg([1.0, 0.0], [-0.0, 0.0]).unwrap_err();
    assert_eq!(err, StatsError::ZeroVector { which: "v" });
    let err = angle_between_deg([1.0, f64::NAN], [1.0, 0.0]).unwrap_err();
    assert!(matches!(
        err,
        StatsError::NonFiniteVector { which: "u", .. }
    ));
    let err = angle_between_deg([1.0, 0.0], [f64::INFINITY, 0.0]).unwrap_err();
    assert!(matches!(
        err,
        StatsError::NonFiniteVector { which: "v", .. }
    ));
}

mod properties {
    //! Random point clouds: every point lies in its hull, the hull is counter-clockwise and
    //! convex, and taking the hull again changes nothing; nothing panics on NaN or
    //! infinities.

    use extensor_stats::{Point2, convex_hull, hull_contains, polygon_area, try_convex_hull};
    use proptest::prelude::*;

    fn coordinate() -> impl Strategy<Value = f64> {
        // Coarse values make duplicates and collinear triples common.
        prop_oneof![(-4i32..=4).prop_map(f64::from), -100.0f64..100.0]
    }

    proptest! {
        #[test]
        fn hull_contains_its_points(
            points in prop::collection::vec((coordinate(), coordinate()), 0..40),
        ) {
            let points: Vec<Point2> = points.into_iter().map(|(x, y)| [x, y]).collect();
            let hull = convex_hull(&points);
            prop_assert!(hull.len() <= points.len());
            for p in &points {
                prop_assert!(hull_contains(&hull, *p, 1e-9), "{:?} not in {:?}", p, hull);
            }
            // The hull contains every triangle of the points, so its area is at least the
            // largest of theirs (to rounding of the coordinates' squares, up to 1e4).
            let area = polygon_area(&hull);
            let mut largest = 0.0f64;
            for (i, a) in points.iter().enumerate() {
                for (j, b) in points.iter().enumerate().skip(i + 1) {
                    for c in &points[j + 1..] {
                        let cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                        largest = largest.max(cross.abs() / 2.0);
                    }
                }
            }
            prop_assert!(area >= largest - 1e-9, "area {} below a triangle's {}", area, largest);
            let n = hull.len();
            if n >= 3 {
                for i in 0..n {
                    let (a, b, c) = (hull[i], hull[(i + 1) % n], hull[(i + 2) % n]);
                    let cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                    prop_assert!(cross > 0.0, "not strictly convex at {:?}", b);
                }
            }
            prop_assert_eq!(convex_hull(&hull), hull.clone());
            if let Some(first) = hull.first() {
                prop_assert!(hull.iter().all(|p| (p[1], p[0]) >= (first[1], first[0])));
            }
        }

        #[test]
        fn non_finite_points_never_panic(
            points in prop::collection::vec(
                (prop::num::f64::ANY, prop::num::f64::ANY), 0..20),
            p in (prop::num::f64::ANY, prop::num::f64::ANY),
            tol in prop::num::f64::ANY,
        ) {
            let points: Vec<Point2> = points.into_iter().map(|(x, y)| [x, y]).collect();
            let hull = convex_hull(&points);
            let _ = try_convex_hull(&points);
            let _ = polygon_area(&hull);
            let _ = hull_contains(&hull, [p.0, p.1], tol);
            let _ = hull_contains(&points, [p.0, p.1], tol);
            let _ = extensor_stats::angle_between_deg([p.0, p.1], [tol, p.0]);
        }
    }
}
