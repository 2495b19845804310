#![cfg(not(target_arch = "wasm32"))]
//! Native half of the simulation determinism check ("same study, same numbers"):
//! the fingerprint of a short run (tests/common/simulate_fingerprint.rs) must equal the one
//! committed in `golden/simulate_short.txt`, which `wasm_simulate.rs` checks in wasm — so
//! native and wasm agree bit for bit on every recorded sample. After a deliberate change of
//! the physics, regenerate with `RAILOPT_BLESS=1 cargo test --test simulate_golden`.

#[path = "common/simulate_fingerprint.rs"]
mod simulate_fingerprint;

#[test]
fn short_run_matches_the_committed_fingerprint() {
    let fingerprint = simulate_fingerprint::fingerprint();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/simulate_short.txt"
    );
    if std::env::var_os("RAILOPT_BLESS").is_some() {
        std::fs::write(path, format!("{fingerprint}\n")).expect("write golden");
    }
    let golden = std::fs::read_to_string(path).expect("golden file");
    println!("native: {fingerprint}");
    assert_eq!(
        golden.trim(),
        fingerprint,
        "native fingerprint differs from the committed golden"
    );
}

/// DOP853 and ROS3P (`run.solver`) on the same run: their own committed fingerprints, which
/// `wasm_simulate.rs` checks in wasm too (the new integrators give the same bits natively and
/// as wasm). ROS3P: 150 steps (Jacobians of 145 evaluations).
#[test]
fn other_solvers_match_their_committed_fingerprints() {
    use railopt::study::Solver;
    for (solver, steps, file) in [
        (Solver::Dop853, 200, "simulate_short_dop853.txt"),
        (Solver::Ros3p, 150, "simulate_short_ros3p.txt"),
    ] {
        let fingerprint = simulate_fingerprint::fingerprint_with(Some(solver), steps);
        let path = format!("{}/tests/golden/{file}", env!("CARGO_MANIFEST_DIR"));
        if std::env::var_os("RAILOPT_BLESS").is_some() {
            std::fs::write(&path, format!("{fingerprint}\n")).expect("write golden");
        }
        let golden = std::fs::read_to_string(&path).expect("golden file");
        println!("native {}: {fingerprint}", solver.name());
        assert_eq!(
            golden.trim(),
            fingerprint,
            "{file}: native fingerprint differs"
        );
    }
}
