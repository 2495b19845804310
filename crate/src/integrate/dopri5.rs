//! Dormand–Prince 5(4) with first-same-as-last (FSAL), PI step-size control and dense output.
//!
//! Coefficients, the error estimator, the step-size controller with Lund stabilisation
//! (`fac = err^(0.2 − 0.75β) / err_old^β`, β = 0.04), the initial-step heuristic and the
//! 4th-order continuous extension are those of Hairer's `DOPRI5` code (Hairer, Nørsett &
//! Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., §II.4, §II.5 and §II.6;
//! Dormand & Prince, J. Comp. Appl. Math. 6, 1980). Local extrapolation: the 5th-order
//! solution is propagated.

use super::{
    first_non_finite, IntegrateError, Integrator, OdeSystem, OutputGrid, OutputSink, Progress,
    SettingsError, Stats, Tolerances,
};
use std::ops::ControlFlow;

// Butcher tableau of Dormand–Prince 5(4).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimator: 5th-order minus embedded 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Continuous extension (Hairer's CONTD5 coefficients).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Settings of [`Dopri5`]; [`Dopri5Settings::new`] gives Hairer's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5Settings {
    pub tolerances: Tolerances,
    /// First step; `None` estimates it (Hairer's `HINIT`, one extra right-hand side).
    pub initial_step: Option<f64>,
    /// Largest step allowed (s).
    pub max_step: f64,
    /// Below this step the integration fails with [`IntegrateError::StepSizeCollapse`]; the
    /// effective minimum is never below 16 ε · max(|t|, |t_end|) (round-off floor).
    pub min_step: f64,
    /// Safety factor of the step-size controller.
    pub safety: f64,
    /// Exponent β of the PI (Lund) stabilisation; 0 gives the classical I controller.
    pub beta: f64,
    /// Smallest factor by which a step may shrink.
    pub min_factor: f64,
    /// Largest factor by which a step may grow.
    pub max_factor: f64,
}

impl Dopri5Settings {
    pub fn new(tolerances: Tolerances) -> Self {
        Self {
            tolerances,
            initial_step: None,
            max_step: f64::INFINITY,
            min_step: 0.0,
            safety: 0.9,
            beta: 0.04,
            min_factor: 0.2,
            max_factor: 10.0,
        }
    }

    fn check(&self, dimension: usize) -> Result<(), SettingsError> {
        self.tolerances.check(dimension)?;
        let value = |field, value: f64, ok: bool, message| {
            if ok {
                Ok(())
            } else {
                Err(SettingsError::Value {
                    field,
                    value,
                    message,
                })
            }
        };
        if let Some(step) = self.initial_step {
            value(
                "initial_step",
                step,
                step > 0.0 && step.is_finite(),
                "must be finite and > 0",
            )?;
        }
        value(
            "max_step",
            self.max_step,
            self.max_step > 0.0,
            "must be > 0",
        )?;
        value(
            "min_step",
            self.min_step,
            self.min_step >= 0.0 && self.min_step.is_finite(),
            "must be finite and >= 0",
        )?;
        value(
            "safety",
            self.safety,
            self.safety > 0.0 && self.safety < 1.0,
            "must be in (0, 1)",
        )?;
        value(
            "beta",
            self.beta,
            (0.0..=0.2).contains(&self.beta),
            "must be in [0, 0.2]",
        )?;
        value(
            "min_factor",
            self.min_factor,
            self.min_factor > 0.0 && self.min_factor < 1.0,
            "must be in (0, 1)",
        )?;
        value(
            "max_factor",
            self.max_factor,
            self.max_factor > 1.0 && self.max_factor.is_finite(),
            "must be finite and > 1",
        )?;
        Ok(())
    }
}

/// Dormand–Prince 5(4) integrator state (see the module docs).
#[derive(Debug, Clone)]
pub struct Dopri5 {
    dimension: usize,
    settings: Dopri5Settings,
    time: f64,
    end_time: f64,
    step: f64,
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
    /// Continuous-extension coefficients r1..r5 of the last accepted step.
    dense: [Vec<f64>; 5],
    dense_start: f64,
    dense_step: f64,
    dense_valid: bool,
    y_out: Vec<f64>,
    grid: Option<OutputGrid>,
    next_output: u64,
    stats: Stats,
    previous_error: f64,
    last_error: f64,
    last_rejected: bool,
    last_non_finite: Option<(usize, f64)>,
    initialised: bool,
    finished: bool,
    #[cfg(not(target_arch = "wasm32"))]
    error_profile: Option<super::ErrorProfile>,
}

