//! Integrator tests: problems with known solutions (Hairer, Nørsett & Wanner, *Solving ODEs I*).

use super::*;
use std::convert::Infallible;
use std::ops::ControlFlow;

/// y' = y cos t, y(0) = 1; exact y = exp(sin t).
struct ExpSin;
impl OdeSystem for ExpSin {
    type Error = Infallible;
    fn dimension(&self) -> usize {
        1
    }
    fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = y[0] * libm::cos(t);
        Ok(())
    }
}
fn exp_sin(t: f64) -> f64 {
    libm::exp(libm::sin(t))
}

/// Kepler problem (two bodies, μ = 1), eccentricity 0.5: closed orbit of period 2π
/// (Hairer et al. §I.2, eq. 2.12 with e = 0.5).
struct Kepler;
impl OdeSystem for Kepler {
    type Error = Infallible;
    fn dimension(&self) -> usize {
        4
    }
    fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = -y[0] / r3;
        dy[3] = -y[1] / r3;
        Ok(())
    }
}
fn kepler_start() -> [f64; 4] {
    let e: f64 = 0.5;
    [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()]
}

fn run_to_end<I: Integrator, S: OdeSystem>(
    integrator: &mut I,
    system: &mut S,
) -> Vec<(f64, Vec<f64>)> {
    let mut samples = Vec::new();
    let mut sink = |_: &mut S, t: f64, y: &[f64]| {
        samples.push((t, y.to_vec()));
        ControlFlow::Continue(())
    };
    loop {
        match integrator.advance(system, 1000, &mut sink) {
            Ok(Progress::Finished { .. }) => break,
            Ok(_) => {}
            Err(error) => panic!("integration failed: {error}"),
        }
    }
    samples
}

/// Dopri5 forced to a constant step h (huge tolerance, max_step = h).
fn dopri_fixed(system: &ExpSin, h: f64, end: f64, grid: Option<OutputGrid>) -> Dopri5 {
    let mut settings = Dopri5Settings::new(Tolerances::uniform(1, 1e3, 1e3));
    settings.initial_step = Some(h);
    settings.max_step = h;
    Dopri5::new(system, 0.0, &[1.0], end, settings, grid).unwrap()
}

fn observed_order(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| libm::log2(w[0] / w[1])).collect()
}

#[test]
fn dopri5_converges_with_order_5() {
    // Hairer et al. §II.5: Dormand–Prince 5(4) propagates the 5th-order solution.
    let end = 5.0;
    let mut errors = Vec::new();
    for h in [0.2, 0.1, 0.05, 0.025] {
        let mut system = ExpSin;
        let mut integrator = dopri_fixed(&system, h, end, None);
        run_to_end(&mut integrator, &mut system);
        assert_eq!(integrator.time(), end);
        errors.push((integrator.state()[0] - exp_sin(end)).abs());
    }
    let orders = observed_order(&errors);
    let last = *orders.last().unwrap();
    assert!(
        (last - 5.0).abs() < 0.3,
        "observed order {last} (all {orders:?}, errors {errors:?}), expected 5"
    );
}

#[test]
fn rk4_converges_with_order_4() {
    // Hairer et al. §II.1: the classical Runge–Kutta method has order 4.
    let end = 5.0;
    let mut errors = Vec::new();
    for h in [0.1, 0.05, 0.025, 0.0125] {
        let mut system = ExpSin;
        let mut integrator = Rk4::new(&system, 0.0, &[1.0], end, h, None).unwrap();
        run_to_end(&mut integrator, &mut system);
        assert_eq!(integrator.time(), end);
        errors.push((integrator.state()[0] - exp_sin(end)).abs());
    }
    let orders = observed_order(&errors);
    let last = *orders.last().unwrap();
    assert!(
        (last - 4.0).abs() < 0.2,
        "observed order {last} (all {orders:?}, errors {errors:?}), expected 4"
    );
}

#[test]
fn dopri5_dense_output_between_steps_is_accurate() {
    // The continuous extension has order 4 (Hairer et al. §II.6): its error inside a step is
    // O(h^5), so halving a fixed step divides the worst error between steps by about 2^5;
    // we require at least 2^4. Samples at 200 Hz fall between the steps of size h ≥ 0.05.
    let end = 3.0;
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let mut worst = Vec::new();
    for h in [0.1, 0.05, 0.025] {
        let mut system = ExpSin;
        let mut integrator = dopri_fixed(&system, h, end, Some(grid));
        let samples = run_to_end(&mut integrator, &mut system);
        assert_eq!(
            samples.len(),
            601,
            "200 Hz over 3 s gives 601 samples including both ends"
        );
        let max_error = samples
            .iter()
            .map(|(t, y)| (y[0] - exp_sin(*t)).abs())
            .fold(0.0, f64::max);
        worst.push(max_error);
    }
    let orders = observed_order(&worst);
    for order in &orders {
        assert!(
            *order >= 4.0,
            "dense-output error order {order} (errors {worst:?}), expected >= 4"
        );
    }
    assert!(
        worst[2] < 1e-8,
        "dense error with h = 0.025: {:e}",
        worst[2]
    );
}

