//! `teach-station solve` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station solve`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station solve`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`solve` is not built yet")
}
