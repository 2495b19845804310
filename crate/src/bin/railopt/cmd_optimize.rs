//! `railopt optimize`: the GLODS optimiser of the paper's §5.2 from the command
//! line.
//!
//! Black-box mode, for any simulator or function: `railopt optimize --bounds "l1:u1,l2:u2"
//! --objective-cmd "CMD"`. CMD is started once per worker with `sh -c` and speaks a line
//! protocol: railopt writes one line with the point's coordinates separated by spaces, CMD
//! answers one line with the value (`inf` or `nan` for a failed evaluation). A command that
//! dies, hangs past `--timeout` or answers something that is not a number is reported on
//! stderr, counted as a failed evaluation and restarted; the run goes on. The environment
//! variable RAILOPT_WORKER tells each copy its worker index. An answer line longer than
//! 4 KiB is refused like garbage, and at most 80 characters of a bad answer are echoed.
//! `--state FILE` stores the optimiser after every ask and every evaluation, `--resume FILE`
//! continues a stored run; with `--out` nothing told is lost or evaluated twice by a kill at
//! any moment ([`durable_run`]).
//!
//! Study mode (`railopt optimize STUDY`): the vehicle study's design variables, each
//! evaluation a run of the simulation scored with f (eq. 15–18); see [`cmd_optimize_study`].

use std::io::{BufRead, BufReader, IsTerminal, Read, Write};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, ExitCode, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use clap::Args;
use railopt::glods::{
    run_from, EvaluationRequest, Evaluator, FinishReason, Glods, GlodsConfig, Observer, Polling,
    Progress, SearchStrategy,
};

#[path = "cmd_optimize_study.rs"]
mod cmd_optimize_study;
#[path = "durable_run.rs"]
mod durable_run;

use durable_run::{store_state, EvaluationLog, LoggedEvaluation};

#[derive(Args, Debug)]
pub struct OptimizeArgs {
    /// A study document: optimise its design variables with the vehicle simulation.
    pub study: Option<PathBuf>,
    /// Black-box bounds "l1:u1,l2:u2,...", one pair per variable (may start with a minus).
    #[arg(long, allow_hyphen_values = true)]
    pub bounds: Option<String>,
    /// Black-box objective command, started once per worker with `sh -c`.
    #[arg(long = "objective-cmd")]
    pub objective_cmd: Option<String>,
    /// Maximum number of evaluations (default 500; with --resume, the stored budget).
    #[arg(long)]
    pub budget: Option<usize>,
    /// Evaluations run in parallel (does not change which points are evaluated).
    #[arg(long, default_value_t = 1)]
    pub workers: usize,
    /// Seed of the random choices (random / Latin hypercube search, rotated poll).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Seconds one evaluation may take before the command is killed and restarted.
    #[arg(long, default_value_t = 600.0, allow_negative_numbers = true)]
    pub timeout: f64,
    /// Search strategy: sobol (default), two-n-centres (the paper's §5.2), random,
    /// latin-hypercube, halton.
    #[arg(long)]
    pub search: Option<String>,
    /// Use the reference GLODS of the paper and glods.md (2^n-centres, complete poll, γ = 2,
    /// β = 0.5, no model search) instead of railopt's tuned defaults.
    #[arg(long)]
    pub reference: bool,
    /// Poll further active centres in one batch until it holds at least N points (changes the
    /// run: more points per batch, fewer batches).
    #[arg(long = "min-poll-batch", default_value_t = 0)]
    pub min_poll_batch: usize,
    /// Poll in chunks of N points, stopping at the first chunk with a success (default 1:
    /// opportunistic); 0 polls complete poll sets. With W workers, N = W or 0 keeps them busy;
    /// the chunk, unlike --workers, changes which points are evaluated.
    #[arg(long = "poll-chunk")]
    pub poll_chunk: Option<usize>,
    /// The step, as a fraction of the ranges, below which an active point has converged.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// When the run may end early: budget (only the spent budget ends it; the search goes on
    /// after every active point has converged) or converged (also when every active point's
    /// step is below --tolerance). Default: budget, or the study's `optimiser.stop`.
    #[arg(long, value_parser = ["budget", "converged"])]
    pub stop: Option<String>,
    /// Write every evaluation as one JSON line {id, x, f} to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Store the optimiser's state in this file after every ask and evaluation (for --resume).
    #[arg(long)]
    pub state: Option<PathBuf>,
    /// Continue the run stored in this state file (written by --state); the other settings
    /// come from the file, --budget may extend it.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Parses "l1:u1,l2:u2,..." into lower and upper bounds; errors name the item.
pub fn parse_bounds(text: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    for (index, item) in text.split(',').enumerate() {
        let item = item.trim();
        let Some((low, high)) = item.split_once(':') else {
            return Err(format!(
                "--bounds: item {} (\"{item}\"): expected lower:upper",
                index + 1
            ));
        };
        let parse = |value: &str, which: &str| -> Result<f64, String> {
            match value.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!(
                    "--bounds: item {} (\"{item}\"): {which} \"{}\" is not a finite number",
                    index + 1,
                    value.trim()
                )),
            }
        };
        let (l, u) = (parse(low, "lower")?, parse(high, "upper")?);
        if u <= l {
            return Err(format!(
                "--bounds: item {} (\"{item}\"): upper {u} must be greater than lower {l}",
                index + 1
            ));
        }
        if !(u - l).is_finite() {
            return Err(format!(
                "--bounds: item {} (\"{item}\"): the range {l} … {u} overflows (its width is not a finite number)",
                index + 1
            ));
        }
        lower.push(l);
        upper.push(u);
    }
    Ok((lower, upper))
}

