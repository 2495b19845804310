//! Contact geometry functions of EN 15302 (railway applications — wheel/rail contact
//! geometry parameters): the rolling-radius difference Δr(y) of a wheelset on its track and
//! the equivalent conicity γe(ŷ) by the harmonic linearisation of Δr.
//!
//! Δr(y) = r_left − r_right for a rigid wheelset shifted by y (to the left, positive) without
//! yaw, both wheels touching their rails. With [`RollMode::Free`] (the standard's
//! definition) the wheelset's height and roll are solved so that both gaps vanish; with
//! [`RollMode::Neglected`] the wheelset stays level and each wheel touches at its own lowest
//! gap. The equivalent conicity is the first harmonic of Δr over one cycle of a sinusoidal
//! lateral motion of amplitude ŷ:
//! `γe(ŷ) = 1/(2π ŷ) ∫₀^{2π} Δr(ŷ sin ψ) sin ψ dψ` (128 points; exact for Δr = 2γy).

use serde::Serialize;

use super::geometry::{global_minimum, SidePose};
use super::{Candidate, ContactError, ContactModel, WheelsetState};

/// Whether the wheelset may roll when it is shifted laterally.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum RollMode {
    /// Height and roll found so that both wheels touch (EN 15302).
    Free,
    /// Level wheelset; each wheel touches at its lowest gap (the "roll neglected" case).
    Neglected,
}

/// The rigid contact of one wheel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RigidContact {
    pub candidate: Candidate,
    /// Wheel profile coordinate s (m) and rail profile coordinate (m) of the contact.
    pub wheel_profile_coordinate: f64,
    pub rail_profile_coordinate: f64,
    pub rolling_radius: f64,
    pub contact_angle: f64,
    /// Contact point in the track frame (y, z), m.
    pub lateral: f64,
    pub height: f64,
}

/// The rigid rest position of a laterally shifted wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RollingRadiusPoint {
    pub lateral_shift: f64,
    pub vertical: f64,
    pub roll: f64,
    pub left: RigidContact,
    pub right: RigidContact,
    /// r_left − r_right (m).
    pub radius_difference: f64,
}

fn rigid_contact(
    model: &ContactModel,
    pose: &SidePose,
    right: bool,
    lateral_shift: f64,
) -> Result<(f64, RigidContact), ContactError> {
    let frame = model.frame(pose);
    let (lo, hi) = model.wheel.search_range;
    let minimum = global_minimum(&frame, &model.wheel, &model.rail, lo, hi, true).ok_or(
        ContactError::NoContact {
            lateral_shift_mm: lateral_shift * 1e3,
        },
    )?;
    let p = minimum.point;
    if !p.gap.is_finite() {
        return Err(ContactError::NoContact {
            lateral_shift_mm: lateral_shift * 1e3,
        });
    }
    let mirror = if right { -1.0 } else { 1.0 };
    let normal_y = -p.wheel_normal[1];
    let normal_z = -p.wheel_normal[2];
    let contact = RigidContact {
        candidate: if minimum.s >= model.wheel.flange_split {
            Candidate::Tread
        } else {
            Candidate::Flange
        },
        wheel_profile_coordinate: minimum.s,
        rail_profile_coordinate: p.rail_y,
        rolling_radius: p.radius,
        contact_angle: libm::atan2(-normal_y, normal_z),
        lateral: mirror * p.point[1],
        height: p.point[2],
    };
    Ok((p.gap, contact))
}

/// The rest position and rolling radii at lateral shift `lateral_shift` (m, + left).
pub fn rolling_radius_point(
    model: &ContactModel,
    lateral_shift: f64,
    mode: RollMode,
) -> Result<RollingRadiusPoint, ContactError> {
    rigid_rest_position(model, lateral_shift, 0.0, mode)
}

