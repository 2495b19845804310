//! Physics checks of the multibody formulation against closed-form mechanics
//! (Meriam & Kraige, *Engineering Mechanics: Dynamics*; Goldstein, *Classical Mechanics* §5;
//! Nikravesh 1988).

use super::frame::{yaw_roll_pitch, ReferenceFrame};
use super::state::{
    quaternion_from_rotation_vector, quaternion_from_yaw_roll_pitch, BodyState, BODY_STATE_LEN,
};
use super::*;
use crate::integrate::{
    Dopri5, Dopri5Settings, Integrator, OdeSystem, OutputGrid, Progress, Rk4, Tolerances,
};
use crate::vehicle::{
    Anchor, MeasurementPoint, RigidBody, SpringDamper, VehicleModel, STANDARD_GRAVITY,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::convert::Infallible;
use std::ops::ControlFlow;

const G: f64 = STANDARD_GRAVITY;

fn single_body(mass: f64, inertia: Vector3<f64>, position: Vector3<f64>) -> VehicleModel {
    VehicleModel {
        bodies: vec![RigidBody::at_rest("body", mass, inertia, position)],
        spring_dampers: vec![],
        wheelsets: vec![],
        measurement_points: vec![],
        gravity: G,
    }
}

fn spring(
    body_i: Anchor,
    point_i: Vector3<f64>,
    body_j: Anchor,
    point_j: Vector3<f64>,
    k: f64,
    c: f64,
    l0: f64,
) -> SpringDamper {
    SpringDamper {
        name: "spring".into(),
        group: "test".into(),
        body_i,
        body_j,
        point_i,
        point_j,
        stiffness: k,
        damping: c,
        free_length: l0,
    }
}

fn dopri<S: OdeSystem>(
    system: &S,
    state: &[f64],
    end: f64,
    tol: f64,
    grid: Option<OutputGrid>,
) -> Dopri5 {
    Dopri5::new(
        system,
        0.0,
        state,
        end,
        Dopri5Settings::new(Tolerances::uniform(system.dimension(), tol, tol)),
        grid,
    )
    .unwrap()
}

/// Runs to the end, collecting (t, state) at the grid.
fn run<S: OdeSystem>(integrator: &mut Dopri5, system: &mut S) -> Vec<(f64, Vec<f64>)> {
    let mut samples = Vec::new();
    loop {
        let mut sink = |_: &mut S, t: f64, y: &[f64]| {
            samples.push((t, y.to_vec()));
            ControlFlow::Continue(())
        };
        match integrator.advance(system, 10_000, &mut sink) {
            Ok(Progress::Finished { .. }) => return samples,
            Ok(_) => {}
            Err(error) => panic!("integration failed: {error}"),
        }
    }
}

fn relative_error(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn free_fall_follows_the_parabola() {
    // z = z0 + vz t − g t²/2, x = x0 + vx t (Meriam & Kraige §2/3).
    let mut model = single_body(
        10.0,
        Vector3::new(1.0, 2.0, 3.0),
        Vector3::new(0.0, 0.0, 100.0),
    );
    model.bodies[0].velocity = Vector3::new(3.0, 0.0, 5.0);
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let state = system.initial_state();
    let mut integrator = dopri(
        &system,
        &state,
        2.0,
        1e-10,
        Some(OutputGrid::with_frequency(0.0, 10.0)),
    );
    for (t, y) in run(&mut integrator, &mut system) {
        let body = BodyState::read(&y, 0);
        let z = 100.0 + 5.0 * t - 0.5 * G * t * t;
        assert!(
            (body.position.z - z).abs() < 1e-9,
            "t = {t}: z = {} expected {z}",
            body.position.z
        );
        assert!(
            (body.position.x - 3.0 * t).abs() < 1e-9,
            "t = {t}: x = {}",
            body.position.x
        );
        assert!((body.velocity.z - (5.0 - G * t)).abs() < 1e-9);
    }
}

#[test]
fn hanging_spring_damper_oscillates_at_the_damped_natural_frequency() {
    // m z̈ + c ż + k z = 0 about the static position L0 + mg/k below the anchor:
    // z = A e^{−ζωn t} (cos ωd t + ζ/√(1−ζ²) sin ωd t), ωn = √(k/m), ζ = c / (2√(km)),
    // ωd = ωn √(1−ζ²) (Meriam & Kraige §8/2).
    let (m, k, c, l0) = (100.0, 4.0e4, 200.0, 1.0);
    let anchor = Vector3::new(0.0, 0.0, 3.0);
    let static_z = anchor.z - l0 - m * G / k;
    let amplitude = 0.02;
    let mut model = single_body(
        m,
        Vector3::new(1.0, 1.0, 1.0),
        Vector3::new(0.0, 0.0, static_z + amplitude),
    );
    model.spring_dampers.push(spring(
        Anchor::Ground,
        anchor,
        Anchor::Body(0),
        Vector3::zeros(),
        k,
        c,
        l0,
    ));
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let state = system.initial_state();
    let mut integrator = dopri(
        &system,
        &state,
        3.0,
        1e-10,
        Some(OutputGrid::with_frequency(0.0, 200.0)),
    );
    let omega_n = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
    let mut worst: f64 = 0.0;
    for (t, y) in run(&mut integrator, &mut system) {
        let exact = amplitude
            * libm::exp(-zeta * omega_n * t)
            * (libm::cos(omega_d * t) + zeta / (1.0 - zeta * zeta).sqrt() * libm::sin(omega_d * t));
        let z = BodyState::read(&y, 0).position.z - static_z;
        worst = worst.max((z - exact).abs());
    }
    assert!(
        worst < 1e-6 * amplitude,
        "worst deviation {worst:e} m from the analytic response (amplitude {amplitude} m)"
    );
}

#[test]
fn undamped_spring_pendulum_in_3d_conserves_energy() {
    // Conservative forces only: kinetic + gravitational + elastic energy is an invariant
    // (Goldstein §1.2). The spring acts at a point off the centre of mass, so translation and
    // rotation are coupled; the motion is fully three-dimensional.
    let mut model = single_body(
        50.0,
        Vector3::new(2.0, 3.0, 4.0),
        Vector3::new(0.3, -0.2, 0.5),
    );
    model.bodies[0].velocity = Vector3::new(0.0, 1.5, 0.4);
    model.bodies[0].angular_velocity = Vector3::new(0.5, -1.0, 2.0);
    model.spring_dampers.push(spring(
        Anchor::Ground,
        Vector3::new(0.0, 0.0, 2.0),
        Anchor::Body(0),
        Vector3::new(0.1, 0.05, 0.2),
        2.0e4,
        0.0,
        1.0,
    ));
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let state = system.initial_state();
    let energy = |system: &MultibodySystem<NoExternalForces>, y: &[f64]| {
        system.kinetic_energy(y) + system.potential_energy(y)
    };
    let e0 = energy(&system, &state);
    let mut drifts = Vec::new();
    for tol in [1e-7, 1e-10] {
        let mut integrator = dopri(
            &system,
            &state,
            5.0,
            tol,
            Some(OutputGrid::with_frequency(0.0, 50.0)),
        );
        let samples = run(&mut integrator, &mut system);
        let drift = samples
            .iter()
            .map(|(_, y)| relative_error(energy(&system, y), e0))
            .fold(0.0, f64::max);
        drifts.push(drift);
    }
    // The energy error follows the integrator's tolerance (error per unit step ∝ tol).
    assert!(
        drifts[1] < 1e-8,
        "relative energy drift {:e} at tolerance 1e-10 (E0 = {e0} J)",
        drifts[1]
    );
    assert!(
        drifts[1] < drifts[0] * 1e-1,
        "tighter tolerance must conserve better: {drifts:?}"
    );
}

#[test]
fn torque_free_asymmetric_body_conserves_momentum_energy_and_quaternion_norm() {
    // Euler's equations without moments (Goldstein §5.5): angular momentum (global) and
    // rotational energy are invariants. Spin near the intermediate axis tumbles (the
    // Dzhanibekov flip), so the orientation changes a lot; the inertia tensor is non-diagonal
    // in body axes to exercise the full-tensor equations.
    let principal = Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.5));
    let tilt = quaternion_from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5))
        .to_rotation_matrix()
        .into_inner();
    let inertia = tilt * principal * tilt.transpose();
    let mut model = single_body(5.0, Vector3::new(1.0, 1.0, 1.0), Vector3::zeros());
    model.bodies[0].inertia = inertia;
    model.gravity = 0.0;
    model.bodies[0].angular_velocity = tilt * Vector3::new(0.05, 4.0, 0.02);
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let state = system.initial_state();
    let h0 = system.angular_momentum(&state);
    let e0 = system.kinetic_energy(&state);
    let mut integrator = dopri(
        &system,
        &state,
        20.0,
        1e-10,
        Some(OutputGrid::with_frequency(0.0, 20.0)),
    );
    let samples = run(&mut integrator, &mut system);
    let mut max_momentum: f64 = 0.0;
    let mut max_energy: f64 = 0.0;
    let mut max_norm: f64 = 0.0;
    let mut min_axis_component: f64 = 1.0;
    for (_, y) in &samples {
        max_momentum = max_momentum.max((system.angular_momentum(y) - h0).norm() / h0.norm());
        max_energy = max_energy.max(relative_error(system.kinetic_energy(y), e0));
        let p = &y[3..7];
        max_norm = max_norm
            .max(((p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]).sqrt() - 1.0).abs());
        // The body's intermediate axis in global axes vs. its start: it flips.
        let axis = BodyState::read(y, 0).rotation * tilt * Vector3::y();
        min_axis_component = min_axis_component.min(axis.dot(&(tilt * Vector3::y())));
    }
    assert!(
        min_axis_component < -0.9,
        "the intermediate axis should flip (min cos {min_axis_component})"
    );
    assert!(
        max_momentum < 1e-8,
        "angular momentum relative error {max_momentum:e}"
    );
    assert!(
        max_energy < 1e-8,
        "rotational energy relative error {max_energy:e}"
    );
    assert!(max_norm < 1e-9, "quaternion norm error {max_norm:e}");
}

