//! The GLODS iteration (Custódio & Madeira 2015, Algorithm 2.1; `shared/reference/glods.md`)
//! as an ask/tell state machine: [`Glods::ask`] returns the next batch of points to evaluate,
//! [`Glods::tell`] takes their values; the optimiser never calls an objective itself.
//!
//! One iteration is a search batch (the 2^n-centres or sequence points, merged in generation
//! order; a success skips the poll) or a poll batch (the poll sets of one or more active
//! centres, each merged in generation order), followed by the step update: the new active
//! points of a successful poll get α ← γ α and r ← max(r, α); the centre of an unsuccessful poll
//! gets α ← β α. Radii never shrink. The batch structure depends on the algorithm state and
//! the configuration only, never on how many evaluators run or in which order their results
//! arrive, so a seed fixes the sequence of evaluations.
//!
//! Between iterations, every `quadratic_model_every` evaluations, the quadratic model's
//! minimiser is evaluated (`BatchKind::Quadratic`, merged like a search point): by default a
//! trust-region step whose radius follows the achieved/predicted decrease, or a geometry
//! point when the model predicts none (`quadratic_due`, `update_trust_region`); in five or more
//! variables its model keeps the previous one's curvature (the least-change model,
//! `trust_region_step`) until the points determine a full quadratic; the search
//! step puts the RBF surrogate's proposals first (`search_step_points`). With the budget rule
//! the run does not end when every active point has converged: the search step runs instead.
//!
//! Failed evaluations (+∞, NaN, −∞: a derailment, a crashed simulation) are recorded in the
//! evaluation log and never merged into the list, and every batch spends budget, so a region
//! where every value is infinite ends at the budget (the reference code loops forever there).
//! A cache returns the value of a point already evaluated for free.

use std::collections::HashMap;

use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use super::config::{
    GlodsConfig, PollDirections, Polling, SearchRule, SearchStrategy, StopRule, SurrogateSearch,
};
use super::merge::{merge, squared_distance, MergeOutcome, StoredPoint};
use super::{poll, quadratic, search, surrogate, GlodsError};

/// A point asked for, in the variables' own units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AskedPoint {
    /// Evaluation id: the position of the point in the evaluation log.
    pub id: u64,
    pub x: Vec<f64>,
}

/// The points of one batch; evaluate them in any order, on any number of workers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Batch {
    /// Batch number (0 for the initial search).
    pub batch: u64,
    pub points: Vec<AskedPoint>,
}

/// The value of one asked point (non-finite = failed evaluation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvaluationResult {
    pub id: u64,
    #[serde(with = "crate::json_f64::non_finite")]
    pub f: f64,
}

/// One entry of the evaluation log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationRecord {
    pub id: u64,
    pub batch: u64,
    /// Normalised coordinates.
    pub y: Vec<f64>,
    /// The variables' own units.
    pub x: Vec<f64>,
    /// None until told; +∞ for a failed evaluation (serialised as "inf").
    #[serde(with = "crate::json_f64::optional")]
    pub f: Option<f64>,
}

/// An active point: the approximation of one local minimiser.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActivePoint {
    pub x: Vec<f64>,
    pub f: f64,
    /// Step α (normalised).
    pub step: f64,
    /// Comparison radius r (normalised).
    pub radius: f64,
    pub evaluation: u64,
    /// The step is below the tolerance: the minimiser is resolved to it.
    #[serde(default)]
    pub converged: bool,
    /// Its basin as seen so far: the evaluated points (finite values) nearer to this active
    /// point than to any other (normalised distance), itself included.
    #[serde(default)]
    pub basin_evaluations: usize,
}

/// Why the run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum FinishReason {
    /// The evaluation budget is spent.
    Budget { evaluations: usize },
    /// The budget is spent and every evaluation failed (all infinite or NaN).
    BudgetAllFailed { evaluations: usize },
    /// Every active point has α below the tolerance.
    StepTolerance {
        tolerance: f64,
        active_points: usize,
    },
    /// Many iterations in a row produced no point to evaluate (every candidate cached or out
    /// of the box): nothing new can be learnt.
    NoNewPoints { iterations: usize },
}

