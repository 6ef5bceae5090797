//! The package's exceptions and how the crates' errors become them: bad input is a
//! `ValueError` with the message the command line prints, a file that cannot be read an
//! `OSError` (`FileNotFoundError` when it is missing), and a solve that does not converge
//! [`NotConverged`], carrying the worst node and its residual.

use extensor_model::ModelError;
use extensor_model::solver::NotConverged as ModelNotConverged;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    extensor,
    NotConverged,
    PyRuntimeError,
    "An equilibrium solve stopped before the largest free-node residual force fell below the \
     tolerance. Attributes: node (the node with the largest residual, or None), residual_n \
     (that residual, N), max_residual_n (N), tolerance_n (N), iterations, termination (why \
     the minimiser stopped), hint (what the geometry says, or None)."
);

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The Python exception of a model error: `ValueError` for bad input, `OSError` for a file
/// that cannot be read, [`NotConverged`] for a solve that did not converge.
pub fn model_error(py: Python<'_>, e: ModelError) -> PyErr {
    match e {
        ModelError::NotConverged(nc) => not_converged(py, &nc, &nc.to_string()),
        ModelError::Io { ref source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        ModelError::Io { .. } => PyOSError::new_err(e.to_string()),
        ModelError::Parse { .. } | ModelError::Invalid { .. } => value_error(e.to_string()),
        // The free finger found no rest (the message names the joint and why).
        ModelError::FreePosture(_) => PyRuntimeError::new_err(e.to_string()),
    }
}

/// A [`NotConverged`] exception with `message`, its attributes from `nc`.
pub fn not_converged(py: Python<'_>, nc: &ModelNotConverged, message: &str) -> PyErr {
    let err = NotConverged::new_err(message.to_string());
    let value = err.value(py);
    let (node, residual) = match &nc.worst_node {
        Some((n, r)) => (Some(n.clone()), Some(*r)),
        None => (None, None),
    };
    // Setting attributes on a fresh exception object cannot fail but for memory; a failure
    // would only lose an attribute, never the exception.
    let _ = value.setattr("node", node);
    let _ = value.setattr("residual_n", residual);
    let _ = value.setattr("max_residual_n", nc.last.max_residual);
    let _ = value.setattr("tolerance_n", nc.tolerance);
    let _ = value.setattr("iterations", nc.last.iterations);
    let _ = value.setattr("termination", nc.last.termination.to_string());
    let _ = value.setattr("hint", nc.hint.clone());
    err
}

/// A [`NotConverged`] exception for solves of a batch that failed (its message says which),
/// with no single solver state: its attributes are None.
pub fn not_converged_without_state(py: Python<'_>, message: &str) -> PyErr {
    let err = NotConverged::new_err(message.to_string());
    let value = err.value(py);
    for key in [
        "node",
        "residual_n",
        "max_residual_n",
        "tolerance_n",
        "iterations",
        "termination",
        "hint",
    ] {
        let _ = value.setattr(key, py.None());
    }
    err
}
