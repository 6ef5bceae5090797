use nalgebra::{Matrix3, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// The geometric shape of an obstacle, in global coordinates (mm).
///
/// Serialised as in the `extensor-scene/1` format: `"shape": "sphere"` with `center` and
/// `radius`, or `"shape": "cylinder"` with `start`, `end` and `radius`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Shape {
    /// A solid ball.
    Sphere {
        /// Centre (mm).
        center: [f64; 3],
        /// Radius (mm).
        radius: f64,
    },
    /// A finite solid cylinder without caps: a node counts as inside only where its
    /// projection on the axis falls strictly between `start` and `end`.
    Cylinder {
        /// Centre of one end face (mm).
        start: [f64; 3],
        /// Centre of the other end face (mm).
        end: [f64; 3],
        /// Radius (mm).
        radius: f64,
    },
}

/// How deep a point lies inside an obstacle, and which way is out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penetration {
    /// Depth r - d (mm), positive inside.
    pub depth: f64,
    /// Outward unit normal at the point.
    pub normal: Vector3<f64>,
    /// Distance d from the centre (sphere) or the axis (cylinder), mm.
    pub distance: f64,
    /// Unit axis of a cylinder; `None` for a sphere.
    pub axis: Option<Vector3<f64>>,
}

impl Penetration {
    /// Hessian of the penalty energy 1/2 kappa depth^2 with respect to the point (N/mm).
    ///
    /// `exact = false` drops the negative curvature term -kappa depth/d (I - n n^T - a a^T),
    /// which keeps the block positive semidefinite (a Gauss-Newton model of the contact).
    pub fn hessian(&self, kappa: f64, exact: bool) -> Matrix3<f64> {
        let n = self.normal;
        let mut h = n * n.transpose() * kappa;
        if exact && self.distance > 0.0 {
            let mut tangent = Matrix3::identity() - n * n.transpose();
            if let Some(a) = self.axis {
                tangent -= a * a.transpose();
            }
            h -= tangent * (kappa * self.depth / self.distance);
        }
        h
    }
}

impl Shape {
    /// Radius of the shape (mm).
    pub fn radius(&self) -> f64 {
        match self {
            Shape::Sphere { radius, .. } | Shape::Cylinder { radius, .. } => *radius,
        }
    }

    /// The penetration of point `x` into this shape, or `None` if it is outside.
    pub fn penetration(&self, x: &Point3<f64>) -> Option<Penetration> {
        CompiledShape::from(self).penetration(x)
    }

    /// The shape moved by a rigid transformation.
    pub fn transformed(&self, iso: &nalgebra::Isometry3<f64>) -> Shape {
        let p = |q: &[f64; 3]| {
            let r = iso * Point3::from(*q);
            [r.x, r.y, r.z]
        };
        match self {
            Shape::Sphere { center, radius } => Shape::Sphere {
                center: p(center),
                radius: *radius,
            },
            Shape::Cylinder { start, end, radius } => Shape::Cylinder {
                start: p(start),
                end: p(end),
                radius: *radius,
            },
        }
    }
}

/// A shape with its derived quantities (unit axis, length) computed once, for the solver's
/// inner loops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CompiledShape {
    /// A ball.
    Sphere {
        /// Centre (mm).
        center: Point3<f64>,
        /// Radius (mm).
        radius: f64,
    },
    /// A finite cylinder without caps.
    Cylinder {
        /// Centre of the start face (mm).
        start: Point3<f64>,
        /// Unit axis from start to end.
        axis: Vector3<f64>,
        /// Length (mm).
        length: f64,
        /// Radius (mm).
        radius: f64,
    },
}

/// A point seen from a compiled shape (see [`CompiledShape::project`]).
struct Projection {
    /// From the centre (sphere) or from the nearest point of the axis (cylinder) to the
    /// point (mm).
    w: Vector3<f64>,
    /// The shape's radius (mm).
    radius: f64,
    /// A cylinder's unit axis, the point's coordinate along it from the start face (mm) and
    /// the cylinder's length (mm).
    cylinder: Option<(Vector3<f64>, f64, f64)>,
}