fn parse_search(text: &str) -> Result<SearchStrategy, String> {
    match text {
        "two-n-centres" | "2n-centres" => Ok(SearchStrategy::TwoNCentres),
        "random" => Ok(SearchStrategy::Random),
        "latin-hypercube" | "lhs" => Ok(SearchStrategy::LatinHypercube),
        "halton" => Ok(SearchStrategy::Halton),
        "sobol" => Ok(SearchStrategy::Sobol),
        other => Err(format!(
            "--search: unknown strategy \"{other}\" (two-n-centres, random, latin-hypercube, halton, sobol)"
        )),
    }
}

/// One running copy of the objective command.
struct ObjectiveProcess {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<std::io::Result<String>>,
}

impl ObjectiveProcess {
    fn start(command: &str, worker: usize) -> Result<ObjectiveProcess, String> {
        // Own process group, so a hung command is killed with everything it started.
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(command)
            .process_group(0)
            .env("RAILOPT_WORKER", worker.to_string())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| format!("cannot start `sh -c {command}`: {e}"))?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            let _ = child.wait();
            return Err("cannot open the pipes of the objective command".into());
        };
        let (sender, lines) = mpsc::channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            loop {
                let mut bytes = Vec::new();
                let limit = MAX_ANSWER_BYTES as u64 + 1;
                match reader.by_ref().take(limit).read_until(b'\n', &mut bytes) {
                    Ok(0) => return,
                    Ok(_) if bytes.len() > MAX_ANSWER_BYTES => {
                        let _ = sender.send(Err(std::io::Error::new(
                            std::io::ErrorKind::InvalidData,
                            format!(
                                "an answer line longer than {MAX_ANSWER_BYTES} bytes, starting {}",
                                excerpt(&String::from_utf8_lossy(&bytes))
                            ),
                        )));
                        return;
                    }
                    Ok(_) => {
                        let line = String::from_utf8_lossy(&bytes).into_owned();
                        if sender.send(Ok(line)).is_err() {
                            return;
                        }
                    }
                    Err(e) => {
                        let _ = sender.send(Err(e));
                        return;
                    }
                }
            }
        });
        Ok(ObjectiveProcess {
            child,
            stdin,
            lines,
        })
    }

    fn stop(mut self) -> String {
        let group = format!("-{}", self.child.id());
        let _ = Command::new("kill")
            .args(["-KILL", "--", &group])
            .stderr(Stdio::null())
            .status();
        let _ = self.child.kill();
        match self.child.wait() {
            Ok(status) => status.to_string(),
            Err(e) => format!("wait failed: {e}"),
        }
    }
}

/// The black-box evaluator: one process per worker slot.
struct CommandObjective {
    command: String,
    timeout: Duration,
    slots: Vec<Mutex<Option<ObjectiveProcess>>>,
}

/// The longest answer line read from the objective command, bytes.
const MAX_ANSWER_BYTES: usize = 4096;

/// At most 80 characters of an answer, quoted, control characters escaped, for an error message.
fn excerpt(answer: &str) -> String {
    format!("\"{}\"", railopt::study::files::excerpt_of(answer.trim_end(), 80))
}

/// Parses the answer line: a number, or inf / nan (failed evaluation).
fn parse_value(line: &str) -> Option<f64> {
    let text = line.trim();
    if text.is_empty() {
        return None;
    }
    text.parse::<f64>().ok()
}

