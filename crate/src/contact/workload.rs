//! A reproducible sequence of contact evaluations for the benchmarks (`railopt bench-contact`
//! natively, `scripts/bench-contact-wasm.mjs` under Node): four wheelsets of the paper's
//! vehicle hunting on S1002/54E1 at 1:40 — lateral ±4 mm sinusoids (into the throat, short of
//! the flange), ±2 mrad yaw, rail irregularities of 1 mm, 30 m/s, one evaluation every 0.2 ms
//! as the integrator would call it. The timing is the caller's; this only does the work.

use super::conicity::{rigid_rest_position, RollMode};
use super::{ContactError, ContactModel, RailState, WheelsetContactCache, WheelsetState};

/// Precomputed rest heights and rolls, and the caches of the four wheelsets.
#[derive(Debug, Clone)]
pub struct ContactWorkload {
    model: ContactModel,
    /// (lateral, vertical, roll) on a 0.1 mm grid from −5 to +5 mm.
    rest: Vec<(f64, f64, f64)>,
    caches: [WheelsetContactCache; 4],
    time: f64,
}

const GRID_STEP: f64 = 1e-4;
const GRID_HALF: usize = 50;
/// Static indentation added below the rigid rest height (m) — about the 36.8 kN wheel load.
const INDENTATION: f64 = 55e-6;
pub const TIME_STEP: f64 = 2e-4;
pub const SPEED: f64 = 30.0;

impl ContactWorkload {
    pub fn new(model: ContactModel) -> Result<ContactWorkload, ContactError> {
        let mut rest = Vec::with_capacity(2 * GRID_HALF + 1);
        for i in 0..=2 * GRID_HALF {
            let y = (i as f64 - GRID_HALF as f64) * GRID_STEP;
            let p = rigid_rest_position(&model, y, 0.0, RollMode::Free)?;
            rest.push((y, p.vertical, p.roll));
        }
        Ok(ContactWorkload {
            model,
            rest,
            caches: [WheelsetContactCache::default(); 4],
            time: 0.0,
        })
    }

    fn rest_at(&self, y: f64) -> (f64, f64) {
        let position = (y / GRID_STEP + GRID_HALF as f64).clamp(0.0, (2 * GRID_HALF) as f64 - 1e-9);
        let i = position.floor() as usize;
        let t = position - i as f64;
        let (a, b) = (self.rest[i], self.rest[(i + 1).min(2 * GRID_HALF)]);
        (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2))
    }

    /// The four wheelset states at time `t`.
    pub fn states(&self, t: f64) -> [WheelsetState; 4] {
        let mut states = [WheelsetState::default(); 4];
        let omega = 2.0 * core::f64::consts::PI * SPEED / 20.0; // 20 m hunting wavelength
        for (i, state) in states.iter_mut().enumerate() {
            let phase = omega * t + 0.9 * i as f64;
            let lateral = 4e-3 * libm::sin(phase);
            let (vertical, roll) = self.rest_at(lateral);
            let s = SPEED * t + 2.5 * i as f64;
            let irregularity = |wavelength: f64, offset: f64| {
                let k = 2.0 * core::f64::consts::PI / wavelength;
                (
                    1e-3 * libm::sin(k * s + offset),
                    1e-3 * k * libm::cos(k * s + offset),
                )
            };
            let (left_lat, left_lat_slope) = irregularity(13.0, 0.0);
            let (left_vert, left_vert_slope) = irregularity(17.0, 1.0);
            let (right_lat, right_lat_slope) = irregularity(11.0, 2.0);
            let (right_vert, right_vert_slope) = irregularity(19.0, 3.0);
            *state = WheelsetState {
                lateral: lateral + 0.5 * (left_lat + right_lat),
                vertical: vertical - INDENTATION + 0.5 * (left_vert + right_vert),
                roll: roll + (left_vert - right_vert) / 1.5,
                yaw: 2e-3 * libm::cos(phase),
                lateral_rate: 4e-3 * omega * libm::cos(phase),
                vertical_rate: 0.0,
                roll_rate: 0.0,
                yaw_rate: -2e-3 * omega * libm::sin(phase),
                forward_speed: SPEED,
                spin: SPEED / self.model.geometry.nominal_rolling_radius,
                track_angular_velocity: [0.0; 3],
                left_rail: RailState {
                    lateral: left_lat,
                    vertical: left_vert,
                    lateral_slope: left_lat_slope,
                    vertical_slope: left_vert_slope,
                },
                right_rail: RailState {
                    lateral: right_lat,
                    vertical: right_vert,
                    lateral_slope: right_lat_slope,
                    vertical_slope: right_vert_slope,
                },
            };
        }
        states
    }

    /// Runs `evaluations` full evaluations (4 wheelsets × 2 wheels × tread and flange) and
    /// returns a checksum (sum of vertical contact forces) so the work cannot be optimised away.
    pub fn run(&mut self, evaluations: usize) -> f64 {
        let mut checksum = 0.0;
        for _ in 0..evaluations {
            let states = self.states(self.time);
            for (state, cache) in states.iter().zip(self.caches.iter_mut()) {
                checksum += self.model.evaluate(state, cache).force.z;
            }
            self.time += TIME_STEP;
        }
        checksum
    }

    /// Global searches done so far (all wheelsets).
    pub fn global_searches(&self) -> u64 {
        self.caches.iter().map(|c| c.global_searches).sum()
    }
}
