#![cfg(not(target_arch = "wasm32"))]
//! End to end: the studies of paper §4.1, §4.2, §4.4 and the weights of eq. (11) with the real
//! vehicle simulation behind the seam (`railopt::studies::SimulatedRun`), on the paper's T1
//! section run once (250 m, about 6.6 s at V(NCA 0.5) = 36.88 m/s), with few cases so the suite
//! stays fast in debug.

use railopt::studies::{reference_weights, screening, sensitivity, track_length, SimulatedRun};
use railopt::study::{default_study, Study};

fn no_files(name: &str) -> Result<String, String> {
    Err(format!("{name}: no files in this test"))
}

fn short_track_study() -> Study {
    let mut study = default_study();
    study.track.repeats = 1;
    study
}

// Table 5 / eq. 11: each group's weights sum to 1 and every w is CV/limit over its group's sum.
#[test]
fn reference_weights_from_a_simulated_run() {
    let runner = SimulatedRun::new(&no_files);
    let result = reference_weights(&short_track_study(), None, &runner).unwrap();
    let table = &result.cv_table;
    for j in 0..2 {
        for group in [0..6usize, 6..16] {
            let ratio = |i: usize| {
                if j == 0 {
                    table.rows[i].tangent.ratio
                } else {
                    table.rows[i].curve.ratio
                }
            };
            let sum: f64 = group.clone().map(ratio).sum();
            let weights: f64 = group.clone().map(|i| result.weights.values[i][j]).sum();
            assert!(
                (weights - 1.0).abs() < 1e-12,
                "zone {j}, group {group:?}: weights sum to {weights}"
            );
            for i in group {
                assert!(
                    (result.weights.values[i][j] - ratio(i) / sum).abs() < 1e-12,
                    "w_{},{}: {} vs {}",
                    i + 1,
                    j + 1,
                    result.weights.values[i][j],
                    ratio(i) / sum
                );
            }
        }
    }
    // Quasi-static lateral carbody acceleration in the curve: at least the NCA the speed was
    // chosen for (0.5 m/s², eq. 6; the carbody rolls outward and adds to it).
    let qst_curve = table.rows[14].curve.value;
    assert!(
        qst_curve > 0.4,
        "ÿ*qst F in the curve: {qst_curve} m/s², expected about the NCA 0.5 m/s² or more"
    );
    assert!(
        result.cost.steps > 0 && result.cost.simulated_time_s > 3.0,
        "{:?}",
        result.cost
    );
}

#[test]
fn screening_track_length_and_sensitivity_run_with_the_simulation() {
    let runner = SimulatedRun::new(&no_files);
    let study = short_track_study();
    // §4.2: T1 twice.
    let lengths = track_length(&study, 2, 0.05, &runner).unwrap();
    assert_eq!(lengths.length_m, vec![250.0, 500.0]);
    assert_eq!(lengths.series.len(), 32);
    for series in &lengths.series {
        assert!(
            series.values.iter().all(|v| v.is_finite() && *v >= 0.0),
            "CV_{},{}: {:?}",
            series.i,
            series.j,
            series.values
        );
    }
    // §4.4 on one variable (NCA) at x = 0.45, 0.55: 2 runs.
    let result = sensitivity(&study, 0.1, &[0.45, 0.55], Some(&[13]), &runner, 2).unwrap();
    assert_eq!(result.evaluations.len(), 2);
    for v in &result.variables {
        assert!(
            v.runs
                .iter()
                .all(|r| !r.derailed && r.dp.is_finite() && r.dp > 0.0),
            "{}: {:?}",
            v.label,
            v.runs
        );
        assert!(
            v.delta_dp_percent.is_finite() && v.delta_dp_percent >= 0.0,
            "{}: ΔDP {} %",
            v.label,
            v.delta_dp_percent
        );
    }
    // NCA moves the speed (eq. 6): V(0.45) < V(0.55) on R = 1000 m with 5° cant.
    let nca = result.variables.iter().find(|v| v.label == "nca").unwrap();
    let speeds: Vec<f64> = nca
        .runs
        .iter()
        .map(|r| result.evaluations[r.evaluation].speed)
        .collect();
    assert!(speeds[0] < speeds[1], "speeds {speeds:?}");
    assert!(
        nca.delta_dp_percent <= 100.0,
        "ΔDP {} %",
        nca.delta_dp_percent
    );
    // §4.1: scenario T1, one run.
    let names = vec!["T1".to_string()];
    let screened = screening(&study, Some(&names), &runner, 1).unwrap();
    let t1 = &screened.scenarios[0];
    assert_eq!(t1.percent.len(), 16, "{:?}", t1.cv);
    for p in &t1.percent {
        assert!(
            p.tangent_percent.is_finite() && p.curve_percent.is_finite(),
            "{p:?}"
        );
    }
}