impl CommandObjective {
    fn evaluate_in(
        &self,
        slot: &mut Option<ObjectiveProcess>,
        request: &EvaluationRequest<'_>,
    ) -> Result<f64, String> {
        if slot.is_none() {
            *slot = Some(ObjectiveProcess::start(&self.command, request.worker)?);
        }
        let Some(process) = slot.as_mut() else {
            return Err("no process".into());
        };
        let line: Vec<String> = request.x.iter().map(|v| v.to_string()).collect();
        let written =
            writeln!(process.stdin, "{}", line.join(" ")).and_then(|_| process.stdin.flush());
        if let Err(e) = written {
            let status = slot.take().map(ObjectiveProcess::stop).unwrap_or_default();
            return Err(format!(
                "the command died before reading the point ({e}; {status})"
            ));
        }
        match process.lines.recv_timeout(self.timeout) {
            Ok(Ok(answer)) => match parse_value(&answer) {
                Some(value) => Ok(value),
                None => {
                    slot.take().map(ObjectiveProcess::stop);
                    Err(format!(
                        "the command answered {}, which is not a number, inf or nan; restarted",
                        excerpt(&answer)
                    ))
                }
            },
            Ok(Err(e)) => {
                let status = slot.take().map(ObjectiveProcess::stop).unwrap_or_default();
                Err(format!("reading the answer failed ({e}; {status})"))
            }
            Err(RecvTimeoutError::Timeout) => {
                slot.take().map(ObjectiveProcess::stop);
                Err(format!(
                    "no answer within the timeout of {} s: killed and restarted",
                    self.timeout.as_secs_f64()
                ))
            }
            Err(RecvTimeoutError::Disconnected) => {
                let status = slot.take().map(ObjectiveProcess::stop).unwrap_or_default();
                Err(format!(
                    "the command died without answering ({status}); restarted"
                ))
            }
        }
    }
}

impl Evaluator for CommandObjective {
    fn evaluate(&self, request: &EvaluationRequest<'_>) -> f64 {
        let Some(slot) = self.slots.get(request.worker) else {
            return f64::NAN;
        };
        let mut guard = match slot.lock() {
            Ok(guard) => guard,
            Err(poisoned) => poisoned.into_inner(),
        };
        match self.evaluate_in(&mut guard, request) {
            Ok(value) => value,
            Err(message) => {
                eprintln!(
                    "railopt optimize: worker {}, evaluation {} at x = {:?}: {message}; counted as a failed evaluation",
                    request.worker, request.id, request.x
                );
                f64::NAN
            }
        }
    }
}

impl Drop for CommandObjective {
    fn drop(&mut self) {
        for slot in &self.slots {
            if let Ok(mut guard) = slot.lock() {
                if let Some(process) = guard.take() {
                    process.stop();
                }
            }
        }
    }
}

/// Progress on stderr: evaluations, best f, active points, elapsed and remaining time; the
/// evaluation log; the state file.
struct ProgressReport {
    started: Instant,
    terminal: bool,
    log: Option<EvaluationLog>,
    log_error: Option<String>,
    state: Option<PathBuf>,
}

/// The longest `--timeout` accepted, s (about 11.6 days; a Duration holds far more, but
/// larger values are typing errors and 1e20 overflowed it).
const MAX_TIMEOUT_S: f64 = 1e6;

/// Opens the evaluation log and stores the first state before the first evaluation, so an
/// unwritable `--out` or `--state` fails at once. A resumed run appends to its log and first
/// tells the evaluations the log holds but the state does not (see [`durable_run`]).
fn prepare_persistence(
    args: &OptimizeArgs,
    glods: &mut Glods,
) -> Result<(Option<EvaluationLog>, Vec<LoggedEvaluation>), String> {
    let (log, logged) = match (&args.out, &args.resume) {
        (None, _) => (None, Vec::new()),
        (Some(path), None) => (Some(EvaluationLog::create(path)?), Vec::new()),
        (Some(path), Some(_)) => {
            let (log, logged) = EvaluationLog::reopen(path)?;
            let told = durable_run::reconcile(glods, &logged)?;
            if told > 0 {
                eprintln!(
                    "railopt optimize: {told} evaluation(s) of the log told from the log, not evaluated again"
                );
            }
            (Some(log), logged)
        }
    };
    if let Some(path) = &args.state {
        store_state(path, glods).map_err(|e| format!("--state {}: {e}", path.display()))?;
    }
    Ok((log, logged))
}

