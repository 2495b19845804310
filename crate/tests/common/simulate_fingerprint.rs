//! The run both determinism tests make (native `simulate_golden.rs`, wasm `wasm_simulate.rs`):
//! the paper's vehicle on a 50 m track (tangent 20 m, transition 25 m, curve R = 1000 m,
//! cant 5°) with synthetic ERRI B176 low irregularities, the first 400 integrator steps from
//! static equilibrium; its fingerprint is the step and evaluation counts and an FNV-1a hash of
//! the bit patterns of every recorded sample (s, t and every channel). [`fingerprint_with`]
//! makes the same run with another `run.solver` (DOP853, ROS3P: their own goldens).

use railopt::simulate::{Scenario, Simulation, SimulationSettings};
use railopt::study::{
    default_study, CurveDirection, Irregularities, Solver, Spectrum, SpeedReference, TrackSection,
};

#[allow(dead_code)]
pub fn fingerprint() -> String {
    fingerprint_with(None, 400)
}

/// The run with `run.solver` set (None: absent) for `steps` integrator steps.
pub fn fingerprint_with(solver: Option<Solver>, steps: usize) -> String {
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
    study.run.solver = solver;
    let scenario = Scenario::build(&study, None, &|name: &str| Err(format!("no file {name}")))
        .expect("scenario");
    let mut simulation =
        Simulation::new(scenario, &SimulationSettings::default()).expect("simulation");
    simulation.advance(steps);
    let summary = simulation.summary();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |values: &[f64]| {
        for v in values {
            for byte in v.to_bits().to_le_bytes() {
                hash ^= u64::from(byte);
                hash = hash.wrapping_mul(0x0100_0000_01b3);
            }
        }
    };
    let (s, t, _) = simulation.sample_axes();
    eat(s);
    eat(t);
    for name in simulation.channel_names() {
        eat(simulation.channel(name).unwrap_or(&[]));
    }
    let last = simulation
        .channel("Q_w1_left")
        .and_then(|c| c.last().copied())
        .unwrap_or(f64::NAN);
    format!(
        "steps {} rejected {} rhs {} samples {} last_Q_w1_left_bits {:016x} hash {:016x}",
        summary.steps,
        summary.rejected_steps,
        summary.rhs_evaluations,
        summary.samples,
        last.to_bits(),
        hash
    )
}
