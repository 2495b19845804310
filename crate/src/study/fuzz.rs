//! The study fuzz campaign: seeded random mutations of the paper's study (numbers scaled by
//! random factors and powers of ten, signs flipped, zeroed, keys deleted, types changed,
//! strings with commas, quotes, control characters and unicode, arrays cut or grown, `kind`s
//! swapped) through validation ([`check_study_with`](super::check_study_with)) and, for every
//! study it accepts, the run's build ([`Scenario::build`]) and a short run (static equilibrium
//! and at most `run_steps` integrator steps, on the track cut to sections of at most
//! [`SHORT_SECTION_M`]). It counts what must never happen: a panic, a
//! study validation accepts that the run refuses, a refusal that names no field of the
//! document, a run whose state or speed is not finite without a derailment, and a case slower
//! than [`SLOW_CASE_S`] (a hang). Used by `crate/tests/study_fuzz.rs` (bounded) and
//! `railopt fuzz study` (any length).

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

use crate::simulate::{Scenario, Simulation, SimulationSettings};

/// Longest section (after the first) of the short runs' tracks, m.
pub const SHORT_SECTION_M: f64 = 500.0;

/// A case slower than this (validation plus the short run), s, counts as a hang.
pub const SLOW_CASE_S: f64 = 60.0;

/// Counts of one campaign.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct FuzzReport {
    pub cases: u64,
    pub accepted: u64,
    pub refused: u64,
    pub panics: u64,
    /// Accepted by validation, refused by `Scenario::build` or by the run's start.
    pub valid_but_refused: u64,
    /// A refusal whose path is neither "" (syntax) nor a node (or the parent of a missing
    /// key) of the document.
    pub unknown_paths: u64,
    /// A short run that ended with a non-finite state or speed and no derailment.
    pub non_finite_runs: u64,
    pub runs: u64,
    pub derailed_runs: u64,
    pub hangs: u64,
    pub slowest_case_s: f64,
    /// The first few failures, for the report.
    pub failures: Vec<String>,
}

impl FuzzReport {
    /// No panic, no valid-but-refused, no unknown path, no non-finite run, no hang.
    pub fn clean(&self) -> bool {
        self.panics == 0
            && self.valid_but_refused == 0
            && self.unknown_paths == 0
            && self.non_finite_runs == 0
            && self.hangs == 0
    }

    fn fail(&mut self, case: u64, what: String) {
        if self.failures.len() < 20 {
            self.failures.push(format!("case {case}: {what}"));
        }
    }
}

const KINDS: [&str; 22] = [
    "s1002", "points", "54e1", "60e1", "tangent", "transition", "curve", "none", "measured",
    "samples", "synthetic", "curve_section", "low_pass", "band_pass", "max_abs_percentiles",
    "rms", "percentile", "reference_design", "fixed", "suspension", "nca", "carbody",
];
const STRINGS: [&str; 9] = [
    "", "a,b", "quote\"d", "line\nbreak", "ünï©ødé ✓", " padded ", "\u{0}\u{1b}[2J", "bogie_w1",
    "/dev/zero",
];

struct Mutator {
    rng: ChaCha8Rng,
}

impl Mutator {
    fn below(&mut self, n: usize) -> usize {
        (self.rng.next_u64() % n.max(1) as u64) as usize
    }

