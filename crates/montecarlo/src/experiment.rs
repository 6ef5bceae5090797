//! The Monte Carlo experiment file (`experiments/montecarlo.json`, `extensor-experiment/1`).

use serde::{Deserialize, Serialize};

use crate::error::MonteCarloError;

/// The schema name of experiment files.
pub const EXPERIMENT_SCHEMA: &str = "extensor-experiment/1";

/// How far each perturbed quantity may move: uniform on [-range, +range] about its nominal
/// value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ranges {
    /// Young's modulus of every string of these structures, each string drawn on its own
    /// (MPa).
    pub youngs_modulus_mpa: f64,
    /// The structures whose strings' E is perturbed (the bands and the fibres).
    pub youngs_modulus_structures: Vec<String>,
    /// Rest length of every string of these structures, each on its own (mm).
    pub rest_length_mm: f64,
    /// The structures whose strings' rest length is perturbed (the bands).
    pub rest_length_structures: Vec<String>,
    /// Each bone's length (mm).
    pub bone_length_mm: f64,
    /// Each bone's shaft radius and each head radius (mm).
    pub bone_radius_mm: f64,
}

/// A Monte Carlo experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloExperiment {
    /// `extensor-experiment/1`.
    pub schema: String,
    /// Its name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// The model (name under data/models or path).
    pub model: String,
    /// Number of perturbed parameter sets.
    pub sets: usize,
    /// The seed; set k draws from ChaCha8 seeded with it on stream k.
    pub seed: u64,
    /// Posture names (data/postures.json).
    pub postures: Vec<String>,
    /// Loads (N), each applied to every muscle of `muscles`.
    pub loads_n: Vec<f64>,
    /// The muscles loaded.
    pub muscles: Vec<String>,
    /// The perturbation ranges.
    pub ranges: Ranges,
    /// The fibre bundles read out (structures whose strings carry fibre numbers).
    pub bundles: Vec<String>,
}

/// Most parameter sets one run may have.
pub const MAX_SETS: usize = 10_000_000;

impl MonteCarloExperiment {
    /// Parses and checks an experiment file's text; errors name the file and the key.
    pub fn parse(text: &str, file: &str) -> Result<MonteCarloExperiment, MonteCarloError> {
        let bad = |key: &str, m: String| MonteCarloError::Experiment {
            file: file.to_string(),
            key: key.to_string(),
            message: m,
        };
        let exp: MonteCarloExperiment =
            serde_json::from_str(text).map_err(|e| bad(".", e.to_string()))?;
        if exp.schema != EXPERIMENT_SCHEMA {
            return Err(bad(
                "schema",
                format!("is {:?}; expected {EXPERIMENT_SCHEMA:?}", exp.schema),
            ));
        }
        exp.check().map_err(|(k, m)| bad(&k, m))?;
        Ok(exp)
    }

    /// Checks the numbers; the error names the key.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.sets == 0 || self.sets > MAX_SETS {
            return Err((
                "sets".into(),
                format!("{} must be between 1 and {MAX_SETS}", self.sets),
            ));
        }
        if self.postures.is_empty() {
            return Err(("postures".into(), "names no posture".into()));
        }
        if self.loads_n.is_empty() {
            return Err(("loads_n".into(), "names no load".into()));
        }
        for (i, l) in self.loads_n.iter().enumerate() {
            if !(l.is_finite() && *l > 0.0 && *l <= extensor_model::scene::MAX_FORCE) {
                return Err((
                    format!("loads_n[{i}]"),
                    format!("{l} must be a force > 0 N"),
                ));
            }
        }
        if self.muscles.is_empty() {
            return Err(("muscles".into(), "names no muscle".into()));
        }
        let r = &self.ranges;
        for (k, v) in [
            ("ranges.youngs_modulus_mpa", r.youngs_modulus_mpa),
            ("ranges.rest_length_mm", r.rest_length_mm),
            ("ranges.bone_length_mm", r.bone_length_mm),
            ("ranges.bone_radius_mm", r.bone_radius_mm),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((k.into(), format!("{v} must be finite and >= 0")));
            }
        }
        if self.bundles.is_empty() {
            return Err(("bundles".into(), "names no fibre bundle".into()));
        }
        // A name given twice would be drawn, solved or tabulated twice.
        for (key, names) in [
            ("postures", &self.postures),
            ("muscles", &self.muscles),
            ("bundles", &self.bundles),
            (
                "ranges.youngs_modulus_structures",
                &r.youngs_modulus_structures,
            ),
            ("ranges.rest_length_structures", &r.rest_length_structures),
        ] {
            if let Some((i, j)) = repeated(names) {
                return Err((
                    format!("{key}[{j}]"),
                    format!("{:?} is given twice (also {key}[{i}])", names[j]),
                ));
            }
        }
        if let Some((i, j)) = repeated(&self.loads_n) {
            return Err((
                format!("loads_n[{j}]"),
                format!("{} N is given twice (also loads_n[{i}])", self.loads_n[j]),
            ));
        }
        Ok(())
    }
}

/// The first pair of indices (i < j) of equal entries of `v`, if any: what the experiment
/// files' checks use to refuse a name or value given twice.
pub fn repeated<T: PartialEq>(v: &[T]) -> Option<(usize, usize)> {
    (1..v.len()).find_map(|j| (0..j).find(|&i| v[i] == v[j]).map(|i| (i, j)))
}
