//! The paper's optimisation (§5, eq. 19, Tables 7–8): GLODS ([`crate::glods`]) over a study's
//! design variables, each evaluation a vehicle run scored with the objective f of eq. (15)–(18)
//! (f = +∞ on derailment).
//!
//! - [`glods_config`]: the study's design variables (their bounds, Table 7) and `optimiser`
//!   section (budget, seed, search) as a [`GlodsConfig`]; everything the study does not carry
//!   keeps railopt's GLODS defaults ([`GlodsConfig::new`]).
//! - [`StudyObjective`]: the study's homologation and objective settings and its weights
//!   (`objective.weights` fixed, or eq. (11) from a reference run of the study's original
//!   design, made once when the objective is set up), and [`StudyObjective::evaluate`]: design
//!   point x → run ([`RunCase`]) → CV table (EN 14363, §3.1) → [`Evaluation`] (x, f, DP, NCA,
//!   speed, P, C, derailed, CV table, cost).
//! - [`Table8`]: the paper's Table 8 layout — initial design (the centre of the domain, the
//!   first point of the 2^n-centres search), optimal and original designs with their speed and
//!   f, and the active points (the local minimisers GLODS kept); with the study's linear
//!   stability requirement a row of each design's linear critical speed.
//!
//! With the study's `stability` section an evaluation first checks the linear critical speed
//! (EN 14363 §5.5.3, [`crate::stability::requirement`]) and then runs the design whatever the
//! verdict: an unstable design's exceedance enters P (eq. 16) like a violated CV limit, so f
//! stays finite and graded — how far from stable a design is — rather than +∞, and its CVs
//! are there for the engineer. Skipping the run would save its cost (≈ 5 s against ≈ 1 s for
//! the check) but leave no DP, so f could only be +∞, which tells GLODS nothing about the
//! neighbourhood and would discard most of the paper's domain (its original design, the centre
//! of the domain, is unstable at 12.1 m/s).
//!
//! A multi-scenario study (`scenarios`, [`crate::study::scenarios`]) has one
//! [`StudyObjective`] per scenario ([`ScenarioObjective`]: its own weights, from the reference
//! run on that scenario's track); an evaluation runs every scenario — one after the other, or
//! on `scenario_workers` threads (`railopt evaluate`; `railopt optimize` keeps 1, its GLODS
//! workers already fill the cores), with the same result — and combines them by
//! [`objective::scenarios::combine`] (DP weighted, P summed, C the largest).
//!
//! Decisions where the paper is silent: an evaluation that cannot be run or post-processed
//! (an error, not a derailment) is a failed evaluation for GLODS (NaN: logged, never merged);
//! the reference run for the weights and the evaluations of the initial and original designs
//! that GLODS did not make itself are not counted against the budget. The search strategy
//! `2n_centres` of the study is the paper's; its first batch holds the centre of the domain, so
//! Table 8's initial design costs no extra run.

use crate::glods::{ActivePoint, GlodsConfig, SearchStrategy};
use crate::homologation::Settings;
use crate::objective::{self, Evaluation, LinearStabilityCheck, ObjectiveSettings, Weights};
use crate::studies::{
    self, evaluation_with_comfort, evaluation_with_stability, homologation_settings, objective_settings,
    run_cv_with_comfort, study_weights, RunCase, StudiesError,
};
use crate::study::{self, Study};

/// Errors of setting up or running a study optimisation; each names the study field or the
/// design point concerned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyOptimizationError {
    #[error("{path}: {message}")]
    BadStudy { path: String, message: String },
    #[error("reference weights (eq. 11) from the original design: {source}")]
    ReferenceWeights { source: StudiesError },
    #[error("evaluation at x = {x:?}: {source}")]
    Evaluation { x: Vec<f64>, source: StudiesError },
}

fn search_of(search: study::SearchStrategy) -> SearchStrategy {
    match search {
        study::SearchStrategy::TwoNCentres => SearchStrategy::TwoNCentres,
        study::SearchStrategy::Random => SearchStrategy::Random,
        study::SearchStrategy::LatinHypercube => SearchStrategy::LatinHypercube,
        study::SearchStrategy::Halton => SearchStrategy::Halton,
        study::SearchStrategy::Sobol => SearchStrategy::Sobol,
    }
}

