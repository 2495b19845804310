//! End-to-end checks of `evaluate` on synthetic recordings with known answers.

use super::*;
use crate::recording::{Channel, Recording};
use std::f64::consts::PI;

const RATE: f64 = 200.0;
const SPEED: f64 = 25.0;

/// Settling tangent 20 s, then 3 × [curve 4 s, transition 1 s, tangent 4 s, transition 1 s].
/// Channels:
/// - ay_bogie_w1, ay_bogie_w4: 2 Hz sine, amplitude 1.5 m/s² (whole periods in every section);
/// - az_carbody_front/rear: 2 Hz sine, amplitude 0.8 m/s²;
/// - ay_carbody_front/rear: constant per section (curves 0.9, 1.1, 1.3; tangents 0.1, 0.2, 0.3),
///   linear ramps in the transitions, constant 0 in the settling tangent.
fn synthetic() -> Recording {
    let mut layout: Vec<(Zone, f64, f64)> = vec![(Zone::Tangent, 20.0, 0.0)];
    for (curve, tangent) in [(0.9, 0.1), (1.1, 0.2), (1.3, 0.3)] {
        layout.push((Zone::Curve, 4.0, curve));
        layout.push((Zone::Transition, 1.0, f64::NAN));
        layout.push((Zone::Tangent, 4.0, tangent));
        layout.push((Zone::Transition, 1.0, f64::NAN));
    }
    let mut zone = Vec::new();
    let mut level = Vec::new();
    for (index, &(z, duration, value)) in layout.iter().enumerate() {
        let n = (duration * RATE) as usize;
        let before = if index == 0 { 0.0 } else { layout[index - 1].2 };
        let after = layout.get(index + 1).map(|l| l.2).unwrap_or(0.0);
        for k in 0..n {
            zone.push(z);
            level.push(if value.is_nan() {
                before + (after - before) * k as f64 / n as f64
            } else {
                value
            });
        }
    }
    let n = zone.len();
    let t: Vec<f64> = (0..n).map(|k| k as f64 / RATE).collect();
    let s: Vec<f64> = t.iter().map(|t| SPEED * t).collect();
    let sine = |amplitude: f64| -> Vec<f64> {
        t.iter()
            .map(|t| amplitude * libm::sin(2.0 * PI * 2.0 * t))
            .collect()
    };
    let channels = vec![
        Channel {
            name: "ay_bogie_w1".into(),
            values: sine(1.5),
        },
        Channel {
            name: "ay_bogie_w4".into(),
            values: sine(1.5),
        },
        Channel {
            name: "ay_carbody_front".into(),
            values: level.clone(),
        },
        Channel {
            name: "ay_carbody_rear".into(),
            values: level.iter().map(|v| -v).collect(),
        },
        Channel {
            name: "az_carbody_front".into(),
            values: sine(0.8),
        },
        Channel {
            name: "az_carbody_rear".into(),
            values: sine(0.8),
        },
    ];
    Recording::new(RATE, s, t, zone, channels).unwrap()
}

fn cell(table: &CvTable, i: usize, j: usize) -> &CvCell {
    table.rows[i - 1].cell(j).unwrap()
}

// Six sections (3 tangent, 3 curve) after leaving out the settling tangent and transitions.
#[test]
fn sections_of_the_synthetic_track() {
    let table = evaluate(&synthetic(), &Settings::paper_table3()).unwrap();
    let tangents: Vec<_> = table
        .sections
        .iter()
        .filter(|s| s.zone == Zone::Tangent)
        .collect();
    let curves: Vec<_> = table
        .sections
        .iter()
        .filter(|s| s.zone == Zone::Curve)
        .collect();
    assert_eq!(
        (tangents.len(), curves.len()),
        (3, 3),
        "sections {:?}",
        table.sections
    );
    assert!(curves.iter().all(|s| s.samples == 800) && tangents.iter().all(|s| s.samples == 800));
    // first curve starts after the 20 s settling tangent: s = 20 s × 25 m/s
    assert!(
        (curves[0].start_m - 500.0).abs() < 1e-9,
        "first curve at {} m",
        curves[0].start_m
    );
    assert_eq!(table.rows.len(), 16);
    assert!(table
        .rows
        .iter()
        .enumerate()
        .all(|(index, row)| row.i == index + 1));
}

