//! Track model tests (paper §2.2, §3.2 eq. 5–6, §4.1 Table 4, Table 8; reference §6, §8).
#![cfg(not(target_arch = "wasm32"))]

use railopt::study::{self, report};
use railopt::track::irregularity::{self, parse_measured_csv, Component};
use railopt::track::{
    non_compensated_acceleration, speed_from_nca, IrregularitySpec, Section, Spectrum, Track,
    TrackDefinition, TrackError, Zone,
};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

const CANT_5_DEG: f64 = 5.0 * std::f64::consts::PI / 180.0;

fn t1_definition(repeats: u32) -> TrackDefinition {
    let study = study::default_study();
    let mut definition = study.track_definition(&|_| Err("no files".into())).unwrap();
    definition.repeats = repeats;
    definition
}

/// Paper Table 8 (and reference §8): R = 1000 m, cant 5°: NCA 0, 0.5, 0.625 m/s² give
/// 29.30, 36.88, 38.54 m/s; eq. 5 inverts eq. 6.
#[test]
fn speed_from_nca_reproduces_table_8() {
    for (nca, published) in [(0.0, 29.30), (0.5, 36.88), (0.625, 38.54)] {
        let speed = speed_from_nca(nca, 1000.0, CANT_5_DEG).unwrap();
        assert!(
            (speed - published).abs() < 0.005,
            "NCA {nca}: {speed:.4} m/s vs Table 8 {published} m/s"
        );
        let back = non_compensated_acceleration(speed, 1000.0, CANT_5_DEG);
        assert!(
            (back - nca).abs() < 1e-12,
            "eq. 5 of eq. 6: {back} vs {nca}"
        );
    }
    // Reference §8 balance speeds for 5° cant.
    for (radius, published) in [(500.0, 20.7), (200.0, 13.1)] {
        let speed = speed_from_nca(0.0, radius, CANT_5_DEG).unwrap();
        assert!(
            (speed - published).abs() < 0.05,
            "R {radius}: {speed:.3} vs {published} m/s"
        );
    }
    assert!(matches!(
        speed_from_nca(-1.0, 1000.0, CANT_5_DEG),
        Err(TrackError::Parameter { field: "nca", .. })
    ));
}

/// Paper §2.2, Figure 3: curvature and cant are continuous everywhere and linear in s in the
/// transitions (T1: 0 → 1/1000 1/m and 0 → 5° over 25 m).
#[test]
fn curvature_and_cant_are_continuous_and_linear_in_transitions() {
    let track = Track::build(&t1_definition(2)).unwrap();
    let eps = 1e-9;
    for boundary in [50.0, 75.0, 175.0, 200.0, 250.0, 300.0, 325.0, 425.0, 450.0] {
        let (before, after) = (track.at(boundary - eps), track.at(boundary + eps));
        assert!(
            (before.curvature - after.curvature).abs() < 1e-12,
            "curvature jumps at {boundary}: {} vs {}",
            before.curvature,
            after.curvature
        );
        assert!(
            (before.cant - after.cant).abs() < 1e-10,
            "cant jumps at {boundary}: {} vs {}",
            before.cant,
            after.cant
        );
        assert!(
            (before.heading - after.heading).abs() < 1e-10,
            "heading jumps at {boundary}"
        );
        assert!(
            (before.x - after.x).abs() < 1e-8 && (before.y - after.y).abs() < 1e-8,
            "position jumps at {boundary}"
        );
    }
    for (start, k0, k1, c0, c1) in [
        (50.0, 0.0, 1e-3, 0.0, CANT_5_DEG),
        (175.0, 1e-3, 0.0, CANT_5_DEG, 0.0),
    ] {
        for i in 0..=100 {
            let u = 25.0 * i as f64 / 100.0;
            let point = track.at(start + u);
            let (k, c) = (k0 + (k1 - k0) * u / 25.0, c0 + (c1 - c0) * u / 25.0);
            assert!(
                (point.curvature - k).abs() < 1e-15,
                "s {}: curvature {} vs linear {k}",
                start + u,
                point.curvature
            );
            assert!(
                (point.cant - c).abs() < 1e-15,
                "s {}: cant {} vs linear {c}",
                start + u,
                point.cant
            );
            if i < 100 {
                assert_eq!(point.curvature_rate, (k1 - k0) / 25.0, "s {}", start + u);
            }
            if i > 0 && i < 100 {
                assert_eq!(point.zone, Zone::Transition);
            }
        }
    }
}

