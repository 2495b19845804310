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
use railopt::{perf, study};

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
    /// After the timed runs, one more run with the right-hand side's timers and the
    /// integrator's error profile on (native only; `railopt::perf`): per evaluation the step
    /// counts, per right-hand side where the time goes, and which states limit the step.
    #[arg(long)]
    pub profile: bool,
    /// The integrator comparison instead (`cmd_bench_compare`, docs/speed.md): every solver of
    /// `--solvers` at every factor of `--factors` on one short run against a reference.
    #[arg(long)]
    pub compare: bool,
    /// --compare: track repeats of the scenario (1: one T1 section, 250 m).
    #[arg(long, default_value_t = 1)]
    pub repeats: u32,
    /// --compare: factors on the default tolerances.
    #[arg(long, default_value = "2,1,0.5,0.25")]
    pub factors: String,
    /// --compare: solvers, each `name` or `name:N` (N: the PI controller's exponent β of
    /// dopri5 / dop853, the Jacobian's largest age in steps of ros3p).
    #[arg(long, default_value = "dopri5,dop853")]
    pub solvers: String,
    /// --compare: the reference run's factor on the default tolerances (Dopri5).
    #[arg(long, default_value_t = 1.0 / 16.0)]
    pub reference_factor: f64,
    /// --compare: design point (default: the study's original design).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub x: Option<Vec<f64>>,
    /// Time integrator: dopri5 (default), dop853 or ros3p.
    #[arg(long, value_name = "NAME", default_value = "dopri5")]
    pub solver: String,
    /// The linear stability benchmark instead (the default study at 1:40:1 m/s; see
    /// `cmd_bench_stability`).
    #[arg(long)]
    pub stability: bool,
}

