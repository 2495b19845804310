//! The native GLODS driver: asks [`Glods`] for a batch, evaluates it on W threads
//! (`std::thread::scope`), tells every value as it arrives and reports progress to an
//! [`Observer`] (argmin style: the algorithm never prints). Because the optimiser merges a
//! batch in generation order only once it is complete, and the batch structure does not
//! depend on W, the evaluations are the same, in the same order, for every W and every
//! finishing order; W only changes the wall time (`RunResult::rounds`).
//!
//! The vehicle study plugs in by implementing [`Evaluator`] for its simulation
//! and [`Observer`] for its progress bar and evaluation log.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};

use super::config::GlodsConfig;
use super::optimizer::{ActivePoint, EvaluationResult, FinishReason, Glods};
use super::GlodsError;

/// One point to evaluate, handed to the evaluator on worker thread `worker`.
#[derive(Debug, Clone, Copy)]
pub struct EvaluationRequest<'a> {
    /// Evaluation id (position in the optimiser's log).
    pub id: u64,
    /// Index of the worker thread, 0..W: an evaluator with per-worker resources (a process,
    /// a simulation buffer) uses its own slot.
    pub worker: usize,
    /// The design point, in the variables' own units.
    pub x: &'a [f64],
}

/// An objective evaluated concurrently by W workers. A non-finite value (or a panic) is a
/// failed evaluation: recorded, never merged.
pub trait Evaluator: Sync {
    fn evaluate(&self, request: &EvaluationRequest<'_>) -> f64;
}

/// Plain functions are evaluators.
impl<F: Fn(&[f64]) -> f64 + Sync> Evaluator for F {
    fn evaluate(&self, request: &EvaluationRequest<'_>) -> f64 {
        self(request.x)
    }
}

/// Where the run stands, after each evaluation and each batch.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    pub evaluations: usize,
    pub budget: usize,
    pub best_f: Option<f64>,
    pub best_x: Option<Vec<f64>>,
    pub active_points: usize,
    pub iteration: u64,
}

/// Progress callbacks, called on the coordinating thread.
pub trait Observer {
    /// An evaluation finished (in arrival order).
    fn on_evaluation(&mut self, _id: u64, _x: &[f64], _f: f64, _progress: &Progress) {}
    /// A batch was merged (fixed order); `glods` is the optimiser after the merge, e.g. to
    /// store its state (`glods.state_json()`) so a stopped run can be resumed.
    fn on_batch(&mut self, _progress: &Progress, _glods: &Glods) {}
    /// The optimiser's state changed: a batch was asked (its points are in the state as
    /// asked, not told), or one evaluation was told (called right after its
    /// [`Observer::on_evaluation`]). Storing `glods.state_json()` here keeps a resumable
    /// state after every evaluation, not only after every batch.
    fn on_state(&mut self, _glods: &Glods) {}
}

/// An observer that observes nothing.
pub struct NoObserver;
impl Observer for NoObserver {}

/// The outcome of [`run`].
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Best finite evaluation: (x, f).
    pub best: Option<(Vec<f64>, f64)>,
    pub evaluations: usize,
    /// The local minimisers found, best first.
    pub active_points: Vec<ActivePoint>,
    pub finish_reason: FinishReason,
    /// Batches evaluated.
    pub batches: usize,
    /// Σ ceil(batch size / W): the wall time in units of one evaluation when all take equally
    /// long.
    pub rounds: usize,
    /// The optimiser at the end (its log, its state for a later resume).
    pub glods: Glods,
}

/// Optimises `config`'s box (bounds, budget, seed, settings) with `workers` threads.
pub fn run<E: Evaluator, O: Observer>(
    config: GlodsConfig,
    evaluator: &E,
    workers: usize,
    observer: &mut O,
) -> Result<RunResult, GlodsError> {
    run_from(Glods::new(config)?, evaluator, workers, observer)
}

fn progress_of(glods: &Glods) -> Progress {
    let best = glods.best();
    Progress {
        evaluations: glods.evaluations_used(),
        budget: glods.config().budget,
        best_f: best.as_ref().map(|b| b.1),
        best_x: best.map(|b| b.0),
        active_points: glods.stored_points().iter().filter(|p| p.active).count(),
        iteration: glods.iteration(),
    }
}

/// Continues a run (new or restored from its state) until it finishes.
pub fn run_from<E: Evaluator, O: Observer>(
    mut glods: Glods,
    evaluator: &E,
    workers: usize,
    observer: &mut O,
) -> Result<RunResult, GlodsError> {
    if workers == 0 {
        return Err(GlodsError::InvalidConfig {
            field: "workers".into(),
            message: "must be >= 1".into(),
        });
    }
    let mut batches = 0;
    let mut rounds = 0;
    let (job_sender, job_receiver) = mpsc::channel::<(u64, Vec<f64>)>();
    let job_receiver = Arc::new(Mutex::new(job_receiver));
    let (result_sender, result_receiver) = mpsc::channel::<EvaluationResult>();
    let outcome = std::thread::scope(|scope| {
        for worker in 0..workers {
            let jobs = Arc::clone(&job_receiver);
            let results = result_sender.clone();
            scope.spawn(move || loop {
                let job = match jobs.lock() {
                    Ok(receiver) => receiver.recv(),
                    Err(_) => return,
                };
                let Ok((id, x)) = job else { return };
                let request = EvaluationRequest { id, worker, x: &x };
                let f = catch_unwind(AssertUnwindSafe(|| evaluator.evaluate(&request)))
                    .unwrap_or(f64::NAN);
                if results.send(EvaluationResult { id, f }).is_err() {
                    return;
                }
            });
        }
        drop(result_sender);
        let result = (|| -> Result<(), GlodsError> {
            loop {
                let batch = glods.ask();
                if batch.points.is_empty() {
                    return Ok(());
                }
                batches += 1;
                rounds += batch.points.len().div_ceil(workers);
                observer.on_state(&glods);
                let mut coordinates = std::collections::HashMap::new();
                for point in &batch.points {
                    coordinates.insert(point.id, point.x.clone());
                    if job_sender.send((point.id, point.x.clone())).is_err() {
                        return Err(GlodsError::InvalidState {
                            message: "evaluator threads stopped".into(),
                        });
                    }
                }
                for _ in 0..batch.points.len() {
                    let Ok(result) = result_receiver.recv() else {
                        return Err(GlodsError::InvalidState {
                            message: "evaluator threads stopped".into(),
                        });
                    };
                    glods.tell(&[result])?;
                    let x = coordinates.get(&result.id).cloned().unwrap_or_default();
                    observer.on_evaluation(result.id, &x, result.f, &progress_of(&glods));
                    observer.on_state(&glods);
                }
                observer.on_batch(&progress_of(&glods), &glods);
            }
        })();
        drop(job_sender);
        result
    });
    outcome?;
    let finish_reason = glods
        .finish_reason()
        .cloned()
        .unwrap_or(FinishReason::Budget {
            evaluations: glods.evaluations_used(),
        });
    Ok(RunResult {
        best: glods.best().map(|(x, f, _)| (x, f)),
        evaluations: glods.evaluations_used(),
        active_points: glods.active_points(),
        finish_reason,
        batches,
        rounds,
        glods,
    })
}
