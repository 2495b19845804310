//! The paper's preliminary studies (§4.1, §4.2, §4.4) and the reference weights of eq. (11)
//! (§4.3, Table 5), as orchestration over one narrow seam: [`RunCase`], "run this study (a
//! study document with its design point already applied) and give me the recording, or tell
//! me it derailed". Everything here is post-processing and bookkeeping; the vehicle
//! simulation lives behind the seam.
//!
//! - [`screening`]: scenarios T1–T6 of Table 4 at NCA 0.5 m/s², CVs as percentages of the
//!   limits, tangent and curve (Figures 11, 12);
//! - [`track_length`]: one run over N repeated sections, CVs over the first 1..N sections
//!   (Figures 14–17) and the number of sections after which each CV stays within a band of
//!   its final value;
//! - [`sensitivity`]: the 13 potential design variables of Table 6 (bounds χ·v0 … (2 − χ)·v0,
//!   eq. 12) at x = 0.40 … 0.60, DP of each run (Figure 18), the ranking by ΔDP (Figure 19);
//! - [`weights`]: w_ij of eq. (11) from a reference design's run, printed as Table 5 and
//!   stored into the study as `objective.weights = {kind: fixed}`;
//! - [`stability`]: the study's running-stability requirements (EN 14363 §5.5.3) in an
//!   evaluation: the linear check before the run, the criteria rows of the CV table;
//! - [`simulated`]: the seam implemented with the vehicle simulation ([`crate::simulate`]);
//! - [`settings`]: the study's `homologation` and `objective` sections as
//!   [`homologation::Settings`](crate::homologation::Settings),
//!   [`ObjectiveSettings`](crate::objective::ObjectiveSettings) and
//!   [`Weights`](crate::objective::Weights).
//!
//! Each study is a plan, the runs of its cases, and an aggregation: `screening_plan` /
//! `screening_result`, `track_length_plan` / `track_length_result`, `sensitivity_plan` /
//! `sensitivity_result`. A plan lists [`StudyCase`]s (a name and the study document to run as
//! it stands); [`run_cases`] runs them here, the page runs them in its Web Workers
//! (crate/src/wasm/studies.rs, `run_case_cv`), and both hand the [`CaseRun`]s to the same
//! aggregation, so the page's result is the native one. The track-length study has one case
//! (one run over N sections, cut into 1..N afterwards).
//!
//! Independent cases run in parallel on native threads ([`run_parallel`]: `std::thread::scope`,
//! W workers taking cases in order from a shared counter, every result stored at its case's
//! index), so the result does not depend on W. On wasm32 `std::thread` is not available and
//! the cases run one after another in the calling thread (the page runs cases in Web Workers
//! itself); the results are the same.
//!
//! A case that derails is a result (eq. 18: DP = f = +∞), not an error; a case the runner
//! cannot run at all (invalid scenario, no simulator) is an error that names the case.

pub mod plan_cases;
pub mod screening;
pub mod sensitivity;
pub mod settings;
pub mod simulated;
pub mod stability;
pub mod track_length;
pub mod weights;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod normal_method_tests;

pub use screening::{screening, ScenarioResult, ScreeningResult};
pub use sensitivity::{sensitivity, table6_variables, SensitivityResult, SENSITIVITY_VALUES};
pub use settings::{homologation_settings, objective_settings, study_weights, weights_to_study};
pub use simulated::SimulatedRun;
pub use track_length::{settling_count, track_length, TrackLengthResult, DEFAULT_SETTLING_BAND};
pub use weights::{reference_weights, ReferenceWeightsResult};

use crate::homologation::{self, CvTable, HomologationError};
use crate::objective::{
    self, Evaluation, ObjectiveError, ObjectiveSettings, RunCost, RunOutcome, Weights,
};
use crate::recording::Recording;
use crate::study::{Study, StudyError};

/// Where and why a run left the rails (eq. 18).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Derailment {
    pub reason: String,
    /// Distance along the track where it happened, m.
    pub distance_m: f64,
    /// Simulated time when it happened, s.
    pub time_s: f64,
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseResult {
    /// Ran to the end of the track.
    Completed(Recording),
    /// Derailed on the way.
    Derailed(Derailment),
}

