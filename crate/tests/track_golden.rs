//! Native half of the native/wasm determinism check: the track samples of scenario T4 (paper
//! Table 4, synthetic ERRI B176 irregularities, one 250 m section) every 1 m, as f64 bit
//! patterns, must equal the committed golden file `golden/track_t4_samples.txt`. The wasm
//! test `wasm_track.rs` compares the wasm `track_samples` with the same file, so both builds
//! agree bit for bit. Regenerate (after a deliberate change) with
//! `RAILOPT_UPDATE_GOLDEN=1 cargo test --test track_golden`.
#![cfg(not(target_arch = "wasm32"))]

use railopt::study::{self, report};

const GOLDEN: &str = include_str!("golden/track_t4_samples.txt");

fn golden_lines(samples: &report::TrackSamplesReport) -> Vec<String> {
    let bits = |name: &str, values: &[f64]| {
        format!(
            "{name}:{}",
            values
                .iter()
                .map(|v| format!("{:016x}", v.to_bits()))
                .collect::<Vec<_>>()
                .join(",")
        )
    };
    vec![
        bits("s_m", &samples.s_m),
        bits("x_m", &samples.x_m),
        bits("y_m", &samples.y_m),
        bits("heading_rad", &samples.heading_rad),
        bits("curvature_per_m", &samples.curvature_per_m),
        bits("cant_rad", &samples.cant_rad),
        format!("zone:{}", samples.zone.join(",")),
        bits("left_lateral_mm", &samples.left_lateral_mm),
        bits("left_vertical_mm", &samples.left_vertical_mm),
        bits("right_lateral_mm", &samples.right_lateral_mm),
        bits("right_vertical_mm", &samples.right_vertical_mm),
    ]
}

/// The golden study: scenario T4 with one 250 m section.
fn golden_study_json() -> String {
    let mut scenario = study::scenario_study("T4").unwrap();
    scenario.name = "golden T4 x 1".to_string();
    scenario.track.repeats = 1;
    study::to_json(&scenario)
}

#[test]
fn track_samples_match_the_golden_bits() {
    let updating = std::env::var_os("RAILOPT_UPDATE_GOLDEN").is_some();
    // The study is stored in the golden file, so both builds read exactly the same document.
    let json = if updating {
        golden_study_json()
    } else {
        GOLDEN
            .lines()
            .next()
            .and_then(|line| line.strip_prefix("study:"))
            .unwrap()
            .replace("\\n", "\n")
    };
    let track = report::build_track(&study::parse_study(&json).unwrap(), &|_| {
        Err("no files".into())
    })
    .unwrap();
    let samples = report::track_samples(&track, 1.0).unwrap();
    let mut lines = vec![format!("study:{}", json.replace('\n', "\\n"))];
    lines.extend(golden_lines(&samples));
    let text = lines.join("\n") + "\n";
    if updating {
        std::fs::write(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/golden/track_t4_samples.txt"
            ),
            &text,
        )
        .unwrap();
        return;
    }
    assert!(
        samples.left_vertical_mm.iter().any(|v| v.abs() > 0.1),
        "the golden scenario must carry irregularities"
    );
    for (expected, found) in GOLDEN.lines().zip(text.lines()) {
        let (name, expected_values) = expected.split_once(':').unwrap();
        let (_, found_values) = found.split_once(':').unwrap();
        for (index, (e, f)) in expected_values
            .split(',')
            .zip(found_values.split(','))
            .enumerate()
        {
            assert_eq!(e, f, "{name}[{index}]: golden {e}, native {f}");
        }
        assert_eq!(
            expected_values.split(',').count(),
            found_values.split(',').count(),
            "{name}: length"
        );
    }
    assert_eq!(
        GOLDEN.lines().count(),
        text.lines().count(),
        "number of golden lines"
    );
}
