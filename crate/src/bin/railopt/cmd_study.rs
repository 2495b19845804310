//! `railopt study default | scenarios [NAME] | variant [NAME] | validate FILE`: print the
//! paper's study (paper Tables 1–7, §4.2), list or print the track scenarios T1–T6 (Table 4),
//! list or print the study variants of the paper's open readings (`railopt::study::VARIANTS`:
//! the default study with rail cant, gauge, creep coefficients or wheel profile changed), or
//! check a study file and report every error with its field path (exit code 2 when invalid).

use std::process::ExitCode;

use clap::Subcommand;
use railopt::study;

#[derive(Subcommand)]
pub enum StudyCommand {
    /// Print the paper's study (vehicle of Tables 1-2, track T1 x 8, Table 7 design variables).
    Default,
    /// List the scenarios T1-T6 of Table 4, or print one as a study.
    Scenarios {
        /// T1 .. T6: print that scenario's study instead of the list.
        name: Option<String>,
    },
    /// List the study variants (the paper's study with one open reading changed), or print one.
    Variant {
        /// rail-cant-1-20, metre-gauge, creep-reduced, creep-wet-rail, worn-wheel, ...: print that variant.
        name: Option<String>,
    },
    /// Check a study file; prints every error, exit code 2 when invalid.
    Validate {
        /// Path of the study JSON.
        file: std::path::PathBuf,
    },
}

pub fn run(command: StudyCommand) -> ExitCode {
    match command {
        StudyCommand::Default => {
            println!("{}", study::to_json(&study::default_study()));
            ExitCode::SUCCESS
        }
        StudyCommand::Scenarios { name: None } => {
            for (name, description) in study::SCENARIOS {
                println!("{name}  {description}");
            }
            ExitCode::SUCCESS
        }
        StudyCommand::Scenarios { name: Some(name) } => match study::scenario_study(&name) {
            Ok(scenario) => {
                println!("{}", study::to_json(&scenario));
                ExitCode::SUCCESS
            }
            Err(error) => {
                eprintln!("error: {error}");
                ExitCode::from(2)
            }
        },
        StudyCommand::Variant { name: None } => {
            for (name, description) in study::VARIANTS {
                println!("{name}  {description}");
            }
            ExitCode::SUCCESS
        }
        StudyCommand::Variant { name: Some(name) } => match study::variant_study(&name) {
            Ok(variant) => {
                println!("{}", study::to_json(&variant));
                ExitCode::SUCCESS
            }
            Err(error) => {
                eprintln!("error: {error}");
                ExitCode::from(2)
            }
        },
        StudyCommand::Validate { file } => {
            let text = match study::files::read_limited(&file, study::files::MAX_FILE_BYTES) {
                Ok(text) => text,
                Err(error) => {
                    eprintln!("error: {error}");
                    return ExitCode::from(2);
                }
            };
            let errors = study::check_study_with(&text, &|name: &str| {
                study::files::read_study_file(&file, name)
            });
            if errors.is_empty() {
                println!("{}: valid", file.display());
                ExitCode::SUCCESS
            } else {
                eprintln!(
                    "{}: {} error{}",
                    file.display(),
                    errors.len(),
                    if errors.len() == 1 { "" } else { "s" }
                );
                for error in &errors {
                    eprintln!("  {error}");
                }
                ExitCode::from(2)
            }
        }
    }
}
