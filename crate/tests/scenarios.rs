#![cfg(not(target_arch = "wasm32"))]
//! Studies over several test tracks (`scenarios`, `railopt::study::scenarios` and
//! `railopt::objective::scenarios`): the list's validation names the field; a named entry is
//! the study on Table 4's track (what `--scenario` runs); a one-entry list is the plain study
//! bit for bit; the combined evaluation is the documented combination (DP = Σ w_s DP_s / Σ w_s,
//! P = Σ P_s, C = max C_s, f = μ DP − (1−μ) NCA + P·C, eq. 15) of the per-scenario
//! evaluations made as single-scenario studies; the thread count of the scenarios changes
//! nothing. Runs are cut to one 250 m Table 4 section (`track.repeats = 1`) so a debug run
//! takes about a second.

use railopt::objective::Evaluation;
use railopt::studies::SimulatedRun;
use railopt::study::{
    self, default_study, parse_study, scenario_study, to_json, ScenarioSpec, Study,
};
use railopt::study_optimization::StudyObjective;

fn spec(name: &str, weight: f64) -> ScenarioSpec {
    ScenarioSpec {
        name: name.into(),
        weight,
        track: None,
    }
}

/// The default study on one Table 4 section (250 m) instead of eight.
fn short_study() -> Study {
    let mut study = default_study();
    study.track.repeats = 1;
    study
}

fn error_paths(study: &Study) -> Vec<String> {
    study::validate(study).into_iter().map(|e| e.path).collect()
}

fn no_files(name: &str) -> Result<String, String> {
    Err(format!("no file {name}"))
}

fn evaluate(study: &Study, x: &[f64], scenario_workers: usize) -> Evaluation {
    let runner = SimulatedRun::new(&no_files);
    let mut objective = StudyObjective::new(study, &runner).expect("objective");
    objective.scenario_workers = scenario_workers;
    objective.evaluate(x, &runner).expect("evaluation")
}

#[test]
fn a_study_without_scenarios_writes_no_scenarios_key() {
    // Absent = today's single-scenario study: its JSON is unchanged.
    let json = to_json(&default_study());
    assert!(!json.contains("\"scenarios\""), "{json}");
    let study = parse_study(&json).expect("default study parses");
    assert!(study.scenarios.is_none());
}

#[test]
fn an_empty_scenario_list_is_refused_naming_scenarios() {
    let mut study = default_study();
    study.scenarios = Some(vec![]);
    assert_eq!(error_paths(&study), vec!["scenarios".to_string()]);
}

#[test]
fn an_unknown_or_empty_scenario_name_is_refused_naming_its_entry() {
    let mut study = default_study();
    study.scenarios = Some(vec![spec("T1", 1.0), spec("T7", 1.0), spec("  ", 1.0)]);
    let errors = study::validate(&study);
    let paths: Vec<&str> = errors.iter().map(|e| e.path.as_str()).collect();
    assert_eq!(paths, vec!["scenarios[1].name", "scenarios[2].name"], "{errors:?}");
    assert!(errors[0].message.contains("unknown scenario \"T7\""), "{errors:?}");
    // and through the JSON reader, a missing name is a missing field of that entry
    let mut value: serde_json::Value = serde_json::from_str(&to_json(&default_study())).unwrap();
    value["scenarios"] = serde_json::json!([{"name": "T1", "weight": 1}, {"weight": 1}]);
    let error = parse_study(&value.to_string()).expect_err("missing name");
    let fields = error.field_errors();
    assert!(fields[0].path.starts_with("scenarios[1]") && fields[0].message.contains("name"), "{fields:?}");
}

#[test]
fn a_weight_not_above_zero_or_not_finite_is_refused_naming_its_entry() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut study = default_study();
        study.scenarios = Some(vec![spec("T1", bad), spec("T3", 1.0)]);
        assert_eq!(error_paths(&study), vec!["scenarios[0].weight".to_string()], "weight {bad}");
    }
    // from JSON text as the page sends it
    let mut value: serde_json::Value = serde_json::from_str(&to_json(&default_study())).unwrap();
    value["scenarios"] = serde_json::json!([{"name": "T1", "weight": 1}, {"name": "T3", "weight": -2}]);
    let error = parse_study(&value.to_string()).expect_err("negative weight");
    assert_eq!(error.field_errors()[0].path, "scenarios[1].weight", "{error}");
}

#[test]
fn a_duplicate_scenario_is_refused_case_insensitively() {
    // scenario names are case-insensitive like scenario_study, so t3 repeats T3
    let mut study = default_study();
    study.scenarios = Some(vec![spec("T3", 1.0), spec("T1", 1.0), spec("t3", 1.0)]);
    let errors = study::validate(&study);
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!(errors[0].path, "scenarios[2].name");
    assert!(errors[0].message.contains("scenarios[0]"), "{errors:?}");
}

