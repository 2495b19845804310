//! Body motion relative to a moving reference frame, for the wheel–rail contact, which works
//! in the local track frame (origin on the track centreline at the wheelset's distance s,
//! moving along the track at the forward speed, axes along / across / normal to the track).
//!
//! For a frame with origin o, rotation A_f (columns: frame axes in global coordinates),
//! origin velocity v_o and angular velocity ω_f (global), a body with centre r, rotation A,
//! velocity v and body angular velocity ω' has (classical relative kinematics):
//! - position d = A_fᵀ (r − o) and its rate in frame axes ḋ = A_fᵀ (v − v_o) − ω̃_f d, with
//!   ω̃_f = A_fᵀ ω_f;
//! - relative rotation A_rel = A_fᵀ A = Rz(ψ) Rx(φ) Ry(β): yaw ψ, roll φ, pitch β (the spin
//!   angle of a wheelset);
//! - relative angular velocity in frame axes ω_rel = A_fᵀ (A ω' − ω_f) = ψ̇ e_z + φ̇ Rz e_x
//!   + β̇ Rz Rx e_y, solved for the angle rates.
//!
//! Forces computed in the frame go back with [`ReferenceFrame::vector_to_global`] and are applied
//! at a global point with [`super::BodyLoad::add_force_at_point`].

use super::state::BodyState;
use super::system::BodyLoad;
use crate::track::TrackPoint;
use nalgebra::{Matrix3, Vector3};

/// A moving reference frame (e.g. the track frame at a wheelset).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceFrame {
    /// Origin, global coordinates, m.
    pub origin: Vector3<f64>,
    /// Frame → global rotation; columns are the frame's axes in global coordinates.
    pub rotation: Matrix3<f64>,
    /// Velocity of the origin, global axes, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity of the frame, global axes, rad/s.
    pub angular_velocity: Vector3<f64>,
}

/// A body's pose and velocities relative to a [`ReferenceFrame`], in frame axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeMotion {
    /// Centre of mass relative to the origin (longitudinal, lateral, vertical), m.
    pub position: Vector3<f64>,
    /// Rate of `position` as seen in the frame, m/s.
    pub velocity: Vector3<f64>,
    /// Body → frame rotation A_fᵀ A.
    pub rotation: Matrix3<f64>,
    /// Angular velocity of the body relative to the frame, frame axes, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// ψ, rad.
    pub yaw: f64,
    /// φ, rad.
    pub roll: f64,
    /// β (wheelset spin angle), rad.
    pub pitch: f64,
    /// ψ̇, rad/s.
    pub yaw_rate: f64,
    /// φ̇, rad/s.
    pub roll_rate: f64,
    /// β̇ (wheelset spin relative to the frame), rad/s.
    pub pitch_rate: f64,
    /// (sin ψ, cos ψ, sin φ, cos φ), for consumers that need them (the contact's wheel
    /// frames) without evaluating them again.
    pub yaw_roll_trig: (f64, f64, f64, f64),
}

