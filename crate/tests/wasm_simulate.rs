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
