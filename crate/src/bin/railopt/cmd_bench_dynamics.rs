//! `railopt bench-dynamics`: times one right-hand side of the multibody equations (gravity,
//! Table 2's 36 spring-dampers, Newton–Euler for Table 1's 7 bodies; no wheel–rail contact)
//! for the paper's vehicle of the default study. Build with `--release`; prints the median over several runs.

use railopt::dynamics::state::quaternion_from_rotation_vector;
use railopt::dynamics::{BodyState, MultibodySystem, NoExternalForces};
use railopt::integrate::OdeSystem;
use railopt::study::default_study;
use railopt::vehicle::vehicle_from_study;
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
        body.orientation = quaternion_from_rotation_vector(&nalgebra::Vector3::new(0.001, -0.002, 0.003 * index as f64));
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
    let mut per_call = Vec::with_capacity(args.runs);
    for _ in 0..args.runs {
        let start = Instant::now();
        for i in 0..args.evaluations {
            let time = black_box(i as f64 * 1e-6);
            let _ = system.derivative(time, black_box(&state), black_box(&mut derivative));
        }
        black_box(&derivative);
        per_call.push(start.elapsed().as_secs_f64() / args.evaluations as f64);
    }
    per_call.sort_by(f64::total_cmp);
    let median = per_call[per_call.len() / 2];
    let body = BodyState::read(&derivative, 0);
    println!("bench-dynamics: paper vehicle without contact, {} bodies, {} spring-dampers", system.body_count(), system.model().spring_dampers.len());
    println!("  right-hand side: median {:.3} µs per evaluation over {} runs of {} (min {:.3} µs, max {:.3} µs)",
        median * 1e6, args.runs, args.evaluations, per_call[0] * 1e6, per_call[per_call.len() - 1] * 1e6);
    println!("  300 000 evaluations (one 2000 m run) ≈ {:.3} s of dynamics", median * 3.0e5);
    println!("  (checksum {:e})", body.position.norm());
    ExitCode::SUCCESS
}
