//! The study's vehicle section (`study.vehicle`: paper Table 1 bodies, Table 2 spring-dampers
//! completed by the XZ symmetry, Figure 8 measurement points) as a [`VehicleModel`].
//!
//! This is the one place where the vehicle model meets the document schema; it only renames
//! and resolves body names to indices. Bodies start at rest at their Table 1 centres of mass
//! with axes parallel to the global frame; wheelsets are the bodies with role `wheelset`, in
//! document order (W1, W2, ... front to rear for the paper's vehicle). Gravity is
//! [`super::STANDARD_GRAVITY`] (9.81 m/s², the value the paper's reference checks use).

use super::{Anchor, MeasurementPoint, RigidBody, SpringDamper, VehicleError, VehicleModel};
use crate::study::{BodyRole, Vehicle};
use nalgebra::Vector3;

/// Converts and validates `vehicle`; errors name the document field
/// (`vehicle.spring_dampers[3].body_i: no body named "w9"`, `vehicle.bodies[2].mass: must be
/// > 0 (got 0)`). Wheelsets are not separate fields, so a `DuplicateWheelset` cannot occur.
pub fn vehicle_from_study(vehicle: &Vehicle) -> Result<VehicleModel, VehicleError> {
    let index_of = |field: String, name: &str| {
        vehicle
            .bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| VehicleError::UnknownBodyName {
                field,
                name: name.to_string(),
            })
    };
    let vector = |v: &[f64; 3]| Vector3::new(v[0], v[1], v[2]);
    let bodies = vehicle
        .bodies
        .iter()
        .map(|b| {
            RigidBody::at_rest(
                &b.name,
                b.mass,
                vector(&b.inertia),
                vector(&b.centre_of_mass),
            )
        })
        .collect();
    let mut spring_dampers = Vec::with_capacity(vehicle.spring_dampers.len());
    for (index, element) in vehicle.spring_dampers.iter().enumerate() {
        let field = |name: &str| format!("vehicle.spring_dampers[{index}].{name}");
        spring_dampers.push(SpringDamper {
            name: element.name.clone(),
            group: element.group.as_str().to_string(),
            body_i: Anchor::Body(index_of(field("body_i"), &element.body_i)?),
            body_j: Anchor::Body(index_of(field("body_j"), &element.body_j)?),
            point_i: vector(&element.point_i),
            point_j: vector(&element.point_j),
            stiffness: element.k,
            damping: element.c,
            free_length: element.free_length,
        });
    }
    let mut measurement_points = Vec::with_capacity(vehicle.measurement_points.len());
    for (index, point) in vehicle.measurement_points.iter().enumerate() {
        measurement_points.push(MeasurementPoint {
            name: point.name.clone(),
            body: index_of(
                format!("vehicle.measurement_points[{index}].body"),
                &point.body,
            )?,
            point: vector(&point.point),
        });
    }
    let wheelsets = vehicle
        .bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| b.role == BodyRole::Wheelset)
        .map(|(index, _)| index)
        .collect();
    let model = VehicleModel {
        bodies,
        spring_dampers,
        wheelsets,
        measurement_points,
        gravity: super::STANDARD_GRAVITY,
    };
    model
        .validate()
        .map_err(|error| error.prefixed("vehicle"))?;
    Ok(model)
}
