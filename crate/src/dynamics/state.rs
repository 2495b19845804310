//! The flat state vector: per body the Cartesian position of the centre of mass, the Euler
//! parameters (unit quaternion) of its orientation, the velocity of the centre of mass and the
//! angular velocity in body axes (paper §2: Cartesian coordinates; Nikravesh, *Computer-Aided
//! Analysis of Mechanical Systems*, 1988, §6 for Euler parameters).
//!
//! Layout of body b, offset 13 b:
//! `[x, y, z, e0, e1, e2, e3, vx, vy, vz, ω'ξ, ω'η, ω'ζ]` with e0 the scalar part.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Number of state components per body.
pub const BODY_STATE_LEN: usize = 13;
/// Offset of the position within a body's block.
pub const POSITION: usize = 0;
/// Offset of the Euler parameters (e0 scalar first).
pub const ORIENTATION: usize = 3;
/// Offset of the velocity (global axes).
pub const VELOCITY: usize = 7;
/// Offset of the angular velocity (body axes).
pub const ANGULAR_VELOCITY: usize = 10;

/// The kinematic state of one rigid body, with its rotation matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Centre of mass, global frame, m.
    pub position: Vector3<f64>,
    /// Body frame → global frame (normalised from the state's Euler parameters).
    pub orientation: UnitQuaternion<f64>,
    /// Rotation matrix of `orientation`: its columns are the body axes in global coordinates.
    pub rotation: Matrix3<f64>,
    /// Velocity of the centre of mass, global axes, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity in body axes, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl Default for BodyState {
    fn default() -> Self {
        Self {
            position: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

impl BodyState {
    /// Reads body `body` from a flat state; the quaternion is normalised, so a drifting norm
    /// never distorts the kinematics.
    #[inline]
    pub fn read(state: &[f64], body: usize) -> Self {
        let s = &state[body * BODY_STATE_LEN..(body + 1) * BODY_STATE_LEN];
        let quaternion = Quaternion::new(
            s[ORIENTATION],
            s[ORIENTATION + 1],
            s[ORIENTATION + 2],
            s[ORIENTATION + 3],
        );
        let orientation = UnitQuaternion::new_normalize(quaternion);
        Self {
            position: Vector3::new(s[POSITION], s[POSITION + 1], s[POSITION + 2]),
            rotation: rotation_matrix(&orientation),
            orientation,
            velocity: Vector3::new(s[VELOCITY], s[VELOCITY + 1], s[VELOCITY + 2]),
            angular_velocity: Vector3::new(
                s[ANGULAR_VELOCITY],
                s[ANGULAR_VELOCITY + 1],
                s[ANGULAR_VELOCITY + 2],
            ),
        }
    }

    /// Writes the body into a flat state (quaternion as stored, e0 first).
    pub fn write(&self, state: &mut [f64], body: usize) {
        let s = &mut state[body * BODY_STATE_LEN..(body + 1) * BODY_STATE_LEN];
        s[POSITION..POSITION + 3].copy_from_slice(self.position.as_slice());
        let q = self.orientation.quaternion();
        s[ORIENTATION] = q.w;
        s[ORIENTATION + 1] = q.i;
        s[ORIENTATION + 2] = q.j;
        s[ORIENTATION + 3] = q.k;
        s[VELOCITY..VELOCITY + 3].copy_from_slice(self.velocity.as_slice());
        s[ANGULAR_VELOCITY..ANGULAR_VELOCITY + 3].copy_from_slice(self.angular_velocity.as_slice());
    }

    /// A body state from its parts (the rotation matrix is derived).
    pub fn new(
        position: Vector3<f64>,
        orientation: UnitQuaternion<f64>,
        velocity: Vector3<f64>,
        angular_velocity: Vector3<f64>,
    ) -> Self {
        Self {
            position,
            rotation: rotation_matrix(&orientation),
            orientation,
            velocity,
            angular_velocity,
        }
    }

    /// Global position of a body-fixed point given in body coordinates.
    #[inline]
    pub fn point_position(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.position + self.rotation * local
    }

    /// Global velocity of a body-fixed point: v + A (ω' × s').
    #[inline]
    pub fn point_velocity(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.rotation * self.angular_velocity.cross(local)
    }

    /// Angular velocity in global axes, A ω'.
    #[inline]
    pub fn angular_velocity_global(&self) -> Vector3<f64> {
        self.rotation * self.angular_velocity
    }
}

/// Rotation matrix of a unit quaternion (Nikravesh eq. 6.19), without transcendental functions.
#[inline]
pub fn rotation_matrix(orientation: &UnitQuaternion<f64>) -> Matrix3<f64> {
    let q = orientation.quaternion();
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    Matrix3::new(
        1.0 - 2.0 * (yy + zz),
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        1.0 - 2.0 * (xx + zz),
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        1.0 - 2.0 * (xx + yy),
    )
}

/// Unit quaternion of a rotation by |v| about v/|v| (v in rad), using `libm` so native and
/// wasm builds give the same bits.
pub fn quaternion_from_rotation_vector(rotation: &Vector3<f64>) -> UnitQuaternion<f64> {
    let angle = rotation.norm();
    if angle < 1e-300 {
        return UnitQuaternion::identity();
    }
    let half = 0.5 * angle;
    let s = libm::sin(half) / angle;
    UnitQuaternion::new_unchecked(Quaternion::new(
        libm::cos(half),
        rotation.x * s,
        rotation.y * s,
        rotation.z * s,
    ))
}

/// Unit quaternion of the rotation Rz(yaw) · Rx(roll) · Ry(pitch) (yaw about the frame's
/// vertical, then roll about the rotated longitudinal axis, then pitch — for a wheelset the
/// spin — about the body's lateral axis); the inverse of
/// [`super::frame::yaw_roll_pitch`].
pub fn quaternion_from_yaw_roll_pitch(yaw: f64, roll: f64, pitch: f64) -> UnitQuaternion<f64> {
    let about = |axis: Vector3<f64>, angle: f64| quaternion_from_rotation_vector(&(axis * angle));
    about(Vector3::z(), yaw) * about(Vector3::x(), roll) * about(Vector3::y(), pitch)
}

/// Absolute tolerances per kind of state component (and one relative tolerance) for the
/// error control of a flat multibody state; [`StateTolerances::tolerances`] lays them out
/// like the state. The relative tolerance applies to velocities and angular velocities only:
/// positions grow to the track length (2000 m), where a relative tolerance would allow
/// millimetres of error, and Euler parameters are of order one, so both are controlled
/// absolutely. The defaults are a starting point for a convergence study, not its result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateTolerances {
    pub relative: f64,
    /// m.
    pub position: f64,
    /// Euler parameters (dimensionless, ≈ half an angle in rad).
    pub orientation: f64,
    /// m/s.
    pub velocity: f64,
    /// rad/s.
    pub angular_velocity: f64,
}

impl Default for StateTolerances {
    fn default() -> Self {
        Self {
            relative: 1e-6,
            position: 1e-7,
            orientation: 1e-7,
            velocity: 1e-5,
            angular_velocity: 1e-4,
        }
    }
}

impl StateTolerances {
    /// Per-component tolerances for `bodies` bodies.
    pub fn tolerances(&self, bodies: usize) -> crate::integrate::Tolerances {
        let mut absolute = Vec::with_capacity(bodies * BODY_STATE_LEN);
        for _ in 0..bodies {
            absolute.extend_from_slice(&[self.position; 3]);
            absolute.extend_from_slice(&[self.orientation; 4]);
            absolute.extend_from_slice(&[self.velocity; 3]);
            absolute.extend_from_slice(&[self.angular_velocity; 3]);
        }
        let mut relative = Vec::with_capacity(bodies * BODY_STATE_LEN);
        for _ in 0..bodies {
            relative.extend_from_slice(&[0.0; 7]);
            relative.extend_from_slice(&[self.relative; 6]);
        }
        crate::integrate::Tolerances::per_component(relative, absolute)
    }

    /// All tolerances multiplied by `factor` (halving for the convergence check).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            relative: self.relative * factor,
            position: self.position * factor,
            orientation: self.orientation * factor,
            velocity: self.velocity * factor,
            angular_velocity: self.angular_velocity * factor,
        }
    }
}
