//! wasm half of the determinism check (see `track_golden.rs`): the wasm `track_samples` of the
//! golden study, run in Node by wasm-bindgen-test-runner, must give exactly the f64 bit
//! patterns the native build committed in `golden/track_t4_samples.txt`.
//! Run: `CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner cargo test
//! --target wasm32-unknown-unknown --test wasm_track`.
#![cfg(target_arch = "wasm32")]

use serde::Deserialize;
use wasm_bindgen_test::wasm_bindgen_test;

const GOLDEN: &str = include_str!("golden/track_t4_samples.txt");

#[derive(Deserialize)]
struct Samples {
    s_m: Vec<f64>,
    x_m: Vec<f64>,
    y_m: Vec<f64>,
    heading_rad: Vec<f64>,
    curvature_per_m: Vec<f64>,
    cant_rad: Vec<f64>,
    zone: Vec<String>,
    left_lateral_mm: Vec<f64>,
    left_vertical_mm: Vec<f64>,
    right_lateral_mm: Vec<f64>,
    right_vertical_mm: Vec<f64>,
}

fn golden_field(name: &str) -> Vec<String> {
    GOLDEN
        .lines()
        .find_map(|line| {
            line.strip_prefix(name)
                .and_then(|rest| rest.strip_prefix(':'))
        })
        .unwrap_or_else(|| panic!("golden file has no line {name}"))
        .split(',')
        .map(str::to_string)
        .collect()
}

fn compare(name: &str, values: &[f64]) {
    let expected = golden_field(name);
    assert_eq!(
        expected.len(),
        values.len(),
        "{name}: golden has {} samples, wasm {}",
        expected.len(),
        values.len()
    );
    for (index, (e, v)) in expected.iter().zip(values).enumerate() {
        let found = format!("{:016x}", v.to_bits());
        assert_eq!(
            e,
            &found,
            "{name}[{index}]: native {e} ({}), wasm {found} ({v})",
            f64::from_bits(u64::from_str_radix(e, 16).unwrap())
        );
    }
}

#[wasm_bindgen_test]
fn wasm_track_samples_equal_native_bit_for_bit() {
    let study = golden_field("study").join(",").replace("\\n", "\n");
    let value = railopt::wasm::track::track_samples(&study, 1.0)
        .unwrap_or_else(|_| panic!("track_samples failed"));
    let samples: Samples = serde_wasm_bindgen::from_value(value).unwrap();
    compare("s_m", &samples.s_m);
    compare("x_m", &samples.x_m);
    compare("y_m", &samples.y_m);
    compare("heading_rad", &samples.heading_rad);
    compare("curvature_per_m", &samples.curvature_per_m);
    compare("cant_rad", &samples.cant_rad);
    assert_eq!(golden_field("zone"), samples.zone, "zone labels");
    compare("left_lateral_mm", &samples.left_lateral_mm);
    compare("left_vertical_mm", &samples.left_vertical_mm);
    compare("right_lateral_mm", &samples.right_lateral_mm);
    compare("right_vertical_mm", &samples.right_vertical_mm);
    assert!(
        samples.left_vertical_mm.iter().any(|v| v.abs() > 0.1),
        "the golden scenario must carry irregularities"
    );
}

#[wasm_bindgen_test]
fn wasm_validation_reports_paths_and_never_throws() {
    let errors = railopt::wasm::study::validate_study("{\"schema\": 1, ");
    let entries: Vec<std::collections::HashMap<String, String>> =
        serde_wasm_bindgen::from_value(errors).unwrap();
    assert_eq!(entries.len(), 1);
    assert_eq!(entries[0]["path"], "");
    let valid = railopt::wasm::study::validate_study(&railopt::wasm::study::default_study());
    let entries: Vec<std::collections::HashMap<String, String>> =
        serde_wasm_bindgen::from_value(valid).unwrap();
    assert!(
        entries.is_empty(),
        "default study invalid in wasm: {:?}",
        entries
    );
}