    fn unit(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Pointers of every node below the root.
    fn nodes(value: &Value, pointer: String, out: &mut Vec<String>) {
        match value {
            Value::Object(map) => {
                for (key, child) in map {
                    let p = format!("{pointer}/{}", key.replace('~', "~0").replace('/', "~1"));
                    out.push(p.clone());
                    Self::nodes(child, p, out);
                }
            }
            Value::Array(items) => {
                for (index, child) in items.iter().enumerate() {
                    let p = format!("{pointer}/{index}");
                    out.push(p.clone());
                    Self::nodes(child, p, out);
                }
            }
            _ => {}
        }
    }

    fn number(&mut self, x: f64) -> Value {
        let y = match self.below(8) {
            0 | 1 => x * (0.5 + 1.5 * self.unit()),
            2 => x * 10f64.powi(self.below(25) as i32 - 12),
            3 => -x,
            4 => 0.0,
            5 => [1e308, -1e308, 1e-308, 4e9, 2f64.powi(53) + 2.0][self.below(5)],
            6 => x + 1.0,
            _ => libm::round(x * (0.9 + 0.2 * self.unit())),
        };
        if y.fract() == 0.0 && y.abs() < 9e15 {
            if y >= 0.0 {
                Value::from(y as u64)
            } else {
                Value::from(y as i64)
            }
        } else {
            serde_json::Number::from_f64(y).map_or(Value::Null, Value::Number)
        }
    }

    fn other_type(&mut self) -> Value {
        match self.below(5) {
            0 => Value::Null,
            1 => Value::Bool(true),
            2 => Value::from("text"),
            3 => Value::Array(vec![Value::from(1)]),
            _ => serde_json::json!({"kind": "x"}),
        }
    }

    fn mutate(&mut self, root: &mut Value) {
        let mut pointers = Vec::new();
        Self::nodes(root, String::new(), &mut pointers);
        if pointers.is_empty() {
            return;
        }
        let pointer = pointers[self.below(pointers.len())].clone();
        let choice = self.below(10);
        if choice == 0 {
            // delete the node
            let (parent, key) = pointer.rsplit_once('/').unwrap_or(("", ""));
            match root.pointer_mut(parent) {
                Some(Value::Object(map)) => {
                    map.remove(&key.replace("~1", "/").replace("~0", "~"));
                }
                Some(Value::Array(items)) => {
                    if let Ok(index) = key.parse::<usize>() {
                        if index < items.len() {
                            items.remove(index);
                        }
                    }
                }
                _ => {}
            }
            return;
        }
        let kind = pointer.ends_with("/kind");
        let (stringy, text) = match root.pointer(&pointer) {
            Some(Value::String(s)) => (true, s.clone()),
            _ => (false, String::new()),
        };
        let replacement = match root.pointer(&pointer) {
            None => return,
            Some(_) if choice == 1 => self.other_type(),
            Some(_) if kind => Value::from(KINDS[self.below(KINDS.len())]),
            Some(Value::Number(n)) => {
                let x = n.as_f64().unwrap_or(0.0);
                self.number(x)
            }
            Some(Value::String(_)) if stringy => {
                let extra = STRINGS[self.below(STRINGS.len())];
                Value::from(if self.below(2) == 0 { extra.to_string() } else { format!("{text}{extra}") })
            }
            Some(Value::Bool(b)) => Value::Bool(!b),
            Some(Value::Array(items)) => {
                let mut items = items.clone();
                match self.below(3) {
                    0 => items.truncate(self.below(items.len() + 1)),
                    1 => {
                        if let Some(last) = items.last().cloned() {
                            for _ in 0..=self.below(20) {
                                items.push(last.clone());
                            }
                        }
                    }
                    _ => items.clear(),
                }
                Value::Array(items)
            }
            Some(Value::Object(map)) => {
                let mut map = map.clone();
                map.insert(["extra", "Kind", "points_mm"][self.below(3)].to_string(), Value::from(1));
                Value::Object(map)
            }
            Some(_) => self.other_type(),
        };
        if let Some(node) = root.pointer_mut(&pointer) {
            *node = replacement;
        }
    }
}

/// Whether a field path of an error exists in the document (or is the parent of a missing
/// key, or is "" for the document as a whole).
fn path_exists(root: &Value, path: &str) -> bool {
    if path.is_empty() {
        return true;
    }
    let mut node = root;
    for part in path.split('.') {
        let (key, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            match node.get(key) {
                Some(child) => node = child,
                // a missing key of an existing object (a deleted field), nothing after it
                None => return node.is_object() && indices.is_empty() && path.ends_with(part),
            }
        }
        for index in indices.split('[').filter(|s| !s.is_empty()) {
            let Ok(index) = index.trim_end_matches(']').parse::<usize>() else {
                return false;
            };
            match node.get(index) {
                Some(child) => node = child,
                None => return false,
            }
        }
    }
    true
}

/// Runs `cases` mutated studies from `seed`; each accepted one is built and run for at most
/// `run_steps` steps (0: built only).
pub fn fuzz_studies(cases: u64, seed: u64, run_steps: usize) -> FuzzReport {
    fuzz_studies_with(cases, seed, run_steps, &mut |_, _| {})
}

/// [`fuzz_studies`], calling `before(case, text)` before each case (to log where a campaign
/// is, so a case that never returns can be found).
pub fn fuzz_studies_with(
    cases: u64,
    seed: u64,
    run_steps: usize,
    before: &mut dyn FnMut(u64, &str),
) -> FuzzReport {
    let base: Value = serde_json::from_str(&super::to_json(&super::default_study())).unwrap_or(Value::Null);
    let mut mutator = Mutator { rng: ChaCha8Rng::seed_from_u64(seed) };
    let mut report = FuzzReport::default();
    for case in 0..cases {
        let mut value = base.clone();
        for _ in 0..=mutator.below(3) {
            mutator.mutate(&mut value);
        }
        let text = value.to_string();
        before(case, &text);
        report.cases += 1;
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| run_case(&text, &value, run_steps)));
        let elapsed = start.elapsed().as_secs_f64();
        report.slowest_case_s = report.slowest_case_s.max(elapsed);
        if elapsed > SLOW_CASE_S {
            report.hangs += 1;
            report.fail(case, format!("took {elapsed:.1} s"));
        }
        match outcome {
            Err(_) => {
                report.panics += 1;
                report.fail(case, format!("panic on {}", super::files::excerpt(&text)));
            }
            Ok(Case::Refused { unknown }) => {
                report.refused += 1;
                if let Some(path) = unknown {
                    report.unknown_paths += 1;
                    report.fail(case, format!("refusal names \"{path}\", which is not in the document"));
                }
            }
            Ok(Case::Accepted { problem, ran, derailed }) => {
                report.accepted += 1;
                report.runs += u64::from(ran);
                report.derailed_runs += u64::from(derailed);
                match problem {
                    Some(Problem::Refused(message)) => {
                        report.valid_but_refused += 1;
                        report.fail(case, format!("valid but refused: {message}"));
                    }
                    Some(Problem::NonFinite(message)) => {
                        report.non_finite_runs += 1;
                        report.fail(case, format!("non-finite run: {message}"));
                    }
                    None => {}
                }
            }
        }
    }
    report
}

