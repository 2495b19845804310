//! The GLODS wasm facade (`railopt::wasm::glods::GlodsOptimizer`) gives the same evaluations
//! as the native optimiser (the determinism rule: same evaluations for any worker count).
//!
//! Both targets drive the same run — Branin (Surjanovic & Bingham) on [-5, 10] × [0, 15],
//! Latin-hypercube search and rotated poll (both use the seeded ChaCha8 generator and libm),
//! the RBF surrogate search and the trust-region quadratic step (nalgebra's LU and Cholesky), the
//! budget rule (searching on after convergence), failed evaluations where x1 > 4, a pause
//! and resume halfway — and compare the FNV-1a
//! fingerprint of the evaluation log (ids, points and values bit for bit) with the one
//! below. A second run, Rosenbrock in 5 variables with the default settings, exercises the
//! least-change model of the trust-region step (its Hessian carried in the state across the
//! pause). The native test pins the fingerprint of each native run; the wasm test (Node,
//! `wasm-bindgen-test-runner`) must reproduce it through the JavaScript-facing API.

/// Fingerprint of the native run of `CONFIG` (printed by the native test on mismatch).
const NATIVE_FINGERPRINT: &str = "ace1bbfed0b1b554";

const CONFIG: &str = r#"{"lower": [-5.0, 0.0], "upper": [10.0, 15.0], "budget": 150, "seed": 11,
    "search": "latin_hypercube", "search_points": 6, "poll": "rotated", "polling": {"mode": "complete"},
    "step_tolerance": 1e-3, "stop": "budget", "surrogate": "rbf", "quadratic_model_every": 4,
    "quadratic_trust_region": true}"#;

/// The objective of both runs: Branin, failed (NaN) beyond x1 = 4.
fn objective(x: &[f64]) -> f64 {
    if x[0] > 4.0 {
        f64::NAN
    } else {
        railopt::glods::problems::branin(x)
    }
}

/// Fingerprint of the native 5-variable run of `CONFIG_5D`.
const NATIVE_FINGERPRINT_5D: &str = "2f1433d163d893a2";

/// The defaults of `GlodsConfig::new` (a stored configuration must name the budget rule and the
/// model steps), budget 120, seed 3: 21 points determine a full quadratic in 5 variables, so
/// the least-change model acts over the first 21 evaluations.
const CONFIG_5D: &str = r#"{"lower": [-2.0, -2.0, -2.0, -2.0, -2.0], "upper": [2.0, 2.0, 2.0, 2.0, 2.0],
    "budget": 120, "seed": 3, "stop": "budget", "surrogate": "rbf", "quadratic_model_every": 4,
    "quadratic_trust_region": true}"#;

fn objective_5d(x: &[f64]) -> f64 {
    railopt::glods::problems::rosenbrock(x)
}

/// When a run pauses (stores its state as JSON and restores it), once: the Branin run after
/// its 10th batch, the 5-variable run as soon as the state carries the least-change model.
fn pause_after_ten_batches(batches: usize, _state: &str) -> bool {
    batches == 10
}

fn pause_with_the_least_change_model(_batches: usize, state: &str) -> bool {
    state.contains("\"quadratic_hessian\"")
}

/// Drives the native optimiser to its end, pausing once where `pause` says; the optimiser and
/// whether it paused.
#[cfg(not(target_arch = "wasm32"))]
fn native_run(
    config: &str,
    objective: fn(&[f64]) -> f64,
    pause: fn(usize, &str) -> bool,
) -> (railopt::glods::Glods, bool) {
    use railopt::glods::{EvaluationResult, Glods, GlodsConfig};
    let config: GlodsConfig = serde_json::from_str(config).expect("config");
    let mut glods = Glods::new(config).expect("valid");
    let (mut batches, mut paused) = (0, false);
    loop {
        let batch = glods.ask();
        if batch.points.is_empty() {
            break;
        }
        let results: Vec<EvaluationResult> = batch
            .points
            .iter()
            .map(|p| EvaluationResult {
                id: p.id,
                f: objective(&p.x),
            })
            .collect();
        glods.tell(&results).expect("tell");
        batches += 1;
        let state = glods.state_json();
        if !paused && pause(batches, &state) {
            paused = true;
            glods = Glods::from_state_json(&state).expect("resume");
        }
    }
    (glods, paused)
}

