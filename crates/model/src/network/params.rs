use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::Model;
use super::layout::StringLayout;
use crate::error::ModelError;
use crate::json::read_json;
use crate::skeleton::{Body, BoneDims};

/// Overrides of one string's (or one structure's) material and length.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StringParams {
    /// Young's modulus E (MPa).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// Cross-section A (mm²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<f64>,
    /// Rest length of the whole string (mm); replaces a pre-strain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_length: Option<f64>,
    /// Pre-strain of the drape at the reference posture; replaces a rest length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pre_strain: Option<f64>,
}

/// Overrides of one bone's dimensions (mm).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoneParams {
    /// Joint-centre to joint-centre length (mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Shaft radius (mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Head sphere radius (mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_radius: Option<f64>,
}

impl BoneParams {
    /// `old` with these overrides applied (the fields given replace the bone's).
    pub fn applied_to(&self, old: BoneDims) -> BoneDims {
        BoneDims {
            length: self.length.unwrap_or(old.length),
            radius: self.radius.unwrap_or(old.radius),
            head_radius: self.head_radius.or(old.head_radius),
        }
    }
}

/// Overrides of one pulley.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PulleyParams {
    /// Radius (mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// A parameter file (schema `extensor-params/1`): overrides applied to a model before
/// assembly. Structure overrides apply to every string of that structure, then string
/// overrides to single strings.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// `extensor-params/1`.
    pub schema: String,
    /// Contact penalty stiffness (N/mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa: Option<f64>,
    /// By structure name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub structures: BTreeMap<String, StringParams>,
    /// By string name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub strings: BTreeMap<String, StringParams>,
    /// By bone.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub bones: BTreeMap<Body, BoneParams>,
    /// By pulley name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub pulleys: BTreeMap<String, PulleyParams>,
}

impl Params {
    /// Schema name of parameter files.
    pub const SCHEMA: &'static str = "extensor-params/1";

    /// No overrides: applied, it leaves the model as its file gives it.
    pub fn none() -> Params {
        Params {
            schema: Self::SCHEMA.into(),
            ..Params::default()
        }
    }

    /// Reads a parameter file.
    pub fn read(path: &Path) -> Result<Params, ModelError> {
        let p: Params = read_json(path)?;
        p.check_schema(&path.display().to_string())?;
        Ok(p)
    }

    /// Parses a parameter file's text (`extensor-params/1`); `source` names it in errors, as
    /// [`Params::read`] names the file.
    pub fn parse(text: &str, source: &str) -> Result<Params, ModelError> {
        let p: Params = crate::json::parse_json_typed(text, source)?;
        p.check_schema(source)?;
        Ok(p)
    }

    /// An error naming `source` unless the schema is [`Params::SCHEMA`].
    fn check_schema(&self, source: &str) -> Result<(), ModelError> {
        if self.schema != Self::SCHEMA {
            return Err(ModelError::invalid(
                source,
                "schema",
                format!("is {:?}; expected {:?}", self.schema, Self::SCHEMA),
            ));
        }
        Ok(())
    }

