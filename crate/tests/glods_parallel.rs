#![cfg(not(target_arch = "wasm32"))]
//! Determinism of GLODS: the same seed gives the same evaluations in the same
//! order for W = 1, 2 and 8 workers whatever order the evaluations finish in; a run paused,
//! serialised, restored and resumed continues exactly as an uninterrupted one; a region where
//! every value is infinite ends at the budget with a clear message; the cache never pays twice.

use std::time::Duration;

use railopt::glods::{
    problems, run, EvaluationRecord, EvaluationResult, FinishReason, Glods, GlodsConfig,
    NoObserver, PollDirections, Polling, SearchStrategy,
};

fn log_of(records: &[EvaluationRecord]) -> Vec<(u64, u64, Vec<u64>, u64)> {
    records
        .iter()
        .map(|r| {
            (
                r.id,
                r.batch,
                r.x.iter().map(|v| v.to_bits()).collect(),
                r.f.map_or(0, f64::to_bits),
            )
        })
        .collect()
}

/// An objective whose evaluations take a pseudo-random 0–300 µs, so with several workers they
/// finish out of order.
fn jittered(x: &[f64]) -> f64 {
    let hash = x
        .iter()
        .fold(0u64, |h, v| h.rotate_left(13) ^ v.to_bits())
        .wrapping_mul(0x9E37_79B9_7F4A_7C15);
    std::thread::sleep(Duration::from_micros(hash % 300));
    problems::hartmann3(x)
}

fn config_for(search: SearchStrategy, poll: PollDirections, min_poll_batch: usize) -> GlodsConfig {
    let mut config = GlodsConfig::new(vec![0.0; 3], vec![1.0; 3]);
    config.budget = 160;
    config.seed = 42;
    config.search = search;
    config.poll = poll;
    config.min_poll_batch = min_poll_batch;
    config.step_tolerance = 1e-6;
    // Complete polling: batches of whole poll sets (several centres with min_poll_batch).
    config.polling = Polling::Complete;
    config
}

#[test]
fn same_seed_same_evaluations_for_one_two_and_eight_workers() {
    let cases = [
        (SearchStrategy::TwoNCentres, PollDirections::Coordinate, 0),
        (SearchStrategy::Random, PollDirections::Rotated, 0),
        (
            SearchStrategy::LatinHypercube,
            PollDirections::Coordinate,
            8,
        ),
        (SearchStrategy::Sobol, PollDirections::Coordinate, 0),
    ];
    for (search, poll, min_poll_batch) in cases {
        let mut logs = Vec::new();
        for workers in [1, 2, 8] {
            let result = run(
                config_for(search, poll, min_poll_batch),
                &jittered,
                workers,
                &mut NoObserver,
            )
            .expect("run");
            assert_eq!(
                result.evaluations, 160,
                "{search:?} W={workers}: budget spent"
            );
            logs.push((
                workers,
                log_of(result.glods.evaluations()),
                result.best.clone(),
                result.rounds,
            ));
        }
        for (workers, log, best, rounds) in &logs[1..] {
            assert_eq!(
                log.len(),
                logs[0].1.len(),
                "{search:?}: W={workers} log length"
            );
            for (k, (a, b)) in logs[0].1.iter().zip(log).enumerate() {
                assert_eq!(
                    a, b,
                    "{search:?} {poll:?}: evaluation {k} differs between W=1 and W={workers}"
                );
            }
            assert_eq!(best, &logs[0].2, "{search:?}: best differs for W={workers}");
            println!("{search:?} {poll:?} min_poll_batch {min_poll_batch}: W={workers} same 160 evaluations in {rounds} rounds (W=1: {})", logs[0].3);
        }
    }
}

/// Drives a run by hand: asks, tells results in reverse order, and every `pause_every` batches
/// stores the state as JSON and restores it (once in the middle of a half-told batch).
fn drive(
    config: GlodsConfig,
    objective: fn(&[f64]) -> f64,
    pause_every: Option<u64>,
) -> (Vec<(u64, u64, Vec<u64>, u64)>, Vec<String>) {
    let mut stored_states = Vec::new();
    let mut glods = Glods::new(config).expect("config");
    let mut batches = 0;
    loop {
        let batch = glods.ask();
        if batch.points.is_empty() {
            break;
        }
        let mut results: Vec<EvaluationResult> = batch
            .points
            .iter()
            .map(|p| EvaluationResult {
                id: p.id,
                f: objective(&p.x),
            })
            .collect();
        results.reverse();
        batches += 1;
        match pause_every {
            Some(every) if batches % every == 0 && results.len() > 1 => {
                let (first, rest) = results.split_at(1);
                glods.tell(first).expect("tell first");
                let stored = serde_json::to_string(&glods).expect("serialise");
                glods = serde_json::from_str(&stored).expect("restore");
                stored_states.push(stored);
                // Asking again gives exactly the points still waiting.
                let again = glods.ask();
                assert_eq!(again.points.len(), rest.len(), "re-ask after restore");
                glods.tell(rest).expect("tell rest");
            }
            _ => glods.tell(&results).expect("tell"),
        }
        if let Some(every) = pause_every {
            if batches % every == 1 {
                let stored = glods.state_json();
                glods = Glods::from_state_json(&stored).expect("restore from state_json");
                stored_states.push(stored);
            }
        }
    }
    (log_of(glods.evaluations()), stored_states)
}

