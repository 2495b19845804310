//! `railopt screening STUDY [--scenarios T1,..] [--workers W] [--json]`: the scenario screening
//! of the paper's §4.1 (Table 4, Figures 11 and 12): the study's vehicle on tracks T1–T6 at
//! NCA 0.5 m/s², every CV as a percentage of its limit, tangent and curve
//! (`railopt::studies::screening`).

use crate::cli::studies_common::{finish, print_json, read_study, CliRunner, Failure};
use railopt::studies::{screening, screening::scenario_case};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ScreeningArgs {
    /// Study JSON: vehicle, run and homologation settings, track.repeats.
    pub study: PathBuf,
    /// Scenarios to run, comma separated (default all of T1..T6).
    #[arg(long)]
    pub scenarios: Option<String>,
    /// Runs in parallel (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub workers: usize,
    /// Print the full result as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ScreeningArgs) -> ExitCode {
    finish(execute(args))
}

fn execute(args: &ScreeningArgs) -> Result<(), Failure> {
    let study = read_study(&args.study)?;
    let names: Option<Vec<String>> = args
        .scenarios
        .as_ref()
        .map(|text| text.split(',').map(|n| n.trim().to_string()).collect());
    for name in names.iter().flatten() {
        scenario_case(&study, name).map_err(|e| (2, format!("--scenarios: {e}")))?;
    }
    let runner = CliRunner::for_study(&args.study);
    let result = screening(&study, names.as_deref(), &runner, args.workers)
        .map_err(|e| (1, e.to_string()))?;
    if args.json {
        print_json(&result)
    } else {
        print!("{}", result.to_text());
        Ok(())
    }
}
