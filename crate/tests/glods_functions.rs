#![cfg(not(target_arch = "wasm32"))]
//! GLODS on test functions with known global minima (issue 6, "What must be shown"; minima
//! from `shared/reference/glods.md`, Surjanovic & Bingham's Virtual Library of Simulation
//! Experiments): the best value must be within 1e-4 of the global minimum (relative, or
//! absolute when |f*| < 1) within the stated budget, and on six-hump camel and Shekel more
//! than one local minimiser must remain active.
//!
//! Settings: 2^n-centres search after 3 unsuccessful iterations, complete coordinate poll,
//! simple decrease, α0 = 0.1, r0 = 0.2, γ = 1 (no expansion: radii stay r0, so distinct basins
//! keep their own active point), β = 0.5, step tolerance 1e-6, seed 0.

use railopt::glods::{problems, run, GlodsConfig, NoObserver};

/// Budget per function (evaluations); each is about twice what the run needs.
fn budget_for(name: &str) -> usize {
    match name {
        "branin" => 300,
        "six_hump_camel" => 250,
        "goldstein_price" => 100,
        "hartmann3" => 400,
        "hartmann6" => 1400,
        "shekel5" | "shekel7" | "shekel10" => 150,
        "shubert" => 650,
        other => panic!("no budget for {other}"),
    }
}

fn settings(lower: Vec<f64>, upper: Vec<f64>, budget: usize) -> GlodsConfig {
    let mut config = GlodsConfig::new(lower, upper);
    config.budget = budget;
    config.expansion = 1.0;
    config.step_tolerance = 1e-6;
    config
}

#[test]
fn best_value_within_1e4_of_global_minimum() {
    let mut failures = Vec::new();
    for problem in problems::issue_problems() {
        let budget = budget_for(&problem.name);
        let config = settings(problem.lower.clone(), problem.upper.clone(), budget);
        let objective = problem.objective;
        let result = run(config, &move |x: &[f64]| objective(x), 1, &mut NoObserver).expect("valid settings");
        let minimum = problem.global_minimum.expect("known minimum");
        let (x, best) = result.best.clone().expect("finite values");
        let tolerance = 1e-4 * minimum.abs().max(1.0);
        let line = format!(
            "{}: best {best:.7} at {x:?} after {} evaluations (budget {budget}), global minimum {minimum}, \
             difference {:.2e}, tolerance {tolerance:.1e}, {} active",
            problem.name,
            result.evaluations,
            best - minimum,
            result.active_points.len()
        );
        println!("{line}");
        if !(best - minimum <= tolerance) || best < minimum - tolerance {
            failures.push(line);
        }
    }
    assert!(failures.is_empty(), "not within 1e-4:\n{}", failures.join("\n"));
}

/// Six-hump camel has two global minimisers ±(0.0898, −0.7126) and four more local ones;
/// Shekel has 5, 7 or 10 wells. More than one must remain active.
#[test]
fn several_local_minimisers_stay_active() {
    for problem in problems::issue_problems() {
        if !(problem.name == "six_hump_camel" || problem.name.starts_with("shekel")) {
            continue;
        }
        let config = settings(problem.lower.clone(), problem.upper.clone(), budget_for(&problem.name));
        let objective = problem.objective;
        let result = run(config, &move |x: &[f64]| objective(x), 1, &mut NoObserver).expect("valid settings");
        let active = &result.active_points;
        assert!(active.len() > 1, "{}: only {} active point(s): {active:?}", problem.name, active.len());
        // The active points are distinct points of the box.
        for (i, a) in active.iter().enumerate() {
            for b in &active[i + 1..] {
                assert!(a.x != b.x, "{}: duplicate active point {:?}", problem.name, a.x);
            }
        }
        println!("{}: {} active, best two f = {:.4}, {:.4}", problem.name, active.len(), active[0].f, active[1].f);
    }
}

/// On six-hump camel both global minimisers are found and kept as separate active points.
#[test]
fn six_hump_camel_keeps_both_global_minimisers() {
    let problem = problems::issue_problems().into_iter().find(|p| p.name == "six_hump_camel").expect("listed");
    let mut config = settings(problem.lower.clone(), problem.upper.clone(), 3000);
    config.step_tolerance = 1e-4;
    let result = run(config, &|x: &[f64]| problems::six_hump_camel(x), 1, &mut NoObserver).expect("valid settings");
    for target in [[0.0898, -0.7126], [-0.0898, 0.7126]] {
        let nearest = result
            .active_points
            .iter()
            .map(|a| ((a.x[0] - target[0]).hypot(a.x[1] - target[1]), a.f))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("active points");
        assert!(
            nearest.0 < 1e-2 && (nearest.1 + 1.031628).abs() < 1e-4,
            "minimiser {target:?}: nearest active point at distance {:.3e}, f = {}",
            nearest.0,
            nearest.1
        );
    }
}
