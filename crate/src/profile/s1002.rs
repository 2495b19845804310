//! The S1002 wheel profile of EN 13715 from its exact piecewise definition (sections A–H),
//! coefficients as in the reference data §1 (`shared/reference/wheel-rail-data.md`).
//! Coordinates in the standard are in mm; this module converts to m at its boundary.

use super::ProfilePoint;

/// Defined range, m (flange back at −70 mm to the field side at +60 mm).
pub const RANGE: (f64, f64) = (-0.070, 0.060);

const AB_TO_AI: [f64; 9] = [
    0.0,
    -3.358537058e-2,
    1.565681624e-3,
    -2.810427944e-5,
    5.844240864e-8,
    -1.562379023e-8,
    5.309217349e-15,
    -5.957839843e-12,
    2.646656573e-13,
];
const SECTION_C: [f64; 8] = [
    -4.320221063e3,
    -1.038384026e3,
    -1.065501873e2,
    -6.051367875,
    -2.054332446e-1,
    -4.169739389e-3,
    -4.687195829e-5,
    -2.252755540e-7,
];

/// Polynomial value, first and second derivative by Horner's scheme.
#[inline]
fn poly(coefficients: &[f64], s: f64) -> (f64, f64, f64) {
    let mut p = 0.0;
    let mut dp = 0.0;
    let mut ddp = 0.0;
    for &c in coefficients.iter().rev() {
        ddp = ddp * s + 2.0 * dp;
        dp = dp * s + p;
        p = p * s + c;
    }
    (p, dp, ddp)
}

/// Circle branch `a + sign·sqrt(b² − (s + c)²)` with derivatives (mm).
#[inline]
fn arc(a: f64, b: f64, c: f64, sign: f64, s: f64) -> (f64, f64, f64) {
    let u = (b * b - (s + c) * (s + c)).max(1e-12);
    let root = u.sqrt();
    (
        a + sign * root,
        -sign * (s + c) / root,
        -sign * b * b / (u * root),
    )
}

/// F(S), F'(S), F''(S) in mm, –, 1/mm for S in mm (clamped to the defined range).
fn eval_mm(s: f64) -> (f64, f64, f64) {
    if s >= 32.15796 {
        (1.364323640 - 0.066666667 * s, -0.066666667, 0.0)
    } else if s >= -26.0 {
        poly(&AB_TO_AI, s)
    } else if s >= -35.0 {
        poly(&SECTION_C, s)
    } else if s >= -38.426669071 {
        arc(16.446, 13.0, 26.210665, -1.0, s)
    } else if s >= -39.764473993 {
        (-93.576667419 - 2.747477419 * s, -2.747477419, 0.0)
    } else if s >= -49.662510381 {
        arc(8.834924130, 20.0, 58.558326413, 1.0, s)
    } else if s >= -62.764705882 {
        arc(16.0, 12.0, 55.0, 1.0, s)
    } else {
        arc(9.519259302, 20.5, 49.5, 1.0, s)
    }
}

/// Profile point at lateral coordinate `s` (m). Beyond the field side the last (conical)
/// section continues; beyond the flange back the profile is held at its end value (this part
/// is never searched for contact).
#[inline]
pub fn eval(s: f64) -> ProfilePoint {
    let s_mm = (s * 1e3).clamp(-69.999, 1e9);
    let (f, df, ddf) = eval_mm(s_mm);
    ProfilePoint {
        z: f * 1e-3,
        slope: df,
        second_derivative: ddf * 1e3,
    }
}