impl ProgressReport {
    fn line(&self, progress: &Progress) -> String {
        let elapsed = self.started.elapsed().as_secs_f64();
        let remaining = if progress.evaluations > 0 {
            elapsed / progress.evaluations as f64
                * progress.budget.saturating_sub(progress.evaluations) as f64
        } else {
            f64::NAN
        };
        let best = progress
            .best_f
            .map_or("none yet".to_string(), |f| format!("{f:.6e}"));
        format!(
            "evaluations {}/{} | best f {best} | active {} | elapsed {elapsed:.1} s | remaining ≤ {remaining:.1} s",
            progress.evaluations, progress.budget, progress.active_points
        )
    }
}

impl Observer for ProgressReport {
    fn on_evaluation(&mut self, id: u64, x: &[f64], f: f64, progress: &Progress) {
        if let Some(log) = self.log.as_mut() {
            let line = serde_json::json!({ "id": id, "x": x, "f": durable_run::value_json(f) });
            if let Err(e) = log.append(&line) {
                self.log_error.get_or_insert(e.to_string());
            }
        }
        if self.terminal {
            eprint!("\r{}   ", self.line(progress));
        }
    }

    fn on_state(&mut self, glods: &Glods) {
        if let Some(path) = &self.state {
            if let Err(e) = store_state(path, glods) {
                self.log_error
                    .get_or_insert(format!("--state {}: {e}", path.display()));
            }
        }
    }

    fn on_batch(&mut self, progress: &Progress, _glods: &Glods) {
        if !self.terminal {
            eprintln!("railopt optimize: {}", self.line(progress));
        }
    }
}

/// Loads a stored run; its bounds must be those given.
fn resume_from(
    path: &std::path::Path,
    config: &GlodsConfig,
    budget: Option<usize>,
) -> Result<Glods, String> {
    let text =
        railopt::study::files::read_limited(path, railopt::study::files::MAX_FILE_BYTES).map_err(|e| format!("--resume {e}"))?;
    let mut glods =
        Glods::from_state_json(&text).map_err(|e| format!("--resume {}: {e}", path.display()))?;
    let stored = glods.config();
    if stored.lower != config.lower || stored.upper != config.upper {
        return Err(format!(
            "--resume {}: the stored run has bounds {:?}..{:?}, --bounds gives {:?}..{:?}",
            path.display(),
            stored.lower,
            stored.upper,
            config.lower,
            config.upper
        ));
    }
    if let Some(budget) = budget {
        glods
            .set_budget(budget)
            .map_err(|e| format!("--budget: {e}"))?;
    }
    Ok(glods)
}

