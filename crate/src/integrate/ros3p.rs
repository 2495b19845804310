//! ROS3P (Lang & Verwer, BIT 41, 2001): a linearly implicit Rosenbrock method of order 3,
//! A-stable, 3 stages with 2 right-hand sides, an embedded order-2 solution for the error
//! estimate; with a finite-difference Jacobian reused across steps.
//!
//! In the transformed variables of Hairer & Wanner (*Solving ODEs II*, §IV.7, the form of the
//! `ROS3P` coefficients of KPP's Rosenbrock integrators): with M = I / (h γ) − J,
//!
//! ```text
//! M K1 = f(t, y)
//! M K2 = f(t + h, y + a21 K1) + (c21 / h) K1
//! M K3 = f(t + h, y + a21 K1) + (c31 K1 + c32 K2) / h      (no new right-hand side)
//! y_new = y + m1 K1 + m2 K2 + m3 K3,   error = e1 K1 + e2 K2 + e3 K3
//! ```
//!
//! plus h γ_i ∂f/∂t in stage i (γ = 0.7887, −0.2113, −1.0774; ∂f/∂t by a forward difference
//! with the Jacobian). J = ∂f/∂y is formed by forward differences, one right-hand
//! side per state component (increment √(ε · max(1e-5, |y_k|))), at the start, after a rejected
//! step whose Jacobian was not fresh, and when it is `jacobian_max_age` accepted steps old; M is
//! factorised (LU with partial pivoting, dense) whenever J or h changes, and h is held while the
//! controller would change it by less than +20 %, so a factorisation serves several steps.
//! Step-size control as Hairer's `RODAS` (safety 0.9, factor in [0.2, 6], exponent 1/3).
//! Output between steps by the cubic Hermite interpolant of (y, f) at the step's ends (order 3,
//! as the method). Only arithmetic, `sqrt` and `libm::pow`: native and wasm32 give the same bits.

// The coefficients carry the published digits; `!(a > b)` also catches NaN.
#![allow(clippy::excessive_precision, clippy::neg_cmp_op_on_partial_ord)]

use super::{
    first_non_finite, Dopri5Settings, IntegrateError, Integrator, OdeSystem, OutputGrid,
    OutputSink, Progress, SettingsError, Stats,
};
use std::ops::ControlFlow;

/// Settings of [`Ros3p`]: the fields of [`Dopri5Settings`] (β is not used);
/// [`Ros3p::default_settings`] gives the controller's defaults.
pub type Ros3pSettings = Dopri5Settings;

const GAMMA: f64 = 0.788_675_134_594_812_86;
/// Row sums γ_i of the method's Γ: the weights of h ∂f/∂t in the stages.
const GAMMA_SUMS: [f64; 3] = [
    0.788_675_134_594_812_86,
    -0.211_324_865_405_187_13,
    -1.077_350_269_189_625_73,
];
const A21: f64 = 1.267_949_192_431_122_73;
const C21: f64 = -1.607_695_154_586_736_30;
const C31: f64 = -3.464_101_615_137_754_69;
const C32: f64 = -1.732_050_807_568_877_34;
const M1: f64 = 2.0;
const M2: f64 = 0.577_350_269_189_625_78;
const M3: f64 = 0.422_649_730_810_374_24;
const E1: f64 = M1 - 2.113_248_654_051_871_24;
const E2: f64 = M2 - 1.0;
const E3: f64 = M3 - 0.422_649_730_810_374_24;

/// ROS3P integrator state (see the module docs).
#[derive(Debug, Clone)]
pub struct Ros3p {
    dimension: usize,
    settings: Ros3pSettings,
    jacobian_max_age: u32,
    time: f64,
    end_time: f64,
    step: f64,
    y: Vec<f64>,
    /// f(time, y).
    f: Vec<f64>,
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    y_stage: Vec<f64>,
    f_stage: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    /// J, row-major n × n.
    jacobian: Vec<f64>,
    /// ∂f/∂t at the Jacobian's point.
    time_derivative: Vec<f64>,
    jacobian_valid: bool,
    jacobian_age: u32,
    /// LU factors of M = I / (h γ) − J (row-major, unit lower part implicit) and the pivots.
    lu: Vec<f64>,
    pivots: Vec<usize>,
    factorised_step: f64,
    /// The last accepted step's start (y, f) for the Hermite output.
    y_old: Vec<f64>,
    f_old: Vec<f64>,
    dense_start: f64,
    dense_step: f64,
    dense_valid: bool,
    y_out: Vec<f64>,
    grid: Option<OutputGrid>,
    next_output: u64,
    stats: Stats,
    jacobians: u64,
    factorisations: u64,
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

impl Ros3p {
    /// The controller's defaults (safety 0.9, step factor in [0.2, 6]) with these tolerances.
    pub fn default_settings(tolerances: super::Tolerances) -> Ros3pSettings {
        Ros3pSettings {
            tolerances,
            initial_step: None,
            max_step: f64::INFINITY,
            min_step: 0.0,
            safety: 0.9,
            beta: 0.0,
            min_factor: 0.2,
            max_factor: 6.0,
        }
    }