enum StepOutcome {
    Accepted,
    Rejected,
}

impl Dopri5 {
    /// Prepares an integration of `system` from (`start_time`, `initial_state`) to `end_time`,
    /// delivering samples on `grid` (if any) from `start_time` on. No right-hand side is
    /// evaluated until the first [`Integrator::advance`].
    pub fn new<S: OdeSystem + ?Sized>(
        system: &S,
        start_time: f64,
        initial_state: &[f64],
        end_time: f64,
        settings: Dopri5Settings,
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
        if !start_time.is_finite() {
            return Err(SettingsError::Value {
                field: "start_time",
                value: start_time,
                message: "must be finite",
            });
        }
        if !(end_time.is_finite() && end_time > start_time) {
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
        settings.check(dimension)?;
        let zeros = || vec![0.0; dimension];
        let next_output = grid.map_or(0, |g| g.first_index_at_or_after(start_time));
        Ok(Self {
            dimension,
            step: settings.initial_step.unwrap_or(0.0),
            settings,
            time: start_time,
            end_time,
            y: initial_state.to_vec(),
            y_new: zeros(),
            y_stage: zeros(),
            k1: zeros(),
            k2: zeros(),
            k3: zeros(),
            k4: zeros(),
            k5: zeros(),
            k6: zeros(),
            k7: zeros(),
            dense: [zeros(), zeros(), zeros(), zeros(), zeros()],
            dense_start: start_time,
            dense_step: 0.0,
            dense_valid: false,
            y_out: zeros(),
            grid,
            next_output,
            stats: Stats::default(),
            previous_error: 1e-4,
            last_error: 0.0,
            last_rejected: false,
            last_non_finite: None,
            initialised: false,
            finished: false,
            #[cfg(not(target_arch = "wasm32"))]
            error_profile: None,
        })
    }

    /// Restarts from a new state (after a discontinuity or an external correction); the FSAL
    /// derivative is re-evaluated, the last step size is kept as the first guess.
    pub fn restart(&mut self, time: f64, state: &[f64]) -> Result<(), SettingsError> {
        if state.len() != self.dimension {
            return Err(SettingsError::StateLength {
                expected: self.dimension,
                actual: state.len(),
            });
        }
        if let Some((component, value)) = first_non_finite(state) {
            return Err(SettingsError::NonFiniteInitialState { component, value });
        }
        self.y.copy_from_slice(state);
        self.time = time;
        self.initialised = false;
        self.dense_valid = false;
        self.finished = time >= self.end_time;
        if let Some(grid) = self.grid {
            self.next_output = self.next_output.max(grid.first_index_at_or_after(time));
        }
        Ok(())
    }

    /// Moves the end time (must lie after the current time).
    pub fn set_end_time(&mut self, end_time: f64) -> Result<(), SettingsError> {
        if !(end_time.is_finite() && end_time > self.time) {
            return Err(SettingsError::Value {
                field: "end_time",
                value: end_time,
                message: "must be finite and after the current time",
            });
        }
        self.end_time = end_time;
        self.finished = false;
        Ok(())
    }

    /// The step size the controller proposes next.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    fn initialise<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<(), IntegrateError<S::Error>> {
        let t = self.time;
        system
            .derivative(t, &self.y, &mut self.k1)
            .map_err(|source| IntegrateError::RightHandSide { time: t, source })?;
        self.stats.rhs_evaluations += 1;
        if let Some((component, value)) = first_non_finite(&self.k1) {
            return Err(IntegrateError::NonFiniteState {
                time: t,
                step: 0.0,
                component,
                value,
            });
        }
        if self.step <= 0.0 {
            self.step = self.initial_step(system)?;
        }
        self.initialised = true;
        Ok(())
    }

