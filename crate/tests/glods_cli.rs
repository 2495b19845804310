#![cfg(not(target_arch = "wasm32"))]
//! `railopt optimize` in black-box mode: the line protocol with a shell
//! objective (`read` a line, `awk` computes the value), and objective commands that die, hang or answer garbage — each reported on
//! stderr, counted as a failed evaluation and restarted while the run goes on.
//!
//! The objective is (x1 − 1)² + (x2 + 2)² on [−3, 4]², minimum 0 at (1, −2). The faulty
//! commands misbehave only on the box's faces x1 = −3 or x1 = 4 exactly (the 2^n-centres
//! search evaluates two vertices of each at level 0; the search after convergence may add
//! boundary points), so the minimum is still found, and the failed evaluations are exactly
//! the evaluated points on that face.

use std::process::{Command, Output};

/// Shell loop answering one line per point; FAULT runs first with $a and $b set.
fn objective(fault: &str) -> String {
    format!("while read a b; do {fault} awk -v a=\"$a\" -v b=\"$b\" 'BEGIN {{ print (a-1)^2 + (b+2)^2 }}'; done")
}

/// A fresh path for a run's `--out` log.
fn log_path(name: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!(
        "railopt-glods-cli-{name}-{}.jsonl",
        std::process::id()
    ));
    let _ = std::fs::remove_file(&path);
    path
}

fn optimize(objective: &str, extra: &[&str]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_railopt"));
    command.args([
        "optimize",
        "--bounds",
        "-3:4,-3:4",
        "--objective-cmd",
        objective,
        "--json",
    ]);
    command.args(extra);
    command.output().expect("railopt runs")
}

fn json_of(output: &Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&output.stdout);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {text}"))
}

fn assert_found_minimum(output: &Output, evaluations: u64) {
    let json = json_of(output);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "exit {:?}, stderr: {stderr}",
        output.status
    );
    let best = &json["best"];
    let f = best["f"].as_f64().expect("best f");
    let x: Vec<f64> = best["x"]
        .as_array()
        .expect("best x")
        .iter()
        .filter_map(|v| v.as_f64())
        .collect();
    assert!(f < 1e-4, "best f {f} at {x:?}; the minimum is 0 at (1, -2)");
    assert!(
        (x[0] - 1.0).abs() < 1e-2 && (x[1] + 2.0).abs() < 1e-2,
        "best x {x:?}, minimiser (1, -2)"
    );
    let used = json["evaluations"].as_u64().unwrap_or(0);
    assert!(
        used > 0 && used <= evaluations,
        "evaluations {used}, budget {evaluations}: {json}"
    );
    assert!(
        json["active_points"]
            .as_array()
            .is_some_and(|a| !a.is_empty()),
        "active points: {json}"
    );
}

#[test]
fn line_protocol_finds_the_minimum_with_two_workers() {
    let output = optimize(
        &objective(""),
        &["--budget", "120", "--workers", "2", "--tolerance", "1e-5"],
    );
    assert_found_minimum(&output, 120);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("evaluations 5/120")
            && stderr.contains("best f")
            && stderr.contains("remaining"),
        "progress on stderr: {stderr}"
    );
}

#[test]
fn same_seed_same_result_whatever_the_number_of_workers() {
    let args = ["--budget", "80", "--seed", "3", "--search", "random"];
    let one = json_of(&optimize(
        &objective(""),
        &[&args[..], &["--workers", "1"]].concat(),
    ));
    let four = json_of(&optimize(
        &objective(""),
        &[&args[..], &["--workers", "4"]].concat(),
    ));
    assert_eq!(
        one["best"], four["best"],
        "W=1 {} vs W=4 {}",
        one["best"], four["best"]
    );
    assert_eq!(one["active_points"], four["active_points"]);
}

