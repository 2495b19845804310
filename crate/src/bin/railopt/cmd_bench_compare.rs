//! `railopt bench --compare`: the integrator comparison of `docs/speed.md`. One short run
//! (scenario T1 once by default, the study's original design or `--x`) with every solver of
//! `--solvers` at every factor of `--factors` on the default tolerances, against a reference
//! run (Dopri5 at `--reference-factor`, 1/16 by default); per run the steps, rejected steps,
//! right-hand sides, native wall time of the run (equilibrium excluded), and the largest
//! relative error over the recorded channels of their rms (|rms − rms_ref| / rms_ref), of the
//! time history (rms(v − v_ref) / rms_ref) and of the CVs of the study's homologation section.

// `!(a <= b)` is meant: it also takes NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::process::ExitCode;
use std::time::Instant;

use railopt::homologation::{self, CvTable};
use railopt::simulate::{Scenario, Simulation, SimulationSettings};
use railopt::study::{self, Solver};

use super::cmd_bench::BenchArgs;

struct Run {
    solver: Solver,
    factor: f64,
    beta: Option<f64>,
    steps: u64,
    rejected: u64,
    rhs: u64,
    jacobians: (u64, u64),
    wall_s: f64,
    simulation: Simulation,
    cvs: Option<CvTable>,
}

