//! The identification's experiment file (`experiments/identify.json`,
//! `extensor-experiment/1`): what is free, within which bounds, and the swarm's settings.
//!
//! ```json
//! {"schema": "extensor-experiment/1", "name": "identify", "model": "full",
//!  "data": "data/strains/synthetic.csv", "seed": 2025,
//!  "free": [
//!    {"kind": "youngs_modulus", "structures": ["extensor_medial_band"], "bounds": [65, 157]},
//!    {"kind": "rest_length", "strings": ["extensor_medial_band"], "bounds": [-3, 3]},
//!    {"kind": "pulley_radius", "pulley": "b", "bounds": [1.0, 3.0]}],
//!  "swarm": {"particles": 35, "iterations": 15}}
//! ```
//!
//! A `youngs_modulus` parameter is one E (MPa) shared by the listed structures; a
//! `rest_length` parameter is one shift (mm) added to the model's rest length of each listed
//! string; a `pulley_radius` is that pulley's radius (mm). Everything else keeps the model's
//! (or the base parameter file's) value.

use std::collections::BTreeMap;

use extensor_model::network::{Model, Params, StringParams};
use extensor_model::sensitivity::Parameter;
use serde::{Deserialize, Serialize};

use crate::error::IdentifyError;
use crate::swarm::SwarmSettings;

/// The schema name of experiment files.
pub const EXPERIMENT_SCHEMA: &str = "extensor-experiment/1";

/// What kind of number a free parameter is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FreeKind {
    /// Young's modulus E (MPa) of structures.
    YoungsModulus,
    /// A shift (mm) of the rest length of strings.
    RestLength,
    /// A pulley's radius (mm).
    PulleyRadius,
}

/// One free parameter of the identification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeParameter {
    /// What it is.
    pub kind: FreeKind,
    /// For `youngs_modulus`: the structures sharing it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub structures: Vec<String>,
    /// For `rest_length`: the strings whose rest length it shifts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub strings: Vec<String>,
    /// For `pulley_radius`: the pulley.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pulley: Option<String>,
    /// Lower and upper bound (MPa, mm or mm).
    pub bounds: [f64; 2],
}

impl FreeParameter {
    /// A short name, e.g. `E(extensor_medial_band)`, `dL(ulnar_lateral_band+radial_lateral_band)`.
    pub fn name(&self) -> String {
        match self.kind {
            FreeKind::YoungsModulus => format!("E({})", self.structures.join("+")),
            FreeKind::RestLength => format!("dL({})", self.strings.join("+")),
            FreeKind::PulleyRadius => format!("r({})", self.pulley.as_deref().unwrap_or("?")),
        }
    }

    /// Its unit.
    pub fn unit(&self) -> &'static str {
        match self.kind {
            FreeKind::YoungsModulus => "MPa",
            FreeKind::RestLength | FreeKind::PulleyRadius => "mm",
        }
    }

    /// The first structure, string or pulley it sets that `model` does not have: its key in
    /// the experiment (`structures`, `strings`, `pulley`), what it is, and its name.
    pub fn first_missing<'a>(
        &'a self,
        model: &Model,
    ) -> Option<(&'static str, &'static str, &'a str)> {
        match self.kind {
            FreeKind::YoungsModulus => self
                .structures
                .iter()
                .find(|s| !model.has_structure(s))
                .map(|s| ("structures", "structure", s.as_str())),
            FreeKind::RestLength => self
                .strings
                .iter()
                .find(|s| model.string_index(s).is_none())
                .map(|s| ("strings", "string", s.as_str())),
            FreeKind::PulleyRadius => self
                .pulley
                .as_deref()
                .filter(|n| !model.skeleton.has_pulley(n))
                .map(|n| ("pulley", "pulley", n)),
        }
    }

    /// The model-level parameters it moves together (derivatives add up over them).
    pub fn sensitivity_parameters(&self) -> Vec<Parameter> {
        match self.kind {
            FreeKind::YoungsModulus => self
                .structures
                .iter()
                .map(|s| Parameter::StructureModulus(s.clone()))
                .collect(),
            FreeKind::RestLength => self
                .strings
                .iter()
                .map(|s| Parameter::StringRestLength(s.clone()))
                .collect(),
            FreeKind::PulleyRadius => vec![Parameter::PulleyRadius(
                self.pulley.clone().unwrap_or_default(),
            )],
        }
    }
}

