//! What Python hands in, read the way the command line reads it: models by built-in name or
//! path, postures by name or angles, parameter overrides as a file or a dict, muscle forces
//! as a dict.

use std::path::PathBuf;

use extensor_model::network::{Loads, Model, Params};
use extensor_model::skeleton::Posture;
use extensor_study::builtin;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::errors::{model_error, value_error};

/// Loads the model `name_or_path`: a built-in name (no `/`, not ending in `.json`) or a
/// model file, relative to the working directory, as the command line reads `--model`.
pub fn load_model(py: Python<'_>, name_or_path: &str) -> PyResult<Model> {
    if builtin::is_name(name_or_path) {
        return match builtin::find(name_or_path) {
            Some(b) => b.load().map_err(|e| model_error(py, e)),
            None => Err(value_error(builtin::unknown_model(name_or_path))),
        };
    }
    Model::load(&PathBuf::from(name_or_path)).map_err(|e| model_error(py, e))
}

/// A posture from a name (`extension`, `mid-flexion`, `flexion`), a string `"MCP,PIP,DIP"`
/// or `"MCP,PIP,DIP,ABD"`, or a sequence of 3 or 4 angles (degrees), checked against the
/// range a finger can take.
pub fn posture(value: &Bound<'_, PyAny>) -> PyResult<Posture> {
    let p = if let Ok(text) = value.cast::<PyString>() {
        builtin::posture(&text.to_cow()?).map_err(value_error)?
    } else {
        let angles: Vec<f64> = value.extract().map_err(|_| {
            value_error(
                "posture: expected a name (extension, mid-flexion, flexion), \"MCP,PIP,DIP[,ABD]\" \
                 or a sequence of 3 or 4 angles in degrees",
            )
        })?;
        let text = angles
            .iter()
            .map(|a| a.to_string())
            .collect::<Vec<_>>()
            .join(",");
        Posture::parse_angles(&text).map_err(value_error)?
    };
    p.check()
        .map_err(|m| value_error(format!("posture: {m}")))?;
    Ok(p)
}

/// Parameter overrides: `None`, the path of an `extensor-params/1` file, or a dict with the
/// file's content. Returns them with the name errors give them.
pub fn params(
    py: Python<'_>,
    value: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<(Params, String)>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if value.is_instance_of::<PyDict>() {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (value,))
            .map_err(|e| value_error(format!("params: the dict is not JSON: {e}")))?
            .extract()?;
        let p = Params::parse(&text, "params").map_err(|e| model_error(py, e))?;
        return Ok(Some((p, "params".into())));
    }
    let path: PathBuf = value.extract().map_err(|_| {
        value_error("params: expected None, the path of a parameter file or a dict of its content")
    })?;
    let p = Params::read(&path).map_err(|e| model_error(py, e))?;
    Ok(Some((p, path.display().to_string())))
}

/// `model` with the parameter overrides `value` applied (see [`params`]).
pub fn with_params(
    py: Python<'_>,
    model: &Model,
    value: Option<&Bound<'_, PyAny>>,
) -> PyResult<Model> {
    match params(py, value)? {
        Some((p, name)) => p.apply(model, &name).map_err(|e| model_error(py, e)),
        None => Ok(model.clone()),
    }
}

/// Muscle forces (N) by muscle name, from a dict (`None`: every muscle at 0 N).
pub fn loads(value: Option<&Bound<'_, PyAny>>) -> PyResult<Loads> {
    match value.filter(|v| !v.is_none()) {
        None => Ok(Loads::new()),
        Some(v) => v.extract().map_err(|_| {
            value_error(
                "muscles: expected a dict of muscle name to force in N, e.g. {\"EDC\": 2.9}",
            )
        }),
    }
}
