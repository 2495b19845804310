//! Argument parsing and dispatch for the `railopt` binary.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[path = "cmd_study.rs"]
mod cmd_study;
#[path = "cmd_track.rs"]
mod cmd_track;

#[derive(Parser)]
#[command(name = "railopt", version, about = "Railway vehicle virtual homologation and suspension optimisation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the solver version.
    Version,
    /// The study document: print the paper's study, list scenarios, validate a file.
    #[command(subcommand)]
    Study(cmd_study::StudyCommand),
    /// Build a study's track: length, zones, speed, irregularity statistics, sampled CSV.
    Track(cmd_track::TrackArgs),
}

pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            let _ = error.print();
            return if error.use_stderr() { ExitCode::from(2) } else { ExitCode::SUCCESS };
        }
    };
    match cli.command {
        Command::Version => {
            println!("railopt {}", env!("CARGO_PKG_VERSION"));
            ExitCode::SUCCESS
        }
        Command::Study(command) => cmd_study::run(command),
        Command::Track(args) => cmd_track::run(args),
    }
}