impl ReferenceFrame {
    /// The inertial frame itself.
    pub fn global() -> Self {
        Self {
            origin: Vector3::zeros(),
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }

    /// The track frame at a centreline point for a vehicle running along the track at
    /// `speed`: origin on the centreline in the rail-top plane (z = 0); x along the track
    /// (heading θ), y to the left in the canted track plane, z normal to it. With the track
    /// module's convention (cant φ > 0 raises the right rail) the rotation is
    /// A = Rz(θ) Rx(−φ); the origin moves at V t, and the frame turns at
    /// ω = V κ e_z − V φ' Rz(θ) e_x (κ = dθ/ds, φ' = dφ/ds).
    pub fn on_track(point: &TrackPoint, speed: f64) -> Self {
        Self::on_track_with_heading_trig(point, speed, (libm::sin(point.heading), libm::cos(point.heading)))
    }

    /// As [`Self::on_track`] with (sin θ, cos θ) of the point's heading known.
    pub fn on_track_with_heading_trig(point: &TrackPoint, speed: f64, heading_trig: (f64, f64)) -> Self {
        let (sin_heading, cos_heading) = heading_trig;
        let (sin_cant, cos_cant) = (libm::sin(point.cant), libm::cos(point.cant));
        // Rz(θ) Rx(−φ)
        #[rustfmt::skip]
        let rotation = Matrix3::new(
            cos_heading, -sin_heading * cos_cant, -sin_heading * sin_cant,
            sin_heading, cos_heading * cos_cant, cos_heading * sin_cant,
            0.0, -sin_cant, cos_cant,
        );
        let tangent = Vector3::new(cos_heading, sin_heading, 0.0);
        Self {
            origin: Vector3::new(point.x, point.y, 0.0),
            rotation,
            velocity: tangent * speed,
            angular_velocity: Vector3::new(0.0, 0.0, speed * point.curvature)
                - tangent * (speed * point.cant_rate),
        }
    }

    /// A force and a moment (about the body's centre of mass) given in frame axes, as a
    /// global [`BodyLoad`] (e.g. the contact's wheelset resultant).
    #[inline]
    pub fn load_to_global(&self, force: &Vector3<f64>, moment: &Vector3<f64>) -> BodyLoad {
        BodyLoad {
            force: self.rotation * force,
            moment: self.rotation * moment,
        }
    }

    /// A frame-axes vector in global axes.
    #[inline]
    pub fn vector_to_global(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * local
    }

    /// A global vector in frame axes.
    #[inline]
    pub fn vector_to_local(&self, global: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.transpose() * global
    }

    /// A point given in frame coordinates, in global coordinates.
    #[inline]
    pub fn point_to_global(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.origin + self.rotation * local
    }

    /// A global point in frame coordinates.
    #[inline]
    pub fn point_to_local(&self, global: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.transpose() * (global - self.origin)
    }

    /// The body's motion relative to this frame (module docs for the formulas).
    pub fn relative_motion(&self, body: &BodyState) -> RelativeMotion {
        let to_local = self.rotation.transpose();
        let position = to_local * (body.position - self.origin);
        let frame_rate = to_local * self.angular_velocity;
        let velocity = to_local * (body.velocity - self.velocity) - frame_rate.cross(&position);
        let rotation = to_local * body.rotation;
        let angular_velocity = to_local * (body.angular_velocity_global() - self.angular_velocity);
        let (yaw, roll, pitch) = yaw_roll_pitch(&rotation);
        let trig = (libm::sin(yaw), libm::cos(yaw), libm::sin(roll), libm::cos(roll));
        let (yaw_rate, roll_rate, pitch_rate) = rates_from_trig(trig, &angular_velocity);
        RelativeMotion {
            position,
            velocity,
            rotation,
            angular_velocity,
            yaw,
            roll,
            pitch,
            yaw_rate,
            roll_rate,
            pitch_rate,
            yaw_roll_trig: trig,
        }
    }
}

/// Decomposes A = Rz(ψ) Rx(φ) Ry(β) into (ψ, φ, β); φ ∈ [−π/2, π/2].
pub fn yaw_roll_pitch(rotation: &Matrix3<f64>) -> (f64, f64, f64) {
    let roll = libm::asin(rotation[(2, 1)].clamp(-1.0, 1.0));
    let pitch = libm::atan2(-rotation[(2, 0)], rotation[(2, 2)]);
    let yaw = libm::atan2(-rotation[(0, 1)], rotation[(1, 1)]);
    (yaw, roll, pitch)
}

/// Angle rates (ψ̇, φ̇, β̇) from the relative angular velocity in frame axes (module docs),
/// with (sin ψ, cos ψ, sin φ, cos φ) of the angles; singular only at φ = ±π/2.
#[inline]
fn rates_from_trig(trig: (f64, f64, f64, f64), angular_velocity: &Vector3<f64>) -> (f64, f64, f64) {
    let (sin_yaw, cos_yaw, sin_roll, cos_roll) = trig;
    let w = angular_velocity;
    let roll_rate = cos_yaw * w.x + sin_yaw * w.y;
    let pitch_rate = (-sin_yaw * w.x + cos_yaw * w.y) / cos_roll;
    let yaw_rate = w.z - pitch_rate * sin_roll;
    (yaw_rate, roll_rate, pitch_rate)
}
