//! `railopt fuzz study [--cases N] [--seed S] [--steps K] [--log FILE] [--json]`: the study fuzz campaign
//! (`railopt::study::fuzz`): mutated copies of the paper's study through validation, the run's
//! build and a short run of K integrator steps (default 20; 0 builds only). Prints the counts
//! (accepted, refused, panics, valid but refused, refusals naming no field, non-finite runs,
//! hangs) and the first failures; exit code 1 when any of those is not 0.

use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Subcommand};
use railopt::study::fuzz::{fuzz_studies_with, SLOW_CASE_S};

#[derive(Subcommand)]
pub enum FuzzCommand {
    /// Mutate the paper's study: validation, the run's build and a short run of each.
    Study(FuzzStudyArgs),
}

#[derive(Args)]
pub struct FuzzStudyArgs {
    /// Number of mutated studies.
    #[arg(long, default_value_t = 1000)]
    pub cases: u64,
    /// Seed of the mutations.
    #[arg(long, default_value_t = 0x5eed)]
    pub seed: u64,
    /// Integrator steps of each accepted study's short run (0: build only).
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write each case's number and study to this file before running it (the last line names
    /// a case that does not return).
    #[arg(long, value_name = "FILE")]
    pub log: Option<std::path::PathBuf>,
}

pub fn run(command: FuzzCommand) -> ExitCode {
    let FuzzCommand::Study(args) = command;
    // The campaign counts panics itself; keep their messages off the terminal.
    std::panic::set_hook(Box::new(|_| {}));
    let start = Instant::now();
    let mut log = match &args.log {
        Some(path) => match std::fs::File::create(path) {
            Ok(file) => Some(file),
            Err(error) => {
                eprintln!("error: --log {}: {error}", path.display());
                return ExitCode::from(2);
            }
        },
        None => None,
    };
    let report = fuzz_studies_with(args.cases, args.seed, args.steps, &mut |case, text| {
        if let Some(file) = log.as_mut() {
            use std::io::Write;
            let _ = writeln!(file, "{case}\t{text}");
            let _ = file.flush();
        }
    });
    let wall = start.elapsed().as_secs_f64();
    if args.json {
        match serde_json::to_string_pretty(&report) {
            Ok(text) => println!("{text}"),
            Err(error) => {
                eprintln!("error: {error}");
                return ExitCode::from(1);
            }
        }
    } else {
        println!("study fuzz: {} cases, seed {}, {} steps per run, {wall:.1} s", report.cases, args.seed, args.steps);
        println!("  accepted            {}", report.accepted);
        println!("  refused             {}", report.refused);
        println!("  runs (derailed)     {} ({})", report.runs, report.derailed_runs);
        println!("  panics              {}", report.panics);
        println!("  valid but refused   {}", report.valid_but_refused);
        println!("  refusals no field   {}", report.unknown_paths);
        println!("  non-finite runs     {}", report.non_finite_runs);
        println!("  hangs (> {SLOW_CASE_S} s)     {}", report.hangs);
        println!("  slowest case        {:.2} s", report.slowest_case_s);
        for failure in &report.failures {
            println!("  {failure}");
        }
    }
    if report.clean() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
