//! `railopt bench-contact [--evaluations N] [--runs R] [--json]`: benchmark of one full contact
//! evaluation of the paper's vehicle (4 wheelsets × 2 wheels × tread and flange candidates,
//! S1002 on 54E1 at 1:40) along a hunting trajectory — see `railopt::contact::workload`.
//! Prints the median over R runs of the wall time per full evaluation. Build with `--release`.

use railopt::contact::workload::ContactWorkload;
use railopt::contact::{ContactModel, ContactSettings, WheelsetGeometry};
use railopt::profile::{RailProfile, WheelProfile};
use std::process::ExitCode;
use std::time::Instant;

/// CPU time of this process in ns (Linux `/proc/self/schedstat`), so that a loaded machine's
/// waiting time can be told apart from the work; `None` elsewhere.
fn cpu_time_ns() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/schedstat").ok()?;
    text.split_whitespace().next()?.parse::<f64>().ok()
}

pub fn run(evaluations: usize, runs: usize, json: bool) -> ExitCode {
    let model = match ContactModel::new(
        WheelProfile::s1002(),
        RailProfile::uic54_54e1(),
        WheelsetGeometry::standard(0.45, 40.0),
        ContactSettings::default(),
    ) {
        Ok(model) => model,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    let mut workload = match ContactWorkload::new(model) {
        Ok(w) => w,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    // warm-up: fills the caches as a running simulation would
    let _ = workload.run(evaluations.min(1000));
    let searches_before = workload.global_searches();
    let mut per_evaluation_ns = Vec::with_capacity(runs);
    let mut cpu_ns = Vec::with_capacity(runs);
    let mut checksum = 0.0;
    for _ in 0..runs.max(1) {
        let cpu_start = cpu_time_ns();
        let start = Instant::now();
        checksum += workload.run(evaluations);
        per_evaluation_ns.push(start.elapsed().as_secs_f64() * 1e9 / evaluations as f64);
        if let (Some(a), Some(b)) = (cpu_start, cpu_time_ns()) {
            cpu_ns.push((b - a) / evaluations as f64);
        }
    }
    cpu_ns.sort_by(f64::total_cmp);
    let cpu_median = cpu_ns.get(cpu_ns.len() / 2).copied();
    let searches = workload.global_searches() - searches_before;
    let mut sorted = per_evaluation_ns.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let wheel_evaluations = (evaluations * runs.max(1) * 8) as f64;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "evaluations_per_run": evaluations,
                "runs": runs,
                "median_ns_per_full_evaluation": median,
                "runs_ns_per_full_evaluation": per_evaluation_ns,
                "median_cpu_ns_per_full_evaluation": cpu_median,
                "global_search_fraction_per_wheel": searches as f64 / wheel_evaluations,
                "checksum": checksum,
            })
        );
    } else {
        println!("contact evaluation, 4 wheelsets × 2 wheels × tread/flange (S1002 / 54E1 1:40)");
        println!(
            "  {evaluations} evaluations × {runs} runs; per full evaluation: median {median:.0} ns"
        );
        if let Some(cpu) = cpu_median {
            println!("  CPU time per full evaluation: median {cpu:.0} ns (wall minus waiting on a loaded machine)");
        }
        println!(
            "  runs (ns): {}",
            per_evaluation_ns
                .iter()
                .map(|v| format!("{v:.0}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!(
            "  global searches: {:.2} % of wheel evaluations",
            100.0 * searches as f64 / wheel_evaluations
        );
        println!(
            "  projected for 300 000 evaluations: {:.2} s",
            median * 3e5 * 1e-9
        );
    }
    ExitCode::SUCCESS
}
