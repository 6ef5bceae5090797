//! JSON in and out: parsing with errors that say where and why ([`parse_json`]) and the
//! layout of the JSON this crate writes (`layout`).

pub(crate) mod layout;

use crate::error::ModelError;
use crate::files::read_text;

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
///
/// A leading byte-order mark is skipped ([`crate::files::strip_bom`]).
pub fn parse_json<'a, T: serde::Deserialize<'a>>(text: &'a str) -> Result<T, JsonError> {
    let text = crate::files::strip_bom(text);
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
