//! Argument parsing and dispatch for the `railopt` binary.

use clap::{Parser, Subcommand};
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
    /// Post-process a channel CSV into the EN 14363 CV table (paper Table 5 layout).
    Cv(crate::cmd_cv::CvArgs),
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
        Command::Cv(args) => crate::cmd_cv::run(&args),
    }
}