/// The settings of the refinement after the swarm (Levenberg-Marquardt).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefineSettings {
    /// Whether to refine at all.
    pub enabled: bool,
    /// Most iterations (each one Jacobian and one or more trial solves).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction of it.
    pub relative_tolerance: f64,
    /// Stop when the cost falls below this (the RMSE, in the cost's units).
    pub absolute_tolerance: f64,
    /// Starting damping lambda (dimensionless, Marquardt's scaling): each step solves
    /// (J^T J + lambda D) dx = -J^T r with D_kk = max((J^T J)_kk, 1e-12 max_j (J^T J)_jj);
    /// lambda is divided by 3 after an accepted step, multiplied by 10 after a rejected one,
    /// and the refinement stops (`no_decrease`) once it exceeds 1e16.
    pub initial_damping: f64,
}

impl Default for RefineSettings {
    fn default() -> Self {
        RefineSettings {
            enabled: true,
            max_iterations: 40,
            relative_tolerance: 1e-6,
            absolute_tolerance: 1e-12,
            initial_damping: 1e-3,
        }
    }
}

/// An identification experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifyExperiment {
    /// `extensor-experiment/1`.
    pub schema: String,
    /// Its name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// The model: a built-in name (`full`, ...) or a path relative to this experiment
    /// file's folder.
    pub model: String,
    /// A parameter file applied to the model before the free parameters (optional; a path
    /// relative to this experiment file's folder, or absolute).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub params: Option<String>,
    /// The strain data file (a path relative to this experiment file's folder, or absolute).
    pub data: String,
    /// The swarm's seed.
    pub seed: u64,
    /// The free parameters.
    pub free: Vec<FreeParameter>,
    /// The swarm.
    #[serde(default)]
    pub swarm: SwarmSettings,
    /// The refinement.
    #[serde(default)]
    pub refine: RefineSettings,
}

impl IdentifyExperiment {
    /// Parses and checks an experiment file's text against `model` (which must be the model
    /// it names, with its base parameters applied).
    pub fn parse(text: &str, file: &str) -> Result<IdentifyExperiment, IdentifyError> {
        // Straight from the text (not through a Value) so that errors keep both the key
        // path and serde_json's line and column.
        let exp: IdentifyExperiment = extensor_model::json::parse_json(text)
            .map_err(|e| IdentifyError::experiment(file, e.path, e.message))?;
        if exp.schema != EXPERIMENT_SCHEMA {
            return Err(IdentifyError::experiment(
                file,
                "schema",
                format!("is {:?}; expected {EXPERIMENT_SCHEMA:?}", exp.schema),
            ));
        }
        exp.swarm
            .check()
            .map_err(|(k, m)| IdentifyError::experiment(file, format!("swarm.{k}"), m))?;
        let r = &exp.refine;
        if r.max_iterations > 10_000
            || !(r.relative_tolerance.is_finite() && r.relative_tolerance >= 0.0)
            || !(r.absolute_tolerance.is_finite() && r.absolute_tolerance >= 0.0)
            || !(r.initial_damping.is_finite() && r.initial_damping > 0.0)
        {
            return Err(IdentifyError::experiment(
                file,
                "refine",
                "max_iterations must be at most 10000, tolerances finite and >= 0, initial_damping > 0",
            ));
        }
        Ok(exp)
    }

