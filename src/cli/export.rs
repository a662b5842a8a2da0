//! `teach-station export`: print a measured frame as a controller's own text.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use teach_station::apply::{CalibrationResult, Controller, export_frame};

/// Arguments of `teach-station export`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {
    /// The calibration result (`solve --json` output); its `measured_frame` is exported.
    #[arg(long, value_name = "RESULT.json")]
    frame: PathBuf,
    /// The controller: kuka, abb, fanuc, yaskawa or ur.
    #[arg(long, required = true, value_parser = parse_controller)]
    format: Option<Controller>,
    /// The frame number: BASE_DATA[N], wobjN, UFRAME[N], Yaskawa user frame N.
    #[arg(long, default_value_t = 1, value_name = "N")]
    number: u32,
    /// FANUC: the position register used to load UFRAME[N] (default: N).
    #[arg(long, value_name = "R")]
    register: Option<u32>,
}

fn parse_controller(s: &str) -> Result<Controller, String> {
    s.parse()
}

/// Runs `teach-station export`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let controller = args.format.context("--format is required")?;
    anyhow::ensure!(args.number >= 1, "--number must be 1 or more");
    let register = args.register.unwrap_or(args.number);
    anyhow::ensure!(register >= 1, "--register must be 1 or more");
    let frame = CalibrationResult::load(&args.frame)?.measured_frame()?;
    print!(
        "{}",
        export_frame(&frame, controller, args.number, register)
    );
    Ok(ExitCode::SUCCESS)
}
