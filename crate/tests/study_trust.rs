#![cfg(not(target_arch = "wasm32"))]
//! "Valid" means "runs": studies that the schema rules passed but every run refused are now
//! refused by validation with the field and the model's limit; strict JSON (duplicate keys,
//! unknown keys and type errors inside `{kind: …}` objects name the key); files named in a
//! study are read with checks and never echoed.

use std::path::PathBuf;
use std::process::Command;

use railopt::simulate::Scenario;
use railopt::study::{self, default_study, Filter, Study, TrackSection, WheelProfile};
use serde_json::Value;

fn refused(study: &Study) -> Vec<study::FieldError> {
    study::check_study(&study::to_json(study))
}

/// Each study of this table passed `study validate` and was refused by every run.
#[test]
fn studies_that_no_run_accepts_are_refused_naming_the_field() {
    type Mutation = fn(&mut Study);
    let low_cutoff: Mutation = |s| match &mut s.homologation.quantities[0].filter {
        Filter::LowPass { cutoff_hz, .. } => *cutoff_hz = 1e-9,
        Filter::BandPass { low_hz, .. } => *low_hz = 1e-9,
    };
    let cases: [(&str, Mutation, &str, &str); 17] = [
        ("rail cant 1:5", |s| s.track.rail_cant_one_in = 5.0, "track.rail_cant_one_in", "n > 9.97"),
        ("rail cant 1:9.9", |s| s.track.rail_cant_one_in = 9.9, "track.rail_cant_one_in", "n > 9.97"),
        ("rolling radius 0.1 m", |s| s.wheel_rail.nominal_rolling_radius = 0.1, "wheel_rail.nominal_rolling_radius", "> 0.1 and < 1.5 m"),
        ("rolling radius 1.5 m", |s| s.wheel_rail.nominal_rolling_radius = 1.5, "wheel_rail.nominal_rolling_radius", "> 0.1 and < 1.5 m"),
        ("flange back spacing 0.4 m", |s| s.wheel_rail.flange_back_spacing = 0.4, "wheel_rail.flange_back_spacing", "> 0.5 and < 2 m"),
        ("E = 1e8 Pa", |s| s.contact.youngs_modulus = 1e8, "contact.youngs_modulus", "> 1e9 and < 1e13 Pa"),
        ("E = 1e13 Pa", |s| s.contact.youngs_modulus = 1e13, "contact.youngs_modulus", "> 1e9 and < 1e13 Pa"),
        ("gauge 2 m", |s| s.track.gauge = 2.0, "track.gauge", "< 2 m"),
        ("wheel profile of 5 points", |s| {
            s.wheel_rail.wheel_profile = WheelProfile::Points { points_mm: (0..5).map(|i| [f64::from(i) * 10.0 - 30.0, 0.0]).collect() }
        }, "wheel_rail.wheel_profile.points_mm", "at least 10"),
        ("wheel profile of 9 points", |s| {
            s.wheel_rail.wheel_profile = WheelProfile::Points { points_mm: (0..9).map(|i| [f64::from(i) * 10.0 - 40.0, 0.0]).collect() }
        }, "wheel_rail.wheel_profile.points_mm", "at least 10"),
        ("wheel profile in metres", |s| {
            s.wheel_rail.wheel_profile = WheelProfile::Points { points_mm: (0..40).map(|i| [(f64::from(i) * 2.0 - 60.0) * 1e-3, 1e-4 * f64::from(i)]).collect() }
        }, "wheel_rail.wheel_profile.points_mm", "in mm"),
        ("first tangent shorter than the wheelbase", |s| s.track.sections[0] = TrackSection::Tangent { length: 5.0 }, "track.sections[0]", "first tangent"),
        ("first section a curve", |s| {
            let curve = s.track.sections.iter().find(|t| matches!(t, TrackSection::Curve { .. })).cloned().expect("a curve");
            s.track.sections = vec![curve];
            s.run.speed_reference = study::SpeedReference::CurveSection { section: 0 };
            s.track.repeats = 1;
            s.track.irregularities = study::Irregularities::None;
        }, "track.sections[0]", "first tangent"),
        ("filter cutoff 1e-9 Hz", low_cutoff, "homologation.quantities[0].filter.", "below 0.002 Hz"),
        ("filter of 3 poles", |s| match &mut s.homologation.quantities[0].filter {
            Filter::LowPass { poles, .. } | Filter::BandPass { poles, .. } => *poles = 3,
        }, "homologation.quantities[0].filter_poles", "even"),
        ("output rate 50 Hz", |s| {
            s.run.output_rate_hz = 50.0;
            for q in &mut s.homologation.quantities {
                if let Filter::LowPass { cutoff_hz, .. } = &mut q.filter { *cutoff_hz = cutoff_hz.min(20.0) }
            }
        }, "run.output_rate_hz", "200 Hz"),
        ("measurement point name with a comma", |s| {
            let last = s.vehicle.measurement_points.len() - 1;
            let old = s.vehicle.measurement_points[last].name.clone();
            s.vehicle.measurement_points[last].name = "front,left".into();
            for q in &mut s.homologation.quantities {
                for prefix in ["ay_", "az_"] {
                    if q.channel == format!("{prefix}{old}") { q.channel = format!("{prefix}front,left") }
                }
            }
        }, "vehicle.measurement_points[", "commas"),
    ];
    for (what, mutate, path, text) in cases {
        let mut s = default_study();
        mutate(&mut s);
        assert!(study::validate(&s).is_empty(), "{what}: the schema rules alone pass it: {:?}", study::validate(&s));
        let errors = refused(&s);
        assert!(
            errors.iter().any(|e| e.path.starts_with(path) && e.message.contains(text)),
            "{what}: expected {path}: …{text}…, got {errors:?}"
        );
    }
}

