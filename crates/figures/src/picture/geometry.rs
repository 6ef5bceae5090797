//! The pure geometry of the pictures: view projections, obstacle outlines, bounds, clipping;
//! points are in a view's picture plane (mm).

pub use crate::plot::hull::P2;
use crate::plot::hull::convex_hull;

/// One of the two views of the picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Looking from +y (dorsal) down onto the x-z plane: x to the right, radial (-z) up.
    Dorsal,
    /// The x-y plane seen from the ulnar side (+z): x to the right, dorsal (+y) up.
    Lateral,
}

impl View {
    /// Both views, in picture order (top to bottom).
    pub const ALL: [View; 2] = [View::Dorsal, View::Lateral];

    /// Where a global point falls in the picture plane.
    ///
    /// Both views are seen as a right-handed observer would: from +y the screen's up is
    /// -z (radial) when x is to the right; from +z the screen's up is +y (dorsal).
    pub fn project(self, p: [f64; 3]) -> P2 {
        match self {
            View::Dorsal => (p[0], -p[2]),
            View::Lateral => (p[0], p[1]),
        }
    }

    /// How near a global point is to the observer (larger is nearer): y for the dorsal
    /// view, z for the lateral view from the ulnar side.
    pub fn depth(self, p: [f64; 3]) -> f64 {
        match self {
            View::Dorsal => p[1],
            View::Lateral => p[2],
        }
    }

    /// The panel's caption.
    pub fn caption(self) -> &'static str {
        match self {
            View::Dorsal => "Dorsal view (from +y, dorsal side): radial up, ulnar down",
            View::Lateral => "Lateral view (from +z, ulnar side): dorsal up, palmar down",
        }
    }

    /// Names of the top and bottom of the panel.
    pub(crate) fn up_down(self) -> (&'static str, &'static str) {
        match self {
            View::Dorsal => ("radial", "ulnar"),
            View::Lateral => ("dorsal", "palmar"),
        }
    }

    /// Description of the vertical axis.
    pub(crate) fn vertical_axis(self) -> &'static str {
        match self {
            View::Dorsal => "z (mm, + ulnar)",
            View::Lateral => "y (mm, + dorsal)",
        }
    }

    /// The global coordinate shown on the vertical axis for a picture-plane value.
    pub(crate) fn vertical_tick(self, v: f64) -> f64 {
        match self {
            View::Dorsal => -v,
            View::Lateral => v,
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `n` points on the circle of radius `r` about `center` in the plane normal to `axis`.
pub(crate) fn circle_3d(center: [f64; 3], axis: [f64; 3], r: f64, n: usize) -> Vec<[f64; 3]> {
    let len = norm(axis);
    let u = if len > 0.0 {
        scale(axis, 1.0 / len)
    } else {
        [1.0, 0.0, 0.0]
    };
    // Any vector not parallel to u gives the first in-plane direction.
    let helper = if u[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(u, helper);
    let e1 = scale(e1, 1.0 / norm(e1));
    let e2 = cross(u, e1);
    (0..n)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            let (s, c) = t.sin_cos();
            [
                center[0] + r * (c * e1[0] + s * e2[0]),
                center[1] + r * (c * e1[1] + s * e2[1]),
                center[2] + r * (c * e1[2] + s * e2[2]),
            ]
        })
        .collect()
}

/// Outline of a cylinder of radius `r` from `start` to `end` in a view: the convex hull of
/// its two projected end circles (a rectangle when the axis lies in the picture plane, a
/// circle when it points at the observer).
pub fn cylinder_outline(view: View, start: [f64; 3], end: [f64; 3], r: f64) -> Vec<P2> {
    let axis = sub(end, start);
    let mut pts: Vec<P2> = Vec::with_capacity(96);
    for c in [start, end] {
        pts.extend(
            circle_3d(c, axis, r, 48)
                .into_iter()
                .map(|p| view.project(p)),
        );
    }
    convex_hull(&pts)
}

/// Outline of a sphere in a view: a circle of its radius about its projected centre.
pub fn sphere_outline(view: View, center: [f64; 3], r: f64) -> Vec<P2> {
    let (cx, cy) = view.project(center);
    (0..64)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / 64.0;
            (cx + r * t.cos(), cy + r * t.sin())
        })
        .collect()
}

/// An axis-aligned box in a picture plane (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest horizontal value.
    pub x0: f64,
    /// Largest horizontal value.
    pub x1: f64,
    /// Smallest vertical value.
    pub y0: f64,
    /// Largest vertical value.
    pub y1: f64,
}

impl Bounds {
    /// The empty box (contains nothing; grows with `include`).
    pub fn empty() -> Bounds {
        Bounds {
            x0: f64::INFINITY,
            x1: f64::NEG_INFINITY,
            y0: f64::INFINITY,
            y1: f64::NEG_INFINITY,
        }
    }

    /// Grows the box to hold `p` (non-finite points are ignored).
    pub fn include(&mut self, p: P2) {
        if p.0.is_finite() && p.1.is_finite() {
            self.x0 = self.x0.min(p.0);
            self.x1 = self.x1.max(p.0);
            self.y0 = self.y0.min(p.1);
            self.y1 = self.y1.max(p.1);
        }
    }

