//! `cargo xtask export-model`: writes a model with its skeleton inlined: a self-contained
//! model file, to share, that loads into the same model wherever it is saved.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::CmdResult;
use crate::paths;

/// Arguments of `cargo xtask export-model`.
#[derive(Args)]
pub struct ExportModelArgs {
    /// The model: a built-in name (full, trivial, full_p1, trivial_p1, demo) or a model
    /// file's path.
    pub model: String,
    /// Where to write the self-contained model file.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(a: ExportModelArgs) -> CmdResult {
    let source = paths::model(&a.model);
    let model = source.load()?;
    let text = extensor_anatomy::models::file_text(&model.self_contained());
    extensor_model::files::write_atomically(&a.out, text.as_bytes())?;
    eprintln!(
        "wrote {}: {} with its skeleton inlined",
        a.out.display(),
        source.display()
    );
    Ok(ExitCode::SUCCESS)
}
