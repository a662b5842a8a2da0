//! `teach-station record` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station record`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station record`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`record` is not built yet")
}
