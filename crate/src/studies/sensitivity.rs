//! Sensitivity of DP to the potential design variables (paper §4.4, Table 6, eq. 12,
//! Figures 18 and 19).
//!
//! The 13 potential variables of Table 6, in its order: k of ps_long, ps_lat, ps_vert, c of
//! ps_long, ps_lat, ps_vert, k of ss_long, ss_lat, ss_vert, c of ss_long, ss_lat, ss_vert
//! (k = 7 is k_SS,long as the paper's example says), and NCA. Suspension bounds are χ·v0 and
//! (2 − χ)·v0 around the group's value v0 in the study (CONTRACTS.md: the paper's printed
//! (1 − χ) would put the upper bound below v0), NCA within [0, 1] m/s². With the
//! non-dimensional x_k = (v_k − v_k^lower)/(v_k^upper − v_k^lower) of eq. (12), x = 0.5 is the
//! original v0 for every suspension variable and NCA 0.5 m/s² (Table 6's original).
//!
//! Each variable in turn takes x = 0.40, 0.45, 0.50, 0.55, 0.60 with all others at x = 0.5;
//! the point with every variable at 0.5 (the original design at NCA 0.5) is the same for all
//! 13 and runs once (13 × 4 + 1 = 53 runs for the paper's five values). ΔDP(x_k) is the
//! largest minus the smallest DP of the variable's five runs, reported as a percentage of the
//! highest DP observed in all runs (Figure 19); the ranking sorts by ΔDP, largest first, ties
//! in Table 6 order. A derailed run has DP = +∞ (eq. 18): its variable's ΔDP is +∞ and ranks
//! first, and the highest-DP reference is taken over the finite DPs.
//!
//! The weights of DP are the study's fixed weights, or with `objective.weights =
//! {kind: reference_design}` those of eq. (11) from a run of the study as given (reused when it
//! is the same document as one of the sensitivity runs).

use super::weights::{reference_table, weights_of_table};
use super::{
    effective_workers, evaluation_of, homologation_settings, objective_settings, run_cases,
    study_weights, CaseRun, RunCase, StudiesError, StudyCase,
};
use crate::objective::{Evaluation, Weights};
use crate::study::{
    DesignVariable, DesignVariableKind, Study, SuspensionGroup, SuspensionProperty,
};
use std::fmt::Write as _;

/// x of every run (§4.4).
pub const SENSITIVITY_VALUES: [f64; 5] = [0.40, 0.45, 0.50, 0.55, 0.60];

/// Paper §4.4: χ = 0.1.
pub const PAPER_CHI: f64 = 0.1;

/// The 13 potential design variables of Table 6 with bounds from χ (NCA in [0, 1]).
pub fn table6_variables(study: &Study, chi: f64) -> Result<Vec<DesignVariable>, StudiesError> {
    if !(chi.is_finite() && chi > 0.0 && chi < 1.0) {
        return Err(StudiesError::BadChi { chi });
    }
    let mut variables = Vec::with_capacity(13);
    for groups in [
        [
            SuspensionGroup::PsLong,
            SuspensionGroup::PsLat,
            SuspensionGroup::PsVert,
        ],
        [
            SuspensionGroup::SsLong,
            SuspensionGroup::SsLat,
            SuspensionGroup::SsVert,
        ],
    ] {
        for property in [SuspensionProperty::K, SuspensionProperty::C] {
            for group in groups {
                let variable = DesignVariable {
                    kind: DesignVariableKind::Suspension,
                    group: Some(group),
                    property: Some(property),
                    lower: None,
                    upper: None,
                    chi: Some(chi),
                };
                match variable.original_value(study) {
                    Some(v0) if v0.is_finite() && v0 > 0.0 => {}
                    Some(v0) => return Err(StudiesError::BadStudy { path: format!("vehicle.spring_dampers (group {})", group.as_str()), message: format!("{} = {v0}: Table 6 bounds χ·v0 … (2 − χ)·v0 need a value > 0", variable.label()) }),
                    None => {
                        return Err(StudiesError::BadStudy {
                            path: format!("vehicle.spring_dampers (group {})", group.as_str()),
                            message: format!("{}: the group has no elements or its elements differ, so it has no single original value", variable.label()),
                        })
                    }
                }
                variables.push(variable);
            }
        }
    }
    variables.push(DesignVariable {
        kind: DesignVariableKind::Nca,
        group: None,
        property: None,
        lower: Some(0.0),
        upper: Some(1.0),
        chi: None,
    });
    Ok(variables)
}

