//! Equations of motion of unconstrained rigid bodies joined by spring-dampers.
//!
//! The vehicle has no kinematic joints (paper §2.1: bodies joined by force elements only), so
//! eq. (1) has no constraint rows and reduces, per body, to the Newton–Euler equations in
//! Cartesian coordinates with Euler parameters (Nikravesh 1988, §6.5 and §11):
//!
//! - m r̈ = m g + Σ f (global axes);
//! - J' ω̇' = n' − ω̃' J' ω' (Euler's equations in body axes, full inertia tensor J');
//! - ṗ = ½ p ⊗ (0, ω') (Euler-parameter kinematics) + λ (1 − pᵀp) p.
//!
//! The last term is a constraint stabilisation: the exact flow keeps |p| = 1, the integrator
//! only to its tolerance, and this term pulls the norm back with rate 2λ
//! ([`QUATERNION_STABILISATION`] = 10 s⁻¹, slow against the vehicle's dynamics, far inside the
//! integrator's stability region). The kinematics always uses p/|p|, so a residual norm error
//! never distorts the rotation. Nothing is renormalised between steps, which would break the
//! FSAL derivative of the integrator.
//!
//! A spring-damper (Table 2) between points P_i and P_j with d = P_j − P_i, L = |d|, u = d/L,
//! L̇ = u · (v_Pj − v_Pi) carries the tension T = k (L − L0) + c L̇; body i receives +T u at P_i,
//! body j −T u at P_j. External loads (the wheel–rail contact) come from an
//! [`ExternalForces`] provider, called once per right-hand side with the state of every body.

use super::state::{BodyState, ANGULAR_VELOCITY, BODY_STATE_LEN, ORIENTATION, POSITION, VELOCITY};
use crate::integrate::OdeSystem;
use crate::vehicle::{Anchor, VehicleError, VehicleModel};
use nalgebra::{Matrix3, Vector3};
use std::convert::Infallible;

/// Rate λ (1/s) of the Euler-parameter norm stabilisation (module docs).
pub const QUATERNION_STABILISATION: f64 = 10.0;

/// Force and moment on a body: force in global axes, moment about the centre of mass in
/// global axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyLoad {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

impl BodyLoad {
    /// Adds a force (global axes) applied at a global point of the body.
    #[inline]
    pub fn add_force_at_point(
        &mut self,
        body: &BodyState,
        force: &Vector3<f64>,
        point: &Vector3<f64>,
    ) {
        self.force += force;
        self.moment += (point - body.position).cross(force);
    }

    /// Adds a pure moment (global axes).
    #[inline]
    pub fn add_moment(&mut self, moment: &Vector3<f64>) {
        self.moment += moment;
    }
}

/// Loads from outside the vehicle model (the wheel–rail contact).
///
/// Called once per right-hand side with the time and the state of every body (index as in
/// [`VehicleModel::bodies`]); `loads` arrives zeroed and receives forces and moments to add.
/// The provider may keep its own per-wheel results (normal loads, creep forces) for the
/// recording, as of its last call.
pub trait ExternalForces {
    type Error: std::error::Error + 'static;
    fn add_loads(
        &mut self,
        time: f64,
        bodies: &[BodyState],
        loads: &mut [BodyLoad],
    ) -> Result<(), Self::Error>;
}

/// No external loads: the vehicle under gravity and its own elements only.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoExternalForces;

impl ExternalForces for NoExternalForces {
    type Error = Infallible;
    fn add_loads(
        &mut self,
        _time: f64,
        _bodies: &[BodyState],
        _loads: &mut [BodyLoad],
    ) -> Result<(), Infallible> {
        Ok(())
    }
}

/// Length, rate and tension of one spring-damper at the last evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElementState {
    /// L, m.
    pub length: f64,
    /// dL/dt, m/s.
    pub rate: f64,
    /// k (L − L0) + c dL/dt, N; positive in tension, negative in compression.
    pub tension: f64,
}

#[derive(Debug, Clone, Copy)]
struct Element {
    body_i: Option<usize>,
    body_j: Option<usize>,
    point_i: Vector3<f64>,
    point_j: Vector3<f64>,
    stiffness: f64,
    damping: f64,
    free_length: f64,
}

/// The vehicle model as an ODE system y' = f(t, y) over the flat state of
/// [`super::state`], with the work arrays for an allocation-free right-hand side.
#[derive(Debug, Clone)]
pub struct MultibodySystem<E> {
    model: VehicleModel,
    external: E,
    mass: Vec<f64>,
    inertia: Vec<Matrix3<f64>>,
    inverse_inertia: Vec<Matrix3<f64>>,
    elements: Vec<Element>,
    gravity: Vector3<f64>,
    bodies: Vec<BodyState>,
    angular_velocity_global: Vec<Vector3<f64>>,
    loads: Vec<BodyLoad>,
    external_loads: Vec<BodyLoad>,
    element_states: Vec<ElementState>,
    quaternion_stabilisation: f64,
}