// Row 1 (ÿ+s W1, low-pass 10 Hz, max(|P0.15|,|P99.85|)): a 2 Hz sine of amplitude A leaves the
// filter with amplitude A|H(2 Hz)|; the 0.15 %/99.85 % values of a sine are A|H| sin(π·0.4985)
// (arcsine distribution); equal sections → std 0 → CV = that value.
#[test]
fn sine_peak_through_the_chain() {
    let settings = Settings::paper_table3();
    let table = evaluate(&synthetic(), &settings).unwrap();
    let filter = Butterworth::design(FilterBand::LowPass { cutoff_hz: 10.0 }, 4, RATE).unwrap();
    let expected = 1.5 * filter.magnitude(2.0) * libm::sin(PI * (0.9985 - 0.5));
    for j in 1..=2 {
        let c = cell(&table, 1, j);
        for value in &c.section_values {
            assert!(
                (value - expected).abs() < 1e-3 * expected,
                "section value {value}, expected {expected}"
            );
        }
        assert!(
            (c.value - expected).abs() < 2e-3 * expected,
            "CV_1,{j} {}, expected {expected}",
            c.value
        );
        assert!((c.ratio - c.value / 11.4).abs() < 1e-15 && c.pass);
    }
}

// Row 13 (z̈*rms F, band-pass 0.4–10 Hz, rms): rms of a sine of amplitude A|H| over whole
// periods is A|H|/√2; the 20 s settling tangent lets the 0.4 Hz edge's transient decay.
#[test]
fn sine_rms_through_the_chain() {
    let table = evaluate(&synthetic(), &Settings::paper_table3()).unwrap();
    let filter = Butterworth::design(
        FilterBand::BandPass {
            low_hz: 0.4,
            high_hz: 10.0,
        },
        4,
        RATE,
    )
    .unwrap();
    let expected = 0.8 * filter.magnitude(2.0) / 2f64.sqrt();
    for j in 1..=2 {
        let c = cell(&table, 13, j);
        for value in &c.section_values {
            assert!(
                (value - expected).abs() < 1e-4 * expected,
                "section rms {value}, expected {expected}"
            );
        }
    }
}

// Rows 15, 16 (ÿ*qst, low-pass 20 Hz, |P50|, K = 0): the median of a constant section is the
// constant (the filter transient after each ramp covers far less than half the section), so
// CV_15,2 = mean(0.9, 1.1, 1.3) = 1.1 and CV_15,1 = mean(0.1, 0.2, 0.3) = 0.2; row 16 sees the
// same levels with the opposite sign and, as a magnitude, gives the same.
#[test]
fn quasi_static_median_per_section() {
    let table = evaluate(&synthetic(), &Settings::paper_table3()).unwrap();
    for i in [15, 16] {
        let curve = cell(&table, i, 2);
        let tangent = cell(&table, i, 1);
        for (got, expected) in curve
            .section_values
            .iter()
            .zip([0.9, 1.1, 1.3])
            .chain(tangent.section_values.iter().zip([0.1, 0.2, 0.3]))
        {
            assert!(
                (got - expected).abs() < 1e-9,
                "row {i}: section median {got}, expected {expected}"
            );
        }
        assert!(
            (curve.value - 1.1).abs() < 1e-9,
            "CV_{i},2 {}, expected 1.1",
            curve.value
        );
        assert!(
            (tangent.value - 0.2).abs() < 1e-9,
            "CV_{i},1 {}, expected 0.2",
            tangent.value
        );
    }
}