/// The GLODS configuration of a study: bounds of its design variables (SI units, in order),
/// `optimiser.budget`, `optimiser.seed`, `optimiser.search` and `optimiser.stop`; the other settings are
/// [`GlodsConfig::new`]'s.
pub fn glods_config(study: &Study) -> Result<GlodsConfig, StudyOptimizationError> {
    let errors = study::validate(study);
    if let Some(first) = errors.first() {
        return Err(StudyOptimizationError::BadStudy {
            path: first.path.clone(),
            message: first.message.clone(),
        });
    }
    let bounds = study.design_bounds().map_err(|e| match e {
        study::StudyError::Invalid { errors } if !errors.is_empty() => {
            StudyOptimizationError::BadStudy {
                path: errors[0].path.clone(),
                message: errors[0].message.clone(),
            }
        }
        other => StudyOptimizationError::BadStudy {
            path: "design_variables".into(),
            message: other.to_string(),
        },
    })?;
    let (lower, upper): (Vec<f64>, Vec<f64>) = bounds.into_iter().unzip();
    let mut config = GlodsConfig::new(lower, upper);
    config.budget = study.optimiser.budget as usize;
    config.seed = study.optimiser.seed;
    config.search = search_of(study.optimiser.search);
    config.stop = match study.optimiser.stop {
        study::OptimiserStop::Budget => crate::glods::StopRule::Budget,
        study::OptimiserStop::Converged => crate::glods::StopRule::Converged,
    };
    config
        .validate()
        .map_err(|e| StudyOptimizationError::BadStudy {
            path: "optimiser".into(),
            message: e.to_string(),
        })?;
    Ok(config)
}

fn bad_study(error: StudiesError) -> StudyOptimizationError {
    match error {
        StudiesError::BadStudy { path, message } => {
            StudyOptimizationError::BadStudy { path, message }
        }
        other => StudyOptimizationError::BadStudy {
            path: "study".into(),
            message: other.to_string(),
        },
    }
}

/// What every objective of a study reads: its post-processing and objective settings, and its
/// scenarios' single-track studies (None for a study of one track).
fn objective_parts(
    study: &Study,
) -> Result<(Settings, ObjectiveSettings, Option<Vec<study::scenarios::ScenarioCase>>), StudyOptimizationError> {
    let homologation = homologation_settings(study).map_err(bad_study)?;
    let objective = objective_settings(study).map_err(bad_study)?;
    let cases = study.scenario_cases().map_err(|error| StudyOptimizationError::BadStudy {
        path: "scenarios".into(),
        message: error.to_string(),
    })?;
    Ok((homologation, objective, cases))
}

/// f(x) of a study: the settings of the post-processing and of the objective, and the weights.
#[derive(Debug, Clone)]
pub struct StudyObjective {
    pub study: Study,
    pub homologation: Settings,
    pub objective: ObjectiveSettings,
    pub weights: Weights,
    /// The reference run of the original design when the weights came from it (eq. 11).
    pub reference: Option<studies::ReferenceWeightsResult>,
    /// A multi-scenario study (`scenarios`): the objective of each scenario, in the study's
    /// order, each with its own weights and reference run; empty for a single-scenario study.
    pub scenarios: Vec<ScenarioObjective>,
    /// Threads one evaluation runs its scenarios on (1 = one after the other; 0 = one per
    /// core). The result does not depend on it: each scenario is its own run and the
    /// combination takes them in the study's order.
    pub scenario_workers: usize,
}

/// One scenario of a multi-scenario study's objective.
#[derive(Debug, Clone)]
pub struct ScenarioObjective {
    /// The scenario's name in the study.
    pub name: String,
    /// w_s of DP (`objective::scenarios`).
    pub weight: f64,
    /// The objective of the study on this scenario alone.
    pub objective: StudyObjective,
}

