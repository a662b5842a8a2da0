//! `teach-station demo` (not built yet).

use std::process::ExitCode;

/// Arguments of `teach-station demo`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {}

/// Runs `teach-station demo`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`demo` is not built yet")
}