    /// The model with these overrides applied (and validated again). `file` names the
    /// parameter file in errors.
    ///
    /// Rest lengths are those of the model's [`super::Layout`], fixed on the model's own
    /// skeleton: a `rest_length` replaces a string's, a `pre_strain` is measured against its
    /// drape on that skeleton, and a bone or pulley override moves no rest length. Element
    /// counts never change. When a bone's length or shaft radius changes, what is attached
    /// to it follows (see [`morph_bone`]): its pulleys and the model's nodes given in its
    /// frame keep their place along the bone in proportion to its length and their distance
    /// from its surface. This is the "morphed" rule; a model that a builder can make again
    /// on the new bones takes the "rebuilt" one, [`Params::apply_rebuilt`] (both in
    /// [`super::Layout`]'s docs).
    pub fn apply(&self, model: &Model, file: &str) -> Result<Model, ModelError> {
        let mut out = model.clone();
        let unknown = |key: String, what: &str| {
            Err(ModelError::invalid(
                file,
                key,
                format!("no {what} of that name in {}", model.source),
            ))
        };
        if let Some(k) = self.kappa {
            out.file.kappa = k;
        }
        for (name, p) in &self.structures {
            let mut any = false;
            for (s, layout) in out
                .file
                .strings
                .iter_mut()
                .zip(out.layout.strings.iter_mut())
                .filter(|(s, _)| &s.structure == name)
            {
                apply_string(s, layout, p);
                any = true;
            }
            if !any {
                return unknown(format!("structures.{name}"), "structure");
            }
        }
        for (name, p) in &self.strings {
            match out
                .file
                .strings
                .iter_mut()
                .zip(out.layout.strings.iter_mut())
                .find(|(s, _)| &s.name == name)
            {
                Some((s, layout)) => apply_string(s, layout, p),
                None => return unknown(format!("strings.{name}"), "string"),
            }
        }
        for (body, p) in &self.bones {
            let Some(old) = out.skeleton.dims(*body).copied() else {
                return unknown(format!("bones.{body}"), "bone");
            };
            let new = p.applied_to(old);
            if !(new.length.is_finite() && new.length > 0.0 && new.radius.is_finite()) {
                // validate_skeleton below names the key; skip the morph of a broken bone.
                *out.skeleton.dims_mut(*body).expect("a bone") = new;
                continue;
            }
            morph_bone(&mut out, *body, &old, &new);
            *out.skeleton.dims_mut(*body).expect("a bone") = new;
        }
        for (name, p) in &self.pulleys {
            match out.skeleton.pulley_mut(name) {
                Some(q) => {
                    if let Some(r) = p.radius {
                        q.radius = r;
                    }
                }
                None => return unknown(format!("pulleys.{name}"), "pulley"),
            }
        }
        super::model::validate_skeleton(&out.skeleton, file)?;
        if !self.bones.is_empty() {
            settle_attachments(&mut out, 0.0, f64::INFINITY);
        }
        out.source = format!("{} with {file}", model.source);
        out.validate()?;
        for (s, layout) in out.file.strings.iter().zip(&out.layout.strings) {
            super::layout::check_length(layout.rest_length).map_err(|m| {
                ModelError::invalid(
                    file,
                    format!("string {:?}", s.name),
                    format!("rest length {m}"),
                )
            })?;
        }
        Ok(out)
    }
}

/// Puts every fixed node that a change of bones left inside a bone, head or pulley (at the
/// reference posture) back on its surface: an attachment on the base of a phalanx sits
/// against the head of the joint it spans (the terminal tendon's insertion on P3 beside the
/// DIP head), and stays there when that head grows. Moved along the outward normal, in the
/// node's own frame. Only nodes that lie deeper than `min_depth` and at most `max_depth` mm
/// deep are moved (the others are left as they are, for the model check to accept or name).
pub(crate) fn settle_attachments(model: &mut Model, min_depth: f64, max_depth: f64) {
    use crate::skeleton::SkeletonPose;
    let pose = SkeletonPose::new(&model.skeleton, model.file.reference_posture);
    let obstacles: Vec<_> = model
        .skeleton
        .local_obstacles()
        .into_iter()
        .map(|(_, body, shape)| shape.transformed(pose.pose(body)))
        .collect();
    for n in model.file.nodes.iter_mut().filter(|n| n.fixed) {
        let mut p = pose.to_global(n.body, &n.local);
        let depth = obstacles
            .iter()
            .filter_map(|o| o.penetration(&p))
            .map(|pen| pen.depth)
            .fold(0.0, f64::max);
        if depth <= min_depth || depth > max_depth {
            continue;
        }
        let mut moved = false;
        for _ in 0..6 {
            let mut again = false;
            for o in &obstacles {
                if let Some(pen) = o.penetration(&p) {
                    p += pen.normal * pen.depth;
                    again = true;
                    moved = true;
                }
            }
            if !again {
                break;
            }
        }
        if moved {
            let local = pose.pose(n.body).inverse_transform_point(&p);
            n.local = [local.x, local.y, local.z];
        }
    }
}

