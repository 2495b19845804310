//! Wheel–rail contact (paper §2.3, eq. 2–4): for every wheel two potential contacts — tread
//! and flange (Figure 6) — found online at each evaluation by a minimum-distance search
//! between the wheel surface of revolution and the rail extruded along the track (eq. 2, see
//! [`geometry`]), contact when the indentation is positive (eq. 3), Hertz normal force (the
//! ellipse from a table of the exact solve) with Lankarani–Nikravesh hysteresis damping
//! (eq. 4, [`hertz`]), Polach's creep forces with spin
//! (the paper's reference \[29\], [`polach`]) using Kalker's coefficients ([`kalker`]); and the contact
//! geometry tools of EN 15302: rolling-radius difference Δr(y) and equivalent conicity
//! ([`conicity`]).
//!
//! # Frames and signs (read this before calling [`ContactModel::evaluate`])
//! * **Track frame** — the local track frame at the wheelset's position s: origin on the
//!   track centreline in the running plane (the plane through the tops of both rails), x along
//!   the track in the direction of travel, y to the left, z up, perpendicular to the running
//!   plane (the track's cant φ is part of this frame; gravity must be expressed in it by the
//!   caller). Right-handed.
//! * **Rails**: each rail's upright profile (y negative towards the gauge side, origin on the
//!   crown) is inclined towards the track centre by the rail cant β and placed so that the two
//!   gauge points (14 mm below the top of rail) are `gauge` apart, symmetric about the centre,
//!   with the top of rail at z = 0. Irregularities move a rail rigidly by its lateral (+y) and
//!   vertical (+z) deviation ([`RailState`]), in the track frame for both rails.
//! * **Wheelset pose** ([`WheelsetState`]): lateral displacement y and vertical displacement z
//!   of the axle centre from its nominal height r0 above the running plane (z is the frame
//!   component of the centre minus r0: for S1002/54E1 at 1:40 the rigid rest height is
//!   z = −0.13 mm, because the contact sits on the gauge side of the crown, and the 36.8 kN
//!   load lowers it by another 60 µm; [`conicity::rigid_rest_position`] gives it for any pose)
//!   — roll φ about x and yaw ψ about z relative to the track
//!   frame, with the rotation matrix R = Rz(ψ) Rx(φ) (yaw applied after roll). Positive roll
//!   lifts the left wheel; positive yaw turns the heading to the left. The wheelset's own axle
//!   is R·e_y; the wheels have their flanges inside, flange backs ±flange_back_spacing/2 from
//!   the centre, tape circles ±(flange_back_spacing/2 + tape_circle_offset).
//! * **Rates**: ẏ, ż, φ̇, ψ̇ are rates relative to the track frame; the forward speed V is the
//!   speed of the track frame along the track; `spin` Ω is the wheelset's angular velocity
//!   about its axle (≈ V/r0 > 0 rolling forwards); `track_angular_velocity` is the track
//!   frame's own angular velocity (≈ (dφ_cant/dt, 0, V/R) in a curve). If the frame does not
//!   follow the wheelset exactly, add the wheelset's longitudinal rate relative to the frame to
//!   `forward_speed` (the contact takes the centre at x = 0 of the frame). From these the
//!   absolute velocity of the wheel material at the contact is
//!   `v = V e_x + (0, ẏ, ż) + ω_track × c + ω × (P − c)`, with
//!   `ω = ω_track + ψ̇ e_z + φ̇ Rz(ψ) e_x + Ω R e_y` — the wheelset's absolute velocity and
//!   angular velocity, in track axes. The rail's steel is at rest.
//! * **Irregularities are geometry** ([`RailState`]): a rail displaced by (y_r, z_r) with
//!   slopes (y_r′, z_r′) = d/ds is, over the contact, a straight rail turned by yaw α = atan y_r′
//!   and pitch θ = atan z_r′. The contact search runs in that rail's frame (the wheel's yaw
//!   relative to it is ψ − α; a pitch about the axle leaves the wheel, a body of revolution,
//!   unchanged), and its point, normal and rolling direction are turned back by
//!   R = Rz(α) Ry(−θ) about the wheelset centre — first order in the slopes (≤ 1e-2 for
//!   measured and ERRI track; the dropped terms are of order α², θ², αψ). The rate V·y_r′ at
//!   which the rail seems to move under the advancing wheelset is no velocity of steel: it
//!   enters only through that geometry (the contact point moves ahead by r θ on a rising rail,
//!   and ω × (P − c) then carries the wheel material up with it), never as a slip. The twist
//!   of a transition is the same kind of geometry (a rail at lateral y rises ahead by y·dφ/ds
//!   in the frame at s) but is not modelled: see `docs/creepage-kinematics.md`.
//! * **Contact frame** of each contact: x_c = the rail's direction (track x on a rail without
//!   irregularity), n = unit normal from the rail into the wheel (perpendicular to x_c), y_c =
//!   n × x_c, so (x_c, y_c, n) is right-handed on both wheels (y_c points left and, on the left
//!   wheel, slightly up). The contact angle γ is the angle of n from z, positive towards the
//!   track centre on either wheel: n ≈ (0, −sin γ, cos γ) on the left wheel, (0, sin γ, cos γ)
//!   on the right.
//! * **Creepages** (Kalker): ξ = v·x_c / V, η = v·y_c / V, φ = ω·n / V (1/m), with v the wheel
//!   material's absolute velocity at the contact (the rail's is zero), ω the wheelset's
//!   absolute angular velocity (the rail's is zero; in a curve ω includes the track frame's
//!   V/R, in a transition its cant rate) and V = max(|v_centre,x|, `minimum_rolling_speed`).
//!   The indentation rate is the rate of the geometric gap, −v·n: the relative material
//!   velocity along the normal at the contact of the two surfaces as they lie (points sliding
//!   over the surfaces move tangentially). Derivation and the moving-frame terms one by one:
//!   `docs/creepage-kinematics.md`.
//! * **Forces** returned act **on the wheel** (the reaction on the rail is their opposite):
//!   `creep_forces` (Fx, Fy, spin moment Mz) in the contact frame, `force` = Fx x_c + Fy y_c
//!   + N n in the track frame, `moment` = (P − c) × force + Mz n about the wheelset centre c in
//!   the track frame; the wheelset's resultant sums all four candidates.
//!
//! # Choices where the paper is silent
//! * **Search**: the silhouette reduction of [`geometry`] solves eq. (2) exactly for a rail
//!   that is straight along x over the contact (irregularity wavelengths ≥ 1 m are far longer
//!   than a contact patch). A wheel profile is split at `flange_split` (S1002: −35 mm, where
//!   the flange root begins); each region holds at most one candidate contact (a minimum on
//!   the region boundary belongs to the other region). Its point is not the deepest gap
//!   minimum but the centre of the loaded patch (see [`geometry::PatchNodes`]): S1002 on 54E1
//!   at 1:40 has two or three tread minima within a few µm of each other, whose deepest jumps
//!   by up to 10 mm at lateral shifts of 0.66 mm (Δr 0.14 → 0.61 mm) and 4.3 mm (tread →
//!   throat, contact angle 0.12 → 0.30 rad), while the loaded patch covers them all. The patch
//!   is where the rigid interpenetration exceeds (1 − ε) of the deepest one (ε = 0.55, the
//!   virtual penetration of Kik & Piotrowski, Proc. IMechE F 222, 2008), sampled on fixed nodes
//!   every 1 mm (tread) or 0.5 mm (flange) and weighted by the cube of the excess; its centre
//!   gives the point, normal, rolling radius and creepages, its second moment Hertz's lateral
//!   curvature B, and the deepest interpenetration the indentation δ of eq. (3–4). All of it
//!   is continuous in the wheelset pose, so the integrator's error control converges through
//!   the jumps (with the deepest point, a tolerance change moved the lateral channels by up to
//!   30 %). EN 15302's Δr(y) and equivalent conicity ([`conicity`]) stay rigid (unloaded), as
//!   the standard defines them. Every
//!   local gap minimum of a region (the four deepest) is tracked between evaluations, each
//!   warm-started from its previous coordinate (cache per wheelset); the search
//!   falls back to a global search (2 mm sampling — S1002's distinct gap minima lie several mm
//!   apart — then every sampled local minimum refined to
//!   a root of the slope mismatch within 1 nm)
//!   when the warm start fails or the wheel has moved relative to its rail by more than 0.25 mm
//!   laterally or vertically, 0.5 mrad in roll or 2 mrad in yaw since the last global search —
//!   so a flange minimum that appears while the tread is tracked is found within 0.25 mm of
//!   lateral motion. Near an untracked minimum of the same region (beyond the four deepest) —
//!   or a region without a minimum whose lowest gap lies close above the wheel's contact,
//!   where a new one may be born — the limits shrink with the gap margin (down to 5 µm and
//!   5 µrad), so the warm start neither misses a minimum that overtakes the tracked ones nor a
//!   flange contact being born (property test: warm start = global search over lateral
//!   ±15 mm, yaw ±25 mrad).
//! * **δ̇⁻ for rolling contact** (eq. 4): a rolling contact has no single impact, and an
//!   impact velocity taken from the contact's onset would make the force depend on history
//!   (and be infinite for a wheel placed at rest). δ̇⁻ is therefore a constant characteristic
//!   velocity, `reference_indentation_rate` = 0.1 m/s by default: with e = 0.5 this gives a
//!   viscous coefficient 0.56 N/δ̇⁻ ≈ 2·10⁵ N·s/m at a 36.8 kN wheel load, about 12 % of
//!   critical damping of an unsprung wheel on its Hertz spring. The damped force is clamped at
//!   zero (no adhesion while separating).
//! * **Ellipse and friction load**: the semi-axes follow the elastic part K δ^1.5 (the
//!   indentation geometry); Polach's Q is the damped normal force.
//! * **Curvatures**: A = cos γ_w / (2ρ) (Meusnier) at the patch centre; B from the patch's
//!   second moment, which for a Hertz patch equals (κ_wheel + κ_rail)/2 of the profile
//!   curvatures (those are taken where the patch spans fewer than about three nodes); in
//!   conformal or saddle contact B is held at ≥ 0.05 A.

