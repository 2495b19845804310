//! wasm API of the paper's preliminary studies (§4.1 scenario screening, Figures 11–12; §4.2
//! track length, Figures 14–17; §4.4 sensitivity, Table 6, eq. 12, Figures 18–19), split so the
//! page runs the independent cases in its Web Workers and aggregates them with the native code:
//!
//! - `*_plan(study_json, …)` → `[{name, study, length_m, speed_mps, simulated_s}]`: the cases of
//!   [`crate::studies`]'s plan, each a study document (JSON text) to run as it stands (the worker's
//!   `run_case_cv`, i.e. `new SimulationRun(study)` + `case_cv()`), with its track length,
//!   V(NCA) and simulated time (length / speed) for the page's time estimate;
//! - `*_result(study_json, …, cases, workers)` with `cases = [{name, case_cv, cost}]` (any order,
//!   matched to the plan by name) → the native result (`ScreeningResult`, `TrackLengthResult`,
//!   `SensitivityResult`, as `railopt screening|track-length|sensitivity --json` prints it).
//!
//! The plan is recomputed from the same arguments inside `*_result` (it is deterministic), so
//! the page passes nothing but the arguments and the runs. The native commands use the same
//! plan and aggregation with the runs on threads, so page and CLI give the same numbers.
//! Every function throws a `JsError` whose message names the argument, field or case.

use wasm_bindgen::prelude::*;

use crate::studies::plan_cases::{self, CaseRunView};
use crate::studies::{
    self, sensitivity::SensitivityPlan, CaseRun, StudiesError, StudyCase, SENSITIVITY_VALUES,
};
use crate::study::{self, Study};

fn js_error(error: impl std::fmt::Display) -> JsError {
    JsError::new(&error.to_string())
}

fn to_js<T: serde::Serialize>(value: &T) -> Result<JsValue, JsError> {
    // Through JSON text so ±∞ (json_f64) and nested structs keep the native serde layout.
    let json = serde_json::to_string(value).map_err(js_error)?;
    js_sys::JSON::parse(&json).map_err(|_| JsError::new("JSON.parse of the solver's output failed"))
}

/// A JS value (undefined/null allowed where `T` is an Option) through JSON text into `T`.
fn from_js<T: serde::de::DeserializeOwned>(value: &JsValue, argument: &str) -> Result<T, JsError> {
    if value.is_undefined() {
        return serde_json::from_str("null")
            .map_err(|e| JsError::new(&format!("{argument}: missing ({e})")));
    }
    let text = js_sys::JSON::stringify(value)
        .map_err(|_| JsError::new(&format!("{argument}: not JSON")))?;
    let text: String = text.into();
    serde_json::from_str(&text).map_err(|e| JsError::new(&format!("{argument}: {e}")))
}

fn parse(study_json: &str) -> Result<Study, JsError> {
    study::parse_study(study_json).map_err(js_error)
}

fn case_views(cases: &[StudyCase]) -> Result<JsValue, JsError> {
    to_js(&plan_cases::case_views(cases).map_err(js_error)?)
}

/// The runs in plan order, matched by name (`plan_cases::runs_in_plan_order`).
fn runs_in_plan_order(
    cases: &[StudyCase],
    runs: &JsValue,
) -> Result<Vec<Result<CaseRun, StudiesError>>, JsError> {
    let given: Vec<CaseRunView> = from_js(runs, "cases")?;
    plan_cases::runs_in_plan_order(cases, given).map_err(|message| JsError::new(&message))
}

/// The screening's cases (§4.1): `scenarios` an array of names (T1..T6) or undefined/null for
/// all six of Table 4.
#[wasm_bindgen]
pub fn screening_plan(study_json: &str, scenarios: JsValue) -> Result<JsValue, JsError> {
    let study = parse(study_json)?;
    let names: Option<Vec<String>> = from_js(&scenarios, "scenarios")?;
    let plan = studies::screening::screening_plan(&study, names.as_deref()).map_err(js_error)?;
    case_views(&plan.cases)
}

/// `ScreeningResult` (Figures 11–12: CVs as % of the limits, tangent and curve) from the
/// cases' runs; `workers`: how many workers ran them.
#[wasm_bindgen]
pub fn screening_result(
    study_json: &str,
    scenarios: JsValue,
    cases: JsValue,
    workers: usize,
) -> Result<JsValue, JsError> {
    let study = parse(study_json)?;
    let names: Option<Vec<String>> = from_js(&scenarios, "scenarios")?;
    let plan = studies::screening::screening_plan(&study, names.as_deref()).map_err(js_error)?;
    let runs = runs_in_plan_order(&plan.cases, &cases)?;
    to_js(&studies::screening::screening_result(&plan, runs, workers.max(1)).map_err(js_error)?)
}

/// The track-length study's one case (§4.2): the study's track section × `sections`.
#[wasm_bindgen]
pub fn track_length_plan(study_json: &str, sections: u32, band: f64) -> Result<JsValue, JsError> {
    let study = parse(study_json)?;
    let plan =
        studies::track_length::track_length_plan(&study, sections, band).map_err(js_error)?;
    case_views(&plan.cases)
}

/// `TrackLengthResult` (Figures 14–17: every CV over the first 1..N sections, the settling
/// length within ±band of the N-section value) from the case's run.
#[wasm_bindgen]
pub fn track_length_result(
    study_json: &str,
    sections: u32,
    band: f64,
    cases: JsValue,
) -> Result<JsValue, JsError> {
    let study = parse(study_json)?;
    let plan =
        studies::track_length::track_length_plan(&study, sections, band).map_err(js_error)?;
    let runs = runs_in_plan_order(&plan.cases, &cases)?;
    to_js(&studies::track_length::track_length_result(&plan, runs).map_err(js_error)?)
}

fn sensitivity_plan_of(
    study: &Study,
    chi: f64,
    values: &JsValue,
    only: &JsValue,
) -> Result<SensitivityPlan, JsError> {
    let values: Option<Vec<f64>> = from_js(values, "values")?;
    let only: Option<Vec<usize>> = from_js(only, "variables")?;
    studies::sensitivity::sensitivity_plan(
        study,
        chi,
        values.as_deref().unwrap_or(&SENSITIVITY_VALUES),
        only.as_deref(),
    )
    .map_err(js_error)
}

/// The sensitivity study's cases (§4.4, Table 6 with `chi`): the distinct design points of the
/// 13 variables (or `variables`, k = 1..13) at `values` (undefined/null: 0.40 … 0.60), plus the
/// reference design when the study's weights come from it.
#[wasm_bindgen]
pub fn sensitivity_plan(
    study_json: &str,
    chi: f64,
    values: JsValue,
    variables: JsValue,
) -> Result<JsValue, JsError> {
    let study = parse(study_json)?;
    let plan = sensitivity_plan_of(&study, chi, &values, &variables)?;
    case_views(&plan.cases)
}

/// `SensitivityResult` (Figure 18: DP of every run; Figure 19: ΔDP and the ranking) from the
/// cases' runs.
#[wasm_bindgen]
pub fn sensitivity_result(
    study_json: &str,
    chi: f64,
    values: JsValue,
    variables: JsValue,
    cases: JsValue,
    workers: usize,
) -> Result<JsValue, JsError> {
    let study = parse(study_json)?;
    let plan = sensitivity_plan_of(&study, chi, &values, &variables)?;
    let runs = runs_in_plan_order(&plan.cases, &cases)?;
    to_js(
        &studies::sensitivity::sensitivity_result(&study, &plan, runs, workers.max(1))
            .map_err(js_error)?,
    )
}