// mean + K·std with K = 2.2 over the curve medians 0.9, 1.1, 1.3: sample std 0.2 → 1.54,
// above the 1.5 limit → fail; population std 0.2·sqrt(2/3) → 1.4593 → pass.
#[test]
fn mean_plus_k_std_and_pass_fail() {
    let mut settings = Settings::paper_table3();
    settings.quantities[14].k = 2.2;
    let table = evaluate(&synthetic(), &settings).unwrap();
    let c = cell(&table, 15, 2);
    assert!(
        (c.value - 1.54).abs() < 1e-9,
        "CV {}, expected 1.54",
        c.value
    );
    assert!(!c.pass && !table.all_pass());
    settings.spread = Spread::Population;
    let table = evaluate(&synthetic(), &settings).unwrap();
    let c = cell(&table, 15, 2);
    let expected = 1.1 + 2.2 * 0.2 * (2.0f64 / 3.0).sqrt();
    assert!(
        (c.value - expected).abs() < 1e-9 && c.pass,
        "CV {}, expected {expected}",
        c.value
    );
}

#[test]
fn including_the_settling_tangent_adds_a_section() {
    let mut settings = Settings::paper_table3();
    settings.exclude_first_tangent = false;
    let table = evaluate(&synthetic(), &settings).unwrap();
    assert_eq!(
        table
            .sections
            .iter()
            .filter(|s| s.zone == Zone::Tangent)
            .count(),
        4
    );
    // settling tangent median is 0 → mean over (0, 0.1, 0.2, 0.3) = 0.15
    assert!(
        (cell(&table, 15, 1).value - 0.15).abs() < 1e-9,
        "CV_15,1 {}",
        cell(&table, 15, 1).value
    );
}

#[test]
fn unusable_recordings_are_refused() {
    let settings = Settings::paper_table3();
    let full = synthetic();

    let mut missing = full.clone();
    missing.channels.retain(|c| c.name != "az_carbody_rear");
    assert_eq!(
        evaluate(&missing, &settings),
        Err(HomologationError::MissingChannel {
            i: 6,
            name: "z̈*s R".into(),
            channel: "az_carbody_rear".into()
        })
    );

    // only the settling tangent and the first curve: no tangent section left
    let cut = 20 * 200 + 4 * 200;
    let short = Recording::new(
        RATE,
        full.s[..cut].to_vec(),
        full.t[..cut].to_vec(),
        full.zone[..cut].to_vec(),
        full.channels
            .iter()
            .map(|c| Channel {
                name: c.name.clone(),
                values: c.values[..cut].to_vec(),
            })
            .collect(),
    )
    .unwrap();
    let error = evaluate(&short, &settings).unwrap_err();
    assert_eq!(error, HomologationError::NoSection { zone: "tangent" });
    assert!(
        error.to_string().contains("too short for one section"),
        "{error}"
    );

    // a section of 0.5 s
    let mut blip = full.clone();
    for zone in &mut blip.zone[4000..4700] {
        *zone = Zone::Transition;
    }
    match evaluate(&blip, &settings) {
        Err(HomologationError::SectionTooShort {
            zone: "curve",
            duration_s,
            ..
        }) => assert!((duration_s - 0.5).abs() < 1e-12, "{duration_s}"),
        other => panic!("expected a too-short curve section, got {other:?}"),
    }

    // 100 Hz: below the standards' 200 Hz
    let slow_t: Vec<f64> = (0..full.len()).map(|k| k as f64 / 100.0).collect();
    let slow = Recording::new(
        100.0,
        full.s.clone(),
        slow_t,
        full.zone.clone(),
        full.channels.clone(),
    )
    .unwrap();
    assert_eq!(
        evaluate(&slow, &settings),
        Err(HomologationError::RateTooLow {
            rate_hz: 100.0,
            min_hz: 200.0
        })
    );

    // a recording assembled by hand (public fields, or JSON) is checked too
    let mut ragged = full.clone();
    ragged.channels[2].values.pop();
    assert_eq!(
        evaluate(&ragged, &settings).unwrap_err().to_string(),
        format!(
            "recording: column \"ay_carbody_front\": {} samples, expected {} (as many as t)",
            full.len() - 1,
            full.len()
        )
    );

    let mut bad = settings.clone();
    bad.quantities[3].limit_curve = 0.0;
    assert_eq!(
        evaluate(&full, &bad).unwrap_err().to_string(),
        "quantities[3].limit_curve: must be finite and > 0"
    );
    let mut bad = settings.clone();
    bad.quantities[0].filter = FilterBand::LowPass { cutoff_hz: 150.0 };
    assert!(matches!(
        evaluate(&full, &bad),
        Err(HomologationError::Filter { i: 1, .. })
    ));
}

