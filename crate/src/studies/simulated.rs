//! The seam implemented with the vehicle simulation ([`crate::simulate`]): a study document
//! (design point already applied) is built into a [`Scenario`] as it stands, run from the
//! static equilibrium to the end of the track at V(NCA), and returned as its 200 Hz
//! [`Recording`](crate::recording::Recording), or as the derailment the simulation reported
//! (reason, distance, time; eq. 18). The cost is the integrator's steps, right-hand-side
//! evaluations and simulated time; wall time is left to the caller, who owns the clock. A
//! completed run also carries its ride comfort (EN 12299, `homologation::comfort`), from the
//! simulation itself so the accelerometers' longitudinal readings enter N_MV.

use super::{CaseError, CaseOutcome, CaseResult, Derailment, RunCase};
use crate::homologation::comfort::ComfortSettings;
use crate::objective::{ComfortFigures, RunCost};
use crate::simulate::{Scenario, SimulateError, Simulation, SimulationSettings};
use crate::study::Study;

/// Steps per [`Simulation::advance`] call.
const CHUNK_STEPS: usize = 2000;

/// File reader for measured irregularities named in a study (the CLI reads them relative to
/// the study file).
pub type ReadFile<'a> = dyn Fn(&str) -> Result<String, String> + Sync + 'a;

/// Runs cases with the vehicle simulation.
pub struct SimulatedRun<'a> {
    pub settings: SimulationSettings,
    pub read_file: &'a ReadFile<'a>,
}

impl<'a> SimulatedRun<'a> {
    /// The simulation's default numerical settings.
    pub fn new(read_file: &'a ReadFile<'a>) -> Self {
        SimulatedRun {
            settings: SimulationSettings::default(),
            read_file,
        }
    }
}

impl RunCase for SimulatedRun<'_> {
    fn run(&self, study: &Study) -> Result<CaseOutcome, CaseError> {
        let read_file = |name: &str| (self.read_file)(name);
        let scenario = Scenario::build(study, None, &read_file)
            .map_err(|e| CaseError::Failed(e.to_string()))?;
        let mut simulation = Simulation::new(scenario, &self.settings)
            .map_err(|e| CaseError::Failed(e.to_string()))?;
        simulation.run_to_end(CHUNK_STEPS);
        outcome_of(&simulation, &ComfortSettings::for_study(study)).map_err(|e| CaseError::Failed(e.to_string()))
    }
}

/// The vehicle simulation of a study file: measured-irregularity files read relative to the
/// study's directory ([`crate::study::files::read_relative_to`]) and each run's wall time
/// measured — the runner of the `railopt` command line and of the Python package (native only:
/// the page's workers time their runs themselves).
#[cfg(not(target_arch = "wasm32"))]
pub struct TimedFileRun {
    base: std::path::PathBuf,
}

#[cfg(not(target_arch = "wasm32"))]
impl TimedFileRun {
    /// Files beside the study file at `study_path`.
    pub fn for_study(study_path: &std::path::Path) -> TimedFileRun {
        TimedFileRun::in_dir(study_path.parent().map(std::path::Path::to_path_buf).unwrap_or_default())
    }

    /// Files relative to the directory `base` (empty: the working directory).
    pub fn in_dir(base: std::path::PathBuf) -> TimedFileRun {
        TimedFileRun { base }
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl RunCase for TimedFileRun {
    fn run(&self, study: &Study) -> Result<CaseOutcome, CaseError> {
        let read_file = |name: &str| crate::study::files::read_relative_to(&self.base, name);
        let start = std::time::Instant::now();
        let mut outcome = SimulatedRun::new(&read_file).run(study)?;
        outcome.cost.wall_time_s = Some(start.elapsed().as_secs_f64());
        Ok(outcome)
    }
}

/// A finished simulation as a case outcome: its recording, or the derailment it reported, and
/// the integrator's cost (no wall time), and for a completed run its ride comfort at the
/// `comfort` settings' points (None when it cannot be assessed, e.g. a run shorter than one
/// 5 s window: comfort never fails a run). Shared with the wasm `SimulationRun`, which
/// advances the run itself in chunks.
pub fn outcome_of(
    simulation: &Simulation,
    comfort: &ComfortSettings,
) -> Result<CaseOutcome, SimulateError> {
    let summary = simulation.summary();
    let cost = RunCost {
        steps: summary.steps,
        rhs_evaluations: summary.rhs_evaluations,
        simulated_time_s: summary.simulated_time_s,
        wall_time_s: None,
    };
    let result = match simulation.derailment() {
        Some(d) => CaseResult::Derailed(Derailment {
            reason: d.message.clone(),
            distance_m: d.distance_m,
            time_s: d.time_s,
        }),
        None => CaseResult::Completed(simulation.recording()?),
    };
    let comfort = match result {
        CaseResult::Completed(_) => simulation
            .comfort(comfort)
            .ok()
            .and_then(|assessment| ComfortFigures::of_assessment(&assessment)),
        CaseResult::Derailed(_) => None,
    };
    Ok(CaseOutcome {
        result,
        cost,
        comfort,
    })
}
