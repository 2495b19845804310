#![cfg(not(target_arch = "wasm32"))]
//! `run.solver` in a real run: the short scenario of the determinism tests
//! (tests/common/simulate_fingerprint.rs: the paper's vehicle on 50 m with irregularities)
//! integrated with Dopri5 (the default) and DOP853 (`run.solver: dop853`) for the first 0.3 s;
//! the two agree on every recorded channel (within 8 % of its rms or of a floor of its kind; 4.9 % at most), the study's field selects the integrator (DOP853
//! makes 12 right-hand sides per attempted step), and an absent field is Dopri5's run bit for bit.

use railopt::simulate::{Scenario, Simulation, SimulationSettings};
use railopt::study::{
    default_study, CurveDirection, Irregularities, Solver, Spectrum, SpeedReference, Study,
    TrackSection,
};

fn study() -> Study {
    let cant = 5.0 * std::f64::consts::PI / 180.0;
    let mut study = default_study();
    study.track.repeats = 1;
    study.track.sections = vec![
        TrackSection::Tangent { length: 20.0 },
        TrackSection::Transition {
            length: 25.0,
            end_curvature: 1e-3,
            end_cant: cant,
        },
        TrackSection::Curve {
            radius: 1000.0,
            length: 5.0,
            cant,
            direction: CurveDirection::Left,
        },
    ];
    study.run.speed_reference = SpeedReference::CurveSection { section: 2 };
    study.track.irregularities = Irregularities::Synthetic {
        spectrum: Spectrum::ErriB176Low,
        seed: 11,
        wavelength_min: 3.0,
        wavelength_max: 25.0,
        blend_length: 5.0,
    };
    study
}

/// Runs until 61 samples (0.3 s at 200 Hz) are recorded.
fn run(study: &Study) -> Simulation {
    let scenario = Scenario::build(study, None, &|name: &str| Err(format!("no file {name}")))
        .expect("scenario");
    let mut simulation =
        Simulation::new(scenario, &SimulationSettings::default()).expect("simulation");
    while simulation.summary().samples < 61 && !simulation.is_finished() {
        simulation.advance(20);
    }
    assert!(
        simulation.derailment().is_none(),
        "{:?}",
        simulation.derailment()
    );
    simulation
}

fn rms(values: &[f64]) -> f64 {
    (values.iter().map(|v| v * v).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

#[test]
fn dop853_selected_by_the_study_agrees_with_dopri5() {
    let base = study();
    let mut with_dop853 = base.clone();
    with_dop853.run.solver = Some(Solver::Dop853);
    let mut with_dopri5 = base.clone();
    with_dopri5.run.solver = Some(Solver::Dopri5);
    let dopri5 = run(&base);
    let explicit = run(&with_dopri5);
    let dop853 = run(&with_dop853);
    let (a, b, c) = (dopri5.summary(), explicit.summary(), dop853.summary());
    // an explicit `dopri5` is the default run, bit for bit
    assert_eq!(
        (a.steps, a.rejected_steps, a.rhs_evaluations),
        (b.steps, b.rejected_steps, b.rhs_evaluations)
    );
    for name in dopri5.channel_names() {
        assert_eq!(dopri5.channel(name), explicit.channel(name), "{name}");
    }
    // DOP853: 12 right-hand sides per attempt, 3 more per output step, 1 per sample
    assert!(
        c.rhs_evaluations >= 12 * (c.steps + c.rejected_steps),
        "{c:?}"
    );
    assert_ne!(a.rhs_evaluations, c.rhs_evaluations);
    let n = 61;
    let mut worst = (0.0, String::new());
    for name in dopri5.channel_names() {
        let x = &dopri5.channel(name).unwrap()[..n];
        let y = &dop853.channel(name).unwrap()[..n];
        // against the channel's rms, floored at a level typical of its kind in this run (the
        // first 0.3 s from equilibrium: some channels are nearly zero)
        let floor = match name.chars().next() {
            Some('a') => 0.5,
            Some('Q') | Some('Y') | Some('s') => 1e3,
            _ => 1e-4,
        };
        let scale = rms(x).max(floor);
        let d: Vec<f64> = x.iter().zip(y).map(|(p, q)| p - q).collect();
        let e = rms(&d) / scale;
        if e > worst.0 {
            worst = (e, name.clone());
        }
    }
    println!(
        "largest relative rms difference over 0.3 s: {:.3e} ({})",
        worst.0, worst.1
    );
    // the bogies' vertical accelerations (wheel impacts) converge last: 4.9 % here (W4)
    assert!(
        worst.0 < 0.05,
        "DOP853 and Dopri5 differ by {:.3e} on {}",
        worst.0,
        worst.1
    );
}
