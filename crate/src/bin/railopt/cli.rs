//! Argument parsing and dispatch for the `railopt` binary.

use clap::{Parser, Subcommand};

use crate::cmd_bench_glods;
use crate::cmd_optimize;
use std::process::ExitCode;

#[path = "cmd_cv.rs"]
mod cmd_cv;
#[path = "cmd_study.rs"]
mod cmd_study;
#[path = "cmd_bench_dynamics.rs"]
mod cmd_bench_dynamics;
#[path = "cmd_track.rs"]
mod cmd_track;
#[path = "studies_common.rs"]
pub mod studies_common;
#[path = "cmd_screening.rs"]
mod cmd_screening;
#[path = "cmd_track_length.rs"]
mod cmd_track_length;
#[path = "cmd_sensitivity.rs"]
mod cmd_sensitivity;
#[path = "cmd_weights.rs"]
mod cmd_weights;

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
    /// Post-process a channel CSV into the EN 14363 CV table (paper Table 5 layout).
    Cv(cmd_cv::CvArgs),
    /// Time the multibody right-hand side of the paper's vehicle (no contact).
    BenchDynamics(cmd_bench_dynamics::Args),
    /// The study document: print the paper's study, list scenarios, validate a file.
    #[command(subcommand)]
    Study(cmd_study::StudyCommand),
    /// Build a study's track: length, zones, speed, irregularity statistics, sampled CSV.
    Track(cmd_track::TrackArgs),
    /// Optimise with GLODS: a STUDY's design variables, or a black-box objective command.
    Optimize(cmd_optimize::OptimizeArgs),
    /// Benchmark GLODS on bound-constrained test problems (not a test).
    BenchGlods(cmd_bench_glods::BenchGlodsArgs),
    /// Scenario screening T1-T6 at NCA 0.5: CVs as % of the limits (paper §4.1, Figures 11-12).
    Screening(cmd_screening::ScreeningArgs),
    /// CVs against the number of repeated track sections, and where they settle (paper §4.2).
    TrackLength(cmd_track_length::TrackLengthArgs),
    /// DP sensitivity to the 13 potential design variables of Table 6 (paper §4.4, Figures 18-19).
    Sensitivity(cmd_sensitivity::SensitivityArgs),
    /// Reference weights of eq. (11) from a run of the reference design (Table 5 layout).
    Weights(cmd_weights::WeightsArgs),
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
        Command::BenchDynamics(args) => cmd_bench_dynamics::run(&args),
        Command::Version => {
            println!("railopt {}", env!("CARGO_PKG_VERSION"));
            ExitCode::SUCCESS
        }
        Command::Cv(args) => cmd_cv::run(&args),
        Command::Study(command) => cmd_study::run(command),
        Command::Track(args) => cmd_track::run(args),
        Command::Optimize(args) => cmd_optimize::run_optimize(args),
        Command::BenchGlods(args) => cmd_bench_glods::run_bench(args),
        Command::Screening(args) => cmd_screening::run(&args),
        Command::TrackLength(args) => cmd_track_length::run(&args),
        Command::Sensitivity(args) => cmd_sensitivity::run(&args),
        Command::Weights(args) => cmd_weights::run(&args),
    }
}
