//! The cases of a study plan as another runner sees them, and their runs handed back: the
//! page's Web Workers and the Python package's Ray tasks run the independent cases of the
//! preliminary studies (screening, track length, sensitivity) themselves, and the native
//! aggregation (`*_result`) takes their runs. Both facades (wasm and Python) use these, so a
//! plan means the same cases and a run the same thing wherever it was made.

use super::track_length::section_length;
use super::{CaseCv, CaseRun, StudiesError, StudyCase};
use crate::objective::RunCost;

/// One case of a plan: its study document (JSON text, run as it stands), track length,
/// V(NCA) and simulated time (length / speed) for a time estimate.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaseView {
    pub name: String,
    pub study: String,
    /// Track length: the section list's length × `track.repeats`, m.
    pub length_m: f64,
    /// V(NCA) of the case (eq. 6), m/s.
    pub speed_mps: f64,
    /// length_m / speed_mps, s.
    pub simulated_s: f64,
}

/// The plan's cases as [`CaseView`]s, in plan order.
pub fn case_views(cases: &[StudyCase]) -> Result<Vec<CaseView>, StudiesError> {
    let mut views = Vec::with_capacity(cases.len());
    for case in cases {
        let study = serde_json::to_string(&case.study).map_err(|e| StudiesError::BadStudy {
            path: format!("case {}", case.name),
            message: e.to_string(),
        })?;
        let length_m = section_length(&case.study) * f64::from(case.study.track.repeats);
        let speed_mps = case
            .study
            .speed_for_nca(case.study.run.nca)
            .map_err(|source| StudiesError::Study { context: format!("case {}", case.name), source })?;
        views.push(CaseView {
            name: case.name.clone(),
            study,
            length_m,
            speed_mps,
            simulated_s: length_m / speed_mps,
        });
    }
    Ok(views)
}

/// One finished case as a runner hands it back.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct CaseRunView {
    pub name: String,
    pub case_cv: CaseCv,
    #[serde(default)]
    pub cost: RunCost,
}

/// The runs in plan order, matched by name; a missing, unknown or repeated name is an error
/// naming `cases[k].name` or the case.
pub fn runs_in_plan_order(
    cases: &[StudyCase],
    given: Vec<CaseRunView>,
) -> Result<Vec<Result<CaseRun, StudiesError>>, String> {
    let mut slots: Vec<Option<CaseRun>> = vec![None; cases.len()];
    for (index, run) in given.into_iter().enumerate() {
        let Some(slot) = cases.iter().position(|c| c.name == run.name) else {
            return Err(format!("cases[{index}].name: \"{}\" is not a case of this plan", run.name));
        };
        if slots.get(slot).is_some_and(Option::is_some) {
            return Err(format!("cases[{index}].name: \"{}\" is given twice", run.name));
        }
        if let Some(entry) = slots.get_mut(slot) {
            *entry = Some((run.case_cv, run.cost));
        }
    }
    cases
        .iter()
        .zip(slots)
        .map(|(case, slot)| slot.map(Ok).ok_or_else(|| format!("cases: no result for case \"{}\"", case.name)))
        .collect()
}