impl CompiledShape {
    /// Where `x` lies relative to the shape's centre (sphere) or axis (cylinder).
    #[inline]
    fn project(&self, x: &Point3<f64>) -> Projection {
        match *self {
            CompiledShape::Sphere { center, radius } => Projection {
                w: x - center,
                radius,
                cylinder: None,
            },
            CompiledShape::Cylinder {
                start,
                axis,
                length,
                radius,
            } => {
                let v = x - start;
                let t = v.dot(&axis);
                Projection {
                    w: v - axis * t,
                    radius,
                    cylinder: Some((axis, t, length)),
                }
            }
        }
    }

    /// [`CompiledShape::project`] where it counts: of a cylinder only where `x` projects
    /// between its ends, moved `extend` mm outward (`None` elsewhere); the vector from the
    /// centre or axis to `x`, the radius, and the cylinder's axis.
    #[inline]
    fn radial(
        &self,
        x: &Point3<f64>,
        extend: f64,
    ) -> Option<(Vector3<f64>, f64, Option<Vector3<f64>>)> {
        let p = self.project(x);
        match p.cylinder {
            None => Some((p.w, p.radius, None)),
            Some((axis, t, length)) => {
                (t > -extend && t < length + extend).then_some((p.w, p.radius, Some(axis)))
            }
        }
    }

    /// The penetration of `x`, or `None` if it is outside (see [`Shape::penetration`]).
    #[inline]
    pub fn penetration(&self, x: &Point3<f64>) -> Option<Penetration> {
        let (w, radius, axis) = self.radial(x, 0.0)?;
        let d2 = w.norm_squared();
        if d2 >= radius * radius {
            return None;
        }
        let d = d2.sqrt();
        Some(Penetration {
            depth: radius - d,
            normal: outward(w, d, axis),
            distance: d,
            axis,
        })
    }

    /// Signed depth r - d (mm, negative outside) and outward unit normal of `x` relative to
    /// the surface, where `x` is within `reach` (mm) of it: of the sphere, or of the
    /// cylinder's mantle between its end faces (`None` elsewhere). Inside, it agrees with
    /// [`CompiledShape::penetration`].
    #[inline]
    pub fn signed_depth(&self, x: &Point3<f64>, reach: f64) -> Option<(f64, Vector3<f64>)> {
        let (w, radius, axis) = self.radial(x, 0.0)?;
        let d2 = w.norm_squared();
        if d2 > (radius + reach) * (radius + reach) {
            return None;
        }
        let d = d2.sqrt();
        Some((radius - d, outward(w, d, axis)))
    }

    /// A lower bound on how far (mm) `x` must move to be inside the solid (where
    /// [`CompiledShape::penetration`] is `Some`); 0 inside. Of a cylinder, the larger of the
    /// gaps along the axis to its ends and across it to its mantle: each is a distance no
    /// move into the solid can be shorter than.
    #[inline]
    pub fn clearance(&self, x: &Point3<f64>) -> f64 {
        self.clearance_and_depth(x, 0.0).0
    }

    /// [`CompiledShape::clearance`] and [`CompiledShape::signed_depth`] of `x` at once (one
    /// projection onto the solid instead of two; the same numbers).
    #[inline]
    pub fn clearance_and_depth(
        &self,
        x: &Point3<f64>,
        reach: f64,
    ) -> (f64, Option<(f64, Vector3<f64>)>) {
        let Projection {
            w,
            radius,
            cylinder,
        } = self.project(x);
        let (axis, along) = match cylinder {
            None => (None, 0.0),
            // As in radial(x, 0.0): the mantle counts where t > -0.0 && t < length.
            Some((axis, t, length)) => (
                (t > -0.0 && t < length).then_some(axis),
                (-t).max(t - length).max(0.0),
            ),
        };
        let d2 = w.norm_squared();
        let d = d2.sqrt();
        let gap = along.max((d - radius).max(0.0));
        let mantle = cylinder.is_none() || axis.is_some();
        let depth = (mantle && d2 <= (radius + reach) * (radius + reach))
            .then(|| (radius - d, outward(w, d, axis)));
        (gap, depth)
    }

