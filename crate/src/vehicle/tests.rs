//! The paper's vehicle (Tables 1 and 2) from the default study, and model validation.

use super::*;
use crate::dynamics::{
    solve_static_equilibrium, BodyLoad, BodyState, DofSelection, EquilibriumSettings,
    ExternalForces, MultibodySystem, NoExternalForces,
};
use crate::study::default_study;
use std::convert::Infallible;

/// The vehicle of the paper's default study.
fn vehicle() -> VehicleModel {
    vehicle_from_study(&default_study().vehicle).unwrap()
}

/// Body indices of the default study's vehicle.
mod body {
    pub const CARBODY: usize = 0;
    pub const FRONT_BOGIE: usize = 1;
    pub const WHEELSET_1: usize = 2;
    pub const WHEELSET_2: usize = 3;
    pub const REAR_BOGIE: usize = 4;
    pub const WHEELSET_3: usize = 5;
    pub const WHEELSET_4: usize = 6;
}

#[test]
fn default_study_body_order_is_table_1() {
    let model = vehicle();
    for (index, name) in [
        "carbody",
        "front_bogie",
        "w1",
        "w2",
        "rear_bogie",
        "w3",
        "w4",
    ]
    .iter()
    .enumerate()
    {
        assert_eq!(model.body_index(name), Some(index), "body {name}");
    }
    let names: Vec<&str> = model
        .measurement_points
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(
        names,
        ["bogie_w1", "bogie_w4", "carbody_front", "carbody_rear"]
    );
}

