//! The evaluation log (`--out`) and the optimiser state (`--state`) written so that a run
//! killed at any moment (kill -9, a crash, a lost session) resumes with `--resume` without
//! repeating a told evaluation or losing one, and ends with exactly the uninterrupted run's
//! evaluations.
//!
//! Scheme (the log is the ground truth for told values):
//! 1. after each ask, the state is stored (it holds the points asked and not yet told);
//! 2. after each evaluation, first its log line is appended (one `write` of the whole line,
//!    then `sync_data`), then the state with the value told is stored atomically (a temporary
//!    file `STATE.tmp`, `sync_data`, rename over `STATE`).
//!
//! A kill before the log line is complete loses only the evaluation in flight: the state
//! still lists it as asked, the resumed run evaluates it (it was never told: no repeat) and
//! the partial last line is cut off. A kill between the log line and the state leaves one
//! logged evaluation that the state still lists as asked: on resume [`reconcile`] tells it
//! from the log instead of evaluating it again. A kill during the state write leaves the
//! previous state (rename is atomic) and is the same case. The resumed run appends to the
//! same log; only a fresh run truncates it. Without `--out` the state alone is kept and an
//! evaluation in flight at the kill is made again.
//!
//! The two syncs per evaluation (also against a power loss) cost about 18 ms on this
//! machine's ext4 (300 evaluations of a microsecond objective: 0.05 s → 5.5 s), nothing
//! against a vehicle run of seconds.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use railopt::glods::{EvaluationResult, Glods};

/// One complete line of an evaluation log: its id, point and value.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedEvaluation {
    pub id: u64,
    pub x: Vec<f64>,
    pub f: f64,
    /// The whole line, for what study mode keeps besides f (e.g. the stability check).
    pub line: serde_json::Value,
}

/// The evaluation log, opened before the first evaluation.
pub struct EvaluationLog {
    file: File,
}

/// `{ "f": value }` in the log: numbers, or "inf", "-inf", "nan" (read back exactly).
pub fn value_json(f: f64) -> serde_json::Value {
    if f.is_finite() {
        serde_json::json!(f)
    } else if f.is_nan() {
        serde_json::json!("nan")
    } else if f > 0.0 {
        serde_json::json!("inf")
    } else {
        serde_json::json!("-inf")
    }
}

fn value_of(value: &serde_json::Value) -> Option<f64> {
    match value {
        serde_json::Value::Number(n) => n.as_f64(),
        serde_json::Value::Null => Some(f64::NAN),
        serde_json::Value::String(text) => match text.trim().to_ascii_lowercase().as_str() {
            "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
            "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
            "nan" => Some(f64::NAN),
            _ => None,
        },
        _ => None,
    }
}

impl EvaluationLog {
    /// A fresh log: created or truncated.
    pub fn create(path: &Path) -> Result<EvaluationLog, String> {
        let file = File::create(path).map_err(|e| format!("--out {}: {e}", path.display()))?;
        Ok(EvaluationLog { file })
    }

    /// The log of a resumed run, opened for appending: a partial last line (a kill during
    /// its write) is cut off; the complete lines are returned.
    pub fn reopen(path: &Path) -> Result<(EvaluationLog, Vec<LoggedEvaluation>), String> {
        let name = |e: &dyn std::fmt::Display| format!("--out {}: {e}", path.display());
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(|e| name(&e))?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(|e| name(&e))?;
        let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
        if complete < bytes.len() {
            file.set_len(complete as u64).map_err(|e| name(&e))?;
        }
        file.seek(SeekFrom::End(0)).map_err(|e| name(&e))?;
        let text = String::from_utf8_lossy(&bytes[..complete]);
        let mut logged = Vec::new();
        for (index, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let at = |what: &str| name(&format!("line {}: {what}", index + 1));
            let value: serde_json::Value =
                serde_json::from_str(line).map_err(|e| at(&format!("not JSON ({e})")))?;
            let id = value["id"]
                .as_u64()
                .ok_or_else(|| at("no integer \"id\""))?;
            let x = value["x"]
                .as_array()
                .and_then(|a| {
                    a.iter()
                        .map(serde_json::Value::as_f64)
                        .collect::<Option<Vec<f64>>>()
                })
                .ok_or_else(|| at("\"x\" is not an array of numbers"))?;
            let f = value_of(&value["f"])
                .ok_or_else(|| at("\"f\" is not a number, \"inf\", \"-inf\" or \"nan\""))?;
            logged.push(LoggedEvaluation {
                id,
                x,
                f,
                line: value,
            });
        }
        Ok((EvaluationLog { file }, logged))
    }

    /// Appends one line durably: a single write of the line and its newline, then sync.
    pub fn append(&mut self, line: &serde_json::Value) -> std::io::Result<()> {
        let mut text = line.to_string();
        text.push('\n');
        self.file.write_all(text.as_bytes())?;
        self.file.sync_data()
    }
}

/// The temporary file next to `path` the state is written to before the rename.
fn temporary_of(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".tmp");
    PathBuf::from(name)
}

/// Stores the state atomically: the whole state to `STATE.tmp`, synced, renamed over STATE.
pub fn store_state(path: &Path, glods: &Glods) -> std::io::Result<()> {
    let temporary = temporary_of(path);
    let mut file = File::create(&temporary)?;
    file.write_all(glods.state_json().as_bytes())?;
    file.sync_data()?;
    drop(file);
    std::fs::rename(&temporary, path)
}

/// Tells the resumed optimiser the values its state still lists as asked but the log already
/// holds (a kill between the log line and the state). Returns how many were told; a logged
/// point that differs from the asked one means the log is of another run.
pub fn reconcile(glods: &mut Glods, logged: &[LoggedEvaluation]) -> Result<usize, String> {
    let by_id: std::collections::HashMap<u64, &LoggedEvaluation> =
        logged.iter().map(|l| (l.id, l)).collect();
    let mut told = 0;
    loop {
        let batch = glods.ask();
        let mut results = Vec::new();
        for point in &batch.points {
            if let Some(entry) = by_id.get(&point.id) {
                if entry.x.len() != point.x.len()
                    || entry
                        .x
                        .iter()
                        .zip(&point.x)
                        .any(|(a, b)| a.to_bits() != b.to_bits())
                {
                    return Err(format!(
                        "--out: evaluation {} of the log is at x = {:?}, the resumed run asks it at {:?}: the log belongs to another run",
                        point.id, entry.x, point.x
                    ));
                }
                results.push(EvaluationResult {
                    id: point.id,
                    f: entry.f,
                });
            }
        }
        if results.is_empty() {
            break;
        }
        told += results.len();
        glods.tell(&results).map_err(|e| format!("--out: {e}"))?;
    }
    let known = glods.evaluations_used() as u64;
    let told_ids: std::collections::HashSet<u64> = glods
        .evaluations()
        .iter()
        .filter(|r| r.f.is_some())
        .map(|r| r.id)
        .collect();
    if let Some(extra) = logged
        .iter()
        .find(|l| l.id >= known || !told_ids.contains(&l.id))
    {
        return Err(format!(
            "--out: the log holds evaluation {} that the resumed state has not reached: the state is older than the log or of another run",
            extra.id
        ));
    }
    Ok(told)
}
