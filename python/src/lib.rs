//! `railopt._railopt`: the Python extension module (PyO3) over the same crate the page (wasm)
//! and the `railopt` command line use — no second copy of the physics. Like the wasm facade it
//! speaks JSON text: studies, evaluations, CV tables, GLODS states and study plans go in and out
//! as the crate's serde layout (±∞ and NaN as "inf" / "-inf" / "nan", `crate::json_f64`), and
//! the Python layer (`python/railopt/__init__.py`) turns them into dicts, dataclasses and numpy
//! arrays. Channels come out as little-endian f64 bytes, so numpy reads the exact bits.
//!
//! Errors are raised as the exception classes of `railopt.errors`: `StudyError` (with the field
//! path and every field error), `SimulationError` (a run or post-processing that failed, not a
//! derailment, which is a result) and `GlodsError`. Every simulation runs with the GIL
//! released (`Python::detach`), so Python threads and Ray actors run simulations concurrently.

mod studies;

use std::path::PathBuf;
use std::time::Instant;

use pyo3::prelude::*;
use pyo3::types::PyBytes;

use railopt::glods::{EvaluationResult, Glods, GlodsConfig, Polling, StopRule};
use railopt::homologation::comfort::ComfortSettings;
use railopt::simulate::{Scenario, Simulation, SimulationSettings};
use railopt::studies::simulated::TimedFileRun;
use railopt::study::{self, FieldError, Study};
use railopt::study_optimization::{
    evaluation_log_line, glods_config, ObjectiveWeights, StudyDesign, StudyObjective,
    StudyOptimizationError,
};

/// An instance of `railopt.errors.<class>` built from `args`, as a Python exception.
fn raise<'py, A>(py: Python<'py>, class: &str, args: A) -> PyErr
where
    A: pyo3::call::PyCallArgs<'py>,
{
    let made = py
        .import("railopt.errors")
        .and_then(|module| module.getattr(class))
        .and_then(|class| class.call1(args));
    match made {
        Ok(value) => PyErr::from_value(value),
        Err(error) => error,
    }
}

/// `StudyError` carrying every field error (the first one's path is the exception's `path`).
fn study_error(py: Python<'_>, errors: Vec<FieldError>) -> PyErr {
    let pairs: Vec<(String, String)> = errors.into_iter().map(|e| (e.path, e.message)).collect();
    raise(py, "StudyError", (pairs,))
}

fn field_error(py: Python<'_>, path: &str, message: impl std::fmt::Display) -> PyErr {
    study_error(py, vec![FieldError { path: path.to_string(), message: message.to_string() }])
}

fn simulation_error(py: Python<'_>, message: impl std::fmt::Display) -> PyErr {
    raise(py, "SimulationError", (message.to_string(),))
}

fn glods_error(py: Python<'_>, message: impl std::fmt::Display) -> PyErr {
    raise(py, "GlodsError", (message.to_string(),))
}

fn optimization_error(py: Python<'_>, error: StudyOptimizationError) -> PyErr {
    match error {
        StudyOptimizationError::BadStudy { path, message } => field_error(py, &path, message),
        other => simulation_error(py, other),
    }
}

/// A study document from JSON text; a malformed or invalid one raises `StudyError`.
fn parse_study(py: Python<'_>, study_json: &str) -> PyResult<Study> {
    study::parse_study(study_json).map_err(|e| study_error(py, e.field_errors()))
}

fn to_json<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| simulation_error(py, format!("cannot write JSON: {e}")))
}

/// The runner of every study run: files relative to the study's directory, each run timed.
type Runner = TimedFileRun;

/// The paper's default study (JSON text).
#[pyfunction]
fn default_study() -> String {
    study::to_json(&study::default_study())
}

/// Scenario T1 … T6 of the paper's Table 4 (JSON text).
#[pyfunction]
fn scenario_study(py: Python<'_>, name: &str) -> PyResult<String> {
    study::scenario_study(name).map(|s| study::to_json(&s)).map_err(|e| field_error(py, "scenario", e))
}