#[test]
fn paused_stored_and_resumed_run_continues_identically() {
    let mut config = GlodsConfig::new(vec![-5.0, 0.0], vec![10.0, 15.0]);
    config.budget = 200;
    config.seed = 7;
    config.search = SearchStrategy::Halton;
    config.poll = PollDirections::Rotated;
    config.step_tolerance = 1e-7;
    let (straight, _) = drive(config.clone(), problems::branin, None);
    let (resumed, _) = drive(config, problems::branin, Some(3));
    assert_eq!(straight.len(), 200);
    for (k, (a, b)) in straight.iter().zip(&resumed).enumerate() {
        assert_eq!(
            a, b,
            "evaluation {k}: resumed run differs from the uninterrupted one"
        );
    }
    assert_eq!(straight.len(), resumed.len());
}

/// In five or more variables the trust-region step keeps the least-change model's Hessian in
/// the state (`quadratic_hessian`); a run stored and restored while it is in use continues as
/// the uninterrupted run (Rosenbrock in 5 variables: 21 points determine a full quadratic, so
/// the least-change model acts over the first 21 evaluations).
#[test]
fn paused_run_in_five_variables_keeps_the_least_change_model() {
    let mut config = GlodsConfig::new(vec![-2.0; 5], vec![2.0; 5]);
    config.budget = 120;
    config.seed = 3;
    let (straight, _) = drive(config.clone(), problems::rosenbrock, None);
    let (resumed, states) = drive(config, problems::rosenbrock, Some(2));
    assert!(
        states.iter().any(|s| s.contains("\"quadratic_hessian\"")),
        "no stored state held the model's Hessian"
    );
    assert_eq!(straight.len(), 120);
    assert_eq!(straight, resumed);
}

#[test]
fn all_infinite_region_ends_at_the_budget_with_a_clear_message() {
    let mut config = GlodsConfig::new(vec![0.0; 4], vec![1.0; 4]);
    config.budget = 300;
    let result = run(config, &|_: &[f64]| f64::INFINITY, 2, &mut NoObserver).expect("run");
    assert_eq!(result.evaluations, 300);
    assert_eq!(
        result.finish_reason,
        FinishReason::BudgetAllFailed { evaluations: 300 }
    );
    let message = result.finish_reason.to_string();
    assert!(
        message.contains("without a single finite value"),
        "message: {message}"
    );
    assert!(result.best.is_none() && result.active_points.is_empty());
    println!("{message}");
}

/// Failed evaluations (NaN or +∞) over half of the box neither stall the run nor hide the
/// minimum in the other half: Branin's minimiser (π, 2.275) is in x1 < 5.
#[test]
fn failed_evaluations_are_recorded_and_skipped() {
    let mut config = GlodsConfig::new(vec![-5.0, 0.0], vec![10.0, 15.0]);
    config.budget = 400;
    config.expansion = 1.0;
    config.step_tolerance = 1e-6;
    let objective = |x: &[f64]| {
        if x[0] > 5.0 {
            f64::NAN
        } else if x[1] > 12.0 {
            f64::INFINITY
        } else {
            problems::branin(x)
        }
    };
    let result = run(config, &objective, 3, &mut NoObserver).expect("run");
    let failed = result
        .glods
        .evaluations()
        .iter()
        .filter(|r| r.f == Some(f64::INFINITY))
        .count();
    let (x, f) = result.best.expect("finite values");
    assert!(failed > 0, "some evaluations failed");
    assert!(
        (f - 0.397887).abs() < 1e-4,
        "best {f} at {x:?}, Branin minimum 0.397887 at (π, 2.275)"
    );
    assert!(
        result.glods.stored_points().iter().all(|p| p.f.is_finite()),
        "no failed point merged"
    );
    println!("{failed} failed evaluations recorded; best {f:.6} at {x:?}");
}

#[test]
fn cache_never_evaluates_a_point_twice() {
    let mut config = GlodsConfig::new(vec![0.0; 2], vec![1.0; 2]);
    config.budget = 600;
    config.step_tolerance = 1e-9;
    let result = run(
        config,
        &|x: &[f64]| problems::six_hump_camel(&[6.0 * x[0] - 3.0, 4.0 * x[1] - 2.0]),
        1,
        &mut NoObserver,
    )
    .expect("run");
    let mut keys: Vec<Vec<u64>> = result
        .glods
        .evaluations()
        .iter()
        .map(|r| r.y.iter().map(|v| v.to_bits()).collect())
        .collect();
    let total = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(
        keys.len(),
        total,
        "{} of {total} evaluations repeat an earlier point",
        total - keys.len()
    );
}

#[test]
fn tell_rejects_unknown_and_repeated_ids() {
    let mut glods = Glods::new(GlodsConfig::reference(vec![0.0], vec![1.0])).expect("config");
    let batch = glods.ask();
    assert_eq!(batch.points.len(), 3, "centre and two vertices");
    let unknown = glods
        .tell(&[EvaluationResult { id: 99, f: 1.0 }])
        .expect_err("unknown id");
    assert!(unknown.to_string().contains("99"), "{unknown}");
    glods
        .tell(&[EvaluationResult { id: 0, f: 1.0 }])
        .expect("first");
    let repeated = glods
        .tell(&[EvaluationResult { id: 0, f: 1.0 }])
        .expect_err("repeated id");
    assert!(repeated.to_string().contains("already"), "{repeated}");
}

#[test]
fn invalid_settings_name_the_field() {
    let mut config = GlodsConfig::new(vec![0.0, 1.0], vec![1.0, 1.0]);
    let error = Glods::new(config.clone()).expect_err("empty range");
    assert!(error.to_string().starts_with("bounds[1]"), "{error}");
    config.upper[1] = 2.0;
    config.contraction = 1.5;
    let error = Glods::new(config).expect_err("contraction");
    assert!(error.to_string().starts_with("contraction"), "{error}");
}