/// A run's result and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOutcome {
    pub result: CaseResult,
    pub cost: RunCost,
    /// Ride comfort of a completed run (EN 12299 N_MV, Sperling's Wz at the study's comfort
    /// points), when the runner assessed it; None for a derailment or a run too short.
    pub comfort: Option<objective::ComfortFigures>,
}

/// Why a runner could not run a case at all (a derailment is not one of these).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// This build has no vehicle simulation to run studies with.
    #[error("simulation not available: {0}")]
    SimulationUnavailable(String),
    /// The runner refused or failed to set up the case (the message says why).
    #[error("{0}")]
    Failed(String),
}

/// The seam between the studies and the vehicle simulation: run one study document (design
/// point already applied, e.g. by [`Study::with_design_point`]) from start to end of its
/// track. `Sync` because the studies call it from several threads at once.
pub trait RunCase: Sync {
    fn run(&self, study: &Study) -> Result<CaseOutcome, CaseError>;
}

/// Errors of the studies; each names the argument or the case it concerns.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudiesError {
    #[error("scenario \"{name}\": unknown (expected one of T1, T2, T3, T4, T5, T6)")]
    UnknownScenario { name: String },
    #[error("scenarios: the list is empty")]
    NoScenarios,
    #[error("chi = {chi}: must be > 0 and < 1 (Table 6 bounds χ·v0 … (2 − χ)·v0)")]
    BadChi { chi: f64 },
    #[error("sections = {sections}: must be at least 1")]
    BadSectionCount { sections: u32 },
    #[error("band = {band}: must be a finite fraction > 0 (e.g. 0.05 for ±5 %)")]
    BadBand { band: f64 },
    #[error("reference: has {found} values, but the study has {expected} design variables")]
    ReferenceLength { found: usize, expected: usize },
    #[error("runs: {found} results for the plan's {expected} cases")]
    MissingRuns { expected: usize, found: usize },
    #[error("{path}: {message}")]
    BadStudy { path: String, message: String },
    #[error("{context}: {source}")]
    Study { context: String, source: StudyError },
    #[error("case {case}: {source}")]
    Case { case: String, source: CaseError },
    #[error("case {case}: post-processing: {source}")]
    Homologation {
        case: String,
        source: HomologationError,
    },
    #[error("case {case}: normal method: {source}")]
    Normal {
        case: String,
        source: homologation::NormalError,
    },
    #[error("case {case}: objective: {source}")]
    Objective {
        case: String,
        source: ObjectiveError,
    },
    #[error("case {case}: linear stability check: {source}")]
    LinearStability {
        case: String,
        source: crate::stability::StabilityError,
    },
    #[error("case {case}: running-stability criteria: {source}")]
    RunningStability {
        case: String,
        source: homologation::stability::StabilityError,
    },
    #[error("case {case} (the reference design) derailed at s = {distance_m} m: {reason}; eq. (11) needs its CVs")]
    ReferenceDerailed {
        case: String,
        reason: String,
        distance_m: f64,
    },
}

/// Worker count: 0 means one per available core (at least 1).
pub fn effective_workers(workers: usize) -> usize {
    if workers > 0 {
        return workers;
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::thread::available_parallelism()
            .map(usize::from)
            .unwrap_or(1)
    }
    #[cfg(target_arch = "wasm32")]
    {
        1
    }
}

/// Runs `task` on every case with up to `workers` threads (0 = one per core); result k belongs
/// to case k whatever the worker count.
pub fn run_parallel<T: Sync, R: Send>(
    cases: &[T],
    workers: usize,
    task: &(dyn Fn(&T) -> R + Sync),
) -> Vec<R> {
    let workers = effective_workers(workers).min(cases.len().max(1));
    #[cfg(target_arch = "wasm32")]
    {
        let _ = workers;
        cases.iter().map(task).collect()
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        if workers <= 1 {
            return cases.iter().map(task).collect();
        }
        use std::sync::atomic::{AtomicUsize, Ordering};
        use std::sync::Mutex;
        let next = AtomicUsize::new(0);
        let slots: Mutex<Vec<Option<R>>> = Mutex::new((0..cases.len()).map(|_| None).collect());
        std::thread::scope(|scope| {
            for _ in 0..workers {
                scope.spawn(|| loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(index) else { break };
                    let result = task(case);
                    if let Ok(mut slots) = slots.lock() {
                        if let Some(slot) = slots.get_mut(index) {
                            *slot = Some(result);
                        }
                    }
                });
            }
        });
        // Every index below cases.len() was taken by exactly one worker, so every slot is filled
        // (a panicking task propagates out of the scope before this point).
        slots
            .into_inner()
            .map(|slots| slots.into_iter().flatten().collect())
            .unwrap_or_default()
    }
}

