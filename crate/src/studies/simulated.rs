//! The seam implemented with the vehicle simulation ([`crate::simulate`]): a study document
//! (design point already applied) is built into a [`Scenario`] as it stands, run from the
//! static equilibrium to the end of the track at V(NCA), and returned as its 200 Hz
//! [`Recording`](crate::recording::Recording), or as the derailment the simulation reported
//! (reason, distance, time; eq. 18). The cost is the integrator's steps, right-hand-side
//! evaluations and simulated time; wall time is left to the caller, who owns the clock.

use super::{CaseError, CaseOutcome, CaseResult, Derailment, RunCase};
use crate::objective::RunCost;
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
        outcome_of(&simulation).map_err(|e| CaseError::Failed(e.to_string()))
    }
}

/// A finished simulation as a case outcome: its recording, or the derailment it reported, and
/// the integrator's cost (no wall time). Shared with the wasm `SimulationRun`, which advances
/// the run itself in chunks.
pub fn outcome_of(simulation: &Simulation) -> Result<CaseOutcome, SimulateError> {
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
    Ok(CaseOutcome { result, cost })
}
