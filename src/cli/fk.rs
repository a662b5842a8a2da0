//! `teach-station fk` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station fk`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station fk`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`fk` is not built yet")
}
