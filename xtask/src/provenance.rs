//! What every result records about how it was made.

use std::path::Path;

pub use extensor_study::files::{InputFile, Provenance, sha256_hex};

/// Records `path` (which must be readable) in role `role`, as results show paths.
pub fn input_file(role: &str, path: &Path) -> Result<InputFile, Box<dyn std::error::Error>> {
    Ok(extensor_study::paths::input_file(role, path)?)
}

/// The provenance of the running command: the binary's revision and its command line.
pub fn now() -> Provenance {
    Provenance {
        git_revision: revision(),
        command: std::env::args().collect::<Vec<_>>().join(" "),
        lesions: Vec::new(),
    }
}

/// The provenance of the running command, recording the lesions its models were changed
/// by.
pub fn with_lesions(lesions: &crate::commands::scene::LesionSet) -> Provenance {
    Provenance {
        lesions: lesions.specs(),
        ..now()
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
