//! GLODS settings (Custódio & Madeira 2015, §2; `shared/reference/glods.md`): the bounds of
//! the design box, the evaluation budget, the search strategy and when it runs, the poll
//! directions, the forcing function (simple or sufficient decrease), step and radius
//! parameters in normalised units, the stopping tolerance and the batch structure.
//!
//! All geometry is in the normalised box y ∈ [0,1]^n with x = lower + y (upper − lower)
//! (the GLODS-SI convention), so a step of 0.1 is a tenth of every variable's range whatever
//! its unit (N/m or m/s²).

use serde::{Deserialize, Serialize};

use super::GlodsError;

/// Where the search step puts its points (glods.md "One iteration", step 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchStrategy {
    /// 2^n-centres (paper §5.2, Figure 20): centre and vertices, then centres of ever finer
    /// sub-boxes, 2^n per call.
    TwoNCentres,
    /// Uniform random points from the seeded ChaCha8 generator.
    Random,
    /// A Latin hypercube of `search_points` points per call.
    LatinHypercube,
    /// The Halton sequence (bases 2, 3, 5, …), continued across calls.
    Halton,
    /// The Sobol sequence (Joe–Kuo direction numbers, at most 16 variables), continued across
    /// calls.
    Sobol,
}

/// When a search step runs (glods.md "When the search runs").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "rule")]
pub enum SearchRule {
    /// After `iterations` consecutive unsuccessful iterations (reference default 3). The
    /// counter restarts after every search.
    AfterUnsuccessful { iterations: usize },
    /// Whenever at most `min_active` active points still have a step above the tolerance.
    WhenFewActive { min_active: usize },
}

/// The poll directions (glods.md step 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PollDirections {
    /// D = [I, −I]: the 2n coordinate directions.
    Coordinate,
    /// D = [H, −H] with H = I − 2 v vᵀ a Householder reflection of a fresh random unit vector v
    /// at every poll: an orthonormal basis in a random orientation.
    Rotated,
}

/// How a poll set is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "mode")]
pub enum Polling {
    /// The whole poll set (2n points, several centres with `min_poll_batch`) in one batch.
    Complete,
    /// The poll set of one centre in chunks of `chunk` points; the poll stops after the first
    /// chunk that gives a success (chunk 1 is the reference's opportunistic polling).
    Opportunistic { chunk: usize },
}

/// When a run may end before its budget is spent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopRule {
    /// Only the budget ends the run: when every active point has converged the search step
    /// goes on (surrogate and space-filling points), opening new basins (railopt's default).
    Budget,
    /// The run also ends when every active point's step is below the tolerance (the
    /// reference algorithm's stopping rule).
    Converged,
}

/// The model-based part of the search step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurrogateSearch {
    /// Search points from the space-filling strategy only.
    None,
    /// A cubic radial-basis-function model of the evaluated points proposes the search step's
    /// points (`glods::surrogate`): its minimiser near the best point and, once every active
    /// point has converged, a point far from the data, before the space-filling points.
    Rbf,
}

/// The forcing function ρ(α) of the merge rule (glods.md step 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Decrease {
    /// ρ(α) = 0 (reference default).
    Simple,
    /// ρ(α) = α² (α in normalised units).
    Sufficient,
}