/// Every error of a study text as `(path, message)`, empty when valid; never raises.
#[pyfunction]
fn validate(study_json: &str) -> Vec<(String, String)> {
    study::check_study(study_json).into_iter().map(|e| (e.path, e.message)).collect()
}

/// The study's design variables, original design, GLODS configuration and fixed weights.
#[pyfunction]
fn study_design(py: Python<'_>, study_json: &str) -> PyResult<String> {
    let study = parse_study(py, study_json)?;
    let design = StudyDesign::of(&study).map_err(|e| optimization_error(py, e))?;
    to_json(py, &design)
}

/// One run of `railopt simulate`: `(summary_json, sample_rate_hz, s, t, zones, names,
/// values)`, `s`, `t` and each channel as little-endian f64 bytes.
#[pyfunction]
#[pyo3(signature = (study_json, x=None, scenario=None, base_dir=String::new()))]
#[allow(clippy::type_complexity)]
fn simulate<'py>(
    py: Python<'py>,
    study_json: &str,
    x: Option<Vec<f64>>,
    scenario: Option<&str>,
    base_dir: String,
) -> PyResult<(String, f64, Bound<'py, PyBytes>, Bound<'py, PyBytes>, Vec<String>, Vec<String>, Vec<Bound<'py, PyBytes>>)> {
    let mut study = parse_study(py, study_json)?;
    if let Some(name) = scenario {
        study = study.with_scenario(name).map_err(|e| field_error(py, "scenario", e))?;
    }
    let errors = study::validate(&study);
    if !errors.is_empty() {
        return Err(study_error(py, errors));
    }
    let base = PathBuf::from(base_dir);
    let outcome = py.detach(|| -> Result<(Simulation, f64), railopt::simulate::SimulateError> {
        let read_file = |name: &str| study::files::read_relative_to(&base, name);
        let start = Instant::now();
        let scenario = Scenario::build(&study, x.as_deref(), &read_file)?;
        let mut simulation = Simulation::new(scenario, &SimulationSettings::default())?;
        simulation.run_to_end(2000);
        Ok((simulation, start.elapsed().as_secs_f64()))
    });
    let (simulation, wall) = outcome.map_err(|e| {
        let errors = e.field_errors();
        if errors.is_empty() { simulation_error(py, &e) } else { study_error(py, errors) }
    })?;
    let summary = simulation.summary_with_comfort(&ComfortSettings::for_study(&study));
    let mut value = serde_json::to_value(&summary).map_err(|e| simulation_error(py, e))?;
    if let Some(object) = value.as_object_mut() {
        object.insert("wall_time_s".into(), serde_json::json!(wall));
    }
    let summary_json = to_json(py, &value)?;
    let bytes = |values: &[f64]| {
        let raw: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        PyBytes::new(py, &raw)
    };
    match simulation.recording() {
        Ok(recording) => Ok((
            summary_json,
            recording.sample_rate_hz,
            bytes(&recording.s),
            bytes(&recording.t),
            recording.zone.iter().map(|z| z.as_str().to_string()).collect(),
            recording.channels.iter().map(|c| c.name.clone()).collect(),
            recording.channels.iter().map(|c| bytes(&c.values)).collect(),
        )),
        // A run that derailed before its first sample has no channels; the summary says why.
        Err(_) => Ok((summary_json, f64::NAN, bytes(&[]), bytes(&[]), Vec::new(), Vec::new(), Vec::new())),
    }
}

/// f(x) of a study (`StudyObjective`): its weights fixed at construction — the study's own,
/// the given ones, or eq. (11) from the reference run of the original design made here.
#[pyclass(module = "railopt._railopt")]
struct Objective {
    inner: StudyObjective,
    runner: Runner,
}

