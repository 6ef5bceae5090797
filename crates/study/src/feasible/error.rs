//! What can go wrong computing the feasible sets.

use thiserror::Error;

use crate::files::FileError;

/// What can go wrong computing the feasible sets; every variant says where.
#[derive(Debug, Error)]
pub enum FeasibleError {
    /// A file could not be read or parsed.
    #[error(transparent)]
    File(#[from] FileError),
    /// A value of the experiment is wrong.
    #[error("{file}: key `{key}`: {message}")]
    Experiment {
        /// The experiment file (or its name).
        file: String,
        /// The key at fault, e.g. `loads_n[1]`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The inputs do not fit together (a model list of another length, parameters that do
    /// not apply).
    #[error("{0}")]
    Inputs(String),
    /// A model, posture and load could not be assembled or solved at all.
    #[error("{context}: {message}")]
    Solve {
        /// Which: `[set K: ]MODEL POSTURE LOAD N`.
        context: String,
        /// The model crate's message.
        message: String,
    },
    /// A pattern reads no fingertip force.
    #[error(
        "model {model:?} ({source_file}), {posture} {load_n} N, pattern {pattern}: the fingertip \
         force is not finite (does the model's scene have a fingertip and joints?)"
    )]
    NoFingertip {
        /// Model name.
        model: String,
        /// The model's file.
        source_file: String,
        /// Posture name.
        posture: String,
        /// Load (N).
        load_n: f64,
        /// The pattern.
        pattern: String,
    },
}
