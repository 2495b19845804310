//! `railopt optimize STUDY [--budget N] [--workers W] [--out evals.jsonl] [--resume FILE]
//! [--state FILE] [--json]`: the paper's optimisation (§5, eq. 19) of a study's
//! design variables with GLODS on W native threads, each evaluation a vehicle run scored with
//! f of eq. (15)–(18) ([`railopt::study_optimization`]).
//!
//! - The study gives the bounds (design variables), the budget, seed and search (`optimiser`);
//!   `--budget` and `--search` override them; `--tolerance`, `--poll-chunk` and
//!   `--min-poll-batch` apply as in black-box mode; `--workers` (default 1) sets W (the study's
//!   `optimiser.workers` is not read). `--seed`, `--reference`, `--timeout` and `--bounds` are
//!   black-box options and are not used here: the seed is always the study's.
//! - Weights: the study's fixed weights, or eq. (11) from a reference run of the original
//!   design made first (not counted in the budget).
//! - Progress on stderr (evaluations, best f, active points, elapsed, remaining); every
//!   evaluation one JSON line in `--out`: `id` and the [`Evaluation`] (x, f, dp, nca, speed,
//!   penalty P, penalty_weight C, performance, cv_table, derailed, derailment_reason, cost
//!   with the wall time of the run, and the run's ride comfort `comfort`: N_MV per point, Wz per
//!   axis; in f only with `objective.comfort_weight`, then also `comfort_term`); a run that
//!   could not be made at all has `f: "nan"` and
//!   `error`.
//! - With the study's `stability.require_linear_critical_speed` each evaluation (and its log
//!   line, `linear_stability`) carries the linear stability check made before its run, and
//!   Table 8 a row of linear critical speeds.
//! - At the end the paper's Table 8 layout: initial (the centre of the domain), optimal and
//!   original designs with speed and f, and the active points. Designs GLODS did not evaluate
//!   itself are run once more, outside the budget.
//! - `--state FILE` stores the optimiser from before the first evaluation and after every
//!   evaluation; `--resume FILE` continues it exactly (the same evaluations as an
//!   uninterrupted run), appending to `--out` without repeating or losing an evaluation
//!   after a kill at any moment ([`super::durable_run`]). Exit code 2 on an invalid study
//!   or argument (the message names the field), 1 when the run fails.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

use railopt::glods::{
    run_from, EvaluationRequest, Evaluator, FinishReason, Glods, Observer, Polling, Progress,
};
use railopt::objective::{Evaluation, LinearStabilityCheck};
use railopt::simulate::current_design_point;
use railopt::study::Study;
use railopt::study_optimization::{
    domain_centre, evaluation_log_line, glods_config, DesignRow, StudyObjective, StudyOptimizationError, Table8,
};

use super::durable_run::EvaluationLog;
use super::{parse_search, prepare_persistence, resume_from, OptimizeArgs, ProgressReport};
use crate::cli::studies_common::{read_study, CliRunner};

/// GLODS' objective: a vehicle run per point; the full evaluation is kept for the log.
struct StudyEvaluator<'a> {
    objective: &'a StudyObjective,
    runner: &'a CliRunner,
    evaluations: Mutex<HashMap<u64, Result<Evaluation, String>>>,
}

impl Evaluator for StudyEvaluator<'_> {
    fn evaluate(&self, request: &EvaluationRequest<'_>) -> f64 {
        let outcome = self
            .objective
            .evaluate(request.x, self.runner)
            .map_err(|e| e.to_string());
        let f = match &outcome {
            Ok(evaluation) => evaluation.f,
            Err(message) => {
                eprintln!(
                    "railopt optimize: evaluation {}: {message}; counted as a failed evaluation",
                    request.id
                );
                f64::NAN
            }
        };
        if let Ok(mut map) = self.evaluations.lock() {
            map.insert(request.id, outcome);
        }
        f
    }
}

/// Progress (the black-box mode's report) and the evaluation log with the full evaluations.
struct StudyReport<'a> {
    progress: ProgressReport,
    evaluations: &'a Mutex<HashMap<u64, Result<Evaluation, String>>>,
    log: Option<EvaluationLog>,
    log_error: Option<String>,
    wall_times: Vec<f64>,
    /// The linear stability check of each evaluation id, for Table 8.
    stability_checks: HashMap<u64, LinearStabilityCheck>,
}

