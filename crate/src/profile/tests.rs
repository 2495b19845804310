use super::*;

/// Reference data §1 self-checks: F(S) in mm at given S in mm.
#[test]
fn s1002_matches_reference_self_checks() {
    let cases: [(f64, f64); 8] = [
        (-10.0, 0.5228),
        (-20.0, 1.5966),
        (-30.0, 3.9216),
        (-40.0, 16.29),
        (-45.0, 23.54),
        (10.0, -0.2084),
        (20.0, -0.3118),
        (-55.0, 28.0),
    ];
    for (s_mm, f_mm) in cases {
        let got = ProfileCurve::S1002.eval(s_mm * 1e-3).z * 1e3;
        let tolerance = if f_mm.abs() > 10.0 { 0.01 } else { 1e-4 };
        assert!(
            (got - f_mm).abs() < tolerance,
            "S1002 F({s_mm}) = {got} mm, reference {f_mm} mm"
        );
    }
}

/// Reference §1: the sections join within about 1e-4 mm; slopes join too (a smooth profile).
#[test]
fn s1002_sections_join_continuously() {
    for junction_mm in [
        32.15796,
        -26.0,
        -35.0,
        -38.426669071,
        -39.764473993,
        -49.662510381,
        -62.764705882,
    ] {
        let s = junction_mm * 1e-3;
        let left = ProfileCurve::S1002.eval(s - 1e-9);
        let right = ProfileCurve::S1002.eval(s + 1e-9);
        assert!(
            (left.z - right.z).abs() < 2e-7,
            "S1002 jump {} m at S = {junction_mm} mm",
            left.z - right.z
        );
        assert!(
            (left.slope - right.slope).abs() < 2e-3,
            "S1002 slope jump {} vs {} at S = {junction_mm} mm",
            left.slope,
            right.slope
        );
    }
}

/// Reference §2: the arcs meet at the tabulated points and the R13 ends on the 1:20 flank at
/// the half head width.
#[test]
fn rail_heads_meet_their_tabulated_junctions() {
    let cases = [
        (
            RailHead::e54e1(),
            [(-10.012, -0.167), (-24.864, -2.065), (-35.000, -14.100)],
        ),
        (
            RailHead::e60e1(),
            [(-10.228, -0.174), (-26.027, -2.303), (-36.000, -14.300)],
        ),
    ];
    for (head, points) in cases {
        for (y_mm, z_mm) in points {
            let got = head.eval(y_mm * 1e-3).z * 1e3;
            assert!(
                (got - z_mm).abs() < 0.01,
                "rail z({y_mm}) = {got} mm, table {z_mm} mm"
            );
            let mirrored = head.eval(-y_mm * 1e-3).z * 1e3;
            assert!(
                (mirrored - got).abs() < 1e-12,
                "rail not symmetric at {y_mm} mm"
            );
        }
        let (_, hi) = head.range();
        let flank = head.eval(-hi).slope;
        assert!(
            (flank - 20.0).abs() < 0.5,
            "flank slope at the R13 end {flank}, expected 1:20 (20)"
        );
        assert!(
            (head.eval(0.0).convex_curvature() - 1.0 / 0.3).abs() < 1e-9,
            "crown curvature"
        );
        assert!(
            (head.eval(-0.030).convex_curvature() - 1.0 / 0.013).abs() < 1e-6,
            "gauge corner curvature"
        );
    }
}

fn s1002_points_mm(step_mm: f64) -> Vec<(f64, f64)> {
    let mut points = Vec::new();
    let mut s = -60.0;
    while s <= 60.0 + 1e-9 {
        points.push((s, ProfileCurve::S1002.eval(s * 1e-3).z * 1e3));
        s += step_mm;
    }
    points
}

/// An S1002 sampled every 0.5 mm and re-imported reproduces the exact profile (interpolation
/// error of a cubic spline ~ h⁴ f''''), and slope and curvature are continuous at the knots.
#[test]
fn imported_profile_reproduces_sampled_s1002() {
    let wheel = WheelProfile::from_points_mm("sampled S1002", &s1002_points_mm(0.5), None, 0.0)
        .expect("valid profile");
    for s_mm in [-50.0, -42.0, -30.2, -10.3, 0.0, 12.7, 40.1] {
        let exact = ProfileCurve::S1002.eval(s_mm * 1e-3);
        let got = wheel.curve.eval(s_mm * 1e-3);
        assert!(
            (exact.z - got.z).abs() < 2e-6,
            "z at {s_mm} mm: spline {} exact {}",
            got.z,
            exact.z
        );
        assert!(
            (exact.slope - got.slope).abs() < 0.02 * (1.0 + exact.slope.abs()),
            "slope at {s_mm}: {} vs {}",
            got.slope,
            exact.slope
        );
    }
    // continuity of slope and curvature across a knot
    let knot = -30.0e-3;
    let (a, b) = (
        wheel.curve.eval(knot - 1e-10),
        wheel.curve.eval(knot + 1e-10),
    );
    assert!(
        (a.slope - b.slope).abs() < 1e-6
            && (a.second_derivative - b.second_derivative).abs() < 1e-3,
        "C² at a knot: {a:?} {b:?}"
    );
    // the automatic split lands at the flange root near S1002's −35 mm
    assert!(
        wheel.flange_split < -0.032 && wheel.flange_split > -0.037,
        "automatic flange split {} m",
        wheel.flange_split
    );
    assert!(
        (wheel.search_range.0 + 0.055).abs() < 1e-3,
        "flange tip found at {} m",
        wheel.search_range.0
    );
}

