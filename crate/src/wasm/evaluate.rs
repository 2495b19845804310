//! wasm API of one study evaluation (paper §3.1 and §5, eq. 7–18), so the page's workers score
//! a design point exactly as `railopt evaluate` does:
//!
//! - [`study_design`]: the study's design variables (Table 7 bounds in their own units), the
//!   original design x⁰ (the study as it stands, the reference run of eq. 11), the GLODS
//!   configuration the study asks for, and the fixed weights when the study carries them.
//! - `SimulationRun.case_cv()`: a finished run post-processed with the study's Table 3
//!   settings — `{kind: "completed", table}` (the CV table) or `{kind: "derailed", derailment}`.
//! - `SimulationRun.evaluation(weights)`: the [`Evaluation`](crate::objective::Evaluation) —
//!   x, f, DP, NCA, V(NCA), P, C, CV table, derailed (f = DP = +∞, eq. 18) and the run's cost;
//!   with the study's `stability.require_linear_critical_speed` also the linear check
//!   (`linear_stability`: critical speed, unstable mode, exceedance in P), and with
//!   `stability.running_stability_criteria` the CV table's running-stability rows (also in
//!   `case_cv()`); and the run's ride comfort (`comfort`: EN 12299 N_MV per point, Sperling's
//!   Wz per axis), which enters f only with `objective.comfort_weight` (`comfort_term`).
//! - `SimulationRun.reference_weights()`: eq. (11)'s weights from this run as the reference,
//!   with its N_MV as N_MV,ref when the study weights comfort.
//! - [`weights_from_case_cv`]: eq. (11)'s weights from the reference run's `case_cv()`; a
//!   derailed reference is refused with the place and reason.
//!
//! - [`scenario_cases`], [`combine_scenario_evaluations`]: a multi-scenario study
//!   (`scenarios`): its single-scenario studies, each run and evaluated as above (one after the
//!   other in one worker), and their combination (`objective::scenarios`).
//!
//! - [`scenario_cases`], [`combine_scenario_evaluations`]: a multi-scenario study
//!   (`scenarios`): its single-scenario studies, each run and evaluated as above (one after the
//!   other in one worker), and their combination (`objective::scenarios`).
//!
//! Every function throws a `JsError` whose message names the field or the case.

use wasm_bindgen::prelude::*;

use super::simulate::SimulationRun;
use crate::homologation::comfort::ComfortSettings;
use crate::objective::{ComfortFigures, RunCost, Weights};
use crate::studies::{self, CaseCv, CaseOutcome};
use crate::study;
use crate::study_optimization::StudyDesign;

fn js_error(error: impl std::fmt::Display) -> JsError {
    JsError::new(&error.to_string())
}

fn to_js<T: serde::Serialize>(value: &T) -> Result<JsValue, JsError> {
    // Through JSON text so ±∞ (json_f64) and nested structs keep the native serde layout.
    let json = serde_json::to_string(value).map_err(js_error)?;
    js_sys::JSON::parse(&json).map_err(|_| JsError::new("JSON.parse of the solver's output failed"))
}

/// The study's design variables, original design, GLODS configuration and fixed weights
/// ([`StudyDesign`]).
#[wasm_bindgen]
pub fn study_design(study_json: &str) -> Result<JsValue, JsError> {
    let study = study::parse_study(study_json).map_err(js_error)?;
    to_js(&StudyDesign::of(&study).map_err(js_error)?)
}

/// V(NCA) of eq. (6) on the study's speed reference curve, m/s.
#[wasm_bindgen]
pub fn speed_for_nca(study_json: &str, nca: f64) -> Result<f64, JsError> {
    let study = study::parse_study(study_json).map_err(js_error)?;
    study.speed_for_nca(nca).map_err(js_error)
}

/// eq. (11)'s weights (JSON text) from the reference run's `case_cv()` result.
#[wasm_bindgen]
pub fn weights_from_case_cv(case_cv: JsValue) -> Result<String, JsError> {
    let json = js_sys::JSON::stringify(&case_cv).map_err(|_| JsError::new("case_cv: not JSON"))?;
    let json: String = json.into();
    let cv: CaseCv =
        serde_json::from_str(&json).map_err(|e| JsError::new(&format!("case_cv: {e}")))?;
    let name = "reference design";
    let table = studies::weights::reference_table(cv, name).map_err(js_error)?;
    let weights = studies::weights::weights_of_table(&table, name).map_err(js_error)?;
    serde_json::to_string(&weights).map_err(js_error)
}

impl SimulationRun {
    fn outcome(&self) -> Result<CaseOutcome, JsError> {
        let simulation = self.simulation();
        if !simulation.is_finished() {
            return Err(JsError::new(
                "the run has not finished yet (advance it to the end of the track first)",
            ));
        }
        studies::simulated::outcome_of(simulation, &ComfortSettings::for_study(&self.case))
            .map_err(js_error)
    }

    fn cv(&self) -> Result<(CaseCv, RunCost, Option<ComfortFigures>), JsError> {
        let outcome = self.outcome()?;
        let cv = studies::study_outcome_cv(&outcome, &self.case, "this run").map_err(js_error)?;
        Ok((cv, outcome.cost, outcome.comfort))
    }
}

#[wasm_bindgen]
impl SimulationRun {
    /// The finished run post-processed (Table 3): `{kind: "completed", table}` or
    /// `{kind: "derailed", derailment: {reason, distance_m, time_s}}`.
    pub fn case_cv(&self) -> Result<JsValue, JsError> {
        to_js(&self.cv()?.0)
    }