/// Applies a constant moment about the body's own η axis (a drive torque on the axle).
struct AxleTorque {
    torque: f64,
}
impl ExternalForces for AxleTorque {
    type Error = Infallible;
    fn add_loads(
        &mut self,
        _t: f64,
        bodies: &[BodyState],
        loads: &mut [BodyLoad],
    ) -> Result<(), Infallible> {
        let axle = bodies[0].rotation * Vector3::y();
        loads[0].add_moment(&(axle * self.torque));
        Ok(())
    }
}

fn wheelset_model(spin: f64) -> VehicleModel {
    // Table 1 wheelset: 1000 kg, 1000 / 100 / 1000 kg·m², spin about η.
    let mut model = single_body(
        1000.0,
        Vector3::new(1000.0, 100.0, 1000.0),
        Vector3::new(0.0, 0.0, 0.45),
    );
    model.gravity = 0.0;
    model.bodies[0].velocity = Vector3::new(36.0, 0.0, 0.0);
    model.bodies[0].angular_velocity = Vector3::new(0.0, spin, 0.0);
    model
}

#[test]
fn wheelset_under_axle_torque_gains_spin_as_torque_over_inertia() {
    // I ω̇ = τ about a principal axis (Meriam & Kraige §6/4): ω(t) = ω0 + τ t / I and the
    // spin angle β(t) = ω0 t + τ t² / (2I).
    let (spin0, torque, inertia) = (80.0, 500.0, 100.0);
    let mut system = MultibodySystem::new(wheelset_model(spin0), AxleTorque { torque }).unwrap();
    let state = system.initial_state();
    let mut integrator = dopri(
        &system,
        &state,
        1.0,
        1e-10,
        Some(OutputGrid::with_frequency(0.0, 200.0)),
    );
    let mut worst_rate: f64 = 0.0;
    let mut worst_angle: f64 = 0.0;
    for (t, y) in run(&mut integrator, &mut system) {
        let body = BodyState::read(&y, 0);
        worst_rate =
            worst_rate.max((body.angular_velocity.y - (spin0 + torque / inertia * t)).abs());
        let (_, _, pitch) = yaw_roll_pitch(&body.rotation);
        let exact = spin0 * t + 0.5 * torque / inertia * t * t;
        let wrapped = libm::remainder(pitch - exact, 2.0 * std::f64::consts::PI);
        worst_angle = worst_angle.max(wrapped.abs());
    }
    assert!(worst_rate < 1e-9, "spin rate error {worst_rate:e} rad/s");
    assert!(worst_angle < 1e-7, "spin angle error {worst_angle:e} rad");
}