#[pymethods]
impl Objective {
    #[new]
    #[pyo3(signature = (study_json, base_dir=String::new(), weights_json=None))]
    fn new(py: Python<'_>, study_json: &str, base_dir: String, weights_json: Option<&str>) -> PyResult<Objective> {
        let study = parse_study(py, study_json)?;
        let runner = Runner::in_dir(PathBuf::from(base_dir));
        let inner = match weights_json {
            Some(text) => {
                let weights: ObjectiveWeights = serde_json::from_str(text).map_err(|e| field_error(py, "weights", e))?;
                StudyObjective::with_weights(&study, &weights)
            }
            None => py.detach(|| StudyObjective::new(&study, &runner)),
        }
        .map_err(|e| optimization_error(py, e))?;
        Ok(Objective { inner, runner })
    }

    /// The weights of every objective of the study (JSON text), to build the same objective
    /// elsewhere without the reference runs.
    fn weights_json(&self, py: Python<'_>) -> PyResult<String> {
        to_json(py, &self.inner.objective_weights())
    }

    /// The reference runs' figures `{wall_time_s, steps}` summed (0 when the weights were given).
    fn reference_wall_time_s(&self) -> f64 {
        let own = self.inner.reference.iter();
        let scenarios = self.inner.scenarios.iter().filter_map(|s| s.objective.reference.as_ref());
        own.chain(scenarios).filter_map(|r| r.cost.wall_time_s).sum()
    }

    /// The evaluation of design point x (JSON text of `objective::Evaluation`).
    fn evaluate(&self, py: Python<'_>, x: Vec<f64>) -> PyResult<String> {
        let evaluation = py.detach(|| self.inner.evaluate(&x, &self.runner)).map_err(|e| optimization_error(py, e))?;
        to_json(py, &evaluation)
    }

    /// `(f, line)`: f for GLODS (NaN when the evaluation could not be made) and the line of
    /// `railopt optimize --out` for evaluation `id` (JSON text, with `error` on failure).
    fn evaluate_line(&self, py: Python<'_>, id: u64, x: Vec<f64>) -> PyResult<(f64, String)> {
        let outcome = py.detach(|| self.inner.evaluate(&x, &self.runner));
        let (f, line) = match &outcome {
            Ok(evaluation) => (evaluation.f, evaluation_log_line(id, &x, Ok(evaluation))),
            Err(error) => (f64::NAN, evaluation_log_line(id, &x, Err(&error.to_string()))),
        };
        Ok((f, to_json(py, &line)?))
    }
}

/// GLODS (paper §5.2) as an ask/tell object, with the state format of the CLI and the page.
#[pyclass(module = "railopt._railopt", name = "Glods")]
struct GlodsOptimizer {
    inner: Glods,
}

fn glods_value(py: Python<'_>, f: Option<f64>) -> PyResult<f64> {
    match f {
        None => Ok(f64::NAN),
        Some(v) if v.is_nan() || v.is_finite() || v == f64::INFINITY => Ok(v),
        Some(v) => Err(glods_error(py, format!("tell: value {v} is not a number GLODS can take"))),
    }
}

#[pymethods]
impl GlodsOptimizer {
    /// From a GLODS configuration (JSON text: `lower`, `upper`, optional settings).
    #[new]
    fn new(py: Python<'_>, config_json: &str) -> PyResult<GlodsOptimizer> {
        let config: GlodsConfig = serde_json::from_str(config_json).map_err(|e| field_error(py, "glods config", e))?;
        let inner = Glods::new(config).map_err(|e| field_error(py, "glods config", e))?;
        Ok(GlodsOptimizer { inner })
    }