impl std::fmt::Display for FinishReason {
    fn fmt(&self, out: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FinishReason::Budget { evaluations } => write!(out, "evaluation budget of {evaluations} spent"),
            FinishReason::BudgetAllFailed { evaluations } => write!(
                out,
                "evaluation budget of {evaluations} spent without a single finite value: every evaluation \
                 was infinite or NaN (failed); check the bounds and the objective"
            ),
            FinishReason::StepTolerance { tolerance, active_points } => write!(
                out,
                "converged: all {active_points} active points have a step below {tolerance} (normalised)"
            ),
            FinishReason::NoNewPoints { iterations } => {
                write!(out, "stopped: {iterations} iterations in a row gave no new point to evaluate")
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum BatchKind {
    Initial,
    Search,
    /// Complete poll of the listed centres (indices into the list).
    Poll {
        centres: Vec<usize>,
    },
    /// One chunk of an opportunistic poll.
    PollChunk {
        centre: usize,
    },
    /// Minimisers of the diagonal quadratic models of failed polls.
    Model,
    /// The regression quadratic's minimiser (merged like a search point).
    Quadratic,
}

/// A trust-region step of the quadratic model awaiting its value: f at its centre and the
/// decrease the model predicts (None for a geometry point, which has no prediction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct QuadraticTrial {
    base: f64,
    predicted: Option<f64>,
}

/// What a failed poll leaves for the model search: centre, value, step and directions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PollRecord {
    centre: Vec<f64>,
    value: f64,
    step: f64,
    directions: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct BatchItem {
    y: Vec<f64>,
    /// Evaluation id (a new one, or the cached one).
    evaluation: u64,
    /// Which poll set of the batch the point belongs to (0 for searches).
    group: usize,
    /// Coordinate poll direction that produced the point.
    #[serde(default)]
    direction: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PendingBatch {
    batch: u64,
    kind: BatchKind,
    items: Vec<BatchItem>,
    /// Evaluations of this batch not yet told.
    waiting: Vec<u64>,
    /// The directions of each poll set (for the model search).
    #[serde(default)]
    polls: Vec<PollRecord>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct OpportunisticPoll {
    centre: usize,
    points: Vec<Vec<f64>>,
    #[serde(default)]
    directions: Vec<Option<usize>>,
    next: usize,
    poll: Option<PollRecord>,
}

/// Everything the optimiser knows; serialised for pause / store / resume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlodsState {
    pub config: GlodsConfig,
    points: Vec<StoredPoint>,
    evaluations: Vec<EvaluationRecord>,
    search: search::SearchProgress,
    random_streams: u64,
    iteration: u64,
    batches: u64,
    unsuccessful_iterations: usize,
    poll_after_search: bool,
    empty_iterations: usize,
    opportunistic: Option<OpportunisticPoll>,
    #[serde(default)]
    model_points: Vec<Vec<f64>>,
    pending: Option<PendingBatch>,
    best: Option<u64>,
    finished: Option<FinishReason>,
    /// Exploring points proposed (cycles their weight).
    #[serde(default)]
    surrogate_searches: u64,
    /// Evaluations made when the last quadratic-model point was prepared.
    #[serde(default)]
    quadratic_at: usize,
    /// The trust radius of the quadratic step (normalised, ∞-norm); 0 before the first.
    #[serde(default)]
    quadratic_radius: f64,
    /// The quadratic step in flight: f at its centre and the decrease its model predicts.
    #[serde(default)]
    quadratic_trial: Option<QuadraticTrial>,
    /// Geometry points proposed (cycles their direction).
    #[serde(default)]
    quadratic_geometry: u64,
    /// The Hessian of the last least-change model (normalised coordinates, units of f; n × n,
    /// row major; empty before the first or in fewer than five variables).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    quadratic_hessian: Vec<f64>,
}

/// The GLODS optimiser. Serialises to its full state (`serde_json::to_string(&glods)`), and
/// a deserialised copy continues exactly as the original would have.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "GlodsState", into = "GlodsState")]
pub struct Glods {
    state: GlodsState,
    cache: HashMap<Vec<u64>, u64>,
}

impl From<Glods> for GlodsState {
    fn from(glods: Glods) -> GlodsState {
        glods.state
    }
}

impl TryFrom<GlodsState> for Glods {
    type Error = GlodsError;
    fn try_from(state: GlodsState) -> Result<Glods, GlodsError> {
        state.config.validate()?;
        let n = state.config.dimension();
        for (index, record) in state.evaluations.iter().enumerate() {
            if record.id != index as u64 || record.y.len() != n {
                return Err(GlodsError::InvalidState {
                    message: format!(
                        "evaluations[{index}]: id {} or dimension {} inconsistent",
                        record.id,
                        record.y.len()
                    ),
                });
            }
        }
        let count = state.evaluations.len() as u64;
        let bad_point = state
            .points
            .iter()
            .position(|p| p.y.len() != n || p.evaluation >= count);
        if let Some(index) = bad_point {
            return Err(GlodsError::InvalidState {
                message: format!("points[{index}]: inconsistent with the evaluations"),
            });
        }
        let cache = state
            .evaluations
            .iter()
            .map(|r| (cache_key(&r.y), r.id))
            .collect();
        Ok(Glods { state, cache })
    }
}

/// Iterations without any point to evaluate before the run is declared stalled.
const MAX_EMPTY_ITERATIONS: usize = 10_000;

fn cache_key(y: &[f64]) -> Vec<u64> {
    y.iter()
        .map(|&c| {
            if c == 0.0 {
                0.0f64.to_bits()
            } else {
                c.to_bits()
            }
        })
        .collect()
}

impl Glods {
    /// A new run; the configuration is validated.
    pub fn new(config: GlodsConfig) -> Result<Glods, GlodsError> {
        config.validate()?;
        let state = GlodsState {
            config,
            points: Vec::new(),
            evaluations: Vec::new(),
            search: search::SearchProgress::default(),
            random_streams: 0,
            iteration: 0,
            batches: 0,
            unsuccessful_iterations: 0,
            poll_after_search: false,
            empty_iterations: 0,
            opportunistic: None,
            model_points: Vec::new(),
            pending: None,
            best: None,
            finished: None,
            surrogate_searches: 0,
            quadratic_at: 0,
            quadratic_radius: 0.0,
            quadratic_trial: None,
            quadratic_hessian: Vec::new(),
            quadratic_geometry: 0,
        };
        Ok(Glods {
            state,
            cache: HashMap::new(),
        })
    }

    /// Restores a run from [`Glods::state_json`].
    pub fn from_state_json(text: &str) -> Result<Glods, GlodsError> {
        serde_json::from_str(text).map_err(|e| GlodsError::InvalidState {
            message: e.to_string(),
        })
    }

    /// The complete state as JSON.
    pub fn state_json(&self) -> String {
        // Serialising plain data with string keys cannot fail.
        serde_json::to_string(&self.state).unwrap_or_default()
    }

    pub fn config(&self) -> &GlodsConfig {
        &self.state.config
    }

    /// The next batch to evaluate. While a batch is out, asking again returns its points that
    /// have not been told yet. An empty batch means the run is finished.
    pub fn ask(&mut self) -> Batch {
        if let Some(pending) = &self.state.pending {
            return self.batch_of(pending);
        }
        loop {
            if self.state.finished.is_some() {
                return Batch {
                    batch: self.state.batches,
                    points: Vec::new(),
                };
            }
            let pending = self.prepare_batch();
            if pending.waiting.is_empty() {
                // Everything cached or nothing generated: process at once.
                self.process(pending);
                self.state.empty_iterations += 1;
                if self.state.empty_iterations >= MAX_EMPTY_ITERATIONS
                    && self.state.finished.is_none()
                {
                    self.state.finished = Some(FinishReason::NoNewPoints {
                        iterations: self.state.empty_iterations,
                    });
                }
                continue;
            }
            self.state.empty_iterations = 0;
            let batch = self.batch_of(&pending);
            self.state.pending = Some(pending);
            return batch;
        }
    }

    /// Takes values of asked points, in any order and any grouping. When the last point of the
    /// batch is told the batch is merged in generation order.
    pub fn tell(&mut self, results: &[EvaluationResult]) -> Result<(), GlodsError> {
        let Some(pending) = self.state.pending.as_mut() else {
            return match results.first() {
                Some(result) => Err(GlodsError::UnknownEvaluation { id: result.id }),
                None => Ok(()),
            };
        };
        // Check all before changing anything.
        for (k, result) in results.iter().enumerate() {
            if !pending.waiting.contains(&result.id)
                || results[..k].iter().any(|r| r.id == result.id)
            {
                let known = (result.id as usize) < self.state.evaluations.len();
                return Err(if known {
                    GlodsError::AlreadyTold { id: result.id }
                } else {
                    GlodsError::UnknownEvaluation { id: result.id }
                });
            }
        }
        for result in results {
            pending.waiting.retain(|&id| id != result.id);
            let value = if result.f.is_finite() {
                result.f
            } else {
                f64::INFINITY
            };
            if let Some(record) = self.state.evaluations.get_mut(result.id as usize) {
                record.f = Some(value);
            }
            if value.is_finite() {
                let better = match self.state.best {
                    None => true,
                    Some(best) => {
                        let best_f = self
                            .state
                            .evaluations
                            .get(best as usize)
                            .and_then(|r| r.f)
                            .unwrap_or(f64::INFINITY);
                        value < best_f || (value == best_f && result.id < best)
                    }
                };
                if better {
                    self.state.best = Some(result.id);
                }
            }
        }
        if pending.waiting.is_empty() {
            if let Some(done) = self.state.pending.take() {
                self.process(done);
            }
        }
        Ok(())
    }

    /// Changes the evaluation budget of a run (e.g. to continue a resumed run further). A run
    /// that had ended on its budget continues when the new budget is larger.
    pub fn set_budget(&mut self, budget: usize) -> Result<(), GlodsError> {
        let used = self.state.evaluations.len();
        if budget < used || budget == 0 {
            return Err(GlodsError::InvalidConfig {
                field: "budget".into(),
                message: format!("{budget} is below the {used} evaluations already made"),
            });
        }
        self.state.config.budget = budget;
        let ended_on_budget = matches!(
            self.state.finished,
            Some(FinishReason::Budget { .. } | FinishReason::BudgetAllFailed { .. })
        );
        if ended_on_budget && budget > used {
            self.state.finished = None;
        }
        Ok(())
    }

    pub fn is_finished(&self) -> bool {
        self.state.finished.is_some()
    }

    pub fn finish_reason(&self) -> Option<&FinishReason> {
        self.state.finished.as_ref()
    }

    /// Evaluations asked so far (cache hits excluded).
    pub fn evaluations_used(&self) -> usize {
        self.state.evaluations.len()
    }

    /// The evaluation log, in id order.
    pub fn evaluations(&self) -> &[EvaluationRecord] {
        &self.state.evaluations
    }

    /// Best finite evaluation so far: (x, f, id).
    pub fn best(&self) -> Option<(Vec<f64>, f64, u64)> {
        let id = self.state.best?;
        let record = self.state.evaluations.get(id as usize)?;
        Some((record.x.clone(), record.f?, id))
    }

    /// The active points (the local minimisers found, each with its basin), best first.
    pub fn active_points(&self) -> Vec<ActivePoint> {
        let stored: Vec<&StoredPoint> = self.state.points.iter().filter(|p| p.active).collect();
        let mut basins = vec![0usize; stored.len()];
        for record in &self.state.evaluations {
            if !record.f.is_some_and(f64::is_finite) {
                continue;
            }
            let nearest = stored
                .iter()
                .enumerate()
                .map(|(k, p)| (k, squared_distance(&p.y, &record.y)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            if let Some((k, _)) = nearest {
                basins[k] += 1;
            }
        }
        let tolerance = self.state.config.step_tolerance;
        let mut active: Vec<ActivePoint> = stored
            .iter()
            .zip(basins)
            .map(|(p, basin)| ActivePoint {
                x: self.state.config.to_physical(&p.y),
                f: p.f,
                step: p.step,
                radius: p.radius,
                evaluation: p.evaluation,
                converged: p.step < tolerance,
                basin_evaluations: basin,
            })
            .collect();
        active.sort_by(|a, b| a.f.total_cmp(&b.f).then(a.evaluation.cmp(&b.evaluation)));
        active
    }

    /// The stored list (normalised), for inspection.
    pub fn stored_points(&self) -> &[StoredPoint] {
        &self.state.points
    }

    /// Iterations completed (the initial search is iteration 0).
    pub fn iteration(&self) -> u64 {
        self.state.iteration
    }

    fn batch_of(&self, pending: &PendingBatch) -> Batch {
        let points = pending
            .waiting
            .iter()
            .filter_map(|&id| self.state.evaluations.get(id as usize))
            .map(|r| AskedPoint {
                id: r.id,
                x: r.x.clone(),
            })
            .collect();
        Batch {
            batch: pending.batch,
            points,
        }
    }

    fn next_rng(&mut self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.state.config.seed);
        rng.set_stream(self.state.random_streams);
        self.state.random_streams += 1;
        rng
    }

    fn pollable_centres(&self) -> Vec<usize> {
        let tolerance = self.state.config.step_tolerance;
        let mut centres: Vec<usize> = (0..self.state.points.len())
            .filter(|&i| self.state.points[i].active && self.state.points[i].step >= tolerance)
            .collect();
        centres.sort_by(|&a, &b| {
            self.state.points[a]
                .f
                .total_cmp(&self.state.points[b].f)
                .then(a.cmp(&b))
        });
        centres
    }

    /// The best active point's step is below the tolerance.
    fn incumbent_converged(&self) -> bool {
        self.best_active()
            .is_some_and(|p| p.step < self.state.config.step_tolerance)
    }

    /// The active point of least f (the earliest evaluation among equal values).
    fn best_active(&self) -> Option<&StoredPoint> {
        self.state
            .points
            .iter()
            .filter(|p| p.active)
            .min_by(|a, b| a.f.total_cmp(&b.f).then(a.evaluation.cmp(&b.evaluation)))
    }

    fn search_due(&self, pollable: usize) -> bool {
        if pollable == 0 {
            return true;
        }
        if self.state.poll_after_search {
            return false;
        }
        match self.state.config.search_rule {
            SearchRule::AfterUnsuccessful { iterations } => {
                // Once the best point is resolved, every iteration searches before polishing
                // the other active points (with the surrogate and the budget rule; the
                // reference keeps its rule).
                (self.state.config.stop == StopRule::Budget
                    && self.state.config.surrogate == SurrogateSearch::Rbf
                    && self.incumbent_converged())
                    || self.state.unsuccessful_iterations >= iterations
            }
            SearchRule::WhenFewActive { min_active } => pollable <= min_active,
        }
    }

    /// The search points of one search step: the surrogate's proposals (when it is on and
    /// can be fitted), then the space-filling points — these only while the surrogate cannot
    /// be fitted or once the best active point (or every one) has converged.
    fn search_step_points(&mut self) -> Vec<Vec<f64>> {
        let mut points = self.surrogate_points();
        let converged = self.pollable_centres().is_empty() || self.incumbent_converged();
        if points.is_empty() || converged {
            points.extend(self.search_points(false));
        }
        points
    }

    /// Weights of the surrogate value for the exploring point, cycled over the searches
    /// (Regis & Shoemaker 2007 cycle 0.3, 0.5, 0.8, 0.95; 0.95 is the minimiser's role here).
    const EXPLORE_WEIGHTS: [f64; 3] = [0.3, 0.5, 0.8];

    /// The quadratic-model point between iterations, when `quadratic_model_every`
    /// evaluations were made since the last one (None when not due or the model gives none).
    fn quadratic_due(&mut self) -> Option<Vec<Vec<f64>>> {
        let used = self.state.evaluations.len();
        let every = self.state.config.quadratic_model_every;
        if every == 0 || self.state.poll_after_search || used < self.state.quadratic_at + every {
            return None;
        }
        self.state.quadratic_at = used;
        let (points, values, best) = self.finite_evaluations()?;
        let all_points: Vec<Vec<f64>> =
            self.state.evaluations.iter().map(|r| r.y.clone()).collect();
        let tolerance = self.state.config.step_tolerance;
        // In one or two variables every other model step is the model's own minimiser (the
        // plain model point): on rugged low-dimensional functions its long jumps find the basin
        // sooner than trust-region steps held near the best point, which then refine it
        // (docs/glods-benchmark.md: 2-variable problems solved by 100 and 300 evaluations).
        let minimiser_turn = self.state.config.dimension() <= 2 && (used / every) % 2 == 0;
        if !self.state.config.quadratic_trust_region || minimiser_turn {
            return quadratic::quadratic_model_point(
                &points,
                &values,
                best,
                &all_points,
                tolerance,
            )
            .map(|y| vec![y]);
        }
        if !(self.state.quadratic_radius >= Self::MIN_TRUST_RADIUS) {
            self.state.quadratic_radius = self.state.config.initial_step;
        }
        let radius = self.state.quadratic_radius;
        let proposal = self.trust_region_step(&points, &values, best, radius, &all_points);
        let Some((y, predicted)) = proposal else {
            return Some(vec![self.geometry_point(&points[best], values[best])]);
        };
        self.state.quadratic_trial = Some(QuadraticTrial {
            base: values[best],
            predicted: Some(predicted),
        });
        Some(vec![y])
    }

    /// The trust-region step of radius `radius` from the best point with its predicted
    /// decrease. In five or more variables, while the points do not yet determine a full
    /// quadratic, the model is the least-change one through the 3n + 1 nearest points (its
    /// Hessian kept for the next step, as NEWUOA/BOBYQA keep theirs); otherwise the regression
    /// or least-Frobenius model of `quadratic::trust_region_point`. Measured on the peer
    /// benchmark (docs/glods-benchmark.md): problems solved by 300 evaluations 83.3 → 85.3.
    fn trust_region_step(
        &mut self,
        points: &[Vec<f64>],
        values: &[f64],
        best: usize,
        radius: f64,
        all_points: &[Vec<f64>],
    ) -> Option<(Vec<f64>, f64)> {
        let n = self.state.config.dimension();
        // Points closer than this to an evaluated one teach the model nothing new.
        let separation = 0.01 * self.state.config.step_tolerance.min(radius);
        if n < Self::LEAST_CHANGE_MIN_DIMENSION || points.len() > quadratic::coefficient_count(n)
        {
            return quadratic::trust_region_point(
                points,
                values,
                best,
                radius,
                all_points,
                separation,
            );
        }
        let (y, predicted, hessian) = quadratic::least_change_point(
            points,
            values,
            best,
            3 * n + 1,
            &self.state.quadratic_hessian,
            radius,
            all_points,
            separation,
        )?;
        // The state is JSON: a Hessian that overflowed is dropped rather than stored.
        if hessian.iter().all(|h| h.is_finite()) {
            self.state.quadratic_hessian = hessian;
        }
        Some((y, predicted))
    }

    /// The least-change model is used from this many variables on (`trust_region_step`).
    const LEAST_CHANGE_MIN_DIMENSION: usize = 5;

    /// When the model predicts no decrease (or only at an evaluated point), a point that
    /// improves its geometry: the best point moved by the trust radius along the next of the
    /// 2n signed coordinate directions; the radius halves after each full cycle (the
    /// model-improvement step of derivative-free trust-region methods, Conn, Scheinberg &
    /// Vicente §10.3).
    fn geometry_point(&mut self, centre: &[f64], base: f64) -> Vec<f64> {
        let n = centre.len();
        let index = (self.state.quadratic_geometry % (2 * n) as u64) as usize;
        self.state.quadratic_geometry += 1;
        let radius = self.state.quadratic_radius;
        if self.state.quadratic_geometry % (2 * n) as u64 == 0 {
            self.state.quadratic_radius *= 0.5;
        }
        let (axis, sign) = (index / 2, if index % 2 == 0 { 1.0 } else { -1.0 });
        let mut y = centre.to_vec();
        let forward = centre[axis] + sign * radius;
        y[axis] = if (0.0..=1.0).contains(&forward) {
            forward
        } else {
            (centre[axis] - sign * radius).clamp(0.0, 1.0)
        };
        self.state.quadratic_trial = Some(QuadraticTrial {
            base,
            predicted: None,
        });
        y
    }

    /// Below this trust radius the quadratic step starts again from the initial step.
    const MIN_TRUST_RADIUS: f64 = 1e-7;

    /// Updates the trust radius from the value of the quadratic step (ratio of achieved to
    /// predicted decrease, thresholds 1/4 and 3/4, Conn, Gould & Toint, *Trust-Region
    /// Methods*, §6.1); a step that lowers the best value asks for the next one at once.
    fn update_trust_region(&mut self, items: &[&BatchItem]) {
        let Some(trial) = self.state.quadratic_trial.take() else {
            return;
        };
        let f = items
            .first()
            .map_or(f64::INFINITY, |item| self.value_of(item.evaluation));
        if f < trial.base {
            // Due again at once (`quadratic_due` counts evaluations from `quadratic_at`).
            self.state.quadratic_at = 0;
        }
        // A geometry point has no model prediction to judge.
        let Some(predicted) = trial.predicted else {
            return;
        };
        let ratio = (trial.base - f) / predicted;
        if ratio >= 0.75 {
            self.state.quadratic_radius = (2.0 * self.state.quadratic_radius).min(0.5);
        } else if !(ratio >= 0.25) {
            self.state.quadratic_radius *= 0.5;
        }
    }

    /// The evaluated points with a finite value (normalised), their values and the index of
    /// the best (the first of equal values); None when there is none.
    fn finite_evaluations(&self) -> Option<(Vec<Vec<f64>>, Vec<f64>, usize)> {
        let mut points = Vec::new();
        let mut values = Vec::new();
        let mut best: Option<usize> = None;
        for record in &self.state.evaluations {
            if let Some(f) = record.f.filter(|f| f.is_finite()) {
                if best.is_none_or(|b| f < values[b]) {
                    best = Some(points.len());
                }
                points.push(record.y.clone());
                values.push(f);
            }
        }
        best.map(|best| (points, values, best))
    }

    /// The RBF model's search points: its minimiser and, once the best active point has
    /// converged (or nothing is left to poll), the exploring point. Empty while the model cannot
    /// be fitted (fewer than 2 (n + 1) finite values).
    fn surrogate_points(&mut self) -> Vec<Vec<f64>> {
        if self.state.config.surrogate != SurrogateSearch::Rbf {
            return Vec::new();
        }
        let n = self.state.config.dimension();
        let Some((points, values, best)) = self.finite_evaluations() else {
            return Vec::new();
        };
        if points.len() < 2 * (n + 1) {
            return Vec::new();
        }
        let local_scale = self
            .best_active()
            .map_or(self.state.config.initial_step, |p| p.step);
        let all_points: Vec<Vec<f64>> =
            self.state.evaluations.iter().map(|r| r.y.clone()).collect();
        let cycle = Self::EXPLORE_WEIGHTS;
        let explore_weight = if self.pollable_centres().is_empty() || self.incumbent_converged() {
            let weight = cycle[(self.state.surrogate_searches % cycle.len() as u64) as usize];
            self.state.surrogate_searches += 1;
            Some(weight)
        } else {
            None
        };
        let mut rng = self.next_rng();
        let input = surrogate::SurrogateInput {
            points: &points,
            values: &values,
            best,
            local_scale,
            min_distance: self.state.config.step_tolerance,
            all_points: &all_points,
            explore_weight,
        };
        surrogate::propose(&input, &mut rng)
    }

    fn search_points(&mut self, initial: bool) -> Vec<Vec<f64>> {
        let n = self.state.config.dimension();
        let count = self.state.config.points_per_search();
        let mut points = match self.state.config.search {
            SearchStrategy::TwoNCentres => return search::two_n_centres(n, &mut self.state.search),
            SearchStrategy::Random => {
                let mut rng = self.next_rng();
                search::random_points(n, count, &mut rng)
            }
            SearchStrategy::LatinHypercube => {
                let mut rng = self.next_rng();
                search::latin_hypercube(n, count, &mut rng)
            }
            SearchStrategy::Halton => search::halton(n, count, &mut self.state.search),
            SearchStrategy::Sobol => search::sobol(n, count, &mut self.state.search),
        };
        if initial {
            points.insert(0, vec![0.5; n]);
        }
        points
    }

    /// Builds the next batch from the state (and only from it).
    fn prepare_batch(&mut self) -> PendingBatch {
        let batch = self.state.batches;
        self.state.batches += 1;
        let mut groups: Vec<Vec<(Option<usize>, Vec<f64>)>> = Vec::new();
        let mut polls = Vec::new();
        let kind = if self.state.iteration == 0 {
            groups.push(
                self.search_points(true)
                    .into_iter()
                    .map(|y| (None, y))
                    .collect(),
            );
            BatchKind::Initial
        } else if let Some(opportunistic) = self.state.opportunistic.as_mut() {
            let chunk = match self.state.config.polling {
                Polling::Opportunistic { chunk } => chunk,
                Polling::Complete => usize::MAX,
            };
            let end = opportunistic
                .points
                .len()
                .min(opportunistic.next.saturating_add(chunk));
            let chunk_points = (opportunistic.next..end).map(|k| {
                (
                    opportunistic.directions.get(k).copied().flatten(),
                    opportunistic.points[k].clone(),
                )
            });
            groups.push(chunk_points.collect());
            opportunistic.next = end;
            BatchKind::PollChunk {
                centre: opportunistic.centre,
            }
        } else if let Some(points) = self.quadratic_due() {
            groups.push(points.into_iter().map(|y| (None, y)).collect());
            BatchKind::Quadratic
        } else if !self.state.model_points.is_empty() {
            groups.push(
                std::mem::take(&mut self.state.model_points)
                    .into_iter()
                    .map(|y| (None, y))
                    .collect(),
            );
            BatchKind::Model
        } else {
            let pollable = self.pollable_centres();
            if self.search_due(pollable.len()) {
                groups.push(
                    self.search_step_points()
                        .into_iter()
                        .map(|y| (None, y))
                        .collect(),
                );
                BatchKind::Search
            } else {
                let n = self.state.config.dimension();
                let directions_kind = self.state.config.poll;
                match self.state.config.polling {
                    Polling::Complete => {
                        let mut centres = Vec::new();
                        let mut size = 0;
                        for &centre in &pollable {
                            if !centres.is_empty() && size >= self.state.config.min_poll_batch {
                                break;
                            }
                            let mut rng = self.next_rng();
                            let directions = poll::directions(n, directions_kind, &mut rng);
                            let point = &self.state.points[centre];
                            let set = poll::poll_points(&point.y, point.step, &directions);
                            polls.push(PollRecord {
                                centre: point.y.clone(),
                                value: point.f,
                                step: point.step,
                                directions: directions.clone(),
                            });
                            size += set
                                .iter()
                                .filter(|y| !self.cache.contains_key(&cache_key(y)))
                                .count();
                            groups.push(set.into_iter().map(|y| (None, y)).collect());
                            centres.push(centre);
                        }
                        BatchKind::Poll { centres }
                    }
                    Polling::Opportunistic { chunk } => {
                        let centre = pollable[0];
                        let mut rng = self.next_rng();
                        let directions = poll::directions(n, directions_kind, &mut rng);
                        let point = &self.state.points[centre];
                        let coordinate = directions_kind == PollDirections::Coordinate;
                        let first = if coordinate { point.direction } else { None };
                        let record = PollRecord {
                            centre: point.y.clone(),
                            value: point.f,
                            step: point.step,
                            directions: directions.clone(),
                        };
                        let set =
                            poll::indexed_poll_points(&point.y, point.step, &directions, first);
                        let tagged: Vec<(Option<usize>, Vec<f64>)> = set
                            .into_iter()
                            .map(|(k, y)| (coordinate.then_some(k), y))
                            .collect();
                        let end = tagged.len().min(chunk);
                        groups.push(tagged[..end].to_vec());
                        self.state.opportunistic = Some(OpportunisticPoll {
                            centre,
                            directions: tagged.iter().map(|(k, _)| *k).collect(),
                            points: tagged.into_iter().map(|(_, y)| y).collect(),
                            next: end,
                            poll: Some(record),
                        });
                        BatchKind::PollChunk { centre }
                    }
                }
            }
        };
        // Register the points: cached ones reuse their evaluation, new ones get an id until
        // the budget is reached.
        let mut items = Vec::new();
        let mut waiting = Vec::new();
        for (group, points) in groups.into_iter().enumerate() {
            for (direction, y) in points {
                let key = cache_key(&y);
                if let Some(&evaluation) = self.cache.get(&key) {
                    items.push(BatchItem {
                        y,
                        evaluation,
                        group,
                        direction,
                    });
                    continue;
                }
                if self.state.evaluations.len() >= self.state.config.budget {
                    continue;
                }
                let id = self.state.evaluations.len() as u64;
                let x = self.state.config.to_physical(&y);
                self.state.evaluations.push(EvaluationRecord {
                    id,
                    batch,
                    y: y.clone(),
                    x,
                    f: None,
                });
                self.cache.insert(key, id);
                waiting.push(id);
                items.push(BatchItem {
                    y,
                    evaluation: id,
                    group,
                    direction,
                });
            }
        }
        PendingBatch {
            batch,
            kind,
            items,
            waiting,
            polls,
        }
    }

    fn value_of(&self, evaluation: u64) -> f64 {
        self.state
            .evaluations
            .get(evaluation as usize)
            .and_then(|r| r.f)
            .unwrap_or(f64::INFINITY)
    }

    /// Merges the points of `items` (in order); returns the new active points that inherited
    /// a step (to be expanded on a successful poll) and whether any merge succeeded.
    fn merge_items(&mut self, items: &[&BatchItem]) -> (Vec<usize>, bool) {
        let config = self.state.config.clone();
        let mut inherited = Vec::new();
        let mut success = false;
        for item in items {
            let f = self.value_of(item.evaluation);
            if !f.is_finite() {
                continue;
            }
            let outcome = merge(
                &mut self.state.points,
                &item.y,
                f,
                item.evaluation,
                config.initial_step,
                config.initial_radius,
                |step| config.forcing(step),
            );
            if outcome.is_success() {
                success = true;
            }
            match outcome {
                MergeOutcome::Improved { index, .. } | MergeOutcome::Undecided { index } => {
                    if let Some(point) = self.state.points.get_mut(index) {
                        point.direction = item.direction;
                    }
                    inherited.push(index)
                }
                _ => {}
            }
        }
        (inherited, success)
    }

    fn expand(&mut self, indices: &[usize]) {
        let expansion = self.state.config.expansion;
        for &index in indices {
            if let Some(point) = self.state.points.get_mut(index) {
                if point.active {
                    point.step = (point.step * expansion).min(1.0);
                    point.radius = point.radius.max(point.step);
                }
            }
        }
    }

    fn contract(&mut self, centre: usize) {
        let contraction = self.state.config.contraction;
        if let Some(point) = self.state.points.get_mut(centre) {
            point.step *= contraction;
        }
    }

    /// Queues the model point of a failed poll (when the model search is on).
    fn queue_model_point(&mut self, record: &PollRecord) {
        if !self.state.config.model_search {
            return;
        }
        let lookup = |y: &[f64]| self.cache.get(&cache_key(y)).map(|&id| self.value_of(id));
        if let Some(point) = poll::diagonal_model_point(
            &record.centre,
            record.value,
            record.step,
            &record.directions,
            lookup,
        ) {
            self.state.model_points.push(point);
        }
    }

    fn end_iteration(&mut self, success: bool) {
        self.state.iteration += 1;
        self.state.poll_after_search = false;
        if success {
            self.state.unsuccessful_iterations = 0;
        } else {
            self.state.unsuccessful_iterations += 1;
        }
    }

    fn process(&mut self, pending: PendingBatch) {
        match &pending.kind {
            BatchKind::Initial => {
                let items: Vec<&BatchItem> = pending.items.iter().collect();
                self.merge_items(&items);
                self.state.iteration = 1;
                self.state.unsuccessful_iterations = 0;
            }
            // The quadratic-model point is merged like a search point.
            BatchKind::Search | BatchKind::Quadratic => {
                let items: Vec<&BatchItem> = pending.items.iter().collect();
                if pending.kind == BatchKind::Quadratic {
                    self.update_trust_region(&items);
                }
                let (_, success) = self.merge_items(&items);
                self.state.unsuccessful_iterations = 0;
                if success {
                    self.end_iteration(true);
                } else {
                    // An unsuccessful search is followed by the poll of the same iteration.
                    self.state.poll_after_search = true;
                }
            }
            BatchKind::Poll { centres } => {
                let mut any_success = false;
                for (group, &centre) in centres.iter().enumerate() {
                    let items: Vec<&BatchItem> =
                        pending.items.iter().filter(|i| i.group == group).collect();
                    let (inherited, success) = self.merge_items(&items);
                    if success {
                        self.expand(&inherited);
                        any_success = true;
                    } else {
                        self.contract(centre);
                        if let Some(record) = pending.polls.get(group) {
                            self.queue_model_point(record);
                        }
                    }
                }
                self.end_iteration(any_success);
            }
            BatchKind::PollChunk { centre } => {
                let items: Vec<&BatchItem> = pending.items.iter().collect();
                let (inherited, success) = self.merge_items(&items);
                let exhausted = self
                    .state
                    .opportunistic
                    .as_ref()
                    .is_none_or(|o| o.next >= o.points.len());
                if success {
                    self.expand(&inherited);
                    self.state.opportunistic = None;
                    self.end_iteration(true);
                } else if exhausted {
                    self.contract(*centre);
                    if let Some(record) = self.state.opportunistic.take().and_then(|o| o.poll) {
                        self.queue_model_point(&record);
                    }
                    self.end_iteration(false);
                }
            }
            BatchKind::Model => {
                let items: Vec<&BatchItem> = pending.items.iter().collect();
                let (_, success) = self.merge_items(&items);
                if success {
                    self.state.unsuccessful_iterations = 0;
                }
            }
        }
        self.check_stop();
    }

    fn check_stop(&mut self) {
        if self.state.finished.is_some() {
            return;
        }
        let used = self.state.evaluations.len();
        if used >= self.state.config.budget && self.state.pending.is_none() {
            let any_finite = self
                .state
                .evaluations
                .iter()
                .any(|r| r.f.is_some_and(f64::is_finite));
            self.state.finished = Some(if any_finite {
                FinishReason::Budget { evaluations: used }
            } else {
                FinishReason::BudgetAllFailed { evaluations: used }
            });
            return;
        }
        let active = self.state.points.iter().filter(|p| p.active).count();
        if self.state.config.stop == StopRule::Converged
            && active > 0
            && self.state.opportunistic.is_none()
            && self.pollable_centres().is_empty()
        {
            self.state.finished = Some(FinishReason::StepTolerance {
                tolerance: self.state.config.step_tolerance,
                active_points: active,
            });
        }
    }
}

/// FNV-1a hash of the evaluation log (id, batch, x and f bit for bit): equal fingerprints mean
/// two runs evaluated the same points in the same order with the same values, e.g. natively
/// and in wasm.
pub fn fingerprint(records: &[EvaluationRecord]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |word: u64| {
        for byte in word.to_le_bytes() {
            hash ^= byte as u64;
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for record in records {
        feed(record.id);
        feed(record.batch);
        record.x.iter().for_each(|v| feed(v.to_bits()));
        feed(record.f.map_or(u64::MAX, f64::to_bits));
    }
    hash
}