#[test]
fn wheelset_spin_at_80_rad_per_s_stays_accurate() {
    // Free spin at 80 rad/s (36 m/s on r = 0.45 m) for 2 s = 25 revolutions: the quaternion
    // must reproduce the rotation angle 160 rad to well below a micro-radian at the tolerance
    // used for the vehicle, with steps of a few milliseconds (≈ 0.2 rad per step).
    let spin = 80.0;
    let mut system = MultibodySystem::new(wheelset_model(spin), NoExternalForces).unwrap();
    let state = system.initial_state();
    let mut integrator = dopri(&system, &state, 2.0, 1e-8, None);
    run(&mut integrator, &mut system);
    let body = BodyState::read(integrator.state(), 0);
    let exact = quaternion_from_rotation_vector(&Vector3::new(0.0, spin * 2.0, 0.0));
    let angle_error = body.orientation.angle_to(&exact);
    let steps = integrator.stats().steps;
    let p = &integrator.state()[3..7];
    let norm_error = ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]).sqrt() - 1.0).abs();
    assert!(
        angle_error < 1e-6,
        "orientation error {angle_error:e} rad after 160 rad of spin ({steps} steps)"
    );
    assert!(steps < 2000, "{steps} steps for 2 s of free spin");
    assert!(norm_error < 1e-7, "quaternion norm error {norm_error:e}");
}