#[test]
fn command_that_dies_is_restarted() {
    // Exits with status 3 when asked for a vertex with x1 = 4.
    let dying = objective("if [ \"$a\" = 4 ]; then exit 3; fi;");
    let log = log_path("dies");
    let log_arg = log.to_string_lossy().into_owned();
    let output = optimize(
        &dying,
        &[
            "--out",
            &log_arg,
            "--budget",
            "120",
            "--workers",
            "2",
            "--tolerance",
            "1e-5",
            "--search",
            "two-n-centres",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("died") && stderr.contains("counted as a failed evaluation"),
        "stderr: {stderr}"
    );
    assert_found_minimum(&output, 120);
    assert_failed_are_the_face(&output, &log, 4.0);
}

/// The run's failed evaluations are exactly its evaluated points with x1 = `face` (at least
/// the two vertices of level 0), read from the evaluation log the run wrote with `--out`.
fn assert_failed_are_the_face(output: &Output, log_path: &std::path::Path, face: f64) {
    let json = json_of(output);
    let failed = json["failed_evaluations"]
        .as_u64()
        .expect("failed_evaluations");
    let log = std::fs::read_to_string(log_path).expect("the run wrote its --out log");
    let _ = std::fs::remove_file(log_path);
    let on_face = log
        .lines()
        .filter_map(|line| serde_json::from_str::<serde_json::Value>(line).ok())
        .filter(|record| record["x"][0].as_f64() == Some(face))
        .count() as u64;
    assert!(
        on_face >= 2,
        "two vertices have x1 = {face}, {on_face} points logged"
    );
    assert_eq!(
        failed, on_face,
        "failed evaluations = evaluated points with x1 = {face}"
    );
}

#[test]
fn command_that_hangs_is_killed_after_the_timeout() {
    let hanging = objective("if [ \"$a\" = 4 ]; then sleep 30; fi;");
    let log = log_path("hangs");
    let log_arg = log.to_string_lossy().into_owned();
    let output = optimize(
        &hanging,
        &[
            "--out",
            &log_arg,
            "--budget",
            "120",
            "--workers",
            "2",
            "--timeout",
            "0.5",
            "--tolerance",
            "1e-5",
            "--search",
            "two-n-centres",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("timeout of 0.5 s"), "stderr: {stderr}");
    assert_found_minimum(&output, 120);
    assert_failed_are_the_face(&output, &log, 4.0);
}

#[test]
fn command_that_answers_garbage_is_reported() {
    let garbage = objective("if [ \"$a\" = -3 ]; then echo hello; continue; fi;");
    let log = log_path("garbage");
    let log_arg = log.to_string_lossy().into_owned();
    let output = optimize(
        &garbage,
        &[
            "--out",
            &log_arg,
            "--budget",
            "120",
            "--tolerance",
            "1e-5",
            "--search",
            "two-n-centres",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("\"hello\", which is not a number"),
        "stderr: {stderr}"
    );
    assert_found_minimum(&output, 120);
    assert_failed_are_the_face(&output, &log, -3.0);
}

#[test]
fn all_failed_evaluations_end_at_the_budget_with_a_clear_message() {
    let output = optimize("while read line; do echo inf; done", &["--budget", "30"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    assert!(
        stderr.contains("without a single finite value"),
        "stderr: {stderr}"
    );
    let json = json_of(&output);
    assert!(
        json["best"].is_null() && json["evaluations"].as_u64() == Some(30),
        "{json}"
    );
}

#[test]
fn missing_study_and_bad_bounds_are_named() {
    // Study mode (tests/optimize_study_cli.rs): a study file that does not exist is bad input.
    let output = Command::new(env!("CARGO_BIN_EXE_railopt"))
        .args(["optimize", "no-such-study.json"])
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert!(stderr.contains("no-such-study.json"), "stderr: {stderr}");
    let output = Command::new(env!("CARGO_BIN_EXE_railopt"))
        .args(["optimize", "--bounds", "0:1,5:2", "--objective-cmd", "cat"])
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr.contains("item 2") && stderr.contains("greater"),
        "stderr: {stderr}"
    );
}

/// A run stored with --state continues with --resume and a larger --budget: the log of the
/// second part starts where the first stopped.
#[test]
fn stored_run_resumes_with_a_larger_budget() {
    let directory =
        std::env::temp_dir().join(format!("railopt-glods-resume-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("temp dir");
    let state = directory.join("state.json");
    let (first_log, second_log) = (
        directory.join("first.jsonl"),
        directory.join("second.jsonl"),
    );
    let state_arg = state.to_string_lossy().to_string();
    let first = optimize(
        &objective(""),
        &[
            "--budget",
            "30",
            "--tolerance",
            "1e-9",
            "--state",
            &state_arg,
            "--out",
            &first_log.to_string_lossy(),
        ],
    );
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert_eq!(json_of(&first)["evaluations"].as_u64(), Some(30));
    let second = optimize(
        &objective(""),
        &[
            "--budget",
            "60",
            "--resume",
            &state_arg,
            "--out",
            &second_log.to_string_lossy(),
        ],
    );
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    assert_eq!(json_of(&second)["evaluations"].as_u64(), Some(60));
    let ids = |path: &std::path::Path| -> Vec<u64> {
        std::fs::read_to_string(path)
            .expect("log")
            .lines()
            .map(|l| {
                serde_json::from_str::<serde_json::Value>(l).expect("json line")["id"]
                    .as_u64()
                    .expect("id")
            })
            .collect()
    };
    let (mut first_ids, mut second_ids) = (ids(&first_log), ids(&second_log));
    first_ids.sort();
    second_ids.sort();
    assert_eq!(first_ids, (0..30).collect::<Vec<u64>>());
    assert_eq!(second_ids, (30..60).collect::<Vec<u64>>());
    // Resuming with other bounds is refused, naming both.
    let wrong = Command::new(env!("CARGO_BIN_EXE_railopt"))
        .args([
            "optimize",
            "--bounds",
            "0:1,0:1",
            "--objective-cmd",
            "cat",
            "--resume",
            &state_arg,
        ])
        .output()
        .expect("runs");
    assert_eq!(wrong.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("stored run has bounds"));
    let _ = std::fs::remove_dir_all(&directory);
}

/// With the default `--stop budget` the run spends its whole budget on the smooth bowl;
/// `--stop converged` ends it at the tolerance, with the budget left and the converged message.
#[test]
fn the_budget_is_spent_unless_stop_converged_is_asked_for() {
    let bowl = objective("");
    let full = optimize(&bowl, &["--budget", "150"]);
    assert_found_minimum(&full, 150);
    let json = json_of(&full);
    assert_eq!(json["evaluations"].as_u64(), Some(150), "{json}");
    assert_eq!(
        json["message"].as_str(),
        Some("evaluation budget of 150 spent"),
        "{json}"
    );
    let early = optimize(&bowl, &["--budget", "150", "--stop", "converged"]);
    assert_found_minimum(&early, 150);
    let json = json_of(&early);
    let used = json["evaluations"].as_u64().expect("evaluations");
    assert!(used < 150, "{json}");
    let message = json["message"].as_str().unwrap_or_default();
    assert!(message.starts_with("converged: all"), "{json}");
    let bad = optimize(&bowl, &["--stop", "never"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--stop"));
}
