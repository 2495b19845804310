//! Running speed and non-compensated acceleration in a curve (paper §3.2, eq. 5 and 6):
//! NCA = V²/R · cos φ − g · sin φ, and V(NCA) = sqrt(R (NCA + g sin φ) / cos φ), g = 9.81 m/s².

use super::TrackError;

/// Gravitational acceleration used by the paper, m/s².
pub const GRAVITY: f64 = 9.81;

/// Eq. 5: the lateral acceleration not compensated by the cant, m/s², for speed V (m/s) on a
/// curve of radius R (m) and cant φ (rad).
pub fn non_compensated_acceleration(speed: f64, radius: f64, cant: f64) -> f64 {
    speed * speed / radius * libm::cos(cant) - GRAVITY * libm::sin(cant)
}

/// Eq. 6: the speed (m/s) at which a curve of radius R (m) and cant φ (rad) gives the
/// non-compensated acceleration `nca` (m/s²).
pub fn speed_from_nca(nca: f64, radius: f64, cant: f64) -> Result<f64, TrackError> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(TrackError::Parameter {
            field: "radius",
            value: radius,
            reason: "must be > 0",
        });
    }
    if !(cant.is_finite() && cant.abs() < 0.5 * std::f64::consts::PI) {
        return Err(TrackError::Parameter {
            field: "cant",
            value: cant,
            reason: "must be within ±π/2",
        });
    }
    let squared = radius * (nca + GRAVITY * libm::sin(cant)) / libm::cos(cant);
    if !(squared.is_finite() && squared >= 0.0) {
        return Err(TrackError::Parameter {
            field: "nca",
            value: nca,
            reason: "is below −g·sin(cant): no speed gives it",
        });
    }
    Ok(squared.sqrt())
}