impl StudyObjective {
    /// Reads the study's settings; with `objective.weights = {kind: reference_design}` runs the
    /// original design first and takes eq. (11)'s weights from its CV table.
    pub fn new(
        study: &Study,
        runner: &dyn RunCase,
    ) -> Result<StudyObjective, StudyOptimizationError> {
        let (homologation, objective, cases) = objective_parts(study)?;
        if let Some(cases) = cases {
            // Each scenario its own objective: its weights (fixed, or eq. 11 from the original
            // design's run on that scenario's track).
            let mut scenarios = Vec::with_capacity(cases.len());
            for case in cases {
                scenarios.push(ScenarioObjective {
                    objective: StudyObjective::new(&case.study, runner)?,
                    name: case.name,
                    weight: case.weight,
                });
            }
            let weights = scenarios[0].objective.weights.clone();
            return Ok(StudyObjective {
                study: study.clone(),
                homologation,
                objective,
                weights,
                reference: None,
                scenarios,
                scenario_workers: 1,
            });
        }
        let (weights, reference) = match study_weights(study).map_err(bad_study)? {
            Some(weights) => (weights, None),
            None => {
                let result = studies::reference_weights(study, None, runner)
                    .map_err(|source| StudyOptimizationError::ReferenceWeights { source })?;
                (result.weights.clone(), Some(result))
            }
        };
        Ok(StudyObjective {
            study: study.clone(),
            homologation,
            objective,
            weights,
            reference,
            scenarios: Vec::new(),
            scenario_workers: 1,
        })
    }

    /// One evaluation: the study with x applied, run, post-processed and scored (eq. 15–18).
    pub fn evaluate(
        &self,
        x: &[f64],
        runner: &dyn RunCase,
    ) -> Result<Evaluation, StudyOptimizationError> {
        if !self.scenarios.is_empty() {
            return self.evaluate_scenarios(x, runner);
        }
        let failed = |source: StudiesError| StudyOptimizationError::Evaluation {
            x: x.to_vec(),
            source,
        };
        let case = self.study.with_design_point(x).map_err(|source| {
            failed(StudiesError::Study {
                context: "design point".into(),
                source,
            })
        })?;
        let name = format!("x = {x:?}");
        // The study's linear stability requirement first (cheap beside the run); the run is
        // made whatever its verdict, so an unstable design keeps its CVs and a finite f.
        let linear = studies::stability::linear_stability_check(&case, &name).map_err(failed)?;
        let (cv, cost, comfort) = run_cv_with_comfort(runner, &case, &name).map_err(failed)?;
        let evaluation = evaluation_with_stability(
            &case,
            x.to_vec(),
            &cv,
            cost,
            &self.weights,
            &self.objective,
            linear,
            &name,
        )
        .map_err(failed)?;
        // the run's comfort figures, and w · N_MV / N_MV,ref in f when the study weights comfort
        evaluation_with_comfort(&case, evaluation, comfort, &self.weights, &name).map_err(failed)
    }
}

/// The weights every objective of a study uses: the study's own and, for a multi-scenario
/// study, each scenario's in the study's order. Taken from one [`StudyObjective`] (after its
/// reference runs) and handed to [`StudyObjective::with_weights`], it lets another process —
/// a Python task on a cluster node — evaluate with the same weights without the reference runs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectiveWeights {
    pub weights: Weights,
    /// One entry per scenario (`scenarios`), empty for a single-scenario study.
    #[serde(default)]
    pub scenarios: Vec<Weights>,
}

impl StudyObjective {
    /// The weights of this objective and of its scenarios (see [`ObjectiveWeights`]).
    pub fn objective_weights(&self) -> ObjectiveWeights {
        ObjectiveWeights {
            weights: self.weights.clone(),
            scenarios: self.scenarios.iter().map(|s| s.objective.weights.clone()).collect(),
        }
    }

    /// The study's objective with the given weights: no reference run is made, and every
    /// evaluation equals that of the objective the weights came from, bit for bit.
    pub fn with_weights(
        study: &Study,
        weights: &ObjectiveWeights,
    ) -> Result<StudyObjective, StudyOptimizationError> {
        let (homologation, objective, cases) = objective_parts(study)?;
        let cases = cases.unwrap_or_default();
        if cases.len() != weights.scenarios.len() {
            return Err(StudyOptimizationError::BadStudy {
                path: "weights.scenarios".into(),
                message: format!(
                    "has {} entries, but the study has {} scenarios",
                    weights.scenarios.len(),
                    cases.len()
                ),
            });
        }
        let mut scenarios = Vec::with_capacity(cases.len());
        for (case, scenario_weights) in cases.into_iter().zip(&weights.scenarios) {
            let single = ObjectiveWeights {
                weights: scenario_weights.clone(),
                scenarios: Vec::new(),
            };
            scenarios.push(ScenarioObjective {
                objective: StudyObjective::with_weights(&case.study, &single)?,
                name: case.name,
                weight: case.weight,
            });
        }
        Ok(StudyObjective {
            study: study.clone(),
            homologation,
            objective,
            weights: weights.weights.clone(),
            reference: None,
            scenarios,
            scenario_workers: 1,
        })
    }
}

