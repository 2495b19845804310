//! Wheel and rail cross-section profiles (paper §2.3, Figure 6): the exact S1002 wheel profile
//! of EN 13715, the 54E1 (UIC 54) and 60E1 (UIC 60) rail heads of EN 13674-1 built from their
//! arcs, and profiles imported as (y, z) point lists in mm, validated and interpolated by a
//! cubic spline so that slope and curvature are continuous.
//!
//! # Conventions (SI units, metres)
//! * **Wheel profile**: lateral coordinate `s` along the axle from the nominal tape circle,
//!   positive towards the field side (the flange is at negative `s`, the flange back at
//!   `s = -0.070` for S1002); height `f(s)` positive radially outward, so the wheel radius at
//!   `s` is `r0 + f(s)` (EN 13715 convention; the flange tip has the largest radius).
//! * **Rail profile**: lateral coordinate `y` in the rail's own (upright) frame, negative
//!   towards the gauge side; height `z` positive up; origin at the top of the crown. The track
//!   applies the rail cant.
//!
//! Both are graphs `z(y)` with exact first and second derivatives. Outside the defined range a
//! profile is continued by its end tangent (for the rails this is the 1:20 head flank), so the
//! contact search never reads undefined values.

mod imported;
mod rail_head;
mod s1002;
mod spline;

pub use imported::{parse_points_csv, ProfileKind};
pub use rail_head::RailHead;
pub use spline::CubicSpline;

use thiserror::Error;

/// Errors raised when building or importing a profile.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ProfileError {
    #[error("{profile}: {count} points given, at least {minimum} are needed")]
    TooFewPoints {
        profile: String,
        count: usize,
        minimum: usize,
    },
    #[error("{profile}: point {index} ({y_mm} mm, {z_mm} mm) is not a finite number")]
    NotFinite {
        profile: String,
        index: usize,
        y_mm: f64,
        z_mm: f64,
    },
    #[error("{profile}: the points span {span_mm} mm laterally; a {kind} profile spans {min_mm}..{max_mm} mm — are the coordinates in mm?")]
    UnitsOutOfRange {
        profile: String,
        kind: &'static str,
        span_mm: f64,
        min_mm: f64,
        max_mm: f64,
    },
    #[error("{profile}: point {index} lies at {value_mm} mm, outside ±{limit_mm} mm — are the coordinates in mm?")]
    CoordinateOutOfRange {
        profile: String,
        index: usize,
        value_mm: f64,
        limit_mm: f64,
    },
    #[error("{profile}: points {first} and {second} coincide")]
    DuplicatePoint {
        profile: String,
        first: usize,
        second: usize,
    },
    #[error("{profile}: the polyline crosses itself (segment {first}–{} crosses segment {second}–{})", first + 1, second + 1)]
    SelfIntersection {
        profile: String,
        first: usize,
        second: usize,
    },
    #[error("{profile}: points are not ordered by increasing y: point {index} has y = {y_mm} mm after {previous_mm} mm")]
    NotOrdered {
        profile: String,
        index: usize,
        y_mm: f64,
        previous_mm: f64,
    },
    #[error("line {line}: {message}")]
    Csv { line: usize, message: String },
    #[error("{profile}: smoothing length {smoothing_mm} mm must be within 0..5 mm")]
    SmoothingOutOfRange { profile: String, smoothing_mm: f64 },
    #[error(
        "{profile}: flange split {split_mm} mm lies outside the profile ({min_mm}..{max_mm} mm)"
    )]
    SplitOutOfRange {
        profile: String,
        split_mm: f64,
        min_mm: f64,
        max_mm: f64,
    },
}

/// Height, slope and second derivative of a profile graph at one lateral coordinate (m, –, 1/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    pub z: f64,
    pub slope: f64,
    pub second_derivative: f64,
}

impl ProfilePoint {
    /// Signed curvature of the graph, positive where the profile bulges in +z direction
    /// (`-z'' / (1 + z'^2)^1.5`): a rail crown has positive curvature 1/R.
    pub fn convex_curvature(&self) -> f64 {
        let q = 1.0 + self.slope * self.slope;
        -self.second_derivative / (q * q.sqrt())
    }
}

/// A profile curve `z(y)` (all lengths in m).
#[derive(Debug, Clone, PartialEq)]
pub enum ProfileCurve {
    /// The S1002 wheel profile, EN 13715, exact piecewise definition (reference §1).
    S1002,
    /// A rail head built from its arcs (reference §2).
    RailHead(RailHead),
    /// Imported points interpolated by a natural cubic spline.
    Spline(CubicSpline),
}

impl ProfileCurve {
    /// Evaluates height, slope and second derivative at `y` (m). Outside the defined range the
    /// curve continues along its end tangent.
    #[inline]
    pub fn eval(&self, y: f64) -> ProfilePoint {
        match self {
            ProfileCurve::S1002 => s1002::eval(y),
            ProfileCurve::RailHead(head) => head.eval(y),
            ProfileCurve::Spline(spline) => spline.eval(y),
        }
    }

