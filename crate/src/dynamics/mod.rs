//! Multibody dynamics of the vehicle (paper §2, eq. (1), §2.1): rigid bodies with six degrees
//! of freedom in Cartesian coordinates with Euler parameters, exact for any large overall
//! motion (curves, cant, the wheelset spin), Table 2's point-to-point spring-dampers,
//! gravity and external loads (the wheel–rail contact), as an ODE system for
//! [`crate::integrate`].
//!
//! - [`state`]: the flat state vector (13 values per body) and body kinematics.
//! - [`system`]: the right-hand side (Newton–Euler equations), accelerometer readings
//!   (paper §3.1, Figure 8), energies and momenta for checks, the [`ExternalForces`] trait.
//! - [`frame`]: a body's motion relative to a moving frame (the track frame of the contact).
//! - [`equilibrium`]: static equilibrium by Newton's method.
//! - [`wheelset`]: the adapter that applies a track-frame contact model to the wheelsets.
//!
//! The wheelset spin is carried by the same quaternion as every other rotation: at 80 rad/s
//! the Euler-parameter kinematics is linear in p with bounded coefficients, the integrator
//! follows it to its tolerance (test `wheelset_spin_at_80_rad_per_s_stays_accurate`) and no
//! special spin coordinate is needed.

pub mod equilibrium;
pub mod frame;
pub mod state;
pub mod system;
pub mod wheelset;

pub use equilibrium::{
    solve_static_equilibrium, DofSelection, EquilibriumError, EquilibriumReport,
    EquilibriumSettings, MAX_EQUILIBRIUM_UNKNOWNS,
};
pub use frame::{ReferenceFrame, RelativeMotion};
pub use state::{BodyState, StateTolerances, BODY_STATE_LEN};
pub use system::{BodyLoad, ElementState, ExternalForces, MultibodySystem, NoExternalForces};
pub use wheelset::{TrackFrames, WheelsetContactModel, WheelsetForces};

#[cfg(test)]
mod tests;