/// One line of an optimisation's evaluation log (`railopt optimize --out`, the Python
/// package's cluster runs): the [`Evaluation`] with its GLODS `id`, or for an evaluation that
/// could not be made `{id, x, f: "nan", error}`.
pub fn evaluation_log_line(id: u64, x: &[f64], outcome: Result<&Evaluation, &str>) -> serde_json::Value {
    match outcome {
        Ok(evaluation) => {
            let mut value = serde_json::to_value(evaluation).unwrap_or_default();
            if let Some(object) = value.as_object_mut() {
                object.insert("id".into(), serde_json::json!(id));
            }
            value
        }
        Err(message) => serde_json::json!({ "id": id, "x": x, "f": "nan", "error": message }),
    }
}

/// One design variable as a user sees it (the page's design table, a results file).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DesignVariableView {
    /// `NCA` or Table 7's symbol, e.g. `k_PS,long`.
    pub label: String,
    /// SI unit of the value (`m/s²`, `N/m`, `N·s/m`).
    pub unit: &'static str,
    pub lower: f64,
    pub upper: f64,
    /// The value in the study as it stands (the original design).
    pub original: f64,
}

/// What an optimisation of a study works on: its design variables, the original design x⁰
/// (the reference run of eq. 11 when the weights are not fixed), the GLODS configuration and
/// the fixed weights when the study carries them. The `design` of the page's results record.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StudyDesign {
    pub variables: Vec<DesignVariableView>,
    pub original_x: Vec<f64>,
    /// The index of the NCA variable in x, if the study optimises the speed.
    pub nca_index: Option<usize>,
    pub glods_config: GlodsConfig,
    /// The study's fixed weights (`objective.weights`), or None when they come from the
    /// reference run.
    pub weights: Option<Weights>,
}

impl StudyDesign {
    pub fn of(study: &Study) -> Result<StudyDesign, StudyOptimizationError> {
        let config = glods_config(study)?;
        let original_x = crate::simulate::current_design_point(study);
        let variables = study
            .design_variables
            .iter()
            .zip(config.lower.iter().zip(&config.upper))
            .zip(&original_x)
            .map(|((variable, (&lower, &upper)), &original)| {
                let (label, unit) = variable_label(variable);
                DesignVariableView { label, unit, lower, upper, original }
            })
            .collect();
        let nca_index = study
            .design_variables
            .iter()
            .position(|v| v.kind == study::DesignVariableKind::Nca);
        let weights = study_weights(study).map_err(bad_study)?;
        Ok(StudyDesign { variables, original_x, nca_index, glods_config: config, weights })
    }
}

/// Table 7's symbol and the SI unit of a design variable: group "ps_long" → "k_PS,long".
fn variable_label(variable: &study::DesignVariable) -> (String, &'static str) {
    match variable.kind {
        study::DesignVariableKind::Nca => ("NCA".to_string(), "m/s²"),
        study::DesignVariableKind::Suspension => {
            let group = variable.group.map(|g| g.as_str()).unwrap_or("?");
            let (level, direction) = group.split_once('_').unwrap_or((group, ""));
            let symbol = if direction.is_empty() {
                level.to_uppercase()
            } else {
                format!("{},{direction}", level.to_uppercase())
            };
            match variable.property {
                Some(study::SuspensionProperty::C) => (format!("c_{symbol}"), "N·s/m"),
                _ => (format!("k_{symbol}"), "N/m"),
            }
        }
    }
}