    /// eq. (11)'s weights (JSON text) from this finished run as the reference run: those of
    /// `weights_from_case_cv(case_cv())`, with N_MV,ref (`reference_n_mv`, this run's worst
    /// N_MV) when the study weights comfort (`objective.comfort_weight` > 0).
    pub fn reference_weights(&self) -> Result<String, JsError> {
        let (cv, _, comfort) = self.cv()?;
        let name = "reference design";
        let table = studies::weights::reference_table(cv, name).map_err(js_error)?;
        let mut weights = studies::weights::weights_of_table(&table, name).map_err(js_error)?;
        if studies::comfort_weight(&self.case) > 0.0 {
            let n_mv = comfort.map(|c| c.max_n_mv).ok_or_else(|| {
                js_error(studies::StudiesError::Objective {
                    case: name.into(),
                    source: crate::objective::ObjectiveError::MissingComfort {
                        what: "the reference run's N_MV (N_MV,ref)",
                    },
                })
            })?;
            weights.reference_n_mv = Some(n_mv);
        }
        serde_json::to_string(&weights).map_err(js_error)
    }

    /// The finished run scored (eq. 15–18) with `weights_json` (from `weights_from_case_cv`),
    /// or with the study's fixed weights when it is undefined.
    pub fn evaluation(&self, weights_json: Option<String>) -> Result<JsValue, JsError> {
        let weights: Weights = match weights_json {
            Some(text) => serde_json::from_str(&text).map_err(|e| JsError::new(&format!("weights: {e}")))?,
            None => studies::study_weights(&self.case).map_err(js_error)?.ok_or_else(|| {
                JsError::new("weights: the study takes its weights from the reference run (objective.weights.kind = reference_design); pass them")
            })?,
        };
        let objective = studies::objective_settings(&self.case).map_err(js_error)?;
        let (cv, cost, comfort) = self.cv()?;
        let x = self.x.clone();
        // The linear check does not depend on the run, so it is made here, after it, with the
        // same result as before it (native evaluations make it first).
        let linear = studies::stability::linear_stability_check(&self.case, "this run").map_err(js_error)?;
        let evaluation = studies::evaluation_with_stability(&self.case, x, &cv, cost, &weights, &objective, linear, "this run")
            .map_err(js_error)?;
        // the run's comfort figures; with objective.comfort_weight, w · N_MV / N_MV,ref in f
        let evaluation = studies::evaluation_with_comfort(&self.case, evaluation, comfort, &weights, "this run")
            .map_err(js_error)?;
        to_js(&evaluation)
    }
}

/// One scenario of a multi-scenario study as the worker runs it.
#[derive(serde::Serialize)]
struct ScenarioCaseView {
    name: String,
    weight: f64,
    /// The study on this scenario's track alone (JSON text, `scenarios` removed): a
    /// `SimulationRun` of it and its `evaluation()` are the scenario's part.
    study: String,
}

/// A multi-scenario study's scenarios (`study::scenarios`) as `[{name, weight, study}]`, in
/// the study's order, or null when the study runs its own track alone. The worker runs them
/// one after the other and hands the evaluations to [`combine_scenario_evaluations`].
#[wasm_bindgen]
pub fn scenario_cases(study_json: &str) -> Result<JsValue, JsError> {
    let study = study::parse_study(study_json).map_err(js_error)?;
    let cases = study.scenario_cases().map_err(js_error)?;
    let views: Option<Vec<ScenarioCaseView>> = cases.map(|cases| {
        cases
            .into_iter()
            .map(|case| ScenarioCaseView {
                name: case.name,
                weight: case.weight,
                study: study::to_json(&case.study),
            })
            .collect()
    });
    to_js(&views)
}

/// The combined evaluation of one design (`objective::scenarios::combine`: DP weighted, P
/// summed, C the largest) from `parts = [{name, weight, evaluation}]`, one per scenario of
/// the study in its order (each `evaluation()` of that scenario's run).
#[wasm_bindgen]
pub fn combine_scenario_evaluations(study_json: &str, parts: JsValue) -> Result<JsValue, JsError> {
    let study = study::parse_study(study_json).map_err(js_error)?;
    let json = js_sys::JSON::stringify(&parts).map_err(|_| JsError::new("parts: not JSON"))?;
    let json: String = json.into();
    let parts: Vec<crate::objective::scenarios::ScenarioEvaluation> =
        serde_json::from_str(&json).map_err(|e| JsError::new(&format!("parts: {e}")))?;
    let cases = study
        .scenario_cases()
        .map_err(js_error)?
        .ok_or_else(|| JsError::new("scenarios: the study has none"))?;
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    let given: Vec<&str> = parts.iter().map(|p| p.name.as_str()).collect();
    if names != given || cases.iter().zip(&parts).any(|(c, p)| c.weight.to_bits() != p.weight.to_bits()) {
        return Err(JsError::new(&format!(
            "parts: scenarios {given:?} do not match the study's {names:?} (names and weights, in order)"
        )));
    }
    let settings = studies::objective_settings(&study).map_err(js_error)?;
    let evaluation = crate::objective::scenarios::combine(parts, &settings)
        .ok_or_else(|| JsError::new("parts: empty, or not all at the same x and NCA"))?;
    to_js(&evaluation)
}
