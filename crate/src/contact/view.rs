//! The wheelset on its rails at a chosen lateral shift, for drawing (paper Figure 6): the wheel
//! and rail profiles placed in the track frame's (y, z) plane at the rigid rest position (height
//! and roll solved so that both wheels touch), and the tread and flange candidates of both
//! wheels with their gaps.

use serde::Serialize;

use super::conicity::{rigid_rest_position, RollMode, RollingRadiusPoint};
use super::{ContactError, ContactModel, ContactPoint, WheelsetContactCache, WheelsetState};

/// Profiles and contacts in the track frame (m).
#[derive(Debug, Clone, Serialize)]
pub struct ContactGeometryView {
    pub lateral_shift: f64,
    pub rest: RollingRadiusPoint,
    /// Wheel silhouettes (y, z) seen along the track, flange tip to field side.
    pub left_wheel: Vec<[f64; 2]>,
    pub right_wheel: Vec<[f64; 2]>,
    /// Rail heads (y, z), canted and placed on the gauge.
    pub left_rail: Vec<[f64; 2]>,
    pub right_rail: Vec<[f64; 2]>,
    /// Candidates of each wheel (gap ≥ 0 at the rigid rest position; zero where it touches).
    pub left_tread: ContactPoint,
    pub left_flange: ContactPoint,
    pub right_tread: ContactPoint,
    pub right_flange: ContactPoint,
}

/// Spacing of the drawn profile points (m).
const DRAW_STEP: f64 = 0.5e-3;

/// The view at lateral shift `lateral_shift` (m, + left).
pub fn contact_geometry_view(
    model: &ContactModel,
    lateral_shift: f64,
) -> Result<ContactGeometryView, ContactError> {
    if !(lateral_shift.abs() <= 0.02) {
        return Err(ContactError::OutOfRange {
            field: "lateral_shift",
            value: lateral_shift,
            range: "|y| ≤ 0.02 m",
        });
    }
    let rest = rigid_rest_position(model, lateral_shift, 0.0, RollMode::Free)?;
    let state = WheelsetState {
        lateral: lateral_shift,
        vertical: rest.vertical,
        roll: rest.roll,
        ..WheelsetState::default()
    };
    let contact = model.evaluate(&state, &mut WheelsetContactCache::default());
    let mut wheels = [Vec::new(), Vec::new()];
    let mut rails = [Vec::new(), Vec::new()];
    for (index, right) in [false, true].into_iter().enumerate() {
        let mirror = if right { -1.0 } else { 1.0 };
        let frame = model.frame(&ContactModel::side_pose(&state, right));
        let (lo, hi) = model.wheel.curve.range();
        let (lo, hi) = (lo.max(model.wheel.search_range.0 - 0.015), hi);
        let count = ((hi - lo) / DRAW_STEP).floor() as usize;
        for i in 0..=count {
            let p = frame.silhouette(&model.wheel, &model.rail, lo + i as f64 * DRAW_STEP);
            wheels[index].push([mirror * p.point[1], p.point[2]]);
        }
        let (rail_lo, rail_hi) = model.rail.curve.range();
        let (rail_lo, rail_hi) = (rail_lo - 0.004, rail_hi + 0.004);
        let count = ((rail_hi - rail_lo) / DRAW_STEP).floor() as usize;
        for i in 0..=count {
            let y = rail_lo + i as f64 * DRAW_STEP;
            let (ys, zs) =
                model.placement_to_side(frame.rail_origin, y, model.rail.curve.eval(y).z);
            rails[index].push([mirror * ys, zs]);
        }
    }
    let [left_wheel, right_wheel] = wheels;
    let [left_rail, right_rail] = rails;
    Ok(ContactGeometryView {
        lateral_shift,
        rest,
        left_wheel,
        right_wheel,
        left_rail,
        right_rail,
        left_tread: contact.left.tread,
        left_flange: contact.left.flange,
        right_tread: contact.right.tread,
        right_flange: contact.right.flange,
    })
}
