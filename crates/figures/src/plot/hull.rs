//! The convex hull of points in a picture plane: the statistics crate's, which the feasible
//! force sets are computed with, on the drawing layer's `(x, y)` points.

/// A point in a picture plane or chart, in the plotted quantity's units (mm for the model
/// pictures): horizontal, vertical.
pub type P2 = (f64, f64);

/// Convex hull of `points`, counter-clockwise from the lowest-then-leftmost point, without
/// repeating the first point and without duplicate or collinear points; points with a
/// non-finite coordinate are skipped. Units are those of the points.
pub(crate) fn convex_hull(points: &[P2]) -> Vec<P2> {
    let pts: Vec<[f64; 2]> = points.iter().map(|p| [p.0, p.1]).collect();
    extensor_stats::convex_hull(&pts)
        .into_iter()
        .map(|p| (p[0], p[1]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_and_interior_points_is_its_corners_in_order() {
        let pts = [
            (1.0, 1.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (0.5, 1.5),
            (2.0, 0.0),
            (0.0, 0.0),
        ];
        assert_eq!(
            convex_hull(&pts),
            [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]
        );
    }

    #[test]
    fn collinear_points_leave_the_two_ends() {
        // On the edges of the square: the midpoints of two sides are not vertices.
        let pts = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (2.0, 2.0),
            (0.0, 2.0),
        ];
        assert_eq!(
            convex_hull(&pts),
            [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]
        );
        // All on one line: the hull is the segment between the extremes.
        let line = [(3.0, 3.0), (1.0, 1.0), (2.0, 2.0)];
        assert_eq!(convex_hull(&line), [(1.0, 1.0), (3.0, 3.0)]);
    }

    #[test]
    fn a_duplicate_point_appears_once() {
        let pts = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 0.0), (-0.0, 0.0)];
        assert_eq!(convex_hull(&pts), [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]);
        assert_eq!(convex_hull(&[(5.0, 5.0), (5.0, 5.0)]), [(5.0, 5.0)]);
    }

    #[test]
    fn non_finite_points_are_skipped() {
        let pts = [
            (0.0, 0.0),
            (f64::NAN, 9.0),
            (1.0, 0.0),
            (0.0, f64::INFINITY),
            (0.0, 1.0),
        ];
        assert_eq!(convex_hull(&pts), [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]);
        assert!(convex_hull(&[]).is_empty());
    }
}
