//! The errors of the Monte Carlo.

use extensor_model::ModelError;
use thiserror::Error;

/// Everything that can go wrong setting up or running a Monte Carlo study.
#[derive(Debug, Error)]
pub enum MonteCarloError {
    /// The experiment file has a bad or missing value.
    #[error("{file}: key `{key}`: {message}")]
    Experiment {
        /// The file.
        file: String,
        /// The key at fault.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The experiment does not fit the model (an unknown structure, muscle or bundle).
    #[error("{0}")]
    Mismatch(String),
    /// A perturbed set gives a finger that cannot be (a negative length, a pulley thicker
    /// than its bone, a node inside a bone at the reference posture).
    #[error("set {set}: the perturbed parameters give an impossible finger: {source}")]
    ImpossibleSet {
        /// The set id.
        set: usize,
        /// What the model said.
        #[source]
        source: ModelError,
    },
    /// The nominal model could not be assembled or solved.
    #[error(transparent)]
    Model(#[from] ModelError),
}
