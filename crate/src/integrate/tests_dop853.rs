//! DOP853 tests: problems with known solutions (Hairer, Nørsett & Wanner, *Solving ODEs I*),
//! in the manner of `tests.rs`.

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

/// Harmonic oscillator x'' = −ω² x, ω = 2: x = cos 2t, v = −2 sin 2t.
struct Oscillator;
impl OdeSystem for Oscillator {
    type Error = Infallible;
    fn dimension(&self) -> usize {
        2
    }
    fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        dy[0] = y[1];
        dy[1] = -4.0 * y[0];
        Ok(())
    }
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

/// DOP853 forced to a constant step h (huge tolerance, max_step = h).
fn fixed<S: OdeSystem>(
    system: &S,
    y0: &[f64],
    h: f64,
    end: f64,
    grid: Option<OutputGrid>,
) -> Dop853 {
    let mut settings = Dop853::default_settings(Tolerances::uniform(y0.len(), 1e3, 1e3));
    settings.initial_step = Some(h);
    settings.max_step = h;
    Dop853::new(system, 0.0, y0, end, settings, grid).unwrap()
}

fn observed_order(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| libm::log2(w[0] / w[1])).collect()
}

#[test]
fn dop853_converges_with_order_8() {
    // Hairer et al. §II.5: the 8th-order solution is propagated. Steps 0.5 … 0.125 on
    // exp(sin t) over [0, 5] (errors 1e-6 … 1e-11, well above round-off).
    let end = 5.0;
    let mut errors = Vec::new();
    for h in [0.5, 0.25, 0.125] {
        let mut system = ExpSin;
        let mut integrator = fixed(&system, &[1.0], h, end, None);
        run_to_end(&mut integrator, &mut system);
        assert_eq!(integrator.time(), end);
        errors.push((integrator.state()[0] - exp_sin(end)).abs());
    }
    let orders = observed_order(&errors);
    let last = *orders.last().unwrap();
    assert!(
        (last - 8.0).abs() < 0.6,
        "observed order {last} (all {orders:?}, errors {errors:?}), expected 8"
    );
}

#[test]
fn dop853_converges_with_order_8_on_an_oscillator() {
    // A linear system: x = cos 2t after 10 s, steps 0.4 … 0.1 (errors 1e-7 … 1e-12).
    let end = 10.0;
    let mut errors = Vec::new();
    for h in [0.4, 0.2, 0.1] {
        let mut system = Oscillator;
        let mut integrator = fixed(&system, &[1.0, 0.0], h, end, None);
        run_to_end(&mut integrator, &mut system);
        let y = integrator.state();
        let error = ((y[0] - libm::cos(2.0 * end)).powi(2)
            + (y[1] + 2.0 * libm::sin(2.0 * end)).powi(2))
        .sqrt();
        errors.push(error);
    }
    let orders = observed_order(&errors);
    let last = *orders.last().unwrap();
    assert!(
        (last - 8.0).abs() < 0.6,
        "observed order {last} (all {orders:?}, errors {errors:?}), expected 8"
    );
}

#[test]
fn dop853_dense_output_between_steps_has_order_7() {
    // The continuous extension has order 7 (Hairer et al. §II.6, `CONTD8`): its error inside a
    // step is O(h^8), so halving a fixed step divides the worst error between steps by about
    // 2^8; we require at least 2^7. Samples at 200 Hz fall between the steps.
    let end = 3.0;
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let mut worst = Vec::new();
    for h in [0.6, 0.3, 0.15] {
        let mut system = ExpSin;
        let mut integrator = fixed(&system, &[1.0], h, end, Some(grid));
        let samples = run_to_end(&mut integrator, &mut system);
        assert_eq!(samples.len(), 601, "200 Hz over 3 s: 601 samples");
        let max_error = samples
            .iter()
            .map(|(t, y)| (y[0] - exp_sin(*t)).abs())
            .fold(0.0, f64::max);
        worst.push(max_error);
    }
    let orders = observed_order(&worst);
    for order in &orders {
        assert!(
            *order > 7.0,
            "dense-output order {order} (all {orders:?}, worst errors {worst:?})"
        );
    }
}