impl StudyObjective {
    /// A multi-scenario evaluation: x on every scenario (on up to `scenario_workers`
    /// threads), combined by [`objective::scenarios::combine`] in the study's order. The
    /// first failed scenario fails the evaluation, its error naming the scenario.
    fn evaluate_scenarios(
        &self,
        x: &[f64],
        runner: &dyn RunCase,
    ) -> Result<Evaluation, StudyOptimizationError> {
        let results = studies::run_parallel(&self.scenarios, self.scenario_workers, &|scenario| {
            scenario.objective.evaluate(x, runner)
        });
        let mut parts = Vec::with_capacity(results.len());
        for (scenario, result) in self.scenarios.iter().zip(results) {
            let evaluation = result.map_err(|error| match error {
                StudyOptimizationError::Evaluation { x, source } => {
                    StudyOptimizationError::Evaluation {
                        x,
                        source: StudiesError::BadStudy {
                            path: format!("scenario {}", scenario.name),
                            message: source.to_string(),
                        },
                    }
                }
                other => other,
            })?;
            parts.push(objective::scenarios::ScenarioEvaluation {
                name: scenario.name.clone(),
                weight: scenario.weight,
                evaluation,
            });
        }
        objective::scenarios::combine(parts, &self.objective).ok_or_else(|| {
            StudyOptimizationError::BadStudy {
                path: "scenarios".into(),
                message: "the scenarios' evaluations do not share x and NCA".into(),
            }
        })
    }
}

/// One design of Table 8: x in the design variables' units, speed V(NCA) and f.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DesignRow {
    pub x: Vec<f64>,
    /// V(NCA), m/s (eq. 6).
    pub speed: f64,
    #[serde(with = "crate::json_f64::non_finite")]
    pub f: f64,
    /// The evaluation's id in the GLODS log, None when it was evaluated outside the budget.
    pub evaluation: Option<u64>,
    /// The linear stability check of the evaluation, when the study asks for it (the
    /// critical-speed row of the table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_stability: Option<LinearStabilityCheck>,
}

impl DesignRow {
    pub fn of(evaluation: &Evaluation, id: Option<u64>) -> DesignRow {
        DesignRow {
            x: evaluation.x.clone(),
            speed: evaluation.speed,
            f: evaluation.f,
            evaluation: id,
            linear_stability: evaluation.linear_stability.clone(),
        }
    }

    /// The row of design x with value f, its speed V(NCA) from the study (the NCA variable of
    /// x, or run.nca when the study has none; NaN when no speed results).
    pub fn at(study: &Study, x: &[f64], f: f64, id: Option<u64>) -> DesignRow {
        let nca_index = study
            .design_variables
            .iter()
            .position(|v| v.kind == study::DesignVariableKind::Nca);
        let nca = nca_index
            .and_then(|i| x.get(i).copied())
            .unwrap_or(study.run.nca);
        DesignRow {
            x: x.to_vec(),
            speed: study.speed_for_nca(nca).unwrap_or(f64::NAN),
            f,
            evaluation: id,
            linear_stability: None,
        }
    }
}

/// The paper's Table 8: initial, optimal and original designs, and the active points.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Table8 {
    /// Labels of the design variables (`k_ps_long`, …, `nca`).
    pub variables: Vec<String>,
    pub initial: DesignRow,
    pub optimal: Option<DesignRow>,
    pub original: DesignRow,
    /// The local minimisers found (GLODS' active points), best first, with their speed.
    pub active: Vec<DesignRow>,
}

/// The centre of the study's domain (Table 8's initial design).
pub fn domain_centre(config: &GlodsConfig) -> Vec<f64> {
    config.to_physical(&vec![0.5; config.dimension()])
}

impl Table8 {
    /// Active points with their speed V(NCA) from the study (NaN when the study has no NCA
    /// variable and its speed reference gives none).
    pub fn active_rows(study: &Study, active: &[ActivePoint]) -> Vec<DesignRow> {
        active
            .iter()
            .map(|a| DesignRow::at(study, &a.x, a.f, Some(a.evaluation)))
            .collect()
    }

