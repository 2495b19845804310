//! The GLODS wasm facade (`railopt::wasm::glods::GlodsOptimizer`) gives the same evaluations
//! as the native optimiser (the determinism rule: same evaluations for any worker count).
//!
//! Both targets drive the same run — Branin (Surjanovic & Bingham) on [-5, 10] × [0, 15],
//! Latin-hypercube search and rotated poll (both use the seeded ChaCha8 generator and libm),
//! the RBF surrogate search and the trust-region quadratic step (nalgebra's LU and Cholesky), the
//! budget rule (searching on after convergence), failed evaluations where x1 > 4, a pause
//! and resume halfway — and compare the FNV-1a
//! fingerprint of the evaluation log (ids, points and values bit for bit) with the one
//! below. The native test pins the fingerprint of the native run; the wasm test (Node,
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

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn native_run_matches_the_pinned_fingerprint() {
    use railopt::glods::{EvaluationResult, Glods, GlodsConfig};
    let config: GlodsConfig = serde_json::from_str(CONFIG).expect("config");
    let mut glods = Glods::new(config).expect("valid");
    let mut batches = 0;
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
        if batches == 10 {
            glods = Glods::from_state_json(&glods.state_json()).expect("resume");
        }
    }
    let fingerprint = format!(
        "{:016x}",
        railopt::glods::optimizer::fingerprint(glods.evaluations())
    );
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

    #[wasm_bindgen_test]
    fn facade_reproduces_the_native_evaluations() {
        let mut optimizer = GlodsOptimizer::new(CONFIG)
            .map_err(JsValue::from)
            .expect("config");
        let mut batches = 0;
        loop {
            let asked: AskedBatch = serde_wasm_bindgen::from_value(
                optimizer.ask().map_err(JsValue::from).expect("ask"),
            )
            .expect("batch shape");
            if asked.points.is_empty() {
                break;
            }
            // Failed evaluations travel as null, as the page sends them; tell in reverse order.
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
            if batches == 10 {
                optimizer = GlodsOptimizer::from_state_json(&optimizer.state_json())
                    .map_err(JsValue::from)
                    .expect("resume");
            }
        }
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
    fn bad_config_names_the_field() {
        let error = GlodsOptimizer::new(r#"{"lower": [0.0], "upper": [1.0], "budget": 0}"#)
            .err()
            .expect("budget 0");
        let message: String = js_sys::Error::from(JsValue::from(error)).message().into();
        assert!(message.contains("budget"), "{message}");
    }
}
