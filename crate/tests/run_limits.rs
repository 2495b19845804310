#![cfg(not(target_arch = "wasm32"))]
//! Bounded work from small input: the study's size and cost bounds (`study::limits`) refuse
//! absurd lengths, counts and speeds at validation, at once and with the cost in the message;
//! the track builder refuses an absurd layout itself; and a run that the bounds let through
//! but that forces tiny steps, or outlasts its wall clock, ends as a result with the reason.

use std::time::Instant;

use railopt::simulate::{DerailmentReason, Scenario, Simulation, SimulationSettings};
use railopt::studies::simulated::SimulatedRun;
use railopt::studies::{CaseResult, RunCase};
use railopt::study::{self, default_study, BodyRole, DesignVariableKind, Study, TrackSection};
use railopt::track::{
    non_compensated_acceleration, IrregularitySpec, Section, Track, TrackDefinition, TrackError,
};

fn errors_of(study: &Study) -> (Vec<study::FieldError>, f64) {
    let start = Instant::now();
    let errors = study::validate(study);
    (errors, start.elapsed().as_secs_f64())
}

fn find<'a>(errors: &'a [study::FieldError], path: &str) -> &'a study::FieldError {
    errors
        .iter()
        .find(|e| e.path == path)
        .unwrap_or_else(|| panic!("no error at {path}: {errors:?}"))
}

#[test]
fn a_transition_of_1e308_m_is_refused_by_validation_at_once() {
    let mut study = default_study();
    let TrackSection::Transition { length, .. } = &mut study.track.sections[1] else {
        panic!("the paper's section 1 is a transition");
    };
    *length = 1e308;
    let (errors, seconds) = errors_of(&study);
    let error = find(&errors, "track.sections[1].length");
    assert!(error.message.contains("the limit is 1.00e5 m"), "{error}");
    assert!(error.message.contains("would simulate"), "{error}");
    assert!(seconds < 1.0, "validation took {seconds} s");
}

#[test]
fn the_track_builder_refuses_a_1e308_m_transition_instead_of_laying_out_its_knots() {
    let definition = TrackDefinition {
        sections: vec![
            Section::Tangent { length: 50.0 },
            Section::Transition {
                length: 1e308,
                end_curvature: 1e-3,
                end_cant: 0.0,
            },
        ],
        repeats: 1,
        gauge: 1.435,
        rail_cant: (1.0f64 / 40.0).atan(),
        irregularities: IrregularitySpec::None,
    };
    let start = Instant::now();
    let result = Track::build(&definition);
    assert!(start.elapsed().as_secs_f64() < 1.0);
    match result {
        Err(TrackError::TooLarge { what, count, limit }) => {
            assert!(what.contains("knots"), "{what}");
            assert!(count > limit || count.is_nan(), "{count} ≤ {limit}");
        }
        other => panic!("expected TooLarge, got {:?}", other.map(|t| t.length())),
    }
    // The paper's 25 m transition is far inside the bound.
    let mut fine = definition.clone();
    fine.sections[1] = Section::Transition {
        length: 25.0,
        end_curvature: 1e-3,
        end_cant: 0.0,
    };
    assert!(Track::build(&fine).is_ok());
}

#[test]
fn a_tangent_of_1e7_m_is_refused_with_the_simulated_time_and_recording_it_implies() {
    let mut study = default_study();
    study.track.repeats = 1;
    study.track.sections[0] = TrackSection::Tangent { length: 1e7 };
    let (errors, seconds) = errors_of(&study);
    let error = find(&errors, "track.sections[0].length");
    // 1e7 m at V(NCA 0) = 29.3 m/s (the NCA variable's lower bound) is 3.4e5 s simulated, 68
    // million samples of 39 columns (36 channels, s, t, zone): 21.3 GB.
    assert!(error.message.contains("would simulate 3.4"), "{error}");
    assert!(error.message.contains("e5 s at 29.3 m/s"), "{error}");
    assert!(error.message.contains("record 21.3 GB"), "{error}");
    assert!(seconds < 1.0, "validation took {seconds} s");
}

#[test]
fn a_track_of_many_repeats_beyond_100_km_is_refused_with_its_costs() {
    let mut study = default_study();
    study.track.repeats = 1000; // 250 km
    let (errors, _) = errors_of(&study);
    let error = find(&errors, "track");
    assert!(error.message.contains("2.50e5 m long"), "{error}");
    assert!(error.message.contains("record"), "{error}");
}

fn many_bodies(count: usize) -> Study {
    let mut study = default_study();
    let carbody = study.vehicle.bodies[0].clone();
    assert_eq!(carbody.role, BodyRole::Carbody);
    for index in 0..count {
        let mut body = carbody.clone();
        body.name = format!("loose_{index}");
        body.role = BodyRole::BogieFrame;
        study.vehicle.bodies.push(body);
    }
    study
}