#[test]
fn the_papers_study_its_scenarios_and_variants_are_valid_and_build() {
    let mut studies = vec![default_study()];
    for (name, _) in study::SCENARIOS {
        studies.push(study::scenario_study(name).expect("scenario"));
    }
    for (name, _) in study::VARIANTS {
        studies.push(study::variant_study(name).expect("variant"));
    }
    for s in &studies {
        let start = std::time::Instant::now();
        assert_eq!(refused(s), vec![], "{}", s.name);
        eprintln!("{}: validation {:?}", s.name, start.elapsed());
        assert!(start.elapsed().as_secs_f64() < 2.0, "{}: validation took {:?}", s.name, start.elapsed());
        Scenario::build(s, None, &study::no_files).expect("builds");
    }
}

fn with(json: &str, path: &str, message: &str) {
    let errors = study::check_study(json);
    assert!(
        errors.iter().any(|e| e.path.starts_with(path) && e.message.contains(message)),
        "expected {path}: …{message}…, got {errors:?}"
    );
}

fn default_value() -> Value {
    serde_json::from_str(&study::to_json(&default_study())).expect("json")
}

#[test]
fn unit_variants_of_kind_objects_refuse_unknown_keys() {
    let cases: [(&str, &str, Value); 4] = [
        ("/wheel_rail/wheel_profile", "wheel_rail.wheel_profile.points_mm", serde_json::json!({"kind": "s1002", "points_mm": [[0, 0]]})),
        ("/wheel_rail/rail_profile", "wheel_rail.rail_profile.points_mm", serde_json::json!({"kind": "54e1", "points_mm": []})),
        ("/track/irregularities", "track.irregularities.amplitude_mm", serde_json::json!({"kind": "none", "amplitude_mm": 1})),
        ("/objective/weights", "objective.weights.tangent", serde_json::json!({"kind": "reference_design", "tangent": []})),
    ];
    for (pointer, path, object) in cases {
        let mut value = default_value();
        *value.pointer_mut(pointer).expect(pointer) = object;
        with(&value.to_string(), path, "unknown field");
    }
    let mut value = default_value();
    let statistic = value.pointer_mut("/homologation/quantities/0/statistic").expect("statistic");
    *statistic = serde_json::json!({"kind": "rms", "percent": 50});
    with(&value.to_string(), "homologation.quantities[0].statistic.percent", "unknown field `percent`");
}

