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

/// The text of `path`, with an error that names it.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, ModelError> {
    std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Reads a JSON file into `T`, with errors that name the file and the line or key path.
pub(crate) fn read_json<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
) -> Result<T, ModelError> {
    parse_json_typed(&read_text(path)?, &path.display().to_string())
}

/// Parses JSON text straight into `T` (no intermediate document: twice as fast for a
/// scene), naming `file` in errors, and the key path where the text is JSON but not a `T`.
pub(crate) fn parse_json_typed<'a, T: serde::Deserialize<'a>>(
    text: &'a str,
    file: &str,
) -> Result<T, ModelError> {
    parse_json(text).map_err(|e| ModelError::Parse {
        file: file.to_string(),
        message: if e.syntax || e.path == "." {
            e.message
        } else {
            format!("key `{}`: {}", e.path, e.message)
        },
    })
}

/// Why a JSON text is not a `T` (see [`parse_json`]).
#[derive(Debug, Clone, PartialEq)]
pub struct JsonError {
    /// The key path where the parse stopped, e.g. `free[2].bounds`; `.` for the document.
    pub path: String,
    /// What is wrong, with serde_json's line and column; `not valid JSON: ...` when the
    /// text is not JSON at all.
    pub message: String,
    /// Whether the text is not JSON (rather than JSON that is not a `T`).
    pub syntax: bool,
}

/// Parses JSON text straight into `T`, and says where and why it is not one.
///
/// The text is parsed without tracking the key path, which costs a scene's read a third
/// of its time; only when that fails is it parsed again, tracked, to say where.
pub fn parse_json<'a, T: serde::Deserialize<'a>>(text: &'a str) -> Result<T, JsonError> {
    serde_json::from_str(text).map_err(|untracked: serde_json::Error| {
        parse_json_tracked::<T>(text)
            .err()
            .unwrap_or_else(|| JsonError {
                path: ".".into(),
                message: untracked.to_string(),
                syntax: untracked.is_syntax() || untracked.is_eof(),
            })
    })
}

/// [`parse_json`] with the key path tracked from the start: the parse that names the key
/// at fault.
fn parse_json_tracked<'a, T: serde::Deserialize<'a>>(text: &'a str) -> Result<T, JsonError> {
    let error = |path: String, e: serde_json::Error| {
        let syntax = !e.is_data();
        JsonError {
            path,
            message: if syntax {
                format!("not valid JSON: {e}")
            } else {
                e.to_string()
            },
            syntax,
        }
    };
    let mut de = serde_json::Deserializer::from_str(text);
    let typed: T = serde_path_to_error::deserialize(&mut de).map_err(
        |e: serde_path_to_error::Error<serde_json::Error>| {
            let path = e.path().to_string();
            error(path, e.into_inner())
        },
    )?;
    de.end().map_err(|e| error(".".into(), e))?;
    Ok(typed)
}

/// The temporary file, in `path`'s folder (created if missing), that an atomic write of
/// `path` goes through before its rename: `.NAME.PID.tmp` followed by `suffix` (which keeps
/// an extension a writer needs, e.g. `.png`).
pub fn temporary_for(path: &std::path::Path, suffix: &str) -> std::io::Result<std::path::PathBuf> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    Ok(dir.join(format!(".{name}.{}.tmp{suffix}", std::process::id())))
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so
/// that a failure never leaves a half-written file.
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> Result<(), ModelError> {
    use std::io::Write;
    let io = |source| ModelError::Io {
        path: path.display().to_string(),
        source,
    };
    let tmp = temporary_for(path, "").map_err(io)?;
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}
