//! `cargo xtask draw`: pictures of a model at equilibrium.

use std::process::ExitCode;

use clap::Args;

use super::CmdResult;

/// Arguments of `cargo xtask draw`.
#[derive(Args)]
pub struct DrawArgs {}

/// Runs the command.
pub fn run(_a: DrawArgs) -> CmdResult {
    Err("draw: not written yet".into())
}