    /// Prepares an integration (as [`super::Dopri5::new`]); the Jacobian is refreshed at least
    /// every `jacobian_max_age` accepted steps (≥ 1).
    pub fn new<S: OdeSystem + ?Sized>(
        system: &S,
        start_time: f64,
        initial_state: &[f64],
        end_time: f64,
        settings: Ros3pSettings,
        grid: Option<OutputGrid>,
        jacobian_max_age: u32,
    ) -> Result<Self, SettingsError> {
        super::Dopri5::new(
            system,
            start_time,
            initial_state,
            end_time,
            settings.clone(),
            grid,
        )?;
        if jacobian_max_age == 0 {
            return Err(SettingsError::Value {
                field: "jacobian_max_age",
                value: 0.0,
                message: "must be >= 1",
            });
        }
        let n = system.dimension();
        let zeros = || vec![0.0; n];
        let next_output = grid.map_or(0, |g| g.first_index_at_or_after(start_time));
        Ok(Self {
            dimension: n,
            step: settings.initial_step.unwrap_or(0.0),
            settings,
            jacobian_max_age,
            time: start_time,
            end_time,
            y: initial_state.to_vec(),
            f: zeros(),
            y_new: zeros(),
            f_new: zeros(),
            y_stage: zeros(),
            f_stage: zeros(),
            k1: zeros(),
            k2: zeros(),
            k3: zeros(),
            jacobian: vec![0.0; n * n],
            time_derivative: zeros(),
            jacobian_valid: false,
            jacobian_age: 0,
            lu: vec![0.0; n * n],
            pivots: vec![0; n],
            factorised_step: f64::NAN,
            y_old: zeros(),
            f_old: zeros(),
            dense_start: start_time,
            dense_step: 0.0,
            dense_valid: false,
            y_out: zeros(),
            grid,
            next_output,
            stats: Stats::default(),
            jacobians: 0,
            factorisations: 0,
            last_error: 0.0,
            last_rejected: false,
            last_non_finite: None,
            initialised: false,
            finished: false,
            #[cfg(not(target_arch = "wasm32"))]
            error_profile: None,
        })
    }

    /// Jacobians formed so far (each costs `dimension` right-hand sides, counted in the stats).
    pub fn jacobian_evaluations(&self) -> u64 {
        self.jacobians
    }

    /// LU factorisations of I / (h γ) − J so far.
    pub fn factorisations(&self) -> u64 {
        self.factorisations
    }

    fn initialise<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<(), IntegrateError<S::Error>> {
        let t = self.time;
        system
            .derivative(t, &self.y, &mut self.f)
            .map_err(|source| IntegrateError::RightHandSide { time: t, source })?;
        self.stats.rhs_evaluations += 1;
        if let Some((component, value)) = first_non_finite(&self.f) {
            return Err(IntegrateError::NonFiniteState {
                time: t,
                step: 0.0,
                component,
                value,
            });
        }
        if self.step <= 0.0 {
            // as Hairer's HINIT's first guess, order 3
            let tol = &self.settings.tolerances;
            let (mut dnf, mut dny) = (0.0, 0.0);
            for i in 0..self.dimension {
                let sk = tol.absolute[i] + tol.relative[i] * self.y[i].abs();
                dnf += (self.f[i] / sk) * (self.f[i] / sk);
                dny += (self.y[i] / sk) * (self.y[i] / sk);
            }
            let h = if dnf <= 1e-10 || dny <= 1e-10 {
                1e-6
            } else {
                (dny / dnf).sqrt() * 0.01
            };
            self.step = h.min(self.settings.max_step).min(self.end_time - t);
        }
        self.initialised = true;
        Ok(())
    }

