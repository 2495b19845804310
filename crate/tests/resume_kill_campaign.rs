#![cfg(not(target_arch = "wasm32"))]
//! Loss-free resume under kill -9: `railopt optimize` is killed (SIGKILL) at seeded random
//! moments, resumed each time with `--resume STATE --state STATE --out LOG`, and finally run
//! to its end; the log must then hold exactly the uninterrupted run's evaluations (ids,
//! points, values bit for bit, in the same id order), no id twice and none missing.
//!
//! Black-box mode uses a shell objective that sleeps 5 ms per point so kills land mid-batch,
//! mid-evaluation and mid-write; 20 kills with W = 1 and 20 with W = 2 by default,
//! `RAILOPT_KILL_CAMPAIGN=N` for N kills each. Study mode (a vehicle run per evaluation,
//! seconds each in a debug build) is `study_mode_resumes_after_a_kill_inside_the_first_batch`:
//! the state exists from before the first evaluation, so a kill after the first evaluation
//! of the first batch resumes without repeating it.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn railopt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_railopt"))
}

fn directory(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("railopt-kill-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A multimodal function, so GLODS keeps several active points and spends its budget.
const OBJECTIVE: &str = "while read a b; do sleep 0.005; awk -v a=\"$a\" -v b=\"$b\" 'BEGIN { print sin(3*a)*cos(3*b) + 0.1*(a*a+b*b) }'; done";

fn black_box_args(workers: usize) -> Vec<String> {
    [
        "optimize",
        "--bounds=-3:4,-3:4",
        "--objective-cmd",
        OBJECTIVE,
        "--budget",
        "300",
        "--tolerance",
        "1e-12",
        "--workers",
        &workers.to_string(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// The log's lines as (id, x bits, f text), in file order.
fn evaluations(log: &Path) -> Vec<(u64, Vec<u64>, String)> {
    let text = std::fs::read_to_string(log).expect("read log");
    text.lines()
        .map(|line| {
            let value: serde_json::Value =
                serde_json::from_str(line).unwrap_or_else(|e| panic!("line {line:?}: {e}"));
            let x = value["x"]
                .as_array()
                .expect("x")
                .iter()
                .map(|v| v.as_f64().expect("x number").to_bits())
                .collect();
            (value["id"].as_u64().expect("id"), x, value["f"].to_string())
        })
        .collect()
}

/// xorshift64*: the kill moments, reproducible from the seed.
struct Moments(u64);
impl Moments {
    fn next_ms(&mut self, max: u64) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) % (max + 1)
    }
}

struct Campaign {
    kills: usize,
    reconciled: usize,
    partial_lines: usize,
}

/// Starts the run, kills it `kills` times at random moments (0 … `max_ms` ms after its start),
/// resumes each time and lets the last copy finish. Returns what happened.
fn kill_campaign(base: &[String], dir: &Path, kills: usize, max_ms: u64, seed: u64) -> Campaign {
    let (log, state) = (dir.join("log.jsonl"), dir.join("state.json"));
    let mut moments = Moments(seed);
    let mut campaign = Campaign {
        kills: 0,
        reconciled: 0,
        partial_lines: 0,
    };
    loop {
        let resume = state.exists();
        if !resume {
            // Killed before the first state was stored: nothing may have been evaluated.
            if log.exists() {
                assert_eq!(
                    std::fs::read_to_string(&log).expect("log"),
                    "",
                    "evaluated before the state existed"
                );
            }
        } else if log.exists() {
            let bytes = std::fs::read(&log).expect("log");
            if bytes.last().is_some_and(|&b| b != b'\n') {
                campaign.partial_lines += 1;
            }
        }
        let mut command = railopt();
        command.args(base);
        command.args([
            "--out",
            log.to_str().unwrap(),
            "--state",
            state.to_str().unwrap(),
        ]);
        if resume {
            command.args(["--resume", state.to_str().unwrap()]);
        }
        let last = campaign.kills >= kills;
        command
            .arg("--json")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        if last {
            let output = command.output().expect("railopt runs");
            let stderr = String::from_utf8_lossy(&output.stderr);
            assert!(output.status.success(), "final resume failed: {stderr}");
            campaign.reconciled += stderr.matches("told from the log").count();
            return campaign;
        }
        let mut child = command.spawn().expect("railopt starts");
        let wait = Duration::from_millis(moments.next_ms(max_ms));
        let started = Instant::now();
        let mut finished = false;
        while started.elapsed() < wait {
            if child.try_wait().expect("try_wait").is_some() {
                finished = true;
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        if !finished {
            child.kill().expect("SIGKILL");
            campaign.kills += 1;
        }
        let output = child.wait_with_output().expect("wait");
        campaign.reconciled += String::from_utf8_lossy(&output.stderr)
            .matches("told from the log")
            .count();
        if finished {
            assert!(
                output.status.success(),
                "{}",
                String::from_utf8_lossy(&output.stderr)
            );
            return campaign;
        }
    }
}

fn kills_wanted() -> usize {
    std::env::var("RAILOPT_KILL_CAMPAIGN")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20)
}

/// The run never killed: its log (in `dir`) and its wall time, s.
fn uninterrupted_run(base: &[String], dir: &Path) -> (PathBuf, f64) {
    let reference_log = dir.join("reference.jsonl");
    let started = Instant::now();
    let output = railopt()
        .args(base)
        .args(["--out", reference_log.to_str().unwrap()])
        .output()
        .expect("railopt runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    (reference_log, started.elapsed().as_secs_f64())
}

fn black_box_campaign(workers: usize, seed: u64) {
    let dir = directory(&format!("bb{workers}"));
    let base = black_box_args(workers);
    let started = Instant::now();
    let (reference_log, uninterrupted_s) = uninterrupted_run(&base, &dir);
    let mut reference = evaluations(&reference_log);
    reference.sort();
    let kills = kills_wanted();
    let campaign = kill_campaign(&base, &dir, kills, 150, seed);
    let resumed = evaluations(&dir.join("log.jsonl"));
    let ids: Vec<u64> = resumed.iter().map(|e| e.0).collect();
    let unique: HashSet<u64> = ids.iter().copied().collect();
    assert_eq!(
        unique.len(),
        ids.len(),
        "an evaluation repeated: ids {ids:?}"
    );
    if workers == 1 {
        assert!(
            ids.windows(2).all(|w| w[0] < w[1]),
            "W = 1 logs in id order: {ids:?}"
        );
    }
    let mut sorted = resumed.clone();
    sorted.sort();
    assert_eq!(sorted.len(), reference.len(), "evaluations lost or added");
    assert_eq!(
        sorted, reference,
        "the resumed log differs from the uninterrupted run's"
    );
    eprintln!(
        "W = {workers}: {} kills, {} evaluations, {} told from the log on resume, {} partial lines cut; uninterrupted {uninterrupted_s:.1} s, campaign {:.1} s",
        campaign.kills,
        reference.len(),
        campaign.reconciled,
        campaign.partial_lines,
        started.elapsed().as_secs_f64() - uninterrupted_s
    );
    assert!(
        campaign.kills >= kills.min(20),
        "only {} kills landed",
        campaign.kills
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn black_box_run_killed_twenty_times_ends_with_the_uninterrupted_evaluations() {
    black_box_campaign(1, 0x9E37_79B9_7F4A_7C15);
}

#[test]
fn black_box_run_on_two_workers_killed_twenty_times_ends_with_the_uninterrupted_evaluations() {
    black_box_campaign(2, 0xD1B5_4A32_D192_ED03);
}

/// The paper's default study on one 175 m section with its NCA design variable only (as in
/// `optimize_study_cli.rs`): a few seconds per evaluation in a debug build.
fn short_study() -> railopt::study::Study {
    use railopt::study::{CurveDirection, DesignVariableKind, TrackSection};
    let cant = 5.0 * std::f64::consts::PI / 180.0;
    let mut study = railopt::study::default_study();
    study.track.repeats = 1;
    study.track.sections = vec![
        TrackSection::Tangent { length: 40.0 },
        TrackSection::Transition {
            length: 20.0,
            end_curvature: 1e-3,
            end_cant: cant,
        },
        TrackSection::Curve {
            radius: 1000.0,
            length: 50.0,
            cant,
            direction: CurveDirection::Left,
        },
        TrackSection::Transition {
            length: 20.0,
            end_curvature: 0.0,
            end_cant: 0.0,
        },
        TrackSection::Tangent { length: 45.0 },
    ];
    study
        .design_variables
        .retain(|v| v.kind == DesignVariableKind::Nca);
    study
}

#[test]
fn study_mode_resumes_after_a_kill_inside_the_first_batch() {
    let dir = directory("study");
    let study = short_study();
    let path = dir.join("study.json");
    std::fs::write(&path, railopt::study::to_json(&study)).expect("write study");
    let (log, state) = (dir.join("log.jsonl"), dir.join("state.json"));
    let args = |extra: &[&str]| {
        let mut command = railopt();
        command.args([
            "optimize",
            path.to_str().unwrap(),
            "--budget",
            "2",
            "--workers",
            "1",
            "--out",
            log.to_str().unwrap(),
            "--state",
            state.to_str().unwrap(),
        ]);
        command
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        command
    };
    // The first batch is the 2^n-centres level 0: three points, of which the budget takes two.
    let mut expected = railopt::study_optimization::glods_config(&study).expect("config");
    expected.budget = 2;
    let first_batch = railopt::glods::Glods::new(expected).expect("glods").ask();
    assert!(first_batch.points.len() >= 2, "{first_batch:?}");

    let mut child = args(&[]).spawn().expect("railopt starts");
    let started = Instant::now();
    let mut state_before_first_evaluation = false;
    loop {
        let logged = std::fs::read_to_string(&log).unwrap_or_default();
        if logged.is_empty() && state.exists() {
            state_before_first_evaluation = true;
        }
        if logged.ends_with('\n') {
            break;
        }
        assert!(
            child.try_wait().expect("try_wait").is_none(),
            "finished before the kill"
        );
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no evaluation in 120 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // Killed during the second evaluation of the first batch.
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    assert!(
        state_before_first_evaluation,
        "no state before the first evaluation ended"
    );
    let stored = std::fs::read_to_string(&state).expect("state after the first evaluation");
    let glods = railopt::glods::Glods::from_state_json(&stored).expect("state parses");
    let told: Vec<u64> = glods
        .evaluations()
        .iter()
        .filter(|r| r.f.is_some())
        .map(|r| r.id)
        .collect();
    assert!(told.len() <= 1, "told before the kill: {told:?}");

    let resumed = args(&["--resume", state.to_str().unwrap()])
        .output()
        .expect("resume runs");
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let logged = evaluations(&log);
    let ids: Vec<u64> = logged.iter().map(|e| e.0).collect();
    assert_eq!(ids, vec![0, 1], "each evaluation once, in order");
    for ((_, x, f), point) in logged.iter().zip(&first_batch.points) {
        let asked: Vec<u64> = point.x.iter().map(|v| v.to_bits()).collect();
        assert_eq!(
            x, &asked,
            "evaluation {} at the uninterrupted run's point",
            point.id
        );
        assert!(f != "null", "a value for evaluation {}", point.id);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The study-mode campaign, `RAILOPT_KILL_CAMPAIGN_STUDY=N` kills at random moments in a
/// budget-4 run (minutes in a debug build, so not part of the default run).
#[test]
fn study_mode_killed_at_random_moments_ends_with_the_uninterrupted_evaluations() {
    let Some(kills) = std::env::var("RAILOPT_KILL_CAMPAIGN_STUDY")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    else {
        return;
    };
    let dir = directory("study-campaign");
    let path = dir.join("study.json");
    std::fs::write(&path, railopt::study::to_json(&short_study())).expect("write study");
    let base: Vec<String> = [
        "optimize",
        path.to_str().unwrap(),
        "--budget",
        "4",
        "--workers",
        "1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let started = Instant::now();
    let (reference_log, uninterrupted_s) = uninterrupted_run(&base, &dir);
    let reference = evaluations(&reference_log);
    let max_ms = (uninterrupted_s * 1000.0 / 4.0 * 1.5) as u64;
    let campaign = kill_campaign(&base, &dir, kills, max_ms, 0x1234_5678_9ABC_DEF1);
    let resumed = evaluations(&dir.join("log.jsonl"));
    assert_eq!(
        resumed, reference,
        "the resumed log differs from the uninterrupted run's"
    );
    eprintln!(
        "study: {} kills, {} evaluations, {} told from the log, {} partial lines; uninterrupted {uninterrupted_s:.1} s, campaign {:.1} s",
        campaign.kills,
        reference.len(),
        campaign.reconciled,
        campaign.partial_lines,
        started.elapsed().as_secs_f64() - uninterrupted_s
    );
    let _ = std::fs::remove_dir_all(&dir);
}