enum Problem {
    Refused(String),
    NonFinite(String),
}

enum Case {
    Refused { unknown: Option<String> },
    Accepted { problem: Option<Problem>, ran: bool, derailed: bool },
}

fn run_case(text: &str, value: &Value, run_steps: usize) -> Case {
    let errors = super::check_study_with(text, &super::no_files);
    if !errors.is_empty() {
        let unknown = errors.iter().find(|e| !path_exists(value, &e.path)).map(|e| e.path.clone());
        return Case::Refused { unknown };
    }
    let accepted = |problem, ran, derailed| Case::Accepted { problem, ran, derailed };
    let study = match super::parse_study(text) {
        Ok(study) => study,
        Err(error) => return accepted(Some(Problem::Refused(format!("parse_study: {error}"))), false, false),
    };
    if let Err(error) = Scenario::build(&study, None, &super::no_files) {
        return accepted(Some(Problem::Refused(format!("Scenario::build: {error}"))), false, false);
    }
    if run_steps == 0 {
        return accepted(None, false, false);
    }
    // The short run covers at most a few hundred steps (≈ 1 s): it runs on the track cut to
    // sections of at most SHORT_SECTION_M (the first, where the vehicle stands, twice that),
    // so the run's buffers for the whole track are not allocated for a track it never reaches
    // (the bounds of the track length are the schema rules', not the campaign's).
    let mut short = study.clone();
    short.track.repeats = short.track.repeats.min(2);
    for (index, section) in short.track.sections.iter_mut().enumerate() {
        let cap = if index == 0 { 2.0 * SHORT_SECTION_M } else { SHORT_SECTION_M };
        match section {
            super::TrackSection::Tangent { length }
            | super::TrackSection::Transition { length, .. }
            | super::TrackSection::Curve { length, .. } => *length = length.min(cap),
        }
    }
    let scenario = match Scenario::build(&short, None, &super::no_files) {
        Ok(scenario) => scenario,
        Err(error) => return accepted(Some(Problem::Refused(format!("Scenario::build of the shortened track: {error}"))), false, false),
    };
    let mut simulation = match Simulation::new(scenario, &SimulationSettings::default()) {
        Ok(simulation) => simulation,
        Err(error) => return accepted(Some(Problem::Refused(format!("Simulation::new: {error}"))), false, false),
    };
    simulation.advance(run_steps);
    let derailed = simulation.derailment().is_some();
    let finite_state = simulation.state().is_none_or(|state| state.iter().all(|v| v.is_finite()));
    let problem = if !derailed && !(finite_state && simulation.speed().is_finite()) {
        Some(Problem::NonFinite(format!("state finite: {finite_state}, speed {}", simulation.speed())))
    } else {
        None
    };
    accepted(problem, true, derailed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_paths_are_found_in_the_document() {
        let value = serde_json::json!({"a": {"b": [1, {"c": 2}]}});
        for path in ["", "a", "a.b", "a.b[1].c", "a.b[1].d", "a.x"] {
            assert!(path_exists(&value, path), "{path}");
        }
        for path in ["a.b[2]", "x.y", "a.b[1].d.e"] {
            assert!(!path_exists(&value, path), "{path}");
        }
    }
}
