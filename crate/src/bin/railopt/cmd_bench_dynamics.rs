//! `railopt bench-dynamics`: times one right-hand side of the multibody equations (gravity,
//! Table 2's 36 spring-dampers, Newton–Euler for Table 1's 7 bodies; no wheel–rail contact)
//! for the paper's vehicle of the default study, and a Dormand–Prince integration of the
//! vehicle on a linear stand-in for the rails (axle ends on 1e9 N/m vertical, 1e8 N/m
//! horizontal springs: the order of a linearised Hertz contact, so the step is limited by the
//! same stiffness as in a real run). Build with `--release`; prints medians over several runs,
//! in wall time and in this thread's CPU time (Linux `/proc/thread-self/schedstat`), which
//! stays meaningful on a loaded machine.

use nalgebra::Vector3;
use railopt::dynamics::state::quaternion_from_rotation_vector;
use railopt::dynamics::{
    solve_static_equilibrium, BodyLoad, BodyState, DofSelection, EquilibriumSettings,
    ExternalForces, MultibodySystem, NoExternalForces, StateTolerances,
};
use railopt::integrate::{Dopri5, Dopri5Settings, Integrator, NoOutput, OdeSystem, Progress};
use railopt::study::default_study;
use railopt::vehicle::vehicle_from_study;
use std::convert::Infallible;
use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Right-hand-side evaluations per run.
    #[arg(long, default_value_t = 200_000)]
    evaluations: usize,
    /// Number of timed runs (the median is reported).
    #[arg(long, default_value_t = 7)]
    runs: usize,
    /// Simulated seconds of the integration benchmark.
    #[arg(long, default_value_t = 2.0)]
    seconds: f64,
}

/// CPU time of this thread in seconds, if the platform reports it.
fn thread_cpu_time() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanoseconds: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(nanoseconds * 1e-9)
}

