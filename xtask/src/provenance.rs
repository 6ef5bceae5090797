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

/// `git rev-parse HEAD` of the repository, `-dirty` appended when tracked files changed;
/// `unknown` outside a git checkout.
pub fn revision() -> String {
    let root = crate::paths::root();
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(&root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let mut rev = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    if git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty()) {
        rev.push_str("-dirty");
    }
    rev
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
