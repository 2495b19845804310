//! `railopt sensitivity STUDY [--chi 0.1] [--values 0.40,..] [--variables k,..] [--workers W] [--json]`: the
//! sensitivity study of the paper's §4.4 (Table 6, eq. 12, Figures 18 and 19): each of the 13
//! potential design variables at x = 0.40 … 0.60 with the others at x = 0.5, DP of every run and
//! the ranking by ΔDP (`railopt::studies::sensitivity`).

use crate::cli::studies_common::{finish, parse_list, print_json, read_study, CliRunner, Failure};
use railopt::studies::{sensitivity, sensitivity::PAPER_CHI, table6_variables, SENSITIVITY_VALUES};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct SensitivityArgs {
    /// Study JSON: vehicle (the original values v0), run, homologation and objective settings.
    pub study: PathBuf,
    /// χ of Table 6: bounds χ·v0 … (2 − χ)·v0, within (0, 1).
    #[arg(long, default_value_t = PAPER_CHI, allow_hyphen_values = true)]
    pub chi: f64,
    /// Values of x (eq. 12) each variable takes, comma separated (default 0.40,0.45,0.50,0.55,0.60).
    #[arg(long)]
    pub values: Option<String>,
    /// Only these variables, k = 1..13 in Table 6 order, comma separated (default all).
    #[arg(long)]
    pub variables: Option<String>,
    /// Runs in parallel (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub workers: usize,
    /// Print the full result as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &SensitivityArgs) -> ExitCode {
    finish(execute(args))
}

fn execute(args: &SensitivityArgs) -> Result<(), Failure> {
    let study = read_study(&args.study)?;
    table6_variables(&study, args.chi).map_err(|e| (2, format!("--chi: {e}")))?;
    let values = match &args.values {
        Some(text) => parse_list("--values", text)?,
        None => SENSITIVITY_VALUES.to_vec(),
    };
    if let Some(x) = values.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err((
            2,
            format!("--values: x = {x} must be within [0, 1] (eq. 12)"),
        ));
    }
    let only: Option<Vec<usize>> = match &args.variables {
        None => None,
        Some(text) => Some(
            text.split(',')
                .enumerate()
                .map(|(index, item)| {
                    item.trim().parse::<usize>().map_err(|_| {
                        (
                            2,
                            format!(
                                "--variables: item {} (\"{}\") is not a variable number 1..13",
                                index + 1,
                                item.trim()
                            ),
                        )
                    })
                })
                .collect::<Result<_, _>>()?,
        ),
    };
    if let Some(k) = only.iter().flatten().find(|k| !(1..=13).contains(*k)) {
        return Err((
            2,
            format!("--variables: k = {k}: must be within 1..13 (Table 6 order)"),
        ));
    }
    let runner = CliRunner::for_study(&args.study);
    let result = sensitivity(
        &study,
        args.chi,
        &values,
        only.as_deref(),
        &runner,
        args.workers,
    )
    .map_err(|e| (1, e.to_string()))?;
    if args.json {
        print_json(&result)
    } else {
        print!("{}", result.to_text());
        Ok(())
    }
}