pub mod conicity;
pub mod geometry;
pub mod hertz;
pub mod kalker;
pub mod polach;
pub mod view;
mod wheelset;
pub mod workload;

pub use geometry::WheelsetGeometry;
pub use polach::CreepForces;
pub use wheelset::{
    Candidate, ContactModel, ContactPoint, ContactSettings, CreepModel, Creepages, RailState,
    WheelContact, WheelsetContact, WheelsetContactCache, WheelsetState,
};

use thiserror::Error;

/// Errors of the contact model's construction and of the geometry tools.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ContactError {
    /// `range` states what the model accepts (e.g. "> 1e9 and < 1e13 Pa").
    #[error("{field}: {value} is out of range (the model accepts {range})")]
    OutOfRange { field: &'static str, value: f64, range: &'static str },
    #[error("no contact found between wheel and rail at lateral shift {lateral_shift_mm} mm (the wheel is off the rail)")]
    NoContact { lateral_shift_mm: f64 },
    #[error("wheelset rest position did not converge at lateral shift {lateral_shift_mm} mm (gap left {left_gap_m} m, right {right_gap_m} m)")]
    RestPositionNotConverged {
        lateral_shift_mm: f64,
        left_gap_m: f64,
        right_gap_m: f64,
    },
}

#[cfg(test)]
mod tests;

/// The 1:20 conical wheel on 54E1 at 1:40 rail cant, standard gauge: the tests' case with
/// Klingel's known kinematic wavelength (reference §8).
#[cfg(test)]
pub(crate) fn cone_contact() -> ContactModel {
    let points: Vec<(f64, f64)> = (0..=120)
        .map(|i| {
            let y = -60.0 + i as f64;
            (y, -y / 20.0)
        })
        .collect();
    let cone = crate::profile::WheelProfile::from_points_mm("cone 1:20", &points, None, 0.0).expect("cone");
    ContactModel::new(cone, crate::profile::RailProfile::uic54_54e1(), WheelsetGeometry::standard(0.45, 40.0), ContactSettings::default()).expect("model")
}
