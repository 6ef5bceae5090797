//! The errors of the model crate.

use thiserror::Error;

use crate::solver::NotConverged;

/// Everything that can go wrong reading, assembling or solving a network.
#[derive(Debug, Error)]
pub enum ModelError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A file is not valid JSON, or does not have the expected keys and types.
    #[error("{file}: {message}")]
    Parse {
        /// The file (or `<scene>` for an in-memory document).
        file: String,
        /// Where (line and column, or the key path) and what is wrong.
        message: String,
    },
    /// A file parses, but a value in it is not acceptable.
    #[error("{file}: {location}: {message}")]
    Invalid {
        /// The file (or `<scene>` / `<model>` for an in-memory document).
        file: String,
        /// The key, string or node at fault, e.g. `elements[3].stiffness`.
        location: String,
        /// What is wrong with it.
        message: String,
    },
    /// The equilibrium solver stopped before the residual tolerance was met.
    #[error("{0}")]
    NotConverged(Box<NotConverged>),
    /// The free finger's joint angles were not found (no convergence, a joint with no
    /// restoring torque, a joint pushed out of its range): which joint and why.
    #[error("{0}")]
    FreePosture(Box<crate::free_posture::FreePostureFailure>),
}

impl ModelError {
    /// Shorthand for [`ModelError::Invalid`].
    pub fn invalid(
        file: impl Into<String>,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> ModelError {
        ModelError::Invalid {
            file: file.into(),
            location: location.into(),
            message: message.into(),
        }
    }
}
