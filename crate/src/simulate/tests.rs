//! Tests of the run: static equilibrium (reference §8), Klingel's
//! kinematic wavelength (reference §8), quasi-static curving (paper eq. 5), tolerance
//! convergence, derailment as a result, impossible models refused. Tracks are a few tens of
//! metres so the debug build stays fast.

use crate::contact::cone_contact;
use super::*;
use crate::contact::conicity::{equivalent_conicity, RollMode};
use crate::track::{IrregularitySpec, Section, TrackDefinition};
use crate::vehicle::RigidBody;
use nalgebra::Vector3;

fn tangent_track(length: f64) -> Track {
    Track::build(&TrackDefinition {
        sections: vec![Section::Tangent { length }],
        repeats: 1,
        gauge: 1.435,
        rail_cant: libm::atan(1.0 / 40.0),
        irregularities: IrregularitySpec::None,
    })
    .expect("track")
}

fn free_wheelset(lateral: f64) -> VehicleModel {
    let mut body = RigidBody::at_rest(
        "w1",
        1000.0,
        Vector3::new(1000.0, 100.0, 1000.0),
        Vector3::new(5.0, lateral, 0.45),
    );
    body.name = "w1".into();
    VehicleModel {
        bodies: vec![body],
        spring_dampers: vec![],
        wheelsets: vec![0],
        measurement_points: vec![],
        gravity: 9.81,
    }
}

fn no_files(name: &str) -> Result<String, String> {
    Err(format!("no file {name}"))
}

use crate::study::{CurveDirection, SpeedReference, TrackSection};

const CANT_5_DEG: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// The paper's study on a short track: tangent, transition, curve R (cant 5°), at `nca`.
fn short_study(tangent: f64, transition: f64, curve: f64, radius: f64, nca: f64) -> Study {
    let mut study = crate::study::default_study();
    study.track.repeats = 1;
    study.track.sections = vec![
        TrackSection::Tangent { length: tangent },
        TrackSection::Transition {
            length: transition,
            end_curvature: 1.0 / radius,
            end_cant: CANT_5_DEG,
        },
        TrackSection::Curve {
            radius,
            length: curve,
            cant: CANT_5_DEG,
            direction: CurveDirection::Left,
        },
    ];
    study.run.speed_reference = SpeedReference::CurveSection { section: 2 };
    study.run.nca = nca;
    study
}

fn simulation(study: &Study, settings: &SimulationSettings) -> Simulation {
    let scenario = Scenario::build(study, None, &no_files).expect("scenario");
    Simulation::new(scenario, settings).expect("simulation")
}

/// Reference §8: the wheel loads sum to 30 000 kg × g = 294.3 kN; by symmetry each of the 8
/// wheels carries 1/8 (Table 1: each wheelset carries a quarter of the carbody, half a bogie
/// frame and itself). Table 2 springs preloaded by their free lengths: the secondary vertical
/// springs carry the carbody (196.2 kN / 4 = 49.05 kN each, deflection 0.245 m at 200 kN/m,
/// reference §8), the primary vertical springs carry carbody and bogie frames
/// (255.06 kN / 8 = 31.88 kN each, deflection 0.0638 m at 500 kN/m).
#[test]
fn static_equilibrium_carries_the_weight_through_table_2_springs() {
    let study = short_study(20.0, 10.0, 10.0, 1000.0, 0.5);
    let sim = simulation(&study, &SimulationSettings::default());
    let equilibrium = sim.equilibrium().expect("equilibrium found");
    let g = 9.81;
    let weight = 30_000.0 * g;
    let total: f64 = equilibrium.wheel_loads_n.iter().map(|w| w[0] + w[1]).sum();
    println!("equilibrium: {} iterations, wheel loads sum {total:.2} N (weight {weight:.2} N), loads {:?}", equilibrium.iterations, equilibrium.wheel_loads_n);
    assert!(
        (total / weight - 1.0).abs() < 1e-3,
        "sum of wheel loads {total} N, weight {weight} N"
    );
    for (k, wheels) in equilibrium.wheel_loads_n.iter().enumerate() {
        for q in wheels {
            assert!(
                (q / (weight / 8.0) - 1.0).abs() < 0.02,
                "W{} wheel load {q} N, share {} N",
                k + 1,
                weight / 8.0
            );
        }
    }
    let model = sim.system().model();
    for (index, element) in model.spring_dampers.iter().enumerate() {
        let (tension, length) = (
            equilibrium.element_tensions_n[index],
            equilibrium.element_lengths_m[index],
        );
        let expected_force = match element.group.as_str() {
            "ss_vert" => 20_000.0 * g / 4.0,
            "ps_vert" => 26_000.0 * g / 8.0,
            _ => continue,
        };
        let expected_length = element.free_length - expected_force / element.stiffness;
        println!("{}: compression {:.1} N (expected {expected_force:.1}), length {length:.5} m (expected {expected_length:.5})", element.name, -tension);
        assert!(
            (-tension / expected_force - 1.0).abs() < 0.02,
            "{}: compression {} N, expected {expected_force} N",
            element.name,
            -tension
        );
        assert!(
            (length - expected_length).abs() < 0.02 * (element.free_length - expected_length),
            "{}: length {length} m, expected {expected_length} m",
            element.name
        );
    }
}

