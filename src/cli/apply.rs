//! `teach-station apply`: correct the poses of a path or a robot program.

use std::path::PathBuf;
use std::process::ExitCode;

use teach_station::apply::{self, CalibrationResult, Correction, Format, PoseFrame};

/// Arguments of `teach-station apply`.
#[derive(Debug, Default, clap::Args)]
#[command(
    after_help = "Formats by extension: .csv, .json, .dat (KUKA KRL), .mod (ABB RAPID), \
    .ls (FANUC), .script/.urscript (UR).\n--frame base (default): poses in robot base coordinates, \
    corrected by base_correction.\n--frame part: poses in the nominal part (user) frame that will run \
    in an unchanged user frame, corrected by correction (nominal_T_measured). A program taught in \
    the user frame needs no correction once the measured frame is uploaded."
)]
pub struct Args {
    /// The calibration result (`solve --json` output).
    #[arg(long, value_name = "RESULT.json")]
    correction: PathBuf,
    /// The path or program to correct.
    #[arg(long, value_name = "IN")]
    path: PathBuf,
    /// Where to write the corrected file (written only if all of it converted; may be IN).
    #[arg(long, value_name = "OUT")]
    out: PathBuf,
    /// The frame the poses are written in: base or part.
    #[arg(long, default_value = "base", value_parser = parse_frame)]
    frame: PoseFrame,
    /// The format, instead of the one the extension says: csv, json, krl, rapid, fanuc, ur.
    #[arg(long, value_parser = parse_format)]
    format: Option<Format>,
}

fn parse_frame(s: &str) -> Result<PoseFrame, String> {
    s.parse()
}

fn parse_format(s: &str) -> Result<Format, String> {
    s.parse()
}

/// Runs `teach-station apply`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let result = CalibrationResult::load(&args.correction)?;
    let correction = Correction::from_result(&result, args.frame)?;
    let report = apply::apply_file(args.format, &correction, &args.path, &args.out)?;
    for warning in &report.warnings {
        eprintln!("teach-station: warning: {}: {warning}", args.path.display());
    }
    let frame = match args.frame {
        PoseFrame::Base => "base",
        PoseFrame::Part => "part",
    };
    println!(
        "{} poses corrected ({}, --frame {frame}): {} -> {}",
        report.poses,
        report.format.name(),
        args.path.display(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
