//! The multibody vehicle model as plain data (paper §2.1, Table 1 and Table 2, Figure 8):
//! rigid bodies with mass and inertia about the centre of mass, point-to-point linear
//! spring-dampers between body-fixed attachment points, the wheelset bodies the contact acts
//! on, and the measurement points where the recording takes accelerometer readings.
//!
//! Frames: the global frame is X forward, Y left, Z up (gravity along −Z), as the paper's
//! Table 1 coordinates (centres of mass at Z = 0.45 … 1.5 m). Each body frame (ξ, η, ζ) has
//! its origin at the body's centre of mass; inertia and attachment points are given in it.
//! Any number of bodies, elements and wheelsets is allowed; [`VehicleModel::validate`]
//! refuses an impossible model with an error that names the field.
//!
//! The paper's vehicle is data: the default study carries it (`study::default_study`) and
//! [`from_study::vehicle_from_study`] turns a study's vehicle section into this model.

pub mod from_study;

pub use from_study::vehicle_from_study;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Standard gravity used by the paper's reference checks (wheel-rail-data.md §8: g = 9.81),
/// the track module's value, so speeds from the NCA and the vehicle's weight agree.
pub const STANDARD_GRAVITY: f64 = crate::track::GRAVITY;

/// A rigid body with six degrees of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    pub name: String,
    /// kg.
    pub mass: f64,
    /// Inertia tensor about the centre of mass in body axes, kg·m² (symmetric, positive
    /// definite). Table 1 gives the principal moments ξξ/ηη/ζζ.
    pub inertia: Matrix3<f64>,
    /// Initial position of the centre of mass in the global frame, m.
    pub position: Vector3<f64>,
    /// Initial orientation of the body frame relative to the global frame.
    pub orientation: UnitQuaternion<f64>,
    /// Initial velocity of the centre of mass (global axes), m/s.
    pub velocity: Vector3<f64>,
    /// Initial angular velocity in body axes, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl RigidBody {
    /// A body at rest at `position`, axes parallel to the global frame, principal moments
    /// of inertia (ξξ, ηη, ζζ) as Table 1 lists them.
    pub fn at_rest(
        name: &str,
        mass: f64,
        principal_inertia: Vector3<f64>,
        position: Vector3<f64>,
    ) -> Self {
        Self {
            name: name.to_string(),
            mass,
            inertia: Matrix3::from_diagonal(&principal_inertia),
            position,
            orientation: UnitQuaternion::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

/// What an attachment point is fixed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The inertial (global) frame; the point is given in global coordinates.
    Ground,
    /// Body with this index in [`VehicleModel::bodies`]; the point is in its body frame.
    Body(usize),
}

/// A linear spring and damper in parallel acting along the line between two points
/// (paper Table 2): tension `k (L − L0) + c dL/dt` with L the current distance between the
/// points and L0 the free (undeformed) length, so the preload comes from L0.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringDamper {
    pub name: String,
    /// Suspension group (`ps_long`, `ps_lat`, `ps_vert`, `ss_long`, `ss_lat`, `ss_vert`, or
    /// any label), so design variables can address the element.
    pub group: String,
    pub body_i: Anchor,
    pub body_j: Anchor,
    /// Attachment point P_i in body i's frame (global if ground), m.
    pub point_i: Vector3<f64>,
    /// Attachment point P_j in body j's frame (global if ground), m.
    pub point_j: Vector3<f64>,
    /// k, N/m.
    pub stiffness: f64,
    /// c, N·s/m.
    pub damping: f64,
    /// L0, m.
    pub free_length: f64,
}

/// A point fixed to a body where an accelerometer is read (paper Figure 8).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementPoint {
    pub name: String,
    pub body: usize,
    /// Position in the body frame, m.
    pub point: Vector3<f64>,
}