#[test]
fn point_to_point_spring_force_is_k_times_elongation_along_the_line() {
    // Table 2 element: tension k (L − L0) + c L̇ along P_i → P_j.
    let (k, c, l0) = (1.0e6, 1.0e4, 0.2);
    let mut model = VehicleModel {
        bodies: vec![
            RigidBody::at_rest(
                "a",
                100.0,
                Vector3::new(1.0, 1.0, 1.0),
                Vector3::new(0.0, 0.0, 1.0),
            ),
            RigidBody::at_rest(
                "b",
                200.0,
                Vector3::new(2.0, 2.0, 2.0),
                Vector3::new(0.3, 0.4, 1.2),
            ),
        ],
        spring_dampers: vec![],
        wheelsets: vec![],
        measurement_points: vec![],
        gravity: 0.0,
    };
    let point_i = Vector3::new(0.1, 0.0, 0.05);
    let point_j = Vector3::new(-0.05, 0.02, 0.0);
    model.spring_dampers.push(spring(
        Anchor::Body(0),
        point_i,
        Anchor::Body(1),
        point_j,
        k,
        c,
        l0,
    ));
    // Body b moves away from a along the line at 0.1 m/s, plus a perpendicular velocity.
    let p_i = model.bodies[0].position + point_i;
    let p_j = model.bodies[1].position + point_j;
    let direction = (p_j - p_i).normalize();
    let perpendicular = direction.cross(&Vector3::z()).normalize();
    model.bodies[1].velocity = direction * 0.1 + perpendicular * 0.3;
    let length = (p_j - p_i).norm();
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let state = system.initial_state();
    system.compute_loads(0.0, &state).unwrap();
    let expected_tension = k * (length - l0) + c * 0.1;
    let element = system.element_states()[0];
    assert!(
        relative_error(element.length, length) < 1e-14,
        "length {} vs {length}",
        element.length
    );
    assert!(
        relative_error(element.tension, expected_tension) < 1e-12,
        "tension {} N vs k(L−L0)+cL̇ = {expected_tension} N",
        element.tension
    );
    let loads = system.loads();
    let force_on_i = direction * expected_tension;
    assert!(
        (loads[0].force - force_on_i).norm() < 1e-9 * expected_tension,
        "force on i {:?} vs {:?}",
        loads[0].force,
        force_on_i
    );
    assert!(
        (loads[1].force + force_on_i).norm() < 1e-9 * expected_tension,
        "force on j {:?}",
        loads[1].force
    );
    // Moments about each centre of mass: arm × force.
    assert!((loads[0].moment - point_i.cross(&force_on_i)).norm() < 1e-9 * expected_tension);
    assert!((loads[1].moment + point_j.cross(&force_on_i)).norm() < 1e-9 * expected_tension);
}

/// Four vertical springs under a carbody-like body (k each, free length L0, nominal length
/// 0.5 m as the paper's secondary vertical elements).
fn body_on_four_springs(k: f64, l0: f64) -> VehicleModel {
    let mut model = single_body(
        20000.0,
        Vector3::new(20000.0, 200000.0, 200000.0),
        Vector3::new(7.0, 0.002, 1.5),
    );
    for (x, y) in [
        (5.0, 0.5275),
        (5.0, -0.5275),
        (-5.0, 0.5275),
        (-5.0, -0.5275),
    ] {
        let ground = Vector3::new(7.0 + x, 0.002 + y, 0.6);
        model.spring_dampers.push(spring(
            Anchor::Body(0),
            Vector3::new(x, y, -0.4),
            Anchor::Ground,
            ground,
            k,
            5.0e4,
            l0,
        ));
    }
    model
}

#[test]
fn static_equilibrium_on_springs_gives_mg_over_k_deflections() {
    // Four equal springs symmetric about the centre of mass each carry mg/4: deflection
    // from L0 is mg / (4k) (statics). Lateral, longitudinal and yaw meet no first-order
    // stiffness from vertical springs and are held.
    let (k, l0) = (200.0e3, 0.745);
    let mut system = MultibodySystem::new(body_on_four_springs(k, l0), NoExternalForces).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(1);
    selection.fix(0, 0).fix(0, 1).fix(0, 5);
    let weight = 20000.0 * G;
    let report = solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(weight),
    )
    .unwrap();
    system.compute_loads(0.0, &state).unwrap();
    let expected_deflection = weight / (4.0 * k);
    let mut vertical_sum = 0.0;
    for (index, element) in system.element_states().iter().enumerate() {
        let deflection = l0 - element.length;
        assert!(
            relative_error(deflection, expected_deflection) < 1e-9,
            "spring {index}: deflection {deflection} m, mg/4k = {expected_deflection} m"
        );
        vertical_sum += -element.tension; // compression pushes the body up
    }
    assert!(
        relative_error(vertical_sum, weight) < 1e-9,
        "spring forces {vertical_sum} N vs weight {weight} N"
    );
    assert!(report.iterations <= 5, "{report:?}");
}

