//! `railopt bench-glods`: the GLODS benchmark (a benchmark, not a test). The suite is `railopt::glods::problems::benchmark_suite` (61 bound-constrained
//! problems, upper bounds shifted to u − 0.35 (u − l) as in Custódio & Madeira 2015, §5).
//!
//! - default: runs GLODS presets on every problem with the largest budget and prints, per
//!   problem and preset, the best value after each budget (a run with a smaller budget is a
//!   prefix of the larger one: the budget only cuts the sequence of evaluations);
//! - `--list`: the problems (name, bounds, f at the centre of the box: f_0);
//! - `--serve NAME`: answers the black-box line protocol for one problem, so that SciPy's
//!   solvers (scripts/bench_glods.py) evaluate exactly the same functions;
//! - `--parallel`: evaluations and rounds (wall time in evaluations) that W workers spend to
//!   reach the same result when batches poll several centres (`min_poll_batch` = W);
//! - `--model-timing`: the time one surrogate search step (RBF fit and proposals), one
//!   quadratic-model point and one least-change trust-region step (3n + 1 points) take with 100, 300 and 1 000 evaluated points in 4 and 10
//!   variables (median of 7).
//!
//! The solved criterion f ≤ f_L + τ (f_0 − f_L), τ = 1e-5, is applied by the script, since f_L
//! is the best value over every solver compared.

use std::io::{BufRead, Write};
use std::process::ExitCode;

use clap::Args;
use railopt::glods::problems::{benchmark_suite, TestProblem};
use railopt::glods::{run, Decrease, GlodsConfig, NoObserver, Polling, SearchRule, SearchStrategy};

#[derive(Args, Debug)]
pub struct BenchGlodsArgs {
    /// Print the problems as JSON lines and exit.
    #[arg(long)]
    pub list: bool,
    /// Serve one problem over the line protocol (one point per line in, one value per line out).
    #[arg(long)]
    pub serve: Option<String>,
    /// Budgets at which the best value is reported (comma separated).
    #[arg(long, default_value = "100,500,1000")]
    pub budgets: String,
    /// GLODS presets to run (comma separated): reference, defaults, sobol-opportunistic, …
    #[arg(long, default_value = "reference,defaults")]
    pub presets: String,
    /// Report evaluations and rounds per number of workers instead.
    #[arg(long)]
    pub parallel: bool,
    /// Time the model steps (surrogate search, quadratic point) at 100, 300, 1 000 points.
    #[arg(long)]
    pub model_timing: bool,
    /// Only problems whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
}

/// The GLODS settings compared by the benchmark. All use a step tolerance of 1e-9 so that
/// the budget, not convergence, ends the runs.
pub fn preset(name: &str, problem: &TestProblem, budget: usize) -> Option<GlodsConfig> {
    // Everything but "defaults" starts from the reference algorithm (glods.md).
    let mut config = GlodsConfig::reference(problem.lower.clone(), problem.upper.clone());
    config.budget = budget;
    config.step_tolerance = 1e-9;
    match name {
        // glods.md reference defaults in normalised geometry.
        "reference" => {}
        // railopt's defaults (GlodsConfig::new) as they stand.
        "defaults" => {
            config = GlodsConfig {
                budget,
                ..GlodsConfig::new(problem.lower.clone(), problem.upper.clone())
            };
        }
        "no-expansion" => config.expansion = 1.0,
        "sufficient" => {
            config.decrease = Decrease::Sufficient;
            config.expansion = 1.0;
        }
        "opportunistic" => config.polling = Polling::Opportunistic { chunk: 1 },
        "opportunistic-no-expansion" => {
            config.polling = Polling::Opportunistic { chunk: 1 };
            config.expansion = 1.0;
        }
        "sobol-opportunistic" => {
            config.search = SearchStrategy::Sobol;
            config.polling = Polling::Opportunistic { chunk: 1 };
        }
        "halton-opportunistic" => {
            config.search = SearchStrategy::Halton;
            config.polling = Polling::Opportunistic { chunk: 1 };
        }
        "halton-opportunistic-no-expansion" => {
            config.search = SearchStrategy::Halton;
            config.polling = Polling::Opportunistic { chunk: 1 };
            config.expansion = 1.0;
        }
        "sobol-opportunistic-freq1" => {
            config.search = SearchStrategy::Sobol;
            config.polling = Polling::Opportunistic { chunk: 1 };
            config.search_rule = SearchRule::AfterUnsuccessful { iterations: 1 };
        }
        // Free combinations for tuning: "opportunistic=1+expansion=1+search=halton+points=8+freq=3+step=0.1";
        // "new+..." starts from railopt's defaults instead of the reference.
        custom => {
            let mut settings = custom.split('+').peekable();
            if settings.peek() == Some(&"new") {
                settings.next();
                config = GlodsConfig {
                    budget,
                    ..GlodsConfig::new(problem.lower.clone(), problem.upper.clone())
                };
            }
            for setting in settings {
                let (key, value) = setting.split_once('=')?;
                match key {
                    "opportunistic" => {
                        config.polling = Polling::Opportunistic {
                            chunk: value.parse().ok()?,
                        }
                    }
                    "expansion" => config.expansion = value.parse().ok()?,
                    "search" => {
                        config.search = serde_json::from_value(serde_json::json!(value)).ok()?
                    }
                    "points" => config.search_points = Some(value.parse().ok()?),
                    "freq" => {
                        config.search_rule = SearchRule::AfterUnsuccessful {
                            iterations: value.parse().ok()?,
                        }
                    }
                    "step" => config.initial_step = value.parse().ok()?,
                    "contraction" => config.contraction = value.parse().ok()?,
                    "radius" => config.initial_radius = value.parse().ok()?,
                    "sufficient" => config.decrease = Decrease::Sufficient,
                    "rotated" => config.poll = railopt::glods::PollDirections::Rotated,
                    "model" => config.model_search = value == "1",
                    "surrogate" => {
                        config.surrogate = if value == "1" {
                            railopt::glods::SurrogateSearch::Rbf
                        } else {
                            railopt::glods::SurrogateSearch::None
                        }
                    }
                    "stop" => {
                        config.stop = serde_json::from_value(serde_json::json!(value)).ok()?
                    }
                    "tol" => config.step_tolerance = value.parse().ok()?,
                    "quadratic" => config.quadratic_model_every = value.parse().ok()?,
                    "trust" => config.quadratic_trust_region = value == "1",
                    _ => return None,
                }
            }
        }
    }
    Some(config)
}

