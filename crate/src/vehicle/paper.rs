//! The paper's light-rail vehicle (§2.1, Figure 2): one carbody, two bogie frames and four
//! wheelsets (Table 1) joined by 24 primary and 12 secondary spring-dampers (Table 2), built
//! from plain parameters.
//!
//! Table 2 lists only the elements of the leading wheelset's and the leading bogie's side
//! with η > 0; the rest follow from the vehicle's symmetry (§2.1):
//! - the other side: the XZ mirror, η → −η on both attachment points;
//! - the trailing wheelset of each bogie and the rear bogie's secondary suspension: the
//!   bogie's own YZ symmetry, ξ → −ξ on both attachment points (the bogies and the
//!   carbody ends are alike, so the rear bogie and its leading wheelset W3 repeat the front).
//!
//! One printed value is taken as a typo: the secondary lateral element's ζ_i on the carbody is
//! printed +0.650; with −0.650 (the value of the secondary longitudinal element) the element
//! lies horizontal at the bogie-side height ζ_j = 0.25 and its length in the nominal
//! configuration is 0.200 m = L0, like every other longitudinal and lateral element of the
//! table, whereas +0.650 would put P_i 1.3 m above P_j and preload a "lateral" spring with
//! 1.1 MN vertically. This function uses −0.650 (see [`SECONDARY_LATERAL_CARBODY_ZETA`]).
//!
//! Figure 8's measurement points are drawn but not dimensioned. The points used here are on
//! each body's longitudinal axis (η = ζ = 0) above the outer wheelsets for the bogie frames
//! (ξ = ±1.0 m, the wheelset positions of Table 1) and above the bogie centres for the
//! carbody (ξ = ±5.0 m).

use super::{Anchor, MeasurementPoint, RigidBody, SpringDamper, VehicleModel, STANDARD_GRAVITY};
use nalgebra::Vector3;

/// ζ_i of the secondary lateral element used instead of the printed +0.650 (module docs).
pub const SECONDARY_LATERAL_CARBODY_ZETA: f64 = -0.650;

/// Body indices of the paper's vehicle in [`paper_vehicle`] (Table 1 IDs minus one).
pub mod body {
    pub const CARBODY: usize = 0;
    pub const FRONT_BOGIE: usize = 1;
    pub const WHEELSET_1: usize = 2;
    pub const WHEELSET_2: usize = 3;
    pub const REAR_BOGIE: usize = 4;
    pub const WHEELSET_3: usize = 5;
    pub const WHEELSET_4: usize = 6;
}

/// One row of Table 2: an element of the leading wheelset / leading bogie, side η > 0.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementRow {
    pub group: &'static str,
    /// k, N/m.
    pub stiffness: f64,
    /// L0, m.
    pub free_length: f64,
    /// c, N·s/m.
    pub damping: f64,
    /// P_i in the frame of body i (bogie frame for primary, carbody for secondary), m.
    pub point_i: Vector3<f64>,
    /// P_j in the frame of body j (wheelset for primary, bogie frame for secondary), m.
    pub point_j: Vector3<f64>,
}

/// Table 1 (bodies) and Table 2 (element rows), SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperVehicleParameters {
    /// (name, mass kg, centre of mass m, principal inertia ξξ/ηη/ζζ kg·m²) in Table 1 order.
    pub bodies: Vec<(String, f64, Vector3<f64>, Vector3<f64>)>,
    /// Primary rows (longitudinal, lateral, vertical), bogie frame i → wheelset j.
    pub primary: Vec<ElementRow>,
    /// Secondary rows (longitudinal, lateral, vertical), carbody i → bogie frame j.
    pub secondary: Vec<ElementRow>,
}