fn relative_error(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn paper_vehicle_has_the_tables_bodies_and_elements() {
    // §2.1: 7 bodies (Table 1), 24 primary and 12 secondary elements (Table 2 × symmetry).
    let model = vehicle();
    model.validate().unwrap();
    assert_eq!(model.bodies.len(), 7);
    assert!(
        (model.total_mass() - 30000.0).abs() < 1e-9,
        "total mass {}",
        model.total_mass()
    );
    assert_eq!(model.spring_dampers.len(), 36);
    for (group, count) in [
        ("ps_long", 8),
        ("ps_lat", 8),
        ("ps_vert", 8),
        ("ss_long", 4),
        ("ss_lat", 4),
        ("ss_vert", 4),
    ] {
        let found = model
            .spring_dampers
            .iter()
            .filter(|e| e.group == group)
            .count();
        assert_eq!(found, count, "group {group}");
    }
    assert_eq!(
        model.wheelsets,
        vec![
            body::WHEELSET_1,
            body::WHEELSET_2,
            body::WHEELSET_3,
            body::WHEELSET_4
        ]
    );
}

#[test]
fn paper_vehicle_elements_have_table_2_lengths_in_the_nominal_configuration() {
    // Longitudinal and lateral elements sit at their free length 0.200 m (primary ones
    // within the 5 mm height offset of P_i: √(0.2² + 0.005²) = 0.2000625 m); the vertical
    // ones are compressed: primary 0.364 − 0.295 = 0.069 m, secondary 0.745 − 0.5 = 0.245 m
    // (wheel-rail-data.md §8: 0.245 m × 200 kN/m ≈ a quarter of the carbody weight).
    let model = vehicle();
    for element in &model.spring_dampers {
        let length = (model.initial_point(element.body_j, &element.point_j)
            - model.initial_point(element.body_i, &element.point_i))
        .norm();
        let expected = match element.group.as_str() {
            "ps_long" | "ps_lat" => (0.2f64.powi(2) + 0.005f64.powi(2)).sqrt(),
            "ss_long" | "ss_lat" => 0.2,
            "ps_vert" => 0.295,
            "ss_vert" => 0.5,
            other => panic!("unexpected group {other}"),
        };
        assert!(
            (length - expected).abs() < 1e-12,
            "{}: length {length} m, expected {expected} m",
            element.name
        );
    }
    let carbody_weight = 20000.0 * STANDARD_GRAVITY;
    let secondary_preload = 4.0 * 200e3 * 0.245;
    // 196.0 kN of preload against 196.2 kN of weight: the carbody must settle by the
    // remaining 200 N / 800 kN/m = 0.25 mm (checked in the equilibrium test below).
    let settlement = (carbody_weight - secondary_preload) / (4.0 * 200e3);
    assert!((settlement - 0.00025).abs() < 1e-12, "secondary preload {secondary_preload} N vs carbody weight {carbody_weight} N: settlement {settlement} m");
}

#[test]
fn secondary_suspension_alone_holds_the_carbody_at_table_2_deflections() {
    // The vehicle assembled from the default study, no contact.
    // Test fixture: bogie frames and wheelsets held in their nominal place, carbody free in
    // all six degrees of freedom. Statics: the four secondary vertical springs carry the
    // carbody weight, each compressed by m g / (4 k) = 196.2 kN / 800 kN/m = 0.24525 m from
    // L0 = 0.745 m, so the carbody settles 0.25 mm below its Table 1 position.
    let model = vehicle();
    let mut system = MultibodySystem::new(model, NoExternalForces).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(7);
    for b in [
        body::FRONT_BOGIE,
        body::REAR_BOGIE,
        body::WHEELSET_1,
        body::WHEELSET_2,
        body::WHEELSET_3,
        body::WHEELSET_4,
    ] {
        selection.fix_body(b);
    }
    let weight = 20000.0 * STANDARD_GRAVITY;
    solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(30000.0 * STANDARD_GRAVITY),
    )
    .unwrap();
    system.compute_loads(0.0, &state).unwrap();
    let expected_deflection = weight / (4.0 * 200e3);
    let mut vertical_force_on_carbody = 0.0;
    for (element, element_state) in system
        .model()
        .spring_dampers
        .iter()
        .zip(system.element_states())
    {
        if element.body_i != Anchor::Body(body::CARBODY) {
            continue;
        }
        let carbody = BodyState::read(&state, body::CARBODY);
        let Anchor::Body(j) = element.body_j else {
            panic!("secondary elements join two bodies")
        };
        let p_i = carbody.point_position(&element.point_i);
        let p_j = BodyState::read(&state, j).point_position(&element.point_j);
        let direction = (p_j - p_i) / element_state.length;
        vertical_force_on_carbody += element_state.tension * direction.z;
        if element.group == "ss_vert" {
            let deflection = element.free_length - element_state.length;
            assert!(
                relative_error(deflection, expected_deflection) < 1e-6,
                "{}: deflection {deflection} m, m g/(4k) = {expected_deflection} m",
                element.name
            );
        }
    }
    assert!(
        relative_error(vertical_force_on_carbody, weight) < 1e-9,
        "secondary forces {vertical_force_on_carbody} N vs carbody weight {weight} N"
    );
    let settle = BodyState::read(&state, body::CARBODY).position.z - 1.5;
    assert!(
        (settle + 0.00025).abs() < 1e-6,
        "carbody settles {settle} m, expected −0.25 mm"
    );
}

/// Test fixture standing in for the rails: each axle end (wheelset frame (0, ±0.75, 0), over
/// the rails 1.5 m apart) is held by stiff linear springs to its nominal place, like a roller
/// rig's bearing support; acting on the axle line it exerts no moment about the spin axis,
/// which no force determines at rest. Records the vertical wheel loads.
struct RailStandIn {
    wheelsets: Vec<usize>,
    nominal: Vec<[Vector3<f64>; 2]>,
    wheel_loads: Vec<[f64; 2]>,
}

const WHEEL_POINTS: [Vector3<f64>; 2] =
    [Vector3::new(0.0, 0.75, 0.0), Vector3::new(0.0, -0.75, 0.0)];

impl RailStandIn {
    fn new(model: &VehicleModel) -> Self {
        let nominal = model
            .wheelsets
            .iter()
            .map(|&w| [0, 1].map(|side| model.initial_point(Anchor::Body(w), &WHEEL_POINTS[side])))
            .collect();
        Self {
            wheelsets: model.wheelsets.clone(),
            nominal,
            wheel_loads: vec![[0.0; 2]; model.wheelsets.len()],
        }
    }
}

impl ExternalForces for RailStandIn {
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
                let point = bodies[w].point_position(&WHEEL_POINTS[side]);
                let force = -(point - self.nominal[index][side]).component_mul(&stiffness);
                self.wheel_loads[index][side] = force.z;
                loads[w].add_force_at_point(&bodies[w], &force, &point);
            }
        }
        Ok(())
    }
}