/// dθ/ds = κ: the heading after one T1 section equals ∫κ ds, here by the trapezoidal rule on a
/// 1 cm grid (exact for the piecewise-linear curvature, the kinks lie on the grid), and the
/// closed form 2 · 25/2 · 1e-3 + 100 · 1e-3 = 0.125 rad.
#[test]
fn heading_after_one_t1_section_is_the_integral_of_curvature() {
    let track = Track::build(&t1_definition(1)).unwrap();
    let steps = 25_000;
    let h = 250.0 / steps as f64;
    let mut integral = 0.0;
    for i in 0..steps {
        integral +=
            0.5 * h * (track.at(h * i as f64).curvature + track.at(h * (i + 1) as f64).curvature);
    }
    let heading = track.at(250.0).heading;
    assert!(
        (heading - integral).abs() < 1e-12,
        "heading {heading} vs ∫κ ds {integral}"
    );
    assert!(
        (heading - 0.125).abs() < 1e-14,
        "heading {heading} vs closed form 0.125 rad"
    );
}

/// The position on a circular curve is the circle's closed form, x = R sin(s/R),
/// y = R (1 − cos(s/R)) from the origin heading +x; after a full circle it is back at the origin.
#[test]
fn position_on_a_full_curve_is_the_circle() {
    let radius = 200.0;
    let circumference = 2.0 * std::f64::consts::PI * radius;
    let definition = TrackDefinition {
        sections: vec![Section::Curve {
            length: circumference,
            curvature: 1.0 / radius,
            cant: CANT_5_DEG,
        }],
        repeats: 1,
        gauge: 1.435,
        rail_cant: libm::atan(1.0 / 40.0),
        irregularities: IrregularitySpec::None,
    };
    let track = Track::build(&definition).unwrap();
    for i in 0..=64 {
        let s = circumference * i as f64 / 64.0;
        let point = track.at(s);
        let (x, y) = (
            radius * (s / radius).sin(),
            radius * (1.0 - (s / radius).cos()),
        );
        assert!(
            (point.x - x).abs() < 1e-9 && (point.y - y).abs() < 1e-9,
            "s {s}: ({}, {}) vs circle ({x}, {y})",
            point.x,
            point.y
        );
    }
    let end = track.at(circumference);
    assert!(
        end.x.abs() < 1e-9 && end.y.abs() < 1e-9,
        "after a full circle: ({}, {})",
        end.x,
        end.y
    );
}

/// The clothoid positions (Gauss–Legendre from knots) against an independent composite Simpson
/// integration of (cos θ, sin θ) with θ from the closed form, over a T3 section (R = 200 m).
#[test]
fn clothoid_position_matches_independent_integration() {
    let mut study = study::scenario_study("T3").unwrap();
    study.track.repeats = 1;
    let track = report::build_track(&study, &|_| Err("no files".into())).unwrap();
    let n = 200_000;
    let h = 250.0 / n as f64;
    let (mut x, mut y) = (0.0, 0.0);
    for i in 0..n {
        let theta = |s: f64| track.at(s).heading;
        let (a, m, b) = (
            theta(h * i as f64),
            theta(h * (i as f64 + 0.5)),
            theta(h * (i + 1) as f64),
        );
        x += h / 6.0 * (a.cos() + 4.0 * m.cos() + b.cos());
        y += h / 6.0 * (a.sin() + 4.0 * m.sin() + b.sin());
    }
    let end = track.at(250.0);
    assert!(
        (end.x - x).abs() < 1e-8 && (end.y - y).abs() < 1e-8,
        "end ({}, {}) vs Simpson ({x}, {y})",
        end.x,
        end.y
    );
}