/// Reference §8: a free wheelset with conical wheels oscillates with Klingel's wavelength
/// λ = 2π √(r0 e0 / γe). A 1:20 cone on 54E1 at 1:40 rail cant, released 3 mm off centre at
/// 5 m/s on tangent track; γe is the equivalent conicity at 3 mm with free roll (the
/// wheelset is free to roll here), r0 and e0 the rolling radius and the lateral position of
/// the contact of the centred wheelset, all from the contact geometry.
#[test]
fn free_conical_wheelset_follows_klingels_wavelength() {
    let contact = cone_contact();
    let gamma = equivalent_conicity(&contact, 0.003, RollMode::Free).expect("conicity");
    let centred = crate::contact::conicity::rolling_radius_point(&contact, 0.0, RollMode::Free)
        .expect("rest");
    let (r0, e0) = (centred.left.rolling_radius, centred.left.lateral);
    let expected = 2.0 * std::f64::consts::PI * (r0 * e0 / gamma).sqrt();
    let mut scenario = Scenario::from_parts(
        "free wheelset".into(),
        free_wheelset(0.0),
        contact,
        tangent_track(60.0),
        0.0,
        5.0,
        200.0,
        vec![None],
        vec![],
    )
    .expect("scenario");
    scenario.initial_lateral_offset = 0.003;
    let mut sim = Simulation::new(scenario, &SimulationSettings::default()).expect("simulation");
    sim.run_to_end(500);
    assert!(sim.derailment().is_none(), "{:?}", sim.derailment());
    let (s, _, _) = sim.sample_axes();
    let y = sim.channel("y_w1").expect("y_w1");
    // upward zero crossings, linearly interpolated
    let crossings: Vec<f64> = (1..y.len())
        .filter(|&k| y[k - 1] < 0.0 && y[k] >= 0.0)
        .map(|k| s[k - 1] + (s[k] - s[k - 1]) * (-y[k - 1]) / (y[k] - y[k - 1]))
        .collect();
    assert!(
        crossings.len() >= 3,
        "only {} upward zero crossings",
        crossings.len()
    );
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let amplitude = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!("Klingel: γe {gamma:.5}, r0 {r0:.5} m, e0 {e0:.5} m → λ {expected:.3} m; simulated {measured:.3} m over {} periods (error {:.2} %), amplitude {:.2} mm", crossings.len() - 1, (measured / expected - 1.0) * 100.0, amplitude * 1e3);
    assert!(
        (measured / expected - 1.0).abs() < 0.03,
        "wavelength {measured} m, Klingel {expected} m"
    );
}

