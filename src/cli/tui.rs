//! `teach-station tui` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station tui`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station tui`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`tui` is not built yet")
}
