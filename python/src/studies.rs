//! The preliminary studies (paper §4.1 screening, §4.2 track length, §4.4 sensitivity) and the
//! running stability (`railopt::stability`: modes at one speed, the linear critical speed) for
//! Python, split as the page splits them (`railopt::studies::plan_cases`): `*_plan` gives the
//! independent cases, `run_case` runs one (anywhere: a thread, a Ray task), `*_result` takes
//! the runs in any order and aggregates them with the native code, so the numbers are those of
//! `railopt screening | track-length | sensitivity --json`. A stability speed sweep is one
//! `stability_analysis` per speed and `stability_critical_speed` between the last stable and
//! the first unstable speed, as `railopt stability` bisects.

use std::path::PathBuf;

use pyo3::prelude::*;

use railopt::stability::{self, ModeSelection, StabilitySettings};
use railopt::studies::plan_cases::{self, CaseRunView};
use railopt::studies::{self, sensitivity::SensitivityPlan, RunCase, SENSITIVITY_VALUES};
use railopt::study::Study;

use super::{field_error, parse_study, simulation_error, to_json, Runner};

fn studies_error(py: Python<'_>, error: studies::StudiesError) -> PyErr {
    match error {
        studies::StudiesError::BadStudy { path, message } => field_error(py, &path, message),
        studies::StudiesError::Study { context, source } => {
            let errors = source.field_errors();
            if errors.is_empty() {
                field_error(py, &context, source)
            } else {
                super::study_error(py, errors)
            }
        }
        other => simulation_error(py, other),
    }
}

fn cases_of(py: Python<'_>, cases: &[studies::StudyCase]) -> PyResult<String> {
    to_json(py, &plan_cases::case_views(cases).map_err(|e| studies_error(py, e))?)
}

fn runs_of(
    py: Python<'_>,
    cases: &[studies::StudyCase],
    runs_json: &str,
) -> PyResult<Vec<Result<studies::CaseRun, studies::StudiesError>>> {
    let given: Vec<CaseRunView> = serde_json::from_str(runs_json).map_err(|e| field_error(py, "cases", e))?;
    plan_cases::runs_in_plan_order(cases, given).map_err(|message| {
        let (path, text) = message.split_once(": ").unwrap_or(("cases", &message));
        field_error(py, path, text)
    })
}

/// One case of a plan run and post-processed: `{name, case_cv, cost}` (JSON text), what
/// `*_result` takes back. `base_dir`: where the study's measured-irregularity files are.
#[pyfunction]
#[pyo3(signature = (name, case_study_json, base_dir=String::new()))]
fn run_case(py: Python<'_>, name: &str, case_study_json: &str, base_dir: String) -> PyResult<String> {
    let study = parse_study(py, case_study_json)?;
    let runner = Runner::in_dir(PathBuf::from(base_dir));
    let outcome = py
        .detach(|| -> Result<_, studies::StudiesError> {
            let outcome = runner
                .run(&study)
                .map_err(|source| studies::StudiesError::Case { case: name.to_string(), source })?;
            let cv = studies::study_outcome_cv(&outcome, &study, name)?;
            Ok((cv, outcome.cost))
        })
        .map_err(|e| studies_error(py, e))?;
    to_json(py, &serde_json::json!({ "name": name, "case_cv": outcome.0, "cost": outcome.1 }))
}

#[pyfunction]
#[pyo3(signature = (study_json, scenarios=None))]
fn screening_plan(py: Python<'_>, study_json: &str, scenarios: Option<Vec<String>>) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let plan = studies::screening::screening_plan(&study, scenarios.as_deref()).map_err(|e| studies_error(py, e))?;
    cases_of(py, &plan.cases)
}

#[pyfunction]
#[pyo3(signature = (study_json, scenarios, runs_json, workers=1))]
fn screening_result(
    py: Python<'_>,
    study_json: &str,
    scenarios: Option<Vec<String>>,
    runs_json: &str,
    workers: usize,
) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let plan = studies::screening::screening_plan(&study, scenarios.as_deref()).map_err(|e| studies_error(py, e))?;
    let runs = runs_of(py, &plan.cases, runs_json)?;
    let result = studies::screening::screening_result(&plan, runs, workers.max(1)).map_err(|e| studies_error(py, e))?;
    to_json(py, &result)
}

#[pyfunction]
#[pyo3(signature = (study_json, sections=30, band=studies::DEFAULT_SETTLING_BAND))]
fn track_length_plan(py: Python<'_>, study_json: &str, sections: u32, band: f64) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let plan = studies::track_length::track_length_plan(&study, sections, band).map_err(|e| studies_error(py, e))?;
    cases_of(py, &plan.cases)
}

#[pyfunction]
fn track_length_result(py: Python<'_>, study_json: &str, sections: u32, band: f64, runs_json: &str) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let plan = studies::track_length::track_length_plan(&study, sections, band).map_err(|e| studies_error(py, e))?;
    let runs = runs_of(py, &plan.cases, runs_json)?;
    to_json(py, &studies::track_length::track_length_result(&plan, runs).map_err(|e| studies_error(py, e))?)
}