/// The rigid rest position (height and, with [`RollMode::Free`], roll at which both wheels
/// just touch) of a wheelset shifted by `lateral_shift` and yawed by `yaw` (rad).
///
/// Solved as nested one-dimensional problems, robust at the two-point contacts where the gap
/// is only piecewise smooth: for a roll φ, each wheel's touching height z_i(φ) is the root of
/// its (monotone) gap in z; the roll is the root of z_left(φ) − z_right(φ), bracketed and
/// refined by the Illinois method.
pub fn rigid_rest_position(
    model: &ContactModel,
    lateral_shift: f64,
    yaw: f64,
    mode: RollMode,
) -> Result<RollingRadiusPoint, ContactError> {
    let state = WheelsetState {
        lateral: lateral_shift,
        yaw,
        ..WheelsetState::default()
    };
    let pose = |vertical: f64, roll: f64, right: bool| {
        let mut s = state;
        s.vertical = vertical;
        s.roll = roll;
        ContactModel::side_pose(&s, right)
    };
    let cant_cos = libm::cos(model.geometry.rail_cant);
    // height at which one wheel touches, for a given roll
    let touch = |roll: f64, right: bool| -> Result<(f64, RigidContact), ContactError> {
        let mut z = 0.0;
        let (mut gap, mut contact) =
            rigid_contact(model, &pose(z, roll, right), right, lateral_shift)?;
        for _ in 0..40 {
            if gap.abs() < 1e-12 {
                break;
            }
            // ∂gap/∂z = cos β up to the slight lateral drift of the rail coordinate
            z -= gap / cant_cos;
            let next = rigid_contact(model, &pose(z, roll, right), right, lateral_shift)?;
            gap = next.0;
            contact = next.1;
        }
        if gap.abs() > 1e-10 {
            return Err(ContactError::RestPositionNotConverged {
                lateral_shift_mm: lateral_shift * 1e3,
                left_gap_m: if right { f64::NAN } else { gap },
                right_gap_m: if right { gap } else { f64::NAN },
            });
        }
        Ok((z, contact))
    };
    let point = |roll: f64| -> Result<(f64, RigidContact, f64, RigidContact), ContactError> {
        let (zl, cl) = touch(roll, false)?;
        let (zr, cr) = touch(roll, true)?;
        Ok((zl, cl, zr, cr))
    };
    let finish = |roll: f64, p: (f64, RigidContact, f64, RigidContact)| RollingRadiusPoint {
        lateral_shift,
        // the wheelset rests on the wheel that touches first (the higher touching height)
        vertical: p.0.max(p.2),
        roll,
        left: p.1,
        right: p.3,
        radius_difference: p.1.rolling_radius - p.3.rolling_radius,
    };
    match mode {
        RollMode::Neglected => Ok(finish(0.0, point(0.0)?)),
        RollMode::Free => {
            // D(φ) = z_left − z_right decreases with φ (rolling lifts the left wheel off)
            let half = model.geometry.tape_circle_lateral();
            let mut a = 0.0;
            let mut pa = point(a)?;
            let mut fa = pa.0 - pa.2;
            if fa == 0.0 {
                return Ok(finish(a, pa));
            }
            let step0 = fa / half;
            let mut b = a + step0;
            let mut pb = point(b)?;
            let mut fb = pb.0 - pb.2;
            let mut expansions = 0;
            while (fa > 0.0) == (fb > 0.0) {
                expansions += 1;
                if expansions > 30 {
                    return Err(ContactError::RestPositionNotConverged {
                        lateral_shift_mm: lateral_shift * 1e3,
                        left_gap_m: fa,
                        right_gap_m: fb,
                    });
                }
                a = b;
                pa = pb;
                fa = fb;
                b = a + step0 * libm::pow(2.0, expansions as f64);
                pb = point(b)?;
                fb = pb.0 - pb.2;
            }
            let mut side = 0i8;
            for _ in 0..100 {
                if (b - a).abs() < 1e-13 || fb == 0.0 {
                    break;
                }
                let mut c = (a * fb - b * fa) / (fb - fa);
                if !(c > a.min(b) && c < a.max(b)) {
                    c = 0.5 * (a + b);
                }
                let pc = point(c)?;
                let fc = pc.0 - pc.2;
                if (fc > 0.0) == (fb > 0.0) {
                    b = c;
                    pb = pc;
                    fb = fc;
                    if side == 1 {
                        fa *= 0.5;
                    }
                    side = 1;
                } else {
                    a = c;
                    pa = pc;
                    fa = fc;
                    if side == -1 {
                        fb *= 0.5;
                    }
                    side = -1;
                }
                if fc.abs() < 1e-12 {
                    return Ok(finish(c, pc));
                }
            }
            Ok(if fa.abs() < fb.abs() {
                finish(a, pa)
            } else {
                finish(b, pb)
            })
        }
    }
}

/// Δr(y) at each of `lateral_shifts` (m).
pub fn rolling_radius_difference(
    model: &ContactModel,
    lateral_shifts: &[f64],
    mode: RollMode,
) -> Result<Vec<RollingRadiusPoint>, ContactError> {
    lateral_shifts
        .iter()
        .map(|&y| rolling_radius_point(model, y, mode))
        .collect()
}

/// Number of points of the harmonic integral over one period (a multiple of 4).
const HARMONIC_POINTS: usize = 128;

/// Equivalent conicity γe at amplitude `amplitude` (m) by harmonic linearisation of Δr.
pub fn equivalent_conicity(
    model: &ContactModel,
    amplitude: f64,
    mode: RollMode,
) -> Result<f64, ContactError> {
    if !(amplitude > 0.0 && amplitude < 0.05) {
        return Err(ContactError::OutOfRange {
            field: "amplitude",
            value: amplitude,
            range: "> 0 and < 0.05 m",
        });
    }
    // ψ_k = 2π(k + ½)/N; sin ψ is the same for k and N/2 − 1 − k, so one quarter of each
    // half-period suffices (weight 2)
    let n = HARMONIC_POINTS;
    let mut sum = 0.0;
    for k in (0..n / 4).chain(n / 2..3 * n / 4) {
        let psi = 2.0 * core::f64::consts::PI * (k as f64 + 0.5) / n as f64;
        let sine = libm::sin(psi);
        let point = rolling_radius_point(model, amplitude * sine, mode)?;
        sum += 2.0 * point.radius_difference * sine;
    }
    Ok(sum / (n as f64 * amplitude))
}