fn rms(values: &[f64]) -> f64 {
    (values.iter().map(|v| v * v).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

fn numbers(text: &str, what: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .filter(|v| !v.trim().is_empty())
        .map(|v| {
            let v = v.trim();
            match v.split_once('/') {
                Some((a, b)) => match (a.parse::<f64>(), b.parse::<f64>()) {
                    (Ok(a), Ok(b)) if b != 0.0 => Ok(a / b),
                    _ => Err(format!("{what}: {v:?} is not a number")),
                },
                None => v
                    .parse::<f64>()
                    .map_err(|_| format!("{what}: {v:?} is not a number")),
            }
        })
        .collect()
}

/// A solver name with an optional number: `dop853:0.04` sets the PI controller's exponent β of
/// an explicit method, `ros3p:5` the Jacobian's largest age in accepted steps.
fn solver_spec(text: &str) -> Result<(Solver, Option<f64>), String> {
    let (name, beta) = match text.split_once(':') {
        Some((name, beta)) => {
            let value: f64 = beta
                .parse()
                .map_err(|_| format!("--solvers: {beta:?} is not a number (controller β)"))?;
            (name, Some(value))
        }
        None => (text, None),
    };
    Ok((Solver::parse("--solvers", name.trim())?, beta))
}

fn one_run(
    scenario: &Scenario,
    models: &study::Models,
    solver: Solver,
    factor: f64,
    beta: Option<f64>,
) -> Result<Run, String> {
    let mut settings = SimulationSettings::default();
    settings.tolerances = settings.tolerances.scaled(factor);
    settings.solver = solver;
    if solver == Solver::Ros3p {
        // `ros3p:N`: the Jacobian's largest age in accepted steps
        if let Some(age) = beta {
            settings.jacobian_max_age = age.max(1.0) as u32;
        }
    } else {
        settings.controller_beta = beta;
    }
    let mut simulation = Simulation::new(scenario.clone(), &settings).map_err(|e| e.to_string())?;
    let start = Instant::now();
    simulation.run_to_end(2000);
    let wall_s = start.elapsed().as_secs_f64();
    let summary = simulation.summary();
    let cvs = if simulation.derailment().is_none() {
        let recording = simulation.recording().map_err(|e| e.to_string())?;
        homologation::evaluate(&recording, &models.homologation).ok()
    } else {
        None
    };
    Ok(Run {
        solver,
        factor,
        beta,
        steps: summary.steps,
        rejected: summary.rejected_steps,
        rhs: summary.rhs_evaluations,
        jacobians: simulation.jacobians_and_factorisations(),
        wall_s,
        simulation,
        cvs,
    })
}

/// (largest relative rms error, its channel), (largest relative time-history error, its
/// channel), (largest relative CV error, its quantity and zone).
type Errors = ((f64, String), (f64, String), (f64, String));

fn errors(run: &Run, reference: &Run) -> Errors {
    let mut rms_error = (0.0, String::new());
    let mut history_error = (0.0, String::new());
    for name in reference.simulation.channel_names() {
        let (Some(r), Some(v)) = (
            reference.simulation.channel(name),
            run.simulation.channel(name),
        ) else {
            continue;
        };
        let r_rms = rms(r);
        if !(r_rms > 0.0) {
            continue;
        }
        let e = (rms(v) - r_rms).abs() / r_rms;
        if !(e <= rms_error.0) {
            rms_error = (e, name.clone());
        }
        let n = v.len().min(r.len());
        let d: Vec<f64> = (0..n).map(|i| v[i] - r[i]).collect();
        let e = rms(&d) / r_rms
            + if v.len() == r.len() {
                0.0
            } else {
                f64::INFINITY
            };
        if !(e <= history_error.0) {
            history_error = (e, name.clone());
        }
    }
    let mut cv_error = (0.0, String::new());
    match (&run.cvs, &reference.cvs) {
        (Some(table), Some(reference_table)) => {
            for (row, reference_row) in table.rows.iter().zip(&reference_table.rows) {
                for (j, zone) in [(1, "tangent"), (2, "curve")] {
                    let (Some(c), Some(r)) = (row.cell(j), reference_row.cell(j)) else {
                        continue;
                    };
                    if !(r.value.is_finite() && r.value != 0.0) {
                        continue;
                    }
                    let e = (c.value - r.value).abs() / r.value.abs();
                    if !(e <= cv_error.0) {
                        cv_error = (e, format!("{} {zone}", row.quantity.name));
                    }
                }
            }
        }
        _ => cv_error = (f64::NAN, "no CV table".into()),
    }
    (rms_error, history_error, cv_error)
}

pub fn run(args: &BenchArgs) -> ExitCode {
    match execute(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

fn execute(args: &BenchArgs) -> Result<(), String> {
    let mut study =
        study::scenario_study(&args.scenario).map_err(|e| format!("--scenario: {e}"))?;
    study.track.repeats = args.repeats;
    let factors = numbers(&args.factors, "--factors")?;
    let solvers = args
        .solvers
        .split(',')
        .map(solver_spec)
        .collect::<Result<Vec<_>, _>>()?;
    let models = study::build_models(&study, &study::no_files)
        .map_err(|errors| format!("study: {}", study::StudyError::Invalid { errors }))?;
    let scenario = Scenario::build(&study, args.x.as_deref(), &|name: &str| {
        Err(format!("no file {name}"))
    })
    .map_err(|e| e.to_string())?;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "compare: {} x {} at NCA {} m/s² = {:.2} m/s, design {:?}; reference dopri5 at {} x tolerances; load before: {}",
        args.scenario,
        args.repeats,
        scenario.nca,
        scenario.speed,
        scenario.x,
        args.reference_factor,
        load.trim()
    );
    let reference = one_run(
        &scenario,
        &models,
        Solver::Dopri5,
        args.reference_factor,
        None,
    )?;
    println!(
        "  reference: {} steps (+{} rejected), {} right-hand sides, {:.3} s{}",
        reference.steps,
        reference.rejected,
        reference.rhs,
        reference.wall_s,
        reference
            .simulation
            .derailment()
            .map_or(String::new(), |d| format!(", ended: {}", d.message))
    );
    println!(
        "  {:<12} {:>7} {:>7} {:>7} {:>9} {:>11} {:>8} {:>9}  {:<22} {:>9}  {:<22} {:>9}  {:<24}",
        "solver",
        "factor",
        "steps",
        "reject",
        "rhs",
        "jac/LU",
        "wall s",
        "rms err",
        "(channel)",
        "hist err",
        "(channel)",
        "CV err",
        "(CV)"
    );
    let mut rows = Vec::new();
    for &(solver, beta) in &solvers {
        for &factor in &factors {
            let run = one_run(&scenario, &models, solver, factor, beta)?;
            let ((rms_e, rms_c), (hist_e, hist_c), (cv_e, cv_c)) = errors(&run, &reference);
            let label = match beta {
                Some(b) => format!("{}:{b}", solver.name()),
                None => solver.name().to_string(),
            };
            let ended = run
                .simulation
                .derailment()
                .map_or(String::new(), |d| format!("  ended: {}", d.message));
            println!(
                "  {label:<12} {:>7} {:>7} {:>7} {:>9} {:>11} {:>8.3} {:>8.3}%  {rms_c:<22} {:>8.3}%  {hist_c:<22} {:>8.3}%  {cv_c:<24}{ended}",
                run.factor,
                run.steps,
                run.rejected,
                run.rhs,
                format!("{}/{}", run.jacobians.0, run.jacobians.1),
                run.wall_s,
                100.0 * rms_e,
                100.0 * hist_e,
                100.0 * cv_e
            );
            rows.push(serde_json::json!({
                "solver": run.solver.name(), "beta": run.beta, "factor": run.factor, "steps": run.steps,
                "rejected_steps": run.rejected, "rhs_evaluations": run.rhs, "wall_s": run.wall_s,
                "jacobians": run.jacobians.0, "factorisations": run.jacobians.1,
                "max_rms_error": rms_e, "max_rms_error_channel": rms_c,
                "max_history_error": hist_e, "max_history_error_channel": hist_c,
                "max_cv_error": cv_e, "max_cv_error_quantity": cv_c,
                "ended": run.simulation.derailment().map(|d| d.message.clone()),
            }));
        }
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("  load after: {}", load.trim());
    if args.json {
        let value = serde_json::json!({
            "scenario": args.scenario, "repeats": args.repeats, "x": scenario.x, "speed_mps": scenario.speed,
            "reference": {"solver": "dopri5", "factor": args.reference_factor, "steps": reference.steps,
                "rejected_steps": reference.rejected, "rhs_evaluations": reference.rhs, "wall_s": reference.wall_s},
            "runs": rows,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).unwrap_or_default()
        );
    }
    Ok(())
}