#[test]
fn paper_vehicle_on_a_rail_stand_in_carries_its_weight_on_the_wheels() {
    // Whole-vehicle static equilibrium with a stand-in for the rails (test fixture, not the
    // contact model): the wheel loads sum to 30 000 kg × g = 294.3 kN (wheel-rail-data.md §8)
    // and, the vehicle being symmetric, each wheel carries an eighth. The primary vertical
    // springs carry carbody and bogie frames, 26 000 kg × g / 8 = 31.88 kN each, i.e. a
    // compression of 0.06377 m from L0 = 0.364 m (Table 2); the nearly horizontal primary
    // elements add less than 0.1 % to the vertical load path.
    let model = vehicle();
    let stand_in = RailStandIn::new(&model);
    let mut system = MultibodySystem::new(model, stand_in).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(7);
    for w in [
        body::WHEELSET_1,
        body::WHEELSET_2,
        body::WHEELSET_3,
        body::WHEELSET_4,
    ] {
        selection.fix(w, 4); // spin angle: no stiffness at rest
    }
    let weight = 30000.0 * STANDARD_GRAVITY;
    let report = solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(weight),
    )
    .unwrap();
    system.compute_loads(0.0, &state).unwrap();
    let loads = &system.external().wheel_loads;
    let total: f64 = loads.iter().flatten().sum();
    assert!(
        relative_error(total, weight) < 1e-9,
        "wheel loads {total} N vs weight {weight} N ({report:?})"
    );
    for (index, pair) in loads.iter().enumerate() {
        for load in pair {
            assert!(
                relative_error(*load, weight / 8.0) < 1e-6,
                "wheelset {index}: load {load} N, share {} N",
                weight / 8.0
            );
        }
    }
    let primary_load = 26000.0 * STANDARD_GRAVITY / 8.0;
    for (element, element_state) in system
        .model()
        .spring_dampers
        .iter()
        .zip(system.element_states())
    {
        if element.group == "ps_vert" {
            let deflection = element.free_length - element_state.length;
            assert!(
                relative_error(deflection, primary_load / 500e3) < 1e-3,
                "{}: deflection {deflection} m vs {} m",
                element.name,
                primary_load / 500e3
            );
        }
    }
}

#[test]
fn impossible_models_are_refused_with_the_field_named() {
    let mut model = vehicle();
    model.bodies[2].mass = 0.0;
    let error = model.validate().unwrap_err();
    assert_eq!(error.to_string(), "bodies[2].mass: must be > 0 (got 0)");

    let mut model = vehicle();
    model.spring_dampers[5].body_j = Anchor::Body(9);
    let error = model.validate().unwrap_err();
    assert_eq!(
        error.to_string(),
        "spring_dampers[5].body_j: body 9 does not exist (the model has 7 bodies)"
    );

    let mut model = vehicle();
    model.bodies[1].inertia[(1, 1)] = -5.0;
    let error = model.validate().unwrap_err();
    assert!(
        error.to_string().starts_with("bodies[1].inertia:"),
        "{error}"
    );

    let mut model = vehicle();
    model.spring_dampers[0].stiffness = -1.0;
    assert_eq!(
        model.validate().unwrap_err().to_string(),
        "spring_dampers[0].stiffness: must be >= 0 (got -1)"
    );

    let mut model = vehicle();
    model.spring_dampers[3].body_j = model.spring_dampers[3].body_i;
    assert!(model
        .validate()
        .unwrap_err()
        .to_string()
        .starts_with("spring_dampers[3].body_j: both ends"));

    let mut model = vehicle();
    model.measurement_points[0].body = 7;
    assert!(model
        .validate()
        .unwrap_err()
        .to_string()
        .starts_with("measurement_points[0].body: body 7"));

    // From the document: unknown names and bad values carry the document path.
    let mut study = default_study();
    study.vehicle.spring_dampers[3].body_i = "w9".into();
    let error = vehicle_from_study(&study.vehicle).unwrap_err();
    assert_eq!(
        error.to_string(),
        "vehicle.spring_dampers[3].body_i: no body named \"w9\""
    );
    let mut study = default_study();
    study.vehicle.bodies[2].mass = 0.0;
    let error = vehicle_from_study(&study.vehicle).unwrap_err();
    assert_eq!(
        error.to_string(),
        "vehicle.bodies[2].mass: must be > 0 (got 0)"
    );

    // The system refuses the same model before any evaluation.
    let mut model = vehicle();
    model.bodies[0].mass = f64::NAN;
    let error = MultibodySystem::new(model, NoExternalForces).unwrap_err();
    assert!(
        error.to_string().starts_with("bodies[0].mass: not finite"),
        "{error}"
    );
}

