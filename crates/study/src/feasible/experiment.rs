//! The feasible-set experiment file (`experiments/feasible.json`).

use std::path::Path;

use extensor_model::network::Model;
use extensor_montecarlo::experiment::repeated;
use serde::{Deserialize, Serialize};

use super::MAX_MUSCLES;
use super::error::FeasibleError;
use crate::files;

/// The experiment: which models, postures and loads, which muscles are switched on and off,
/// which structures are the medial and terminal tendons.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeasibleExperiment {
    /// `extensor-experiment/1`.
    pub schema: String,
    /// Its name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// Model names (or paths): open-ended, users bring their own models.
    pub models: Vec<String>,
    /// Posture names (`data/postures.json`).
    pub postures: Vec<String>,
    /// Loads (N), each muscle that is on pulls with one of them.
    pub loads_n: Vec<f64>,
    /// The muscles switched on and off; their order is the order of a pattern's characters.
    pub muscles: Vec<String>,
    /// The structure whose attachment force is the medial tendon's.
    pub medial: String,
    /// The structure whose attachment force is the terminal tendon's.
    pub terminal: String,
    /// The Monte Carlo experiment whose seed and ranges the perturbed sets use (a path
    /// relative to the repository).
    pub montecarlo: String,
}

impl FeasibleExperiment {
    /// Reads and checks the experiment file `path`; errors name the file and the key.
    pub fn read(path: &Path) -> Result<FeasibleExperiment, FeasibleError> {
        let exp: FeasibleExperiment =
            files::read_experiment(path, |e: &FeasibleExperiment| &e.schema)?;
        exp.check(&path.display().to_string())?;
        Ok(exp)
    }

    /// How many patterns the muscles make (2^n, the all-off one included).
    pub fn patterns(&self) -> usize {
        1 << self.muscles.len().min(MAX_MUSCLES)
    }

    /// Checks the values that need no model; errors name `file` and the key.
    pub fn check(&self, file: &str) -> Result<(), FeasibleError> {
        let bad = |key: String, message: String| {
            Err(FeasibleError::Experiment {
                file: file.into(),
                key,
                message,
            })
        };
        for (key, list) in [("models", &self.models), ("postures", &self.postures)] {
            if list.is_empty() {
                return bad(
                    key.into(),
                    format!("must name at least one {}", &key[..key.len() - 1]),
                );
            }
            if let Some((_, j)) = repeated(list) {
                return bad(
                    format!("{key}[{j}]"),
                    format!("{:?} is listed twice", list[j]),
                );
            }
        }
        if self.loads_n.is_empty() {
            return bad("loads_n".into(), "must give at least one load".into());
        }
        let max = extensor_model::scene::MAX_FORCE;
        for (i, &l) in self.loads_n.iter().enumerate() {
            if !(l.is_finite() && l > 0.0 && l <= max) {
                return bad(
                    format!("loads_n[{i}]"),
                    format!("must be finite, > 0 and <= {max} N, is {l}"),
                );
            }
        }
        if let Some((_, j)) = repeated(&self.loads_n) {
            return bad(
                format!("loads_n[{j}]"),
                format!("{} N is listed twice", self.loads_n[j]),
            );
        }
        if self.muscles.is_empty() || self.muscles.len() > MAX_MUSCLES {
            return bad(
                "muscles".into(),
                format!("between 1 and {MAX_MUSCLES} muscles (2^n patterns)"),
            );
        }
        if let Some((_, j)) = repeated(&self.muscles) {
            return bad(
                format!("muscles[{j}]"),
                format!("{:?} is listed twice", self.muscles[j]),
            );
        }
        Ok(())
    }

    /// Checks that `model` (the experiment's model `name`) has every muscle and both
    /// structures; errors name `file` and the key.
    pub fn check_model(&self, file: &str, name: &str, model: &Model) -> Result<(), FeasibleError> {
        let bad = |key: String, message: String| {
            Err(FeasibleError::Experiment {
                file: file.into(),
                key,
                message,
            })
        };
        for (i, m) in self.muscles.iter().enumerate() {
            if !model.file.muscles.iter().any(|x| &x.name == m) {
                return bad(
                    format!("muscles[{i}]"),
                    format!("model {name:?} ({}) has no muscle {m:?}", model.source),
                );
            }
        }
        for (key, s) in [("medial", &self.medial), ("terminal", &self.terminal)] {
            if !model.has_structure(s) {
                return bad(
                    key.into(),
                    format!("model {name:?} ({}) has no structure {s:?}", model.source),
                );
            }
        }
        Ok(())
    }
}
