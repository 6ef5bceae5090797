//! What every result records about how it was made.

use serde::Serialize;

/// Provenance of a result: the code revision and the command that made it.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// `git rev-parse HEAD` of the working tree, with `-dirty` if it has changes.
    pub git_revision: String,
    /// The command line.
    pub command: String,
}

impl Provenance {
    /// The provenance of the running command.
    pub fn now() -> Provenance {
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
        Provenance {
            git_revision: rev,
            command: std::env::args().collect::<Vec<_>>().join(" "),
        }
    }
}

/// Writes a run's JSON summary (which carries its [`Provenance`]) pretty-printed with a final
/// newline, atomically: a reader never sees half of it.
pub fn write_summary(
    path: &std::path::Path,
    summary: &serde_json::Value,
) -> Result<(), Box<dyn std::error::Error>> {
    let text = serde_json::to_string_pretty(summary)? + "\n";
    Ok(extensor_model::error::write_atomically(
        path,
        text.as_bytes(),
    )?)
}
