#![cfg(not(target_arch = "wasm32"))]
//! The command line's edges: negative numbers as separate arguments, a `--timeout` too large
//! for a duration, a closed or full stdout, `--bounds` whose width overflows, a huge garbage
//! answer of an objective command, NaN and −∞ in the evaluation log, an unwritable `--state`
//! or `--out` found before the first evaluation. Each is a clear message (or a quiet end for a
//! closed pipe), never a panic.

use std::process::{Command, Output, Stdio};

fn railopt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_railopt"))
        .args(args)
        .output()
        .expect("railopt runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("railopt-hardening-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

#[test]
fn a_negative_nca_is_accepted_as_a_separate_argument() {
    let output = railopt(&["simulate", "/nonexistent/study.json", "--nca", "-0.5"]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        !text.contains("unexpected argument"),
        "-0.5 taken for a flag: {text}"
    );
    assert!(
        text.contains("/nonexistent/study.json"),
        "the study file is the error: {text}"
    );
}

#[test]
fn a_timeout_beyond_the_limit_is_refused_naming_the_flag() {
    let output = railopt(&[
        "optimize",
        "--bounds",
        "0:1",
        "--objective-cmd",
        "cat",
        "--timeout",
        "1e20",
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(text.contains("--timeout") && text.contains("1e6"), "{text}");
    assert!(!text.contains("panicked"), "{text}");
}

#[test]
fn a_closed_stdout_ends_quietly_with_exit_code_zero() {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    let output = Command::new(env!("CARGO_BIN_EXE_railopt"))
        .args(["study", "default"])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .expect("railopt runs");
    let text = stderr(&output);
    assert!(!text.contains("panicked"), "{text}");
    assert_eq!(output.status.code(), Some(0), "{text}");
}

#[test]
fn a_full_stdout_is_an_error_with_exit_code_one() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full");
    let output = Command::new(env!("CARGO_BIN_EXE_railopt"))
        .args(["study", "default"])
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .expect("railopt runs");
    let text = stderr(&output);
    assert!(!text.contains("panicked"), "{text}");
    assert_eq!(output.status.code(), Some(1), "{text}");
    assert!(
        text.contains("standard output") && text.contains("No space left"),
        "{text}"
    );
}

#[test]
fn bounds_whose_width_overflows_are_refused_naming_the_item() {
    let output = railopt(&[
        "optimize",
        "--bounds",
        "0:1,-1e308:1e308",
        "--objective-cmd",
        "cat",
        "--budget",
        "3",
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("--bounds: item 2") && text.contains("overflows"),
        "{text}"
    );
}

#[test]
fn a_ten_megabyte_answer_is_refused_and_echoed_as_a_short_excerpt() {
    let output = railopt(&[
        "optimize",
        "--bounds",
        "0:1",
        "--objective-cmd",
        "while read a; do head -c 10000000 /dev/zero | tr '\\0' x; echo; done",
        "--budget",
        "2",
    ]);
    let text = stderr(&output);
    assert!(
        text.contains("longer than 4096 bytes"),
        "{}",
        &text[..text.len().min(2000)]
    );
    assert!(text.len() < 4000, "stderr holds {} bytes", text.len());
    assert!(
        !text.contains("panicked"),
        "{}",
        &text[..text.len().min(2000)]
    );
}

#[test]
fn nan_and_minus_infinity_are_logged_distinctly_and_resume_reads_them() {
    let log = temp("nan.jsonl");
    let state = temp("nan.state");
    let objective = "n=0; while read a; do n=$((n+1)); case $n in 1) echo nan;; 2) echo -inf;; *) echo \"$a\";; esac; done";
    let base = [
        "optimize",
        "--bounds",
        "0:1",
        "--objective-cmd",
        objective,
        "--out",
        log.to_str().unwrap(),
        "--state",
        state.to_str().unwrap(),
    ];
    let first = railopt(&[&base[..], &["--budget", "3"]].concat());
    assert!(first.status.success(), "{}", stderr(&first));
    let values: Vec<serde_json::Value> = std::fs::read_to_string(&log)
        .expect("log")
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("JSON line")["f"].clone())
        .collect();
    assert_eq!(values[0], serde_json::json!("nan"), "{values:?}");
    assert_eq!(values[1], serde_json::json!("-inf"), "{values:?}");
    assert!(values[2].is_number(), "{values:?}");
    let resumed = railopt(
        &[
            &base[..],
            &["--budget", "5", "--resume", state.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let ids: Vec<u64> = std::fs::read_to_string(&log)
        .expect("log")
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).expect("JSON")["id"]
                .as_u64()
                .expect("id")
        })
        .collect();
    assert_eq!(ids, vec![0, 1, 2, 3, 4], "the resumed run appends");
}

#[test]
fn an_unwritable_state_is_refused_before_the_first_evaluation() {
    let marker = temp("evaluated");
    let _ = std::fs::remove_file(&marker);
    let objective = format!("while read a; do touch {}; echo 1; done", marker.display());
    let output = railopt(&[
        "optimize",
        "--bounds",
        "0:1",
        "--objective-cmd",
        &objective,
        "--budget",
        "3",
        "--state",
        "/nonexistent-dir/state.json",
    ]);
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}");
    assert!(
        text.contains("--state /nonexistent-dir/state.json"),
        "{text}"
    );
    assert!(!marker.exists(), "an evaluation was made before the error");
}

#[test]
fn a_partial_last_log_line_is_cut_off_on_resume() {
    let log = temp("partial.jsonl");
    let state = temp("partial.state");
    let base = [
        "optimize",
        "--bounds",
        "0:1",
        "--objective-cmd",
        "while read a; do echo \"$a\"; done",
        "--out",
        log.to_str().unwrap(),
        "--state",
        state.to_str().unwrap(),
    ];
    let first = railopt(&[&base[..], &["--budget", "3"]].concat());
    assert!(first.status.success(), "{}", stderr(&first));
    // A kill in the middle of writing the next line leaves its beginning.
    let mut text = std::fs::read_to_string(&log).expect("log");
    text.push_str("{\"f\":0.2");
    std::fs::write(&log, &text).expect("write");
    let resumed = railopt(
        &[
            &base[..],
            &["--budget", "4", "--resume", state.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&log)
        .expect("log")
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("line {l:?}: {e}")))
        .collect();
    let ids: Vec<u64> = lines
        .iter()
        .map(|l| l["id"].as_u64().expect("id"))
        .collect();
    assert_eq!(ids, vec![0, 1, 2, 3]);
}

/// Every command that reads a study, a channel file or a state refuses a device (`/dev/zero`
/// was read until memory ran out) and a directory, naming the file, before reading a byte.
#[test]
fn a_device_or_directory_given_as_an_input_file_is_refused_naming_it() {
    let cases: [&[&str]; 7] = [
        &["simulate", "/dev/zero"],
        &["track", "/dev/zero"],
        &["evaluate", "/dev/zero", "--x", "1"],
        &["conicity", "/dev/zero"],
        &["cv", "/dev/zero"],
        &["cv", "/dev/null", "--study", "/dev/zero"],
        &["optimize", "--bounds", "0:1", "--objective-cmd", "true", "--resume", "/tmp"],
    ];
    for args in cases {
        let output = railopt(args);
        let text = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {text}");
        assert!(
            text.contains("not a regular file") || text.contains("is a directory"),
            "{args:?}: {text}"
        );
    }
}
