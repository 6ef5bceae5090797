//! What every result records about how it was made.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// Provenance of a result: the code revision and the command that made it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// `git rev-parse HEAD` of the working tree, with `-dirty` if it has changes.
    pub git_revision: String,
    /// The command line.
    pub command: String,
}

/// An input file a result was made from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputFile {
    /// Its role: `experiment`, `data`, `model`, `params`, ...
    pub role: String,
    /// Its path as given.
    pub path: String,
    /// SHA-256 of its contents (hex).
    pub sha256: String,
}

impl InputFile {
    /// Records `path` (which must be readable) in role `role`.
    pub fn of(role: &str, path: &Path) -> Result<InputFile, Box<dyn std::error::Error>> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(InputFile {
            role: role.to_string(),
            path: crate::paths::shown(path),
            sha256: sha256_hex(&bytes),
        })
    }

    /// Records a file the binary carries (a built-in model, its skeleton, the postures):
    /// its repository path `path` and the SHA-256 of `text`, the bytes it was built with.
    pub fn of_text(role: &str, path: &str, text: &str) -> InputFile {
        InputFile {
            role: role.to_string(),
            path: path.to_string(),
            sha256: sha256_hex(text.as_bytes()),
        }
    }
}

/// SHA-256 of `bytes`, as lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Provenance {
    /// The provenance of the running command.
    pub fn now() -> Provenance {
        Provenance {
            git_revision: revision(),
            command: std::env::args().collect::<Vec<_>>().join(" "),
        }
    }
}

/// The revision of the code the binary was built from: `git rev-parse HEAD` of the checkout
/// it was built in, `-dirty` appended when a tracked file differed from it, `unknown` when
/// it was not built in a git checkout. It is recorded when the binary is built
/// (xtask/build.rs), not read from the working directory when it runs: a result made
/// anywhere names the code that made it, and never the revision of some other checkout it
/// happens to run in.
pub fn revision() -> String {
    env!("XTASK_GIT_REVISION").to_string()
}

/// Writes a run's JSON summary (which carries its [`Provenance`]) pretty-printed with a final
/// newline, atomically: a reader never sees half of it.
pub fn write_summary(
    path: &std::path::Path,
    summary: &serde_json::Value,
) -> Result<(), Box<dyn std::error::Error>> {
    let text = serde_json::to_string_pretty(summary)? + "\n";
    Ok(extensor_model::files::write_atomically(
        path,
        text.as_bytes(),
    )?)
}