impl Observer for StudyReport<'_> {
    fn on_evaluation(&mut self, id: u64, x: &[f64], f: f64, progress: &Progress) {
        let outcome = self
            .evaluations
            .lock()
            .ok()
            .and_then(|mut map| map.remove(&id));
        let line = match outcome {
            Some(Ok(evaluation)) => {
                if let Some(wall) = evaluation.cost.wall_time_s {
                    self.wall_times.push(wall);
                }
                if let Some(check) = &evaluation.linear_stability {
                    self.stability_checks.insert(id, check.clone());
                }
                evaluation_log_line(id, x, Ok(&evaluation))
            }
            Some(Err(message)) => evaluation_log_line(id, x, Err(&message)),
            None => {
                serde_json::json!({ "id": id, "x": x, "f": if f.is_finite() { serde_json::json!(f) } else { serde_json::json!("nan") } })
            }
        };
        if let Some(log) = self.log.as_mut() {
            if let Err(e) = log.append(&line) {
                self.log_error.get_or_insert(e.to_string());
            }
        }
        self.progress.on_evaluation(id, x, f, progress);
    }

    fn on_state(&mut self, glods: &Glods) {
        self.progress.on_state(glods);
    }

    fn on_batch(&mut self, progress: &Progress, glods: &Glods) {
        self.progress.on_batch(progress, glods);
    }
}

type Failure = (u8, String);

fn study_failure(error: StudyOptimizationError) -> Failure {
    match error {
        StudyOptimizationError::BadStudy { .. } => (2, error.to_string()),
        other => (1, other.to_string()),
    }
}

/// The row with the linear stability check of its evaluation, when one was made.
fn with_check(mut row: DesignRow, checks: &HashMap<u64, LinearStabilityCheck>) -> DesignRow {
    row.linear_stability = row.evaluation.and_then(|id| checks.get(&id)).cloned();
    row
}

/// The row of design x: from the GLODS log when it evaluated x, else one run now.
fn design_row(
    study: &Study,
    glods: &Glods,
    objective: &StudyObjective,
    runner: &CliRunner,
    x: &[f64],
    checks: &HashMap<u64, LinearStabilityCheck>,
) -> DesignRow {
    let logged = glods.evaluations().iter().find(|r| r.x == x);
    if let Some(record) = logged {
        return with_check(
            DesignRow::at(study, x, record.f.unwrap_or(f64::NAN), Some(record.id)),
            checks,
        );
    }
    match objective.evaluate(x, runner) {
        Ok(evaluation) => DesignRow::of(&evaluation, None),
        Err(error) => {
            eprintln!("railopt optimize: {error}");
            DesignRow::at(study, x, f64::NAN, None)
        }
    }
}