/// Runs the paper's vehicle into the R = 1000 m, cant 5° curve at `nca` and returns, over the
/// last `window` metres of the curve, the mean carbody-front lateral accelerometer reading and
/// the mean carbody roll relative to the local track frame (sampled at every chunk of 10 steps).
fn curving_run(nca: f64, curve: f64, window: f64) -> (f64, f64, Simulation) {
    let study = short_study(20.0, 25.0, curve, 1000.0, nca);
    let mut sim = simulation(&study, &SimulationSettings::default());
    let end = sim.system().external().track().length();
    let mut rolls = Vec::new();
    while !sim.is_finished() {
        sim.advance(10);
        let Some(state) = sim.state() else { break };
        let body = crate::dynamics::BodyState::read(state, 0);
        let track = sim.system().external().track();
        let (s, point) =
            project_onto_centreline(track, body.position.x, body.position.y, body.position.x);
        if s > end - window {
            rolls.push(
                crate::dynamics::ReferenceFrame::on_track(&point, sim.speed())
                    .relative_motion(&body)
                    .roll,
            );
        }
    }
    assert!(sim.derailment().is_none(), "{:?}", sim.derailment());
    let (s, _, zone) = sim.sample_axes();
    let ay = sim.channel("ay_carbody_front").expect("channel");
    let in_window: Vec<usize> = (0..s.len())
        .filter(|&k| zone[k] == Zone::Curve && s[k] > end - window)
        .collect();
    let mean = in_window.iter().map(|&k| ay[k]).sum::<f64>() / in_window.len().max(1) as f64;
    let roll = rolls.iter().sum::<f64>() / rolls.len().max(1) as f64;
    (mean, roll, sim)
}