    /// The table as text: one column per design, one row per variable, then speed and f.
    pub fn to_text(&self) -> String {
        let mut columns: Vec<(String, &DesignRow)> = vec![("Initial".into(), &self.initial)];
        if let Some(optimal) = &self.optimal {
            columns.push(("Optimal".into(), optimal));
        }
        columns.push(("Original".into(), &self.original));
        for (k, row) in self.active.iter().enumerate() {
            columns.push((format!("Active {}", k + 1), row));
        }
        let mut out =
            String::from("Table 8 layout (paper §5.3): designs, operating speed and objective\n");
        out.push_str(&format!("{:<12}", "variable"));
        for (name, _) in &columns {
            out.push_str(&format!("{name:>14}"));
        }
        out.push('\n');
        for (i, label) in self.variables.iter().enumerate() {
            out.push_str(&format!("{label:<12}"));
            for (_, row) in &columns {
                let value = row.x.get(i).map_or("-".to_string(), |v| {
                    if v.abs() >= 1e4 {
                        format!("{v:.4e}")
                    } else {
                        format!("{v:.4}")
                    }
                });
                out.push_str(&format!("{value:>14}"));
            }
            out.push('\n');
        }
        out.push_str(&format!("{:<12}", "speed m/s"));
        for (_, row) in &columns {
            out.push_str(&format!("{:>14.3}", row.speed));
        }
        out.push('\n');
        if columns.iter().any(|(_, row)| row.linear_stability.is_some()) {
            out.push_str(&format!("{:<12}", "V_cr m/s"));
            for (_, row) in &columns {
                out.push_str(&format!(
                    "{:>14}",
                    row.linear_stability
                        .as_ref()
                        .map_or("-".to_string(), critical_speed_text)
                ));
            }
            out.push('\n');
        }
        out.push_str(&format!("{:<12}", "f"));
        for (_, row) in &columns {
            out.push_str(&format!(
                "{:>14}",
                if row.f.is_finite() {
                    format!("{:.4}", row.f)
                } else {
                    "inf".into()
                }
            ));
        }
        out.push('\n');
        out
    }
}