    /// Checks the free parameters against `model`: every structure, string and pulley
    /// exists, the bounds are ordered and inside what the model accepts.
    pub fn check_against(&self, model: &Model, file: &str) -> Result<(), IdentifyError> {
        if self.free.is_empty() {
            return Err(IdentifyError::experiment(file, "free", "no free parameter"));
        }
        // Each structure's modulus, string's rest length and pulley's radius is one number:
        // two free parameters setting it (or one listing it twice) would overwrite each other.
        let mut seen: BTreeMap<(FreeKind, &str), usize> = BTreeMap::new();
        for (i, p) in self.free.iter().enumerate() {
            let (k, targets): (&str, Vec<&str>) = match p.kind {
                FreeKind::YoungsModulus => (
                    "structures",
                    p.structures.iter().map(String::as_str).collect(),
                ),
                FreeKind::RestLength => ("strings", p.strings.iter().map(String::as_str).collect()),
                FreeKind::PulleyRadius => ("pulley", p.pulley.as_deref().into_iter().collect()),
            };
            for t in targets {
                if let Some(&j) = seen.get(&(p.kind, t)) {
                    let what = match p.kind {
                        FreeKind::YoungsModulus => "the modulus of structure",
                        FreeKind::RestLength => "the rest length of string",
                        FreeKind::PulleyRadius => "the radius of pulley",
                    };
                    let where_ = if j == i {
                        "twice in this entry".to_string()
                    } else {
                        format!("already by free[{j}]")
                    };
                    return Err(IdentifyError::experiment(
                        file,
                        format!("free[{i}].{k}"),
                        format!("{what} {t:?} is set {where_}: each may be free once"),
                    ));
                }
                seen.insert((p.kind, t), i);
            }
        }
        for (i, p) in self.free.iter().enumerate() {
            let key = |k: &str| format!("free[{i}].{k}");
            let bad = |k: &str, m: String| Err(IdentifyError::experiment(file, key(k), m));
            let [lo, hi] = p.bounds;
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return bad(
                    "bounds",
                    format!("[{lo}, {hi}] must be finite with lower < upper"),
                );
            }
            if let Some((k, what, name)) = p.first_missing(model) {
                let of = match p.kind {
                    FreeKind::PulleyRadius => "the skeleton",
                    _ => model.source.as_str(),
                };
                return bad(k, format!("{name:?} is not a {what} of {of}"));
            }
            match p.kind {
                FreeKind::YoungsModulus => {
                    if p.structures.is_empty() {
                        return bad("structures", "names no structure".into());
                    }
                    if lo <= 0.0 {
                        return bad(
                            "bounds",
                            format!("a modulus must be > 0 MPa, lower bound is {lo}"),
                        );
                    }
                }
                FreeKind::RestLength => {
                    if p.strings.is_empty() {
                        return bad("strings", "names no string".into());
                    }
                    for s in &p.strings {
                        let i = model.string_index(s).expect("checked above");
                        let rest = model.layout.strings[i].rest_length;
                        if rest + lo <= 0.0 {
                            return bad(
                                "bounds",
                                format!(
                                    "a shift of {lo} mm would leave string {s:?} (rest length {rest:.3} mm) without length"
                                ),
                            );
                        }
                    }
                }
                FreeKind::PulleyRadius => {
                    if p.pulley.is_none() {
                        return bad("pulley", "names no pulley".into());
                    }
                    if lo <= 0.0 {
                        return bad(
                            "bounds",
                            format!("a radius must be > 0 mm, lower bound is {lo}"),
                        );
                    }
                }
            }
        }
        // Both bounds must give models the model crate accepts (a pulley thicker than its
        // bone, say, is refused now rather than by every particle).
        for corner in [0, 1] {
            let x: Vec<f64> = self.free.iter().map(|p| p.bounds[corner]).collect();
            let params = self.to_params(model, &x);
            params.apply(model, file).map_err(|e| {
                IdentifyError::experiment(
                    file,
                    "free",
                    format!(
                        "the {} bounds give a model that cannot be: {e}",
                        ["lower", "upper"][corner]
                    ),
                )
            })?;
        }
        Ok(())
    }

    /// The parameter overrides that the vector `x` (one value per free parameter, in order)
    /// stands for, on top of `model` (rest lengths shift the model's).
    pub fn to_params(&self, model: &Model, x: &[f64]) -> Params {
        let mut p = Params {
            schema: Params::SCHEMA.to_string(),
            ..Params::default()
        };
        for (fp, &v) in self.free.iter().zip(x) {
            match fp.kind {
                FreeKind::YoungsModulus => {
                    for s in &fp.structures {
                        p.structures.entry(s.clone()).or_default().youngs_modulus = Some(v);
                    }
                }
                FreeKind::RestLength => {
                    for s in &fp.strings {
                        let i = model.string_index(s).expect("checked");
                        let entry: &mut StringParams = p.strings.entry(s.clone()).or_default();
                        entry.rest_length = Some(model.layout.strings[i].rest_length + v);
                    }
                }
                FreeKind::PulleyRadius => {
                    let name = fp.pulley.clone().expect("checked");
                    p.pulleys.entry(name).or_default().radius = Some(v);
                }
            }
        }
        p
    }

    /// The whole parameter file of `x`: `base` (the overrides the experiment starts from)
    /// with [`IdentifyExperiment::to_params`] of `x` on top, relative to `base_model`, the
    /// model with `base` applied. What an identification writes as identified_params.json.
    pub fn params_at(&self, base: &Params, base_model: &Model, x: &[f64]) -> Params {
        merge_params(base, &self.to_params(base_model, x))
    }

    /// The vector that `params` stands for, relative to `model`: the inverse of
    /// [`IdentifyExperiment::to_params`], read off `model` with `params` applied (so a
    /// pre-strain or a structure-wide override counts too). A tied parameter takes the mean
    /// of its targets.
    pub fn from_params(
        &self,
        model: &Model,
        params: &Params,
    ) -> Result<Vec<f64>, extensor_model::ModelError> {
        let applied = params.apply(model, "parameters")?;
        Ok(self
            .free
            .iter()
            .map(|fp| {
                let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
                match fp.kind {
                    FreeKind::YoungsModulus => mean(
                        fp.structures
                            .iter()
                            .map(|s| structure_modulus(&applied, s))
                            .collect(),
                    ),
                    FreeKind::RestLength => mean(
                        fp.strings
                            .iter()
                            .map(|s| {
                                let i = model.string_index(s).expect("checked");
                                applied.layout.strings[i].rest_length
                                    - model.layout.strings[i].rest_length
                            })
                            .collect(),
                    ),
                    FreeKind::PulleyRadius => {
                        let name = fp.pulley.as_deref().expect("checked");
                        applied
                            .skeleton
                            .pulleys
                            .iter()
                            .find(|q| q.name == name)
                            .map_or(f64::NAN, |q| q.radius)
                    }
                }
            })
            .collect())
    }

    /// The model's own values of the free parameters (MPa, mm shift 0, mm).
    pub fn nominal(&self, model: &Model) -> Vec<f64> {
        let none = Params {
            schema: Params::SCHEMA.to_string(),
            ..Params::default()
        };
        self.from_params(model, &none)
            .expect("the model itself applies")
    }

    /// The free parameters' names, in order.
    pub fn names(&self) -> Vec<String> {
        self.free.iter().map(FreeParameter::name).collect()
    }
}