/// Integrates the vehicle on the rail stand-in for 1 s from `state` with the default state
/// tolerances times `scale`; returns (largest displacement of any centre of mass, largest
/// lateral reading, largest vertical reading minus g, stats).
fn release(
    system: &mut MultibodySystem<RailStandIn>,
    state: &[f64],
    scale: f64,
) -> (f64, f64, f64, crate::integrate::Stats) {
    use crate::dynamics::StateTolerances;
    use crate::integrate::{Dopri5, Dopri5Settings, Integrator, OdeSystem, OutputGrid, Progress};
    use std::ops::ControlFlow;
    let settings = Dopri5Settings::new(StateTolerances::default().scaled(scale).tolerances(7));
    let mut integrator = Dopri5::new(
        &*system,
        0.0,
        state,
        1.0,
        settings,
        Some(OutputGrid::with_frequency(0.0, 200.0)),
    )
    .unwrap();
    let mut derivative = vec![0.0; state.len()];
    let (mut drift, mut lateral, mut vertical): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut samples = 0;
    loop {
        let mut sink = |system: &mut MultibodySystem<RailStandIn>, t: f64, y: &[f64]| {
            samples += 1;
            for i in (0..y.len()).filter(|i| i % crate::dynamics::BODY_STATE_LEN < 3) {
                drift = drift.max((y[i] - state[i]).abs());
            }
            system.derivative(t, y, &mut derivative).unwrap();
            for point in 0..4 {
                let reading = system.accelerometer(y, &derivative, point).unwrap();
                lateral = lateral.max(reading.y.abs());
                vertical = vertical.max((reading.z - STANDARD_GRAVITY).abs());
            }
            ControlFlow::Continue(())
        };
        if let Progress::Finished { .. } = integrator.advance(system, 1000, &mut sink).unwrap() {
            break;
        }
    }
    assert_eq!(samples, 201, "200 Hz over 1 s");
    (drift, lateral, vertical, integrator.stats())
}

#[test]
fn paper_vehicle_released_at_equilibrium_stays_at_rest() {
    // Consistency of the static solve with the dynamics: released from the equilibrium, the
    // vehicle on the rail stand-in (test fixture) does not move, so no start-up transient
    // pollutes a recording; the accelerometers read +g vertically and 0 laterally (the
    // recording removes the 1 g). What remains is integration error, proportional to the
    // tolerance (Hairer et al. §II.4): the stiff wheelset-on-rail mode (1e9 N/m under 1000 kg,
    // 225 Hz) limits the explicit step by stability, so the error control meets the tolerance
    // at about the same number of steps whatever the tolerance.
    let model = vehicle();
    let stand_in = RailStandIn::new(&model);
    let mut system = MultibodySystem::new(model, stand_in).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(7);
    for w in [
        body::WHEELSET_1,
        body::WHEELSET_2,
        body::WHEELSET_3,
        body::WHEELSET_4,
    ] {
        selection.fix(w, 4);
    }
    let weight = 30000.0 * STANDARD_GRAVITY;
    solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(weight),
    )
    .unwrap();
    let (drift_default, _, vertical_default, stats_default) = release(&mut system, &state, 1.0);
    let (drift_tight, lateral_tight, vertical_tight, stats_tight) =
        release(&mut system, &state, 1e-3);
    let ratio = drift_default / drift_tight;
    assert!(
        (100.0..=10_000.0).contains(&ratio),
        "drift {drift_default:e} m at the default tolerance, {drift_tight:e} m at 1e-3 of it"
    );
    assert!(
        drift_tight < 1e-9,
        "largest displacement from equilibrium {drift_tight:e} m"
    );
    assert!(
        lateral_tight < 1e-9,
        "largest lateral reading {lateral_tight:e} m/s² (the vehicle is symmetric)"
    );
    assert!(vertical_tight < 1e-4, "largest vertical reading minus g {vertical_tight:e} m/s² (default tolerance: {vertical_default:e})");
    assert!(
        stats_tight.rhs_evaluations < 2 * stats_default.rhs_evaluations,
        "stability-limited: {stats_default:?} vs {stats_tight:?}"
    );
}

