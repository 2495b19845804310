#![cfg(not(target_arch = "wasm32"))]
//! `railopt conicity` on the paper's study (S1002 / 54E1 at 1:40, EN 15302 harmonic method):
//! the JSON carries Δr(y) (odd in y for the symmetric pair) and the equivalent conicity; bad
//! arguments and studies exit with code 2 and a message naming the problem.

use std::process::Command;

fn railopt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_railopt"))
}

/// The default study written to a temporary file of its own per test (`test_name`), so tests
/// running in parallel never delete each other's file.
fn default_study_file(test_name: &str) -> std::path::PathBuf {
    let output = railopt().args(["study", "default"]).output().expect("runs");
    assert!(output.status.success());
    let path = std::env::temp_dir().join(format!(
        "railopt-contact-cli-{test_name}-{}.json",
        std::process::id()
    ));
    std::fs::write(&path, &output.stdout).expect("writes");
    path
}

#[test]
fn conicity_of_the_default_study() {
    let study = default_study_file("conicity");
    let output = railopt()
        .args([
            "conicity",
            study.to_str().unwrap(),
            "--amplitude",
            "3",
            "--step",
            "1",
            "--range",
            "8",
            "--json",
        ])
        .output()
        .expect("runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let value: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    let conicity = value["equivalent_conicity"].as_f64().expect("number");
    // S1002 on 54E1 at 1:40 and 1435 mm gauge: a new-profile conicity of the order 0.1–0.3
    assert!(conicity > 0.1 && conicity < 0.3, "γe {conicity}");
    let points = value["rolling_radius_difference"]
        .as_array()
        .expect("array");
    assert_eq!(points.len(), 17);
    for (a, b) in points.iter().zip(points.iter().rev()) {
        let (da, db) = (
            a["radius_difference_mm"].as_f64().unwrap(),
            b["radius_difference_mm"].as_f64().unwrap(),
        );
        assert!((da + db).abs() < 1e-6, "Δr not odd: {da} vs {db}");
    }
    let _ = std::fs::remove_file(study);
}

#[test]
fn conicity_refuses_bad_input() {
    let study = default_study_file("refusal");
    let output = railopt()
        .args(["conicity", study.to_str().unwrap(), "--amplitude=-1"])
        .output()
        .expect("runs");
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("--amplitude"));
    let broken = std::env::temp_dir().join(format!(
        "railopt-contact-cli-bad-{}.json",
        std::process::id()
    ));
    let text = std::fs::read_to_string(&study).unwrap().replace(
        "\"nominal_rolling_radius\": 0.45",
        "\"nominal_rolling_radius\": -0.45",
    );
    std::fs::write(&broken, text).unwrap();
    let output = railopt()
        .args(["conicity", broken.to_str().unwrap()])
        .output()
        .expect("runs");
    assert_eq!(output.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("nominal_rolling_radius"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let _ = std::fs::remove_file(study);
    let _ = std::fs::remove_file(broken);
}