    /// J by forward differences at (time, y) with f = f(time, y).
    fn form_jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<(), IntegrateError<S::Error>> {
        let n = self.dimension;
        let t = self.time;
        self.y_stage.copy_from_slice(&self.y);
        for k in 0..n {
            let saved = self.y_stage[k];
            let delta = (f64::EPSILON * saved.abs().max(1e-5)).sqrt();
            self.y_stage[k] = saved + delta;
            let delta = self.y_stage[k] - saved;
            system
                .derivative(t, &self.y_stage, &mut self.f_stage)
                .map_err(|source| IntegrateError::RightHandSide { time: t, source })?;
            self.y_stage[k] = saved;
            for i in 0..n {
                self.jacobian[i * n + k] = (self.f_stage[i] - self.f[i]) / delta;
            }
        }
        let dt = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
        let t_plus = t + dt;
        let dt = t_plus - t;
        system
            .derivative(t_plus, &self.y, &mut self.f_stage)
            .map_err(|source| IntegrateError::RightHandSide {
                time: t_plus,
                source,
            })?;
        for i in 0..n {
            self.time_derivative[i] = (self.f_stage[i] - self.f[i]) / dt;
        }
        // the perturbed evaluations moved the system's caches: evaluate at (t, y) once more so
        // the system's state is that of (t, y) again (the contact warm starts)
        system
            .derivative(t, &self.y, &mut self.f_stage)
            .map_err(|source| IntegrateError::RightHandSide { time: t, source })?;
        self.stats.rhs_evaluations += n as u64 + 2;
        self.jacobians += 1;
        self.jacobian_valid = true;
        self.jacobian_age = 0;
        self.factorised_step = f64::NAN;
        Ok(())
    }

    /// LU with partial pivoting of I / (h γ) − J; false when singular.
    fn factorise(&mut self, h: f64) -> bool {
        let n = self.dimension;
        let diagonal = 1.0 / (h * GAMMA);
        for (m, j) in self.lu.iter_mut().zip(&self.jacobian) {
            *m = -j;
        }
        for i in 0..n {
            self.lu[i * n + i] += diagonal;
        }
        for col in 0..n {
            let mut pivot = col;
            let mut largest = self.lu[col * n + col].abs();
            for row in col + 1..n {
                let v = self.lu[row * n + col].abs();
                if v > largest {
                    largest = v;
                    pivot = row;
                }
            }
            if !(largest > 0.0) {
                return false;
            }
            self.pivots[col] = pivot;
            if pivot != col {
                for k in 0..n {
                    self.lu.swap(col * n + k, pivot * n + k);
                }
            }
            let inverse = 1.0 / self.lu[col * n + col];
            for row in col + 1..n {
                let factor = self.lu[row * n + col] * inverse;
                self.lu[row * n + col] = factor;
                if factor != 0.0 {
                    for k in col + 1..n {
                        self.lu[row * n + k] -= factor * self.lu[col * n + k];
                    }
                }
            }
        }
        self.factorisations += 1;
        self.factorised_step = h;
        true
    }

    /// Solves M x = b in place with the LU factors.
    fn solve(lu: &[f64], pivots: &[usize], n: usize, b: &mut [f64]) {
        for (col, &p) in pivots.iter().enumerate().take(n) {
            if p != col {
                b.swap(col, p);
            }
        }
        for row in 0..n {
            let mut sum = b[row];
            for k in 0..row {
                sum -= lu[row * n + k] * b[k];
            }
            b[row] = sum;
        }
        for row in (0..n).rev() {
            let mut sum = b[row];
            for k in row + 1..n {
                sum -= lu[row * n + k] * b[k];
            }
            b[row] = sum / lu[row * n + row];
        }
    }