/// One run of a variable.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensitivityRun {
    /// x_k of eq. (12).
    pub x: f64,
    /// The variable's value, SI units.
    pub value: f64,
    /// DP (eq. 7), +∞ when derailed.
    #[serde(with = "crate::json_f64::non_finite")]
    pub dp: f64,
    pub derailed: bool,
    /// Index into [`SensitivityResult::evaluations`].
    pub evaluation: usize,
}

/// One potential design variable (a bar of Figure 19).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VariableSensitivity {
    /// 1..13, Table 6 order.
    pub k: usize,
    pub label: String,
    pub lower: f64,
    pub original: f64,
    pub upper: f64,
    pub runs: Vec<SensitivityRun>,
    /// max DP − min DP over the runs, +∞ when one derailed.
    #[serde(with = "crate::json_f64::non_finite")]
    pub delta_dp: f64,
    /// 100 · ΔDP / highest DP observed.
    #[serde(with = "crate::json_f64::non_finite")]
    pub delta_dp_percent: f64,
    /// 1 = most sensitive.
    pub rank: usize,
}

/// Figures 18 and 19.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensitivityResult {
    pub chi: f64,
    pub values: Vec<f64>,
    /// "fixed" (the study's weights) or "reference_design" (eq. 11 from a run of the study).
    pub weights_source: String,
    /// Highest finite DP of all runs (−∞ when every run derailed).
    #[serde(with = "crate::json_f64::non_finite")]
    pub highest_dp: f64,
    pub variables: Vec<VariableSensitivity>,
    /// Labels, most sensitive first.
    pub ranking: Vec<String>,
    /// The distinct runs' evaluations (x: all 13 values, SI units).
    pub evaluations: Vec<Evaluation>,
    pub workers: usize,
}

/// The sensitivity study's cases: the distinct design points (in order of first appearance)
/// and, with reference-design weights, the reference run, plus what the aggregation needs to
/// put their DPs back in Table 6's rows.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityPlan {
    pub chi: f64,
    pub values: Vec<f64>,
    /// The 13 variables of Table 6.
    pub variables: Vec<DesignVariable>,
    /// 0-based indices of the variables varied.
    pub varied: Vec<usize>,
    /// Bounds of each variable, SI units.
    pub bounds: Vec<(f64, f64)>,
    /// Distinct design points (13 values each, SI units); case k runs point k.
    pub points: Vec<Vec<f64>>,
    /// `run_index[k][m]`: the point of variable k at `values[m]`.
    pub run_index: Vec<Vec<usize>>,
    /// One per point, then the reference design when it is not one of the points.
    pub cases: Vec<StudyCase>,
    /// The case whose CVs give eq. (11)'s weights (None with the study's fixed weights).
    pub reference_case: Option<usize>,
    /// The study's fixed weights.
    pub fixed_weights: Option<Weights>,
}

impl SensitivityPlan {
    fn physical(&self, k: usize, x: f64) -> f64 {
        self.bounds
            .get(k)
            .map(|(l, u)| (l + x * (u - l)).clamp(*l, *u))
            .unwrap_or(f64::NAN)
    }
}

