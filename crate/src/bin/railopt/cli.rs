//! Argument parsing and dispatch for the `railopt` binary.

use clap::{Parser, Subcommand};

use crate::cmd_bench_glods;
use crate::cmd_optimize;
use std::process::ExitCode;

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
    /// Optimise with GLODS: a STUDY's design variables, or a black-box objective command.
    Optimize(cmd_optimize::OptimizeArgs),
    /// Benchmark GLODS on bound-constrained test problems (not a test).
    BenchGlods(cmd_bench_glods::BenchGlodsArgs),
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
        Command::Optimize(args) => cmd_optimize::run_optimize(args),
        Command::BenchGlods(args) => cmd_bench_glods::run_bench(args),
    }
}