// The CONTRACTS.md table: 16 quantities, i = 1..6 safety, 7..16 ride, K 3.0 / 2.2 / 0, limits.
#[test]
fn paper_table3_matches_the_contract() {
    let settings = Settings::paper_table3();
    assert_eq!(settings.quantities.len(), 16);
    let limits: Vec<(f64, f64)> = settings
        .quantities
        .iter()
        .map(|q| (q.limit_tangent, q.limit_curve))
        .collect();
    let expected = [
        (11.4, 11.4),
        (11.4, 11.4),
        (3.0, 2.6),
        (3.0, 2.6),
        (5.0, 5.0),
        (5.0, 5.0),
        (2.5, 2.5),
        (2.5, 2.5),
        (2.5, 2.5),
        (2.5, 2.5),
        (0.5, 0.5),
        (0.5, 0.5),
        (1.0, 1.0),
        (1.0, 1.0),
        (1.5, 1.5),
        (1.5, 1.5),
    ];
    assert_eq!(limits, expected);
    let k: Vec<f64> = settings.quantities.iter().map(|q| q.k).collect();
    assert_eq!(
        k,
        [3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 0.0, 0.0]
    );
    assert!(
        settings.quantities[..6]
            .iter()
            .all(|q| q.group == Group::Safety)
            && settings.quantities[6..]
                .iter()
                .all(|q| q.group == Group::Ride)
    );
    assert_eq!(
        settings.required_channels(),
        [
            "ay_bogie_w1",
            "ay_bogie_w4",
            "ay_carbody_front",
            "ay_carbody_rear",
            "az_carbody_front",
            "az_carbody_rear"
        ]
    );
    settings.validate().unwrap();
    // serde round trip of the settings (the study carries the same fields)
    let json = serde_json::to_string(&settings).unwrap();
    let back: Settings = serde_json::from_str(&json).unwrap();
    assert_eq!(back, settings);
}

#[test]
fn table_text_has_the_table5_layout() {
    let table = CvTable::from_values(&Settings::paper_table3(), &PAPER_TABLE5_CV).unwrap();
    let text = table.to_text(Some(&PAPER_TABLE5_WEIGHTS));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 17, "{text}");
    assert!(
        lines[1].starts_with(" 1  ÿ+s W1")
            && lines[1].contains("0.797")
            && lines[1].contains("2.132")
            && lines[1].contains("0.104"),
        "{}",
        lines[1]
    );
    assert!(
        lines[16].starts_with("16  ÿ*qst R") && lines[16].contains("1.358"),
        "{}",
        lines[16]
    );
    assert_eq!(
        CvTable::from_values(&Settings::paper_table3(), &PAPER_TABLE5_CV[..3]),
        Err(HomologationError::ValueCount {
            expected: 16,
            found: 3
        })
    );
}

// Paper §4.2: the CV over the first n sections. Curve medians 0.9, 1.1, 1.3 with K = 2.2:
// n = 1 → 0.9 (std 0); n = 2 → 1.0 + 2.2·0.141421 = 1.311127; n = 3 → the full table, 1.54.
#[test]
fn cv_over_the_first_sections() {
    let mut settings = Settings::paper_table3();
    settings.quantities[14].k = 2.2;
    let table = evaluate(&synthetic(), &settings).unwrap();
    for (count, expected) in [
        (1, 0.9),
        (2, 1.0 + 2.2 * 0.02f64.sqrt()),
        (3, 1.54),
        (10, 1.54),
    ] {
        let partial = table.over_first_sections(count, Spread::Sample);
        let value = partial.value(15, 2).unwrap();
        assert!(
            (value - expected).abs() < 1e-9,
            "{count} sections: CV_15,2 {value}, expected {expected}"
        );
        assert_eq!(partial.sections.len(), 2 * count.min(3));
    }
    assert_eq!(table.over_first_sections(3, Spread::Sample), table);
}
