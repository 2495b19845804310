//! The classical 4th-order Runge–Kutta method with a fixed step (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.1, Table 1.2), for regression tests: same input, same steps, same
//! numbers. The last step is shortened to land on the end time. Output between steps is the
//! cubic Hermite interpolant of the two step ends and their derivatives (the derivative at the
//! step end is the first stage of the next step, so it costs nothing extra).

use super::{
    first_non_finite, IntegrateError, Integrator, OdeSystem, OutputGrid, OutputSink, Progress,
    SettingsError, Stats,
};
use std::ops::ControlFlow;

/// Fixed-step classical Runge–Kutta integrator state.
#[derive(Debug, Clone)]
pub struct Rk4 {
    dimension: usize,
    step: f64,
    time: f64,
    end_time: f64,
    y: Vec<f64>,
    y_old: Vec<f64>,
    y_stage: Vec<f64>,
    /// Derivative at the current state (first stage of the next step).
    f: Vec<f64>,
    f_old: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    y_out: Vec<f64>,
    step_start: f64,
    step_valid: bool,
    grid: Option<OutputGrid>,
    next_output: u64,
    stats: Stats,
    initialised: bool,
    finished: bool,
}

impl Rk4 {
    pub fn new<S: OdeSystem + ?Sized>(
        system: &S,
        start_time: f64,
        initial_state: &[f64],
        end_time: f64,
        step: f64,
        grid: Option<OutputGrid>,
    ) -> Result<Self, SettingsError> {
        let dimension = system.dimension();
        if initial_state.len() != dimension {
            return Err(SettingsError::StateLength {
                expected: dimension,
                actual: initial_state.len(),
            });
        }
        if let Some((component, value)) = first_non_finite(initial_state) {
            return Err(SettingsError::NonFiniteInitialState { component, value });
        }
        if !(step > 0.0 && step.is_finite()) {
            return Err(SettingsError::Value {
                field: "step",
                value: step,
                message: "must be finite and > 0",
            });
        }
        if !(start_time.is_finite() && end_time.is_finite() && end_time > start_time) {
            return Err(SettingsError::Value {
                field: "end_time",
                value: end_time,
                message: "must be finite and after the start time",
            });
        }
        if let Some(grid) = grid {
            if !(grid.interval > 0.0 && grid.interval.is_finite() && grid.start.is_finite()) {
                return Err(SettingsError::Value {
                    field: "grid.interval",
                    value: grid.interval,
                    message: "must be finite and > 0",
                });
            }
        }
        let zeros = || vec![0.0; dimension];
        Ok(Self {
            dimension,
            step,
            time: start_time,
            end_time,
            y: initial_state.to_vec(),
            y_old: zeros(),
            y_stage: zeros(),
            f: zeros(),
            f_old: zeros(),
            k2: zeros(),
            k3: zeros(),
            k4: zeros(),
            y_out: zeros(),
            step_start: start_time,
            step_valid: false,
            grid,
            next_output: grid.map_or(0, |g| g.first_index_at_or_after(start_time)),
            stats: Stats::default(),
            initialised: false,
            finished: false,
        })
    }

