//! `teach-station read` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station read`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station read`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`read` is not built yet")
}
