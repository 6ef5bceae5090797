//! `cargo xtask reproduce-paper`: the whole study, end to end.

use std::process::ExitCode;

use clap::Args;

use super::CmdResult;

/// Arguments of `cargo xtask reproduce-paper`.
#[derive(Args)]
pub struct ReproduceArgs {}

/// Runs the command.
pub fn run(_a: ReproduceArgs) -> CmdResult {
    eprintln!("reproduce-paper: not available yet");
    Ok(ExitCode::from(2))
}
