//! Track length (paper §4.2, Figures 13–17): one run over N repetitions of the study's track
//! section (the paper: 30 × T1), and every CV recomputed as if the track had ended after the
//! first n = 1..N sections ([`CvTable::over_first_sections`]: the first n tangent and the first
//! n curve sections; with the settling tangent left out and consecutive tangents joined, n
//! sections of each zone lie within the first n repetitions).
//!
//! Settling (the paper reads "well stabilised after 1000 m" and "start stabilising after
//! 2000 m" off the plots; the band is ours): a CV has settled after n sections when, from n on,
//! it stays within ±`band` of its value over all N sections, relative to that value:
//! |CV(m) − CV(N)| ≤ band · |CV(N)| for every m ≥ n. The default band is 5 %. The settling
//! length is n times the length of one repetition. n = N means the CV agrees only with itself,
//! i.e. it had not settled before the end of the run; `settled` is false then (unless N = 1).

use super::{homologation_settings, run_cases, CaseCv, CaseRun, RunCase, StudiesError, StudyCase};
use crate::homologation::{CvTable, Group};
use crate::objective::RunCost;
use crate::study::{Study, TrackSection};
use std::fmt::Write as _;

/// ±5 % of the final value.
pub const DEFAULT_SETTLING_BAND: f64 = 0.05;

/// Paper §4.2: 30 sections.
pub const PAPER_SECTION_COUNT: u32 = 30;

/// The smallest n (1-based) from which every value stays within ±band·|final| of the last
/// value; `None` when `values` is empty or holds a non-finite value.
pub fn settling_count(values: &[f64], band: f64) -> Option<usize> {
    let last = *values.last()?;
    if values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let tolerance = band * last.abs();
    let mut count = values.len();
    for (index, value) in values.iter().enumerate().rev() {
        if (value - last).abs() <= tolerance {
            count = index + 1;
        } else {
            break;
        }
    }
    Some(count)
}

/// One CV_ij against the number of sections.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CvSeries {
    pub i: usize,
    /// 1 tangent, 2 curve.
    pub j: usize,
    pub name: String,
    pub group: Group,
    pub limit: f64,
    /// CV over the first 1, 2, …, N sections.
    pub values: Vec<f64>,
    /// Sections after which it stays within the band (None when a value is not finite).
    pub settling_sections: Option<usize>,
    /// settling_sections × section length, m.
    pub settling_length_m: Option<f64>,
    /// Settled before the last section (or N = 1).
    pub settled: bool,
}

/// The study of Figures 14–17.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackLengthResult {
    pub sections: u32,
    /// Length of one repetition of the track section, m.
    pub section_length_m: f64,
    pub band: f64,
    /// Index n−1: track length after n sections, m.
    pub length_m: Vec<f64>,
    /// Every CV_ij, i = 1..16, tangent then curve; empty when the run derailed.
    pub series: Vec<CvSeries>,
    /// Longest settling length of the running-safety CVs (Figures 14, 15), m; None when one
    /// of them had not settled before the end of the run.
    pub safety_settling_length_m: Option<f64>,
    /// Longest settling length of the ride CVs (Figures 16, 17), m; None as above.
    pub ride_settling_length_m: Option<f64>,
    /// The full run.
    pub cv: CaseCv,
    pub cost: RunCost,
}

/// Length of one repetition of the study's track sections, m.
pub fn section_length(study: &Study) -> f64 {
    study
        .track
        .sections
        .iter()
        .map(|s| match s {
            TrackSection::Tangent { length }
            | TrackSection::Transition { length, .. }
            | TrackSection::Curve { length, .. } => *length,
        })
        .sum()
}

/// The track-length study's one case: the study's track section repeated `sections` times
/// (one run, cut into its first 1..N sections afterwards, not N runs).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackLengthPlan {
    pub sections: u32,
    pub band: f64,
    /// Length of one repetition of the track section, m.
    pub section_length_m: f64,
    /// One case: the study with `track.repeats = sections`.
    pub cases: Vec<StudyCase>,
}

/// The case of the track-length study (no run yet); refuses N = 0 and a band that is not a
/// finite fraction > 0.
pub fn track_length_plan(
    study: &Study,
    sections: u32,
    band: f64,
) -> Result<TrackLengthPlan, StudiesError> {
    if sections == 0 {
        return Err(StudiesError::BadSectionCount { sections });
    }
    if !(band.is_finite() && band > 0.0) {
        return Err(StudiesError::BadBand { band });
    }
    homologation_settings(study)?;
    let mut case = study.clone();
    case.track.repeats = sections;
    case.name = format!("{} / {sections} sections", study.name);
    Ok(TrackLengthPlan {
        sections,
        band,
        section_length_m: section_length(study),
        cases: vec![StudyCase {
            name: format!("track of {sections} sections"),
            study: case,
        }],
    })
}