fn list() -> ExitCode {
    for problem in benchmark_suite() {
        let centre: Vec<f64> = problem
            .lower
            .iter()
            .zip(&problem.upper)
            .map(|(l, u)| 0.5 * (l + u))
            .collect();
        let line = serde_json::json!({
            "name": problem.name, "n": problem.dimension(), "lower": problem.lower, "upper": problem.upper,
            "f0": problem.value(&centre),
        });
        println!("{line}");
    }
    ExitCode::SUCCESS
}

fn serve(name: &str) -> ExitCode {
    let Some(problem) = benchmark_suite().into_iter().find(|p| p.name == name) else {
        eprintln!("railopt bench-glods --serve: no problem named \"{name}\" (see --list)");
        return ExitCode::from(2);
    };
    let stdin = std::io::stdin();
    let mut stdout = std::io::stdout().lock();
    for line in stdin.lock().lines() {
        let Ok(line) = line else {
            return ExitCode::from(1);
        };
        let x: Result<Vec<f64>, _> = line.split_whitespace().map(str::parse::<f64>).collect();
        let value = match x {
            Ok(x) if x.len() == problem.dimension() => problem.value(&x),
            _ => f64::NAN,
        };
        if writeln!(stdout, "{value:e}")
            .and_then(|_| stdout.flush())
            .is_err()
        {
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}

fn parse_budgets(text: &str) -> Result<Vec<usize>, String> {
    let budgets: Result<Vec<usize>, _> =
        text.split(',').map(|b| b.trim().parse::<usize>()).collect();
    match budgets {
        Ok(b) if !b.is_empty() && b.iter().all(|&v| v > 0) => Ok(b),
        _ => Err(format!(
            "--budgets: expected positive integers separated by commas, got \"{text}\""
        )),
    }
}

/// Best value among the first `count` evaluations.
fn best_within(values: &[f64], count: usize) -> f64 {
    values
        .iter()
        .take(count)
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min)
}

fn run_presets(args: &BenchGlodsArgs, budgets: &[usize]) -> ExitCode {
    let largest = budgets.iter().copied().max().unwrap_or(1000);
    let presets: Vec<&str> = args.presets.split(',').map(str::trim).collect();
    for problem in benchmark_suite() {
        if args
            .only
            .as_deref()
            .is_some_and(|only| !problem.name.contains(only))
        {
            continue;
        }
        for &name in &presets {
            let Some(config) = preset(name, &problem, largest) else {
                eprintln!("railopt bench-glods: unknown preset \"{name}\"");
                return ExitCode::from(2);
            };
            let objective = problem.objective;
            let result = match run(config, &move |x: &[f64]| objective(x), 1, &mut NoObserver) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("railopt bench-glods: {}: {e}", problem.name);
                    return ExitCode::from(1);
                }
            };
            let values: Vec<f64> = result
                .glods
                .evaluations()
                .iter()
                .map(|r| r.f.unwrap_or(f64::INFINITY))
                .collect();
            let best: Vec<f64> = budgets.iter().map(|&b| best_within(&values, b)).collect();
            let line = serde_json::json!({
                "problem": problem.name, "solver": format!("glods-{name}"), "budgets": budgets, "best": best,
                "evaluations": result.evaluations, "active_points": result.active_points.len(),
            });
            println!("{line}");
        }
    }
    ExitCode::SUCCESS
}