/// Test fixture for the canted-track check: every wheelset's frame is the track frame of a
/// tangent with cant φ at the wheelset's nominal x (right rail raised).
struct CantedTangent {
    cant: f64,
    x: Vec<f64>,
}
impl crate::dynamics::TrackFrames for CantedTangent {
    fn frame_for(&mut self, wheelset: usize, _body: &BodyState) -> crate::dynamics::ReferenceFrame {
        let point = crate::track::TrackPoint {
            s: self.x[wheelset],
            x: self.x[wheelset],
            y: 0.0,
            heading: 0.0,
            curvature: 0.0,
            curvature_rate: 0.0,
            cant: self.cant,
            cant_rate: 0.0,
            zone: crate::track::Zone::Tangent,
        };
        crate::dynamics::ReferenceFrame::on_track(&point, 0.0)
    }
}

/// Test fixture standing in for the contact model: linear springs in track-frame axes hold
/// each wheelset at its nominal place (0, 0.002, 0.45) in the frame, and its roll and yaw at
/// zero; records the track-frame forces.
struct FrameSprings {
    forces: Vec<Vector3<f64>>,
}
impl crate::dynamics::WheelsetContactModel for FrameSprings {
    type Error = Infallible;
    fn wheelset_load(
        &mut self,
        _time: f64,
        wheelset: usize,
        _frame: &crate::dynamics::ReferenceFrame,
        motion: &crate::dynamics::RelativeMotion,
        _body: &BodyState,
    ) -> Result<(Vector3<f64>, Vector3<f64>), Infallible> {
        let nominal = Vector3::new(0.0, 0.002, 0.45);
        let force = -(motion.position - nominal).component_mul(&Vector3::new(1e8, 1e8, 2e9));
        let moment = Vector3::new(-1e8 * motion.roll, 0.0, -1e8 * motion.yaw);
        self.forces[wheelset] = force;
        Ok((force, moment))
    }
}

/// The default study's vehicle at rest on a tangent with cant `cant` (rad), rails and contact
/// replaced by the fixtures above through the production adapter; returns the system and its
/// static equilibrium state.
fn canted_equilibrium(
    cant: f64,
) -> (
    MultibodySystem<crate::dynamics::WheelsetForces<CantedTangent, FrameSprings>>,
    Vec<f64>,
) {
    use crate::dynamics::state::quaternion_from_rotation_vector;
    use crate::dynamics::WheelsetForces;
    let mut model = vehicle();
    let tilt = quaternion_from_rotation_vector(&Vector3::new(-cant, 0.0, 0.0));
    for body in model.bodies.iter_mut() {
        body.position = tilt * body.position;
        body.orientation = tilt * body.orientation;
    }
    let x = model
        .wheelsets
        .iter()
        .map(|&w| model.bodies[w].position.x)
        .collect();
    let forces = WheelsetForces {
        wheelset_bodies: model.wheelsets.clone(),
        frames: CantedTangent { cant, x },
        contact: FrameSprings {
            forces: vec![Vector3::zeros(); 4],
        },
    };
    let mut system = MultibodySystem::new(model, forces).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(7);
    for w in [
        body::WHEELSET_1,
        body::WHEELSET_2,
        body::WHEELSET_3,
        body::WHEELSET_4,
    ] {
        selection.fix(w, 4); // spin: along the axle, which lies in the track plane
    }
    let weight = 30000.0 * STANDARD_GRAVITY;
    solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(weight),
    )
    .unwrap();
    (system, state)
}