#[test]
fn a_type_error_inside_a_kind_object_names_the_field() {
    let mut value = default_value();
    *value.pointer_mut("/track/sections/1").expect("section") =
        serde_json::json!({"kind": "transition", "length": "long", "end_curvature": 0, "end_cant": 0});
    with(&value.to_string(), "track.sections[1].length", "invalid type: string \"long\", expected f64");
    let mut value = default_value();
    *value.pointer_mut("/homologation/quantities/2/filter").expect("filter") =
        serde_json::json!({"kind": "low_pass", "cutoff_hz": 10, "poles": -4});
    with(&value.to_string(), "homologation.quantities[2].filter.poles", "expected u32");
    let mut value = default_value();
    *value.pointer_mut("/track/irregularities").expect("irregularities") = serde_json::json!({"kind": "sinus"});
    with(&value.to_string(), "track.irregularities.kind", "unknown kind \"sinus\"");
}

#[test]
fn a_duplicate_key_is_refused_naming_it() {
    let json = study::to_json(&default_study()).replacen("\"gauge\":", "\"gauge\": 1.0, \"gauge\":", 1);
    with(&json, "track.gauge", "duplicate key \"gauge\"");
    let json = study::to_json(&default_study()).replacen("\"name\":", "\"name\": \"a\", \"name\":", 1);
    with(&json, "name", "duplicate key");
    with("{\"schema\": 1,\n \"name\": }", "", "line 2");
}

/// Every leaf of the paper's study (number, string, boolean) replaced by each of two values of
/// a wrong type: the message names that leaf.
#[test]
fn a_wrong_type_at_any_leaf_names_that_leaf() {
    fn leaves(value: &Value, path: String, out: &mut Vec<(String, String)>) {
        match value {
            Value::Object(map) => {
                for (key, child) in map {
                    let p = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
                    leaves(child, p, out);
                }
            }
            Value::Array(items) => {
                for (index, child) in items.iter().enumerate() {
                    leaves(child, format!("{path}[{index}]"), out);
                }
            }
            _ => out.push((path, String::new())),
        }
    }
    let value = default_value();
    let mut all = Vec::new();
    leaves(&value, String::new(), &mut all);
    let pointer = |path: &str| format!("/{}", path.replace(['.', '['], "/").replace(']', ""));
    let mut named = 0;
    let mut misses = Vec::new();
    let mut total = 0;
    for (path, _) in &all {
        for wrong in 0..2 {
            let mut mutated = value.clone();
            let leaf = mutated.pointer_mut(&pointer(path)).expect("leaf");
            *leaf = match (&*leaf, wrong) {
                (Value::String(_), 0) => Value::from(1.5),
                (Value::String(_), _) => serde_json::json!({"a": 1}),
                (Value::Bool(_), 0) => Value::from(1),
                (Value::Bool(_), _) => Value::from("yes"),
                (_, 0) => Value::from("wrong"),
                (_, _) => Value::from(true),
            };
            total += 1;
            let errors = study::check_study(&mutated.to_string());
            if errors.iter().any(|e| &e.path == path) {
                named += 1;
            } else {
                misses.push(format!("{path}: {errors:?}"));
            }
        }
    }
    eprintln!("wrong-type leaves named: {named} of {total}");
    assert!(total > 1500, "{total}");
    assert!(misses.is_empty(), "{} of {total} not named, e.g. {:?}", misses.len(), &misses[..misses.len().min(5)]);
}