fn sensitivity_plan_of(
    py: Python<'_>,
    study: &Study,
    chi: f64,
    values: Option<Vec<f64>>,
    variables: Option<Vec<usize>>,
) -> PyResult<SensitivityPlan> {
    studies::sensitivity::sensitivity_plan(
        study,
        chi,
        values.as_deref().unwrap_or(&SENSITIVITY_VALUES),
        variables.as_deref(),
    )
    .map_err(|e| studies_error(py, e))
}

#[pyfunction]
#[pyo3(signature = (study_json, chi=0.1, values=None, variables=None))]
fn sensitivity_plan(
    py: Python<'_>,
    study_json: &str,
    chi: f64,
    values: Option<Vec<f64>>,
    variables: Option<Vec<usize>>,
) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let plan = sensitivity_plan_of(py, &study, chi, values, variables)?;
    cases_of(py, &plan.cases)
}

#[pyfunction]
#[pyo3(signature = (study_json, chi, values, variables, runs_json, workers=1))]
fn sensitivity_result(
    py: Python<'_>,
    study_json: &str,
    chi: f64,
    values: Option<Vec<f64>>,
    variables: Option<Vec<usize>>,
    runs_json: &str,
    workers: usize,
) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let plan = sensitivity_plan_of(py, &study, chi, values, variables)?;
    let runs = runs_of(py, &plan.cases, runs_json)?;
    let result = studies::sensitivity::sensitivity_result(&study, &plan, runs, workers.max(1))
        .map_err(|e| studies_error(py, e))?;
    to_json(py, &result)
}

fn stability_error(py: Python<'_>, error: stability::StabilityError) -> PyErr {
    match error {
        stability::StabilityError::Input { field, message } => field_error(py, &field, message),
        stability::StabilityError::Simulate(source) => {
            let errors = source.field_errors();
            if errors.is_empty() {
                simulation_error(py, source)
            } else {
                super::study_error(py, errors)
            }
        }
        other => simulation_error(py, other),
    }
}

/// The modes at one speed (JSON text of `stability::Analysis`): every mode, or the least
/// stable and the `modes` least-damped ones.
#[pyfunction]
#[pyo3(signature = (study_json, speed_mps, x=None, modes=None))]
fn stability_analysis(
    py: Python<'_>,
    study_json: &str,
    speed_mps: f64,
    x: Option<Vec<f64>>,
    modes: Option<usize>,
) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let selection = modes.map_or(ModeSelection::All, ModeSelection::LeastDamped);
    let analysis = py
        .detach(|| stability::analyse_selected(&study, x.as_deref(), speed_mps, &StabilitySettings::default(), selection))
        .map_err(|e| stability_error(py, e))?;
    to_json(py, &analysis)
}

/// The linear critical speed bisected between `stable_below` and `unstable_above`.
#[pyfunction]
#[pyo3(signature = (study_json, stable_below, unstable_above, x=None))]
fn stability_critical_speed(
    py: Python<'_>,
    study_json: &str,
    stable_below: f64,
    unstable_above: f64,
    x: Option<Vec<f64>>,
) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let critical = py
        .detach(|| {
            stability::critical_speed_between(&study, x.as_deref(), stable_below, unstable_above, &StabilitySettings::default())
        })
        .map_err(|e| stability_error(py, e))?;
    to_json(py, &critical)
}

/// The whole scan of `railopt stability --speeds` in one call: `{speeds: [{speed_mps,
/// least_stable}], critical_speed}`.
#[pyfunction]
#[pyo3(signature = (study_json, speeds, x=None))]
fn stability_scan(py: Python<'_>, study_json: &str, speeds: Vec<f64>, x: Option<Vec<f64>>) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let (analyses, critical_speed) = py
        .detach(|| stability::scan(&study, x.as_deref(), &speeds, &StabilitySettings::default()))
        .map_err(|e| stability_error(py, e))?;
    let speeds: Vec<serde_json::Value> = analyses
        .iter()
        .map(|a| serde_json::json!({ "speed_mps": a.speed_mps, "least_stable": a.least_stable() }))
        .collect();
    to_json(py, &serde_json::json!({ "speeds": speeds, "critical_speed": critical_speed }))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_case, m)?)?;
    m.add_function(wrap_pyfunction!(screening_plan, m)?)?;
    m.add_function(wrap_pyfunction!(screening_result, m)?)?;
    m.add_function(wrap_pyfunction!(track_length_plan, m)?)?;
    m.add_function(wrap_pyfunction!(track_length_result, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity_result, m)?)?;
    m.add_function(wrap_pyfunction!(stability_analysis, m)?)?;
    m.add_function(wrap_pyfunction!(stability_critical_speed, m)?)?;
    m.add_function(wrap_pyfunction!(stability_scan, m)?)?;
    Ok(())
}
