#![cfg(not(target_arch = "wasm32"))]
//! GLODS spends its whole budget: with railopt's defaults (`stop: budget`) a run whose active
//! points have all converged keeps searching (surrogate and space-filling points) and opens
//! new basins; only `stop: converged` ends it at the step tolerance. The functions are the
//! published test functions of `glods::problems` (Surjanovic & Bingham's Virtual Library of
//! Simulation Experiments; minima checked in `problems::tests`).

use railopt::glods::{
    problems, run, FinishReason, Glods, GlodsConfig, NoObserver, StopRule, SurrogateSearch,
};

fn evaluate(config: GlodsConfig, f: fn(&[f64]) -> f64) -> railopt::glods::RunResult {
    run(config, &move |x: &[f64]| f(x), 1, &mut NoObserver).expect("valid settings")
}

/// The functions on which the defaults used to stop early in a local minimum (Goldstein–Price
/// at 30, Levy, Colville, Rastrigin): each run now spends its 300 evaluations and ends on the
/// budget; with `stop: converged` the same run ends earlier, at the tolerance, on the three
/// that converge within 300 (Colville's curved valley still has steps above it at 300).
#[test]
fn a_default_run_spends_its_whole_budget_and_only_stop_converged_ends_it_early() {
    let cases: [(&str, fn(&[f64]) -> f64, f64, f64, usize, bool); 4] = [
        (
            "goldstein_price",
            problems::goldstein_price,
            -2.0,
            2.0,
            2,
            true,
        ),
        ("levy", problems::levy, -10.0, 10.0, 4, true),
        ("colville", problems::colville, -10.0, 10.0, 4, false),
        ("rastrigin", problems::rastrigin, -5.12, 5.12, 3, true),
    ];
    for (name, f, low, high, n, converges) in cases {
        let mut config = GlodsConfig::new(vec![low; n], vec![high; n]);
        config.budget = 300;
        let spent = evaluate(config.clone(), f);
        assert_eq!(spent.evaluations, 300, "{name}: evaluations");
        assert!(
            matches!(
                spent.finish_reason,
                FinishReason::Budget { evaluations: 300 }
            ),
            "{name}: {:?}",
            spent.finish_reason
        );
        config.stop = StopRule::Converged;
        let converged = evaluate(config, f);
        let stopped_early = converged.evaluations < 300
            && matches!(converged.finish_reason, FinishReason::StepTolerance { .. });
        assert!(
            stopped_early == converges,
            "{name}: stop converged gave {} evaluations, {:?}",
            converged.evaluations,
            converged.finish_reason
        );
        let best_budget = spent.best.as_ref().expect("finite").1;
        let best_converged = converged.best.as_ref().expect("finite").1;
        // Where `converged` stops early the budget run has not lost what it found: it is as
        // close to the minimum in the sense of the benchmark's data profiles (Moré & Wild 2009,
        // τ = 1e-5: f ≤ f* + τ (f0 − f*), f0 at the box centre, f* published). The two runs
        // part once the best point has converged (the budget run then searches every
        // iteration), so the last digits of their polish differ: Goldstein–Price ends at
        // 3.00000045 on budget against 3.00000004 converged, both far inside 3 + 1e-5 (f0 − 3).
        // Colville, which neither stops, shows the budget rule's known cost (README "Not
        // done"): its polish slows — 3.6e-4 against 9.9e-7 with `converged` at 300.
        if converges {
            let f_star = if name == "goldstein_price" { 3.0 } else { 0.0 };
            let f0 = f(&vec![0.5 * (low + high); n]);
            let solved = |best: f64| best <= f_star + 1e-5 * (f0 - f_star);
            assert!(
                !solved(best_converged) || solved(best_budget),
                "{name}: the longer run lost its best: {best_budget} against {best_converged}"
            );
        }
    }
}