fn railopt(args: &[&str]) -> (i32, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_railopt")).args(args).output().expect("runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

fn study_naming(dir: &std::path::Path, file: &str) -> PathBuf {
    let mut s = default_study();
    s.track.irregularities = study::Irregularities::Measured { file: file.into(), blend_length: 50.0 };
    let path = dir.join(format!("measured-{}.json", file.len()));
    std::fs::write(&path, study::to_json(&s)).expect("write");
    path
}

#[test]
fn study_validate_reads_the_named_file_relative_to_the_study_and_checks_it() {
    let dir = std::env::temp_dir().join(format!("railopt-trust-{}", std::process::id()));
    let sub = dir.join("records");
    std::fs::create_dir_all(&sub).expect("dir");
    // A bad record next to the study: found relative to the study, its content checked.
    std::fs::write(sub.join("bad.csv"), "s,left_lateral,left_vertical,right_lateral,right_vertical\n0,1,2,3\n").expect("csv");
    let study_path = study_naming(&dir, "records/bad.csv");
    let (code, _, stderr) = railopt(&["study", "validate", study_path.to_str().expect("utf8")]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("track.irregularities.file") && stderr.contains("expected 5 values, found 4"), "{stderr}");
    // A file that is not a record: at most a short escaped excerpt of it is shown.
    let long_line = format!("root:x:0:0:{}\u{1b}[2J\n", "secret".repeat(30));
    std::fs::write(sub.join("passwd"), &long_line).expect("file");
    let study_path = study_naming(&dir, "records/passwd");
    let (code, _, stderr) = railopt(&["study", "validate", study_path.to_str().expect("utf8")]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("header must be"), "{stderr}");
    assert!(!stderr.contains(&"secret".repeat(11)) && !stderr.contains('\u{1b}'), "{stderr}");
    #[cfg(unix)]
    for special in ["/dev/zero", "/dev/null", "/tmp"] {
        let study_path = study_naming(&dir, special);
        let (code, _, stderr) = railopt(&["study", "validate", study_path.to_str().expect("utf8")]);
        assert_eq!(code, 2, "{special}: {stderr}");
        assert!(stderr.contains("not a regular file") || stderr.contains("a directory"), "{special}: {stderr}");
    }
    #[cfg(unix)]
    {
        let (code, _, stderr) = railopt(&["study", "validate", "/dev/zero"]);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains("not a regular file"), "{stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Found by the fuzz campaign: a spring whose ends meet only once the wheelsets are placed on
/// the rails passed validation and `Scenario::build`, and the run refused it.
#[test]
fn an_element_whose_ends_meet_on_the_rails_is_refused_by_validation() {
    let mut s = default_study();
    let placed = Scenario::build(&s, None, &study::no_files).expect("builds").vehicle;
    let index = s.vehicle.spring_dampers.iter().position(|e| {
        s.vehicle.bodies.iter().any(|b| b.name == e.body_i && b.role == study::BodyRole::Wheelset)
            || s.vehicle.bodies.iter().any(|b| b.name == e.body_j && b.role == study::BodyRole::Wheelset)
    }).expect("an element on a wheelset");
    let element = s.vehicle.spring_dampers[index].clone();
    let at = |name: &str| placed.bodies[placed.body_index(name).expect("body")].position;
    let (pi, pj) = (at(&element.body_i), at(&element.body_j));
    for axis in 0..3 {
        s.vehicle.spring_dampers[index].point_j[axis] = pi[axis] + element.point_i[axis] - pj[axis];
    }
    assert!(study::validate(&s).is_empty(), "{:?}", study::validate(&s));
    let errors = refused(&s);
    let path = format!("vehicle.spring_dampers[{index}].point_j");
    assert!(errors.iter().any(|e| e.path == path && e.message.contains("coincide")), "{errors:?}");
}

/// Found by the fuzz campaign: a transition of 2.5e9 m made the track model lay 10^8 clothoid
/// knots, and validation (which builds the track) ran out of memory; it is refused instead.
#[test]
fn a_transition_too_long_for_the_track_model_is_refused_quickly() {
    let mut s = default_study();
    let index = s.track.sections.iter().position(|t| matches!(t, TrackSection::Transition { .. })).expect("a transition");
    if let TrackSection::Transition { length, .. } = &mut s.track.sections[index] {
        *length = 2.5e9;
    }
    let start = std::time::Instant::now();
    let errors = refused(&s);
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?}", start.elapsed());
    // The section-length limit refuses it before the track model would lay out its knots.
    assert!(errors.iter().any(|e| e.path.starts_with(&format!("track.sections[{index}]"))), "{errors:?}");
}

/// The page's check (`check_study`, no files) refuses a study naming a file, saying why; the
/// command line's reader reads it.
#[test]
fn a_study_naming_a_file_is_refused_where_no_file_can_be_read() {
    let mut s = default_study();
    s.track.irregularities = study::Irregularities::Measured { file: "record.csv".into(), blend_length: 50.0 };
    let errors = refused(&s);
    assert!(
        errors.iter().any(|e| e.path == "track.irregularities.file" && e.message.contains("read only by the command line")),
        "{errors:?}"
    );
}
