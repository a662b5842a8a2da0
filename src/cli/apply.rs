//! `teach-station apply` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station apply`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station apply`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`apply` is not built yet")
}
