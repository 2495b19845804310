//! Time integration of the equations of motion (paper §2: "the solution of the forward
//! dynamics problem is obtained by using a variable time step ... integrator").
//!
//! The integrators share one chunked interface ([`Integrator::advance`]):
//!
//! - [`Dop853`]: Hairer's `DOP853`, Dormand–Prince 8(5,3) with its 7th-order dense output
//!   (same tolerances, same determinism; selectable per study as `run.solver`).
//! - [`Ros3p`]: the linearly implicit Rosenbrock method ROS3P (order 3, A-stable) with a
//!   finite-difference Jacobian reused across steps and a dense LU (`run.solver: ros3p`).
//!
//! The comparison on the vehicle (`railopt bench --compare`, `docs/speed.md`; one T1 section,
//! a non-hunting design, against Dopri5 at 1/16 of the tolerances, right-hand sides / largest
//! channel rms error): Dopri5 at today's tolerances 38 035 / 0.91 %, DOP853 58 579 / 0.29 %
//! (one attempt in five rejected: the contact's right-hand side is only piecewise smooth), ROS3P
//! with a Jacobian per step 6 341 869 / 0.99 % (11 × the steps of Dopri5; with the Jacobian kept
//! two steps the step collapses). Dopri5 stays the default.
//! - [`Dopri5`]: Dormand–Prince 5(4) with first-same-as-last, a PI step-size controller
//!   (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4 and the `DOPRI5` code), absolute and
//!   relative tolerances per component and the 4th-order continuous extension (Hairer et al.
//!   §II.6, dense output of `DOPRI5`) evaluated onto a uniform output grid (200 Hz for the
//!   homologation recording, paper §3.1).
//! - [`Rk4`]: the classical fixed-step Runge–Kutta method of order 4, for regression tests;
//!   output between steps by cubic Hermite interpolation.
//!
//! The integrator holds the state and its work arrays; the system (the right-hand side) is
//! passed to each call, so the output sink can evaluate the system at an output instant
//! (an accelerometer needs the accelerations, i.e. the derivative). Nothing is allocated after
//! construction. Errors carry the time and the values that caused them (step-size collapse,
//! non-finite state, a failing right-hand side).
//!
//! Determinism: the methods use only arithmetic, `sqrt` and `libm::pow`, so a native and a
//! wasm32 build take the same steps and give the same numbers.

mod dop853;
mod dopri5;
mod rk4;
mod ros3p;

pub use dop853::{Dop853, Dop853Settings};
pub use dopri5::{Dopri5, Dopri5Settings};
pub use rk4::Rk4;
pub use ros3p::{Ros3p, Ros3pSettings};

use std::ops::ControlFlow;

/// A first-order system y' = f(t, y) of fixed dimension.
pub trait OdeSystem {
    /// The error a right-hand-side evaluation may report (e.g. a wheel leaving the rail).
    type Error: std::error::Error + 'static;

    /// Number of state components.
    fn dimension(&self) -> usize;

    /// Writes f(time, state) into `derivative` (both of length [`Self::dimension`]).
    fn derivative(
        &mut self,
        time: f64,
        state: &[f64],
        derivative: &mut [f64],
    ) -> Result<(), Self::Error>;
}

/// Receives the solution at every output-grid instant.
///
/// Returning `ControlFlow::Break(())` stops the integration after this sample
/// ([`Progress::Stopped`]); the integrator stays usable.
pub trait OutputSink<S: ?Sized> {
    fn sample(&mut self, system: &mut S, time: f64, state: &[f64]) -> ControlFlow<()>;
}

impl<S: ?Sized, F> OutputSink<S> for F
where
    F: FnMut(&mut S, f64, &[f64]) -> ControlFlow<()>,
{
    fn sample(&mut self, system: &mut S, time: f64, state: &[f64]) -> ControlFlow<()> {
        self(system, time, state)
    }
}

/// A sink that ignores every sample (for runs without an output grid).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoOutput;

impl<S: ?Sized> OutputSink<S> for NoOutput {
    fn sample(&mut self, _system: &mut S, _time: f64, _state: &[f64]) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Uniform output instants `start + k · interval`, k = 0, 1, ..., up to the end time.
///
/// Instants are computed by multiplication, not accumulation, so a 200 Hz grid over 54 s
/// carries no drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputGrid {
    pub start: f64,
    pub interval: f64,
}