#[test]
fn an_inline_track_is_checked_under_its_entry() {
    let mut track = default_study().track;
    if let study::TrackSection::Tangent { length } = &mut track.sections[0] {
        *length = -5.0;
    }
    let mut study = default_study();
    study.scenarios = Some(vec![ScenarioSpec {
        name: "my track".into(),
        weight: 1.0,
        track: Some(track.clone()),
    }]);
    assert_eq!(error_paths(&study), vec!["scenarios[0].track.sections[0].length".to_string()]);
    // a track whose speed-reference section (2) is not a curve: the study rule, under the entry
    track.sections = vec![study::TrackSection::Tangent { length: 300.0 }];
    study.scenarios.as_mut().unwrap()[0].track = Some(track);
    let errors = study::validate(&study);
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!(errors[0].path, "scenarios[0].track");
    assert!(errors[0].message.starts_with("run.speed_reference.section"), "{errors:?}");
}

#[test]
fn a_named_scenario_runs_table_4_track_with_the_study_set_up() {
    // T3 of Table 4 (R = 200 m): the sections and irregularities of scenario_study("T3"), the
    // study's repeats, gauge and rail inclination — what `--scenario T3` has always run.
    let mut study = short_study();
    study.scenarios = Some(vec![spec("T1", 1.0), spec("t3", 2.0)]);
    assert!(study::validate(&study).is_empty());
    let cases = study.scenario_cases().expect("cases").expect("a list");
    assert_eq!(cases.len(), 2);
    let t3 = scenario_study("T3").unwrap();
    assert_eq!(cases[1].study.track.sections, t3.track.sections);
    assert_eq!(cases[1].study.track.irregularities, t3.track.irregularities);
    assert_eq!(cases[1].study.track.repeats, 1);
    assert_eq!((cases[1].name.as_str(), cases[1].weight), ("t3", 2.0));
    assert!(cases.iter().all(|c| c.study.scenarios.is_none()));
    // the default study's track is T1, so its T1 case is the default study itself
    assert_eq!(cases[0].study, short_study());
    // --scenario picks the list's entry, and on a plain study still Table 4's track
    assert_eq!(study.with_scenario("T3").unwrap(), cases[1].study);
    let mut plain_t3 = short_study();
    plain_t3.track.sections = t3.track.sections.clone();
    assert_eq!(short_study().with_scenario("T3").unwrap(), plain_t3);
    assert!(short_study().with_scenario("T9").is_err());
}

#[test]
fn a_single_t1_scenario_evaluates_bit_for_bit_as_the_plain_study() {
    // The default study's track is T1 (paper §4.2), so scenarios: [{T1, 1}] is the same run
    // and, by the combination rule with one scenario (DP = 1·DP_1/1, P = P_1, C = C_1), the
    // same f; the per-scenario record is the plain evaluation.
    let x = [1e6, 1e6, 1e6, 0.5];
    let plain = evaluate(&short_study(), &x, 1);
    let mut listed = short_study();
    listed.scenarios = Some(vec![spec("T1", 1.0)]);
    let combined = evaluate(&listed, &x, 1);
    for (what, a, b) in [
        ("f", plain.f, combined.f),
        ("DP", plain.dp, combined.dp),
        ("P", plain.penalty, combined.penalty),
        ("C", plain.penalty_weight, combined.penalty_weight),
        ("speed", plain.speed, combined.speed),
    ] {
        assert_eq!(a.to_bits(), b.to_bits(), "{what}: {a} vs {b}");
    }
    assert_eq!(plain.performance, combined.performance);
    let parts = combined.scenarios.as_ref().expect("per-scenario results");
    assert_eq!(parts.len(), 1);
    assert_eq!(parts[0].evaluation, plain);
    assert!(plain.scenarios.is_none() && combined.cv_table.is_none());
}