/// The cases of the sensitivity study of §4.4 (no run yet).
/// `only`: the variables to vary (k = 1..13, Table 6 order; None: all 13); the others stay at
/// x = 0.5 and are not reported.
pub fn sensitivity_plan(
    study: &Study,
    chi: f64,
    values: &[f64],
    only: Option<&[usize]>,
) -> Result<SensitivityPlan, StudiesError> {
    let variables = table6_variables(study, chi)?;
    let varied: Vec<usize> = match only {
        None => (0..variables.len()).collect(),
        Some([]) => {
            return Err(StudiesError::BadStudy {
                path: "variables".into(),
                message: "the list is empty".into(),
            })
        }
        Some(list) => {
            let mut varied = Vec::with_capacity(list.len());
            for &k in list {
                if !(1..=variables.len()).contains(&k) {
                    return Err(StudiesError::BadStudy {
                        path: "variables".into(),
                        message: format!(
                            "k = {k}: must be within 1..{} (Table 6 order)",
                            variables.len()
                        ),
                    });
                }
                if !varied.contains(&(k - 1)) {
                    varied.push(k - 1);
                }
            }
            varied
        }
    };
    if let Some(x) = values
        .iter()
        .find(|x| !(x.is_finite() && (0.0..=1.0).contains(*x)))
    {
        return Err(StudiesError::BadStudy {
            path: "values".into(),
            message: format!("x = {x}: must be within [0, 1] (eq. 12)"),
        });
    }
    homologation_settings(study)?;
    objective_settings(study)?;
    let mut table6 = study.clone();
    table6.design_variables = variables.clone();
    let bounds = table6
        .design_bounds()
        .map_err(|source| StudiesError::Study {
            context: "Table 6 bounds".into(),
            source,
        })?;
    let physical = |k: usize, x: f64| {
        bounds
            .get(k)
            .map(|(l, u)| (l + x * (u - l)).clamp(*l, *u))
            .unwrap_or(f64::NAN)
    };
    let base: Vec<f64> = (0..variables.len()).map(|k| physical(k, 0.5)).collect();

    // Distinct design points, in order of first appearance.
    let mut points: Vec<Vec<f64>> = Vec::new();
    let mut run_index = vec![vec![0usize; values.len()]; variables.len()];
    for (k, slots) in run_index.iter_mut().enumerate() {
        if !varied.contains(&k) {
            continue;
        }
        for (slot, &x) in slots.iter_mut().zip(values) {
            let mut point = base.clone();
            if let Some(v) = point.get_mut(k) {
                *v = physical(k, x);
            }
            let same = |p: &Vec<f64>| {
                p.iter()
                    .zip(&point)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            };
            *slot = match points.iter().position(same) {
                Some(index) => index,
                None => {
                    points.push(point);
                    points.len() - 1
                }
            };
        }
    }
    let mut cases: Vec<StudyCase> = Vec::with_capacity(points.len() + 1);
    for (index, point) in points.iter().enumerate() {
        let mut case = table6
            .with_design_point(point)
            .map_err(|source| StudiesError::Study {
                context: format!("sensitivity point {index}"),
                source,
            })?;
        case.design_variables = study.design_variables.clone();
        cases.push(StudyCase {
            name: format!("sensitivity point {index}"),
            study: case,
        });
    }
    let fixed = study_weights(study)?;
    let reference_index = match fixed {
        Some(_) => None,
        None => Some(match cases.iter().position(|case| case.study == *study) {
            Some(index) => index,
            None => {
                cases.push(StudyCase {
                    name: "reference design".into(),
                    study: study.clone(),
                });
                cases.len() - 1
            }
        }),
    };
    Ok(SensitivityPlan {
        chi,
        values: values.to_vec(),
        variables,
        varied,
        bounds,
        points,
        run_index,
        cases,
        reference_case: reference_index,
        fixed_weights: fixed,
    })
}