/// A completed run's CV table, or its derailment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CaseCv {
    Completed { table: CvTable },
    Derailed { derailment: Derailment },
}

impl CaseCv {
    pub fn table(&self) -> Option<&CvTable> {
        match self {
            CaseCv::Completed { table } => Some(table),
            CaseCv::Derailed { .. } => None,
        }
    }
}

/// One independent run of a study, as its plan lists it: a name that identifies it in the
/// plan (`T1`, `sensitivity point 3`, `track of 30 sections`) and the study document to run,
/// design point already applied. The page runs these in its Web Workers, the native code on
/// threads ([`run_cases`]); both hand the results back to the same aggregation.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyCase {
    pub name: String,
    pub study: Study,
}

/// A case reduced to what the aggregations need: its CVs (or derailment) and its cost.
pub type CaseRun = (CaseCv, RunCost);

/// Runs every case of a plan with `runner` on up to `workers` threads (0 = one per core), each
/// post-processed with its own study's homologation settings; result k belongs to case k.
pub fn run_cases(
    cases: &[StudyCase],
    runner: &dyn RunCase,
    workers: usize,
) -> Vec<Result<CaseRun, StudiesError>> {
    run_parallel(cases, workers, &|case| {
        run_cv(runner, &case.study, &case.name)
    })
}

/// Runs one case and post-processes it with the study's homologation settings.
pub fn run_cv(
    runner: &dyn RunCase,
    study: &Study,
    case: &str,
) -> Result<(CaseCv, RunCost), StudiesError> {
    run_cv_with_comfort(runner, study, case).map(|(cv, cost, _)| (cv, cost))
}

/// [`run_cv`] and the run's ride comfort ([`CaseOutcome::comfort`]).
pub fn run_cv_with_comfort(
    runner: &dyn RunCase,
    study: &Study,
    case: &str,
) -> Result<(CaseCv, RunCost, Option<objective::ComfortFigures>), StudiesError> {
    let outcome = runner.run(study).map_err(|source| StudiesError::Case {
        case: case.to_string(),
        source,
    })?;
    Ok((study_outcome_cv(&outcome, study, case)?, outcome.cost, outcome.comfort))
}

/// The study's `objective.comfort_weight` (absent: 0, the paper's f).
pub fn comfort_weight(study: &Study) -> f64 {
    study.objective.comfort_weight.unwrap_or(0.0)
}

/// An evaluation with the run's comfort figures kept and, when the study weights comfort,
/// the term w · N_MV / N_MV,ref added to f ([`objective::add_comfort_term`]; N_MV,ref is
/// `weights.reference_n_mv`).
pub fn evaluation_with_comfort(
    study: &Study,
    evaluation: Evaluation,
    comfort: Option<objective::ComfortFigures>,
    weights: &Weights,
    case: &str,
) -> Result<Evaluation, StudiesError> {
    objective::add_comfort_term(evaluation, comfort, comfort_weight(study), weights.reference_n_mv)
        .map_err(|source| StudiesError::Objective {
            case: case.to_string(),
            source,
        })
}

/// A run's outcome as the study's CV table: [`outcome_cv`] with the study's homologation
/// settings, and the running-stability rows when the study asks for them
/// ([`stability::add_running_stability`]).
pub fn study_outcome_cv(
    outcome: &CaseOutcome,
    study: &Study,
    case: &str,
) -> Result<CaseCv, StudiesError> {
    let settings = homologation_settings(study)?;
    let mut cv = method_outcome_cv(outcome, study, &settings, case)?;
    if let (CaseResult::Completed(recording), CaseCv::Completed { table }) =
        (&outcome.result, &mut cv)
    {
        stability::add_running_stability(study, recording, table, case)?;
    }
    Ok(cv)
}

