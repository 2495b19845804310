//! `railopt cv CHANNELS.csv [--json]`: the EN 14363 simplified-method post-processing (paper
//! §3.1, Table 3) of a channel file — the simulator's own CSV or accelerations measured on a
//! real vehicle with a zone column (CONTRACTS.md "Channel CSV file") — printed as the CV table
//! in the layout of the paper's Table 5, or as JSON (`railopt::homologation::CvTable`).
//!
//! Settings: the paper's Table 3 with the Table 5 limits (`Settings::paper_table3`).
//! `--study STUDY` (homologation settings from a study, zones from its track when the file has
//! no zone column) is to be added once the study module exists: read the study, convert its
//! homologation section to `homologation::Settings`, and pass the track's zone-of-distance
//! function as `ReadOptions::zone_of_distance`.

use railopt::homologation::{self, Settings};
use railopt::recording::{ReadOptions, Recording};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `railopt cv`.
#[derive(clap::Args)]
pub struct CvArgs {
    /// Channel CSV file: header `s,t,zone,<channel>,...`, one sample per line, uniform rate.
    pub channels: PathBuf,
    /// Print the CV table as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command: exit 0 on success, 2 when the file is unreadable or invalid.
pub fn run(args: &CvArgs) -> ExitCode {
    let path = args.channels.display();
    let text = match std::fs::read_to_string(&args.channels) {
        Ok(text) => text,
        Err(error) => {
            eprintln!("error: {path}: {error}");
            return ExitCode::from(2);
        }
    };
    let settings = Settings::paper_table3();
    let options = ReadOptions { required_channels: settings.required_channels(), ..ReadOptions::default() };
    let recording = match Recording::from_csv_str(&text, &options) {
        Ok(recording) => recording,
        Err(error) => {
            eprintln!("error: {path}: {error}");
            return ExitCode::from(2);
        }
    };
    let table = match homologation::evaluate(&recording, &settings) {
        Ok(table) => table,
        Err(error) => {
            eprintln!("error: {path}: {error}");
            return ExitCode::from(2);
        }
    };
    if args.json {
        match serde_json::to_string_pretty(&table) {
            Ok(json) => println!("{json}"),
            Err(error) => {
                eprintln!("error: cannot write JSON: {error}");
                return ExitCode::from(1);
            }
        }
    } else {
        println!("CV table of {path} ({} samples at {} Hz; EN 14363 simplified method, paper Table 3)", recording.len(), recording.sample_rate_hz);
        print!("{}", table.to_text(None));
        let verdict = if table.all_pass() { "all CVs within their limits" } else { "some CVs exceed their limits" };
        println!("{verdict}");
    }
    ExitCode::SUCCESS
}