#[test]
fn equilibrium_reports_an_unconstrained_degree_of_freedom() {
    // A second body attached to nothing: its weight meets no stiffness at all, and the
    // solver must name it instead of taking an undefined Newton step.
    let mut model = body_on_four_springs(200.0e3, 0.745);
    model.bodies.push(RigidBody::at_rest(
        "loose",
        10.0,
        Vector3::new(1.0, 1.0, 1.0),
        Vector3::new(0.0, 0.0, 3.0),
    ));
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(2);
    selection.fix(0, 0).fix(0, 1).fix(0, 5);
    let error = solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(2e5),
    )
    .unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(
            error,
            EquilibriumError::SingularJacobian {
                body: 1,
                dof: "x",
                ..
            }
        ),
        "{message}"
    );
    assert!(message.contains("hold it"), "{message}");
}

#[test]
fn an_equilibrium_of_50_000_loose_bodies_is_refused_before_its_jacobian_is_allocated() {
    // (3 · 50 000)² · 8 bytes = 180 GB with three free unknowns per body.
    let mut model = body_on_four_springs(200.0e3, 0.745);
    for index in 0..50_000 {
        model.bodies.push(RigidBody::at_rest(
            &format!("loose_{index}"),
            10.0,
            Vector3::new(1.0, 1.0, 1.0),
            Vector3::new(0.0, 0.0, 3.0),
        ));
    }
    let n = model.bodies.len();
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(n);
    for body in 0..n {
        selection.fix(body, 0).fix(body, 1).fix(body, 5);
    }
    let start = std::time::Instant::now();
    let error = solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(2e5),
    )
    .unwrap_err();
    assert!(start.elapsed().as_secs_f64() < 1.0);
    match error {
        EquilibriumError::TooManyUnknowns {
            unknowns,
            limit,
            jacobian_bytes,
        } => {
            assert_eq!(unknowns, 3 * n);
            assert_eq!(limit, MAX_EQUILIBRIUM_UNKNOWNS);
            assert!(jacobian_bytes > 1.8e11, "{jacobian_bytes}");
        }
        other => panic!("expected TooManyUnknowns, got {other}"),
    }
}

#[test]
fn equilibrium_reports_non_convergence() {
    let mut system =
        MultibodySystem::new(body_on_four_springs(200.0e3, 0.745), NoExternalForces).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(1);
    selection.fix(0, 0).fix(0, 1).fix(0, 5);
    let mut settings = EquilibriumSettings::for_weight(2e5);
    settings.max_iterations = 0;
    let error =
        solve_static_equilibrium(&mut system, 0.0, &mut state, &selection, &settings).unwrap_err();
    match error {
        EquilibriumError::NotConverged {
            iterations: 0,
            max_force_residual,
            ..
        } => {
            // Nominal length 0.5 m: 4 · 200 kN/m · 0.245 m = 196 kN against a weight of 196.2 kN.
            assert!(
                (max_force_residual - (20000.0 * G - 4.0 * 200e3 * 0.245)).abs() < 1e-6,
                "{max_force_residual}"
            );
        }
        other => panic!("expected NotConverged, got {other}"),
    }
}

fn accelerometer_model() -> VehicleModel {
    let mut model = single_body(
        1000.0,
        Vector3::new(100.0, 200.0, 300.0),
        Vector3::new(0.0, 0.0, 1.0),
    );
    model.measurement_points.push(MeasurementPoint {
        name: "centre".into(),
        body: 0,
        point: Vector3::zeros(),
    });
    model.measurement_points.push(MeasurementPoint {
        name: "front".into(),
        body: 0,
        point: Vector3::new(5.0, 0.0, 0.0),
    });
    model.measurement_points.push(MeasurementPoint {
        name: "side".into(),
        body: 0,
        point: Vector3::new(0.0, 0.8, -0.4),
    });
    model
}

/// Holds body 0 with the force and moment that cancel gravity and give the requested
/// acceleration of a steady circular motion about the vertical through `centre`
/// (m ω² toward the centre): a test fixture standing in for supports.
struct CircularSupport {
    centre: Vector3<f64>,
    yaw_rate: f64,
    mass: f64,
}
impl ExternalForces for CircularSupport {
    type Error = Infallible;
    fn add_loads(
        &mut self,
        _t: f64,
        bodies: &[BodyState],
        loads: &mut [BodyLoad],
    ) -> Result<(), Infallible> {
        let mut radial = bodies[0].position - self.centre;
        radial.z = 0.0;
        loads[0].force += -radial * self.mass * self.yaw_rate * self.yaw_rate
            + Vector3::new(0.0, 0.0, self.mass * G);
        Ok(())
    }
}