#[test]
fn fifty_thousand_unconnected_bodies_are_refused_before_any_per_body_check() {
    let study = many_bodies(50_000);
    let (errors, seconds) = errors_of(&study);
    assert_eq!(errors.len(), 1, "only the count: {:?}", &errors[..errors.len().min(3)]);
    let error = find(&errors, "vehicle.bodies");
    assert!(error.message.contains("50007 entries; the limit is 64"), "{error}");
    assert!(error.message.contains("Jacobian would take 180 GB"), "{error}");
    assert!(seconds < 0.05, "validation took {seconds} s");
}

#[test]
fn a_20_000_body_study_text_is_refused_fast() {
    let text = study::to_json(&many_bodies(20_000));
    let start = Instant::now();
    let errors = study::check_study(&text);
    let seconds = start.elapsed().as_secs_f64();
    assert_eq!(errors.len(), 1, "{:?}", &errors[..errors.len().min(3)]);
    assert_eq!(errors[0].path, "vehicle.bodies");
    assert!(seconds < 5.0, "parse and check took {seconds} s");
}

/// The NCA that gives `speed` on the paper's reference curve (R = 1000 m, 5° cant).
fn nca_for_speed(study: &Study, speed: f64) -> f64 {
    let (radius, cant) = study.speed_reference_curve().expect("curve");
    non_compensated_acceleration(speed, radius, cant)
}

#[test]
fn an_nca_giving_0_31_m_per_s_is_refused_with_the_simulated_time_it_implies() {
    let mut study = default_study();
    study.run.nca = nca_for_speed(&study, 0.31);
    let (errors, _) = errors_of(&study);
    let error = find(&errors, "run.nca");
    assert!(error.message.contains("0.31 m/s; the lowest is 1 m/s"), "{error}");
    // 2000 m at 0.31 m/s.
    assert!(error.message.contains("would simulate 6452 s"), "{error}");
}

#[test]
fn an_nca_design_variable_reaching_down_to_0_31_m_per_s_is_refused_at_its_bound() {
    let mut study = default_study();
    let low = nca_for_speed(&study, 0.31);
    let index = study
        .design_variables
        .iter()
        .position(|v| v.kind == DesignVariableKind::Nca)
        .expect("nca variable");
    study.design_variables[index].lower = Some(low);
    let (errors, _) = errors_of(&study);
    let error = find(&errors, &format!("design_variables[{index}].lower"));
    assert!(error.message.contains("0.31 m/s"), "{error}");
}

#[test]
fn an_output_rate_that_would_record_gigabytes_is_refused_with_the_size() {
    let mut study = default_study();
    study.run.output_rate_hz = 100_000.0;
    let (errors, _) = errors_of(&study);
    let error = find(&errors, "run.output_rate_hz");
    assert!(error.message.contains("the limit is 500 MB of recording"), "{error}");
    assert!(error.message.contains(" GB"), "{error}");
}

#[test]
fn the_paper_study_and_its_scenarios_stay_inside_every_bound() {
    assert_eq!(study::validate(&default_study()), vec![]);
    for name in ["T1", "T2", "T3", "T4", "T5", "T6"] {
        let scenario = study::scenario_study(name).expect("scenario");
        assert_eq!(study::validate(&scenario), vec![], "{name}");
    }
    let cost = study::limits::run_cost(&default_study());
    assert!((cost.track_length_m - 2000.0).abs() < 1e-9);
    // NCA 0 … 1 on R = 1000 m: 29.3 … 40.1 m/s.
    assert!((cost.min_speed_mps - 29.30).abs() < 0.01, "{cost:?}");
}

/// The paper's study on one 250 m T1 section with a 1.5 kg carbody: the secondary suspension
/// then forces steps of a few microseconds (4.2e5 per simulated second).
fn light_carbody_study() -> Study {
    let mut study = default_study();
    study.track.repeats = 1;
    study.vehicle.bodies[0].mass = 1.5;
    study
}

#[test]
fn a_run_with_a_1_5_kg_carbody_ends_on_its_step_budget_within_seconds() {
    let study = light_carbody_study();
    let start = Instant::now();
    let scenario = Scenario::build(&study, None, &|_| Err("no files".into())).expect("scenario");
    let mut simulation =
        Simulation::new(scenario, &SimulationSettings::default()).expect("simulation");
    simulation.run_to_end(2000);
    let seconds = start.elapsed().as_secs_f64();
    let derailment = simulation.derailment().expect("ended early");
    match &derailment.reason {
        DerailmentReason::StepBudget { steps, budget, .. } => {
            assert!(steps > budget);
            assert!(*steps < 5_000, "{steps} steps");
        }
        other => panic!("expected the step budget, got {other:?}"),
    }
    assert!(derailment.message.contains("step budget exhausted"), "{}", derailment.message);
    assert!(derailment.time_s < 0.05, "t = {} s", derailment.time_s);
    assert!(seconds < 20.0, "the run took {seconds} s");
    let summary = simulation.summary();
    assert!(summary.finished && summary.derailed);
}

