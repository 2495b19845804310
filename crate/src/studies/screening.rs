//! Scenario screening (paper §4.1, Table 4, Figures 11 and 12): the vehicle runs on each of the
//! tracks T1–T6 at NCA = 0.5 m/s², and every CV is shown as a percentage of its limit, tangent
//! and curve side by side, running safety (i = 1..6, Figure 11) and ride (i = 7..16, Figure 12).
//!
//! Each scenario case is the given study (vehicle, contact, run and homologation settings,
//! and its `track.repeats`) with the track sections and irregularities of scenario Tn
//! ([`crate::study::scenario_study`]), the speed reference on the scenario's curve and
//! `run.nca = 0.5`. The paper runs each scenario once over 250 m; the number of repetitions is
//! the study's, so the same study runs the screening on the paper's single section
//! (`repeats: 1`) or on the 8-section optimisation track. A derailed scenario is reported as
//! such, without percentages.

use super::{effective_workers, run_cases, CaseCv, CaseRun, RunCase, StudiesError, StudyCase};
use crate::homologation::Group;
use crate::objective::RunCost;
use crate::study::{scenario_study, Study, StudyError, SCENARIOS};
use std::fmt::Write as _;

/// NCA of every screening run, m/s² (§4.1).
pub const SCREENING_NCA: f64 = 0.5;

/// One quantity's CV as a percentage of its limit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuantityPercent {
    pub i: usize,
    pub name: String,
    pub group: Group,
    /// 100 · CV_i1 / CVlim_i1.
    #[serde(with = "crate::json_f64::non_finite")]
    pub tangent_percent: f64,
    /// 100 · CV_i2 / CVlim_i2.
    #[serde(with = "crate::json_f64::non_finite")]
    pub curve_percent: f64,
}

/// One scenario's run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScenarioResult {
    /// T1 … T6.
    pub name: String,
    pub description: String,
    /// V(NCA = 0.5) on the scenario's curve (eq. 6), m/s.
    pub speed_mps: f64,
    /// Percentages, empty when the run derailed.
    pub percent: Vec<QuantityPercent>,
    pub cv: CaseCv,
    pub cost: RunCost,
}

/// The screening of Figures 11 and 12.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScreeningResult {
    pub nca: f64,
    pub repeats: u32,
    pub workers: usize,
    pub scenarios: Vec<ScenarioResult>,
}

/// The case of scenario `name` (T1..T6, case-insensitive) built on `study`.
pub fn scenario_case(study: &Study, name: &str) -> Result<Study, StudiesError> {
    let scenario = scenario_study(name).map_err(|error| match error {
        StudyError::UnknownScenario { name } => StudiesError::UnknownScenario { name },
        other => StudiesError::Study {
            context: format!("scenario {name}"),
            source: other,
        },
    })?;
    let mut case = study.clone();
    let key = name.trim().to_ascii_uppercase();
    case.name = format!("{} / scenario {key}", study.name);
    case.track.sections = scenario.track.sections;
    case.track.irregularities = scenario.track.irregularities;
    case.run.speed_reference = scenario.run.speed_reference;
    case.run.nca = SCREENING_NCA;
    Ok(case)
}

/// The screening's cases: one per scenario, in the order asked (all six of Table 4 when
/// `scenarios` is None), each with its V(NCA = 0.5) on the scenario's curve.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreeningPlan {
    /// Case k is scenario `cases[k].name` (T1 … T6).
    pub cases: Vec<StudyCase>,
    /// V(NCA = 0.5) of case k, m/s (eq. 6).
    pub speeds_mps: Vec<f64>,
    /// The study's `track.repeats`.
    pub repeats: u32,
}

/// The cases of the screening (no run yet).
pub fn screening_plan(
    study: &Study,
    scenarios: Option<&[String]>,
) -> Result<ScreeningPlan, StudiesError> {
    let names: Vec<String> = match scenarios {
        Some([]) => return Err(StudiesError::NoScenarios),
        Some(list) => list.iter().map(|n| n.trim().to_ascii_uppercase()).collect(),
        None => SCENARIOS.iter().map(|(n, _)| n.to_string()).collect(),
    };
    let mut cases = Vec::with_capacity(names.len());
    let mut speeds_mps = Vec::with_capacity(names.len());
    for name in &names {
        let case = scenario_case(study, name)?;
        let speed = case
            .speed_for_nca(SCREENING_NCA)
            .map_err(|source| StudiesError::Study {
                context: format!("scenario {name}: speed"),
                source,
            })?;
        cases.push(StudyCase {
            name: name.clone(),
            study: case,
        });
        speeds_mps.push(speed);
    }
    Ok(ScreeningPlan {
        cases,
        speeds_mps,
        repeats: study.track.repeats,
    })
}

