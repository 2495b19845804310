//! The run budget in wasm: the wall clock there is JavaScript's (`std::time::Instant` panics on
//! wasm32), and a study's `run.budget` reaches the page's `SimulationRun`, whose run then ends
//! as a result with the reason instead of running on.
//! Run: `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner cargo test
//! --target wasm32-unknown-unknown --test wasm_run_budget`.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test]
fn a_page_run_past_its_wall_clock_budget_ends_with_that_reason() {
    use railopt::wasm::simulate::SimulationRun;
    let mut study = railopt::study::default_study();
    study.track.repeats = 1;
    study.run.budget = Some(railopt::study::RunBudget {
        steps_per_simulated_second: None,
        wall_seconds: Some(1e-6),
    });
    let json = railopt::study::to_json(&study);
    let mut run = SimulationRun::new(&json, None).expect("run");
    let mut calls = 0;
    while !run.is_finished() {
        run.advance(100_000);
        calls += 1;
        assert!(calls < 10, "the run did not end on its budget");
    }
    let summary = run.summary().expect("summary");
    let text: String = js_sys::JSON::stringify(&summary).expect("JSON").into();
    assert!(text.contains("wall-clock budget exhausted"), "{text}");
    assert!(text.contains("\"kind\":\"wall_clock\""), "{text}");
    assert!(text.contains("\"derailed\":true"), "{text}");
}