#[test]
fn dopri5_dense_output_meets_tolerance_with_adaptive_steps() {
    // Kepler orbit, e = 0.5, over one period with rtol = atol = 1e-9: the interpolated
    // samples lie within a small multiple of the tolerance of the energy level H = −1/2
    // (Hairer et al. §I.2), as the step-end states do.
    let mut system = Kepler;
    let settings = Dopri5Settings::new(Tolerances::uniform(4, 1e-9, 1e-9));
    let period = 2.0 * std::f64::consts::PI;
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let mut integrator =
        Dopri5::new(&system, 0.0, &kepler_start(), period, settings, Some(grid)).unwrap();
    let samples = run_to_end(&mut integrator, &mut system);
    assert!(
        integrator.stats().steps < samples.len() as u64 / 4,
        "samples must fall between steps"
    );
    let energy =
        |y: &[f64]| 0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0] * y[0] + y[1] * y[1]).sqrt();
    let worst = samples
        .iter()
        .map(|(_, y)| (energy(y) + 0.5).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-7,
        "worst energy error of dense samples {worst:e}"
    );
}

#[test]
fn dopri5_global_error_is_proportional_to_tolerance() {
    // Kepler orbit closes after one period: the error at t = 2π against the start state.
    // Tolerance proportionality (Hairer et al. §II.4): error ≈ C · tol, so over three decades
    // of tolerance the log-log slope should be close to 1.
    let period = 2.0 * std::f64::consts::PI;
    let start = kepler_start();
    let mut errors = Vec::new();
    let tolerances = [1e-6, 1e-8, 1e-10];
    for tol in tolerances {
        let mut system = Kepler;
        let settings = Dopri5Settings::new(Tolerances::uniform(4, tol, tol));
        let mut integrator = Dopri5::new(&system, 0.0, &start, period, settings, None).unwrap();
        run_to_end(&mut integrator, &mut system);
        let y = integrator.state();
        let error = (0..4)
            .map(|i| (y[i] - start[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        errors.push(error);
    }
    let slope = libm::log10(errors[0] / errors[2]) / libm::log10(tolerances[0] / tolerances[2]);
    assert!(
        (0.75..=1.25).contains(&slope),
        "log-log slope {slope}, errors {errors:?}"
    );
    for (tol, error) in tolerances.iter().zip(&errors) {
        assert!(*error < 1e3 * tol, "error {error:e} at tolerance {tol:e}");
    }
}

#[test]
fn dopri5_counts_its_work() {
    let mut system = Kepler;
    let settings = Dopri5Settings::new(Tolerances::uniform(4, 1e-8, 1e-8));
    let mut integrator =
        Dopri5::new(&system, 0.0, &kepler_start(), 6.0, settings.clone(), None).unwrap();
    run_to_end(&mut integrator, &mut system);
    let stats = integrator.stats();
    // One derivative at the start, one for the initial-step estimate, six per attempted step (FSAL).
    assert_eq!(
        stats.rhs_evaluations,
        2 + 6 * (stats.steps + stats.rejected_steps),
        "{stats:?}"
    );

    // A first step of 1 s (a sixth of the orbit) must be rejected; no initial-step estimate.
    let mut settings = settings;
    settings.initial_step = Some(1.0);
    let mut integrator = Dopri5::new(&system, 0.0, &kepler_start(), 6.0, settings, None).unwrap();
    run_to_end(&mut integrator, &mut system);
    let stats = integrator.stats();
    assert!(
        stats.rejected_steps > 0,
        "a 1 s first step should be rejected: {stats:?}"
    );
    assert_eq!(
        stats.rhs_evaluations,
        1 + 6 * (stats.steps + stats.rejected_steps),
        "{stats:?}"
    );
}

#[test]
fn chunked_advance_gives_the_same_numbers_as_one_call() {
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let run = |chunk: usize| {
        let mut system = Kepler;
        let settings = Dopri5Settings::new(Tolerances::uniform(4, 1e-8, 1e-8));
        let mut integrator =
            Dopri5::new(&system, 0.0, &kepler_start(), 4.0, settings, Some(grid)).unwrap();
        let mut samples = Vec::new();
        let mut chunks = 0;
        loop {
            chunks += 1;
            let mut sink = |_: &mut Kepler, t: f64, y: &[f64]| {
                samples.push((t, y[0]));
                ControlFlow::Continue(())
            };
            if let Progress::Finished { .. } =
                integrator.advance(&mut system, chunk, &mut sink).unwrap()
            {
                break;
            }
        }
        (samples, chunks)
    };
    let (one, one_chunks) = run(usize::MAX);
    let (many, many_chunks) = run(3);
    assert_eq!(one_chunks, 1);
    assert!(many_chunks > 10);
    assert_eq!(one, many, "chunking must not change any number");
}

#[test]
fn sink_can_stop_and_resume_without_losing_samples() {
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let mut system = ExpSin;
    let mut settings = Dopri5Settings::new(Tolerances::uniform(1, 1e-8, 1e-8));
    settings.max_step = 0.1;
    let mut integrator = Dopri5::new(&system, 0.0, &[1.0], 1.0, settings, Some(grid)).unwrap();
    let mut times = Vec::new();
    let mut stops = 0;
    loop {
        let mut sink = |_: &mut ExpSin, t: f64, _: &[f64]| {
            times.push(t);
            // Stop after every sample whose index is a multiple of 7.
            if times.len() % 7 == 0 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        match integrator.advance(&mut system, 100, &mut sink).unwrap() {
            Progress::Finished { .. } => break,
            Progress::Stopped { .. } => stops += 1,
            Progress::Running { .. } => {}
        }
    }
    assert!(stops > 20);
    let expected: Vec<f64> = (0..=200).map(|k| grid.time(k)).collect();
    assert_eq!(times, expected);
}

/// y' = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1.
struct BlowUp;
impl OdeSystem for BlowUp {
    type Error = Infallible;
    fn dimension(&self) -> usize {
        1
    }
    fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = y[0] * y[0];
        Ok(())
    }
}

#[test]
fn finite_time_blow_up_ends_in_a_clear_error_not_a_hang() {
    let mut system = BlowUp;
    let settings = Dopri5Settings::new(Tolerances::uniform(1, 1e-6, 1e-6));
    let mut integrator = Dopri5::new(&system, 0.0, &[1.0], 2.0, settings, None).unwrap();
    let mut attempts = 0;
    let error = loop {
        attempts += 1;
        assert!(attempts < 100, "no error after 100 chunks of 100 steps");
        match integrator.advance(&mut system, 100, &mut NoOutput) {
            Ok(Progress::Running { .. }) => {}
            Ok(other) => panic!("integration past the singularity: {other:?}"),
            Err(error) => break error,
        }
    };
    match error {
        IntegrateError::StepSizeCollapse {
            time,
            step,
            min_step,
            ..
        } => {
            assert!(
                (time - 1.0).abs() < 1e-6,
                "collapse at t = {time}, the singularity is at 1"
            );
            assert!(step < min_step);
        }
        IntegrateError::NonFiniteState { time, .. } => {
            assert!(
                (time - 1.0).abs() < 1e-6,
                "non-finite at t = {time}, the singularity is at 1"
            );
        }
        other => panic!("unexpected error {other}"),
    }
}

/// Prothero–Robinson: y' = λ (y − cos t) − sin t, y = cos t; stiff for λ = −1e6.
struct ProtheroRobinson;
impl OdeSystem for ProtheroRobinson {
    type Error = Infallible;
    fn dimension(&self) -> usize {
        1
    }
    fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = -1e6 * (y[0] - libm::cos(t)) - libm::sin(t);
        Ok(())
    }
}

#[test]
fn stiff_problem_reports_step_collapse_with_values() {
    // The stability boundary of DOPRI5 on the negative real axis is about −3.3, so for
    // λ = −1e6 the step cannot exceed ~3.3e-6 s, below the 1e-5 s minimum demanded here.
    let mut system = ProtheroRobinson;
    let mut settings = Dopri5Settings::new(Tolerances::uniform(1, 1e-4, 1e-4));
    settings.min_step = 1e-5;
    let mut integrator = Dopri5::new(&system, 0.0, &[1.0], 1.0, settings, None).unwrap();
    let error = integrator
        .advance(&mut system, 10_000, &mut NoOutput)
        .unwrap_err();
    let message = error.to_string();
    match error {
        IntegrateError::StepSizeCollapse {
            time,
            step,
            min_step,
            error_norm,
        } => {
            assert!(step < 1e-5 && min_step == 1e-5, "{message}");
            assert!(time < 1.0 && error_norm.is_finite(), "{message}");
            assert!(message.contains("step size collapsed at t ="), "{message}");
        }
        other => panic!("expected a step-size collapse, got {other}"),
    }
}

/// A right-hand side that turns NaN after t = 0.5 (e.g. a broken force law).
struct NanAfterHalf;
impl OdeSystem for NanAfterHalf {
    type Error = Infallible;
    fn dimension(&self) -> usize {
        2
    }
    fn derivative(&mut self, t: f64, _y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = 1.0;
        dy[1] = if t > 0.5 { f64::NAN } else { 0.0 };
        Ok(())
    }
}

#[test]
fn non_finite_state_is_reported_with_time_and_component() {
    let mut system = NanAfterHalf;
    let settings = Dopri5Settings::new(Tolerances::uniform(2, 1e-6, 1e-6));
    let mut integrator = Dopri5::new(&system, 0.0, &[0.0, 0.0], 1.0, settings, None).unwrap();
    let error = integrator
        .advance(&mut system, 100_000, &mut NoOutput)
        .unwrap_err();
    match error {
        IntegrateError::NonFiniteState {
            time,
            component,
            value,
            ..
        } => {
            assert!(
                (time - 0.5).abs() < 1e-6,
                "reported at t = {time}, expected 0.5"
            );
            assert_eq!(component, 1);
            assert!(value.is_nan());
        }
        other => panic!("expected a non-finite state, got {other}"),
    }

    let mut rk4 = Rk4::new(&system, 0.0, &[0.0, 0.0], 1.0, 0.01, None).unwrap();
    match rk4.advance(&mut system, 1000, &mut NoOutput).unwrap_err() {
        IntegrateError::NonFiniteState {
            time, component, ..
        } => {
            assert!((time - 0.5).abs() <= 0.01 + 1e-12, "reported at t = {time}");
            assert_eq!(component, 1);
        }
        other => panic!("expected a non-finite state, got {other}"),
    }
}

#[test]
fn invalid_settings_name_the_field() {
    let system = Kepler;
    let error = Dopri5::new(
        &system,
        0.0,
        &kepler_start(),
        1.0,
        Dopri5Settings::new(Tolerances::uniform(3, 1e-6, 1e-6)),
        None,
    )
    .unwrap_err();
    assert!(error.to_string().contains("tolerances.relative"), "{error}");
    let mut settings = Dopri5Settings::new(Tolerances::uniform(4, 1e-6, 1e-6));
    settings.tolerances.absolute[2] = -1.0;
    let error = Dopri5::new(&system, 0.0, &kepler_start(), 1.0, settings, None).unwrap_err();
    assert!(
        error.to_string().contains("tolerances.absolute[2]"),
        "{error}"
    );
    let error = Rk4::new(&system, 0.0, &kepler_start(), 1.0, 0.0, None).unwrap_err();
    assert!(error.to_string().contains("step"), "{error}");
}

#[test]
fn rk4_output_between_steps_keeps_order_4() {
    // Cubic Hermite interpolation with exact end derivatives has local error O(h^4), the
    // same order as RK4's global error, so samples between steps converge with order 4.
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let mut worst = Vec::new();
    for h in [0.1, 0.05, 0.025] {
        let mut system = ExpSin;
        let mut integrator = Rk4::new(&system, 0.0, &[1.0], 3.0, h, Some(grid)).unwrap();
        let samples = run_to_end(&mut integrator, &mut system);
        assert_eq!(samples.len(), 601);
        worst.push(
            samples
                .iter()
                .map(|(t, y)| (y[0] - exp_sin(*t)).abs())
                .fold(0.0, f64::max),
        );
    }
    for order in observed_order(&worst) {
        assert!(order > 3.7, "order {order} (errors {worst:?}), expected 4");
    }
}

#[test]
fn extending_the_end_time_and_restarting_continue_accurately() {
    // y = exp(sin t): run to 1 s, extend to 2 s, then restart from the exact solution at
    // 2 s and run to 3 s; each stage meets the tolerance.
    let mut system = ExpSin;
    let settings = Dopri5Settings::new(Tolerances::uniform(1, 1e-10, 1e-10));
    let mut integrator = Dopri5::new(&system, 0.0, &[1.0], 1.0, settings, None).unwrap();
    run_to_end(&mut integrator, &mut system);
    assert!(integrator.is_finished());
    integrator.set_end_time(2.0).unwrap();
    run_to_end(&mut integrator, &mut system);
    assert_eq!(integrator.time(), 2.0);
    let error = (integrator.state()[0] - exp_sin(2.0)).abs();
    assert!(error < 1e-8, "error {error:e} at 2 s");
    integrator.restart(2.0, &[exp_sin(2.0)]).unwrap();
    integrator.set_end_time(3.0).unwrap();
    run_to_end(&mut integrator, &mut system);
    let error = (integrator.state()[0] - exp_sin(3.0)).abs();
    assert!(error < 1e-8, "error {error:e} at 3 s");
    assert!(
        integrator.set_end_time(2.5).is_err(),
        "an end time before the current time is refused"
    );
}
