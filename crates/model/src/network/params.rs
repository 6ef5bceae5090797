use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::Model;
use crate::error::{ModelError, read_json};
use crate::skeleton::Body;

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

    /// Reads a parameter file.
    pub fn read(path: &Path) -> Result<Params, ModelError> {
        let (p, _): (Params, _) = read_json(path)?;
        if p.schema != Self::SCHEMA {
            return Err(ModelError::invalid(
                path.display().to_string(),
                "schema",
                format!("is {:?}; expected {:?}", p.schema, Self::SCHEMA),
            ));
        }
        Ok(p)
    }

    /// The model with these overrides applied (and validated again). `file` names the
    /// parameter file in errors.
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
            for s in out.file.strings.iter_mut().filter(|s| &s.structure == name) {
                apply_string(s, p);
                any = true;
            }
            if !any {
                return unknown(format!("structures.{name}"), "structure");
            }
        }
        for (name, p) in &self.strings {
            match out.file.strings.iter_mut().find(|s| &s.name == name) {
                Some(s) => apply_string(s, p),
                None => return unknown(format!("strings.{name}"), "string"),
            }
        }
        for (body, p) in &self.bones {
            let Some(d) = out.skeleton.dims_mut(*body) else {
                return unknown(format!("bones.{body}"), "bone");
            };
            if let Some(v) = p.length {
                d.length = v;
            }
            if let Some(v) = p.radius {
                d.radius = v;
            }
            if let Some(v) = p.head_radius {
                d.head_radius = Some(v);
            }
        }
        for (name, p) in &self.pulleys {
            match out.skeleton.pulleys.iter_mut().find(|q| &q.name == name) {
                Some(q) => {
                    if let Some(r) = p.radius {
                        q.radius = r;
                    }
                }
                None => return unknown(format!("pulleys.{name}"), "pulley"),
            }
        }
        super::model::validate_skeleton(&out.skeleton, file)?;
        out.source = format!("{} with {file}", model.source);
        out.validate()?;
        Ok(out)
    }
}

fn apply_string(s: &mut super::ModelString, p: &StringParams) {
    if let Some(v) = p.youngs_modulus {
        s.youngs_modulus = v;
    }
    if let Some(v) = p.area {
        s.area = v;
    }
    if let Some(v) = p.rest_length {
        s.rest_length = Some(v);
        s.pre_strain = None;
    }
    if let Some(v) = p.pre_strain {
        s.pre_strain = Some(v);
        s.rest_length = None;
    }
}