#[test]
fn accelerometer_at_rest_reads_plus_g_up_and_zero_laterally() {
    // A body at rest, held by supports: r̈ = 0, so an accelerometer reads −g = (0, 0, +9.81)
    // in body axes; the recording removes this 1 g from the vertical channel. Rolled by φ (a
    // canted track), the body's lateral axis reads g sin φ and its vertical g cos φ.
    for roll in [0.0, 5.0_f64.to_radians()] {
        let mut model = accelerometer_model();
        model.bodies[0].orientation =
            quaternion_from_rotation_vector(&Vector3::new(roll, 0.0, 0.0));
        let mut system = MultibodySystem::new(
            model,
            CircularSupport {
                centre: Vector3::zeros(),
                yaw_rate: 0.0,
                mass: 1000.0,
            },
        )
        .unwrap();
        let state = system.initial_state();
        let mut derivative = vec![0.0; state.len()];
        system.derivative(0.0, &state, &mut derivative).unwrap();
        let mut readings = [Vector3::zeros(); 3];
        system.measure(&state, &derivative, &mut readings);
        for (index, reading) in readings.iter().enumerate() {
            let expected = Vector3::new(0.0, G * libm::sin(roll), G * libm::cos(roll));
            assert!(
                (reading - expected).norm() < 1e-12,
                "point {index}, roll {roll}: reading {reading:?}, expected {expected:?}"
            );
        }
    }
}

#[test]
fn accelerometer_in_steady_circular_motion_reads_the_centripetal_acceleration() {
    // A body running on a circle of radius R at speed V with its axes tangent (yaw rate
    // ω = V/R): at the centre of mass the lateral (η, toward the centre) reading is V²/R;
    // at ξ = 5 m ahead it is also V²/R laterally with −ω²·5 m longitudinally (the point's
    // own centripetal acceleration, Meriam & Kraige §5/6); vertically g.
    let (radius, speed) = (1000.0, 36.88);
    let omega = speed / radius;
    let mut model = accelerometer_model();
    model.gravity = G;
    model.bodies[0].position = Vector3::new(0.0, -radius, 1.0);
    model.bodies[0].velocity = Vector3::new(speed, 0.0, 0.0);
    model.bodies[0].angular_velocity = Vector3::new(0.0, 0.0, omega);
    let centre = Vector3::new(0.0, 0.0, 1.0);
    let mut system = MultibodySystem::new(
        model,
        CircularSupport {
            centre,
            yaw_rate: omega,
            mass: 1000.0,
        },
    )
    .unwrap();
    let state = system.initial_state();
    // Integrate a quarter of the way round; the motion must stay steady.
    let mut integrator = dopri(
        &system,
        &state,
        20.0,
        1e-10,
        Some(OutputGrid::with_frequency(0.0, 1.0)),
    );
    let samples = run(&mut integrator, &mut system);
    let mut derivative = vec![0.0; state.len()];
    for (t, y) in samples {
        system.derivative(t, &y, &mut derivative).unwrap();
        let body = BodyState::read(&y, 0);
        let distance = ((body.position - centre).xy()).norm();
        assert!(
            relative_error(distance, radius) < 1e-9,
            "t = {t}: radius {distance}"
        );
        let centre_reading = system.accelerometer(&y, &derivative, 0).unwrap();
        let front_reading = system.accelerometer(&y, &derivative, 1).unwrap();
        let centripetal = speed * speed / radius;
        assert!(
            (centre_reading - Vector3::new(0.0, centripetal, G)).norm() < 1e-7,
            "t = {t}: {centre_reading:?}, V²/R = {centripetal}"
        );
        assert!(
            (front_reading - Vector3::new(-omega * omega * 5.0, centripetal, G)).norm() < 1e-7,
            "t = {t}: {front_reading:?}"
        );
    }
}

#[test]
fn relative_motion_recovers_pose_and_rates_in_a_moving_frame() {
    // A frame yawed and canted like a track frame in a curve, moving forward and turning;
    // a body with known relative offsets, angles and rates (built from the definitions of
    // frame.rs) must give them back.
    let frame_rotation = (quaternion_from_rotation_vector(&Vector3::new(0.0, 0.0, 0.7))
        * quaternion_from_rotation_vector(&Vector3::new(0.087, 0.0, 0.0)))
    .to_rotation_matrix()
    .into_inner();
    let frame = ReferenceFrame {
        origin: Vector3::new(100.0, 20.0, 0.1),
        rotation: frame_rotation,
        velocity: frame_rotation * Vector3::new(30.0, 0.0, 0.0),
        angular_velocity: frame_rotation * Vector3::new(0.0, 0.0, 0.03),
    };
    let (yaw, roll, pitch) = (0.004, -0.002, 2.5);
    let (yaw_rate, roll_rate, pitch_rate) = (0.05, -0.03, 66.0);
    let offset = Vector3::new(0.01, 0.003, 0.45);
    let offset_rate = Vector3::new(0.0, 0.02, -0.001);
    let relative = quaternion_from_yaw_roll_pitch(yaw, roll, pitch);
    let orientation = UnitQuaternion::from_matrix(&frame_rotation) * relative;
    let rz = quaternion_from_rotation_vector(&Vector3::new(0.0, 0.0, yaw));
    let rx = quaternion_from_rotation_vector(&Vector3::new(roll, 0.0, 0.0));
    let omega_relative = Vector3::z() * yaw_rate
        + rz * Vector3::x() * roll_rate
        + (rz * rx) * Vector3::y() * pitch_rate;
    let omega_global = frame_rotation * omega_relative + frame.angular_velocity;
    let position = frame.point_to_global(&offset);
    let velocity = frame.velocity
        + frame.angular_velocity.cross(&(position - frame.origin))
        + frame_rotation * offset_rate;
    let body = BodyState::new(
        position,
        orientation,
        velocity,
        orientation.inverse() * omega_global,
    );
    let motion = frame.relative_motion(&body);
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-9, "{what}: {a} vs {b}");
    close(motion.yaw, yaw, "yaw");
    close(motion.roll, roll, "roll");
    close(motion.pitch, pitch, "pitch");
    close(motion.yaw_rate, yaw_rate, "yaw rate");
    close(motion.roll_rate, roll_rate, "roll rate");
    close(motion.pitch_rate, pitch_rate, "pitch rate");
    for i in 0..3 {
        close(motion.position[i], offset[i], "position");
        close(motion.velocity[i], offset_rate[i], "velocity");
    }
    // Forces round-trip between frame and global axes.
    let force_local = Vector3::new(1.0, -2.0, 3.0);
    assert!(
        (frame.vector_to_local(&frame.vector_to_global(&force_local)) - force_local).norm() < 1e-12
    );
}