    fn try_step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
    ) -> Result<StepOutcome, IntegrateError<S::Error>> {
        let t = self.time;
        let min_step = self
            .settings
            .min_step
            .max(16.0 * f64::EPSILON * t.abs().max(self.end_time.abs()));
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
        if !self.jacobian_valid || self.jacobian_age >= self.jacobian_max_age {
            self.form_jacobian(system)?;
        }
        if self.factorised_step != h && !self.factorise(h) {
            // singular: shrink and retry
            self.step = h * self.settings.min_factor;
            self.stats.rejected_steps += 1;
            self.last_rejected = true;
            return Ok(StepOutcome::Rejected);
        }
        let n = self.dimension;
        let t_new = if last { self.end_time } else { t + h };
        // stage 1
        for i in 0..n {
            self.k1[i] = self.f[i] + h * GAMMA_SUMS[0] * self.time_derivative[i];
        }
        Self::solve(&self.lu, &self.pivots, n, &mut self.k1);
        // stage 2 (its right-hand side serves stage 3 too)
        for i in 0..n {
            self.y_stage[i] = self.y[i] + A21 * self.k1[i];
        }
        system
            .derivative(t_new, &self.y_stage, &mut self.f_stage)
            .map_err(|source| IntegrateError::RightHandSide {
                time: t_new,
                source,
            })?;
        for i in 0..n {
            self.k2[i] = self.f_stage[i]
                + C21 / h * self.k1[i]
                + h * GAMMA_SUMS[1] * self.time_derivative[i];
        }
        Self::solve(&self.lu, &self.pivots, n, &mut self.k2);
        for i in 0..n {
            self.k3[i] = self.f_stage[i]
                + (C31 * self.k1[i] + C32 * self.k2[i]) / h
                + h * GAMMA_SUMS[2] * self.time_derivative[i];
        }
        Self::solve(&self.lu, &self.pivots, n, &mut self.k3);
        self.stats.rhs_evaluations += 1;

        let tol = &self.settings.tolerances;
        let mut sum = 0.0;
        for i in 0..n {
            self.y_new[i] = self.y[i] + M1 * self.k1[i] + M2 * self.k2[i] + M3 * self.k3[i];
            let error = E1 * self.k1[i] + E2 * self.k2[i] + E3 * self.k3[i];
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
        self.last_error = error_norm;
        let s = &self.settings;
        if !error_norm.is_finite() || error_norm > 1.0 {
            if !error_norm.is_finite() {
                self.last_non_finite = first_non_finite(&self.y_new).or(Some((0, error_norm)));
                self.step = h * s.min_factor;
            } else {
                let fac = (s.safety * libm::pow(error_norm, -1.0 / 3.0)).max(s.min_factor);
                self.step = h * fac.min(1.0);
            }
            // a stale Jacobian may be why: refresh it before the retry
            if self.jacobian_age > 0 {
                self.jacobian_valid = false;
            }
            self.last_rejected = true;
            self.stats.rejected_steps += 1;
            return Ok(StepOutcome::Rejected);
        }
        // accepted: f at the new point (the next step's first stage, the Hermite output's end)
        system
            .derivative(t_new, &self.y_new, &mut self.f_new)
            .map_err(|source| IntegrateError::RightHandSide {
                time: t_new,
                source,
            })?;
        self.stats.rhs_evaluations += 1;
        if let Some((component, value)) = first_non_finite(&self.f_new) {
            self.last_non_finite = Some((component, value));
            self.step = h * s.min_factor;
            self.last_rejected = true;
            self.stats.rejected_steps += 1;
            return Ok(StepOutcome::Rejected);
        }
        let fac = (s.safety * libm::pow(error_norm.max(1e-10), -1.0 / 3.0))
            .clamp(s.min_factor, s.max_factor);
        let mut h_new = (h * fac).min(s.max_step);
        if self.last_rejected {
            h_new = h_new.min(h);
        }
        // hold the step (and the factorisation) for small increases
        if (1.0..=1.2).contains(&(h_new / h)) {
            h_new = h;
        }
        self.stats.steps += 1;
        std::mem::swap(&mut self.y_old, &mut self.y);
        std::mem::swap(&mut self.y, &mut self.y_new);
        std::mem::swap(&mut self.f_old, &mut self.f);
        std::mem::swap(&mut self.f, &mut self.f_new);
        self.dense_start = t;
        self.dense_step = h;
        self.dense_valid = true;
        self.time = t_new;
        self.step = h_new;
        self.jacobian_age += 1;
        self.last_rejected = false;
        self.last_non_finite = None;
        if last {
            self.finished = true;
        }
        Ok(StepOutcome::Accepted)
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
            } else if t_out < self.time && self.dense_valid && t_out >= self.dense_start - slack {
                let h = self.dense_step;
                let s = (t_out - self.dense_start) / h;
                let s1 = 1.0 - s;
                let h00 = (1.0 + 2.0 * s) * s1 * s1;
                let h10 = s * s1 * s1;
                let h01 = s * s * (3.0 - 2.0 * s);
                let h11 = -s * s * s1;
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

impl Integrator for Ros3p {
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
