//! ROS3P tests: problems with known solutions, in the manner of `tests.rs`.

use super::*;
use std::convert::Infallible;
use std::ops::ControlFlow;

/// y' = y cos t, y(0) = 1; exact y = exp(sin t) (non-autonomous: exercises ∂f/∂t).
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

/// Prothero–Robinson: y' = −λ (y − cos t) − sin t, y(0) = 1, exact y = cos t; stiff for λ = 1e6
/// (an explicit method needs h < 3.3e-6 for stability).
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

#[test]
fn ros3p_converges_with_order_3() {
    // Lang & Verwer: order 3 (with the exact-ish Jacobian and ∂f/∂t every step).
    let end = 5.0;
    let mut errors = Vec::new();
    for h in [0.1, 0.05, 0.025, 0.0125] {
        let mut system = ExpSin;
        let mut settings = Ros3p::default_settings(Tolerances::uniform(1, 1e3, 1e3));
        settings.initial_step = Some(h);
        settings.max_step = h;
        let mut integrator = Ros3p::new(&system, 0.0, &[1.0], end, settings, None, 1).unwrap();
        run_to_end(&mut integrator, &mut system);
        assert_eq!(integrator.time(), end);
        errors.push((integrator.state()[0] - exp_sin(end)).abs());
    }
    let orders: Vec<f64> = errors.windows(2).map(|w| libm::log2(w[0] / w[1])).collect();
    let last = *orders.last().unwrap();
    assert!(
        (last - 3.0).abs() < 0.35,
        "observed order {last} (all {orders:?}, errors {errors:?}), expected 3"
    );
}

#[test]
fn ros3p_integrates_a_stiff_problem_with_large_steps() {
    // Prothero–Robinson at λ = 1e6: stable and accurate with steps far beyond an explicit
    // method's 3.3e-6; with the Jacobian (and ∂f/∂t) of every step, and reused for 20 steps
    // (the forcing's ∂f/∂t then goes stale: more steps and rejections, each rejection refreshing it).
    for (age, max_steps, max_error) in [(1, 1_000, 1e-9), (20, 2_000, 1e-8)] {
        let mut system = ProtheroRobinson;
        let settings = Ros3p::default_settings(Tolerances::uniform(1, 1e-6, 1e-6));
        let mut integrator = Ros3p::new(&system, 0.0, &[1.0], 2.0, settings, None, age).unwrap();
        run_to_end(&mut integrator, &mut system);
        let error = (integrator.state()[0] - libm::cos(2.0)).abs();
        let stats = integrator.stats();
        assert!(error < max_error, "age {age}: error {error:e}");
        assert!(stats.steps < max_steps, "age {age}: {stats:?}");
        if age > 1 {
            assert!(
                integrator.jacobian_evaluations() < stats.steps,
                "age {age}: {} Jacobians for {stats:?}",
                integrator.jacobian_evaluations()
            );
        }
    }
}

#[test]
fn ros3p_global_error_is_proportional_to_tolerance_on_kepler() {
    // A nonlinear problem (on a linear one the embedded order-2 solution of ROS3P agrees with
    // the order-3 one to higher order and the estimate is too small: docs/speed.md).
    let start = kepler_start();
    let period = 2.0 * std::f64::consts::PI;
    let tolerances = [1e-5, 1e-7, 1e-9];
    let mut errors = Vec::new();
    for tol in tolerances {
        let mut system = Kepler;
        let settings = Ros3p::default_settings(Tolerances::uniform(4, tol, tol));
        let mut integrator = Ros3p::new(&system, 0.0, &start, period, settings, None, 1).unwrap();
        run_to_end(&mut integrator, &mut system);
        let y = integrator.state();
        errors.push(
            (0..4)
                .map(|i| (y[i] - start[i]).powi(2))
                .sum::<f64>()
                .sqrt(),
        );
    }
    let slope = libm::log10(errors[0] / errors[2]) / libm::log10(tolerances[0] / tolerances[2]);
    assert!(
        (0.8..=1.2).contains(&slope),
        "log-log slope {slope}, errors {errors:?}"
    );
    for (tol, error) in tolerances.iter().zip(&errors) {
        assert!(*error < 1e3 * tol, "error {error:e} at tolerance {tol:e}");
    }
}

#[test]
fn ros3p_dense_output_and_work_count_with_a_reused_jacobian() {
    // Kepler at 1e-8 with the Jacobian kept for 10 steps: the Hermite samples at 200 Hz keep
    // the energy to a small multiple of the tolerance, and the work is 1 + (n + 2) per
    // Jacobian + 1 per attempt + 1 per accepted step.
    let mut system = Kepler;
    let settings = Ros3p::default_settings(Tolerances::uniform(4, 1e-8, 1e-8));
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let period = 2.0 * std::f64::consts::PI;
    let mut integrator = Ros3p::new(
        &system,
        0.0,
        &kepler_start(),
        period,
        settings,
        Some(grid),
        10,
    )
    .unwrap();
    let samples = run_to_end(&mut integrator, &mut system);
    assert_eq!(samples.len(), 1257);
    let energy =
        |y: &[f64]| 0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0] * y[0] + y[1] * y[1]).sqrt();
    let worst = samples
        .iter()
        .map(|(_, y)| (energy(y) + 0.5).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-5,
        "worst energy error of dense samples {worst:e}"
    );
    let stats = integrator.stats();
    let jacobians = integrator.jacobian_evaluations();
    assert!(
        jacobians <= stats.steps / 10 + stats.rejected_steps + 1,
        "{jacobians} Jacobians for {stats:?}"
    );
    assert_eq!(
        stats.rhs_evaluations,
        1 + jacobians * (4 + 2) + (stats.steps + stats.rejected_steps) + stats.steps,
        "{stats:?}"
    );
    assert!(
        integrator.factorisations() < stats.steps + stats.rejected_steps,
        "the step is held: {} factorisations for {stats:?}",
        integrator.factorisations()
    );
}

#[test]
fn ros3p_refuses_a_zero_jacobian_age() {
    let system = ExpSin;
    let settings = Ros3p::default_settings(Tolerances::uniform(1, 1e-6, 1e-6));
    let error = Ros3p::new(&system, 0.0, &[1.0], 1.0, settings, None, 0).unwrap_err();
    assert!(error.to_string().contains("jacobian_max_age"), "{error}");
}

/// Kepler problem (μ = 1), eccentricity 0.5: closed orbit of period 2π.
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