pub fn run(args: &BenchArgs) -> ExitCode {
    if args.stability {
        return super::cmd_bench_stability::run(args.runs, args.json);
    }
    if args.compare {
        return super::cmd_bench_compare::run(args);
    }
    let solver = match study::Solver::parse("--solver", &args.solver) {
        Ok(solver) => solver,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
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
        settings.solver = solver;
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
    let profile = if args.profile {
        match profiled_run(&study, args) {
            Ok(profile) => Some(profile),
            Err(error) => {
                eprintln!("error: {error}");
                return ExitCode::from(2);
            }
        }
    } else {
        None
    };
    let mut sorted = walls.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let rate = summary.simulated_time_s / median;
    if args.json {
        let value = serde_json::json!({
            "solver": solver.name(), "case": format!("{} x {}, {} m, NCA {}", args.scenario, study.track.repeats, summary.track_length_m, summary.nca_mps2),
            "wall_times_s": walls, "median_wall_s": median, "steps": summary.steps, "rejected_steps": summary.rejected_steps,
            "rhs_evaluations": summary.rhs_evaluations, "simulated_s": summary.simulated_time_s, "simulated_s_per_wall_s": rate,
            "derailed": summary.derailed, "derailment": summary.derailment.as_ref().map(|d| d.message.clone()),
            "profile": profile.as_ref().map(|p| p.json.clone()),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).unwrap_or_default()
        );
    } else {
        println!(
            "bench: {} x {} ({:.0} m) at NCA {} m/s² = {:.2} m/s, native, {}",
            args.scenario,
            study.track.repeats,
            summary.track_length_m,
            summary.nca_mps2,
            summary.speed_mps,
            solver.name()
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
        if let Some(profile) = &profile {
            print!("{}", profile.text);
        }
    }
    ExitCode::SUCCESS
}

struct Profile {
    text: String,
    json: serde_json::Value,
}

/// Parent of each `perf::Section` in the timer tree (the right-hand side is the root).
fn parent(section: usize) -> Option<usize> {
    use perf::Section as S;
    let parent = match section {
        s if s == S::Rhs as usize => return None,
        s if s == S::WheelRail as usize => S::Rhs,
        s if s == S::Track as usize || s == S::Contact as usize => S::WheelRail,
        s if s == S::Search as usize || s == S::Patch as usize || s == S::ContactPoint as usize => {
            S::Contact
        }
        s if s == S::GlobalSearch as usize => S::Search,
        _ => S::ContactPoint,
    };
    Some(parent as usize)
}

/// One run with `perf` and the error profile on (module docs of `railopt::perf`).
#[allow(clippy::needless_range_loop)]
fn profiled_run(study: &railopt::study::Study, args: &BenchArgs) -> Result<Profile, String> {
    use std::fmt::Write;
    let scenario = Scenario::build(study, None, &|name: &str| Err(format!("no file {name}")))
        .map_err(|e| e.to_string())?;
    let mut settings = SimulationSettings::default();
    settings.tolerances = settings.tolerances.scaled(args.tolerance_factor);
    if let Some(max_step) = args.max_step {
        settings.max_step = max_step;
    }
    settings.solver = study::Solver::parse("--solver", &args.solver)?;
    let mut simulation = Simulation::new(scenario, &settings).map_err(|e| e.to_string())?;
    simulation.enable_error_profile();
    let overhead = perf::timer_overhead_ns();
    perf::reset();
    perf::enable(true);
    let start = Instant::now();
    simulation.run_to_end(2000);
    let wall = start.elapsed().as_secs_f64();
    perf::enable(false);
    let snapshot = perf::snapshot();
    let summary = simulation.summary();
    let n = perf::SECTIONS;
    // descendants' timed scopes inside each section: their timer cost is in the parent's sum
    let mut inner = vec![0u64; n];
    for s in 0..n {
        let mut p = parent(s);
        while let Some(q) = p {
            inner[q] += snapshot.counts[s];
            p = parent(q);
        }
    }
    let corrected: Vec<f64> = (0..n)
        .map(|s| (snapshot.nanos[s] as f64 - overhead * inner[s] as f64).max(0.0))
        .collect();
    let mut own = corrected.clone();
    for s in 0..n {
        if let Some(p) = parent(s) {
            own[p] -= corrected[s];
        }
    }
    let rhs = snapshot.counts[perf::Section::Rhs as usize].max(1) as f64;
    let total = corrected[perf::Section::Rhs as usize].max(1.0);
    let labels = [
        "multibody (bodies, spring-dampers, equations of motion)",
        "wheel-rail other (drive, loads to global axes)",
        "track following (projection, frame, irregularities)",
        "contact other (wheel frames, assembly)",
        "contact search, local",
        "contact search, global (sampled)",
        "patch walk (patch average, centre point)",
        "contact point geometry and creepages",
        "Hertz (table, normal force, semi-axes, Kalker coeff.)",
        "Polach (creep forces, spin moment)",
    ];
    let mut text = String::new();
    let _ = writeln!(text, "profile (one more run, timers on: {wall:.3} s wall; timer cost {overhead:.1} ns per scope, subtracted):");
    let _ = writeln!(
        text,
        "  per evaluation: {} accepted + {} rejected steps, {} right-hand sides ({} timed after the equilibrium)",
        summary.steps, summary.rejected_steps, summary.rhs_evaluations, snapshot.counts[0]
    );
    let _ = writeln!(
        text,
        "  per right-hand side {:.3} µs (timers' cost removed):",
        total / rhs / 1000.0
    );
    let mut sections = Vec::new();
    for s in 0..n {
        let per_rhs = own[s] / rhs / 1000.0;
        let calls = snapshot.counts[s] as f64 / rhs;
        let _ = writeln!(
            text,
            "    {:<56} {:>7.3} µs {:>5.1} %  ({:.2} scopes per rhs)",
            labels[s],
            per_rhs,
            100.0 * own[s] / total,
            calls
        );
        sections.push(serde_json::json!({"section": perf::SECTION_NAMES[s], "label": labels[s], "own_us_per_rhs": per_rhs, "share": own[s] / total, "scopes_per_rhs": calls, "raw_ns": snapshot.nanos[s], "scopes": snapshot.counts[s]}));
    }
    let mut json_error = serde_json::Value::Null;
    if let Some(error) = simulation.error_profile() {
        let accepted_total: f64 = error.accepted_sum_sq.iter().sum();
        let rejected_total: f64 = error.rejected_sum_sq.iter().sum();
        let steps: u64 = error.accepted_dominant.iter().sum();
        let rejected: u64 = error.rejected_dominant.iter().sum();
        let mut order: Vec<usize> = (0..error.accepted_sum_sq.len()).collect();
        order.sort_by(|&a, &b| error.accepted_sum_sq[b].total_cmp(&error.accepted_sum_sq[a]));
        let _ = writeln!(text, "  error norm (share of Σ (err_i/sc_i)² over accepted steps; largest term per step; rejected steps):");
        let mut top = Vec::new();
        for &i in order.iter().take(16) {
            let name = simulation.state_component_name(i);
            let share = error.accepted_sum_sq[i] / accepted_total.max(f64::MIN_POSITIVE);
            let dominant = error.accepted_dominant[i] as f64 / steps.max(1) as f64;
            let rejected_share = error.rejected_sum_sq[i] / rejected_total.max(f64::MIN_POSITIVE);
            let rejected_dominant = error.rejected_dominant[i] as f64 / rejected.max(1) as f64;
            let _ = writeln!(text, "    {name:<24} {:>5.1} %  largest in {:>5.1} % of steps | rejected: {:>5.1} %, largest in {:>5.1} %", 100.0 * share, 100.0 * dominant, 100.0 * rejected_share, 100.0 * rejected_dominant);
            top.push(serde_json::json!({"component": name, "accepted_share": share, "accepted_largest": dominant, "rejected_share": rejected_share, "rejected_largest": rejected_dominant}));
        }
        // grouped by body kind and quantity
        let mut groups: std::collections::BTreeMap<String, (f64, f64)> = Default::default();
        for i in 0..error.accepted_sum_sq.len() {
            let name = simulation.state_component_name(i);
            let (body, quantity) = name.split_once('.').unwrap_or((&name, ""));
            let kind: String = body.chars().take_while(|c| !c.is_ascii_digit()).collect();
            let kind = kind.trim_end_matches(['_', ' ']).to_string();
            let entry = groups.entry(format!("{kind}.{quantity}")).or_default();
            entry.0 += error.accepted_sum_sq[i] / accepted_total.max(f64::MIN_POSITIVE);
            entry.1 += error.accepted_dominant[i] as f64 / steps.max(1) as f64;
        }
        let mut groups: Vec<_> = groups.into_iter().collect();
        groups.sort_by(|a, b| b.1 .0.total_cmp(&a.1 .0));
        let _ = writeln!(
            text,
            "  error norm by body kind and quantity (all bodies of the kind):"
        );
        for (name, (share, dominant)) in groups.iter().take(12) {
            let _ = writeln!(
                text,
                "    {name:<24} {:>5.1} %  largest in {:>5.1} % of steps",
                100.0 * share,
                100.0 * dominant
            );
        }
        json_error = serde_json::json!({"top_components": top, "groups": groups.iter().map(|(n, (s, d))| serde_json::json!({"group": n, "accepted_share": s, "accepted_largest": d})).collect::<Vec<_>>()});
    }
    let json = serde_json::json!({
        "wall_s_with_timers": wall, "timer_overhead_ns": overhead, "steps": summary.steps, "rejected_steps": summary.rejected_steps,
        "rhs_evaluations": summary.rhs_evaluations, "timed_rhs": snapshot.counts[0], "us_per_rhs": total / rhs / 1000.0,
        "sections": sections, "error_norm": json_error,
    });
    Ok(Profile { text, json })
}