fn execute(args: &OptimizeArgs, study_path: &Path) -> Result<(), Failure> {
    let study = read_study(study_path)?;
    let mut config = glods_config(&study).map_err(study_failure)?;
    if let Some(budget) = args.budget {
        config.budget = budget;
    }
    if let Some(search) = &args.search {
        config.search = parse_search(search).map_err(|m| (2, m))?;
    }
    config.step_tolerance = args.tolerance;
    if let Some(stop) = args.stop.as_deref() {
        config.stop = super::stop_rule(stop);
    }
    config.min_poll_batch = args.min_poll_batch;
    match args.poll_chunk {
        Some(0) => config.polling = Polling::Complete,
        Some(chunk) => config.polling = Polling::Opportunistic { chunk },
        None => {}
    }
    config.validate().map_err(|e| (2, e.to_string()))?;
    if args.workers == 0 {
        return Err((2, "--workers: must be >= 1".into()));
    }
    let mut glods = match &args.resume {
        None => Glods::new(config.clone()).map_err(|e| (2, e.to_string()))?,
        Some(path) => resume_from(path, &config, args.budget).map_err(|m| (2, m))?,
    };
    // Before the reference run and the first evaluation: the log reopened and reconciled,
    // the state stored (it exists from the start, and an unwritable path fails now).
    let (log, logged) = prepare_persistence(args, &mut glods).map_err(|m| (2, m))?;
    // The stability checks of the evaluations made before a resume, for Table 8.
    let earlier_checks: HashMap<u64, LinearStabilityCheck> = logged
        .iter()
        .filter_map(|l| {
            let check = serde_json::from_value(l.line.get("linear_stability")?.clone()).ok()?;
            Some((l.id, check))
        })
        .collect();
    let started = Instant::now();
    let runner = CliRunner::for_study(study_path);
    let objective = StudyObjective::new(&study, &runner).map_err(study_failure)?;
    if let Some(reference) = &objective.reference {
        eprintln!(
            "railopt optimize: weights of eq. (11) from the original design's run ({:.1} s)",
            reference.cost.wall_time_s.unwrap_or(f64::NAN)
        );
    }
    // A multi-scenario study: each scenario's weights from its own reference run; each of the
    // W workers runs an evaluation's scenarios one after the other.
    for scenario in &objective.scenarios {
        if let Some(reference) = &scenario.objective.reference {
            eprintln!(
                "railopt optimize: scenario {}: weights of eq. (11) from the original design's run on it ({:.1} s)",
                scenario.name,
                reference.cost.wall_time_s.unwrap_or(f64::NAN)
            );
        }
    }
    let evaluator = StudyEvaluator {
        objective: &objective,
        runner: &runner,
        evaluations: Mutex::new(HashMap::new()),
    };
    let mut report = StudyReport {
        progress: ProgressReport {
            started,
            terminal: std::io::stderr().is_terminal(),
            log: None,
            log_error: None,
            state: args.state.clone(),
        },
        evaluations: &evaluator.evaluations,
        log,
        log_error: None,
        wall_times: Vec::new(),
        stability_checks: earlier_checks,
    };
    let result = run_from(glods, &evaluator, args.workers, &mut report);
    if report.progress.terminal {
        eprintln!();
    }
    for error in [&report.log_error, &report.progress.log_error]
        .into_iter()
        .flatten()
    {
        eprintln!("railopt optimize: writing the evaluation log or state failed: {error}");
    }
    let result = result.map_err(|e| (1, e.to_string()))?;
    let failed = result
        .glods
        .evaluations()
        .iter()
        .filter(|r| !r.f.is_some_and(f64::is_finite))
        .count();
    let mean_wall = if report.wall_times.is_empty() {
        f64::NAN
    } else {
        report.wall_times.iter().sum::<f64>() / report.wall_times.len() as f64
    };
    eprintln!(
        "railopt optimize: {} ({failed} failed or derailed evaluations); {} runs here, {mean_wall:.2} s wall per run, {} W",
        result.finish_reason,
        report.wall_times.len(),
        args.workers
    );
    let glods = &result.glods;
    let checks = &report.stability_checks;
    let table = Table8 {
        variables: study.design_variables.iter().map(|v| v.label()).collect(),
        initial: design_row(
            &study,
            glods,
            &objective,
            &runner,
            &domain_centre(glods.config()),
            checks,
        ),
        optimal: result.best.as_ref().map(|(x, f)| {
            let id = glods.evaluations().iter().find(|r| &r.x == x).map(|r| r.id);
            with_check(DesignRow::at(&study, x, *f, id), checks)
        }),
        original: design_row(
            &study,
            glods,
            &objective,
            &runner,
            &current_design_point(&study),
            checks,
        ),
        active: Table8::active_rows(&study, &result.active_points)
            .into_iter()
            .map(|row| with_check(row, checks))
            .collect(),
    };
    if args.json {
        let output = serde_json::json!({
            "best": result.best.as_ref().map(|(x, f)| serde_json::json!({ "x": x, "f": f })),
            "evaluations": result.evaluations,
            "failed_evaluations": failed,
            "finish": result.finish_reason,
            "message": result.finish_reason.to_string(),
            "table8": table,
            "wall_time_per_run_s": if mean_wall.is_finite() { serde_json::json!(mean_wall) } else { serde_json::Value::Null },
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&output).map_err(|e| (1, e.to_string()))?
        );
    } else {
        match &result.best {
            Some((x, f)) => println!(
                "best f = {f} at x = {x:?} after {} evaluations",
                result.evaluations
            ),
            None => println!("no finite value in {} evaluations", result.evaluations),
        }
        print!("{}", table.to_text());
    }
    if matches!(result.finish_reason, FinishReason::BudgetAllFailed { .. }) {
        return Err((1, result.finish_reason.to_string()));
    }
    if report.log_error.is_some() || report.progress.log_error.is_some() {
        return Err((1, "the evaluation log or the state is incomplete (see above)".into()));
    }
    Ok(())
}

/// `railopt optimize STUDY ...`.
pub fn run(args: &OptimizeArgs, study_path: &Path) -> ExitCode {
    match execute(args, study_path) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("railopt optimize: error: {message}");
            ExitCode::from(code)
        }
    }
}