/// Reference §6: over one synthesis period the mean square of each component equals the PSD's
/// integral over the band (midpoint rule on the harmonics); within 5 % for every spectrum.
#[test]
fn psd_synthesis_reproduces_the_band_variance() {
    let (wavelength_min, wavelength_max) = (3.0, 25.0);
    let (period, points) =
        irregularity::grid_size_for(2000.0, wavelength_min, wavelength_max).unwrap();
    for spectrum in [
        Spectrum::ErriB176Low,
        Spectrum::ErriB176High,
        Spectrum::Fra(1),
        Spectrum::Fra(4),
        Spectrum::Fra(6),
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for component in [
            Component::VerticalProfile,
            Component::Alignment,
            Component::CrossLevel,
            Component::Gauge,
        ] {
            let expected = spectrum.band_variance(component, wavelength_min, wavelength_max);
            let grid = irregularity::synthesise_component(
                spectrum,
                component,
                &mut rng,
                wavelength_min,
                wavelength_max,
                period,
                points,
            );
            let variance = grid.iter().map(|v| v * v).sum::<f64>() / grid.len() as f64;
            if expected == 0.0 {
                assert_eq!(variance, 0.0, "{spectrum:?} {component:?}");
                continue;
            }
            let ratio = variance / expected;
            println!("{spectrum:?} {component:?}: synthesised/PSD band variance = {ratio:.6}");
            assert!(
                (ratio - 1.0).abs() < 0.05,
                "{spectrum:?} {component:?}: synthesised {variance:e} vs ∫S dΩ {expected:e} (ratio {ratio})"
            );
        }
    }
}

fn synthetic(seed: u64) -> TrackDefinition {
    let mut definition = t1_definition(2);
    definition.irregularities = IrregularitySpec::Synthetic {
        spectrum: Spectrum::ErriB176Low,
        seed,
        wavelength_min: 3.0,
        wavelength_max: 70.0,
        blend_length: 10.0,
    };
    definition
}

/// Same seed, same irregularities bit for bit; another seed, other irregularities.
#[test]
fn synthesis_is_identical_for_the_same_seed() {
    let (a, b, c) = (
        Track::build(&synthetic(5)).unwrap(),
        Track::build(&synthetic(5)).unwrap(),
        Track::build(&synthetic(6)).unwrap(),
    );
    let mut differs = false;
    for i in 0..5000 {
        let s = 0.1 * i as f64;
        assert_eq!(a.irregularities_at(s), b.irregularities_at(s), "s {s}");
        differs |= a.irregularities_at(s) != c.irregularities_at(s);
    }
    assert!(differs, "seeds 5 and 6 gave the same irregularities");
}

/// Paper §4.1: none on the first tangent; then a smooth fade-in (value and slope continuous).
#[test]
fn no_irregularities_on_the_first_tangent_and_a_smooth_fade_in() {
    let track = Track::build(&synthetic(11)).unwrap();
    for i in 0..=500 {
        let s = 0.1 * i as f64;
        assert_eq!(
            track.irregularities_at(s).values(),
            [0.0; 4],
            "s {s} is on the first tangent"
        );
    }
    // Finite-difference slope agrees with the analytic one through the blend and beyond.
    for i in 1..400 {
        let s = 50.0 + 0.1 * i as f64;
        let h = 1e-5;
        let (minus, here, plus) = (
            track.irregularities_at(s - h),
            track.irregularities_at(s),
            track.irregularities_at(s + h),
        );
        let numeric = (plus.left_vertical - minus.left_vertical) / (2.0 * h);
        assert!(
            (numeric - here.left_vertical_slope).abs() < 1e-6,
            "s {s}: slope {} vs finite difference {numeric}",
            here.left_vertical_slope
        );
    }
    assert!(track.irregularities_at(100.0).left_vertical != 0.0);
}

