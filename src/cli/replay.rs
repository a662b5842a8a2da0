//! `teach-station replay` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station replay`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station replay`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`replay` is not built yet")
}
