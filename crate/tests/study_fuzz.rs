#![cfg(not(target_arch = "wasm32"))]
//! The study fuzz campaign (`railopt::study::fuzz`), bounded for CI: mutated studies through
//! validation, the run's build and a short run; no panic, no study that validation accepts and
//! the run refuses, no refusal without a field of the document, no non-finite run, no hang.
//! `RAILOPT_FUZZ_CASES=N` runs a longer campaign (`railopt fuzz study --cases N` as well).

use railopt::study::fuzz::fuzz_studies;

#[test]
fn mutated_studies_are_refused_naming_a_field_or_build_and_run() {
    let cases = std::env::var("RAILOPT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(200);
    let start = std::time::Instant::now();
    let report = fuzz_studies(cases, 0x5eed, 20);
    eprintln!("{report:#?}\n{:.1} s", start.elapsed().as_secs_f64());
    assert_eq!(report.cases, cases);
    assert!(report.accepted > 0 && report.refused > 0, "{report:?}");
    assert!(report.clean(), "{:#?}", report);
}
