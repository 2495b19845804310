//! Import of wheel and rail profiles given as (y, z) point lists in mm: parsing of a two-column
//! CSV, validation (enough points, finite numbers, plausible range in mm, no repeated point, no
//! self-intersection, ordered by increasing y) and conversion to a C² cubic spline in metres.

use super::{CubicSpline, ProfileError};

/// Whether a point list describes a wheel or a rail: sets the plausible lateral span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileKind {
    Wheel,
    Rail,
}

/// Fewest points accepted: a real profile needs dozens; ten still lets a spline resolve a
/// flange or a gauge corner crudely.
pub const MINIMUM_POINTS: usize = 10;

impl ProfileKind {
    fn name(self) -> &'static str {
        match self {
            ProfileKind::Wheel => "wheel",
            ProfileKind::Rail => "rail",
        }
    }
    /// Plausible lateral span in mm (a wheel profile is ~130 mm wide, a rail head ~70 mm).
    fn span_mm(self) -> (f64, f64) {
        match self {
            ProfileKind::Wheel => (40.0, 200.0),
            ProfileKind::Rail => (20.0, 160.0),
        }
    }
}

/// Parses a CSV of `y,z` in mm, one point a line. Blank lines and lines starting with `#` are
/// skipped; a first line whose fields are not numbers is taken as a header.
pub fn parse_points_csv(text: &str) -> Result<Vec<(f64, f64)>, ProfileError> {
    let mut points = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = trimmed.split([',', ';', '\t']).map(str::trim).collect();
        if fields.len() < 2 {
            return Err(ProfileError::Csv {
                line,
                message: format!("expected two columns \"y,z\", found {}", fields.len()),
            });
        }
        let y = fields[0].parse::<f64>();
        let z = fields[1].parse::<f64>();
        match (y, z) {
            (Ok(y), Ok(z)) => points.push((y, z)),
            _ if points.is_empty()
                && fields[0].parse::<f64>().is_err()
                && fields[1].parse::<f64>().is_err() =>
            {
                // header line
            }
            (Err(_), _) => {
                return Err(ProfileError::Csv {
                    line,
                    message: format!("column \"y\": {:?} is not a number", fields[0]),
                })
            }
            (_, Err(_)) => {
                return Err(ProfileError::Csv {
                    line,
                    message: format!("column \"z\": {:?} is not a number", fields[1]),
                })
            }
        }
    }
    Ok(points)
}

fn segments_cross(p1: (f64, f64), p2: (f64, f64), q1: (f64, f64), q2: (f64, f64)) -> bool {
    let orient = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| {
        (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
    };
    let d1 = orient(q1, q2, p1);
    let d2 = orient(q1, q2, p2);
    let d3 = orient(p1, p2, q1);
    let d4 = orient(p1, p2, q2);
    ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
}

/// Validates a point list (mm) and returns the spline in m, interpolating when `smoothing_mm`
/// is 0, else Reinsch's smoothing spline with that smoothing length (mm).
pub(crate) fn build(
    profile: &str,
    points_mm: &[(f64, f64)],
    kind: ProfileKind,
    smoothing_mm: f64,
) -> Result<CubicSpline, ProfileError> {
    let name = || profile.to_string();
    if points_mm.len() < MINIMUM_POINTS {
        return Err(ProfileError::TooFewPoints {
            profile: name(),
            count: points_mm.len(),
            minimum: MINIMUM_POINTS,
        });
    }
    for (index, &(y, z)) in points_mm.iter().enumerate() {
        if !y.is_finite() || !z.is_finite() {
            return Err(ProfileError::NotFinite {
                profile: name(),
                index,
                y_mm: y,
                z_mm: z,
            });
        }
    }
    let (min_y, max_y) = points_mm
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(y, _)| {
            (lo.min(y), hi.max(y))
        });
    let span = max_y - min_y;
    let (min_span, max_span) = kind.span_mm();
    if span < min_span || span > max_span {
        return Err(ProfileError::UnitsOutOfRange {
            profile: name(),
            kind: kind.name(),
            span_mm: span,
            min_mm: min_span,
            max_mm: max_span,
        });
    }
    const LIMIT_MM: f64 = 250.0;
    for (index, &(y, z)) in points_mm.iter().enumerate() {
        for value in [y, z] {
            if value.abs() > LIMIT_MM {
                return Err(ProfileError::CoordinateOutOfRange {
                    profile: name(),
                    index,
                    value_mm: value,
                    limit_mm: LIMIT_MM,
                });
            }
        }
    }
    for i in 1..points_mm.len() {
        let (a, b) = (points_mm[i - 1], points_mm[i]);
        if (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9 {
            return Err(ProfileError::DuplicatePoint {
                profile: name(),
                first: i - 1,
                second: i,
            });
        }
    }
    let n = points_mm.len();
    for i in 0..n - 1 {
        for j in i + 2..n - 1 {
            if segments_cross(
                points_mm[i],
                points_mm[i + 1],
                points_mm[j],
                points_mm[j + 1],
            ) {
                return Err(ProfileError::SelfIntersection {
                    profile: name(),
                    first: i,
                    second: j,
                });
            }
        }
    }
    for i in 1..n {
        if points_mm[i].0 <= points_mm[i - 1].0 {
            return Err(ProfileError::NotOrdered {
                profile: name(),
                index: i,
                y_mm: points_mm[i].0,
                previous_mm: points_mm[i - 1].0,
            });
        }
    }
    let y = points_mm.iter().map(|p| p.0 * 1e-3).collect();
    let z = points_mm.iter().map(|p| p.1 * 1e-3).collect();
    if !(smoothing_mm >= 0.0 && smoothing_mm <= 5.0) {
        return Err(ProfileError::SmoothingOutOfRange {
            profile: name(),
            smoothing_mm,
        });
    }
    Ok(CubicSpline::smoothing(y, z, smoothing_mm * 1e-3))
}