#[cfg(not(target_arch = "wasm32"))]
fn native_fingerprint(glods: &railopt::glods::Glods) -> String {
    format!(
        "{:016x}",
        railopt::glods::optimizer::fingerprint(glods.evaluations())
    )
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn native_run_in_five_variables_matches_the_pinned_fingerprint() {
    use railopt::glods::GlodsConfig;
    let config: GlodsConfig = serde_json::from_str(CONFIG_5D).expect("config");
    let mut defaults = GlodsConfig::new(vec![-2.0; 5], vec![2.0; 5]);
    defaults.budget = 120;
    defaults.seed = 3;
    assert_eq!(config, defaults, "CONFIG_5D must be the default settings");
    let (glods, paused) = native_run(CONFIG_5D, objective_5d, pause_with_the_least_change_model);
    assert!(paused, "the run must pause while the least-change model is in use");
    assert_eq!(glods.evaluations_used(), 120);
    let fingerprint = native_fingerprint(&glods);
    assert_eq!(
        fingerprint, NATIVE_FINGERPRINT_5D,
        "native fingerprint {fingerprint}, pinned {NATIVE_FINGERPRINT_5D}"
    );
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn native_run_matches_the_pinned_fingerprint() {
    let (glods, paused) = native_run(CONFIG, objective, pause_after_ten_batches);
    assert!(paused);
    let fingerprint = native_fingerprint(&glods);
    assert_eq!(glods.evaluations_used(), 150);
    let failed = glods
        .evaluations()
        .iter()
        .filter(|r| r.f == Some(f64::INFINITY))
        .count();
    assert!(failed > 0, "the run must exercise failed evaluations");
    assert_eq!(
        fingerprint, NATIVE_FINGERPRINT,
        "native fingerprint {fingerprint}, pinned {NATIVE_FINGERPRINT}"
    );
}

#[cfg(target_arch = "wasm32")]
mod wasm {
    use super::*;
    use railopt::wasm::glods::GlodsOptimizer;
    use serde::{Deserialize, Serialize};
    use wasm_bindgen::JsValue;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[derive(Deserialize)]
    struct Asked {
        id: u64,
        x: Vec<f64>,
    }

    #[derive(Deserialize)]
    struct AskedBatch {
        points: Vec<Asked>,
    }

    #[derive(Serialize)]
    struct Told {
        id: u64,
        f: Option<f64>,
    }

    /// Drives the facade as the page does (failed evaluations as null, each batch told in
    /// reverse order), pausing once where `pause` says; the optimiser and whether it paused.
    fn facade_run(
        config: &str,
        objective: fn(&[f64]) -> f64,
        pause: fn(usize, &str) -> bool,
    ) -> (GlodsOptimizer, bool) {
        let mut optimizer = GlodsOptimizer::new(config)
            .map_err(JsValue::from)
            .expect("config");
        let (mut batches, mut paused) = (0, false);
        loop {
            let asked: AskedBatch = serde_wasm_bindgen::from_value(
                optimizer.ask().map_err(JsValue::from).expect("ask"),
            )
            .expect("batch shape");
            if asked.points.is_empty() {
                break;
            }
            let mut told: Vec<Told> = asked
                .points
                .iter()
                .map(|p| {
                    let f = objective(&p.x);
                    Told {
                        id: p.id,
                        f: if f.is_finite() { Some(f) } else { None },
                    }
                })
                .collect();
            told.reverse();
            optimizer
                .tell(serde_wasm_bindgen::to_value(&told).expect("values"))
                .map_err(JsValue::from)
                .expect("tell");
            batches += 1;
            let state = optimizer.state_json();
            if !paused && pause(batches, &state) {
                paused = true;
                optimizer = GlodsOptimizer::from_state_json(&state)
                    .map_err(JsValue::from)
                    .expect("resume");
            }
        }
        (optimizer, paused)
    }

    #[wasm_bindgen_test]
    fn facade_reproduces_the_native_evaluations() {
        let (optimizer, paused) = facade_run(CONFIG, objective, pause_after_ten_batches);
        assert!(paused);
        assert!(optimizer.is_finished());
        assert_eq!(optimizer.evaluations_used(), 150);
        assert!(optimizer
            .finish_message()
            .is_some_and(|m| m.contains("150")));
        let fingerprint = optimizer.fingerprint();
        assert_eq!(
            fingerprint, NATIVE_FINGERPRINT,
            "wasm fingerprint {fingerprint}, native {NATIVE_FINGERPRINT}"
        );
    }

    #[wasm_bindgen_test]
    fn facade_reproduces_the_native_evaluations_in_five_variables() {
        let (optimizer, paused) =
            facade_run(CONFIG_5D, objective_5d, pause_with_the_least_change_model);
        assert!(paused, "the run must pause while the least-change model is in use");
        assert_eq!(optimizer.evaluations_used(), 120);
        let fingerprint = optimizer.fingerprint();
        assert_eq!(
            fingerprint, NATIVE_FINGERPRINT_5D,
            "wasm fingerprint {fingerprint}, native {NATIVE_FINGERPRINT_5D}"
        );
    }

    #[wasm_bindgen_test]
    fn bad_config_names_the_field() {
        let error = GlodsOptimizer::new(r#"{"lower": [0.0], "upper": [1.0], "budget": 0}"#)
            .err()
            .expect("budget 0");
        let message: String = js_sys::Error::from(JsValue::from(error)).message().into();
        assert!(message.contains("budget"), "{message}");
    }
}
