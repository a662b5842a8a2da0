//! `teach-station record`: every snapshot a cell's driver delivers, to a JSON Lines file.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use teach_station::drivers::record::{RecordLine, Recorder};

use super::read::CellArgs;

/// Consecutive failed reads after which recording gives up.
const MAX_FAILURES: u32 = 50;

/// Arguments of `teach-station record`.
#[derive(Debug, Default, clap::Args)]
pub struct Args {
    #[command(flatten)]
    cell: CellArgs,
    /// The recording to write (JSON Lines).
    #[arg(long, value_name = "FILE.jsonl")]
    out: PathBuf,
    /// Stop after this many snapshots.
    #[arg(long, value_name = "N", required_unless_present = "duration")]
    count: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Wait between two reads, ms.
    #[arg(long, value_name = "MS", default_value_t = 0)]
    period_ms: u64,
}

/// Runs `teach-station record`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (_cell, mut link) = args.cell.open()?;
    let file = std::fs::File::create(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut recorder = Recorder::new(std::io::BufWriter::new(file));
    let end = match args.duration {
        Some(s) if s.is_finite() && s >= 0.0 => Some(Instant::now() + Duration::from_secs_f64(s)),
        Some(s) => anyhow::bail!("--duration {s}: must be a number of seconds >= 0"),
        None => None,
    };
    let mut failures = 0;
    while args.count.is_none_or(|n| recorder.lines() < n) && end.is_none_or(|e| Instant::now() < e)
    {
        match link.read_snapshot() {
            Ok(snapshot) => {
                failures = 0;
                recorder
                    .write(&RecordLine::of(&snapshot, link.touch_marker()))
                    .with_context(|| format!("writing {}", args.out.display()))?;
            }
            Err(err) => {
                failures += 1;
                eprintln!("teach-station: {err}");
                if failures >= MAX_FAILURES {
                    anyhow::bail!(
                        "{MAX_FAILURES} reads in a row failed on {}; last: {err}",
                        link.describe()
                    );
                }
            }
        }
        std::thread::sleep(Duration::from_millis(args.period_ms));
    }
    eprintln!(
        "recorded {} snapshots to {}",
        recorder.lines(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
