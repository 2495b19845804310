//! `railopt bench [--runs N] [--scenario T] [--json]`: the engine's speed benchmark — the default
//! case, scenario T1 repeated 8 times (2000 m) at NCA 0.5 (36.88 m/s), run natively from
//! static equilibrium to the end of the track; prints the median wall time over the runs, the
//! steps, right-hand sides and simulated seconds per wall second. Build with `--release`. The
//! wasm figure comes from `scripts/bench_wasm.mjs` (same case, same code). `--stability`: the
//! linear stability benchmark of `cmd_bench_stability` instead.

use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use railopt::simulate::{Scenario, Simulation, SimulationSettings};
use railopt::study;

#[derive(Args)]
pub struct BenchArgs {
    /// Number of timed runs (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Scenario of paper Table 4.
    #[arg(long, default_value = "T1")]
    pub scenario: String,
    /// Multiply the default tolerances by this factor (convergence and cost studies).
    #[arg(long, default_value_t = 1.0)]
    pub tolerance_factor: f64,
    /// Largest integrator step, s (default: SimulationSettings::default).
    #[arg(long)]
    pub max_step: Option<f64>,
    #[arg(long)]
    pub json: bool,
    /// The linear stability benchmark instead (the default study at 1:40:1 m/s; see
    /// `cmd_bench_stability`).
    #[arg(long)]
    pub stability: bool,
}

pub fn run(args: &BenchArgs) -> ExitCode {
    if args.stability {
        return super::cmd_bench_stability::run(args.runs, args.json);
    }
    let study = match study::scenario_study(&args.scenario) {
        Ok(study) => study,
        Err(error) => {
            eprintln!("error: --scenario: {error}");
            return ExitCode::from(2);
        }
    };
    let mut walls = Vec::new();
    let mut last = None;
    for _ in 0..args.runs.max(1) {
        let start = Instant::now();
        let scenario =
            match Scenario::build(&study, None, &|name: &str| Err(format!("no file {name}"))) {
                Ok(scenario) => scenario,
                Err(error) => {
                    eprintln!("error: {error}");
                    return ExitCode::from(2);
                }
            };
        let mut settings = SimulationSettings::default();
        settings.tolerances = settings.tolerances.scaled(args.tolerance_factor);
        if let Some(max_step) = args.max_step {
            settings.max_step = max_step;
        }
        let mut simulation = match Simulation::new(scenario, &settings) {
            Ok(simulation) => simulation,
            Err(error) => {
                eprintln!("error: {error}");
                return ExitCode::from(2);
            }
        };
        simulation.run_to_end(2000);
        walls.push(start.elapsed().as_secs_f64());
        last = Some(simulation.summary());
    }
    let Some(summary) = last else {
        return ExitCode::from(1);
    };
    let mut sorted = walls.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let rate = summary.simulated_time_s / median;
    if args.json {
        let value = serde_json::json!({
            "case": format!("{} x {}, {} m, NCA {}", args.scenario, study.track.repeats, summary.track_length_m, summary.nca_mps2),
            "wall_times_s": walls, "median_wall_s": median, "steps": summary.steps, "rejected_steps": summary.rejected_steps,
            "rhs_evaluations": summary.rhs_evaluations, "simulated_s": summary.simulated_time_s, "simulated_s_per_wall_s": rate,
            "derailed": summary.derailed, "derailment": summary.derailment.as_ref().map(|d| d.message.clone()),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).unwrap_or_default()
        );
    } else {
        println!(
            "bench: {} x {} ({:.0} m) at NCA {} m/s² = {:.2} m/s, native",
            args.scenario,
            study.track.repeats,
            summary.track_length_m,
            summary.nca_mps2,
            summary.speed_mps
        );
        println!(
            "  wall times {:?} s, median {median:.3} s",
            walls
                .iter()
                .map(|w| (w * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>()
        );
        println!("  steps {} (+{} rejected), right-hand sides {}, simulated {:.3} s, {rate:.2} simulated s per wall s, {:.2} µs per right-hand side", summary.steps, summary.rejected_steps, summary.rhs_evaluations, summary.simulated_time_s, median / summary.rhs_evaluations.max(1) as f64 * 1e6);
        match &summary.derailment {
            Some(d) => println!(
                "  run ended early at s = {:.1} m: {}",
                d.distance_m, d.message
            ),
            None => println!("  completed, distance {:.1} m", summary.distance_m),
        }
    }
    ExitCode::SUCCESS
}
