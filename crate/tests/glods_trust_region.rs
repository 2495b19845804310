#![cfg(not(target_arch = "wasm32"))]
//! The trust-region quadratic step (`glods::quadratic::trust_region_point`, with the
//! optimiser's radius update and geometry points) follows a curved valley that the
//! coordinate poll and the plain model point of the fitted ball cannot. Rosenbrock's function
//! in 5-D on its usual box [−5, 10]^5 (Surjanovic & Bingham, Virtual Library of Simulation
//! Experiments; minimum 0 at (1, …, 1), checked in `problems::tests`) has a valley that bends
//! through all five variables.

use railopt::glods::{problems, run, GlodsConfig, NoObserver};

fn best_value(config: GlodsConfig) -> f64 {
    let objective = |x: &[f64]| problems::rosenbrock(x);
    let result = run(config, &objective, 1, &mut NoObserver).expect("valid settings");
    result.best.expect("finite").1
}

/// At 1000 evaluations the default run is at the minimum to 1e-8 (measured 4e-14); with
/// `quadratic_trust_region: false` (the model point of the fitted ball, every 4 evaluations)
/// the same run is still in the valley (measured f = 2.6).
#[test]
fn the_trust_region_step_follows_rosenbrocks_valley_to_the_minimum() {
    let mut config = GlodsConfig::new(vec![-5.0; 5], vec![10.0; 5]);
    config.budget = 1000;
    let trust = best_value(config.clone());
    config.quadratic_trust_region = false;
    let plain = best_value(config);
    assert!(trust < 1e-8, "trust region: f = {trust:e}");
    assert!(plain > 1e-2, "plain model point: f = {plain:e}");
}