impl<E: ExternalForces> MultibodySystem<E> {
    /// Validates the model and prepares the work arrays.
    pub fn new(model: VehicleModel, external: E) -> Result<Self, VehicleError> {
        model.validate()?;
        let n = model.bodies.len();
        let mut inverse_inertia = Vec::with_capacity(n);
        for (index, body) in model.bodies.iter().enumerate() {
            let inverse = body
                .inertia
                .try_inverse()
                .ok_or_else(|| VehicleError::Inertia {
                    field: format!("bodies[{index}].inertia"),
                    reason: "singular",
                })?;
            inverse_inertia.push(inverse);
        }
        let anchor = |a: Anchor| match a {
            Anchor::Ground => None,
            Anchor::Body(b) => Some(b),
        };
        let elements = model
            .spring_dampers
            .iter()
            .map(|e| Element {
                body_i: anchor(e.body_i),
                body_j: anchor(e.body_j),
                point_i: e.point_i,
                point_j: e.point_j,
                stiffness: e.stiffness,
                damping: e.damping,
                free_length: e.free_length,
            })
            .collect();
        Ok(Self {
            mass: model.bodies.iter().map(|b| b.mass).collect(),
            inertia: model.bodies.iter().map(|b| b.inertia).collect(),
            inverse_inertia,
            elements,
            gravity: Vector3::new(0.0, 0.0, -model.gravity),
            bodies: vec![BodyState::default(); n],
            angular_velocity_global: vec![Vector3::zeros(); n],
            loads: vec![BodyLoad::default(); n],
            external_loads: vec![BodyLoad::default(); n],
            element_states: vec![ElementState::default(); model.spring_dampers.len()],
            quaternion_stabilisation: QUATERNION_STABILISATION,
            model,
            external,
        })
    }

    /// Sets the rate λ (1/s, ≥ 0) of the Euler-parameter norm stabilisation; 0 switches it
    /// off. Default [`QUATERNION_STABILISATION`].
    pub fn set_quaternion_stabilisation(&mut self, rate: f64) {
        self.quaternion_stabilisation = if rate.is_finite() && rate > 0.0 {
            rate
        } else {
            0.0
        };
    }

    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    pub fn external(&self) -> &E {
        &self.external
    }

    pub fn external_mut(&mut self) -> &mut E {
        &mut self.external
    }

    /// Gives back the external-force provider.
    pub fn into_parts(self) -> (VehicleModel, E) {
        (self.model, self.external)
    }

    pub fn body_count(&self) -> usize {
        self.mass.len()
    }

