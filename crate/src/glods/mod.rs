//! GLODS — Global and Local Optimization using Direct Search (Custódio & Madeira, J. Global
//! Optim. 62 (2015) 1–28), the optimiser of the paper's §5.2 (Figure 20: 2^n-centres search;
//! Figure 21: poll), solving eq. (19) min f(x) over the box of Table 7.
//!
//! - [`config`]: the settings and their reference defaults (`shared/reference/glods.md`).
//! - [`search`]: 2^n-centres, random, Latin hypercube, Halton and Sobol points.
//! - [`poll`]: the positive spanning sets [I, −I] and a rotated [H, −H].
//! - [`merge`]: the merge rule with comparison radii.
//! - [`quadratic`]: the regression-quadratic model point (every 4 evaluations by default).
//! - [`surrogate`]: the cubic-RBF surrogate search step (minimiser and exploring point).
//! - [`optimizer`]: the ask/tell state machine ([`Glods`]), serialisable for pause / resume.
//! - [`driver`]: [`run`], the native driver with W evaluator threads (not on wasm32).
//! - [`problems`]: test functions with known minima and the benchmark suite.
//!
//! Decisions where the references are silent:
//! - Geometry is normalised (GLODS-SI): α0 = 0.1, r0 = 0.2, tolerance 1e-3 of the range.
//! - The batch structure (what is evaluated together) depends only on the algorithm state and
//!   the configuration (`min_poll_batch`, `polling`), never on the number of workers, so one
//!   seed gives one sequence of evaluations for every W; workers only change the wall time.
//! - Non-finite values are failed evaluations: logged, counted against the budget, never merged.
//! - The search counter restarts after each search, so with `search_freq` = 3 a search runs every
//!   third unsuccessful iteration rather than in every iteration after the third.
//! - Steps are capped at 1 (the size of the normalised box).
//! - A merged point inherits the largest step among the beaten points that were still
//!   active (glods.md: "among the points it beat"); inheriting from points deactivated long
//!   ago handed their old large steps to every new point near them and stalled convergence
//!   (Shekel 5: 2 816 evaluations to 1e-4 instead of 27).
//! - Only the budget ends a default run (`StopRule::Budget`): once every active point has
//!   converged the search step goes on, opening new basins; `StopRule::Converged` is the
//!   reference's stop at the tolerance.
//! - Defaults are tuned on the benchmark (see `config::GlodsConfig::new`, docs/glods.md and
//!   docs/glods-benchmark.md); the reference algorithm is `GlodsConfig::reference`.

pub mod config;
#[cfg(not(target_arch = "wasm32"))]
pub mod driver;
pub mod merge;
pub mod optimizer;
pub mod poll;
pub mod problems;
pub mod quadratic;
pub mod search;
pub mod surrogate;

pub use config::{
    Decrease, GlodsConfig, PollDirections, Polling, SearchRule, SearchStrategy, StopRule,
    SurrogateSearch,
};
#[cfg(not(target_arch = "wasm32"))]
pub use driver::{
    run, run_from, EvaluationRequest, Evaluator, NoObserver, Observer, Progress, RunResult,
};
pub use optimizer::{
    ActivePoint, AskedPoint, Batch, EvaluationRecord, EvaluationResult, FinishReason, Glods,
};

/// Errors of the optimiser: bad settings, results for points that were not asked, a state
/// document that does not describe a run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GlodsError {
    #[error("{field}: {message}")]
    InvalidConfig { field: String, message: String },
    #[error("evaluation {id} was not asked for in the current batch")]
    UnknownEvaluation { id: u64 },
    #[error("evaluation {id} was already told")]
    AlreadyTold { id: u64 },
    #[error("invalid optimiser state: {message}")]
    InvalidState { message: String },
}