/// A complete vehicle: bodies, force elements, wheelsets and measurement points.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModel {
    pub bodies: Vec<RigidBody>,
    pub spring_dampers: Vec<SpringDamper>,
    /// Indices of the bodies that are wheelsets, front to rear (W1, W2, ...).
    pub wheelsets: Vec<usize>,
    pub measurement_points: Vec<MeasurementPoint>,
    /// Magnitude of gravity, m/s², acting along global −Z.
    pub gravity: f64,
}

/// An impossible vehicle model. Every variant names the offending field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VehicleError {
    #[error("{field}: must be > 0 (got {value})")]
    NotPositive { field: String, value: f64 },
    #[error("{field}: must be >= 0 (got {value})")]
    Negative { field: String, value: f64 },
    #[error("{field}: not finite ({value})")]
    NotFinite { field: String, value: f64 },
    #[error("{field}: body {body} does not exist (the model has {body_count} bodies)")]
    MissingBody {
        field: String,
        body: usize,
        body_count: usize,
    },
    #[error("{field}: inertia tensor must be symmetric and positive definite ({reason})")]
    Inertia { field: String, reason: &'static str },
    #[error("{field}: both ends are attached to the same {what}")]
    SameAnchor { field: String, what: String },
    #[error("{field}: attachment points coincide ({length} m apart), the force has no direction")]
    ZeroLength { field: String, length: f64 },
    #[error("{field}: body {body} is listed as a wheelset twice")]
    DuplicateWheelset { field: String, body: usize },
    #[error("{field}: no body named \"{name}\"")]
    UnknownBodyName { field: String, name: String },
    #[error("{field}: the model has no body")]
    NoBodies { field: String },
}

impl VehicleError {
    /// The same error with `prefix.` in front of the field path (e.g. `vehicle`).
    pub fn prefixed(self, prefix: &str) -> Self {
        use VehicleError::*;
        let p = |field: String| format!("{prefix}.{field}");
        match self {
            NotPositive { field, value } => NotPositive {
                field: p(field),
                value,
            },
            Negative { field, value } => Negative {
                field: p(field),
                value,
            },
            NotFinite { field, value } => NotFinite {
                field: p(field),
                value,
            },
            MissingBody {
                field,
                body,
                body_count,
            } => MissingBody {
                field: p(field),
                body,
                body_count,
            },
            Inertia { field, reason } => Inertia {
                field: p(field),
                reason,
            },
            SameAnchor { field, what } => SameAnchor {
                field: p(field),
                what,
            },
            ZeroLength { field, length } => ZeroLength {
                field: p(field),
                length,
            },
            DuplicateWheelset { field, body } => DuplicateWheelset {
                field: p(field),
                body,
            },
            UnknownBodyName { field, name } => UnknownBodyName { field, name },
            NoBodies { field } => NoBodies { field: p(field) },
        }
    }
}