    /// Whether the box holds at least one point.
    pub fn is_empty(&self) -> bool {
        !(self.x0 <= self.x1 && self.y0 <= self.y1)
    }

    /// Width (mm).
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    /// Height (mm).
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }

    /// The box grown by `m` on every side.
    pub fn padded(&self, m: f64) -> Bounds {
        Bounds {
            x0: self.x0 - m,
            x1: self.x1 + m,
            y0: self.y0 - m,
            y1: self.y1 + m,
        }
    }

    /// The box with its vertical extent grown about its centre to at least `h`.
    pub fn with_min_height(&self, h: f64) -> Bounds {
        if self.height() >= h {
            return *self;
        }
        let c = 0.5 * (self.y0 + self.y1);
        Bounds {
            y0: c - 0.5 * h,
            y1: c + 0.5 * h,
            ..*self
        }
    }

    /// Whether `p` lies in the box (edges included).
    pub fn contains(&self, p: P2) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
    }

    /// The smallest box that holds this one and has the aspect of a `w_px` x `h_px`
    /// pixel area, so that a millimetre is as many pixels across as up; grown about the
    /// centre in the one direction that needs it.
    pub(crate) fn fit_aspect(&self, w_px: f64, h_px: f64) -> Bounds {
        let mm_per_px = (self.width() / w_px).max(self.height() / h_px);
        let (cx, cy) = (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1));
        let (hw, hh) = (0.5 * mm_per_px * w_px, 0.5 * mm_per_px * h_px);
        Bounds {
            x0: cx - hw,
            x1: cx + hw,
            y0: cy - hh,
            y1: cy + hh,
        }
    }
}

/// Label boxes already placed in a panel (mm), to keep labels from covering each other.
#[derive(Debug, Clone, Default)]
pub(crate) struct Placer {
    boxes: Vec<Bounds>,
}

impl Placer {
    /// The box of a `size` (width, height in mm) label anchored at `at`: `hx` is the
    /// fraction of the width left of the anchor (0 left-aligned, 1 right-aligned), `vy` the
    /// fraction of the height below it (0 for text standing on the anchor, 1 hanging).
    pub(crate) fn text_box(at: P2, size: P2, hx: f64, vy: f64) -> Bounds {
        let (x0, y0) = (at.0 - hx * size.0, at.1 - vy * size.1);
        Bounds {
            x0,
            x1: x0 + size.0,
            y0,
            y1: y0 + size.1,
        }
    }

    /// Whether `b` overlaps a placed box.
    pub(crate) fn overlaps(&self, b: &Bounds) -> bool {
        self.boxes
            .iter()
            .any(|o| b.x0 < o.x1 && o.x0 < b.x1 && b.y0 < o.y1 && o.y0 < b.y1)
    }

    /// Places a label at `at` moved vertically by the first of `shifts` (in label heights)
    /// that overlaps no placed label; returns the anchor used, or `None` if every spot is
    /// taken (then nothing is placed).
    pub fn place(&mut self, at: P2, size: P2, hx: f64, vy: f64, shifts: &[f64]) -> Option<P2> {
        for s in shifts {
            let p = (at.0, at.1 + s * size.1);
            let b = Self::text_box(p, size, hx, vy);
            if !self.overlaps(&b) {
                self.boxes.push(b);
                return Some(p);
            }
        }
        None
    }
}