    /// Gravity vector (global), m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The model's initial configuration as a flat state.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut state = vec![0.0; self.mass.len() * BODY_STATE_LEN];
        for (index, body) in self.model.bodies.iter().enumerate() {
            BodyState::new(
                body.position,
                body.orientation,
                body.velocity,
                body.angular_velocity,
            )
            .write(&mut state, index);
        }
        state
    }

    /// Body states of the last evaluation.
    pub fn bodies(&self) -> &[BodyState] {
        &self.bodies
    }

    /// Total loads (gravity, elements, external) of the last evaluation.
    pub fn loads(&self) -> &[BodyLoad] {
        &self.loads
    }

    /// External loads of the last evaluation.
    pub fn external_loads(&self) -> &[BodyLoad] {
        &self.external_loads
    }

    /// Spring-damper lengths, rates and tensions of the last evaluation.
    pub fn element_states(&self) -> &[ElementState] {
        &self.element_states
    }

    /// Evaluates all loads at (time, state): gravity, spring-dampers and the external provider.
    pub fn compute_loads(&mut self, time: f64, state: &[f64]) -> Result<(), E::Error> {
        for b in 0..self.mass.len() {
            let body = BodyState::read(state, b);
            self.angular_velocity_global[b] = body.rotation * body.angular_velocity;
            self.bodies[b] = body;
            self.external_loads[b] = BodyLoad::default();
            self.loads[b] = BodyLoad {
                force: self.gravity * self.mass[b],
                moment: Vector3::zeros(),
            };
        }
        {
            let _timer = crate::perf::time(crate::perf::Section::WheelRail);
            self.external
                .add_loads(time, &self.bodies, &mut self.external_loads)?;
        }
        for (load, external) in self.loads.iter_mut().zip(&self.external_loads) {
            load.force += external.force;
            load.moment += external.moment;
        }
        for (element, element_state) in self.elements.iter().zip(self.element_states.iter_mut()) {
            let (point_i, velocity_i, arm_i) = match element.body_i {
                Some(b) => {
                    let arm = self.bodies[b].rotation * element.point_i;
                    (
                        self.bodies[b].position + arm,
                        self.bodies[b].velocity + self.angular_velocity_global[b].cross(&arm),
                        arm,
                    )
                }
                None => (element.point_i, Vector3::zeros(), Vector3::zeros()),
            };
            let (point_j, velocity_j, arm_j) = match element.body_j {
                Some(b) => {
                    let arm = self.bodies[b].rotation * element.point_j;
                    (
                        self.bodies[b].position + arm,
                        self.bodies[b].velocity + self.angular_velocity_global[b].cross(&arm),
                        arm,
                    )
                }
                None => (element.point_j, Vector3::zeros(), Vector3::zeros()),
            };
            let separation = point_j - point_i;
            let length = separation.norm();
            // Coincident points (never in a valid model's motion) give no direction: no force.
            let direction = if length > 0.0 {
                separation / length
            } else {
                Vector3::zeros()
            };
            let rate = direction.dot(&(velocity_j - velocity_i));
            let tension =
                element.stiffness * (length - element.free_length) + element.damping * rate;
            *element_state = ElementState {
                length,
                rate,
                tension,
            };
            let force_on_i = direction * tension;
            if let Some(b) = element.body_i {
                self.loads[b].force += force_on_i;
                self.loads[b].moment += arm_i.cross(&force_on_i);
            }
            if let Some(b) = element.body_j {
                self.loads[b].force -= force_on_i;
                self.loads[b].moment -= arm_j.cross(&force_on_i);
            }
        }
        Ok(())
    }

    /// Global position of measurement point `index` (see [`VehicleModel::measurement_points`]).
    pub fn measurement_point_position(&self, state: &[f64], index: usize) -> Option<Vector3<f64>> {
        let point = self.model.measurement_points.get(index)?;
        Some(BodyState::read(state, point.body).point_position(&point.point))
    }

    /// What an accelerometer fixed to the body at measurement point `index` reads, in body
    /// axes: the point's acceleration minus gravity,
    /// a' = Aᵀ (r̈ − g) + ω̇' × s' + ω' × (ω' × s'). At rest it reads +g along the body's
    /// vertical axis. `derivative` must be f(t, state).
    pub fn accelerometer(
        &self,
        state: &[f64],
        derivative: &[f64],
        index: usize,
    ) -> Option<Vector3<f64>> {
        let point = self.model.measurement_points.get(index)?;
        Some(self.accelerometer_at(state, derivative, point.body, &point.point))
    }

    /// Accelerometer reading (body axes) at a body-fixed point `local` of body `body`.
    pub fn accelerometer_at(
        &self,
        state: &[f64],
        derivative: &[f64],
        body: usize,
        local: &Vector3<f64>,
    ) -> Vector3<f64> {
        let state_body = BodyState::read(state, body);
        let d = &derivative[body * BODY_STATE_LEN..(body + 1) * BODY_STATE_LEN];
        let acceleration = Vector3::new(d[VELOCITY], d[VELOCITY + 1], d[VELOCITY + 2]);
        let angular_acceleration = Vector3::new(
            d[ANGULAR_VELOCITY],
            d[ANGULAR_VELOCITY + 1],
            d[ANGULAR_VELOCITY + 2],
        );
        let omega = state_body.angular_velocity;
        state_body.rotation.transpose() * (acceleration - self.gravity)
            + angular_acceleration.cross(local)
            + omega.cross(&omega.cross(local))
    }

    /// All measurement points' accelerometer readings into `out` (one per point).
    pub fn measure(&self, state: &[f64], derivative: &[f64], out: &mut [Vector3<f64>]) {
        for (point, reading) in self.model.measurement_points.iter().zip(out.iter_mut()) {
            *reading = self.accelerometer_at(state, derivative, point.body, &point.point);
        }
    }

    /// Channel names of the accelerometer recording (CONTRACTS.md): `ay_<point>` and
    /// `az_<point>` for every measurement point, in point order.
    pub fn accelerometer_channel_names(&self) -> Vec<String> {
        self.model
            .measurement_points
            .iter()
            .flat_map(|p| [format!("ay_{}", p.name), format!("az_{}", p.name)])
            .collect()
    }

    /// The recorded accelerometer channels (paper §3.1, Figure 8): for every measurement point
    /// the lateral reading ÿ and the vertical reading z̈ with the static 1 g removed (z̈ − g), in
    /// the body's axes, m/s², written as pairs into `out` (two values per point, the order of
    /// [`Self::accelerometer_channel_names`]). `derivative` must be f(t, state).
    pub fn accelerometer_channels(&self, state: &[f64], derivative: &[f64], out: &mut [f64]) {
        let g = self.model.gravity;
        for (point, pair) in self
            .model
            .measurement_points
            .iter()
            .zip(out.chunks_exact_mut(2))
        {
            let reading = self.accelerometer_at(state, derivative, point.body, &point.point);
            pair[0] = reading.y;
            pair[1] = reading.z - g;
        }
    }

    /// Kinetic energy ½ m v² + ½ ω'ᵀ J' ω', J.
    pub fn kinetic_energy(&self, state: &[f64]) -> f64 {
        (0..self.mass.len())
            .map(|b| {
                let body = BodyState::read(state, b);
                0.5 * self.mass[b] * body.velocity.norm_squared()
                    + 0.5
                        * body
                            .angular_velocity
                            .dot(&(self.inertia[b] * body.angular_velocity))
            })
            .sum()
    }

    /// Potential energy of gravity (zero at Z = 0) and of the springs, ½ k (L − L0)², J.
    pub fn potential_energy(&self, state: &[f64]) -> f64 {
        let bodies: Vec<BodyState> = (0..self.mass.len())
            .map(|b| BodyState::read(state, b))
            .collect();
        let gravity: f64 = bodies
            .iter()
            .zip(&self.mass)
            .map(|(body, m)| -m * self.gravity.dot(&body.position))
            .sum();
        let point = |body: Option<usize>, local: &Vector3<f64>| match body {
            Some(b) => bodies[b].point_position(local),
            None => *local,
        };
        let springs: f64 = self
            .elements
            .iter()
            .map(|e| {
                let length = (point(e.body_j, &e.point_j) - point(e.body_i, &e.point_i)).norm();
                let elongation = length - e.free_length;
                0.5 * e.stiffness * elongation * elongation
            })
            .sum();
        gravity + springs
    }

    /// Angular momentum about the global origin, global axes: Σ r × m v + A J' ω'.
    pub fn angular_momentum(&self, state: &[f64]) -> Vector3<f64> {
        (0..self.mass.len())
            .map(|b| {
                let body = BodyState::read(state, b);
                body.position.cross(&(body.velocity * self.mass[b]))
                    + body.rotation * (self.inertia[b] * body.angular_velocity)
            })
            .sum()
    }
}