/// A run's outcome as a CV table (paper §3.1, Table 3).
pub fn outcome_cv(
    outcome: &CaseOutcome,
    settings: &homologation::Settings,
    case: &str,
) -> Result<CaseCv, StudiesError> {
    match &outcome.result {
        CaseResult::Completed(recording) => homologation::evaluate(recording, settings)
            .map(|table| CaseCv::Completed { table })
            .map_err(|source| StudiesError::Homologation {
                case: case.to_string(),
                source,
            }),
        CaseResult::Derailed(derailment) => Ok(CaseCv::Derailed {
            derailment: derailment.clone(),
        }),
    }
}

/// [`outcome_cv`] by the study's `homologation.method`: the simplified method's table, or
/// [`normal_method_table`].
pub fn method_outcome_cv(
    outcome: &CaseOutcome,
    study: &Study,
    settings: &homologation::Settings,
    case: &str,
) -> Result<CaseCv, StudiesError> {
    match (study.homologation.method, &outcome.result) {
        (crate::study::HomologationMethod::Normal, CaseResult::Completed(recording)) => {
            normal_method_table(recording, study, settings, case)
                .map(|table| CaseCv::Completed { table })
        }
        _ => outcome_cv(outcome, settings, case),
    }
}

/// EN 14363's normal method on a run of `study`: the force quantities of
/// [`homologation::normal`] (running safety and track loading, group safety, with Nadal's
/// check) followed by the ride quantities of the study's `homologation.quantities` from the
/// accelerations (the normal method measures ride as the simplified one), numbered on.
pub fn normal_method_table(
    recording: &crate::recording::Recording,
    study: &Study,
    settings: &homologation::Settings,
    case: &str,
) -> Result<homologation::CvTable, StudiesError> {
    let normal = settings::normal_settings(study, settings)?;
    let mut table =
        homologation::evaluate_normal(recording, &normal).map_err(|source| StudiesError::Normal {
            case: case.to_string(),
            source,
        })?;
    let mut ride = settings.clone();
    ride.quantities
        .retain(|q| q.group == homologation::Group::Ride);
    if !ride.quantities.is_empty() {
        let ride_table =
            homologation::evaluate(recording, &ride).map_err(|source| StudiesError::Homologation {
                case: case.to_string(),
                source,
            })?;
        let offset = table.rows.len();
        for mut row in ride_table.rows {
            row.i += offset;
            table.rows.push(row);
        }
    }
    Ok(table)
}

/// The [`Evaluation`] (eq. 15–18) of a case already reduced to its CVs; `x` is the design point
/// recorded in the evaluation, `study` the document that was run (its run.nca and speed
/// reference give NCA, V(NCA) and C).
pub fn evaluation_of(
    study: &Study,
    x: Vec<f64>,
    cv: &CaseCv,
    cost: RunCost,
    weights: &Weights,
    settings: &ObjectiveSettings,
    case: &str,
) -> Result<Evaluation, StudiesError> {
    evaluation_with_stability(study, x, cv, cost, weights, settings, None, case)
}

/// [`evaluation_of`] with the linear stability check made before the run
/// ([`stability::linear_stability_check`]), which joins the penalty (eq. 16).
#[allow(clippy::too_many_arguments)]
pub fn evaluation_with_stability(
    study: &Study,
    x: Vec<f64>,
    cv: &CaseCv,
    cost: RunCost,
    weights: &Weights,
    settings: &ObjectiveSettings,
    linear_stability: Option<objective::LinearStabilityCheck>,
    case: &str,
) -> Result<Evaluation, StudiesError> {
    let outcome = match cv {
        CaseCv::Completed { table } => RunOutcome::Completed(table.clone()),
        CaseCv::Derailed { derailment } => RunOutcome::Derailed {
            reason: format!(
                "{} (s = {} m, t = {} s)",
                derailment.reason, derailment.distance_m, derailment.time_s
            ),
        },
    };
    // V(NCA) of eq. 6 on the study's reference curve; an impossible speed reaches `score` as NaN
    // and is reported there with the NCA it was asked for.
    let speed_of_nca = |nca: f64| study.speed_for_nca(nca).unwrap_or(f64::NAN);
    objective::score_with_stability(
        x,
        outcome,
        study.run.nca,
        &speed_of_nca,
        weights,
        settings,
        cost,
        linear_stability,
    )
    .map_err(|source| StudiesError::Objective {
        case: case.to_string(),
        source,
    })
}
