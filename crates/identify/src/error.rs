//! The errors of the identification.

use extensor_model::ModelError;
use thiserror::Error;

/// Everything that can go wrong reading the data or the experiment, or identifying.
#[derive(Debug, Error)]
pub enum IdentifyError {
    /// A strain data file is malformed: names the file, the line (1-based, counting comment
    /// lines) and the column where that makes sense.
    #[error("{file}: line {line}{}: {message}", column.as_ref().map(|c| format!(", column {c}")).unwrap_or_default())]
    Data {
        /// The file.
        file: String,
        /// Line number (1-based), 0 for the file as a whole.
        line: u64,
        /// Column name, where one is at fault.
        column: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// An experiment file has a bad or missing value: names the key.
    #[error("{file}: key `{key}`: {message}")]
    Experiment {
        /// The file.
        file: String,
        /// The key, e.g. `free[2].bounds`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The model could not be loaded, assembled or solved.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// No particle of the initial swarm had a model that solved every condition.
    #[error("every particle of the swarm failed to solve at least one condition: {0}")]
    AllFailed(String),
    /// The identified point (the refined one, or the swarm's best) solved every condition
    /// during the search but not when re-evaluated from the base model's solutions.
    #[error(
        "the identified point does not solve when re-evaluated from the base model's solutions: condition {condition}: {reason}"
    )]
    IdentifiedPointFails {
        /// The condition that failed.
        condition: String,
        /// What the solver said.
        reason: String,
    },
}

impl IdentifyError {
    /// Shorthand for a data error.
    pub fn data(
        file: &str,
        line: u64,
        column: Option<&str>,
        message: impl Into<String>,
    ) -> IdentifyError {
        IdentifyError::Data {
            file: file.to_string(),
            line,
            column: column.map(str::to_string),
            message: message.into(),
        }
    }

    /// Shorthand for an experiment error.
    pub fn experiment(
        file: &str,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> IdentifyError {
        IdentifyError::Experiment {
            file: file.to_string(),
            key: key.into(),
            message: message.into(),
        }
    }
}