/// The part of the segment a-b inside `b` (Liang-Barsky), or `None`.
pub(crate) fn clip_segment(a: P2, b: P2, bounds: &Bounds) -> Option<(P2, P2)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - bounds.x0),
        (dx, bounds.x1 - a.0),
        (-dy, a.1 - bounds.y0),
        (dy, bounds.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hull_bounds(pts: &[P2]) -> Bounds {
        let mut b = Bounds::empty();
        pts.iter().for_each(|&p| b.include(p));
        b
    }

    #[test]
    fn projections_follow_the_frame() {
        // A point distal, dorsal and ulnar of the MCP centre.
        let p = [10.0, 2.0, 3.0];
        // Dorsal view: ulnar (+z) is down, so the point is below the axis.
        assert_eq!(View::Dorsal.project(p), (10.0, -3.0));
        assert_eq!(View::Dorsal.depth(p), 2.0);
        assert_eq!(View::Dorsal.vertical_tick(-3.0), 3.0);
        // Lateral view from the ulnar side: dorsal is up, ulnar is near.
        assert_eq!(View::Lateral.project(p), (10.0, 2.0));
        assert_eq!(View::Lateral.depth(p), 3.0);
        // A radial point shows above the axis in the dorsal view.
        assert!(View::Dorsal.project([0.0, 0.0, -4.0]).1 > 0.0);
    }

    #[test]
    fn a_shaft_along_x_is_a_rectangle_in_both_views() {
        let (l, r) = (44.6, 4.0);
        for view in View::ALL {
            let hull = cylinder_outline(view, [0.0, 0.0, 0.0], [l, 0.0, 0.0], r);
            let b = hull_bounds(&hull);
            assert!(
                (b.x0 - 0.0).abs() < 1e-9 && (b.x1 - l).abs() < 1e-9,
                "{b:?}"
            );
            assert!((b.y0 + r).abs() < 1e-9 && (b.y1 - r).abs() < 1e-9, "{b:?}");
            // Area of the hull (shoelace) is the rectangle's.
            let area: f64 = (0..hull.len())
                .map(|i| {
                    let (a, c) = (hull[i], hull[(i + 1) % hull.len()]);
                    a.0 * c.1 - c.0 * a.1
                })
                .sum::<f64>()
                / 2.0;
            assert!((area - l * 2.0 * r).abs() < 1e-6, "area {area}");
        }
    }

    #[test]
    fn a_pulley_across_the_finger_is_a_circle_seen_from_the_side() {
        // Pulley axis along z: seen along z it is a circle of its radius.
        let (c, r) = ([16.0, -7.0, 0.0], 1.0);
        let hull = cylinder_outline(View::Lateral, [c[0], c[1], -4.0], [c[0], c[1], 4.0], r);
        for p in &hull {
            let d = ((p.0 - c[0]).powi(2) + (p.1 - c[1]).powi(2)).sqrt();
            assert!((d - r).abs() < 1e-9, "{d}");
        }
        // From above it is an 8 mm long, 2 mm wide bar across the finger.
        let b = hull_bounds(&cylinder_outline(
            View::Dorsal,
            [c[0], c[1], -4.0],
            [c[0], c[1], 4.0],
            r,
        ));
        assert!((b.width() - 2.0 * r).abs() < 1e-9 && (b.height() - 8.0).abs() < 1e-9);
    }

    #[test]
    fn a_flexed_shaft_keeps_its_width() {
        // A phalanx flexed 45 degrees in the sagittal plane: in the lateral view the
        // outline's extent perpendicular to the axis is the diameter.
        let (l, r) = (26.3, 3.0);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let hull = cylinder_outline(View::Lateral, [0.0; 3], [l * h, -l * h, 0.0], r);
        let across = |p: &P2| p.0 * h + p.1 * h; // along the unit normal (h, h)
        let (lo, hi) = hull
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(across(p)), hi.max(across(p)))
            });
        assert!((hi - lo - 2.0 * r).abs() < 1e-9, "{}", hi - lo);
    }

    #[test]
    fn fit_aspect_gives_equal_scales_and_keeps_the_box() {
        let b = Bounds {
            x0: -70.0,
            x1: 100.0,
            y0: -10.0,
            y1: 10.0,
        };
        let f = b.fit_aspect(1300.0, 400.0);
        assert!((f.width() / 1300.0 - f.height() / 400.0).abs() < 1e-12);
        assert!(f.x0 <= b.x0 && f.x1 >= b.x1 && f.y0 <= b.y0 && f.y1 >= b.y1);
        // The width was the binding extent, so it is unchanged.
        assert!((f.width() - b.width()).abs() < 1e-9);
    }

    #[test]
    fn labels_that_would_overlap_move_aside() {
        let mut placer = Placer::default();
        let size = (20.0, 3.0);
        let first = placer.place((0.0, 0.0), size, 1.0, 0.5, &[0.0, 1.0, -1.0]);
        assert_eq!(first, Some((0.0, 0.0)));
        // The same spot is taken: the next label moves up one height.
        let second = placer.place((5.0, 1.0), size, 1.0, 0.5, &[0.0, 1.0, -1.0]);
        assert_eq!(second, Some((5.0, 4.0)));
        // Without a spot to move to, nothing is placed.
        assert_eq!(placer.place((0.0, 0.0), size, 1.0, 0.5, &[0.0]), None);
        // Far away there is room.
        assert!(placer.place((100.0, 0.0), size, 0.0, 0.0, &[0.0]).is_some());
    }

    #[test]
    fn clipping_keeps_the_inside_part() {
        let b = Bounds {
            x0: 0.0,
            x1: 10.0,
            y0: 0.0,
            y1: 10.0,
        };
        // From the centre to far left: ends on the left edge at the same height.
        let (a, c) = clip_segment((5.0, 5.0), (-95.0, 5.0), &b).unwrap();
        assert_eq!(a, (5.0, 5.0));
        assert!((c.0 - 0.0).abs() < 1e-12 && (c.1 - 5.0).abs() < 1e-12);
        // A diagonal y = x + 5 from outside: enters at the left edge at (0, 5).
        let (a, c) = clip_segment((-5.0, 0.0), (5.0, 10.0), &b).unwrap();
        assert!(
            (a.0 - 0.0).abs() < 1e-12 && (a.1 - 5.0).abs() < 1e-12,
            "{a:?}"
        );
        assert_eq!(c, (5.0, 10.0));
        assert!(clip_segment((-5.0, -5.0), (-1.0, 20.0), &b).is_none());
    }
}