/// Evaluations and rounds to reach f ≤ f* + 1e-4 max(1, |f*|) on the test problems (on
/// their original bounds), for batches that poll centres until they hold W points.
fn parallel_report() -> ExitCode {
    println!(
        "| problem | W | evaluations to reach f* + 1e-4 | rounds (wall time in evaluations) |"
    );
    println!("|---|---|---|---|");
    for problem in railopt::glods::problems::issue_problems() {
        let minimum = problem.global_minimum.unwrap_or(f64::NEG_INFINITY);
        let target = minimum + 1e-4 * minimum.abs().max(1.0);
        for workers in [1usize, 2, 4, 8] {
            let mut config = GlodsConfig::new(problem.lower.clone(), problem.upper.clone());
            config.budget = 3000;
            config.step_tolerance = 1e-9;
            config.polling = Polling::Complete;
            config.min_poll_batch = workers;
            let objective = problem.objective;
            let Ok(result) = run(
                config,
                &move |x: &[f64]| objective(x),
                workers,
                &mut NoObserver,
            ) else {
                return ExitCode::from(1);
            };
            // Replay the batches to count rounds until the target is reached.
            let records = result.glods.evaluations();
            let reached = records
                .iter()
                .position(|r| r.f.is_some_and(|f| f <= target));
            let (evaluations, rounds) = match reached {
                Some(index) => {
                    let last_batch = records[index].batch;
                    let mut rounds = 0;
                    let mut batch_start = 0;
                    while batch_start < records.len() && records[batch_start].batch <= last_batch {
                        let batch = records[batch_start].batch;
                        let size = records[batch_start..]
                            .iter()
                            .take_while(|r| r.batch == batch)
                            .count();
                        rounds += size.div_ceil(workers);
                        batch_start += size;
                    }
                    (format!("{}", index + 1), format!("{rounds}"))
                }
                None => ("not reached in 3000".into(), "-".into()),
            };
            println!(
                "| {} | {workers} | {evaluations} | {rounds} |",
                problem.name
            );
        }
    }
    ExitCode::SUCCESS
}

pub fn run_bench(args: BenchGlodsArgs) -> ExitCode {
    if args.list {
        return list();
    }
    if let Some(name) = &args.serve {
        return serve(name);
    }
    if args.parallel {
        return parallel_report();
    }
    if args.model_timing {
        return model_timing();
    }
    match parse_budgets(&args.budgets) {
        Ok(budgets) => run_presets(&args, &budgets),
        Err(message) => {
            eprintln!("railopt bench-glods: {message}");
            ExitCode::from(2)
        }
    }
}

/// Median wall time of the model steps on `count` Sobol-free pseudo-random points of the
/// Hartmann-like smooth function Σ sin(3 y_i) + y_i² (the values do not change the cost).
fn model_timing() -> ExitCode {
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};
    use railopt::glods::{quadratic, surrogate};
    use std::time::Instant;
    println!("| variables | evaluated points | RBF search step (ms) | quadratic model point (ms) | least-change step (ms) |");
    println!("|---:|---:|---:|---:|---:|");
    for n in [4usize, 10] {
        for count in [100usize, 300, 1000] {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let points: Vec<Vec<f64>> = (0..count)
                .map(|_| (0..n).map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64).collect())
                .collect();
            let values: Vec<f64> = points
                .iter()
                .map(|y| y.iter().map(|v| (3.0 * v).sin() + v * v).sum())
                .collect();
            let best = (0..count)
                .min_by(|&a, &b| values[a].total_cmp(&values[b]))
                .unwrap_or(0);
            let mut rbf = Vec::new();
            let mut quad = Vec::new();
            let mut least_change = Vec::new();
            for repeat in 0..7u64 {
                let input = surrogate::SurrogateInput {
                    points: &points,
                    values: &values,
                    best,
                    local_scale: 0.01,
                    min_distance: 1e-3,
                    all_points: &points,
                    explore_weight: Some(0.5),
                };
                let mut generator = ChaCha8Rng::seed_from_u64(repeat);
                let start = Instant::now();
                let proposals = surrogate::propose(&input, &mut generator);
                rbf.push(start.elapsed().as_secs_f64() * 1e3);
                let start = Instant::now();
                let point = quadratic::quadratic_model_point(&points, &values, best, &points, 1e-3);
                quad.push(start.elapsed().as_secs_f64() * 1e3);
                let start = Instant::now();
                let step = quadratic::least_change_point(
                    &points, &values, best, 3 * n + 1, &[], 0.05, &points, 1e-3,
                );
                least_change.push(start.elapsed().as_secs_f64() * 1e3);
                std::hint::black_box((proposals, point, step));
            }
            let median = |v: &mut Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            println!(
                "| {n} | {count} | {:.1} | {:.1} | {:.2} |",
                median(&mut rbf),
                median(&mut quad),
                median(&mut least_change)
            );
        }
    }
    ExitCode::SUCCESS
}