/// Figures 18 and 19 from the runs of the plan's cases (`runs[k]` of case k; the first failed
/// case, in plan order, is the error); `workers` is what ran them (0 = one per core).
pub fn sensitivity_result(
    study: &Study,
    plan: &SensitivityPlan,
    runs: Vec<Result<CaseRun, StudiesError>>,
    workers: usize,
) -> Result<SensitivityResult, StudiesError> {
    if runs.len() != plan.cases.len() {
        return Err(StudiesError::MissingRuns {
            expected: plan.cases.len(),
            found: runs.len(),
        });
    }
    let objective = objective_settings(study)?;
    let outcomes: Vec<CaseRun> = runs.into_iter().collect::<Result<_, _>>()?;
    let (cases, points, values, variables) =
        (&plan.cases, &plan.points, &plan.values, &plan.variables);
    let (varied, run_index, bounds, chi) = (&plan.varied, &plan.run_index, &plan.bounds, plan.chi);
    let physical = |k: usize, x: f64| plan.physical(k, x);
    let (fixed, reference_index) = (plan.fixed_weights.clone(), plan.reference_case);
    let (weights, weights_source) =
        match (fixed, reference_index) {
            (Some(weights), _) => (weights, "fixed"),
            (None, Some(index)) => {
                let name = cases.get(index).map(|c| c.name.clone()).unwrap_or_default();
                let cv = outcomes.get(index).map(|(cv, _)| cv.clone()).ok_or(
                    StudiesError::BadStudy {
                        path: "objective.weights".into(),
                        message: "reference run missing".into(),
                    },
                )?;
                (
                    weights_of_table(&reference_table(cv, &name)?, &name)?,
                    "reference_design",
                )
            }
            (None, None) => {
                return Err(StudiesError::BadStudy {
                    path: "objective.weights".into(),
                    message: "neither fixed nor from a reference design".into(),
                })
            }
        };
    let mut evaluations = Vec::with_capacity(points.len());
    for (index, point) in points.iter().enumerate() {
        let (Some(StudyCase { name, study: case }), Some((cv, cost))) =
            (cases.get(index), outcomes.get(index))
        else {
            continue;
        };
        evaluations.push(evaluation_of(
            case,
            point.clone(),
            cv,
            *cost,
            &weights,
            &objective,
            name,
        )?);
    }
    let dp_of = |index: usize| evaluations.get(index).map(|e| e.dp).unwrap_or(f64::NAN);
    let highest_dp = evaluations
        .iter()
        .map(|e| e.dp)
        .filter(|dp| dp.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let mut rows: Vec<VariableSensitivity> = variables
        .iter()
        .enumerate()
        .filter(|(k, _)| varied.contains(k))
        .map(|(k, variable)| {
            let runs: Vec<SensitivityRun> = values
                .iter()
                .zip(run_index.get(k).map(Vec::as_slice).unwrap_or(&[]))
                .map(|(&x, &index)| SensitivityRun {
                    x,
                    value: physical(k, x),
                    dp: dp_of(index),
                    derailed: evaluations.get(index).is_some_and(|e| e.derailed),
                    evaluation: index,
                })
                .collect();
            let delta_dp = if runs.iter().any(|r| r.derailed) {
                f64::INFINITY
            } else {
                let max = runs.iter().map(|r| r.dp).fold(f64::NEG_INFINITY, f64::max);
                let min = runs.iter().map(|r| r.dp).fold(f64::INFINITY, f64::min);
                max - min
            };
            let (lower, upper) = bounds.get(k).copied().unwrap_or((f64::NAN, f64::NAN));
            VariableSensitivity {
                k: k + 1,
                label: variable.label(),
                lower,
                original: physical(k, 0.5),
                upper,
                runs,
                delta_dp,
                delta_dp_percent: if delta_dp.is_infinite() {
                    f64::INFINITY
                } else {
                    100.0 * delta_dp / highest_dp
                },
                rank: 0,
            }
        })
        .collect();
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| rows[b].delta_dp.total_cmp(&rows[a].delta_dp));
    for (rank, &index) in order.iter().enumerate() {
        if let Some(row) = rows.get_mut(index) {
            row.rank = rank + 1;
        }
    }
    let ranking = order
        .iter()
        .filter_map(|&index| rows.get(index).map(|r| r.label.clone()))
        .collect();
    Ok(SensitivityResult {
        chi,
        values: values.to_vec(),
        weights_source: weights_source.to_string(),
        highest_dp,
        variables: rows,
        ranking,
        evaluations,
        workers: effective_workers(workers).min(cases.len().max(1)),
    })
}

/// Runs the sensitivity study of §4.4 with `workers` threads: [`sensitivity_plan`],
/// [`run_cases`], [`sensitivity_result`].
pub fn sensitivity(
    study: &Study,
    chi: f64,
    values: &[f64],
    only: Option<&[usize]>,
    runner: &dyn RunCase,
    workers: usize,
) -> Result<SensitivityResult, StudiesError> {
    let plan = sensitivity_plan(study, chi, values, only)?;
    let runs = run_cases(&plan.cases, runner, workers);
    sensitivity_result(study, &plan, runs, workers)
}

impl SensitivityResult {
    /// Figure 18 (DP of each run) and Figure 19 (ΔDP in % of the highest DP) as text.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "Sensitivity (paper §4.4, Table 6 with χ = {}, eq. 12; Figures 18-19); weights: {}; {} distinct runs", self.chi, self.weights_source, self.evaluations.len());
        let _ = write!(
            out,
            "{:>2}  {:<10} {:>11} {:>11} {:>11}",
            "k", "variable", "lower", "original", "upper"
        );
        for x in &self.values {
            let _ = write!(out, " {:>9}", format!("DP@{x:.2}"));
        }
        let _ = writeln!(out, " {:>9} {:>7} {:>4}", "ΔDP", "ΔDP[%]", "rank");
        for v in &self.variables {
            let _ = write!(
                out,
                "{:>2}  {:<10} {:>11.4e} {:>11.4e} {:>11.4e}",
                v.k, v.label, v.lower, v.original, v.upper
            );
            for run in &v.runs {
                if run.derailed {
                    let _ = write!(out, " {:>9}", "derailed");
                } else {
                    let _ = write!(out, " {:>9.5}", run.dp);
                }
            }
            let _ = writeln!(
                out,
                " {:>9.5} {:>7.2} {:>4}",
                v.delta_dp, v.delta_dp_percent, v.rank
            );
        }
        let _ = writeln!(out, "highest DP observed: {:.5}", self.highest_dp);
        let _ = writeln!(out, "ranking by ΔDP: {}", self.ranking.join(", "));
        out
    }
}