#[test]
fn bad_profiles_are_refused_with_clear_errors() {
    let good = s1002_points_mm(2.0);
    // too few points
    let error = WheelProfile::from_points_mm("w", &good[..5], None, 0.0).unwrap_err();
    assert!(
        matches!(error, ProfileError::TooFewPoints { count: 5, .. }),
        "{error}"
    );
    // metres instead of mm
    let metres: Vec<(f64, f64)> = good.iter().map(|&(y, z)| (y * 1e-3, z * 1e-3)).collect();
    let error = WheelProfile::from_points_mm("w", &metres, None, 0.0).unwrap_err();
    assert!(
        matches!(error, ProfileError::UnitsOutOfRange { .. }),
        "{error}"
    );
    assert!(error.to_string().contains("in mm"), "{error}");
    // a loop: reverse a stretch in the middle so the polyline crosses itself
    let mut looped = good.clone();
    looped.swap(20, 23);
    let error = WheelProfile::from_points_mm("w", &looped, None, 0.0).unwrap_err();
    assert!(
        matches!(error, ProfileError::SelfIntersection { .. }),
        "{error}"
    );
    // unordered but not crossing: a backwards step
    let mut backwards = good.clone();
    backwards[30].0 = backwards[29].0 - 0.5;
    backwards[30].1 = backwards[29].1 + 3.0;
    let error = WheelProfile::from_points_mm("w", &backwards, None, 0.0).unwrap_err();
    assert!(
        matches!(
            error,
            ProfileError::NotOrdered { index: 30, .. } | ProfileError::SelfIntersection { .. }
        ),
        "{error}"
    );
    // repeated point
    let mut repeated = good.clone();
    repeated[12] = repeated[11];
    let error = WheelProfile::from_points_mm("w", &repeated, None, 0.0).unwrap_err();
    assert!(
        matches!(
            error,
            ProfileError::DuplicatePoint {
                first: 11,
                second: 12,
                ..
            }
        ),
        "{error}"
    );
    // not finite
    let mut nan = good.clone();
    nan[3].1 = f64::NAN;
    assert!(matches!(
        WheelProfile::from_points_mm("w", &nan, None, 0.0).unwrap_err(),
        ProfileError::NotFinite { index: 3, .. }
    ));
    // CSV errors name the line and column
    let error = parse_points_csv("y,z\n1,2\n3,abc\n").unwrap_err();
    assert_eq!(
        error.to_string(),
        "line 3: column \"z\": \"abc\" is not a number"
    );
}

#[test]
fn csv_points_parse_with_header_and_comments() {
    let points = parse_points_csv("# measured\ny_mm,z_mm\n-1.5, 2\n\n3;4\n").expect("parses");
    assert_eq!(points, vec![(-1.5, 2.0), (3.0, 4.0)]);
}

/// Measured profiles carry noise of a few µm. Interpolating it makes the curvature (which sets
/// the Hertz ellipse) noisy by ~noise/h²; Reinsch's smoothing spline with a 1.5 mm smoothing
/// length restores it (expected curvature noise σ √(h/b)/b² ≈ 1.7 µm · 0.4 / 2.25 mm² ≈ 0.3 1/m):
/// S1002 sampled every 0.25 mm with ±3 µm uniform noise, curvature on the tread compared with
/// the exact profile's.
#[test]
fn smoothing_spline_removes_measurement_noise_from_curvature() {
    use rand_core::{RngCore, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let noisy: Vec<(f64, f64)> = s1002_points_mm(0.25)
        .into_iter()
        .map(|(y, z)| {
            let unit = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            (y, z + (unit - 0.5) * 0.006)
        })
        .collect();
    let interpolated = WheelProfile::from_points_mm("noisy", &noisy, None, 0.0).expect("valid");
    let smoothed = WheelProfile::from_points_mm("noisy", &noisy, None, 1.5).expect("valid");
    let mut worst_interpolated: f64 = 0.0;
    let mut worst_smoothed: f64 = 0.0;
    let mut worst_height: f64 = 0.0;
    for i in 0..=60 {
        let s = (-20.0 + i as f64 * 0.5) * 1e-3;
        let exact = ProfileCurve::S1002.eval(s);
        worst_interpolated = worst_interpolated
            .max((interpolated.curve.eval(s).convex_curvature() - exact.convex_curvature()).abs());
        worst_smoothed = worst_smoothed
            .max((smoothed.curve.eval(s).convex_curvature() - exact.convex_curvature()).abs());
        worst_height = worst_height.max((smoothed.curve.eval(s).z - exact.z).abs());
    }
    assert!(
        worst_smoothed < 0.2 * worst_interpolated,
        "curvature error smoothed {worst_smoothed} 1/m vs interpolated {worst_interpolated} 1/m"
    );
    println!("curvature error on the tread: interpolated {worst_interpolated:.1} 1/m, smoothed {worst_smoothed:.2} 1/m; height error {:.2} µm", worst_height * 1e6);
    assert!(
        worst_smoothed < 1.0,
        "curvature error {worst_smoothed} 1/m (tread curvatures are ~3 1/m)"
    );
    assert!(worst_height < 5e-6, "height error {worst_height} m");
    let error = WheelProfile::from_points_mm("noisy", &noisy, None, 50.0).unwrap_err();
    assert!(
        matches!(error, ProfileError::SmoothingOutOfRange { .. }),
        "{error}"
    );
}
