//! What the study commands (`screening`, `track-length`, `sensitivity`, `weights`) share:
//! reading the study, parsing number lists, printing JSON, and the runner of the vehicle
//! simulation behind `railopt::studies::RunCase` (the library's `TimedFileRun`: files beside
//! the study, each run timed).

use railopt::study::{self, Study};
use std::path::Path;
use std::process::ExitCode;

/// A command's failure: exit code (2 invalid input, 1 other) and message.
pub type Failure = (u8, String);

/// Prints the error and returns the exit code.
pub fn finish(result: Result<(), Failure>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}

/// Reads and validates a study file.
pub fn read_study(path: &Path) -> Result<Study, Failure> {
    let name = path.display();
    let text = railopt::study::files::read_limited(path, railopt::study::files::MAX_FILE_BYTES).map_err(|e| (2, e))?;
    study::parse_study(&text).map_err(|e| (2, format!("{name}: {e}")))
}

/// "a,b,c" as numbers; errors name the argument and the item.
pub fn parse_list(argument: &str, text: &str) -> Result<Vec<f64>, Failure> {
    text.split(',')
        .enumerate()
        .map(|(index, item)| match item.trim().parse::<f64>() {
            Ok(value) if value.is_finite() => Ok(value),
            _ => Err((
                2,
                format!(
                    "{argument}: item {} (\"{}\") is not a finite number",
                    index + 1,
                    item.trim()
                ),
            )),
        })
        .collect()
}

/// Pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(value: &T) -> Result<(), Failure> {
    let json =
        serde_json::to_string_pretty(value).map_err(|e| (1, format!("cannot write JSON: {e}")))?;
    println!("{json}");
    Ok(())
}

/// The vehicle simulation with the study's directory for measured-irregularity files, each run
/// timed (the library's runner, shared with the Python package).
pub use railopt::studies::simulated::TimedFileRun as CliRunner;
