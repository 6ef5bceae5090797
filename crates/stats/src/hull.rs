//! Planar geometry of feasible sets: convex hulls, polygon areas, containment and angles.

use crate::error::StatsError;

/// A point (or vector) of the plane, `[x, y]`, in whatever units the caller uses (mm, N).
pub type Point2 = [f64; 2];

/// Convex hull, counter-clockwise, starting from the lowest-then-leftmost point, without
/// duplicate or collinear points (Andrew's monotone chain), in the units of the points.
///
/// Robust to duplicates, collinear sets (returns the two extreme points), a single point
/// (returns it), and empty input (returns empty). Points with a NaN or infinite coordinate
/// are skipped; use [`try_convex_hull`] to have them reported instead.
///
/// Collinearity is decided exactly (a vertex whose cross product is 0 is dropped), so points
/// off a line by rounding only may stay as vertices; they add nothing measurable to the area.
pub fn convex_hull(points: &[Point2]) -> Vec<Point2> {
    let mut pts: Vec<Point2> = points
        .iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .map(|p| [p[0] + 0.0, p[1] + 0.0]) // -0.0 becomes 0.0, so duplicates sort together
        .collect();
    pts.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
    pts.dedup();
    if pts.len() <= 2 {
        return start_lowest(pts);
    }
    let mut hull = half_hull(pts.iter().copied());
    hull.extend(half_hull(pts.iter().rev().copied()));
    start_lowest(hull)
}

/// [`convex_hull`], but a point with a NaN or infinite coordinate is an error naming its
/// index instead of being skipped.
///
/// # Errors
///
/// [`StatsError::NonFinitePoint`] for the first such point.
pub fn try_convex_hull(points: &[Point2]) -> Result<Vec<Point2>, StatsError> {
    if let Some((index, p)) = points
        .iter()
        .enumerate()
        .find(|(_, p)| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(StatsError::NonFinitePoint {
            index,
            x: p[0],
            y: p[1],
        });
    }
    Ok(convex_hull(points))
}

/// Signed area by the shoelace formula (positive for counter-clockwise), mm^2 or N^2 —
/// whatever the units of the points squared.
///
/// The polygon is closed implicitly (last vertex to first); fewer than 3 vertices give 0.
/// Coordinates are taken relative to the first vertex, which keeps the precision of a small
/// polygon far from the origin. A non-finite coordinate gives a non-finite area.
pub fn polygon_area(polygon: &[Point2]) -> f64 {
    let Some(&origin) = polygon.first() else {
        return 0.0;
    };
    if polygon.len() < 3 {
        return 0.0;
    }
    let twice: f64 = polygon.windows(2).map(|w| cross(origin, w[0], w[1])).sum();
    twice / 2.0
}

/// Whether `p` lies inside or on the boundary of convex polygon `hull` (counter-clockwise),
/// within distance `tol` of it (`tol` in the units of the points).
///
/// A clockwise hull is accepted too. A hull of 1 or 2 points is a point or a segment: `p` is
/// contained if it lies within `tol` of it. An empty hull contains nothing; a NaN point is in
/// no hull; a negative or NaN `tol` counts as 0.
pub fn hull_contains(hull: &[Point2], p: Point2, tol: f64) -> bool {
    let tol = tol.max(0.0);
    if hull.is_empty() || !(p[0].is_finite() && p[1].is_finite()) {
        return false;
    }
    let n = hull.len();
    let edges = || (0..n).map(move |i| (hull[i], hull[(i + 1) % n]));
    if n >= 3 {
        let orientation = polygon_area(hull).signum();
        if orientation != 0.0 && edges().all(|(a, b)| orientation * cross(a, b, p) >= 0.0) {
            return true;
        }
    }
    edges().any(|(a, b)| segment_distance(a, b, p) <= tol)
}

/// Angle between two planar vectors in degrees, in [0, 180]; error if either is zero or
/// non-finite.
///
/// Computed as atan2(|u × v|, u · v), accurate for nearly parallel vectors too.
///
/// # Errors
///
/// [`StatsError::NonFiniteVector`] or [`StatsError::ZeroVector`], naming `u` or `v`.
pub fn angle_between_deg(u: Point2, v: Point2) -> Result<f64, StatsError> {
    for (which, w) in [("u", u), ("v", v)] {
        if !(w[0].is_finite() && w[1].is_finite()) {
            return Err(StatsError::NonFiniteVector {
                which,
                x: w[0],
                y: w[1],
            });
        }
        if w == [0.0, 0.0] {
            return Err(StatsError::ZeroVector { which });
        }
    }
    // Scale each vector to its largest component so the products cannot overflow.
    let unit = |w: Point2| {
        let s = w[0].abs().max(w[1].abs());
        [w[0] / s, w[1] / s]
    };
    let (u, v) = (unit(u), unit(v));
    let cross = u[0] * v[1] - u[1] * v[0];
    let dot = u[0] * v[0] + u[1] * v[1];
    Ok(cross.abs().atan2(dot).to_degrees())
}

/// One chain of the monotone-chain hull over points sorted by (x, y): the lower chain when
/// they come left to right, the upper chain right to left. A turn that is not strictly to the
/// left (cross <= 0) drops the middle point, so collinear points go too. The last point is
/// left off: it starts the other chain.
fn half_hull(sorted: impl Iterator<Item = Point2>) -> Vec<Point2> {
    let mut chain: Vec<Point2> = Vec::new();
    for p in sorted {
        while let [.., a, b] = chain[..] {
            if cross(a, b, p) > 0.0 {
                break;
            }
            chain.pop();
        }
        chain.push(p);
    }
    chain.pop();
    chain
}

/// (b − a) × (c − a): positive when a, b, c turn counter-clockwise.
fn cross(a: Point2, b: Point2, c: Point2) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Distance from `p` to the segment from `a` to `b`.
fn segment_distance(a: Point2, b: Point2, p: Point2) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * d[0], a[1] + t * d[1]];
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Rotates a counter-clockwise vertex list to start at its lowest-then-leftmost vertex.
fn start_lowest(mut hull: Vec<Point2>) -> Vec<Point2> {
    if let Some(k) = (0..hull.len()).min_by(|&i, &j| {
        hull[i][1]
            .total_cmp(&hull[j][1])
            .then(hull[i][0].total_cmp(&hull[j][0]))
    }) {
        hull.rotate_left(k);
    }
    hull
}