#[test]
fn dop853_dense_output_meets_tolerance_with_adaptive_steps() {
    // Kepler orbit over one period at rtol = atol = 1e-10: the interpolated samples keep the
    // energy H = −1/2 to a small multiple of the tolerance, with far fewer steps than samples,
    // and the orbit closes.
    let mut system = Kepler;
    let settings = Dop853::default_settings(Tolerances::uniform(4, 1e-10, 1e-10));
    let period = 2.0 * std::f64::consts::PI;
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let start = kepler_start();
    let mut integrator = Dop853::new(&system, 0.0, &start, period, settings, Some(grid)).unwrap();
    let samples = run_to_end(&mut integrator, &mut system);
    assert_eq!(samples.len(), 1257);
    assert!(
        integrator.stats().steps < samples.len() as u64 / 8,
        "samples must fall between steps: {:?}",
        integrator.stats()
    );
    let energy =
        |y: &[f64]| 0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0] * y[0] + y[1] * y[1]).sqrt();
    let worst = samples
        .iter()
        .map(|(_, y)| (energy(y) + 0.5).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-8,
        "worst energy error of dense samples {worst:e}"
    );
    let y = integrator.state();
    let closure = (0..4)
        .map(|i| (y[i] - start[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(closure < 1e-7, "orbit closes to {closure:e}");
}

#[test]
fn dop853_takes_fewer_right_hand_sides_than_dopri5_at_tight_tolerances() {
    // At 1e-11 the 8th-order method needs far fewer evaluations for the same orbit, and both
    // meet the tolerance.
    let period = 2.0 * std::f64::consts::PI;
    let start = kepler_start();
    let tolerances = Tolerances::uniform(4, 1e-11, 1e-11);
    let mut system = Kepler;
    let mut dop853 = Dop853::new(
        &system,
        0.0,
        &start,
        period,
        Dop853::default_settings(tolerances.clone()),
        None,
    )
    .unwrap();
    run_to_end(&mut dop853, &mut system);
    let mut dopri5 = Dopri5::new(
        &system,
        0.0,
        &start,
        period,
        Dopri5Settings::new(tolerances),
        None,
    )
    .unwrap();
    run_to_end(&mut dopri5, &mut system);
    let error = |y: &[f64]| {
        (0..4)
            .map(|i| (y[i] - start[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    assert!(error(dop853.state()) < 1e-8, "{:e}", error(dop853.state()));
    assert!(error(dopri5.state()) < 1e-8, "{:e}", error(dopri5.state()));
    let (a, b) = (
        dop853.stats().rhs_evaluations,
        dopri5.stats().rhs_evaluations,
    );
    assert!(2 * a < b, "DOP853 {a} against Dopri5 {b} right-hand sides");
}

#[test]
fn dop853_global_error_is_proportional_to_tolerance() {
    let period = 2.0 * std::f64::consts::PI;
    let start = kepler_start();
    let mut errors = Vec::new();
    let tolerances = [1e-7, 1e-9, 1e-11];
    for tol in tolerances {
        let mut system = Kepler;
        let settings = Dop853::default_settings(Tolerances::uniform(4, tol, tol));
        let mut integrator = Dop853::new(&system, 0.0, &start, period, settings, None).unwrap();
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
        (0.7..=1.3).contains(&slope),
        "log-log slope {slope}, errors {errors:?}"
    );
    for (tol, error) in tolerances.iter().zip(&errors) {
        assert!(*error < 1e3 * tol, "error {error:e} at tolerance {tol:e}");
    }
}

#[test]
fn dop853_counts_its_work() {
    // One derivative at the start, one for the initial-step estimate, twelve per attempted
    // step (FSAL), three more per step that carries an output instant.
    let mut system = Kepler;
    let settings = Dop853::default_settings(Tolerances::uniform(4, 1e-8, 1e-8));
    let mut integrator =
        Dop853::new(&system, 0.0, &kepler_start(), 6.0, settings.clone(), None).unwrap();
    run_to_end(&mut integrator, &mut system);
    let stats = integrator.stats();
    assert_eq!(
        stats.rhs_evaluations,
        2 + 12 * (stats.steps + stats.rejected_steps),
        "{stats:?}"
    );
    let grid = OutputGrid::with_frequency(0.0, 1000.0);
    let mut integrator =
        Dop853::new(&system, 0.0, &kepler_start(), 6.0, settings, Some(grid)).unwrap();
    run_to_end(&mut integrator, &mut system);
    let stats = integrator.stats();
    // at 1 kHz every step holds an output instant
    assert_eq!(
        stats.rhs_evaluations,
        2 + 12 * (stats.steps + stats.rejected_steps) + 3 * stats.steps,
        "{stats:?}"
    );
}

#[test]
fn dop853_chunked_advance_gives_the_same_numbers_as_one_call() {
    let grid = OutputGrid::with_frequency(0.0, 200.0);
    let run = |chunk: usize| {
        let mut system = Kepler;
        let settings = Dop853::default_settings(Tolerances::uniform(4, 1e-8, 1e-8));
        let mut integrator =
            Dop853::new(&system, 0.0, &kepler_start(), 4.0, settings, Some(grid)).unwrap();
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
    let (many, many_chunks) = run(2);
    assert_eq!(one_chunks, 1);
    assert!(many_chunks > 5);
    assert_eq!(one, many, "chunking must not change any number");
}

#[test]
fn dop853_refuses_invalid_settings_naming_the_field() {
    let system = Kepler;
    let mut settings = Dop853::default_settings(Tolerances::uniform(4, 1e-8, 1e-8));
    settings.safety = 1.5;
    let error = Dop853::new(&system, 0.0, &kepler_start(), 1.0, settings, None).unwrap_err();
    assert!(error.to_string().contains("safety"), "{error}");
    let settings = Dop853::default_settings(Tolerances::uniform(3, 1e-8, 1e-8));
    let error = Dop853::new(&system, 0.0, &kepler_start(), 1.0, settings, None).unwrap_err();
    assert!(error.to_string().contains("tolerances.relative"), "{error}");
}