    /// The height of [`Self::eval`] alone (same bits), cheaper for a rail head.
    #[inline]
    pub fn height(&self, y: f64) -> f64 {
        match self {
            ProfileCurve::RailHead(head) => head.height(y),
            _ => self.eval(y).z,
        }
    }

    /// Lateral range (m) over which the curve is defined by data.
    pub fn range(&self) -> (f64, f64) {
        match self {
            ProfileCurve::S1002 => s1002::RANGE,
            ProfileCurve::RailHead(head) => head.range(),
            ProfileCurve::Spline(spline) => spline.range(),
        }
    }
}

/// A wheel profile ready for the contact search.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelProfile {
    pub name: String,
    pub curve: ProfileCurve,
    /// Lateral coordinate (m) separating the tread candidate (s ≥ split) from the flange
    /// candidate (s < split) — the paper's "two sets of nodal points" (§2.3).
    pub flange_split: f64,
    /// Lateral range (m) searched for contact: from just beyond the flange tip (the flange back
    /// never meets its own rail) to the field-side end.
    pub search_range: (f64, f64),
}

impl WheelProfile {
    /// The S1002 profile; tread/flange split at s = −35 mm (junction of sections C and D, where
    /// the flange root begins), so that the two-point contact of the jump from the throat to the
    /// flange flank (S1002 on 54E1/60E1, at about the flangeway clearance) is carried by the two
    /// candidates; contact searched from the flange tip (s = −55 mm) to s = +60 mm.
    pub fn s1002() -> WheelProfile {
        WheelProfile {
            name: "S1002".to_string(),
            curve: ProfileCurve::S1002,
            flange_split: -0.035,
            search_range: (-0.055, 0.060),
        }
    }

    /// A wheel profile from points (mm, EN 13715 convention: y from the tape circle positive to
    /// the field side, z radial height positive outward). The contact is searched from the
    /// flange tip (the point of largest z) to the field-side end. `flange_split_mm`, when not
    /// given, is placed where the profile slope first exceeds tan 40° going from the tape circle
    /// towards the flange — for S1002 this falls at the flange root, close to −35 mm.
    ///
    /// `smoothing_mm` is the smoothing length (mm) of Reinsch's smoothing spline: 0 interpolates;
    /// a measured profile's noise (a few µm) needs ~1 mm, because an interpolant's curvature —
    /// which sets the Hertz ellipse — amplifies noise by 1/h².
    pub fn from_points_mm(
        name: &str,
        points_mm: &[(f64, f64)],
        flange_split_mm: Option<f64>,
        smoothing_mm: f64,
    ) -> Result<WheelProfile, ProfileError> {
        let spline = imported::build(name, points_mm, ProfileKind::Wheel, smoothing_mm)?;
        let (lo, hi) = spline.range();
        // flange tip = highest point
        let mut tip = lo;
        let mut tip_z = f64::NEG_INFINITY;
        for (y, z) in spline.knots() {
            if z > tip_z {
                tip_z = z;
                tip = y;
            }
        }
        let split = match flange_split_mm {
            Some(mm) => {
                let split = mm * 1e-3;
                if !(split > tip && split < hi) {
                    return Err(ProfileError::SplitOutOfRange {
                        profile: name.to_string(),
                        split_mm: mm,
                        min_mm: tip * 1e3,
                        max_mm: hi * 1e3,
                    });
                }
                split
            }
            None => {
                let mut split = tip;
                let mut y = 0.0f64.clamp(tip, hi);
                while y > tip {
                    if spline.eval(y).slope < -0.839 {
                        split = y;
                        break;
                    }
                    y -= 1e-4;
                }
                split
            }
        };
        let _ = lo;
        Ok(WheelProfile {
            name: name.to_string(),
            curve: ProfileCurve::Spline(spline),
            flange_split: split,
            search_range: (tip, hi),
        })
    }
}

/// A rail head profile ready for the contact search (upright; the track applies the cant).
#[derive(Debug, Clone, PartialEq)]
pub struct RailProfile {
    pub name: String,
    pub curve: ProfileCurve,
}

impl RailProfile {
    pub fn uic54_54e1() -> RailProfile {
        RailProfile {
            name: "54E1".to_string(),
            curve: ProfileCurve::RailHead(RailHead::e54e1()),
        }
    }
    pub fn uic60_60e1() -> RailProfile {
        RailProfile {
            name: "60E1".to_string(),
            curve: ProfileCurve::RailHead(RailHead::e60e1()),
        }
    }
    /// A rail profile from points (mm; y negative to the gauge side, z up, origin on the crown),
    /// `smoothing_mm` as for [`WheelProfile::from_points_mm`].
    pub fn from_points_mm(
        name: &str,
        points_mm: &[(f64, f64)],
        smoothing_mm: f64,
    ) -> Result<RailProfile, ProfileError> {
        Ok(RailProfile {
            name: name.to_string(),
            curve: ProfileCurve::Spline(imported::build(
                name,
                points_mm,
                ProfileKind::Rail,
                smoothing_mm,
            )?),
        })
    }
}

#[cfg(test)]
mod tests;