/// Moves what is attached to `body` when its dimensions change from `old` to `new`: every
/// model node given in its frame and every pulley fixed to it. Along the bone (its local x),
/// a point between the bone's ends keeps its fraction of the length, and one beyond an end
/// moves with that end; across it, a point keeps its distance from the shaft's surface (its
/// distance from the axis changes by the change of shaft radius). A head radius change moves
/// nothing. Muscle origins are in the ground frame and do not move.
pub fn morph_bone(model: &mut Model, body: Body, old: &BoneDims, new: &BoneDims) {
    for n in model.file.nodes.iter_mut().filter(|n| n.body == body) {
        n.local = morph_point(n.local, body, old, new);
    }
    for q in model.skeleton.pulleys.iter_mut().filter(|q| q.body == body) {
        q.center = morph_point(q.center, body, old, new);
    }
}

/// Where a point given in `body`'s frame goes when the bone's dimensions change from `old`
/// to `new` (see [`morph_bone`]).
pub fn morph_point(p: [f64; 3], body: Body, old: &BoneDims, new: &BoneDims) -> [f64; 3] {
    let (lo, hi, lo_new, hi_new) = if body == Body::Metacarpal {
        (-old.length, 0.0, -new.length, 0.0)
    } else {
        (0.0, old.length, 0.0, new.length)
    };
    let x = p[0];
    let x_new = if x < lo {
        x - lo + lo_new
    } else if x > hi {
        x - hi + hi_new
    } else {
        lo_new + (x - lo) * (hi_new - lo_new) / (hi - lo)
    };
    let dr = new.radius - old.radius;
    let rho = (p[1] * p[1] + p[2] * p[2]).sqrt();
    let scale = if rho > 0.0 && rho + dr > 0.0 {
        (rho + dr) / rho
    } else {
        1.0
    };
    [x_new, p[1] * scale, p[2] * scale]
}

/// Carries node positions (global, mm) found on skeleton `from` at `posture` over to
/// skeleton `to` at the same posture: each point is taken into the frame of the bone whose
/// axis it is nearest, moved with that bone as [`morph_point`] moves attachments, and put
/// back in global coordinates. A solution of one parameter set so becomes a close warm start
/// for another whose bones differ (points in the ground frame, farther than `reach` mm from
/// every bone's axis, stay where they are).
pub fn carry_positions(
    positions: &[nalgebra::Point3<f64>],
    from: &crate::skeleton::SkeletonSpec,
    to: &crate::skeleton::SkeletonSpec,
    posture: crate::skeleton::Posture,
    reach: f64,
) -> Vec<nalgebra::Point3<f64>> {
    use crate::skeleton::SkeletonPose;
    let pf = SkeletonPose::new(from, posture);
    let pt = SkeletonPose::new(to, posture);
    positions
        .iter()
        .map(|p| match pf.nearest_axis(p) {
            (body, q, dist) if dist <= reach => {
                let moved = morph_point(
                    [q.x, q.y, q.z],
                    body,
                    from.dims(body).expect("a bone"),
                    to.dims(body).expect("a bone"),
                );
                pt.pose(body) * nalgebra::Point3::from(moved)
            }
            _ => *p,
        })
        .collect()
}

fn apply_string(s: &mut super::ModelString, layout: &mut StringLayout, p: &StringParams) {
    if let Some(v) = p.youngs_modulus {
        s.youngs_modulus = v;
    }
    if let Some(v) = p.area {
        s.area = v;
    }
    if let Some(v) = p.rest_length {
        s.rest_length = Some(v);
        s.pre_strain = None;
        layout.rest_length = v;
    }
    if let Some(v) = p.pre_strain {
        s.pre_strain = Some(v);
        s.rest_length = None;
        layout.rest_length = layout.drape_length / (1.0 + v);
    }
}
