//! `railopt conicity STUDY [--amplitude MM] [--step MM] [--range MM] [--json]`: the contact
//! geometry of the study's wheel/rail pair (EN 15302): the rolling-radius difference Δr(y) of
//! the rigid wheelset free to roll, and the equivalent conicity by harmonic linearisation at
//! the amplitude (default 3 mm). Exit code 2 on an invalid study or argument, 1 when the
//! geometry cannot be computed.

use railopt::contact::conicity::{equivalent_conicity, rolling_radius_difference, RollMode};
use railopt::study;
use std::process::ExitCode;

pub fn run(
    file: &std::path::Path,
    amplitude_mm: f64,
    step_mm: f64,
    range_mm: f64,
    json: bool,
) -> ExitCode {
    for (name, value, ok) in [
        (
            "--amplitude",
            amplitude_mm,
            amplitude_mm > 0.0 && amplitude_mm <= 15.0,
        ),
        ("--step", step_mm, step_mm >= 0.01 && step_mm <= 5.0),
        ("--range", range_mm, range_mm > 0.0 && range_mm <= 20.0),
    ] {
        if !ok || !value.is_finite() {
            eprintln!("error: {name} {value}: out of range (amplitude 0..15 mm, step 0.01..5 mm, range 0..20 mm)");
            return ExitCode::from(2);
        }
    }
    let text = match railopt::study::files::read_limited(file, railopt::study::files::MAX_FILE_BYTES) {
        Ok(text) => text,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(2);
        }
    };
    let study = match study::parse_study(&text) {
        Ok(study) => study,
        Err(error) => {
            eprintln!("error: {}: {error}", file.display());
            return ExitCode::from(2);
        }
    };
    let model = match study.contact_model() {
        Ok(model) => model,
        Err(error) => {
            eprintln!("error: {}: {error}", file.display());
            return ExitCode::from(2);
        }
    };
    let count = (range_mm / step_mm).round() as i64;
    let shifts: Vec<f64> = (-count..=count)
        .map(|i| i as f64 * step_mm * 1e-3)
        .collect();
    let curve = match rolling_radius_difference(&model, &shifts, RollMode::Free) {
        Ok(curve) => curve,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    let conicity = match equivalent_conicity(&model, amplitude_mm * 1e-3, RollMode::Free) {
        Ok(value) => value,
        Err(error) => {
            eprintln!("error: {error}");
            return ExitCode::from(1);
        }
    };
    let cant = model.geometry.rail_cant;
    if json {
        let points: Vec<serde_json::Value> = curve
            .iter()
            .map(|p| {
                serde_json::json!({
                    "lateral_shift_mm": p.lateral_shift * 1e3,
                    "radius_difference_mm": p.radius_difference * 1e3,
                    "left_rolling_radius_m": p.left.rolling_radius,
                    "right_rolling_radius_m": p.right.rolling_radius,
                    "left_contact_angle_rad": p.left.contact_angle,
                    "right_contact_angle_rad": p.right.contact_angle,
                    "left_candidate": p.left.candidate,
                    "right_candidate": p.right.candidate,
                    "left_wheel_coordinate_mm": p.left.wheel_profile_coordinate * 1e3,
                    "right_wheel_coordinate_mm": p.right.wheel_profile_coordinate * 1e3,
                    "roll_rad": p.roll,
                })
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "wheel_profile": model.wheel.name,
                "rail_profile": model.rail.name,
                "rail_cant_rad": cant,
                "nominal_rolling_radius_m": model.geometry.nominal_rolling_radius,
                "method": "EN 15302 harmonic linearisation, wheelset free to roll",
                "amplitude_mm": amplitude_mm,
                "equivalent_conicity": conicity,
                "rolling_radius_difference": points,
            }))
            .unwrap_or_default()
        );
    } else {
        println!(
            "{} on {} at rail cant 1:{:.0}, r0 = {} m",
            model.wheel.name,
            model.rail.name,
            1.0 / libm::tan(cant),
            model.geometry.nominal_rolling_radius
        );
        println!(
            "equivalent conicity at {amplitude_mm} mm amplitude (EN 15302 harmonic): {conicity:.4}"
        );
        println!(
            "{:>8} {:>10} {:>9} {:>9} {:>8} {:>8}",
            "y mm", "Δr mm", "γ left", "γ right", "left", "right"
        );
        for p in &curve {
            println!(
                "{:8.2} {:10.3} {:9.4} {:9.4} {:>8} {:>8}",
                p.lateral_shift * 1e3,
                p.radius_difference * 1e3,
                p.left.contact_angle,
                p.right.contact_angle,
                format!("{:?}", p.left.candidate).to_lowercase(),
                format!("{:?}", p.right.candidate).to_lowercase()
            );
        }
    }
    ExitCode::SUCCESS
}
