use std::fmt;

use serde::{Deserialize, Serialize};

use crate::geometry::Shape;

/// A rigid body of the finger, or the ground.
///
/// The metacarpal is fixed to the ground: both share the global frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Body {
    /// Nothing: a point fixed in the global frame.
    Ground,
    /// The metacarpal (fixed; its frame is the global frame).
    Metacarpal,
    /// The proximal phalanx P1.
    Proximal,
    /// The middle phalanx P2.
    Middle,
    /// The distal phalanx P3.
    Distal,
}

impl Body {
    /// The four bones, proximal to distal.
    pub const BONES: [Body; 4] = [Body::Metacarpal, Body::Proximal, Body::Middle, Body::Distal];

    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Body::Ground => "ground",
            Body::Metacarpal => "metacarpal",
            Body::Proximal => "proximal",
            Body::Middle => "middle",
            Body::Distal => "distal",
        }
    }

    /// Parses a name used in files.
    pub fn from_name(name: &str) -> Option<Body> {
        [Body::Ground]
            .into_iter()
            .chain(Body::BONES)
            .find(|b| b.name() == name)
    }
}

impl fmt::Display for Body {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Dimensions of one bone (mm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoneDims {
    /// Joint-centre to joint-centre length (for the distal phalanx: DIP centre to the tip), mm.
    pub length: f64,
    /// Radius of the shaft cylinder (mm).
    pub radius: f64,
    /// Radius of the head sphere at the distal joint (mm); `None` for the distal phalanx,
    /// whose tip is capped by a sphere of the shaft radius.
    #[serde(default)]
    pub head_radius: Option<f64>,
}

/// A thin cylinder fixed to a bone that keeps strings from bowstringing (pulleys a-e).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pulley {
    /// Name, e.g. `"a"`.
    pub name: String,
    /// What it is, in words.
    #[serde(default)]
    pub description: String,
    /// The bone it is fixed to.
    pub body: Body,
    /// Centre in the bone's local frame (mm).
    pub center: [f64; 3],
    /// Direction of its axis in the bone's local frame (need not be unit).
    pub axis: [f64; 3],
    /// Length along the axis (mm).
    pub length: f64,
    /// Radius (mm).
    pub radius: f64,
}

impl Pulley {
    /// The pulley as a cylinder in its bone's local frame.
    pub fn local_shape(&self) -> Shape {
        let c = nalgebra::Vector3::from(self.center);
        let a = nalgebra::Vector3::from(self.axis).normalize() * (0.5 * self.length);
        Shape::Cylinder {
            start: (c - a).into(),
            end: (c + a).into(),
            radius: self.radius,
        }
    }
}

/// The skeleton file (`data/skeleton/*.json`): bone dimensions and pulleys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkeletonSpec {
    /// Must be `"extensor-skeleton/1"`.
    pub schema: String,
    /// Where the numbers come from.
    #[serde(default)]
    pub source: String,
    /// Metacarpal (head = MCP head).
    pub metacarpal: BoneDims,
    /// Proximal phalanx (head = PIP head).
    pub proximal: BoneDims,
    /// Middle phalanx (head = DIP head).
    pub middle: BoneDims,
    /// Distal phalanx.
    pub distal: BoneDims,
    /// Pulleys a-e.
    #[serde(default)]
    pub pulleys: Vec<Pulley>,
}

impl SkeletonSpec {
    /// Schema name of skeleton files.
    pub const SCHEMA: &'static str = "extensor-skeleton/1";

    /// The pulley named `name`, if the skeleton has one.
    pub fn pulley(&self, name: &str) -> Option<&Pulley> {
        self.pulleys.iter().find(|p| p.name == name)
    }

    /// The pulley named `name`, mutable, if the skeleton has one.
    pub fn pulley_mut(&mut self, name: &str) -> Option<&mut Pulley> {
        self.pulleys.iter_mut().find(|p| p.name == name)
    }

    /// Whether the skeleton has a pulley named `name`.
    pub fn has_pulley(&self, name: &str) -> bool {
        self.pulley(name).is_some()
    }

    /// Dimensions of a bone; `None` for the ground.
    pub fn dims(&self, body: Body) -> Option<&BoneDims> {
        match body {
            Body::Ground => None,
            Body::Metacarpal => Some(&self.metacarpal),
            Body::Proximal => Some(&self.proximal),
            Body::Middle => Some(&self.middle),
            Body::Distal => Some(&self.distal),
        }
    }

    /// Mutable dimensions of a bone; `None` for the ground.
    pub fn dims_mut(&mut self, body: Body) -> Option<&mut BoneDims> {
        match body {
            Body::Ground => None,
            Body::Metacarpal => Some(&mut self.metacarpal),
            Body::Proximal => Some(&mut self.proximal),
            Body::Middle => Some(&mut self.middle),
            Body::Distal => Some(&mut self.distal),
        }
    }

    /// Every obstacle of the skeleton in the local frame of its bone: `(name, body, shape)`.
    ///
    /// Per bone: the shaft cylinder, then the head sphere at its distal joint (the distal
    /// phalanx gets a tip cap of its shaft radius, the metacarpal a base cap); then the pulleys.
    pub fn local_obstacles(&self) -> Vec<(String, Body, Shape)> {
        let mut out = Vec::new();
        for body in Body::BONES {
            let d = self.dims(body).expect("a bone");
            // The metacarpal's frame has its origin at the MCP centre and the bone along -x;
            // every other bone starts at its proximal joint centre and runs along +x.
            let (base, head) = if body == Body::Metacarpal {
                ([-d.length, 0.0, 0.0], [0.0, 0.0, 0.0])
            } else {
                ([0.0, 0.0, 0.0], [d.length, 0.0, 0.0])
            };
            out.push((
                format!("{}_shaft", body.name()),
                body,
                Shape::Cylinder {
                    start: base,
                    end: head,
                    radius: d.radius,
                },
            ));
            let (head_name, head_radius) = match (body, d.head_radius) {
                (Body::Metacarpal, r) => ("mcp_head", r.unwrap_or(d.radius)),
                (Body::Proximal, r) => ("pip_head", r.unwrap_or(d.radius)),
                (Body::Middle, r) => ("dip_head", r.unwrap_or(d.radius)),
                (_, r) => ("fingertip_cap", r.unwrap_or(d.radius)),
            };
            out.push((
                head_name.to_string(),
                body,
                Shape::Sphere {
                    center: head,
                    radius: head_radius,
                },
            ));
            if body == Body::Metacarpal {
                out.push((
                    "metacarpal_base_cap".to_string(),
                    body,
                    Shape::Sphere {
                        center: base,
                        radius: d.radius,
                    },
                ));
            }
        }
        for p in &self.pulleys {
            out.push((format!("pulley_{}", p.name), p.body, p.local_shape()));
        }
        out
    }
}