impl Default for PaperVehicleParameters {
    /// The values printed in Tables 1 and 2 (kN converted to N).
    fn default() -> Self {
        let body = |name: &str, x, z, mass, ixx, iyy, izz| {
            (name.to_string(), mass, Vector3::new(x, 0.002, z), Vector3::new(ixx, iyy, izz))
        };
        let v = Vector3::new;
        Self {
            bodies: vec![
                body("Carbody", 7.0, 1.500, 20000.0, 20000.0, 200000.0, 200000.0),
                body("Front Bogie Frame", 12.0, 0.600, 3000.0, 3000.0, 3000.0, 3000.0),
                body("Front Wheelset (W1)", 13.0, 0.450, 1000.0, 1000.0, 100.0, 1000.0),
                body("Rear Wheelset (W2)", 11.0, 0.450, 1000.0, 1000.0, 100.0, 1000.0),
                body("Rear Bogie Frame", 2.0, 0.600, 3000.0, 3000.0, 3000.0, 3000.0),
                body("Front Wheelset (W3)", 3.0, 0.450, 1000.0, 1000.0, 100.0, 1000.0),
                body("Rear Wheelset (W4)", 1.0, 0.450, 1000.0, 1000.0, 100.0, 1000.0),
            ],
            primary: vec![
                ElementRow { group: "ps_long", stiffness: 1000e3, free_length: 0.200, damping: 10e3, point_i: v(1.200, 0.5275, -0.155), point_j: v(0.0, 0.5275, 0.0) },
                ElementRow { group: "ps_lat", stiffness: 1000e3, free_length: 0.200, damping: 10e3, point_i: v(1.000, 0.6275, -0.155), point_j: v(0.0, 0.4275, 0.0) },
                ElementRow { group: "ps_vert", stiffness: 500e3, free_length: 0.364, damping: 50e3, point_i: v(1.000, 0.5275, 0.145), point_j: v(0.0, 0.5275, 0.0) },
            ],
            secondary: vec![
                ElementRow { group: "ss_long", stiffness: 1000e3, free_length: 0.200, damping: 500e3, point_i: v(5.100, 0.5275, -0.650), point_j: v(-0.100, 0.5275, 0.250) },
                ElementRow { group: "ss_lat", stiffness: 1000e3, free_length: 0.200, damping: 50e3, point_i: v(5.000, 0.6275, SECONDARY_LATERAL_CARBODY_ZETA), point_j: v(0.0, 0.4275, 0.250) },
                ElementRow { group: "ss_vert", stiffness: 200e3, free_length: 0.745, damping: 50e3, point_i: v(5.000, 0.5275, -0.400), point_j: v(0.0, 0.5275, 0.0) },
            ],
        }
    }
}

/// XZ mirror of a body-frame point (left ↔ right side).
pub fn mirror_lateral(point: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(point.x, -point.y, point.z)
}

/// YZ mirror of a body-frame point (front ↔ rear).
pub fn mirror_longitudinal(point: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-point.x, point.y, point.z)
}

/// Expands Table 2 rows by the vehicle's symmetry (module docs) into the elements between
/// `body_i` and `body_j`, both sides; `rear` applies the ξ mirror.
fn expand_rows(rows: &[ElementRow], body_i: usize, body_j: usize, rear: bool, label: &str, out: &mut Vec<SpringDamper>) {
    for row in rows {
        for (side, mirror) in [("left", false), ("right", true)] {
            let mut point_i = row.point_i;
            let mut point_j = row.point_j;
            if rear {
                point_i = mirror_longitudinal(&point_i);
                point_j = mirror_longitudinal(&point_j);
            }
            if mirror {
                point_i = mirror_lateral(&point_i);
                point_j = mirror_lateral(&point_j);
            }
            out.push(SpringDamper {
                name: format!("{}_{label}_{side}", row.group),
                group: row.group.to_string(),
                body_i: Anchor::Body(body_i),
                body_j: Anchor::Body(body_j),
                point_i,
                point_j,
                stiffness: row.stiffness,
                damping: row.damping,
                free_length: row.free_length,
            });
        }
    }
}

/// The paper's vehicle at rest in its nominal (Table 1) configuration, body indices as in
/// [`body`], wheelsets W1..W4, measurement points `bogie_w1`, `bogie_w4`, `carbody_front`,
/// `carbody_rear` (module docs).
pub fn paper_vehicle(parameters: &PaperVehicleParameters) -> VehicleModel {
    use body::*;
    let bodies = parameters
        .bodies
        .iter()
        .map(|(name, mass, position, inertia)| RigidBody::at_rest(name, *mass, *inertia, *position))
        .collect();
    let mut spring_dampers = Vec::with_capacity(36);
    for (bogie, leading, trailing, name) in [
        (FRONT_BOGIE, WHEELSET_1, WHEELSET_2, ("w1", "w2")),
        (REAR_BOGIE, WHEELSET_3, WHEELSET_4, ("w3", "w4")),
    ] {
        expand_rows(&parameters.primary, bogie, leading, false, name.0, &mut spring_dampers);
        expand_rows(&parameters.primary, bogie, trailing, true, name.1, &mut spring_dampers);
    }
    expand_rows(&parameters.secondary, CARBODY, FRONT_BOGIE, false, "front", &mut spring_dampers);
    expand_rows(&parameters.secondary, CARBODY, REAR_BOGIE, true, "rear", &mut spring_dampers);
    let point = |name: &str, body, x| MeasurementPoint { name: name.to_string(), body, point: Vector3::new(x, 0.0, 0.0) };
    VehicleModel {
        bodies,
        spring_dampers,
        wheelsets: vec![WHEELSET_1, WHEELSET_2, WHEELSET_3, WHEELSET_4],
        measurement_points: vec![
            point("bogie_w1", FRONT_BOGIE, 1.0),
            point("bogie_w4", REAR_BOGIE, -1.0),
            point("carbody_front", CARBODY, 5.0),
            point("carbody_rear", CARBODY, -5.0),
        ],
        gravity: STANDARD_GRAVITY,
    }
}