impl OutputGrid {
    pub fn new(start: f64, interval: f64) -> Self {
        Self { start, interval }
    }

    /// A grid at `frequency` Hz starting at `start`.
    pub fn with_frequency(start: f64, frequency: f64) -> Self {
        Self {
            start,
            interval: 1.0 / frequency,
        }
    }

    /// The k-th instant.
    pub fn time(&self, index: u64) -> f64 {
        self.start + index as f64 * self.interval
    }

    /// Index of the first instant not before `time` (with a round-off allowance).
    pub(crate) fn first_index_at_or_after(&self, time: f64) -> u64 {
        let position = (time - self.start) / self.interval;
        if position <= 0.0 {
            return 0;
        }
        let mut index = position.floor() as u64;
        while self.time(index) < time - self.slack(time) {
            index += 1;
        }
        index
    }

    /// Round-off allowance when comparing an instant with a step end.
    pub(crate) fn slack(&self, time: f64) -> f64 {
        1e-9 * self.interval.min(1.0) + 4.0 * f64::EPSILON * time.abs()
    }
}

/// Counters of the work done so far.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error estimate above tolerance or non-finite).
    pub rejected_steps: u64,
    /// Right-hand-side evaluations, including the initial-step estimate.
    pub rhs_evaluations: u64,
    /// Output samples delivered to the sink.
    pub output_samples: u64,
}

/// Where the local error estimate comes from (`railopt bench --profile`; native only): per
/// state component the sum over steps of its scaled squared error `(error_i / scale_i)²`
/// and how often it was the largest term, for accepted and for rejected steps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ErrorProfile {
    pub accepted_sum_sq: Vec<f64>,
    pub rejected_sum_sq: Vec<f64>,
    pub accepted_dominant: Vec<u64>,
    pub rejected_dominant: Vec<u64>,
    scratch: Vec<f64>,
}

impl ErrorProfile {
    pub fn new(dimension: usize) -> Self {
        Self {
            accepted_sum_sq: vec![0.0; dimension],
            rejected_sum_sq: vec![0.0; dimension],
            accepted_dominant: vec![0; dimension],
            rejected_dominant: vec![0; dimension],
            scratch: vec![0.0; dimension],
        }
    }

    /// The scaled squared error of component `i` of the step being judged.
    #[inline]
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    pub(crate) fn set(&mut self, i: usize, scaled_sq: f64) {
        self.scratch[i] = scaled_sq;
    }

    /// Adds the step being judged to the accepted or the rejected sums.
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    pub(crate) fn finish(&mut self, accepted: bool) {
        if !self.scratch.iter().all(|v| v.is_finite()) {
            return;
        }
        let (sums, dominant) = if accepted {
            (&mut self.accepted_sum_sq, &mut self.accepted_dominant)
        } else {
            (&mut self.rejected_sum_sq, &mut self.rejected_dominant)
        };
        let mut largest = (0, -1.0);
        for (i, &v) in self.scratch.iter().enumerate() {
            sums[i] += v;
            if v > largest.1 {
                largest = (i, v);
            }
        }
        if let Some(count) = dominant.get_mut(largest.0) {
            *count += 1;
        }
    }
}

/// Where an [`Integrator::advance`] call left the integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// `max_steps` steps were taken; call `advance` again to continue.
    Running { time: f64 },
    /// The end time was reached.
    Finished { time: f64 },
    /// The output sink asked to stop at `time` (the state is at the end of the step that
    /// contained that sample).
    Stopped { time: f64 },
}

impl Progress {
    pub fn time(&self) -> f64 {
        match *self {
            Progress::Running { time }
            | Progress::Finished { time }
            | Progress::Stopped { time } => time,
        }
    }
}

/// Absolute and relative tolerances per state component: a step is accepted when the RMS over
/// components of `error_i / (absolute_i + relative_i · max(|y_i|, |y_new_i|))` is ≤ 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    pub relative: Vec<f64>,
    pub absolute: Vec<f64>,
}

impl Tolerances {
    /// The same tolerances for all `dimension` components.
    pub fn uniform(dimension: usize, relative: f64, absolute: f64) -> Self {
        Self {
            relative: vec![relative; dimension],
            absolute: vec![absolute; dimension],
        }
    }

    /// One relative and one absolute tolerance per component.
    pub fn per_component(relative: Vec<f64>, absolute: Vec<f64>) -> Self {
        Self { relative, absolute }
    }

