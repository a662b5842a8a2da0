//! `teach-station upload` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station upload`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station upload`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`upload` is not built yet")
}