fn rms(values: &[f64]) -> f64 {
    (values.iter().map(|v| v * v).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

/// The channel whose rms changes most (relative) between two runs of one case, and that change;
/// both rms printed for every channel. Channels whose rms stays below `noise_floor` in both runs
/// (SI units) are printed, not compared.
fn largest_rms_change(coarse: &Simulation, fine: &Simulation, noise_floor: f64) -> (String, f64) {
    let mut worst = (String::new(), 0.0f64);
    for name in coarse.channel_names() {
        let a = coarse.channel(name).expect("channel");
        let b = fine.channel(name).expect("channel");
        let n = a.len().min(b.len());
        let (ra, rb) = (rms(&a[..n]), rms(&b[..n]));
        let change = (ra - rb).abs() / rb.max(1e-300);
        println!("{name}: rms {ra:.6e} vs {rb:.6e} (change {:.4} %)", change * 100.0);
        if ra.max(rb) < noise_floor {
            continue;
        }
        if change > worst.1 {
            worst = (name.clone(), change);
        }
    }
    println!("steps {} vs {} (speed {:.2} m/s)", coarse.summary().steps, fine.summary().steps, coarse.speed());
    worst
}

/// Paper eq. (5): at NCA = 0 (balance speed 29.30 m/s) the carbody's quasi-static lateral
/// acceleration is near zero; at NCA = 0.5 (36.88 m/s) it is the NCA plus the carbody's roll
/// contribution g·φ: the carbody rolls outward on its suspension (the paper's secondary
/// springs are only ±0.53 m apart under a centre of gravity 0.65 m above the lateral springs,
/// so its roll is soft and slowly damped — the transition excites a 0.25 Hz lateral/roll
/// mode), and its floor accelerometer also reads the component g sin φ of gravity. Averages
/// over the last 100 m of a 200 m curve, accelerometer and roll over the same stretch.
#[test]
fn quasi_static_curving_gives_nca_plus_carbody_roll() {
    let (balanced, balanced_roll, sim) = curving_run(0.0, 200.0, 100.0);
    println!("NCA 0: V {:.2} m/s, quasi-static ÿ* front {balanced:.4} m/s², carbody roll {:.3} mrad (g·φ = {:.4} m/s²)", sim.speed(), balanced_roll * 1e3, 9.81 * balanced_roll);
    assert!(
        (sim.speed() - 29.30).abs() < 0.01,
        "balance speed {}",
        sim.speed()
    );
    assert!(
        balanced.abs() < 0.05,
        "quasi-static lateral acceleration at NCA 0: {balanced} m/s²"
    );
    let (deficient, roll, sim) = curving_run(0.5, 200.0, 100.0);
    let roll_contribution = 9.81 * roll;
    println!("NCA 0.5: V {:.2} m/s, quasi-static ÿ* front {deficient:.4} m/s² = NCA 0.5 + roll contribution {roll_contribution:.4} m/s² (carbody roll {:.3} mrad) + residual {:.4}", sim.speed(), roll * 1e3, deficient - 0.5 - roll_contribution);
    assert!((sim.speed() - 36.88).abs() < 0.01, "speed {}", sim.speed());
    assert!(
        roll > 0.0,
        "the carbody rolls outward in a left curve (positive roll lifts the left side): {roll}"
    );
    assert!(
        (deficient - (0.5 + roll_contribution)).abs() < 0.05,
        "ÿ* {deficient} m/s², NCA + g·φ = {}",
        0.5 + roll_contribution
    );
}

/// The tolerances of [`SimulationSettings::default`] are converged: halving them changes the
/// rms of every recorded channel by less than 1 %. The paper's vehicle at the NCA 0.5 speed
/// (36.88 m/s) on an 80 m tangent whose two rails carry the same vertical irregularity (two
/// harmonics, 2 mm at 12 m and 0.5 mm at 4.3 m wavelength, faded in after the 20 m settling
/// tangent), so the excitation is vertical and pitch-wise and the run stays symmetric. Lateral
/// channels stay at round-off level by symmetry (rms below 1e-6 in SI units: about 1e-12 m/s²,
/// 5e-9 N, 1e-15 m) and are
/// reported, not compared: the modelled vehicle is laterally unstable at these speeds (see
/// the note), so a lateral perturbation grows exponentially and two runs that differ by
/// round-off part ways — that is the model's physics, not an integration error.
#[test]
fn halving_the_tolerance_changes_channel_rms_by_less_than_one_percent() {
    let study = short_study(20.0, 25.0, 10.0, 1000.0, 0.5);
    let s: Vec<f64> = (0..=480).map(|i| i as f64 * 0.25).collect();
    let vertical: Vec<f64> = s
        .iter()
        .map(|&x| {
            2e-3 * libm::sin(2.0 * std::f64::consts::PI * x / 12.0)
                + 0.5e-3 * libm::sin(2.0 * std::f64::consts::PI * x / 4.3)
        })
        .collect();
    let zeros = vec![0.0; s.len()];
    let record = crate::track::MeasuredIrregularities {
        s: s.clone(),
        left_lateral: zeros.clone(),
        left_vertical: vertical.clone(),
        right_lateral: zeros,
        right_vertical: vertical,
    };
    let run = |factor: f64| {
        let mut settings = SimulationSettings::default();
        settings.tolerances = settings.tolerances.scaled(factor);
        let mut scenario = Scenario::build(&study, None, &no_files).expect("scenario");
        let definition = TrackDefinition {
            sections: vec![
                Section::Tangent { length: 20.0 },
                Section::Tangent { length: 60.0 },
            ],
            repeats: 1,
            gauge: 1.435,
            rail_cant: libm::atan(1.0 / 40.0),
            irregularities: IrregularitySpec::Measured {
                record: record.clone(),
                blend_length: 10.0,
            },
        };
        scenario.track = Track::build(&definition).expect("track");
        let mut sim = Simulation::new(scenario, &settings).expect("simulation");
        sim.run_to_end(1000);
        assert!(sim.derailment().is_none(), "{:?}", sim.derailment());
        sim
    };
    let worst = largest_rms_change(&run(1.0), &run(0.5), 1e-6);
    assert!(
        worst.1 < 0.01,
        "channel {} changes its rms by {:.3} %",
        worst.0,
        worst.1 * 100.0
    );
}

/// The lateral dynamics converge too: halving the tolerances of
/// [`SimulationSettings::default`] changes the rms of every recorded channel by less than 1 %
/// on the paper's optimisation track (one T1 section: 50 m tangent, 25 m transition, 100 m of
/// R = 1000 m with 5° cant, 25 m transition, 50 m tangent, §4.2), where the curving drives the
/// lateral motion, the wheel forces and the transition kinks drive the vertical. The design is
/// one GLODS found for the default study (k_PS,long 1.855 MN/m, k_PS,lat 0.190 MN/m,
/// k_SS,lat 0.865 MN/m, NCA 0.05 m/s² → 30.14 m/s; f = 0.156, every CV within its limit), which
/// does not hunt: the paper's own
/// design does, and a limit cycle with flange impacts has no tolerance-converged time history
/// (module docs). Before the contact patch averages (`contact::geometry::PatchNodes`) the
/// jumps of S1002's tread contact put this case's wheelset yaw 23–35 % apart between tolerances.
#[test]
fn halving_the_tolerance_changes_lateral_channel_rms_by_less_than_one_percent() {
    let mut study = crate::study::scenario_study("T1").expect("T1");
    study.track.repeats = 1;
    let x = [1.855e6, 0.190e6, 0.865e6, 0.05];
    let run = |factor: f64| {
        let mut settings = SimulationSettings::default();
        settings.tolerances = settings.tolerances.scaled(factor);
        let scenario = Scenario::build(&study, Some(&x), &no_files).expect("scenario");
        let mut sim = Simulation::new(scenario, &settings).expect("simulation");
        sim.run_to_end(1000);
        assert!(sim.derailment().is_none(), "{:?}", sim.derailment());
        sim
    };
    let worst = largest_rms_change(&run(1.0), &run(0.5), 0.0);
    assert!(worst.1 < 0.01, "channel {} changes its rms by {:.3} %", worst.0, worst.1 * 100.0);
}

/// Eq. (18) needs a derailment as a result: the paper's vehicle at NCA 3 m/s² on an uncanted
/// R = 200 m curve (24.5 m/s) overturns on its soft secondary roll — the inner wheels unload —
/// and the run ends with `derailed`, the reason, the distance and the time, not a panic.
#[test]
fn overturning_run_ends_as_derailed_with_a_reason() {
    let mut study = short_study(20.0, 20.0, 60.0, 200.0, 3.0);
    study.track.sections[1] = TrackSection::Transition {
        length: 20.0,
        end_curvature: 1.0 / 200.0,
        end_cant: 0.0,
    };
    study.track.sections[2] = TrackSection::Curve {
        radius: 200.0,
        length: 60.0,
        cant: 0.0,
        direction: CurveDirection::Left,
    };
    // Without cant the NCA variable's lower bound 0 would give V = 0, which the study's
    // speed bound refuses; this run is at NCA 3 anyway.
    for variable in &mut study.design_variables {
        if variable.kind == crate::study::DesignVariableKind::Nca {
            variable.lower = Some(0.5);
        }
    }
    let mut sim = simulation(&study, &SimulationSettings::default());
    sim.run_to_end(500);
    let summary = sim.summary();
    let derailment = summary.derailment.clone().expect("the run derails");
    println!(
        "derailed at s = {:.2} m, t = {:.3} s: {}",
        derailment.distance_m, derailment.time_s, derailment.message
    );
    assert!(summary.derailed && summary.finished);
    assert!(
        matches!(
            derailment.reason,
            DerailmentReason::WheelUnloaded { .. } | DerailmentReason::FlangeClimbing { .. }
        ),
        "{:?}",
        derailment.reason
    );
    assert!(
        derailment.distance_m > 20.0 && derailment.time_s > 0.0,
        "{derailment:?}"
    );
    assert_eq!(sim.progress(), 1.0);
    let recording = sim.recording().expect("the recording up to the derailment");
    assert_eq!(recording.len(), summary.samples);
}

/// Impossible models are refused before the run with an error naming the field.
#[test]
fn impossible_models_are_refused_before_the_run() {
    let mut study = short_study(20.0, 10.0, 10.0, 1000.0, 0.5);
    study.vehicle.bodies[2].mass = 0.0;
    let error = Scenario::build(&study, None, &no_files)
        .expect_err("zero mass")
        .to_string();
    println!("zero mass: {error}");
    assert!(error.contains("vehicle.bodies[2].mass"), "{error}");

    let mut study = short_study(20.0, 10.0, 10.0, 1000.0, 0.5);
    study.vehicle.spring_dampers[5].body_j = "w9".into();
    let error = Scenario::build(&study, None, &no_files)
        .expect_err("missing body")
        .to_string();
    println!("missing body: {error}");
    assert!(
        error.contains("spring_dampers[5].body_j") && error.contains("w9"),
        "{error}"
    );

    let study = short_study(20.0, 10.0, 10.0, 1000.0, 0.5);
    let error = Scenario::build(&study, Some(&[1e6, 1e6, 1e6]), &no_files)
        .expect_err("short x")
        .to_string();
    assert!(error.starts_with("x: 3 values given"), "{error}");
    let error = Scenario::build(&study, Some(&[1e6, 5e6, 1e6, 0.5]), &no_files)
        .expect_err("x out of bounds")
        .to_string();
    assert!(
        error.starts_with("x[1]: ps_lat k = 5000000 is outside its bounds"),
        "{error}"
    );

    let mut study = short_study(5.0, 10.0, 10.0, 1000.0, 0.5);
    study.homologation.exclude_settling_tangent = true;
    let error = Scenario::build(&study, None, &no_files)
        .expect_err("tangent too short")
        .to_string();
    assert!(error.starts_with("track.sections[0]:"), "{error}");
}

/// Table 6 semantics: a suspension design variable sets k of every element of its group, the
/// NCA variable the run's NCA (and so the speed, eq. 6).
#[test]
fn design_point_sets_every_element_of_the_group_and_the_speed() {
    let study = short_study(20.0, 10.0, 10.0, 1000.0, 0.5);
    let applied =
        apply_design_point(&study, &[1.893e6, 0.325e6, 1.163e6, 0.625]).expect("Table 8 optimum");
    for element in &applied.vehicle.spring_dampers {
        let expected = match element.group.as_str() {
            "ps_long" => 1.893e6,
            "ps_lat" => 0.325e6,
            "ss_lat" => 1.163e6,
            _ => continue,
        };
        assert_eq!(element.k, expected, "{}", element.name);
    }
    let scenario = Scenario::build(&study, Some(&[1.893e6, 0.325e6, 1.163e6, 0.625]), &no_files)
        .expect("scenario");
    // paper Table 8: NCA 0.625 → 38.54 m/s
    assert!(
        (scenario.speed - 38.54).abs() < 0.01,
        "speed {}",
        scenario.speed
    );
    assert_eq!(current_design_point(&study), vec![1e6, 1e6, 1e6, 0.5]);
}

/// Irregularities are geometry, not velocities of steel (contact module docs): a free conical
/// wheelset (1:20 on 54E1 at 1:40) at 10 m/s runs onto a long sinusoidal alignment of both
/// rails — wavelength 200 m, amplitude 10 mm, blended in over 40 m after a 20 m tangent. The
/// wavelength is twelve times Klingel's (16.5 m), so the wheelset follows kinematically: it
/// rides the rails' centreline heading along them (yaw = the alignment slope), steered by the
/// rolling-radius difference, with almost no creep force. Over one wavelength after the
/// blend: the yaw fitted to the slope within 5 %, the lateral offset from the rails within
/// 5 % of the amplitude, and the lateral creep forces below 2 % of what the same lateral
/// velocity V·α without yaw gives (the contact evaluated at each sample with the yaw zeroed).
/// Before the creepages were taken from material velocities, the rails' lateral rate V·α was
/// subtracted as if the steel moved: the wheelset slid along with the rails without yawing.
#[test]
fn conical_wheelset_follows_a_long_alignment_heading_along_the_rails() {
    use crate::contact::WheelsetState;
    use crate::track::MeasuredIrregularities;
    let (amplitude, wavelength, speed) = (0.010, 200.0, 10.0);
    let k = 2.0 * std::f64::consts::PI / wavelength;
    let s: Vec<f64> = (0..=800).map(|i| i as f64 * 0.5).collect();
    let alignment: Vec<f64> = s.iter().map(|s| amplitude * libm::sin(k * s)).collect();
    let record = MeasuredIrregularities { s: s.clone(), left_lateral: alignment.clone(), left_vertical: vec![0.0; s.len()], right_lateral: alignment, right_vertical: vec![0.0; s.len()] };
    let track = Track::build(&TrackDefinition {
        sections: vec![Section::Tangent { length: 20.0 }, Section::Tangent { length: 320.0 }],
        repeats: 1,
        gauge: 1.435,
        rail_cant: libm::atan(1.0 / 40.0),
        irregularities: IrregularitySpec::Measured { record, blend_length: 40.0 },
    })
    .expect("track");
    let contact = cone_contact();
    let scenario = Scenario::from_parts("alignment".into(), free_wheelset(0.0), contact.clone(), track, 0.0, speed, 200.0, vec![None], vec![]).expect("scenario");
    let mut sim = Simulation::new(scenario, &SimulationSettings::default()).expect("simulation");
    let (mut distances, mut slopes, mut yaws, mut offsets, mut creep, mut sliding) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    while !sim.is_finished() {
        sim.advance(10);
        let link = &sim.system().external().links()[0];
        let Some(result) = &link.contact else { continue };
        if !(80.0..280.0).contains(&link.s) {
            continue;
        }
        let state = link.state;
        let lateral_creep = |c: &crate::contact::WheelsetContact| [c.left.tread, c.left.flange, c.right.tread, c.right.flange].iter().map(|p| p.creep_forces.lateral).sum::<f64>();
        let without_yaw = contact.evaluate(&WheelsetState { yaw: 0.0, yaw_rate: 0.0, ..state }, &mut crate::contact::WheelsetContactCache::default());
        distances.push(link.s);
        slopes.push(state.left_rail.lateral_slope);
        yaws.push(state.yaw);
        offsets.push(state.lateral - state.left_rail.lateral);
        creep.push(lateral_creep(result));
        sliding.push(lateral_creep(&without_yaw));
    }
    assert!(sim.derailment().is_none(), "{:?}", sim.derailment());
    assert!(distances.len() > 100, "{} samples", distances.len());
    // the response at the alignment's wavenumber: least squares on (sin ks, cos ks) over the
    // window of one wavelength (the free wheelset's own kinematic oscillation, 16.5 m, which
    // the blend excites and which grows slowly — a wheelset without suspension has no yaw
    // stiffness — is nearly orthogonal to it there and is reported separately)
    let harmonic = |values: &[f64]| {
        let (mut ss, mut sc, mut cc, mut vs, mut vc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (s, v) in distances.iter().zip(values) {
            let (sin, cos) = (libm::sin(k * s), libm::cos(k * s));
            (ss, sc, cc, vs, vc) = (ss + sin * sin, sc + sin * cos, cc + cos * cos, vs + v * sin, vc + v * cos);
        }
        let det = ss * cc - sc * sc;
        ((vs * cc - vc * sc) / det, (vc * ss - vs * sc) / det)
    };
    let slope = harmonic(&slopes);
    let yaw = harmonic(&yaws);
    let offset = harmonic(&offsets);
    let slope_amplitude = amplitude * k;
    let yaw_error = (yaw.0 - slope.0).hypot(yaw.1 - slope.1) / slope_amplitude;
    let offset_error = offset.0.hypot(offset.1) / amplitude;
    let free = rms(&offsets.iter().zip(&distances).map(|(y, s)| y - offset.0 * libm::sin(k * s) - offset.1 * libm::cos(k * s)).collect::<Vec<_>>());
    let (creep_rms, sliding_rms) = (rms(&creep), rms(&sliding));
    println!(
        "alignment: slope (sin, cos) ({:.3e}, {:.3e}), yaw ({:.3e}, {:.3e}): yaw − slope {:.2} % of the slope amplitude; lateral offset from the rails at the alignment's wavenumber {:.2} % of its amplitude, the free kinematic oscillation besides it {:.3} mm rms; lateral creep force rms {creep_rms:.1} N vs {sliding_rms:.1} N without yaw ({:.2} %)",
        slope.0, slope.1, yaw.0, yaw.1, yaw_error * 100.0, offset_error * 100.0, free * 1e3, creep_rms / sliding_rms * 100.0
    );
    assert!((slope.1 / slope_amplitude - 1.0).abs() < 1e-3 && slope.0.abs() < 1e-3 * slope_amplitude, "rail slope harmonic {slope:?}");
    assert!(yaw_error < 0.05, "yaw at the alignment's wavenumber {yaw:?}, slope {slope:?}");
    assert!(offset_error < 0.05, "lateral offset from the rails at the alignment's wavenumber {offset:?}");
    assert!(free < 0.1 * amplitude, "free kinematic oscillation {free} m rms");
    assert!(creep_rms < 0.02 * sliding_rms, "lateral creep force rms {creep_rms} N, {sliding_rms} N for the same lateral velocity without yaw");
}
