#![cfg(not(target_arch = "wasm32"))]
//! `railopt stability` on the paper's study: the linear critical speed found between two
//! speeds that bracket it (the library test `stability::tests::paper_vehicle_linear_…`
//! finds 12.09 m/s, a carbody lateral/roll mode at 1.55 Hz); bad speed ranges and design
//! points exit with code 2 and a message naming the flag.

use std::process::Command;

fn railopt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_railopt"))
}

/// The default study written to a temporary file of its own per test (`test_name`).
fn default_study_file(test_name: &str) -> std::path::PathBuf {
    let output = railopt().args(["study", "default"]).output().expect("runs");
    assert!(output.status.success());
    let path = std::env::temp_dir().join(format!("railopt-stability-cli-{test_name}-{}.json", std::process::id()));
    std::fs::write(&path, &output.stdout).expect("writes");
    path
}

#[test]
fn stability_finds_the_paper_vehicles_critical_speed_between_12_and_12_4_metres_per_second() {
    let study = default_study_file("critical");
    let output = railopt()
        .args(["stability", study.to_str().unwrap(), "--speeds", "12:12.4:0.4", "--json"])
        .output()
        .expect("runs");
    let _ = std::fs::remove_file(&study);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let value: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    let speeds = value["speeds"].as_array().expect("speeds");
    assert_eq!(speeds.len(), 2);
    for s in speeds {
        let modes = s["least_damped"].as_array().expect("modes");
        assert!(!modes.is_empty() && modes.len() <= 4);
        // sorted by damping ratio, drive and invariance modes left out
        let ratios: Vec<f64> = modes.iter().map(|m| m["damping_ratio"].as_f64().unwrap()).collect();
        assert!(ratios.windows(2).all(|w| w[0] <= w[1]), "{ratios:?}");
        assert!(modes.iter().all(|m| m["drive_or_invariance"] == false));
    }
    let critical = &value["critical_speed"];
    assert_eq!(critical["kind"], "crossing", "{critical}");
    let speed = critical["speed_mps"].as_f64().expect("speed");
    let (low, high) = (critical["stable_below"].as_f64().unwrap(), critical["unstable_above"].as_f64().unwrap());
    assert!(speed > 12.0 && speed < 12.4 && high - low <= 0.1 + 1e-12, "{critical}");
    let mode = &critical["mode"];
    let frequency = mode["frequency_hz"].as_f64().unwrap();
    assert!(mode["name"].as_str().unwrap().starts_with("carbody lateral"), "{mode}");
    assert!(frequency > 1.4 && frequency < 1.7, "{frequency} Hz");
    assert!(mode["real"].as_f64().unwrap() > 0.0);
    assert_eq!(mode["shape"].as_array().unwrap().len(), 7);
}

fn refused(test_name: &str, args: &[&str], flag: &str, words: &str) {
    let study = default_study_file(test_name);
    let mut all = vec!["stability", study.to_str().unwrap()];
    all.extend_from_slice(args);
    let output = railopt().args(&all).output().expect("runs");
    let _ = std::fs::remove_file(&study);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(flag) && stderr.contains(words), "{args:?}: {stderr}");
}

#[test]
fn stability_refuses_an_empty_range() {
    refused("empty", &["--speeds", "30:10:1"], "--speeds", "empty");
}

#[test]
fn stability_refuses_a_negative_speed() {
    refused("negative", &["--speeds=-5:10:1"], "--speeds", "must be > 0");
}

#[test]
fn stability_refuses_a_malformed_range_and_a_zero_step() {
    refused("malformed", &["--speeds", "5:10"], "--speeds", "a:b:step");
    refused("zero-step", &["--speeds", "5:10:0"], "--speeds", "step");
}

#[test]
fn stability_refuses_a_design_point_of_the_wrong_length() {
    refused("x", &["--x", "1,2", "--speeds", "10:12:2"], "--x", "design variables");
}
