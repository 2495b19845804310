//! wasm half of the simulation determinism check (see `simulate_golden.rs`): the same short
//! run compiled to wasm32 and run in Node by wasm-bindgen-test-runner must give the fingerprint
//! the native build committed — same steps, same evaluations, same bits in every sample.
//! Run: `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner cargo test
//! --target wasm32-unknown-unknown --test wasm_simulate`.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::wasm_bindgen_test;

#[path = "common/simulate_fingerprint.rs"]
mod simulate_fingerprint;

const GOLDEN: &str = include_str!("golden/simulate_short.txt");

#[wasm_bindgen_test]
fn short_run_gives_the_native_fingerprint() {
    assert_eq!(simulate_fingerprint::fingerprint(), GOLDEN.trim());
}

/// DOP853 and ROS3P give the native fingerprints too (`simulate_golden.rs`).
#[wasm_bindgen_test]
fn other_solvers_give_the_native_fingerprints() {
    use railopt::study::Solver;
    let dop853 = include_str!("golden/simulate_short_dop853.txt");
    let ros3p = include_str!("golden/simulate_short_ros3p.txt");
    assert_eq!(
        simulate_fingerprint::fingerprint_with(Some(Solver::Dop853), 200),
        dop853.trim()
    );
    assert_eq!(
        simulate_fingerprint::fingerprint_with(Some(Solver::Ros3p), 150),
        ros3p.trim()
    );
}

/// The page's facade: built from study JSON and a design point, advanced in chunks with
/// progress, the channels CSV in the CONTRACTS.md format; a wrong design point is refused.
#[wasm_bindgen_test]
fn simulation_run_facade_advances_in_chunks_and_exports_channels() {
    use railopt::wasm::simulate::SimulationRun;
    let mut study = railopt::study::default_study();
    study.track.repeats = 1;
    let json = railopt::study::to_json(&study);
    assert!(
        SimulationRun::new(&json, Some(vec![1e6])).is_err(),
        "x with 1 value for 4 design variables"
    );
    let mut run = SimulationRun::new(&json, Some(vec![1e6, 1e6, 1e6, 0.5])).expect("run");
    let first = run.advance(20);
    let second = run.advance(20);
    assert!(
        first > 0.0 && second > first && second < 1.0,
        "progress {first} then {second}"
    );
    assert_eq!(run.progress(), second);
    let csv = run.channels_csv().expect("csv");
    let header = csv.lines().find(|l| !l.starts_with('#')).expect("header");
    assert!(
        header.starts_with("s,t,zone,ay_bogie_w1,az_bogie_w1,"),
        "{header}"
    );
    assert!(csv.lines().count() > 3);
}