#[test]
fn an_evaluation_whose_run_exhausts_its_budget_is_a_failed_case_naming_the_budget() {
    let read = |_: &str| Err::<String, String>("no files".into());
    let runner = SimulatedRun::new(&read);
    let outcome = runner.run(&light_carbody_study()).expect("the run is a result");
    match outcome.result {
        CaseResult::Derailed(d) => {
            assert!(d.reason.contains("step budget exhausted"), "{}", d.reason);
            assert!(d.time_s.is_finite() && d.distance_m.is_finite());
        }
        CaseResult::Completed(_) => panic!("the light carbody run completed"),
    }
    assert!(outcome.cost.steps < 5_000);
}

#[test]
fn a_run_past_its_wall_clock_budget_ends_with_that_reason() {
    let mut study = default_study();
    study.track.repeats = 1;
    let scenario = Scenario::build(&study, None, &|_| Err("no files".into())).expect("scenario");
    let settings = SimulationSettings {
        max_wall_seconds: 0.0,
        ..SimulationSettings::default()
    };
    let mut simulation = Simulation::new(scenario, &settings).expect("simulation");
    simulation.run_to_end(1_000_000);
    let derailment = simulation.derailment().expect("ended early");
    assert!(
        matches!(derailment.reason, DerailmentReason::WallClock { budget_s, .. } if budget_s == 0.0),
        "{:?}",
        derailment.reason
    );
    assert!(derailment.message.contains("wall-clock budget exhausted"));
    // Checked every few hundred steps, not at the end of the chunk of a million.
    assert!(simulation.summary().steps <= 200, "{}", simulation.summary().steps);
}

#[test]
fn the_study_run_budget_sets_the_step_rate_of_its_runs_and_is_bounded() {
    let mut study = light_carbody_study();
    study.run.budget = Some(study::RunBudget {
        steps_per_simulated_second: Some(1e9),
        wall_seconds: Some(f64::NAN),
    });
    let (errors, _) = errors_of(&study);
    find(&errors, "run.budget.steps_per_simulated_second");
    find(&errors, "run.budget.wall_seconds");
    // A tighter rate than the default ends the light carbody's run sooner; the reason names it.
    study.run.budget = Some(study::RunBudget {
        steps_per_simulated_second: Some(200.0),
        wall_seconds: None,
    });
    assert_eq!(study::validate(&study), vec![]);
    let text = study::to_json(&study);
    assert!(text.contains("\"steps_per_simulated_second\": 200.0"), "{text}");
    assert_eq!(study::parse_study(&text).expect("round trip"), study);
    let scenario = Scenario::build(&study, None, &|_| Err("no files".into())).expect("scenario");
    let mut simulation =
        Simulation::new(scenario, &SimulationSettings::default()).expect("simulation");
    simulation.run_to_end(2000);
    match &simulation.derailment().expect("ended early").reason {
        DerailmentReason::StepBudget {
            per_simulated_second,
            ..
        } => assert_eq!(*per_simulated_second, 200.0),
        other => panic!("expected the step budget, got {other:?}"),
    }
}

#[test]
fn a_run_on_a_plain_model_track_of_1e7_m_is_refused_before_it_records() {
    let mut study = default_study();
    study.track.repeats = 1;
    let mut scenario =
        Scenario::build(&study, None, &|_| Err("no files".into())).expect("scenario");
    scenario.track = Track::build(&TrackDefinition {
        sections: vec![Section::Tangent { length: 1e7 }],
        repeats: 1,
        gauge: 1.435,
        rail_cant: (1.0f64 / 40.0).atan(),
        irregularities: IrregularitySpec::None,
    })
    .expect("a straight track needs no knots");
    let error = match Simulation::new(scenario, &SimulationSettings::default()) {
        Err(error) => error.to_string(),
        Ok(_) => panic!("a 1e7 m run was accepted"),
    };
    assert!(error.starts_with("track: the run would simulate 2.7"), "{error}");
    assert!(error.contains("the limits are 3600 s"), "{error}");
}

#[test]
fn an_nca_giving_more_than_170_m_per_s_is_refused() {
    let mut study = default_study();
    // R = 100 km with the paper's cant: NCA 3 m/s² is 620 m/s.
    let TrackSection::Transition { end_curvature, .. } = &mut study.track.sections[1] else {
        panic!("transition");
    };
    *end_curvature = 1e-5;
    let TrackSection::Curve { radius, .. } = &mut study.track.sections[2] else {
        panic!("curve");
    };
    *radius = 1e5;
    study.run.nca = 3.0;
    let (errors, _) = errors_of(&study);
    let error = find(&errors, "run.nca");
    assert!(error.message.contains("the highest is 170 m/s"), "{error}");
}