#[test]
fn two_scenarios_combine_as_documented_and_threads_change_nothing() {
    // T1 (R = 1000 m) weight 1 and T3 (R = 200 m) weight 3, the original design (Table 8),
    // each scenario also evaluated as its own single-scenario study; reference_design weights
    // so each scenario's eq. (11) weights come from the original design's run on its track.
    let x = [1e6, 1e6, 1e6, 0.5];
    let mut study = short_study();
    study.objective.weights = study::Weights::ReferenceDesign;
    study.scenarios = Some(vec![spec("T1", 1.0), spec("T3", 3.0)]);
    let sequential = evaluate(&study, &x, 1);
    let threaded = evaluate(&study, &x, 2);
    assert_eq!(sequential, threaded, "scenario threads changed the evaluation");

    let singles: Vec<Evaluation> = ["T1", "T3"]
        .iter()
        .map(|name| evaluate(&study.with_scenario(name).unwrap(), &x, 1))
        .collect();
    let parts = sequential.scenarios.as_ref().expect("per-scenario results");
    for (part, single) in parts.iter().zip(&singles) {
        assert_eq!(&part.evaluation, single, "scenario {}", part.name);
    }
    // T3's sharper curve is a different run: different CVs (else the test proves nothing)
    assert_ne!(singles[0].dp, singles[1].dp);
    let (w1, w3) = (1.0, 3.0);
    let dp = (w1 * singles[0].dp + w3 * singles[1].dp) / (w1 + w3);
    let p = singles[0].penalty + singles[1].penalty;
    let c = singles[0].penalty_weight.max(singles[1].penalty_weight);
    let mu = study.objective.mu;
    let f = mu * dp - (1.0 - mu) * 0.5 + p * c;
    assert_eq!(sequential.dp.to_bits(), dp.to_bits(), "DP {} vs {dp}", sequential.dp);
    assert_eq!(sequential.penalty.to_bits(), p.to_bits(), "P {} vs {p}", sequential.penalty);
    assert_eq!(sequential.penalty_weight.to_bits(), c.to_bits());
    assert_eq!(sequential.f.to_bits(), f.to_bits(), "f {} vs {f}", sequential.f);
    // Both tracks share the 5° cant of the speed reference, so C_s = V_max/V(NCA) is the same
    // (eq. 6: V ∝ √R cancels), while V(NCA) follows each radius (36.88 m/s on R = 1000 m,
    // Table 8).
    assert_eq!(singles[0].penalty_weight.to_bits(), singles[1].penalty_weight.to_bits());
    assert!((singles[0].speed - 36.88).abs() < 0.01, "{}", singles[0].speed);
    assert!(singles[1].speed < singles[0].speed);
    // the JSON record carries the per-scenario results and reads back
    let json = serde_json::to_string(&sequential).unwrap();
    let back: Evaluation = serde_json::from_str(&json).unwrap();
    assert_eq!(back.scenarios.as_ref().map(Vec::len), Some(2));
    assert_eq!(back.scenarios.unwrap()[1].name, "T3");
}

#[test]
fn an_inline_track_naming_a_file_is_refused_where_no_file_can_be_read() {
    // The browser's check (check_study: the run's own builders, no files): a custom scenario's
    // measured irregularities cannot be read there, and the error names the scenario's field.
    let mut track = default_study().track;
    track.irregularities = study::Irregularities::Measured { file: "lisbon.csv".into(), blend_length: 10.0 };
    let mut custom = default_study();
    custom.scenarios = Some(vec![spec("T1", 1.0), ScenarioSpec { name: "measured".into(), weight: 1.0, track: Some(track) }]);
    assert!(study::validate(&custom).is_empty(), "the rules alone accept it");
    let errors = study::check_study(&to_json(&custom));
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!(errors[0].path, "scenarios[1].track.irregularities.file");
    assert!(errors[0].message.contains("lisbon.csv"), "{errors:?}");
}

#[test]
fn weights_handed_to_another_objective_give_the_same_evaluation_without_reference_runs() {
    // What a cluster task does (python/railopt/ray): the driver's objective made the reference
    // runs; a task builds its objective from those weights alone (StudyObjective::with_weights)
    // and must score every design point bit for bit as the driver's would.
    let x = [1.2e6, 0.8e6, 1.1e6, 0.3];
    let mut study = short_study();
    study.objective.weights = study::Weights::ReferenceDesign;
    study.scenarios = Some(vec![spec("T1", 1.0), spec("T3", 3.0)]);
    let runner = SimulatedRun::new(&no_files);
    let driver = StudyObjective::new(&study, &runner).expect("objective");
    assert!(driver.scenarios.iter().all(|s| s.objective.reference.is_some()), "reference runs made");
    let weights = driver.objective_weights();
    assert_eq!(weights.scenarios.len(), 2);
    let json = serde_json::to_string(&weights).expect("weights as JSON");
    let task = StudyObjective::with_weights(&study, &serde_json::from_str(&json).expect("weights from JSON"))
        .expect("objective from weights");
    assert!(task.scenarios.iter().all(|s| s.objective.reference.is_none()), "no reference run");
    assert_eq!(task.evaluate(&x, &runner).expect("task"), driver.evaluate(&x, &runner).expect("driver"));

    // weights for another number of scenarios are refused, naming the field
    let mut wrong = weights.clone();
    wrong.scenarios.pop();
    let error = StudyObjective::with_weights(&study, &wrong).expect_err("one scenario short");
    assert!(error.to_string().starts_with("weights.scenarios"), "{error}");
}
