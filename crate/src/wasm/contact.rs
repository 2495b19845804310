//! wasm facade of the wheel–rail contact (paper §2.3, Figure 6; EN 15302): the wheelset on its
//! rails at a chosen lateral shift with both contact candidates of each wheel, the
//! rolling-radius difference curve with the equivalent conicity, and the contact benchmark's
//! workload for `scripts/bench-contact-wasm.mjs`. Errors are thrown as `JsError` whose message
//! names the study field or the argument.

use wasm_bindgen::prelude::*;

use crate::contact::conicity::{
    equivalent_conicity, rolling_radius_difference as difference_curve, RollMode,
};
use crate::contact::view::contact_geometry_view;
use crate::contact::workload::ContactWorkload;
use crate::contact::{ContactModel, ContactSettings, WheelsetGeometry};
use crate::profile::{RailProfile, WheelProfile};
use crate::study;

fn model_of(study_json: &str) -> Result<ContactModel, JsError> {
    let study = study::parse_study(study_json).map_err(|error| JsError::new(&error.to_string()))?;
    study
        .contact_model()
        .map_err(|error| JsError::new(&error.to_string()))
}

fn to_js<T: serde::Serialize>(value: &T) -> Result<JsValue, JsError> {
    serde_wasm_bindgen::to_value(value).map_err(|error| JsError::new(&error.to_string()))
}

/// The study's wheelset at rest on its rails shifted by `lateral_shift_m` (m, + left, |y| ≤ 20 mm):
/// `{lateral_shift, rest: {vertical, roll, left, right, radius_difference}, left_wheel,
/// right_wheel, left_rail, right_rail: [[y, z], …] (m, track frame), left_tread, left_flange,
/// right_tread, right_flange: {found, gap, wheel_point, rail_point, normal, contact_angle,
/// rolling_radius, …}}`.
#[wasm_bindgen]
pub fn contact_geometry(study_json: &str, lateral_shift_m: f64) -> Result<JsValue, JsError> {
    let model = model_of(study_json)?;
    if !(lateral_shift_m.abs() <= 0.02) {
        return Err(JsError::new(&format!(
            "lateral_shift_m: {lateral_shift_m} is outside ±0.02 m"
        )));
    }
    let view = contact_geometry_view(&model, lateral_shift_m)
        .map_err(|error| JsError::new(&error.to_string()))?;
    to_js(&view)
}

/// Δr(y) of the study's wheel/rail pair (wheelset free to roll) for y = −10 … +10 mm in
/// 0.25 mm steps, and the equivalent conicity (EN 15302 harmonic) at `amplitude_m`:
/// `{amplitude_m, equivalent_conicity, lateral_shift_m: [], radius_difference_m: [],
/// left_contact_angle_rad: [], right_contact_angle_rad: [], left_candidate: [], right_candidate: []}`.
#[wasm_bindgen]
pub fn rolling_radius_difference(study_json: &str, amplitude_m: f64) -> Result<JsValue, JsError> {
    let model = model_of(study_json)?;
    if !(amplitude_m > 0.0 && amplitude_m <= 0.015) {
        return Err(JsError::new(&format!(
            "amplitude_m: {amplitude_m} must be in (0, 0.015] m"
        )));
    }
    let shifts: Vec<f64> = (-40..=40).map(|i| i as f64 * 0.25e-3).collect();
    let curve = difference_curve(&model, &shifts, RollMode::Free)
        .map_err(|error| JsError::new(&error.to_string()))?;
    let conicity = equivalent_conicity(&model, amplitude_m, RollMode::Free)
        .map_err(|error| JsError::new(&error.to_string()))?;
    #[derive(serde::Serialize)]
    struct Curve {
        amplitude_m: f64,
        equivalent_conicity: f64,
        lateral_shift_m: Vec<f64>,
        radius_difference_m: Vec<f64>,
        left_contact_angle_rad: Vec<f64>,
        right_contact_angle_rad: Vec<f64>,
        left_candidate: Vec<crate::contact::Candidate>,
        right_candidate: Vec<crate::contact::Candidate>,
    }
    to_js(&Curve {
        amplitude_m,
        equivalent_conicity: conicity,
        lateral_shift_m: shifts,
        radius_difference_m: curve.iter().map(|p| p.radius_difference).collect(),
        left_contact_angle_rad: curve.iter().map(|p| p.left.contact_angle).collect(),
        right_contact_angle_rad: curve.iter().map(|p| p.right.contact_angle).collect(),
        left_candidate: curve.iter().map(|p| p.left.candidate).collect(),
        right_candidate: curve.iter().map(|p| p.right.candidate).collect(),
    })
}

/// The contact benchmark's workload (see `railopt::contact::workload`), kept between calls so
/// that the caches stay warm as in a simulation.
#[wasm_bindgen]
pub struct ContactBenchmark {
    workload: ContactWorkload,
}

#[wasm_bindgen]
impl ContactBenchmark {
    /// S1002 on 54E1 at 1:40, the paper's wheelset, default contact settings.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Result<ContactBenchmark, JsError> {
        let model = ContactModel::new(
            WheelProfile::s1002(),
            RailProfile::uic54_54e1(),
            WheelsetGeometry::standard(0.45, 40.0),
            ContactSettings::default(),
        )
        .map_err(|error| JsError::new(&error.to_string()))?;
        Ok(ContactBenchmark {
            workload: ContactWorkload::new(model)
                .map_err(|error| JsError::new(&error.to_string()))?,
        })
    }

    /// Runs `evaluations` full evaluations (4 wheelsets × 2 wheels × tread and flange); returns
    /// a checksum (the caller times the call).
    pub fn run(&mut self, evaluations: u32) -> f64 {
        self.workload.run(evaluations as usize)
    }

    /// Global searches done so far.
    pub fn global_searches(&self) -> f64 {
        self.workload.global_searches() as f64
    }
}
