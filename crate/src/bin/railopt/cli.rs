//! Argument parsing and dispatch for the `railopt` binary.

use clap::{Parser, Subcommand};

use crate::cmd_bench_glods;
use crate::cmd_optimize;
use std::process::ExitCode;

#[path = "cmd_bench.rs"]
mod cmd_bench;
#[path = "cmd_bench_compare.rs"]
mod cmd_bench_compare;
#[path = "cmd_bench_contact.rs"]
mod cmd_bench_contact;
#[path = "cmd_bench_dynamics.rs"]
mod cmd_bench_dynamics;
#[path = "cmd_bench_stability.rs"]
mod cmd_bench_stability;
#[path = "cmd_conicity.rs"]
mod cmd_conicity;
#[path = "cmd_creep.rs"]
mod cmd_creep;
#[path = "cmd_cv.rs"]
mod cmd_cv;
#[path = "cmd_evaluate.rs"]
mod cmd_evaluate;
#[path = "cmd_fuzz.rs"]
mod cmd_fuzz;
#[path = "cmd_screening.rs"]
mod cmd_screening;
#[path = "cmd_sensitivity.rs"]
mod cmd_sensitivity;
#[path = "cmd_simulate.rs"]
mod cmd_simulate;
#[path = "cmd_stability.rs"]
mod cmd_stability;
#[path = "cmd_study.rs"]
mod cmd_study;
#[path = "cmd_track.rs"]
mod cmd_track;
#[path = "cmd_track_length.rs"]
mod cmd_track_length;
#[path = "cmd_weights.rs"]
mod cmd_weights;
#[path = "studies_common.rs"]
pub mod studies_common;

#[derive(Parser)]
#[command(
    name = "railopt",
    version,
    about = "Railway vehicle virtual homologation and suspension optimisation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the solver version.
    Version,
    /// Rolling-radius difference Δr(y) and equivalent conicity of the study's wheel/rail pair (EN 15302).
    Conicity {
        /// Path of the study JSON.
        study: std::path::PathBuf,
        /// Amplitude of the equivalent conicity, mm.
        #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
        amplitude: f64,
        /// Step of the Δr(y) table, mm.
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        step: f64,
        /// Half range of the Δr(y) table, mm.
        #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
        range: f64,
        #[arg(long)]
        json: bool,
    },
    /// Creep forces Fx, Fy and spin moment Mz of one contact (Polach or Kalker's linear theory).
    Creep(cmd_creep::CreepArgs),
    /// Benchmark one full contact evaluation (4 wheelsets, 8 wheels); build with --release.
    BenchContact {
        /// Evaluations per run.
        #[arg(long, default_value_t = 20000)]
        evaluations: usize,
        /// Number of runs (the median is reported).
        #[arg(long, default_value_t = 7)]
        runs: usize,
        #[arg(long)]
        json: bool,
    },
    /// Post-process a channel CSV into the EN 14363 CV table (paper Table 5 layout).
    Cv(cmd_cv::CvArgs),
    /// Run one simulation of a study: equilibrium, the run at V(NCA), summary and channels CSV.
    Simulate(cmd_simulate::SimulateArgs),
    /// Benchmark the default run (T1 x 8, 2000 m, NCA 0.5) natively; build with --release.
    Bench(cmd_bench::BenchArgs),
    /// Evaluate one design point: the run, the CV table, DP, P, C and f (paper eq. 7-18).
    Evaluate(cmd_evaluate::EvaluateArgs),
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
    /// Linearised running stability on tangent track: least-damped modes per speed, the linear critical speed and its mode.
    Stability(cmd_stability::StabilityArgs),
    /// Reference weights of eq. (11) from a run of the reference design (Table 5 layout).
    Weights(cmd_weights::WeightsArgs),
    /// Fuzz campaigns: `fuzz study` mutates the paper's study through validation and a short run.
    #[command(subcommand)]
    Fuzz(cmd_fuzz::FuzzCommand),
}

pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            let _ = error.print();
            return if error.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::BenchDynamics(args) => cmd_bench_dynamics::run(&args),
        Command::Conicity {
            study,
            amplitude,
            step,
            range,
            json,
        } => cmd_conicity::run(&study, amplitude, step, range, json),
        Command::BenchContact {
            evaluations,
            runs,
            json,
        } => cmd_bench_contact::run(evaluations, runs, json),
        Command::Version => {
            println!("railopt {}", env!("CARGO_PKG_VERSION"));
            ExitCode::SUCCESS
        }
        Command::Creep(args) => cmd_creep::run(&args),
        Command::Cv(args) => cmd_cv::run(&args),
        Command::Simulate(args) => cmd_simulate::run(&args),
        Command::Bench(args) => cmd_bench::run(&args),
        Command::Evaluate(args) => cmd_evaluate::run(&args),
        Command::Study(command) => cmd_study::run(command),
        Command::Track(args) => cmd_track::run(args),
        Command::Optimize(args) => cmd_optimize::run_optimize(args),
        Command::BenchGlods(args) => cmd_bench_glods::run_bench(args),
        Command::Screening(args) => cmd_screening::run(&args),
        Command::TrackLength(args) => cmd_track_length::run(&args),
        Command::Sensitivity(args) => cmd_sensitivity::run(&args),
        Command::Weights(args) => cmd_weights::run(&args),
        Command::Stability(args) => cmd_stability::run(&args),
        Command::Fuzz(command) => cmd_fuzz::run(command),
    }
}
