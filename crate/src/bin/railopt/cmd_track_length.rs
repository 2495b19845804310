//! `railopt track-length STUDY [--sections N] [--band B] [--json]`: the track-length study of the
//! paper's §4.2 (Figures 13–17): one run over N repetitions of the study's track section, every
//! CV over the first 1..N sections and where it settles within ±B of its N-section value
//! (`railopt::studies::track_length`).

use crate::cli::studies_common::{finish, print_json, read_study, CliRunner, Failure};
use railopt::studies::{
    track_length, track_length::PAPER_SECTION_COUNT, StudiesError, DEFAULT_SETTLING_BAND,
};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct TrackLengthArgs {
    /// Study JSON; its track section is repeated N times.
    pub study: PathBuf,
    /// Number of repeated sections N (the paper: 30).
    #[arg(long, default_value_t = PAPER_SECTION_COUNT)]
    pub sections: u32,
    /// Settling band as a fraction of the final value (0.05 = ±5 %).
    #[arg(long, default_value_t = DEFAULT_SETTLING_BAND, allow_hyphen_values = true)]
    pub band: f64,
    /// Print the full result as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &TrackLengthArgs) -> ExitCode {
    finish(execute(args))
}

fn execute(args: &TrackLengthArgs) -> Result<(), Failure> {
    let study = read_study(&args.study)?;
    if args.sections == 0 {
        return Err((
            2,
            format!(
                "--sections: {}",
                StudiesError::BadSectionCount { sections: 0 }
            ),
        ));
    }
    if !(args.band.is_finite() && args.band > 0.0) {
        return Err((
            2,
            format!("--band: {}", StudiesError::BadBand { band: args.band }),
        ));
    }
    let runner = CliRunner::for_study(&args.study);
    let result =
        track_length(&study, args.sections, args.band, &runner).map_err(|e| (1, e.to_string()))?;
    if args.json {
        print_json(&result)
    } else {
        print!("{}", result.to_text());
        Ok(())
    }
}