#[test]
fn vehicle_at_rest_on_canted_track_loads_the_rails_with_the_weight_components() {
    // Statics on a plane tilted by the cant φ = 5° (paper Table 4; right rail raised): the
    // rails carry W cos φ normal to the track plane and W sin φ along it (towards the high
    // side), W = 294.3 kN; an accelerometer on the carbody at rest reads g rotated into its
    // axes, whose lateral part points to the high rail, and the carbody leans further to the
    // low side than the track (its suspension yields to the in-plane weight component).
    // Track-frame contact model and frames: test fixtures, through the production adapter
    // WheelsetForces.
    let cant = 5.0_f64.to_radians();
    let weight = 30000.0 * STANDARD_GRAVITY;
    let (mut system, state) = canted_equilibrium(cant);
    let mut derivative = vec![0.0; state.len()];
    crate::integrate::OdeSystem::derivative(&mut system, 0.0, &state, &mut derivative).unwrap();
    let forces = &system.external().contact.forces;
    let normal: f64 = forces.iter().map(|f| f.z).sum();
    let along: f64 = forces.iter().map(|f| f.y).sum();
    assert!(
        relative_error(normal, weight * libm::cos(cant)) < 1e-9,
        "normal {normal} N vs W cos φ = {} N",
        weight * libm::cos(cant)
    );
    assert!(
        relative_error(-along, weight * libm::sin(cant)) < 1e-9,
        "in-plane {along} N vs −W sin φ = {} N",
        -weight * libm::sin(cant)
    );
    let reading = system.accelerometer(&state, &derivative, 2).unwrap();
    let carbody = BodyState::read(&state, body::CARBODY);
    let (_, carbody_roll, _) = crate::dynamics::frame::yaw_roll_pitch(&carbody.rotation);
    assert!(
        carbody_roll < -cant,
        "carbody roll {carbody_roll} rad vs track −{cant} rad"
    );
    let expected = carbody.rotation.transpose() * Vector3::new(0.0, 0.0, STANDARD_GRAVITY);
    assert!(
        (reading - expected).norm() < 1e-9,
        "carbody_front reads {reading:?}, expected {expected:?}"
    );
    assert!(
        reading.y < -STANDARD_GRAVITY * libm::sin(cant),
        "lateral reading {} m/s² (−g sin φ = {})",
        reading.y,
        -STANDARD_GRAVITY * libm::sin(cant)
    );
    // The recorded channels: ay and az − g per Figure 8 point (CONTRACTS.md names).
    let names = system.accelerometer_channel_names();
    assert_eq!(
        names,
        [
            "ay_bogie_w1",
            "az_bogie_w1",
            "ay_bogie_w4",
            "az_bogie_w4",
            "ay_carbody_front",
            "az_carbody_front",
            "ay_carbody_rear",
            "az_carbody_rear"
        ]
    );
    let mut channels = [0.0; 8];
    system.accelerometer_channels(&state, &derivative, &mut channels);
    assert!(
        (channels[4] - reading.y).abs() < 1e-12
            && (channels[5] - (reading.z - STANDARD_GRAVITY)).abs() < 1e-12,
        "{channels:?}"
    );
}

#[test]
fn carbody_roll_coefficient_on_cant_is_linear_for_small_angles() {
    // EN 14363 flexibility coefficient: s = (carbody roll relative to the track) / (in-plane
    // acceleration / g). At rest on cant φ the in-plane component of gravity is g sin φ, so
    // s = φ_rel / sin φ; for small φ the statics is linear, so s is the same at 0.25° and 0.5°
    // (within 1 %). The value (measured 2.27 for Table 2's suspension on 2026-12-14; 1.82 at 5°) is what turns
    // NCA into the carbody's quasi-static lateral acceleration, ÿ* ≈ NCA (1 + s), at the
    // same rail-level stand-in stiffness (the contact's roll stiffness is of that order).
    let coefficient = |cant_deg: f64| {
        let cant = cant_deg.to_radians();
        let (_, state) = canted_equilibrium(cant);
        let carbody = BodyState::read(&state, body::CARBODY);
        let (_, roll, _) = crate::dynamics::frame::yaw_roll_pitch(&carbody.rotation);
        (-roll - cant) / libm::sin(cant)
    };
    let small = coefficient(0.25);
    let larger = coefficient(0.5);
    assert!(
        relative_error(small, larger) < 0.01,
        "s = {small} at 0.25°, {larger} at 0.5°"
    );
    assert!(
        small > 0.0,
        "the carbody leans to the low side: s = {small}"
    );
}