    /// Whether `x` lies within `reach` (mm) of the solid, conservatively: inside the ball of
    /// radius r + reach, or the cylinder of radius r + reach lengthened by `reach` at both
    /// ends. A point outside cannot penetrate after moving less than `reach`.
    #[inline]
    pub fn within(&self, x: &Point3<f64>, reach: f64) -> bool {
        self.radial(x, reach)
            .is_some_and(|(w, radius, _)| w.norm_squared() < (radius + reach) * (radius + reach))
    }

    /// Whether `x` lies on an end face of a cylinder (within `band` mm of it along the axis,
    /// inside the radius), where the penalty, counted only between the ends, jumps. Never for
    /// a sphere.
    pub fn on_end_face(&self, x: &Point3<f64>, band: f64) -> bool {
        matches!(self, CompiledShape::Cylinder { .. })
            && self.radial(x, -band).is_none()
            && self
                .radial(x, band)
                .is_some_and(|(w, radius, _)| w.norm_squared() < radius * radius)
    }
}

impl From<&Shape> for CompiledShape {
    fn from(s: &Shape) -> CompiledShape {
        match s {
            Shape::Sphere { center, radius } => CompiledShape::Sphere {
                center: Point3::from(*center),
                radius: *radius,
            },
            Shape::Cylinder { start, end, radius } => {
                let a = Point3::from(*end) - Point3::from(*start);
                let length = a.norm();
                CompiledShape::Cylinder {
                    start: Point3::from(*start),
                    axis: a / length,
                    length,
                    radius: *radius,
                }
            }
        }
    }
}

/// The outward unit normal along `w` (of length `norm`); at the centre or on the axis, where
/// every direction is as good, +y or a direction perpendicular to the axis.
#[inline]
fn outward(w: Vector3<f64>, norm: f64, axis: Option<Vector3<f64>>) -> Vector3<f64> {
    if norm > 1e-12 {
        w / norm
    } else {
        axis.map_or(Vector3::y(), |a| any_perpendicular(&a))
    }
}