/// Wall and CPU seconds of `work`.
fn timed(work: impl FnOnce()) -> (f64, Option<f64>) {
    let cpu_start = thread_cpu_time();
    let start = Instant::now();
    work();
    let wall = start.elapsed().as_secs_f64();
    let cpu = match (cpu_start, thread_cpu_time()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    (wall, cpu)
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Axle ends held by linear springs at their initial place (the benchmark's rails).
struct AxleSupport {
    wheelsets: Vec<usize>,
    nominal: Vec<[Vector3<f64>; 2]>,
}

const AXLE_ENDS: [Vector3<f64>; 2] = [Vector3::new(0.0, 0.75, 0.0), Vector3::new(0.0, -0.75, 0.0)];

impl ExternalForces for AxleSupport {
    type Error = Infallible;
    fn add_loads(
        &mut self,
        _t: f64,
        bodies: &[BodyState],
        loads: &mut [BodyLoad],
    ) -> Result<(), Infallible> {
        let stiffness = Vector3::new(1e8, 1e8, 1e9);
        for (index, &w) in self.wheelsets.iter().enumerate() {
            for side in 0..2 {
                let point = bodies[w].point_position(&AXLE_ENDS[side]);
                let force = -(point - self.nominal[index][side]).component_mul(&stiffness);
                loads[w].add_force_at_point(&bodies[w], &force, &point);
            }
        }
        Ok(())
    }
}

pub fn run(args: &Args) -> ExitCode {
    if args.evaluations == 0 || args.runs == 0 {
        eprintln!("--evaluations and --runs must be > 0");
        return ExitCode::from(2);
    }
    let mut model = match vehicle_from_study(&default_study().vehicle) {
        Ok(model) => model,
        Err(error) => {
            eprintln!("{error}");
            return ExitCode::from(1);
        }
    };
    // Running at the curve speed of NCA 0.5 (36.88 m/s, paper Table 8) with spinning
    // wheelsets and small rotations, so no term of the equations is trivially zero.
    let speed = 36.88;
    for (index, body) in model.bodies.iter_mut().enumerate() {
        body.velocity = nalgebra::Vector3::new(speed, 0.001 * index as f64, -0.002);
        body.orientation = quaternion_from_rotation_vector(&nalgebra::Vector3::new(
            0.001,
            -0.002,
            0.003 * index as f64,
        ));
        body.angular_velocity = nalgebra::Vector3::new(0.01, 0.02, -0.01);
    }
    for &w in &model.wheelsets.clone() {
        model.bodies[w].angular_velocity.y = speed / 0.45;
    }
    let mut system = match MultibodySystem::new(model, NoExternalForces) {
        Ok(system) => system,
        Err(error) => {
            eprintln!("{error}");
            return ExitCode::from(1);
        }
    };
    let state = system.initial_state();
    let mut derivative = vec![0.0; state.len()];
    let mut wall = Vec::with_capacity(args.runs);
    let mut cpu = Vec::with_capacity(args.runs);
    for _ in 0..args.runs {
        let (w, c) = timed(|| {
            for i in 0..args.evaluations {
                let time = black_box(i as f64 * 1e-6);
                let _ = system.derivative(time, black_box(&state), black_box(&mut derivative));
            }
            black_box(&derivative);
        });
        wall.push(w / args.evaluations as f64);
        if let Some(c) = c {
            cpu.push(c / args.evaluations as f64);
        }
    }
    let checksum = BodyState::read(&derivative, 0).position.norm();
    println!("bench-dynamics: paper vehicle (default study) without contact, {} bodies, {} spring-dampers", system.body_count(), system.model().spring_dampers.len());
    let rhs_cpu = if cpu.is_empty() {
        None
    } else {
        Some(median(&mut cpu))
    };
    let rhs_wall = median(&mut wall);
    println!(
        "  right-hand side: median {:.3} µs wall{} per evaluation ({} runs of {})",
        rhs_wall * 1e6,
        rhs_cpu.map_or(String::new(), |c| format!(", {:.3} µs CPU", c * 1e6)),
        args.runs,
        args.evaluations
    );
    println!(
        "  300 000 evaluations (one 2000 m run) ≈ {:.3} s",
        rhs_cpu.unwrap_or(rhs_wall) * 3.0e5
    );

    // Integration on the axle support, from static equilibrium with the wheelsets and the
    // carbody displaced laterally so the suspension works.
    let (model, _) = system.into_parts();
    let nominal = model
        .wheelsets
        .iter()
        .map(|&w| {
            [0, 1].map(|side| {
                model.initial_point(railopt::vehicle::Anchor::Body(w), &AXLE_ENDS[side])
            })
        })
        .collect();
    let support = AxleSupport {
        wheelsets: model.wheelsets.clone(),
        nominal,
    };
    let mut rest = model.clone();
    for body in rest.bodies.iter_mut() {
        body.velocity = Vector3::zeros();
        body.angular_velocity = Vector3::zeros();
        body.orientation = nalgebra::UnitQuaternion::identity();
    }
    let wheelsets = rest.wheelsets.clone();
    let mut system = match MultibodySystem::new(rest, support) {
        Ok(system) => system,
        Err(error) => {
            eprintln!("{error}");
            return ExitCode::from(1);
        }
    };
    let mut start_state = system.initial_state();
    let mut selection = DofSelection::all_free(system.body_count());
    for &w in &wheelsets {
        selection.fix(w, 4);
    }
    let weight = system.model().total_mass() * system.model().gravity;
    if let Err(error) = solve_static_equilibrium(
        &mut system,
        0.0,
        &mut start_state,
        &selection,
        &EquilibriumSettings::for_weight(weight),
    ) {
        eprintln!("{error}");
        return ExitCode::from(1);
    }
    let carbody = system.model().body_index("carbody").unwrap_or(0);
    start_state[carbody * 13 + 1] += 0.005; // carbody 5 mm to the left
    for &w in &wheelsets {
        start_state[w * 13 + 1] += 0.001;
    }
    let mut integration_wall = Vec::new();
    let mut integration_cpu = Vec::new();
    let mut last_stats = None;
    for _ in 0..args.runs.min(5) {
        let settings =
            Dopri5Settings::new(StateTolerances::default().tolerances(system.body_count()));
        let mut integrator =
            match Dopri5::new(&system, 0.0, &start_state, args.seconds, settings, None) {
                Ok(integrator) => integrator,
                Err(error) => {
                    eprintln!("{error}");
                    return ExitCode::from(1);
                }
            };
        let mut failure = None;
        let (w, c) = timed(|| loop {
            match integrator.advance(&mut system, 1000, &mut NoOutput) {
                Ok(Progress::Finished { .. }) => break,
                Ok(_) => {}
                Err(error) => {
                    failure = Some(error.to_string());
                    break;
                }
            }
        });
        if let Some(message) = failure {
            eprintln!("integration failed: {message}");
            return ExitCode::from(1);
        }
        integration_wall.push(w);
        if let Some(c) = c {
            integration_cpu.push(c);
        }
        last_stats = Some(integrator.stats());
    }
    if let Some(stats) = last_stats {
        let cpu = if integration_cpu.is_empty() {
            None
        } else {
            Some(median(&mut integration_cpu))
        };
        let wall = median(&mut integration_wall);
        let seconds = cpu.unwrap_or(wall);
        println!(
            "  integration on the axle support, {} s simulated, default state tolerances:",
            args.seconds
        );
        println!(
            "    {} steps, {} rejected, {} right-hand sides; median {:.3} s wall{}",
            stats.steps,
            stats.rejected_steps,
            stats.rhs_evaluations,
            wall,
            cpu.map_or(String::new(), |c| format!(", {c:.3} s CPU"))
        );
        println!("    {:.0} simulated seconds per CPU second; {:.3} µs per right-hand side including the integrator",
            args.seconds / seconds, seconds / stats.rhs_evaluations as f64 * 1e6);
    }
    println!("  (checksum {checksum:e})");
    ExitCode::SUCCESS
}