/// The mean Young's modulus of a structure's strings (MPa).
pub fn structure_modulus(model: &Model, structure: &str) -> f64 {
    let v: Vec<f64> = model
        .file
        .strings
        .iter()
        .filter(|s| s.structure == structure)
        .map(|s| s.youngs_modulus)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// A parameter file's overrides merged: `top` over `base` (a key set in both takes `top`'s).
pub fn merge_params(base: &Params, top: &Params) -> Params {
    fn merge<K: Ord + Clone, V: Clone>(
        a: &BTreeMap<K, V>,
        b: &BTreeMap<K, V>,
        f: impl Fn(&V, &V) -> V,
    ) -> BTreeMap<K, V> {
        let mut out = a.clone();
        for (k, v) in b {
            let merged = match a.get(k) {
                Some(old) => f(old, v),
                None => v.clone(),
            };
            out.insert(k.clone(), merged);
        }
        out
    }
    let strings = |a: &StringParams, b: &StringParams| StringParams {
        youngs_modulus: b.youngs_modulus.or(a.youngs_modulus),
        area: b.area.or(a.area),
        rest_length: b.rest_length.or(if b.pre_strain.is_some() {
            None
        } else {
            a.rest_length
        }),
        pre_strain: b.pre_strain.or(if b.rest_length.is_some() {
            None
        } else {
            a.pre_strain
        }),
    };
    Params {
        schema: Params::SCHEMA.to_string(),
        kappa: top.kappa.or(base.kappa),
        structures: merge(&base.structures, &top.structures, strings),
        strings: merge(&base.strings, &top.strings, strings),
        bones: merge(&base.bones, &top.bones, |a, b| {
            extensor_model::network::BoneParams {
                length: b.length.or(a.length),
                radius: b.radius.or(a.radius),
                head_radius: b.head_radius.or(a.head_radius),
            }
        }),
        pulleys: merge(&base.pulleys, &top.pulleys, |a, b| {
            extensor_model::network::PulleyParams {
                radius: b.radius.or(a.radius),
            }
        }),
    }
}
