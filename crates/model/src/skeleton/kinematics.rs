use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::{Body, Joint, Posture, SkeletonSpec};

/// The pose of one body: local frame to global frame.
pub type Pose = Isometry3<f64>;

/// A joint at a posture: centre and axis in global coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFrame {
    /// `mcp_flexion`, `mcp_abduction`, `pip_flexion` or `dip_flexion`.
    pub name: &'static str,
    /// Joint centre (mm, global).
    pub center: Point3<f64>,
    /// Unit axis: a positive rotation about it (right-hand rule) flexes the joint, or for
    /// `mcp_abduction` deviates the finger radially.
    pub axis: Vector3<f64>,
    /// The bodies distal to the joint.
    pub distal_bodies: Vec<Body>,
}

/// The poses of all bones at a posture.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonPose {
    /// The posture these poses belong to.
    pub posture: Posture,
    poses: [Pose; 4],
    dims: [f64; 4],
}

impl SkeletonPose {
    /// Forward kinematics: every bone's pose at `posture`.
    pub fn new(skeleton: &SkeletonSpec, posture: Posture) -> SkeletonPose {
        let flex =
            |deg: f64| UnitQuaternion::from_axis_angle(&-Vector3::z_axis(), deg.to_radians());
        let abd = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), posture.abd.to_radians());
        let mc = Pose::identity();
        let p1_rot = abd * flex(posture.mcp);
        let p1 = Pose::from_parts(Translation3::identity(), p1_rot);
        let p2 = chain(&p1, skeleton.proximal.length, flex(posture.pip));
        let p3 = chain(&p2, skeleton.middle.length, flex(posture.dip));
        SkeletonPose {
            posture,
            poses: [mc, p1, p2, p3],
            dims: [
                skeleton.metacarpal.length,
                skeleton.proximal.length,
                skeleton.middle.length,
                skeleton.distal.length,
            ],
        }
    }

    /// The pose of a body (the ground shares the metacarpal's frame).
    pub fn pose(&self, body: Body) -> &Pose {
        match body {
            Body::Ground | Body::Metacarpal => &self.poses[0],
            Body::Proximal => &self.poses[1],
            Body::Middle => &self.poses[2],
            Body::Distal => &self.poses[3],
        }
    }

    /// A point given in a body's local frame, in global coordinates (mm).
    pub fn to_global(&self, body: Body, local: &[f64; 3]) -> Point3<f64> {
        self.pose(body) * Point3::from(*local)
    }

    /// The fingertip: the distal end of the distal phalanx (mm, global).
    pub fn fingertip(&self) -> Point3<f64> {
        self.to_global(Body::Distal, &[self.dims[3], 0.0, 0.0])
    }

    /// The fingertip in the distal phalanx's local frame (mm).
    pub fn fingertip_local(&self) -> [f64; 3] {
        [self.dims[3], 0.0, 0.0]
    }

    /// The bone whose axis segment is nearest to `p` (mm, global), `p` in that bone's local
    /// frame, and the angle (deg) of `p` from the sagittal plane seen from the nearest point
    /// of the axis: around the shaft over a shaft, from the joint centre beyond an end. The
    /// metacarpal's axis runs from `-length` to its head at 0, a phalanx's from its base at 0
    /// to `length`.
    pub fn nearest_bone(&self, p: &Point3<f64>) -> (Body, Point3<f64>, f64) {
        let (body, q, _) = self.nearest_axis(p);
        let len = self.dims[Body::BONES.iter().position(|&b| b == body).expect("a bone")];
        let (lo, hi) = if body == Body::Metacarpal {
            (-len, 0.0)
        } else {
            (0.0, len)
        };
        let v = q - Point3::new(q.x.clamp(lo, hi), 0.0, 0.0);
        let angle = if lo < q.x && q.x < hi {
            v.z.atan2(v.y).abs()
        } else {
            v.z.abs().atan2(v.x.hypot(v.y.max(0.0)))
        };
        (body, q, angle.to_degrees())
    }

    /// The bone whose axis segment is nearest to `p` (mm, global), `p` in that bone's local
    /// frame, and its distance from that segment (mm); the axes as in [`Self::nearest_bone`].
    pub fn nearest_axis(&self, p: &Point3<f64>) -> (Body, Point3<f64>, f64) {
        let mut best: Option<(f64, Body, Point3<f64>)> = None;
        for (i, body) in Body::BONES.into_iter().enumerate() {
            let q = self.pose(body).inverse_transform_point(p);
            let len = self.dims[i];
            let (lo, hi) = if body == Body::Metacarpal {
                (-len, 0.0)
            } else {
                (0.0, len)
            };
            let dist = (q - Point3::new(q.x.clamp(lo, hi), 0.0, 0.0)).norm();
            if best.as_ref().is_none_or(|b| dist < b.0) {
                best = Some((dist, body, q));
            }
        }
        let (dist, body, q) = best.expect("four bones");
        (body, q, dist)
    }

    /// The four joints at this posture, in the order MCP flexion, MCP ab/adduction, PIP, DIP.
    pub fn joints(&self) -> Vec<JointFrame> {
        let axis_of = |body: Body| self.pose(body).rotation * -Vector3::z();
        let origin = |body: Body| self.pose(body) * Point3::origin();
        vec![
            JointFrame {
                name: Joint::McpFlexion.name(),
                center: origin(Body::Proximal),
                axis: axis_of(Body::Proximal),
                distal_bodies: vec![Body::Proximal, Body::Middle, Body::Distal],
            },
            JointFrame {
                name: Joint::McpAbduction.name(),
                center: origin(Body::Proximal),
                axis: Vector3::y(),
                distal_bodies: vec![Body::Proximal, Body::Middle, Body::Distal],
            },
            JointFrame {
                name: Joint::PipFlexion.name(),
                center: origin(Body::Middle),
                axis: axis_of(Body::Middle),
                distal_bodies: vec![Body::Middle, Body::Distal],
            },
            JointFrame {
                name: Joint::DipFlexion.name(),
                center: origin(Body::Distal),
                axis: axis_of(Body::Distal),
                distal_bodies: vec![Body::Distal],
            },
        ]
    }
}

fn chain(parent: &Pose, parent_length: f64, rot: UnitQuaternion<f64>) -> Pose {
    let origin = parent * Point3::new(parent_length, 0.0, 0.0);
    Pose::from_parts(Translation3::from(origin.coords), parent.rotation * rot)
}