    /// Hairer's `HINIT`: a step for which an explicit Euler step changes the solution by about
    /// the tolerance, corrected by an estimate of the second derivative.
    fn initial_step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<f64, IntegrateError<S::Error>> {
        let tol = &self.settings.tolerances;
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..self.dimension {
            let sk = tol.absolute[i] + tol.relative[i] * self.y[i].abs();
            let scaled = self.k1[i] / sk;
            dnf += scaled * scaled;
            let scaled = self.y[i] / sk;
            dny += scaled * scaled;
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(self.settings.max_step).min(self.end_time - self.time);
        for i in 0..self.dimension {
            self.y_stage[i] = self.y[i] + h * self.k1[i];
        }
        let t1 = self.time + h;
        system
            .derivative(t1, &self.y_stage, &mut self.k2)
            .map_err(|source| IntegrateError::RightHandSide { time: t1, source })?;
        self.stats.rhs_evaluations += 1;
        let mut der2 = 0.0;
        for i in 0..self.dimension {
            let sk = tol.absolute[i] + tol.relative[i] * self.y[i].abs();
            let scaled = (self.k2[i] - self.k1[i]) / sk;
            der2 += scaled * scaled;
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 || !der12.is_finite() {
            (h * 1e-3).max(1e-6)
        } else {
            libm::pow(0.01 / der12, 0.2)
        };
        Ok((100.0 * h).min(h1).min(self.settings.max_step))
    }

    fn effective_min_step(&self) -> f64 {
        self.settings
            .min_step
            .max(16.0 * f64::EPSILON * self.time.abs().max(self.end_time.abs()))
    }

    fn try_step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<StepOutcome, IntegrateError<S::Error>> {
        let t = self.time;
        let min_step = self.effective_min_step();
        let mut h = self.step.min(self.settings.max_step);
        let mut last = false;
        if t + 1.01 * h >= self.end_time {
            h = self.end_time - t;
            last = true;
        }
        if h < min_step && !last {
            return Err(match self.last_non_finite {
                Some((component, value)) => IntegrateError::NonFiniteState {
                    time: t,
                    step: h,
                    component,
                    value,
                },
                None => IntegrateError::StepSizeCollapse {
                    time: t,
                    step: h,
                    min_step,
                    error_norm: self.last_error,
                },
            });
        }
        let n = self.dimension;
        let rhs_error = |time: f64| move |source| IntegrateError::RightHandSide { time, source };

        for i in 0..n {
            self.y_stage[i] = self.y[i] + h * A21 * self.k1[i];
        }
        system
            .derivative(t + C2 * h, &self.y_stage, &mut self.k2)
            .map_err(rhs_error(t + C2 * h))?;
        for i in 0..n {
            self.y_stage[i] = self.y[i] + h * (A31 * self.k1[i] + A32 * self.k2[i]);
        }
        system
            .derivative(t + C3 * h, &self.y_stage, &mut self.k3)
            .map_err(rhs_error(t + C3 * h))?;
        for i in 0..n {
            self.y_stage[i] =
                self.y[i] + h * (A41 * self.k1[i] + A42 * self.k2[i] + A43 * self.k3[i]);
        }
        system
            .derivative(t + C4 * h, &self.y_stage, &mut self.k4)
            .map_err(rhs_error(t + C4 * h))?;
        for i in 0..n {
            self.y_stage[i] = self.y[i]
                + h * (A51 * self.k1[i] + A52 * self.k2[i] + A53 * self.k3[i] + A54 * self.k4[i]);
        }
        system
            .derivative(t + C5 * h, &self.y_stage, &mut self.k5)
            .map_err(rhs_error(t + C5 * h))?;
        for i in 0..n {
            self.y_stage[i] = self.y[i]
                + h * (A61 * self.k1[i]
                    + A62 * self.k2[i]
                    + A63 * self.k3[i]
                    + A64 * self.k4[i]
                    + A65 * self.k5[i]);
        }
        let t_new = if last { self.end_time } else { t + h };
        system
            .derivative(t_new, &self.y_stage, &mut self.k6)
            .map_err(rhs_error(t_new))?;
        for i in 0..n {
            self.y_new[i] = self.y[i]
                + h * (A71 * self.k1[i]
                    + A73 * self.k3[i]
                    + A74 * self.k4[i]
                    + A75 * self.k5[i]
                    + A76 * self.k6[i]);
        }
        system
            .derivative(t_new, &self.y_new, &mut self.k7)
            .map_err(rhs_error(t_new))?;
        self.stats.rhs_evaluations += 6;

        // Scaled RMS norm of the local error estimate.
        let tol = &self.settings.tolerances;
        let mut sum = 0.0;
        for i in 0..n {
            let error = h
                * (E1 * self.k1[i]
                    + E3 * self.k3[i]
                    + E4 * self.k4[i]
                    + E5 * self.k5[i]
                    + E6 * self.k6[i]
                    + E7 * self.k7[i]);
            let scale =
                tol.absolute[i] + tol.relative[i] * self.y[i].abs().max(self.y_new[i].abs());
            let scaled = error / scale;
            sum += scaled * scaled;
            #[cfg(not(target_arch = "wasm32"))]
            if let Some(profile) = self.error_profile.as_mut() {
                profile.set(i, scaled * scaled);
            }
        }
        let error_norm = (sum / n as f64).sqrt();
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(profile) = self.error_profile.as_mut() {
            profile.finish(error_norm <= 1.0);
        }

        if !error_norm.is_finite() {
            // A non-finite trial state: shrink hard and retry; reported if the step collapses.
            self.last_non_finite = first_non_finite(&self.y_new)
                .or_else(|| first_non_finite(&self.k7))
                .or(Some((0, error_norm)));
            self.last_error = error_norm;
            self.step = h * self.settings.min_factor;
            self.last_rejected = true;
            self.stats.rejected_steps += 1;
            return Ok(StepOutcome::Rejected);
        }
        self.last_error = error_norm;

        let s = &self.settings;
        let exponent = 0.2 - 0.75 * s.beta;
        let fac11 = libm::pow(error_norm, exponent);
        if error_norm <= 1.0 {
            // PI controller with Lund stabilisation.
            let fac = (fac11 / libm::pow(self.previous_error, s.beta) / s.safety)
                .clamp(1.0 / s.max_factor, 1.0 / s.min_factor);
            let mut h_new = (h / fac).min(s.max_step);
            if self.last_rejected {
                h_new = h_new.min(h);
            }
            self.previous_error = error_norm.max(1e-4);
            self.stats.steps += 1;

            let needs_dense = match self.grid {
                Some(grid) => grid.time(self.next_output) <= t_new + grid.slack(t_new),
                None => false,
            };
            if needs_dense {
                let [r1, r2, r3, r4, r5] = &mut self.dense;
                for i in 0..n {
                    let dy = self.y_new[i] - self.y[i];
                    let bspl = h * self.k1[i] - dy;
                    r1[i] = self.y[i];
                    r2[i] = dy;
                    r3[i] = bspl;
                    r4[i] = dy - h * self.k7[i] - bspl;
                    r5[i] = h
                        * (D1 * self.k1[i]
                            + D3 * self.k3[i]
                            + D4 * self.k4[i]
                            + D5 * self.k5[i]
                            + D6 * self.k6[i]
                            + D7 * self.k7[i]);
                }
                self.dense_start = t;
                self.dense_step = h;
                self.dense_valid = true;
            } else {
                self.dense_valid = false;
            }

            std::mem::swap(&mut self.y, &mut self.y_new);
            std::mem::swap(&mut self.k1, &mut self.k7);
            self.time = t_new;
            self.step = h_new;
            self.last_rejected = false;
            self.last_non_finite = None;
            if last {
                self.finished = true;
            }
            Ok(StepOutcome::Accepted)
        } else {
            self.step = h / (1.0 / s.min_factor).min(fac11 / s.safety);
            self.last_rejected = true;
            self.stats.rejected_steps += 1;
            Ok(StepOutcome::Rejected)
        }
    }

    /// Delivers every grid sample up to the current time that has not been delivered yet.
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
            } else if t_out < self.time && self.dense_valid && t_out >= self.dense_start - slack {
                let theta = (t_out - self.dense_start) / self.dense_step;
                let theta1 = 1.0 - theta;
                let [r1, r2, r3, r4, r5] = &self.dense;
                for i in 0..self.dimension {
                    self.y_out[i] = r1[i]
                        + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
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

impl Integrator for Dopri5 {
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
        if !self.initialised && !self.finished {
            self.initialise(system)?;
        }
        if self.deliver_pending(system, sink).is_break() {
            return Ok(Progress::Stopped { time: self.time });
        }
        for _ in 0..max_steps {
            if self.finished {
                break;
            }
            if let StepOutcome::Accepted = self.try_step(system)? {
                if self.deliver_pending(system, sink).is_break() {
                    return Ok(Progress::Stopped { time: self.time });
                }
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

    #[cfg(not(target_arch = "wasm32"))]
    fn enable_error_profile(&mut self) {
        self.error_profile = Some(super::ErrorProfile::new(self.dimension));
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn error_profile(&self) -> Option<&super::ErrorProfile> {
        self.error_profile.as_ref()
    }
}
