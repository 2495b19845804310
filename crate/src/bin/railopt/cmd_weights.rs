//! `railopt weights STUDY [--reference x1,..] [--write OUT] [--json]`: the reference weights of
//! the paper's eq. (11) (§4.3, Table 5): the reference design (the study as given, or the design
//! point x in the units of the study's design variables) is run, w_ij are computed from its CVs
//! and printed in the layout of Table 5; `--write` stores the study with
//! `objective.weights = {kind: fixed, tangent, curve}` to OUT (`railopt::studies::weights`).

use crate::cli::studies_common::{finish, parse_list, print_json, read_study, CliRunner, Failure};
use railopt::studies::{reference_weights, weights::reference_case, weights_to_study};
use railopt::study;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct WeightsArgs {
    /// Study JSON.
    pub study: PathBuf,
    /// Reference design point, one value per design variable (default: the study as given).
    #[arg(long, allow_hyphen_values = true)]
    pub reference: Option<String>,
    /// Write the study with the computed weights stored as fixed weights to this file.
    #[arg(long, value_name = "STUDY_OUT")]
    pub write: Option<PathBuf>,
    /// Print the full result as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &WeightsArgs) -> ExitCode {
    finish(execute(args))
}

fn execute(args: &WeightsArgs) -> Result<(), Failure> {
    let study = read_study(&args.study)?;
    let reference = match &args.reference {
        Some(text) => Some(parse_list("--reference", text)?),
        None => None,
    };
    reference_case(&study, reference.as_deref()).map_err(|e| (2, format!("--{e}")))?;
    let runner = CliRunner::for_study(&args.study);
    let result =
        reference_weights(&study, reference.as_deref(), &runner).map_err(|e| (1, e.to_string()))?;
    if let Some(out) = &args.write {
        let stored = weights_to_study(&study, &result.weights);
        std::fs::write(out, study::to_json(&stored) + "\n")
            .map_err(|e| (1, format!("{}: {e}", out.display())))?;
    }
    if args.json {
        print_json(&result)
    } else {
        print!("{}", result.to_text());
        if let Some(out) = &args.write {
            println!(
                "weights stored in {} (objective.weights = fixed)",
                out.display()
            );
        }
        Ok(())
    }
}