#[test]
fn malformed_csv_names_line_and_column() {
    let header = "s,left_lateral,left_vertical,right_lateral,right_vertical\n";
    let cases = [
        ("s,left,right\n0,1,2\n", 1, ""),
        (
            &format!("{header}0,0,0,0,0\n1,0,x,0,0\n") as &str,
            3,
            "left_vertical",
        ),
        (
            &format!("# measured\n{header}0,0,0,0,0\n0,0,0,0,0\n"),
            4,
            "s",
        ),
        (&format!("{header}0,0,0,0\n"), 2, ""),
        (&format!("{header}0,0,0,0,0\n"), 2, ""),
        (
            &format!("{header}0,0,0,0,0\n1,0,0,5000,0\n"),
            3,
            "right_lateral",
        ),
    ];
    for (text, line, column) in cases {
        match parse_measured_csv(text) {
            Err(TrackError::Csv {
                line: l,
                column: c,
                message,
            }) => {
                assert_eq!((l, c.as_str()), (line, column), "{text:?}: {message}");
            }
            other => panic!("{text:?} gave {other:?}"),
        }
    }
    let good =
        parse_measured_csv(&format!("# Lisbon\n{header}0,1,2,3,4\n10,-1,-2,-3,-4\n")).unwrap();
    assert_eq!(good.s, vec![0.0, 10.0]);
    assert_eq!(
        good.right_vertical,
        vec![0.004, -0.004],
        "mm are converted to m"
    );
    let error = parse_measured_csv(&format!("{header}0,0,0,0,0\n1,0,x,0,0\n")).unwrap_err();
    assert_eq!(
        error.to_string(),
        "line 3, column \"left_vertical\": not a number: \"x\""
    );
}

/// A measured record through the study: samples embedded, interpolated, and a record that does
/// not cover the track refused with a message naming it.
#[test]
fn measured_samples_are_interpolated_and_checked_for_coverage() {
    let mut study = study::default_study();
    study.track.repeats = 1;
    let s: Vec<f64> = (0..=26).map(|i| 10.0 * i as f64).collect();
    let wave: Vec<f64> = s.iter().map(|x| (x / 10.0).sin()).collect();
    study.track.irregularities = study::Irregularities::Samples {
        s: s.clone(),
        left_lateral_mm: wave.clone(),
        left_vertical_mm: wave.clone(),
        right_lateral_mm: wave.clone(),
        right_vertical_mm: wave.clone(),
        blend_length: 0.0,
    };
    assert!(study::validate(&study).is_empty());
    let track = report::build_track(&study, &|_| Err("no files".into())).unwrap();
    for (x, v) in s.iter().zip(&wave).skip(6).take(19) {
        let value = track.irregularities_at(*x).left_vertical;
        assert!(
            (value - v * 1e-3).abs() < 1e-15,
            "s {x}: {value} vs sample {} m",
            v * 1e-3
        );
    }
    study.track.irregularities = study::Irregularities::Samples {
        s: vec![100.0, 200.0],
        left_lateral_mm: vec![0.0, 0.0],
        left_vertical_mm: vec![0.0, 0.0],
        right_lateral_mm: vec![0.0, 0.0],
        right_vertical_mm: vec![0.0, 0.0],
        blend_length: 0.0,
    };
    let errors = study::validate(&study);
    assert!(
        errors.iter().any(|e| e.path == "track.irregularities.s[0]"
            && e.message.contains("after the end of the first tangent")),
        "{errors:?}"
    );
    assert!(
        errors.iter().any(|e| e.path == "track.irregularities.s[1]"
            && e.message.contains("before the end of the track")),
        "{errors:?}"
    );
    let error = report::build_track(&study, &|_| Err("no files".into())).unwrap_err();
    assert!(error.to_string().contains("covers s = 100"), "{error}");
}

