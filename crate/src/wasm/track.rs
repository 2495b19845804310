//! wasm API of the track model (CONTRACTS.md): the summary of a study's track (length, zones,
//! speed by paper eq. 6, irregularity standard deviations in the D1 band) and its samples for
//! the page's plots of curvature and cant (paper Figure 3) and rail irregularities (Figure 10).

use wasm_bindgen::prelude::*;

use crate::study::{self, report, Study};
use crate::track::Track;

fn no_files(name: &str) -> Result<String, String> {
    Err(format!(
        "the browser cannot read \"{name}\"; embed the record in the study as {{\"kind\": \"samples\", \"s\": [...], \"left_lateral_mm\": [...], ...}}"
    ))
}

fn study_and_track(json: &str) -> Result<(Study, Track), JsError> {
    let study = study::parse_study(json).map_err(|e| JsError::new(&e.to_string()))?;
    let track = report::build_track(&study, &no_files).map_err(|e| JsError::new(&e.to_string()))?;
    Ok((study, track))
}

/// `{length_m, speed_mps, nca_mps2, zones: [{zone, start_m, end_m}], irregularity_std_d1_mm:
/// {left_lateral, left_vertical, right_lateral, right_vertical}}`.
#[wasm_bindgen]
pub fn track_summary(json: &str) -> Result<JsValue, JsError> {
    let (study, track) = study_and_track(json)?;
    let summary =
        report::track_summary(&study, &track).map_err(|e| JsError::new(&e.to_string()))?;
    serde_wasm_bindgen::to_value(&summary).map_err(|e| JsError::new(&e.to_string()))
}

/// `{s_m, x_m, y_m, heading_rad, curvature_per_m, cant_rad, zone, left_lateral_mm,
/// left_vertical_mm, right_lateral_mm, right_vertical_mm}`, arrays of equal length, sampled
/// every `step_m` metres from 0 to the end of the track (the end included).
#[wasm_bindgen]
pub fn track_samples(json: &str, step_m: f64) -> Result<JsValue, JsError> {
    let (_, track) = study_and_track(json)?;
    let samples =
        report::track_samples(&track, step_m).map_err(|e| JsError::new(&format!("step_m: {e}")))?;
    serde_wasm_bindgen::to_value(&samples).map_err(|e| JsError::new(&e.to_string()))
}