    /// Multiplies all tolerances by `factor` (for convergence studies).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            relative: self.relative.iter().map(|v| v * factor).collect(),
            absolute: self.absolute.iter().map(|v| v * factor).collect(),
        }
    }

    pub(crate) fn check(&self, dimension: usize) -> Result<(), SettingsError> {
        if self.relative.len() != dimension {
            return Err(SettingsError::ToleranceLength {
                field: "tolerances.relative",
                expected: dimension,
                actual: self.relative.len(),
            });
        }
        if self.absolute.len() != dimension {
            return Err(SettingsError::ToleranceLength {
                field: "tolerances.absolute",
                expected: dimension,
                actual: self.absolute.len(),
            });
        }
        for (component, (&rtol, &atol)) in self.relative.iter().zip(&self.absolute).enumerate() {
            if !(rtol >= 0.0 && rtol.is_finite()) {
                return Err(SettingsError::Tolerance {
                    field: "tolerances.relative",
                    component,
                    value: rtol,
                });
            }
            if !(atol >= 0.0 && atol.is_finite()) {
                return Err(SettingsError::Tolerance {
                    field: "tolerances.absolute",
                    component,
                    value: atol,
                });
            }
            if rtol == 0.0 && atol == 0.0 {
                return Err(SettingsError::ZeroTolerance { component });
            }
        }
        Ok(())
    }
}

/// Invalid integrator settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    #[error("{field}: {actual} values given, the system has {expected} components")]
    ToleranceLength {
        field: &'static str,
        expected: usize,
        actual: usize,
    },
    #[error("{field}[{component}]: must be finite and >= 0 (got {value})")]
    Tolerance {
        field: &'static str,
        component: usize,
        value: f64,
    },
    #[error("tolerances[{component}]: relative and absolute tolerance are both zero")]
    ZeroTolerance { component: usize },
    #[error("{field}: {message} (got {value})")]
    Value {
        field: &'static str,
        value: f64,
        message: &'static str,
    },
    #[error("initial state: {actual} components given, the system has {expected}")]
    StateLength { expected: usize, actual: usize },
    #[error("initial state[{component}]: not finite ({value})")]
    NonFiniteInitialState { component: usize, value: f64 },
}

/// A failed integration. Every variant carries the time and the values that caused it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IntegrateError<E: std::error::Error + 'static> {
    #[error("invalid integrator settings: {0}")]
    Settings(#[from] SettingsError),
    #[error(
        "step size collapsed at t = {time} s: step {step:e} s is below the minimum {min_step:e} s \
         (scaled error estimate {error_norm:e})"
    )]
    StepSizeCollapse {
        time: f64,
        step: f64,
        min_step: f64,
        error_norm: f64,
    },
    #[error("non-finite state at t = {time} s (step {step:e} s): component {component} = {value}")]
    NonFiniteState {
        time: f64,
        step: f64,
        component: usize,
        value: f64,
    },
    #[error("right-hand side failed at t = {time} s: {source}")]
    RightHandSide {
        time: f64,
        #[source]
        source: E,
    },
}

/// The chunked interface shared by the integrators.
pub trait Integrator {
    /// Takes at most `max_steps` accepted or rejected steps, delivering every output-grid
    /// sample that falls in them to `sink`.
    fn advance<S, O>(
        &mut self,
        system: &mut S,
        max_steps: usize,
        sink: &mut O,
    ) -> Result<Progress, IntegrateError<S::Error>>
    where
        S: OdeSystem,
        O: OutputSink<S>;

    /// Current time (end of the last accepted step).
    fn time(&self) -> f64;
    /// Current state.
    fn state(&self) -> &[f64];
    /// Work counters.
    fn stats(&self) -> Stats;
    /// Whether the end time has been reached.
    fn is_finished(&self) -> bool;
    /// Starts collecting the [`ErrorProfile`] (native only; a no-op on wasm32).
    fn enable_error_profile(&mut self) {}
    /// The error profile collected so far, if enabled.
    fn error_profile(&self) -> Option<&ErrorProfile> {
        None
    }
}

/// Index and value of the first non-finite component, if any.
pub(crate) fn first_non_finite(values: &[f64]) -> Option<(usize, f64)> {
    values
        .iter()
        .copied()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_dop853;
#[cfg(test)]
mod tests_ros3p;
