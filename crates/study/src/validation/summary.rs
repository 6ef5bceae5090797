//! The validation's result file (validation/summary.json): the experiments, every model's
//! rows, the solver's settings and the inputs, written from [`ValidationSummary`] and read
//! back into it.

use serde::{Deserialize, Serialize};

use super::ModelValidation;
use crate::files::{InputFile, Provenance, ResultFile};

/// validation/summary.json: the experiments, every model's rows, the solver's settings and
/// the inputs. Fields in alphabetical order, as the file lists its keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationSummary {
    /// The experiments, in the order of every model's `experiments`.
    pub experiments: Vec<ExperimentRecord>,
    /// The folder the experiment files were read from.
    pub experiments_dir: String,
    /// The input files with their SHA-256.
    pub inputs: Vec<InputFile>,
    /// Every model's rows, experiment by experiment.
    pub models: Vec<ModelValidation>,
    /// How the file was made.
    pub provenance: Provenance,
    /// `extensor-validation-summary/1`.
    pub schema: String,
    /// Always `null`: the validation draws no random numbers.
    pub seed: Option<u64>,
    /// Why there is no seed.
    pub seed_note: String,
    /// The solver's settings.
    pub solver: ValidationSolver,
}

impl ResultFile for ValidationSummary {
    const SCHEMA: &'static str = "extensor-validation-summary/1";
    fn schema(&self) -> &str {
        &self.schema
    }
}

/// One experiment file of the validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentRecord {
    /// Where its numbers were checked.
    pub checked: String,
    /// Its short citation.
    pub citation: String,
    /// The file.
    pub file: String,
    /// Its name.
    pub name: String,
    /// The paper's title.
    pub title: String,
}

/// The validation's solver settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationSolver {
    /// The step of the tendon-excursion cross-check (deg).
    pub excursion_step_deg: f64,
    /// The equilibrium tolerance (N).
    pub tolerance_n: f64,
}