fn any_perpendicular(a: &Vector3<f64>) -> Vector3<f64> {
    let trial = if a.y.abs() < 0.9 {
        Vector3::y()
    } else {
        Vector3::x()
    };
    (trial - a * trial.dot(a)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_counts_only_between_its_ends() {
        let c = Shape::Cylinder {
            start: [0.0, 0.0, 0.0],
            end: [10.0, 0.0, 0.0],
            radius: 2.0,
        };
        let p = c.penetration(&Point3::new(5.0, 0.5, 0.0)).unwrap();
        assert!((p.depth - 1.5).abs() < 1e-15);
        assert!((p.normal - Vector3::y()).norm() < 1e-15);
        assert!(c.penetration(&Point3::new(-0.1, 0.5, 0.0)).is_none());
        assert!(c.penetration(&Point3::new(10.1, 0.5, 0.0)).is_none());
        assert!(c.penetration(&Point3::new(5.0, 2.5, 0.0)).is_none());
    }

    #[test]
    fn sphere_normal_points_out() {
        let s = Shape::Sphere {
            center: [1.0, 1.0, 1.0],
            radius: 3.0,
        };
        let p = s.penetration(&Point3::new(1.0, 1.0, 3.0)).unwrap();
        assert!((p.depth - 1.0).abs() < 1e-15);
        assert!((p.normal - Vector3::z()).norm() < 1e-15);
    }

    /// A cylinder along x from 0 to 10 mm of radius 2, and a ball of radius 3 about (1, 1, 1).
    fn cylinder_and_ball() -> (CompiledShape, CompiledShape) {
        let c = CompiledShape::from(&Shape::Cylinder {
            start: [0.0, 0.0, 0.0],
            end: [10.0, 0.0, 0.0],
            radius: 2.0,
        });
        let s = CompiledShape::from(&Shape::Sphere {
            center: [1.0, 1.0, 1.0],
            radius: 3.0,
        });
        (c, s)
    }

    #[test]
    fn signed_depth_is_the_penetration_inside_and_the_clearance_outside() {
        let (c, s) = cylinder_and_ball();
        for (shape, inside) in [
            (c, Point3::new(5.0, 0.5, 0.3)),
            (s, Point3::new(1.5, 2.0, 0.2)),
        ] {
            let (depth, normal) = shape.signed_depth(&inside, 0.0).unwrap();
            let p = shape.penetration(&inside).unwrap();
            assert!((depth - p.depth).abs() < 1e-15 && (normal - p.normal).norm() < 1e-15);
        }
        // 0.5 mm outside the mantle, normal radial: found within reach 1, not within 0.4.
        let (depth, normal) = c.signed_depth(&Point3::new(5.0, 0.0, -2.5), 1.0).unwrap();
        assert!((depth + 0.5).abs() < 1e-15 && (normal + Vector3::z()).norm() < 1e-15);
        assert!(c.signed_depth(&Point3::new(5.0, 0.0, -2.5), 0.4).is_none());
        // Beyond an end face the mantle cannot touch the point, however close.
        assert!(c.signed_depth(&Point3::new(10.1, 0.5, 0.0), 5.0).is_none());
        let (depth, _) = s.signed_depth(&Point3::new(1.0, 6.0, 1.0), 3.0).unwrap();
        assert!((depth + 2.0).abs() < 1e-15);
    }

    /// The clearance is 0 inside and never more than the distance to any point inside (on a
    /// grid of points around each solid, against a grid of points inside); outside a ball
    /// and straight beyond a cylinder's end face it is that distance exactly. Computed
    /// together with the signed depth, both are bit for bit what each gives alone.
    #[test]
    fn clearance_is_a_lower_bound_on_the_move_into_the_solid() {
        let (c, s) = cylinder_and_ball();
        let grid = |step: f64| {
            let r: Vec<f64> = (-8..=8).map(|i| i as f64 * step).collect();
            let mut out = Vec::new();
            for &a in &r {
                for &b in &r {
                    for &d in &r {
                        out.push(Point3::new(5.0 + 1.6 * a, b, d));
                    }
                }
            }
            out
        };
        for shape in [c, s] {
            let points = grid(0.45);
            let inside: Vec<Point3<f64>> = grid(0.3)
                .into_iter()
                .filter(|y| shape.penetration(y).is_some())
                .collect();
            assert!(inside.len() > 100);
            for x in &points {
                let gap = shape.clearance(x);
                for reach in [0.0, 1.0, 3.0] {
                    let (both_gap, depth) = shape.clearance_and_depth(x, reach);
                    assert_eq!(both_gap.to_bits(), gap.to_bits(), "{x}");
                    let alone = shape.signed_depth(x, reach);
                    assert_eq!(
                        depth.map(|(d, n)| (d.to_bits(), n.map(f64::to_bits))),
                        alone.map(|(d, n)| (d.to_bits(), n.map(f64::to_bits))),
                        "{x} within {reach}"
                    );
                }
                if shape.penetration(x).is_some() {
                    assert_eq!(gap, 0.0, "{x}");
                }
                let nearest = inside
                    .iter()
                    .map(|y| (y - x).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(gap <= nearest + 1e-12, "{x}: {gap} > {nearest}");
            }
        }
        assert!((s.clearance(&Point3::new(1.0, 6.0, 1.0)) - 2.0).abs() < 1e-15);
        assert!((c.clearance(&Point3::new(10.5, 0.5, 0.0)) - 0.5).abs() < 1e-15);
        assert!((c.clearance(&Point3::new(-0.25, 0.0, 0.5)) - 0.25).abs() < 1e-15);
    }
}
