//! Determinism of the contact, native against wasm: the benchmark workload (four wheelsets,
//! 300 evaluations from cold caches) and the equivalent conicity of S1002/54E1 at 1:40 must give
//! exactly the f64 bit patterns in `golden/contact_workload.txt`, natively (`cargo test --test
//! contact_golden`) and as wasm in Node (`CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=
//! wasm-bindgen-test-runner cargo test --target wasm32-unknown-unknown --test contact_golden`).
//! Regenerate natively with `RAILOPT_UPDATE_GOLDEN=1` after an intended change of the numbers.

use railopt::contact::conicity::{equivalent_conicity, RollMode};
use railopt::contact::workload::ContactWorkload;
use railopt::contact::{ContactModel, ContactSettings, WheelsetGeometry};
use railopt::profile::{RailProfile, WheelProfile};

const GOLDEN: &str = include_str!("golden/contact_workload.txt");

fn figures() -> Vec<(&'static str, f64)> {
    let model = ContactModel::new(
        WheelProfile::s1002(),
        RailProfile::uic54_54e1(),
        WheelsetGeometry::standard(0.45, 40.0),
        ContactSettings::default(),
    )
    .expect("model");
    let conicity = equivalent_conicity(&model, 0.003, RollMode::Free).expect("conicity");
    let mut workload = ContactWorkload::new(model).expect("workload");
    let checksum = workload.run(300);
    vec![
        ("checksum", checksum),
        ("equivalent_conicity_3mm", conicity),
    ]
}

fn render(figures: &[(&str, f64)]) -> String {
    figures
        .iter()
        .map(|(name, value)| format!("{name}:{:016x} # {value:e}\n", value.to_bits()))
        .collect()
}

fn check() {
    let figures = figures();
    // physics sanity first: a new S1002/54E1 pair has γe of the order 0.1–0.3 (EN 15302)
    let conicity = figures[1].1;
    assert!(conicity > 0.1 && conicity < 0.3, "γe {conicity}");
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("RAILOPT_UPDATE_GOLDEN").is_some() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/golden/contact_workload.txt"
        );
        std::fs::write(path, render(&figures)).expect("writes golden");
        return;
    }
    assert_eq!(
        render(&figures),
        GOLDEN,
        "contact figures differ from the golden bit patterns"
    );
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn contact_matches_golden_natively() {
    check();
}

#[cfg(target_arch = "wasm32")]
#[wasm_bindgen_test::wasm_bindgen_test]
fn contact_matches_golden_in_wasm() {
    check();
}
