//! `teach-station export` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station export`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station export`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`export` is not built yet")
}