/// `railopt track --json` numbers for T4: the D1 standard deviation of the left rail's vertical
/// deviation (z_v + b θ, reference §6) against the ensemble value sqrt(∫S_v + b² ∫S_cl). One
/// realisation over 1950 m has about L·ΔΩ/π ≈ 1140 degrees of freedom in the band, so its
/// sample standard deviation scatters by about sqrt(1/(2·1140)) ≈ 2 %; 10 % is five of those.
#[test]
fn summary_reports_speed_zones_and_d1_statistics() {
    let study = study::scenario_study("T4").unwrap();
    let track = report::build_track(&study, &|_| Err("no files".into())).unwrap();
    let summary = report::track_summary(&study, &track).unwrap();
    assert_eq!(summary.length_m, 2000.0);
    assert!(
        (summary.speed_mps - 36.88).abs() < 0.005,
        "speed {}",
        summary.speed_mps
    );
    assert_eq!(
        summary.zones.first().map(|z| (z.zone, z.end_m)),
        Some(("tangent", 50.0))
    );
    assert_eq!(summary.zones.len(), 33);
    let spectrum = Spectrum::ErriB176High;
    let vertical = spectrum.band_variance(Component::VerticalProfile, 3.0, 25.0);
    let cross = spectrum.band_variance(Component::CrossLevel, 3.0, 25.0) * 0.75 * 0.75;
    let expected = (vertical + cross).sqrt() * 1e3;
    let found = summary.irregularity_std_d1_mm.left_vertical;
    println!("left vertical D1 std {found} mm, ensemble {expected} mm");
    assert!(
        (found / expected - 1.0).abs() < 0.10,
        "left vertical D1 std {found} mm vs ensemble {expected} mm"
    );
}

/// Beyond the ends the centreline continues with the end's curvature and cant: position,
/// heading, curvature and cant are continuous at s = 0 and s = length.
#[test]
fn geometry_continues_smoothly_beyond_the_ends() {
    let track = Track::build(&t1_definition(1)).unwrap();
    for s in [0.0, track.length()] {
        let (a, b) = (track.at(s - 1e-7), track.at(s + 1e-7));
        assert!(
            (a.x - b.x).abs() < 1e-6 && (a.y - b.y).abs() < 1e-6,
            "position at {s}: {a:?} vs {b:?}"
        );
        assert!(
            (a.heading - b.heading).abs() < 1e-12 && a.curvature == b.curvature && a.cant == b.cant,
            "at {s}: {a:?} vs {b:?}"
        );
    }
    let before = track.at(-10.0);
    assert!(
        (before.x + 10.0).abs() < 1e-12 && before.y == 0.0,
        "10 m before the start: {before:?}"
    );
}

/// Paper Figure 4: in the curve of T1 (left, 5° cant) the track frame is orthonormal and
/// right-handed, and the right (outer) rail, 0.75 m from the centreline, lies 1.5 m · sin 5°
/// = 0.1307 m above the left one.
#[test]
fn track_frame_carries_the_cant() {
    let track = Track::build(&t1_definition(1)).unwrap();
    let frame = track.frame(125.0);
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for (a, b, expected) in [
        (frame.tangent, frame.tangent, 1.0),
        (frame.lateral, frame.lateral, 1.0),
        (frame.normal, frame.normal, 1.0),
        (frame.tangent, frame.lateral, 0.0),
        (frame.tangent, frame.normal, 0.0),
        (frame.lateral, frame.normal, 0.0),
    ] {
        assert!(
            (dot(a, b) - expected).abs() < 1e-15,
            "{a:?}·{b:?} = {} vs {expected}",
            dot(a, b)
        );
    }
    let t = frame.tangent;
    let l = frame.lateral;
    let cross = [
        t[1] * l[2] - t[2] * l[1],
        t[2] * l[0] - t[0] * l[2],
        t[0] * l[1] - t[1] * l[0],
    ];
    assert!(
        (dot(cross, frame.normal) - 1.0).abs() < 1e-15,
        "not right-handed"
    );
    let (left, right) = (
        track.point_in_track_frame(125.0, 0.75, 0.0),
        track.point_in_track_frame(125.0, -0.75, 0.0),
    );
    let rise = right[2] - left[2];
    assert!(
        (rise - 1.5 * CANT_5_DEG.sin()).abs() < 1e-12,
        "right rail {rise} m above the left vs 1.5 sin 5° = {}",
        1.5 * CANT_5_DEG.sin()
    );
}