/// Figures 11 and 12 from the runs of the plan's cases (`runs[k]` of case k; the first failed
/// case, in plan order, is the error); `workers` is what ran them (0 = one per core).
pub fn screening_result(
    plan: &ScreeningPlan,
    runs: Vec<Result<CaseRun, StudiesError>>,
    workers: usize,
) -> Result<ScreeningResult, StudiesError> {
    if runs.len() != plan.cases.len() {
        return Err(StudiesError::MissingRuns {
            expected: plan.cases.len(),
            found: runs.len(),
        });
    }
    let mut out = Vec::with_capacity(plan.cases.len());
    for ((case, speed), result) in plan.cases.iter().zip(&plan.speeds_mps).zip(runs) {
        let name = &case.name;
        let (cv, cost) = result?;
        let percent = cv
            .table()
            .map(|table| {
                table
                    .rows
                    .iter()
                    .map(|row| QuantityPercent {
                        i: row.i,
                        name: row.quantity.name.clone(),
                        group: row.quantity.group,
                        tangent_percent: 100.0 * row.tangent.ratio,
                        curve_percent: 100.0 * row.curve.ratio,
                    })
                    .collect()
            })
            .unwrap_or_default();
        let description = SCENARIOS
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, d)| d.to_string())
            .unwrap_or_default();
        out.push(ScenarioResult {
            name: name.clone(),
            description,
            speed_mps: *speed,
            percent,
            cv,
            cost,
        });
    }
    Ok(ScreeningResult {
        nca: SCREENING_NCA,
        repeats: plan.repeats,
        workers: effective_workers(workers).min(plan.cases.len().max(1)),
        scenarios: out,
    })
}

/// Runs the scenarios (all six of Table 4 when `scenarios` is None) with `workers` threads:
/// [`screening_plan`], [`run_cases`], [`screening_result`].
pub fn screening(
    study: &Study,
    scenarios: Option<&[String]>,
    runner: &dyn RunCase,
    workers: usize,
) -> Result<ScreeningResult, StudiesError> {
    let plan = screening_plan(study, scenarios)?;
    let runs = run_cases(&plan.cases, runner, workers);
    screening_result(&plan, runs, workers)
}

impl ScreeningResult {
    /// Figures 11 and 12 as text: one block per zone, a row per quantity, a column per scenario.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "Scenario screening (paper §4.1, Figures 11-12): CV as % of the limit, NCA {} m/s², track section x {}", self.nca, self.repeats);
        for scenario in &self.scenarios {
            let _ = write!(
                out,
                "  {}: {} (V = {:.2} m/s)",
                scenario.name, scenario.description, scenario.speed_mps
            );
            if let CaseCv::Derailed { derailment } = &scenario.cv {
                let _ = write!(
                    out,
                    "  DERAILED at s = {:.1} m, t = {:.2} s: {}",
                    derailment.distance_m, derailment.time_s, derailment.reason
                );
            }
            out.push('\n');
        }
        let rows: Vec<(usize, String, Group)> = self
            .scenarios
            .iter()
            .find(|s| !s.percent.is_empty())
            .map(|s| {
                s.percent
                    .iter()
                    .map(|p| (p.i, p.name.clone(), p.group))
                    .collect()
            })
            .unwrap_or_default();
        for (zone, pick) in [("tangent (j=1)", 0usize), ("curve (j=2)", 1)] {
            let _ = write!(out, "\n{zone}\n{:>2}  {:<8} {:<6}", "i", "CV", "group");
            for scenario in &self.scenarios {
                let _ = write!(out, " {:>7}", scenario.name);
            }
            out.push('\n');
            for (index, (i, name, group)) in rows.iter().enumerate() {
                let name_width = name
                    .chars()
                    .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
                    .count();
                let _ = write!(
                    out,
                    "{i:>2}  {name}{} {:<6}",
                    " ".repeat(8usize.saturating_sub(name_width)),
                    if *group == Group::Safety {
                        "safety"
                    } else {
                        "ride"
                    }
                );
                for scenario in &self.scenarios {
                    match scenario.percent.get(index) {
                        Some(p) => {
                            let value = if pick == 0 {
                                p.tangent_percent
                            } else {
                                p.curve_percent
                            };
                            let _ = write!(out, " {value:>6.1}%");
                        }
                        None => {
                            let _ = write!(out, " {:>7}", "derail");
                        }
                    }
                }
                out.push('\n');
            }
        }
        out
    }
}