impl VehicleModel {
    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Index of the body named `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Checks that the model can be simulated: positive masses, symmetric positive definite
    /// inertia, finite initial state, existing bodies, non-negative k, c and L0, elements with
    /// distinct ends that are not initially coincident.
    pub fn validate(&self) -> Result<(), VehicleError> {
        if self.bodies.is_empty() {
            return Err(VehicleError::NoBodies {
                field: "bodies".to_string(),
            });
        }
        finite("gravity", self.gravity)?;
        non_negative("gravity", self.gravity)?;
        for (index, body) in self.bodies.iter().enumerate() {
            let field = |name: &str| format!("bodies[{index}].{name}");
            finite(&field("mass"), body.mass)?;
            if body.mass <= 0.0 {
                return Err(VehicleError::NotPositive {
                    field: field("mass"),
                    value: body.mass,
                });
            }
            check_inertia(&field("inertia"), &body.inertia)?;
            for (name, vector) in [
                ("position", &body.position),
                ("velocity", &body.velocity),
                ("angular_velocity", &body.angular_velocity),
            ] {
                for value in vector.iter() {
                    finite(&field(name), *value)?;
                }
            }
            for value in body.orientation.coords.iter() {
                finite(&field("orientation"), *value)?;
            }
        }
        let body_count = self.bodies.len();
        let check_anchor = |field: String, anchor: Anchor| match anchor {
            Anchor::Body(body) if body >= body_count => Err(VehicleError::MissingBody {
                field,
                body,
                body_count,
            }),
            _ => Ok(()),
        };
        for (index, element) in self.spring_dampers.iter().enumerate() {
            let field = |name: &str| format!("spring_dampers[{index}].{name}");
            check_anchor(field("body_i"), element.body_i)?;
            check_anchor(field("body_j"), element.body_j)?;
            if element.body_i == element.body_j {
                let what = match element.body_i {
                    Anchor::Ground => "ground".to_string(),
                    Anchor::Body(body) => format!("body {body}"),
                };
                return Err(VehicleError::SameAnchor {
                    field: field("body_j"),
                    what,
                });
            }
            for (name, value) in [
                ("stiffness", element.stiffness),
                ("damping", element.damping),
                ("free_length", element.free_length),
            ] {
                finite(&field(name), value)?;
                non_negative(&field(name), value)?;
            }
            for (name, point) in [("point_i", &element.point_i), ("point_j", &element.point_j)] {
                for value in point.iter() {
                    finite(&field(name), *value)?;
                }
            }
            let length = (self.initial_point(element.body_j, &element.point_j)
                - self.initial_point(element.body_i, &element.point_i))
            .norm();
            if length < 1e-9 {
                return Err(VehicleError::ZeroLength {
                    field: field("point_j"),
                    length,
                });
            }
        }
        for (index, &body) in self.wheelsets.iter().enumerate() {
            let field = format!("wheelsets[{index}]");
            check_anchor(field.clone(), Anchor::Body(body))?;
            if self.wheelsets[..index].contains(&body) {
                return Err(VehicleError::DuplicateWheelset { field, body });
            }
        }
        for (index, point) in self.measurement_points.iter().enumerate() {
            check_anchor(
                format!("measurement_points[{index}].body"),
                Anchor::Body(point.body),
            )?;
            for value in point.point.iter() {
                finite(&format!("measurement_points[{index}].point"), *value)?;
            }
        }
        Ok(())
    }

    /// Global position of an attachment point in the initial configuration.
    pub fn initial_point(&self, anchor: Anchor, point: &Vector3<f64>) -> Vector3<f64> {
        match anchor {
            Anchor::Ground => *point,
            Anchor::Body(index) => match self.bodies.get(index) {
                Some(body) => body.position + body.orientation * point,
                None => *point,
            },
        }
    }
}

fn finite(field: &str, value: f64) -> Result<(), VehicleError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(VehicleError::NotFinite {
            field: field.to_string(),
            value,
        })
    }
}

fn non_negative(field: &str, value: f64) -> Result<(), VehicleError> {
    if value >= 0.0 {
        Ok(())
    } else {
        Err(VehicleError::Negative {
            field: field.to_string(),
            value,
        })
    }
}

fn check_inertia(field: &str, inertia: &Matrix3<f64>) -> Result<(), VehicleError> {
    for value in inertia.iter() {
        finite(field, *value)?;
    }
    let scale = inertia.abs().max().max(f64::MIN_POSITIVE);
    if (inertia - inertia.transpose()).abs().max() > 1e-12 * scale {
        return Err(VehicleError::Inertia {
            field: field.to_string(),
            reason: "not symmetric",
        });
    }
    // Sylvester's criterion: all leading principal minors positive.
    let m = inertia;
    let minor1 = m[(0, 0)];
    let minor2 = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let minor3 = m.determinant();
    if !(minor1 > 0.0 && minor2 > 0.0 && minor3 > 0.0) {
        return Err(VehicleError::Inertia {
            field: field.to_string(),
            reason: "not positive definite",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests;