/// Everything that defines one GLODS run. Two runs with equal configurations and equal
/// evaluations produce the same points in the same order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GlodsConfig {
    /// Lower bounds of the design variables (their own units).
    pub lower: Vec<f64>,
    /// Upper bounds of the design variables (their own units).
    pub upper: Vec<f64>,
    /// Maximum number of objective evaluations (cache hits are free).
    #[serde(default = "default_budget")]
    pub budget: usize,
    /// Seed of the ChaCha8 generator (random search, Latin hypercube, rotated poll).
    #[serde(default)]
    pub seed: u64,
    #[serde(default = "default_search")]
    pub search: SearchStrategy,
    /// Points per search call for random, Latin hypercube, Halton and Sobol (default 4; 2 for
    /// one variable). The 2^n-centres search always gives 2^n (2^n + 1 at level 0).
    #[serde(default)]
    pub search_points: Option<usize>,
    #[serde(default = "default_search_rule")]
    pub search_rule: SearchRule,
    #[serde(default = "default_poll")]
    pub poll: PollDirections,
    #[serde(default = "default_polling")]
    pub polling: Polling,
    #[serde(default = "default_decrease")]
    pub decrease: Decrease,
    /// α0, the initial step in normalised units (GLODS-SI: 0.1).
    #[serde(default = "default_initial_step")]
    pub initial_step: f64,
    /// r0, the initial comparison radius in normalised units (GLODS-SI: 0.2).
    #[serde(default = "default_initial_radius")]
    pub initial_radius: f64,
    /// γ ≥ 1, step expansion on success (reference 2 with simple decrease).
    #[serde(default = "default_expansion")]
    pub expansion: f64,
    /// β ∈ (0,1), step contraction on failure (reference 0.5).
    #[serde(default = "default_contraction")]
    pub contraction: f64,
    /// The run stops when every active point has α below this (normalised units). The
    /// reference 1e-8 is far too small when one evaluation is a vehicle simulation; 1e-3 is a
    /// thousandth of every variable's range (1.8 kN/m on a 0.1–1.9 MN/m stiffness).
    #[serde(default = "default_step_tolerance")]
    pub step_tolerance: f64,
    /// After a poll that fails with every ± pair evaluated, evaluate the minimiser of the
    /// diagonal quadratic model through the poll set (one extra evaluation, merged like a search
    /// point): fast local convergence on smooth objectives at no change to the poll.
    #[serde(default = "default_model_search")]
    pub model_search: bool,
    /// With complete polling, further active centres (next best) are polled in the same batch
    /// until it holds at least this many points (0: one poll set per batch). This is part of
    /// the algorithm, not of the machine: the number of workers never changes the run.
    #[serde(default)]
    pub min_poll_batch: usize,
    /// When the run may end early. Absent in a stored configuration: `converged`, the rule
    /// of the runs stored before the budget rule existed, so they continue as they would have.
    #[serde(default = "stop_of_stored_runs")]
    pub stop: StopRule,
    /// The surrogate search step. Absent in a stored configuration: none (as above).
    #[serde(default = "surrogate_of_stored_runs")]
    pub surrogate: SurrogateSearch,
    /// Every this many evaluations, between iterations, the minimiser of a regression
    /// quadratic of the points nearest the best one is evaluated (`glods::quadratic`), whether
    /// or not the polls succeed; 0: never. Absent in a stored configuration: 0 (as above).
    #[serde(default)]
    pub quadratic_model_every: usize,
    /// The quadratic point is the step of a trust-region method (`glods::quadratic`): the
    /// model's minimiser within a radius that doubles after a step that achieves ≥ 3/4 of its
    /// predicted decrease and halves after one that achieves < 1/4, and a successful step is
    /// followed at once by the next; false: the minimiser within the ball of the fitted points,
    /// every `quadratic_model_every` evaluations. Absent in a stored configuration: false.
    #[serde(default)]
    pub quadratic_trust_region: bool,
}

fn stop_of_stored_runs() -> StopRule {
    StopRule::Converged
}
fn surrogate_of_stored_runs() -> SurrogateSearch {
    SurrogateSearch::None
}

fn default_model_search() -> bool {
    true
}
fn default_budget() -> usize {
    500
}
fn default_search() -> SearchStrategy {
    SearchStrategy::Sobol
}
fn default_search_rule() -> SearchRule {
    SearchRule::AfterUnsuccessful { iterations: 5 }
}
fn default_poll() -> PollDirections {
    PollDirections::Coordinate
}
fn default_polling() -> Polling {
    Polling::Opportunistic { chunk: 1 }
}
fn default_decrease() -> Decrease {
    Decrease::Simple
}
fn default_initial_step() -> f64 {
    0.1
}
fn default_initial_radius() -> f64 {
    0.2
}
fn default_expansion() -> f64 {
    1.0
}
fn default_contraction() -> f64 {
    0.25
}
fn default_step_tolerance() -> f64 {
    1e-3
}

impl GlodsConfig {
    /// railopt's defaults for the box `lower..upper`, tuned on the benchmark of
    /// `railopt bench-glods` (scripts/bench_glods.py) for small budgets: Sobol search of 4
    /// points after 5 unsuccessful iterations, opportunistic coordinate poll (one point at a
    /// time, the last successful direction first), diagonal-model search after failed polls,
    /// simple decrease, α0 = 0.1, r0 = 0.2, γ = 1 (so radii stay r0 and basins keep their own
    /// active point), β = 0.25, tolerance 1e-3, budget 500, seed 0. With W parallel
    /// evaluators, set `polling` to chunks of W (or complete polling with `min_poll_batch`).
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> GlodsConfig {
        GlodsConfig {
            lower,
            upper,
            budget: default_budget(),
            seed: 0,
            search: default_search(),
            search_points: None,
            search_rule: default_search_rule(),
            poll: default_poll(),
            polling: default_polling(),
            decrease: default_decrease(),
            initial_step: default_initial_step(),
            initial_radius: default_initial_radius(),
            expansion: default_expansion(),
            contraction: default_contraction(),
            step_tolerance: default_step_tolerance(),
            min_poll_batch: 0,
            model_search: default_model_search(),
            stop: StopRule::Budget,
            surrogate: SurrogateSearch::Rbf,
            quadratic_model_every: 4,
            quadratic_trust_region: true,
        }
    }