/// Two basins on [0, 1]²: a wide, shallow one around (0.45, 0.55) with minimum 1 that holds the
/// box centre (where GLODS starts), and a narrow, deep one around (0.9, 0.12) with minimum 0
/// (f < 1 only within 0.05 of it, 0.8 % of the box).
fn two_basins(x: &[f64]) -> f64 {
    let wide = 1.0 + 4.0 * ((x[0] - 0.45).powi(2) + (x[1] - 0.55).powi(2));
    let narrow = 400.0 * ((x[0] - 0.9).powi(2) + (x[1] - 0.12).powi(2));
    wide.min(narrow)
}

/// The run converges first in the worse basin; `stop: converged` ends there (f = 1), while the
/// default goes on searching, finds the deep basin (f < 1e-3) and reports both minimisers as
/// active points, each with its basin of evaluations.
#[test]
fn after_converging_in_the_worse_basin_the_search_finds_the_second_one() {
    let mut config = GlodsConfig::new(vec![0.0; 2], vec![1.0; 2]);
    config.budget = 400;
    let mut stopping = config.clone();
    stopping.stop = StopRule::Converged;
    let early = evaluate(stopping, two_basins);
    let (_, early_best, _) = early.glods.best().expect("finite");
    assert!(
        (early_best - 1.0).abs() < 1e-5,
        "the early stop is in the wide basin: f = {early_best}"
    );
    let full = evaluate(config, two_basins);
    let (x, best, found_at) = full.glods.best().expect("finite");
    assert!(best < 1e-3, "deep basin not found: f = {best} at {x:?}");
    assert!(
        found_at as usize > early.evaluations,
        "found at evaluation {found_at}, after the {} the early stop used",
        early.evaluations
    );
    let minima = full.glods.active_points();
    let near =
        |p: &[f64], c: [f64; 2]| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() < 0.02;
    let deep = minima
        .iter()
        .find(|m| near(&m.x, [0.9, 0.12]))
        .expect("deep minimiser active");
    let wide = minima
        .iter()
        .find(|m| near(&m.x, [0.45, 0.55]))
        .expect("wide minimiser active");
    assert!(deep.f < wide.f && (wide.f - 1.0).abs() < 1e-4);
    assert!(
        wide.converged,
        "the wide basin was resolved to the tolerance"
    );
    assert!(deep.basin_evaluations >= 1 && wide.basin_evaluations >= 10);
    let basins: usize = minima.iter().map(|m| m.basin_evaluations).sum();
    let finite = full
        .glods
        .evaluations()
        .iter()
        .filter(|r| r.f.is_some_and(f64::is_finite))
        .count();
    assert_eq!(
        basins, finite,
        "every finite evaluation belongs to exactly one basin"
    );
}

/// A state stored before the budget rule and the surrogate existed (no `stop`, `surrogate`,
/// `quadratic_model_every` in its configuration) continues as it would have: converged-stop,
/// no model steps.
#[test]
fn a_state_stored_without_the_new_settings_continues_with_the_old_algorithm() {
    let mut config = GlodsConfig::new(vec![-5.0, 0.0], vec![10.0, 15.0]);
    config.budget = 50;
    let mut glods = Glods::new(config).expect("config");
    let batch = glods.ask();
    let results: Vec<_> = batch
        .points
        .iter()
        .map(|p| railopt::glods::EvaluationResult {
            id: p.id,
            f: problems::branin(&p.x),
        })
        .collect();
    glods.tell(&results).expect("tell");
    let mut state: serde_json::Value = serde_json::from_str(&glods.state_json()).expect("json");
    let stored = state["config"].as_object_mut().expect("config object");
    for key in ["stop", "surrogate", "quadratic_model_every"] {
        assert!(stored.remove(key).is_some(), "{key} is part of the state");
    }
    let restored = Glods::from_state_json(&state.to_string()).expect("old state reads");
    assert_eq!(restored.config().stop, StopRule::Converged);
    assert_eq!(restored.config().surrogate, SurrogateSearch::None);
    assert_eq!(restored.config().quadratic_model_every, 0);
}