    fn step_once<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<(), IntegrateError<S::Error>> {
        let t = self.time;
        let n = self.dimension;
        let mut h = self.step;
        let mut last = false;
        // Land exactly on the end time; a remainder below 1e-9 of a step is merged.
        if t + h * (1.0 + 1e-9) >= self.end_time {
            h = self.end_time - t;
            last = true;
        }
        let rhs_error = |time: f64| move |source| IntegrateError::RightHandSide { time, source };
        for i in 0..n {
            self.y_stage[i] = self.y[i] + 0.5 * h * self.f[i];
        }
        system
            .derivative(t + 0.5 * h, &self.y_stage, &mut self.k2)
            .map_err(rhs_error(t + 0.5 * h))?;
        for i in 0..n {
            self.y_stage[i] = self.y[i] + 0.5 * h * self.k2[i];
        }
        system
            .derivative(t + 0.5 * h, &self.y_stage, &mut self.k3)
            .map_err(rhs_error(t + 0.5 * h))?;
        for i in 0..n {
            self.y_stage[i] = self.y[i] + h * self.k3[i];
        }
        let t_new = if last { self.end_time } else { t + h };
        system
            .derivative(t_new, &self.y_stage, &mut self.k4)
            .map_err(rhs_error(t_new))?;
        std::mem::swap(&mut self.y, &mut self.y_old);
        std::mem::swap(&mut self.f, &mut self.f_old);
        for i in 0..n {
            self.y[i] = self.y_old[i]
                + h / 6.0 * (self.f_old[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
        if let Some((component, value)) = first_non_finite(&self.y) {
            return Err(IntegrateError::NonFiniteState {
                time: t,
                step: h,
                component,
                value,
            });
        }
        system
            .derivative(t_new, &self.y, &mut self.f)
            .map_err(rhs_error(t_new))?;
        self.stats.rhs_evaluations += 4;
        self.stats.steps += 1;
        self.step_start = t;
        self.step_valid = true;
        self.time = t_new;
        self.finished = last;
        Ok(())
    }

    fn deliver_pending<S: OdeSystem + ?Sized, O: OutputSink<S> + ?Sized>(
        &mut self,
        system: &mut S,
        sink: &mut O,
    ) -> ControlFlow<()> {
        let Some(grid) = self.grid else {
            return ControlFlow::Continue(());
        };
        loop {
            let t_out = grid.time(self.next_output);
            if t_out > self.end_time + grid.slack(self.end_time) {
                return ControlFlow::Continue(());
            }
            let slack = grid.slack(self.time);
            if (t_out - self.time).abs() <= slack {
                self.y_out.copy_from_slice(&self.y);
            } else if t_out < self.time && self.step_valid && t_out >= self.step_start - slack {
                // Cubic Hermite basis on θ ∈ [0, 1].
                let h = self.time - self.step_start;
                let theta = (t_out - self.step_start) / h;
                let h00 = (1.0 + 2.0 * theta) * (1.0 - theta) * (1.0 - theta);
                let h10 = theta * (1.0 - theta) * (1.0 - theta);
                let h01 = theta * theta * (3.0 - 2.0 * theta);
                let h11 = theta * theta * (theta - 1.0);
                for i in 0..self.dimension {
                    self.y_out[i] = h00 * self.y_old[i]
                        + h10 * h * self.f_old[i]
                        + h01 * self.y[i]
                        + h11 * h * self.f[i];
                }
            } else {
                return ControlFlow::Continue(());
            }
            self.next_output += 1;
            self.stats.output_samples += 1;
            sink.sample(system, t_out, &self.y_out)?;
        }
    }
}

impl Integrator for Rk4 {
    fn advance<S, O>(
        &mut self,
        system: &mut S,
        max_steps: usize,
        sink: &mut O,
    ) -> Result<Progress, IntegrateError<S::Error>>
    where
        S: OdeSystem,
        O: OutputSink<S>,
    {
        if system.dimension() != self.dimension {
            return Err(SettingsError::StateLength {
                expected: self.dimension,
                actual: system.dimension(),
            }
            .into());
        }
        if !self.initialised {
            let t = self.time;
            system
                .derivative(t, &self.y, &mut self.f)
                .map_err(|source| IntegrateError::RightHandSide { time: t, source })?;
            self.stats.rhs_evaluations += 1;
            self.initialised = true;
        }
        if self.deliver_pending(system, sink).is_break() {
            return Ok(Progress::Stopped { time: self.time });
        }
        for _ in 0..max_steps {
            if self.finished {
                break;
            }
            self.step_once(system)?;
            if self.deliver_pending(system, sink).is_break() {
                return Ok(Progress::Stopped { time: self.time });
            }
        }
        Ok(if self.finished {
            Progress::Finished { time: self.time }
        } else {
            Progress::Running { time: self.time }
        })
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn state(&self) -> &[f64] {
        &self.y
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn is_finished(&self) -> bool {
        self.finished
    }
}