#[test]
fn rk4_and_dopri5_agree_on_the_spring_pendulum() {
    // Regression path: the fixed-step method reproduces the adaptive solution.
    let mut model = single_body(
        50.0,
        Vector3::new(2.0, 3.0, 4.0),
        Vector3::new(0.3, -0.2, 0.5),
    );
    model.bodies[0].angular_velocity = Vector3::new(0.5, -1.0, 2.0);
    model.spring_dampers.push(spring(
        Anchor::Ground,
        Vector3::new(0.0, 0.0, 2.0),
        Anchor::Body(0),
        Vector3::new(0.1, 0.05, 0.2),
        2.0e4,
        100.0,
        1.0,
    ));
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let state = system.initial_state();
    let mut adaptive = dopri(&system, &state, 1.0, 1e-11, None);
    run(&mut adaptive, &mut system);
    let mut fixed = Rk4::new(&system, 0.0, &state, 1.0, 1e-4, None).unwrap();
    while !matches!(
        fixed
            .advance(&mut system, 1000, &mut crate::integrate::NoOutput)
            .unwrap(),
        Progress::Finished { .. }
    ) {}
    let difference = (0..BODY_STATE_LEN)
        .map(|i| (adaptive.state()[i] - fixed.state()[i]).abs())
        .fold(0.0, f64::max);
    assert!(difference < 1e-8, "largest state difference {difference:e}");
}

#[test]
fn track_frame_moves_with_the_track_through_a_canted_transition() {
    // A body carried along by the track frame (fixed offset in it, at speed V along s) has no
    // relative motion; its global velocity from central differences of its global position
    // along s must equal what the frame's kinematics predict, which checks the signs of the
    // frame's angular velocity (curvature and cant rate) against the track module.
    use crate::track::{Centreline, Section};
    let centreline = Centreline::new(
        &[
            Section::Tangent { length: 50.0 },
            Section::Transition {
                length: 100.0,
                end_curvature: 1.0 / 500.0,
                end_cant: 5.0_f64.to_radians(),
            },
            Section::Curve {
                length: 100.0,
                curvature: 1.0 / 500.0,
                cant: 5.0_f64.to_radians(),
            },
        ],
        1,
    );
    let speed = 30.0;
    let offset = Vector3::new(0.0, 0.2, 0.45);
    let s = 100.0;
    let dt = 1e-4;
    let frame = ReferenceFrame::on_track(&centreline.at(s), speed);
    let ahead = ReferenceFrame::on_track(&centreline.at(s + speed * dt), speed);
    let behind = ReferenceFrame::on_track(&centreline.at(s - speed * dt), speed);
    let velocity = (ahead.point_to_global(&offset) - behind.point_to_global(&offset)) / (2.0 * dt);
    // Orientation carried with the frame: angular velocity from the rotation rate.
    let rotation_rate = (ahead.rotation - behind.rotation) / (2.0 * dt);
    let omega_skew = rotation_rate * frame.rotation.transpose();
    let omega = Vector3::new(omega_skew[(2, 1)], omega_skew[(0, 2)], omega_skew[(1, 0)]);
    assert!(
        (omega - frame.angular_velocity).norm() < 1e-7,
        "frame angular velocity {:?} vs finite differences {:?}",
        frame.angular_velocity,
        omega
    );
    let orientation = UnitQuaternion::from_matrix(&frame.rotation);
    let body = BodyState::new(
        frame.point_to_global(&offset),
        orientation,
        velocity,
        orientation.inverse() * omega,
    );
    let motion = frame.relative_motion(&body);
    assert!(
        motion.velocity.norm() < 1e-6,
        "relative velocity {:?}",
        motion.velocity
    );
    assert!(
        motion.angular_velocity.norm() < 1e-7,
        "relative angular velocity {:?}",
        motion.angular_velocity
    );
    assert!(
        (motion.position - offset).norm() < 1e-12
            && motion.roll.abs() < 1e-12
            && motion.yaw.abs() < 1e-12
    );
    // Positive cant raises the right rail: the frame's y axis (to the left) points downward.
    let cant = centreline.at(s).cant;
    assert!(
        cant > 0.0 && (frame.rotation[(2, 1)] + libm::sin(cant)).abs() < 1e-12,
        "cant {cant}, y-axis z component {}",
        frame.rotation[(2, 1)]
    );
    // Loads given in the frame come back to global axes.
    let load = frame.load_to_global(&Vector3::new(0.0, 0.0, 1.0), &Vector3::zeros());
    assert!((load.force - frame.rotation.column(2)).norm() < 1e-15);
}