pub fn run_optimize(args: OptimizeArgs) -> ExitCode {
    match (&args.study, &args.objective_cmd) {
        (Some(study), None) => return cmd_optimize_study::run(&args, study),
        (Some(_), Some(_)) => {
            eprintln!("railopt optimize: give either a STUDY or --objective-cmd, not both");
            return ExitCode::from(2);
        }
        (None, None) => {
            eprintln!("railopt optimize: needs a STUDY, or --bounds and --objective-cmd for a black-box objective");
            return ExitCode::from(2);
        }
        (None, Some(_)) => {}
    }
    let command = args.objective_cmd.clone().unwrap_or_default();
    let Some(bounds) = args.bounds.as_deref() else {
        eprintln!("railopt optimize: --objective-cmd needs --bounds \"l1:u1,l2:u2,...\"");
        return ExitCode::from(2);
    };
    let (lower, upper) = match parse_bounds(bounds) {
        Ok(b) => b,
        Err(message) => {
            eprintln!("railopt optimize: {message}");
            return ExitCode::from(2);
        }
    };
    if !(args.timeout.is_finite() && args.timeout > 0.0 && args.timeout <= MAX_TIMEOUT_S) {
        eprintln!(
            "railopt optimize: --timeout: must be a positive number of seconds up to {MAX_TIMEOUT_S:e}, got {}",
            args.timeout
        );
        return ExitCode::from(2);
    }
    if args.workers == 0 {
        eprintln!("railopt optimize: --workers: must be >= 1");
        return ExitCode::from(2);
    }
    let mut config = if args.reference {
        GlodsConfig::reference(lower, upper)
    } else {
        GlodsConfig::new(lower, upper)
    };
    config.budget = args.budget.unwrap_or(500);
    config.seed = args.seed;
    config.step_tolerance = args.tolerance;
    if let Some(stop) = args.stop.as_deref() {
        config.stop = stop_rule(stop);
    }
    config.min_poll_batch = args.min_poll_batch;
    match args.poll_chunk {
        Some(0) => config.polling = Polling::Complete,
        Some(chunk) => config.polling = Polling::Opportunistic { chunk },
        None => {}
    }
    if let Some(search) = &args.search {
        config.search = match parse_search(search) {
            Ok(s) => s,
            Err(message) => {
                eprintln!("railopt optimize: {message}");
                return ExitCode::from(2);
            }
        };
    }
    if let Err(error) = config.validate() {
        eprintln!("railopt optimize: {error}");
        return ExitCode::from(2);
    }
    let glods = match &args.resume {
        None => Glods::new(config).map_err(|e| e.to_string()),
        Some(path) => resume_from(path, &config, args.budget),
    };
    let mut glods = match glods {
        Ok(g) => g,
        Err(message) => {
            eprintln!("railopt optimize: {message}");
            return ExitCode::from(2);
        }
    };
    let log = match prepare_persistence(&args, &mut glods) {
        Ok((log, _)) => log,
        Err(message) => {
            eprintln!("railopt optimize: {message}");
            return ExitCode::from(2);
        }
    };
    let objective = CommandObjective {
        command,
        timeout: Duration::from_secs_f64(args.timeout),
        slots: (0..args.workers).map(|_| Mutex::new(None)).collect(),
    };
    let mut report = ProgressReport {
        started: Instant::now(),
        terminal: std::io::stderr().is_terminal(),
        log,
        log_error: None,
        state: args.state.clone(),
    };
    let result = run_from(glods, &objective, args.workers, &mut report);
    drop(objective);
    if report.terminal {
        eprintln!();
    }
    let persistence_failed = report.log_error.is_some();
    if let Some(error) = &report.log_error {
        eprintln!("railopt optimize: writing the evaluation log or the state failed: {error}");
    }
    let result = match result {
        Ok(r) => r,
        Err(error) => {
            eprintln!("railopt optimize: {error}");
            return ExitCode::from(1);
        }
    };
    let failed = result
        .glods
        .evaluations()
        .iter()
        .filter(|r| !r.f.is_some_and(f64::is_finite))
        .count();
    eprintln!(
        "railopt optimize: {} ({failed} failed evaluations)",
        result.finish_reason
    );
    if args.json {
        let active: Vec<serde_json::Value> = result
            .active_points
            .iter()
            .map(|a| serde_json::json!({ "x": a.x, "f": a.f, "step": a.step, "radius": a.radius }))
            .collect();
        let output = serde_json::json!({
            "best": result.best.as_ref().map(|(x, f)| serde_json::json!({ "x": x, "f": f })),
            "evaluations": result.evaluations,
            "failed_evaluations": failed,
            "active_points": active,
            "finish": result.finish_reason,
            "message": result.finish_reason.to_string(),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&output).unwrap_or_default()
        );
    } else {
        match &result.best {
            Some((x, f)) => println!(
                "best f = {f} at x = {x:?} after {} evaluations",
                result.evaluations
            ),
            None => println!("no finite value in {} evaluations", result.evaluations),
        }
        println!("active points (local minimisers found, each with its basin), best first:");
        for a in &result.active_points {
            println!(
                "  f = {:<14.8e} x = {:?}  (step {:.2e}{}, basin of {} evaluations)",
                a.f,
                a.x,
                a.step,
                if a.converged { ", converged" } else { "" },
                a.basin_evaluations
            );
        }
    }
    if persistence_failed || matches!(result.finish_reason, FinishReason::BudgetAllFailed { .. }) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// `--stop`'s value (clap has checked it is one of the two).
pub fn stop_rule(text: &str) -> railopt::glods::StopRule {
    if text == "converged" {
        railopt::glods::StopRule::Converged
    } else {
        railopt::glods::StopRule::Budget
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_parse_and_errors_name_the_item() {
        assert_eq!(
            parse_bounds("-5:10, 0:15"),
            Ok((vec![-5.0, 0.0], vec![10.0, 15.0]))
        );
        let error = parse_bounds("0:1,2:x").expect_err("not a number");
        assert!(
            error.contains("item 2") && error.contains("\"x\""),
            "{error}"
        );
        let error = parse_bounds("0:1,3:2").expect_err("empty range");
        assert!(
            error.contains("item 2") && error.contains("greater"),
            "{error}"
        );
        assert!(parse_bounds("0-1")
            .expect_err("no colon")
            .contains("lower:upper"));
    }

    #[test]
    fn values_parse_inf_and_nan() {
        assert_eq!(parse_value("1.5\n"), Some(1.5));
        assert_eq!(parse_value("inf"), Some(f64::INFINITY));
        assert!(parse_value("nan").is_some_and(f64::is_nan));
        assert_eq!(parse_value("hello"), None);
        assert_eq!(parse_value("\n"), None);
    }
}