    /// The configuration `railopt optimize STUDY` uses: the study's bounds, budget, seed,
    /// search and stop, with the command's overrides.
    #[staticmethod]
    #[pyo3(signature = (study_json, budget=None, min_poll_batch=0, poll_chunk=None, stop=None, tolerance=1e-3))]
    fn study_config(
        py: Python<'_>,
        study_json: &str,
        budget: Option<usize>,
        min_poll_batch: usize,
        poll_chunk: Option<usize>,
        stop: Option<&str>,
        tolerance: f64,
    ) -> PyResult<String> {
        let study = parse_study(py, study_json)?;
        let mut config = glods_config(&study).map_err(|e| optimization_error(py, e))?;
        if let Some(budget) = budget {
            config.budget = budget;
        }
        config.step_tolerance = tolerance;
        match stop {
            None => {}
            Some("budget") => config.stop = StopRule::Budget,
            Some("converged") => config.stop = StopRule::Converged,
            Some(other) => return Err(field_error(py, "stop", format!("\"{other}\": expected \"budget\" or \"converged\""))),
        }
        config.min_poll_batch = min_poll_batch;
        match poll_chunk {
            Some(0) => config.polling = Polling::Complete,
            Some(chunk) => config.polling = Polling::Opportunistic { chunk },
            None => {}
        }
        config.validate().map_err(|e| field_error(py, "optimiser", e))?;
        to_json(py, &config)
    }

    #[staticmethod]
    fn restore(py: Python<'_>, state_json: &str) -> PyResult<GlodsOptimizer> {
        let inner = Glods::from_state_json(state_json).map_err(|e| glods_error(py, e))?;
        Ok(GlodsOptimizer { inner })
    }

    /// `(batch, [(id, x)])`; no points when the run is finished. While a batch is out, the
    /// points not yet told.
    fn ask(&mut self) -> (u64, Vec<(u64, Vec<f64>)>) {
        let batch = self.inner.ask();
        (batch.batch, batch.points.into_iter().map(|p| (p.id, p.x)).collect())
    }

    /// Values `[(id, f)]` of asked points, in any order; f None or NaN: a failed evaluation.
    fn tell(&mut self, py: Python<'_>, values: Vec<(u64, Option<f64>)>) -> PyResult<()> {
        let mut results = Vec::with_capacity(values.len());
        for (id, f) in values {
            results.push(EvaluationResult { id, f: glods_value(py, f)? });
        }
        self.inner.tell(&results).map_err(|e| glods_error(py, format!("tell: {e}")))
    }

    fn set_budget(&mut self, py: Python<'_>, budget: usize) -> PyResult<()> {
        self.inner.set_budget(budget).map_err(|e| glods_error(py, format!("budget: {e}")))
    }

    fn state(&self) -> String {
        self.inner.state_json()
    }

    /// `(id, x, f)` of the best finite evaluation, or None.
    fn best(&self) -> Option<(u64, Vec<f64>, f64)> {
        self.inner.best().map(|(x, f, id)| (id, x, f))
    }

    /// The active points (JSON text: `[{x, f, step, radius, evaluation, …}]`, best first).
    fn active_points(&self, py: Python<'_>) -> PyResult<String> {
        to_json(py, &self.inner.active_points())
    }

    /// The evaluation log `[(id, x, f)]` in id order; f None while not told.
    fn evaluations(&self) -> Vec<(u64, Vec<f64>, Option<f64>)> {
        self.inner.evaluations().iter().map(|r| (r.id, r.x.clone(), r.f)).collect()
    }

    fn is_finished(&self) -> bool {
        self.inner.is_finished()
    }

    fn finish_message(&self) -> Option<String> {
        self.inner.finish_reason().map(|r| r.to_string())
    }

    fn evaluations_used(&self) -> usize {
        self.inner.evaluations_used()
    }

    fn budget(&self) -> usize {
        self.inner.config().budget
    }

    /// FNV-1a fingerprint of the evaluation log (ids, points, values bit for bit), as the
    /// page's and the CLI's.
    fn fingerprint(&self) -> String {
        format!("{:016x}", railopt::glods::optimizer::fingerprint(self.inner.evaluations()))
    }
}

/// The crate version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _railopt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(default_study, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_study, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(study_design, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_class::<Objective>()?;
    m.add_class::<GlodsOptimizer>()?;
    studies::register(m)?;
    Ok(())
}