#[test]
fn quaternion_stabilisation_holds_the_norm_over_a_whole_run() {
    // RK4 with a 5 ms step on an 80 rad/s spin for 54 s (the length of the 2000 m run): the
    // method's amplification factor on the rotation, |R(iθ)| ≈ 1 − θ⁶/144 with θ = ωh/2 = 0.2
    // (Hairer et al. §IV.2), shrinks |p| by ≈ 4.4e-7 per step: a drift that grows linearly,
    // 0.48 % over the run. The stabilisation term λ(1 − |p|²)p (λ = 10 1/s, time constant
    // 1/(2λ) = 0.05 s) stops the growth: the norm error settles at a constant offset, set by
    // the method's error per step. The kinematics uses p/|p| either way.
    let norm_error = |lambda: f64, end: f64| {
        let mut system = MultibodySystem::new(wheelset_model(80.0), NoExternalForces).unwrap();
        system.set_quaternion_stabilisation(lambda);
        let state = system.initial_state();
        let mut integrator = Rk4::new(&system, 0.0, &state, end, 0.005, None).unwrap();
        while !matches!(
            integrator
                .advance(&mut system, 100_000, &mut crate::integrate::NoOutput)
                .unwrap(),
            Progress::Finished { .. }
        ) {}
        let p = &integrator.state()[3..7];
        ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]).sqrt() - 1.0).abs()
    };
    let free_half = norm_error(0.0, 27.0);
    let free = norm_error(0.0, 54.0);
    let predicted = 10_800.0 * libm::pow(0.2, 6.0) / 144.0;
    assert!(
        relative_error(free, predicted) < 0.05,
        "unstabilised norm error {free:e}, predicted {predicted:e}"
    );
    assert!(
        relative_error(free / free_half, 2.0) < 0.01,
        "unstabilised drift grows linearly: {free_half:e} at 27 s, {free:e} at 54 s"
    );
    let lambda = super::system::QUATERNION_STABILISATION;
    let stabilised_half = norm_error(lambda, 27.0);
    let stabilised = norm_error(lambda, 54.0);
    assert!(
        stabilised < free / 100.0,
        "stabilised norm error {stabilised:e} vs unstabilised {free:e}"
    );
    assert!(
        relative_error(stabilised, stabilised_half) < 0.05,
        "stabilised error must not grow: {stabilised_half:e} at 27 s, {stabilised:e} at 54 s"
    );
}

#[test]
fn track_frame_agrees_with_the_track_module() {
    // One convention for the track frame across modules: the axes of
    // ReferenceFrame::on_track are the track module's tangent, lateral and normal, in the
    // transition and in the canted curve of the paper's scenario T1.
    let study = crate::study::scenario_study("T1").unwrap();
    let definition = study
        .track_definition(&|name: &str| Err(format!("no file {name}")))
        .unwrap();
    let track = crate::track::Track::build(&definition).unwrap();
    for s in [10.0, 120.0, 180.0, 260.0, 400.0] {
        let frame = ReferenceFrame::on_track(&track.at(s), 36.88);
        let reference = track.frame(s);
        for (column, axis) in [reference.tangent, reference.lateral, reference.normal]
            .iter()
            .enumerate()
        {
            let expected = Vector3::new(axis[0], axis[1], axis[2]);
            let difference = (frame.rotation.column(column) - expected).norm();
            assert!(
                difference < 1e-12,
                "s = {s} m, axis {column}: {:?} vs track {:?}",
                frame.rotation.column(column),
                expected
            );
        }
        let origin = Vector3::new(
            reference.origin[0],
            reference.origin[1],
            reference.origin[2],
        );
        assert!(
            (frame.origin - origin).norm() < 1e-9,
            "s = {s} m: origin {:?} vs {:?}",
            frame.origin,
            origin
        );
    }
}