    /// The reference algorithm of glods.md and the paper's §5.2 in normalised geometry:
    /// 2^n-centres search after 3 unsuccessful iterations, complete coordinate poll, no model
    /// search, simple decrease, α0 = 0.1, r0 = 0.2, γ = 2, β = 0.5 (tolerance 1e-3, budget 500).
    pub fn reference(lower: Vec<f64>, upper: Vec<f64>) -> GlodsConfig {
        GlodsConfig {
            search: SearchStrategy::TwoNCentres,
            search_rule: SearchRule::AfterUnsuccessful { iterations: 3 },
            polling: Polling::Complete,
            expansion: 2.0,
            contraction: 0.5,
            model_search: false,
            surrogate: SurrogateSearch::None,
            quadratic_model_every: 0,
            quadratic_trust_region: false,
            ..GlodsConfig::new(lower, upper)
        }
    }

    /// Number of design variables.
    pub fn dimension(&self) -> usize {
        self.lower.len()
    }

    /// Points per call of the sequence searches (random, Latin hypercube, Halton, Sobol).
    pub fn points_per_search(&self) -> usize {
        match self.search_points {
            Some(count) => count,
            None => 2usize.pow(self.dimension().min(2) as u32),
        }
    }

    /// Checks every field; the error names the field and the offending value.
    pub fn validate(&self) -> Result<(), GlodsError> {
        let n = self.lower.len();
        if n == 0 {
            return Err(GlodsError::InvalidConfig {
                field: "lower".into(),
                message: "needs at least one variable".into(),
            });
        }
        if self.upper.len() != n {
            return Err(GlodsError::InvalidConfig {
                field: "upper".into(),
                message: format!("has {} values but lower has {}", self.upper.len(), n),
            });
        }
        for (i, (&l, &u)) in self.lower.iter().zip(&self.upper).enumerate() {
            if !l.is_finite() || !u.is_finite() {
                return Err(GlodsError::InvalidConfig {
                    field: format!("bounds[{i}]"),
                    message: format!("must be finite, got {l}:{u}"),
                });
            }
            if u <= l {
                return Err(GlodsError::InvalidConfig {
                    field: format!("bounds[{i}]"),
                    message: format!("upper {u} must be > lower {l}"),
                });
            }
        }
        if n > 30 && self.search == SearchStrategy::TwoNCentres {
            return Err(GlodsError::InvalidConfig {
                field: "search".into(),
                message: format!("2^n-centres needs 2^{n} points per call; use halton, sobol, latin_hypercube or random above 30 variables"),
            });
        }
        if self.search == SearchStrategy::Sobol && n > super::search::SOBOL_MAX_DIMENSION {
            return Err(GlodsError::InvalidConfig {
                field: "search".into(),
                message: format!(
                    "sobol supports at most {} variables, got {n}",
                    super::search::SOBOL_MAX_DIMENSION
                ),
            });
        }
        if self.budget == 0 {
            return Err(GlodsError::InvalidConfig {
                field: "budget".into(),
                message: "must be > 0".into(),
            });
        }
        if self.search_points == Some(0) {
            return Err(GlodsError::InvalidConfig {
                field: "search_points".into(),
                message: "must be > 0".into(),
            });
        }
        let positive = |field: &str, value: f64| -> Result<(), GlodsError> {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(GlodsError::InvalidConfig {
                    field: field.into(),
                    message: format!("must be > 0, got {value}"),
                })
            }
        };
        positive("initial_step", self.initial_step)?;
        positive("initial_radius", self.initial_radius)?;
        positive("step_tolerance", self.step_tolerance)?;
        if !(self.expansion.is_finite() && self.expansion >= 1.0) {
            return Err(GlodsError::InvalidConfig {
                field: "expansion".into(),
                message: format!("must be >= 1, got {}", self.expansion),
            });
        }
        if !(self.contraction > 0.0 && self.contraction < 1.0) {
            return Err(GlodsError::InvalidConfig {
                field: "contraction".into(),
                message: format!("must be in (0, 1), got {}", self.contraction),
            });
        }
        if let SearchRule::AfterUnsuccessful { iterations: 0 } = self.search_rule {
            return Err(GlodsError::InvalidConfig {
                field: "search_rule.iterations".into(),
                message: "must be >= 1".into(),
            });
        }
        if let Polling::Opportunistic { chunk: 0 } = self.polling {
            return Err(GlodsError::InvalidConfig {
                field: "polling.chunk".into(),
                message: "must be >= 1".into(),
            });
        }
        Ok(())
    }

    /// x = lower + y (upper − lower).
    pub fn to_physical(&self, y: &[f64]) -> Vec<f64> {
        y.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&yi, (&l, &u))| l + yi * (u - l))
            .collect()
    }

    /// y = (x − lower) / (upper − lower).
    pub fn to_normalised(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&xi, (&l, &u))| (xi - l) / (u - l))
            .collect()
    }

    /// ρ(α) of the merge rule.
    pub fn forcing(&self, step: f64) -> f64 {
        match self.decrease {
            Decrease::Simple => 0.0,
            Decrease::Sufficient => step * step,
        }
    }
}
