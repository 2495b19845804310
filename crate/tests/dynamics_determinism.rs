//! The paper's vehicle (default study) on a linear stand-in for the rails, integrated with
//! Dormand–Prince: same numbers natively and in wasm (ARCHITECTURE.md, determinism). Runs on
//! both targets; each prints the FNV-1a hash of the final state's bits so a native and a wasm
//! run can be compared (`cargo test --test dynamics_determinism -- --nocapture` and the
//! wasm-bindgen-test-runner command of TEAM.md). Measured 2026-12-14: hash 863720a573e189fe,
//! 935 steps, 6200 right-hand sides on both x86_64 and wasm32 (debug builds).

use nalgebra::Vector3;
use railopt::dynamics::{
    solve_static_equilibrium, BodyLoad, BodyState, DofSelection, EquilibriumSettings,
    ExternalForces, MultibodySystem, StateTolerances,
};
use railopt::integrate::{Dopri5, Dopri5Settings, Integrator, NoOutput, Progress};
use railopt::study::default_study;
use railopt::vehicle::{vehicle_from_study, Anchor};
use std::convert::Infallible;

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test;

/// Test fixture: axle ends (0, ±0.75, 0) held by linear springs (1e9 N/m vertical, 1e8 N/m
/// horizontal) at their nominal place.
struct AxleSupport {
    wheelsets: Vec<usize>,
    nominal: Vec<[Vector3<f64>; 2]>,
}

const AXLE_ENDS: [Vector3<f64>; 2] = [Vector3::new(0.0, 0.75, 0.0), Vector3::new(0.0, -0.75, 0.0)];

impl ExternalForces for AxleSupport {
    type Error = Infallible;
    fn add_loads(
        &mut self,
        _t: f64,
        bodies: &[BodyState],
        loads: &mut [BodyLoad],
    ) -> Result<(), Infallible> {
        let stiffness = Vector3::new(1e8, 1e8, 1e9);
        for (index, &w) in self.wheelsets.iter().enumerate() {
            for side in 0..2 {
                let point = bodies[w].point_position(&AXLE_ENDS[side]);
                let force = -(point - self.nominal[index][side]).component_mul(&stiffness);
                loads[w].add_force_at_point(&bodies[w], &force, &point);
            }
        }
        Ok(())
    }
}

fn fnv1a(values: &[f64]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for value in values {
        for byte in value.to_bits().to_le_bytes() {
            hash ^= byte as u64;
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
    }
    hash
}

fn report(message: &str) {
    #[cfg(target_arch = "wasm32")]
    web_sys::console::log_1(&message.into());
    #[cfg(not(target_arch = "wasm32"))]
    println!("{message}");
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test)]
fn vehicle_on_axle_support_settles_and_hashes_identically() {
    let model = vehicle_from_study(&default_study().vehicle).unwrap();
    let nominal = model
        .wheelsets
        .iter()
        .map(|&w| [0, 1].map(|side| model.initial_point(Anchor::Body(w), &AXLE_ENDS[side])))
        .collect();
    let support = AxleSupport {
        wheelsets: model.wheelsets.clone(),
        nominal,
    };
    let wheelsets = model.wheelsets.clone();
    let weight = model.total_mass() * model.gravity;
    let mut system = MultibodySystem::new(model, support).unwrap();
    let mut state = system.initial_state();
    let mut selection = DofSelection::all_free(7);
    for &w in &wheelsets {
        selection.fix(w, 4);
    }
    solve_static_equilibrium(
        &mut system,
        0.0,
        &mut state,
        &selection,
        &EquilibriumSettings::for_weight(weight),
    )
    .unwrap();
    let equilibrium = state.clone();
    // Carbody 5 mm to the left: the secondary suspension's lateral modes are excited and
    // damped (secondary lateral dampers, Table 2).
    state[1] += 0.005;
    let settings = Dopri5Settings::new(StateTolerances::default().tolerances(7));
    let mut integrator = Dopri5::new(&system, 0.0, &state, 1.5, settings, None).unwrap();
    while !matches!(
        integrator.advance(&mut system, 500, &mut NoOutput).unwrap(),
        Progress::Finished { .. }
    ) {}
    let end = integrator.state();
    // The damped lateral motion returns towards the equilibrium.
    assert!(end.iter().all(|v| v.is_finite()));
    let lateral_left = (end[1] - equilibrium[1]).abs();
    assert!(
        lateral_left < 0.2 * 0.005,
        "carbody lateral offset {lateral_left} m after 1.5 s (started at 5 mm)"
    );
    let stats = integrator.stats();
    let hash = fnv1a(end);
    report(&format!(
        "dynamics determinism: final-state hash {:016x}, {} steps, {} rejected, {} rhs",
        hash, stats.steps, stats.rejected_steps, stats.rhs_evaluations
    ));
    // The same bits on both targets: this constant was measured natively (x86_64) and the
    // same test asserts it under wasm-bindgen-test-runner. A change to the dynamics or the
    // integrator that moves it must update it here, on purpose.
    assert_eq!(
        hash, FINAL_STATE_HASH,
        "final-state hash {hash:016x}, expected {FINAL_STATE_HASH:016x}"
    );
}

/// FNV-1a hash of the final state's bits, measured 2026-12-14 (935 steps, 6200 right-hand sides).
const FINAL_STATE_HASH: u64 = 0x863720a573e189fe;