/// Figures 14–17 from the run of the plan's case (`runs` holds its one result).
pub fn track_length_result(
    plan: &TrackLengthPlan,
    runs: Vec<Result<CaseRun, StudiesError>>,
) -> Result<TrackLengthResult, StudiesError> {
    let found = runs.len();
    let (Some(case), Ok::<[Result<CaseRun, StudiesError>; 1], _>([run])) =
        (plan.cases.first(), runs.try_into())
    else {
        return Err(StudiesError::MissingRuns {
            expected: plan.cases.len(),
            found,
        });
    };
    let (cv, cost) = run?;
    let settings = homologation_settings(&case.study)?;
    let sections = plan.sections;
    let band = plan.band;
    let section_length_m = plan.section_length_m;
    let counts = sections as usize;
    let length_m: Vec<f64> = (1..=counts).map(|n| n as f64 * section_length_m).collect();
    let mut series = Vec::new();
    if let Some(full) = cv.table() {
        let partial: Vec<CvTable> = (1..=counts)
            .map(|n| full.over_first_sections(n, settings.spread))
            .collect();
        for j in 1..=2 {
            for row in &full.rows {
                let values: Vec<f64> = partial
                    .iter()
                    .map(|t| t.value(row.i, j).unwrap_or(f64::NAN))
                    .collect();
                let settling_sections = settling_count(&values, band);
                series.push(CvSeries {
                    i: row.i,
                    j,
                    name: row.quantity.name.clone(),
                    group: row.quantity.group,
                    limit: row.cell(j).map(|c| c.limit).unwrap_or(f64::NAN),
                    settled: settling_sections.is_some_and(|n| n < counts || counts == 1),
                    settling_length_m: settling_sections.map(|n| n as f64 * section_length_m),
                    settling_sections,
                    values,
                });
            }
        }
    }
    // None unless every CV of the group settled before the end of the run.
    let longest = |group: Group| -> Option<f64> {
        let members: Vec<&CvSeries> = series.iter().filter(|s| s.group == group).collect();
        if members.is_empty() || members.iter().any(|s| !s.settled) {
            return None;
        }
        members
            .iter()
            .filter_map(|s| s.settling_length_m)
            .reduce(f64::max)
    };
    Ok(TrackLengthResult {
        sections,
        section_length_m,
        band,
        length_m,
        safety_settling_length_m: longest(Group::Safety),
        ride_settling_length_m: longest(Group::Ride),
        series,
        cv,
        cost,
    })
}

/// Runs the study's track section repeated `sections` times and tracks every CV over the first
/// 1..N sections: [`track_length_plan`], one run, [`track_length_result`].
pub fn track_length(
    study: &Study,
    sections: u32,
    band: f64,
    runner: &dyn RunCase,
) -> Result<TrackLengthResult, StudiesError> {
    let plan = track_length_plan(study, sections, band)?;
    let runs = run_cases(&plan.cases, runner, 1);
    track_length_result(&plan, runs)
}

impl TrackLengthResult {
    /// Figures 14–17 as text: each CV against the number of sections, and where it settles.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "Track length (paper §4.2, Figures 14-17): {} sections of {} m; settled = within ±{}% of the {}-section value from there on", self.sections, self.section_length_m, 100.0 * self.band, self.sections);
        if let CaseCv::Derailed { derailment } = &self.cv {
            let _ = writeln!(
                out,
                "DERAILED at s = {:.1} m, t = {:.2} s: {}",
                derailment.distance_m, derailment.time_s, derailment.reason
            );
            return out;
        }
        let _ = write!(
            out,
            "{:>2} {:>1}  {:<8} {:>10} {:>9}",
            "i", "j", "CV", "settles[m]", "sections"
        );
        for n in 1..=self.sections {
            let _ = write!(out, " {:>7}", format!("n={n}"));
        }
        out.push('\n');
        for s in &self.series {
            let name_width = s
                .name
                .chars()
                .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
                .count();
            let settles = match (s.settling_length_m, s.settled) {
                (Some(length), true) => format!("{length:.0}"),
                (Some(_), false) => "not yet".to_string(),
                (None, _) => "-".to_string(),
            };
            let _ = write!(
                out,
                "{:>2} {:>1}  {}{} {:>10} {:>9}",
                s.i,
                s.j,
                s.name,
                " ".repeat(8usize.saturating_sub(name_width)),
                settles,
                s.settling_sections
                    .map(|n| n.to_string())
                    .unwrap_or_else(|| "-".into())
            );
            for value in &s.values {
                let _ = write!(out, " {value:>7.3}");
            }
            out.push('\n');
        }
        let show = |v: Option<f64>| {
            v.map(|l| format!("{l:.0} m"))
                .unwrap_or_else(|| "- (not all settled within the run)".into())
        };
        let _ = writeln!(
            out,
            "running safety CVs settled after {}, ride CVs after {}",
            show(self.safety_settling_length_m),
            show(self.ride_settling_length_m)
        );
        out
    }
}