/// The critical-speed cell of Table 8: "12.09" below the required speed, "<=5.00" unstable at
/// the lowest speed analysed, ">40.57" stable up to the required speed.
pub fn critical_speed_text(check: &LinearStabilityCheck) -> String {
    match check.critical_speed_mps {
        None => format!(">{:.2}", check.required_speed_mps),
        Some(v) if check.unstable_at_lowest_speed => format!("<={v:.2}"),
        Some(v) => format!("{v:.2}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::default_study;

    /// Table 7: three stiffnesses in 0.1…1.9 MN/m and the NCA in 0…1 m/s²; the study's
    /// optimiser section (paper §5.3: 431 evaluations, 2^n-centres search).
    #[test]
    fn default_study_configures_glods_with_table_7() {
        let config = glods_config(&default_study()).expect("valid");
        assert_eq!(config.lower, vec![0.1e6, 0.1e6, 0.1e6, 0.0], "lower bounds");
        assert_eq!(config.upper, vec![1.9e6, 1.9e6, 1.9e6, 1.0], "upper bounds");
        assert_eq!(config.budget, 431);
        assert_eq!(config.search, SearchStrategy::TwoNCentres);
        // The centre of the domain is the paper's original design (1 MN/m, NCA 0.5, Table 8).
        assert_eq!(domain_centre(&config), vec![1e6, 1e6, 1e6, 0.5]);
    }

    #[test]
    fn invalid_bounds_are_refused_with_their_path() {
        let mut study = default_study();
        study.design_variables[1].upper = Some(0.05e6);
        let error = glods_config(&study).expect_err("upper below lower");
        assert!(
            error.to_string().starts_with("design_variables[1]"),
            "{error}"
        );
    }

    // The stability requirement in an evaluation, the paper's original design on one T1
    // section (250 m): the run and its CVs are the same bits with and without the study's
    // `stability` section; with it the linear check finds the 12.09 m/s critical speed (far
    // below 1.1 × 36.88 m/s), the CV table gets its six running-stability rows (ÿ+ of W1, W4;
    // ΣY of the four wheelsets), and P becomes eq. (16)'s sum plus both exceedances, squared.
    #[test]
    fn an_unstable_design_is_penalised_and_keeps_its_run() {
        let mut study = default_study();
        study.track.repeats = 1;
        let no_files = |name: &str| Err(format!("no file {name}"));
        let runner = studies::SimulatedRun::new(&no_files);
        let x = [1e6, 1e6, 1e6, 0.5];
        let plain = StudyObjective::new(&study, &runner).expect("objective").evaluate(&x, &runner).expect("evaluation");
        study.stability = Some(study::StabilityRequirement { require_linear_critical_speed: true, speed_margin: 0.10, running_stability_criteria: true });
        let checked = StudyObjective::new(&study, &runner).expect("objective").evaluate(&x, &runner).expect("evaluation");
        assert!(plain.linear_stability.is_none() && plain.cv_table.as_ref().unwrap().stability.is_none());
        let check = checked.linear_stability.as_ref().expect("the linear check");
        let critical = check.critical_speed_mps.expect("a critical speed");
        assert!(!check.stable && (critical - 12.09).abs() <= 0.1, "{check:?}");
        assert!(check.mode.as_ref().is_some_and(|m| m.name.starts_with("carbody")), "{check:?}");
        let (plain_table, table) = (plain.cv_table.as_ref().unwrap(), checked.cv_table.as_ref().unwrap());
        assert_eq!(plain_table.rows, table.rows, "the run's CVs changed");
        assert_eq!(plain.dp.to_bits(), checked.dp.to_bits());
        let criteria = table.stability.as_ref().expect("running-stability rows");
        assert_eq!(criteria.channels.len(), 6, "{criteria:?}");
        let criteria_excess: f64 = criteria.channels.iter().map(|c| (c.ratio - 1.0).max(0.0)).sum();
        let expected = (plain.penalty.sqrt() + criteria_excess + check.exceedance).powi(2);
        assert!((checked.penalty - expected).abs() <= 1e-9 * expected, "P {} vs {expected}", checked.penalty);
        let expected_f = plain.f + (checked.penalty - plain.penalty) * checked.penalty_weight;
        assert!((checked.f - expected_f).abs() <= 1e-9 * expected_f.abs(), "f {} vs {expected_f}", checked.f);
        assert!(checked.f > plain.f);
        // Table 8's row carries the check and prints the critical-speed line
        let row = DesignRow::of(&checked, Some(0));
        let table8 = Table8 { variables: vec!["a".into(), "b".into(), "c".into(), "nca".into()], initial: row.clone(), optimal: None, original: DesignRow::of(&plain, None), active: vec![] };
        let text = table8.to_text();
        assert!(text.contains("V_cr m/s") && text.contains(&format!("{critical:.2}")), "{text}");
        let without = Table8 { initial: DesignRow::of(&plain, Some(0)), ..table8 };
        assert!(!without.to_text().contains("V_cr"));
    }

    // Ride comfort in a study evaluation, the paper's original design on one T1 section with
    // reference_design weights: the evaluation carries the run's N_MV and Wz; without
    // objective.comfort_weight f is the same bits and there is no term and no N_MV,ref; with
    // w = 0.2 the reference run's N_MV is N_MV,ref, and at the original design (the reference
    // itself) the term is exactly w.
    #[test]
    fn a_study_evaluation_carries_the_runs_comfort_and_weights_it_into_f_only_when_asked() {
        let mut study = default_study();
        study.track.repeats = 1;
        // the whole 6.8 s run is assessed (one 5 s window)
        study.homologation.exclude_settling_tangent = false;
        study.objective.weights = study::Weights::ReferenceDesign;
        let no_files = |name: &str| Err(format!("no file {name}"));
        let runner = studies::SimulatedRun::new(&no_files);
        let x = [1e6, 1e6, 1e6, 0.5];
        let plain_objective = StudyObjective::new(&study, &runner).expect("objective");
        assert_eq!(plain_objective.weights.reference_n_mv, None);
        let plain = plain_objective.evaluate(&x, &runner).expect("evaluation");
        let comfort = plain.comfort.as_ref().expect("the run's comfort");
        let names: Vec<&str> = comfort.points.iter().map(|p| p.point.as_str()).collect();
        assert_eq!(names, ["carbody_front", "carbody_rear"]);
        assert!(comfort.max_n_mv > 0.0 && comfort.points.iter().all(|p| p.n_mv <= comfort.max_n_mv));
        assert!(comfort.points.iter().all(|p| p.axes.len() == 3 && p.axes.iter().all(|a| a.wz > 0.0)), "{comfort:?}");
        assert_eq!(plain.comfort_term, None);

        study.objective.comfort_weight = Some(0.2);
        let weighted_objective = StudyObjective::new(&study, &runner).expect("objective");
        let reference = weighted_objective.weights.reference_n_mv.expect("N_MV,ref");
        assert_eq!(reference.to_bits(), comfort.max_n_mv.to_bits(), "the reference run is the original design");
        let weighted = weighted_objective.evaluate(&x, &runner).expect("evaluation");
        assert_eq!(weighted.comfort, plain.comfort);
        assert_eq!(weighted.comfort_term, Some(0.2));
        assert_eq!(weighted.f.to_bits(), (plain.f + 0.2).to_bits());
        assert_eq!((weighted.dp.to_bits(), weighted.penalty.to_bits()), (plain.dp.to_bits(), plain.penalty.to_bits()));
    }
}