impl<E: ExternalForces> OdeSystem for MultibodySystem<E> {
    type Error = E::Error;

    fn dimension(&self) -> usize {
        self.mass.len() * BODY_STATE_LEN
    }

    fn derivative(
        &mut self,
        time: f64,
        state: &[f64],
        derivative: &mut [f64],
    ) -> Result<(), E::Error> {
        let _timer = crate::perf::time(crate::perf::Section::Rhs);
        self.compute_loads(time, state)?;
        for b in 0..self.mass.len() {
            let body = &self.bodies[b];
            let load = &self.loads[b];
            let s = &state[b * BODY_STATE_LEN..(b + 1) * BODY_STATE_LEN];
            let d = &mut derivative[b * BODY_STATE_LEN..(b + 1) * BODY_STATE_LEN];
            // ṙ = v
            d[POSITION..POSITION + 3].copy_from_slice(&s[VELOCITY..VELOCITY + 3]);
            // Euler-parameter kinematics on the stored (unnormalised) p, with stabilisation.
            let (e0, e1, e2, e3) = (
                s[ORIENTATION],
                s[ORIENTATION + 1],
                s[ORIENTATION + 2],
                s[ORIENTATION + 3],
            );
            let w = &body.angular_velocity;
            let drift =
                self.quaternion_stabilisation * (1.0 - (e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3));
            d[ORIENTATION] = 0.5 * (-e1 * w.x - e2 * w.y - e3 * w.z) + drift * e0;
            d[ORIENTATION + 1] = 0.5 * (e0 * w.x + e2 * w.z - e3 * w.y) + drift * e1;
            d[ORIENTATION + 2] = 0.5 * (e0 * w.y + e3 * w.x - e1 * w.z) + drift * e2;
            d[ORIENTATION + 3] = 0.5 * (e0 * w.z + e1 * w.y - e2 * w.x) + drift * e3;
            // Newton: r̈ = F / m.
            let acceleration = load.force / self.mass[b];
            d[VELOCITY..VELOCITY + 3].copy_from_slice(acceleration.as_slice());
            // Euler: ω̇' = J'⁻¹ (n' − ω' × J' ω').
            let moment_body = body.rotation.transpose() * load.moment;
            let angular_acceleration =
                self.inverse_inertia[b] * (moment_body - w.cross(&(self.inertia[b] * w)));
            d[ANGULAR_VELOCITY..ANGULAR_VELOCITY + 3]
                .copy_from_slice(angular_acceleration.as_slice());
        }
        Ok(())
    }
}
