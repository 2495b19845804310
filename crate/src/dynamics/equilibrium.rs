//! Static equilibrium: the positions and orientations at which every body's net force and
//! net moment vanish (the accelerations of eq. (1) are zero with the velocities held), found
//! by Newton's method with a central-difference Jacobian and a backtracking line search
//! (Dennis & Schnabel, *Numerical Methods for Unconstrained Optimization and Nonlinear
//! Equations*, §6.3, Armijo condition on ½‖r‖²).
//!
//! Unknowns: for each body the centre-of-mass position (3) and a small rotation (3, global
//! axes, applied as p ← exp(δθ) ⊗ p); a [`DofSelection`] fixes any of them (a body held by a
//! test fixture, the wheelset spin angle, the vehicle's position along the track, which no
//! force determines at rest). Residuals: net force (N) and net moment about the centre of
//! mass (N·m, global axes) including the gyroscopic term of the held angular velocities, i.e.
//! m r̈ and A J' ω̇' from the right-hand side. Works with any [`ExternalForces`], so the
//! contact forces can take part later.

use super::state::{
    quaternion_from_rotation_vector, BodyState, ANGULAR_VELOCITY, BODY_STATE_LEN, ORIENTATION,
    POSITION, VELOCITY,
};
use super::system::{ExternalForces, MultibodySystem};
use crate::integrate::OdeSystem;
use nalgebra::{DMatrix, DVector, Quaternion, UnitQuaternion, Vector3};

/// Which of each body's six static unknowns (x, y, z, θx, θy, θz; global axes) are free.
#[derive(Debug, Clone, PartialEq)]
pub struct DofSelection {
    pub free: Vec<[bool; 6]>,
}

impl DofSelection {
    /// Every degree of freedom of `bodies` bodies free.
    pub fn all_free(bodies: usize) -> Self {
        Self {
            free: vec![[true; 6]; bodies],
        }
    }

    /// Holds all six degrees of freedom of `body`.
    pub fn fix_body(&mut self, body: usize) -> &mut Self {
        if let Some(dofs) = self.free.get_mut(body) {
            *dofs = [false; 6];
        }
        self
    }

    /// Holds one degree of freedom (0..3 translation x, y, z; 3..6 rotation about x, y, z).
    pub fn fix(&mut self, body: usize, dof: usize) -> &mut Self {
        if let Some(slot) = self.free.get_mut(body).and_then(|d| d.get_mut(dof)) {
            *slot = false;
        }
        self
    }

    fn unknowns(&self) -> Vec<(usize, usize)> {
        self.free
            .iter()
            .enumerate()
            .flat_map(|(b, dofs)| {
                dofs.iter()
                    .enumerate()
                    .filter(|(_, f)| **f)
                    .map(move |(d, _)| (b, d))
            })
            .collect()
    }
}

/// Settings of [`solve_static_equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumSettings {
    pub max_iterations: usize,
    /// Converged when every free force residual is below this, N.
    pub force_tolerance: f64,
    /// Converged when every free moment residual is below this, N·m.
    pub moment_tolerance: f64,
    /// Finite-difference perturbation of positions, m.
    pub position_perturbation: f64,
    /// Finite-difference perturbation of rotations, rad.
    pub rotation_perturbation: f64,
    /// Line-search halvings before giving up.
    pub max_halvings: usize,
}

impl EquilibriumSettings {
    /// Tolerances relative to the model's total weight W: forces 1e-11 W, moments 1e-11 W · 1 m;
    /// perturbations 1e-6 m and 1e-6 rad.
    pub fn for_weight(total_weight: f64) -> Self {
        let force = 1e-11 * total_weight.abs().max(1.0);
        Self {
            max_iterations: 50,
            force_tolerance: force,
            moment_tolerance: force,
            position_perturbation: 1e-6,
            rotation_perturbation: 1e-6,
            max_halvings: 30,
        }
    }
}

/// The outcome of a converged equilibrium solve.
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumReport {
    pub iterations: usize,
    /// Largest free force residual at the solution, N.
    pub max_force_residual: f64,
    /// Largest free moment residual at the solution, N·m.
    pub max_moment_residual: f64,
    pub rhs_evaluations: usize,
}

/// Most free unknowns of a static equilibrium: six per body of the largest vehicle a study
/// may have (64 bodies, `study::limits::MAX_BODIES`); the dense Jacobian is then 1.2 MB, and
/// each of its columns costs two right-hand sides.
pub const MAX_EQUILIBRIUM_UNKNOWNS: usize = 6 * 64;

/// A failed equilibrium solve, with the values that made it fail.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EquilibriumError<E: std::error::Error + 'static> {
    /// More free unknowns than the dense Jacobian may have (checked before it is allocated).
    #[error("equilibrium: {unknowns} free unknowns would need a dense Jacobian of {jacobian_bytes:.3e} bytes; the limit is {limit} unknowns")]
    TooManyUnknowns {
        unknowns: usize,
        limit: usize,
        jacobian_bytes: f64,
    },
    #[error("equilibrium: the force model failed: {0}")]
    RightHandSide(#[source] E),
    #[error("equilibrium: state has {actual} components, the model needs {expected}")]
    StateLength { expected: usize, actual: usize },
    #[error("equilibrium: DOF selection covers {actual} bodies, the model has {expected}")]
    SelectionLength { expected: usize, actual: usize },
    #[error(
        "equilibrium: singular Jacobian at iteration {iteration}: body {body} {dof} meets no \
         stiffness; hold it in the DOF selection"
    )]
    SingularJacobian {
        iteration: usize,
        body: usize,
        dof: &'static str,
    },
    #[error(
        "equilibrium: singular Jacobian at iteration {iteration}: a combination of the \
         {unknowns} free unknowns meets no stiffness; hold more degrees of freedom"
    )]
    SingularCombination { iteration: usize, unknowns: usize },
    #[error(
        "equilibrium: line search failed at iteration {iteration}: residual norm {residual:e} \
         does not decrease along the Newton direction"
    )]
    LineSearchFailed { iteration: usize, residual: f64 },
    #[error(
        "equilibrium: not converged after {iterations} iterations: largest force residual \
         {max_force_residual:e} N (tolerance {force_tolerance:e}), largest moment residual \
         {max_moment_residual:e} N·m (tolerance {moment_tolerance:e})"
    )]
    NotConverged {
        iterations: usize,
        max_force_residual: f64,
        max_moment_residual: f64,
        force_tolerance: f64,
        moment_tolerance: f64,
    },
    #[error("equilibrium: non-finite residual at iteration {iteration} (body {body} {dof})")]
    NonFinite {
        iteration: usize,
        body: usize,
        dof: &'static str,
    },
}

const DOF_NAMES: [&str; 6] = [
    "x",
    "y",
    "z",
    "rotation about x",
    "rotation about y",
    "rotation about z",
];

struct Workspace {
    derivative: Vec<f64>,
    evaluations: usize,
}

/// Net force and moment residuals (global axes) of the free unknowns at `state`.
fn residual<E: ExternalForces>(
    system: &mut MultibodySystem<E>,
    time: f64,
    state: &[f64],
    unknowns: &[(usize, usize)],
    work: &mut Workspace,
    out: &mut DVector<f64>,
) -> Result<(), E::Error> {
    system.derivative(time, state, &mut work.derivative)?;
    work.evaluations += 1;
    let model = system.model();
    for (row, &(b, dof)) in unknowns.iter().enumerate() {
        let d = &work.derivative[b * BODY_STATE_LEN..(b + 1) * BODY_STATE_LEN];
        out[row] = if dof < 3 {
            model.bodies[b].mass * d[VELOCITY + dof]
        } else {
            let body = BodyState::read(state, b);
            let angular_acceleration = Vector3::new(
                d[ANGULAR_VELOCITY],
                d[ANGULAR_VELOCITY + 1],
                d[ANGULAR_VELOCITY + 2],
            );
            (body.rotation * (model.bodies[b].inertia * angular_acceleration))[dof - 3]
        };
    }
    Ok(())
}

/// Applies the displacement `step · scale` of the free unknowns to `state` into `out`.
fn displace(
    state: &[f64],
    unknowns: &[(usize, usize)],
    step: &DVector<f64>,
    scale: f64,
    out: &mut [f64],
) {
    out.copy_from_slice(state);
    let bodies = state.len() / BODY_STATE_LEN;
    let mut rotations = vec![Vector3::zeros(); bodies];
    for (row, &(b, dof)) in unknowns.iter().enumerate() {
        if dof < 3 {
            out[b * BODY_STATE_LEN + POSITION + dof] += scale * step[row];
        } else {
            rotations[b][dof - 3] += scale * step[row];
        }
    }
    for (b, rotation) in rotations.iter().enumerate() {
        if rotation.norm_squared() > 0.0 {
            let o = b * BODY_STATE_LEN + ORIENTATION;
            let p = UnitQuaternion::new_normalize(Quaternion::new(
                out[o],
                out[o + 1],
                out[o + 2],
                out[o + 3],
            ));
            let q = (quaternion_from_rotation_vector(rotation) * p).into_inner();
            out[o] = q.w;
            out[o + 1] = q.i;
            out[o + 2] = q.j;
            out[o + 3] = q.k;
        }
    }
}

fn max_residuals(r: &DVector<f64>, unknowns: &[(usize, usize)]) -> (f64, f64) {
    let mut force: f64 = 0.0;
    let mut moment: f64 = 0.0;
    for (row, &(_, dof)) in unknowns.iter().enumerate() {
        if dof < 3 {
            force = force.max(r[row].abs());
        } else {
            moment = moment.max(r[row].abs());
        }
    }
    (force, moment)
}

/// Moves the free unknowns of `state` (positions and orientations; velocities are held) to
/// static equilibrium at `time`. On success `state` holds the equilibrium.
pub fn solve_static_equilibrium<E: ExternalForces>(
    system: &mut MultibodySystem<E>,
    time: f64,
    state: &mut [f64],
    selection: &DofSelection,
    settings: &EquilibriumSettings,
) -> Result<EquilibriumReport, EquilibriumError<E::Error>> {
    let expected = system.dimension();
    if state.len() != expected {
        return Err(EquilibriumError::StateLength {
            expected,
            actual: state.len(),
        });
    }
    if selection.free.len() != system.body_count() {
        return Err(EquilibriumError::SelectionLength {
            expected: system.body_count(),
            actual: selection.free.len(),
        });
    }
    let unknowns = selection.unknowns();
    let n = unknowns.len();
    if n > MAX_EQUILIBRIUM_UNKNOWNS {
        return Err(EquilibriumError::TooManyUnknowns {
            unknowns: n,
            limit: MAX_EQUILIBRIUM_UNKNOWNS,
            jacobian_bytes: (n as f64) * (n as f64) * 8.0,
        });
    }
    let mut work = Workspace {
        derivative: vec![0.0; expected],
        evaluations: 0,
    };
    let mut trial = vec![0.0; expected];
    let mut r = DVector::zeros(n);
    let mut r_plus = DVector::zeros(n);
    let mut r_minus = DVector::zeros(n);
    let mut r_trial = DVector::zeros(n);
    // Merit scaled by the tolerances, so forces and moments weigh alike.
    let scale: Vec<f64> = unknowns
        .iter()
        .map(|&(_, dof)| {
            if dof < 3 {
                settings.force_tolerance
            } else {
                settings.moment_tolerance
            }
        })
        .collect();
    let merit = |r: &DVector<f64>| {
        0.5 * r
            .iter()
            .zip(&scale)
            .map(|(v, s)| (v / s) * (v / s))
            .sum::<f64>()
    };

    residual(system, time, state, &unknowns, &mut work, &mut r)
        .map_err(EquilibriumError::RightHandSide)?;
    let mut iteration = 0;
    loop {
        if let Some(row) = r.iter().position(|v| !v.is_finite()) {
            let (body, dof) = unknowns[row];
            return Err(EquilibriumError::NonFinite {
                iteration,
                body,
                dof: DOF_NAMES[dof],
            });
        }
        let (max_force, max_moment) = max_residuals(&r, &unknowns);
        if max_force <= settings.force_tolerance && max_moment <= settings.moment_tolerance {
            return Ok(EquilibriumReport {
                iterations: iteration,
                max_force_residual: max_force,
                max_moment_residual: max_moment,
                rhs_evaluations: work.evaluations,
            });
        }
        if iteration >= settings.max_iterations {
            return Err(EquilibriumError::NotConverged {
                iterations: iteration,
                max_force_residual: max_force,
                max_moment_residual: max_moment,
                force_tolerance: settings.force_tolerance,
                moment_tolerance: settings.moment_tolerance,
            });
        }
        // Central-difference Jacobian, one column per free unknown.
        let mut jacobian = DMatrix::zeros(n, n);
        for (column, &(_, dof)) in unknowns.iter().enumerate() {
            let h = if dof < 3 {
                settings.position_perturbation
            } else {
                settings.rotation_perturbation
            };
            let mut unit = DVector::zeros(n);
            unit[column] = 1.0;
            displace(state, &unknowns, &unit, h, &mut trial);
            residual(system, time, &trial, &unknowns, &mut work, &mut r_plus)
                .map_err(EquilibriumError::RightHandSide)?;
            displace(state, &unknowns, &unit, -h, &mut trial);
            residual(system, time, &trial, &unknowns, &mut work, &mut r_minus)
                .map_err(EquilibriumError::RightHandSide)?;
            let derivative = (&r_plus - &r_minus) / (2.0 * h);
            jacobian.set_column(column, &derivative);
        }
        // A column that is negligible against the largest stiffness: that unknown meets no
        // stiffness (to first order) and makes the Newton step undefined.
        let largest = jacobian.amax();
        for (column, &(body, dof)) in unknowns.iter().enumerate() {
            if jacobian.column(column).amax() <= 1e-10 * largest {
                return Err(EquilibriumError::SingularJacobian {
                    iteration,
                    body,
                    dof: DOF_NAMES[dof],
                });
            }
        }
        let step = match jacobian.lu().solve(&(-&r)) {
            Some(step) if step.iter().all(|v| v.is_finite()) => step,
            _ => {
                return Err(EquilibriumError::SingularCombination {
                    iteration,
                    unknowns: n,
                })
            }
        };
        // Backtracking line search with the Armijo condition (slope of ½‖r‖² along the
        // Newton direction is −‖r‖²).
        let merit_now = merit(&r);
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..=settings.max_halvings {
            displace(state, &unknowns, &step, alpha, &mut trial);
            residual(system, time, &trial, &unknowns, &mut work, &mut r_trial)
                .map_err(EquilibriumError::RightHandSide)?;
            let merit_trial = merit(&r_trial);
            if merit_trial.is_finite() && merit_trial <= (1.0 - 2e-4 * alpha) * merit_now {
                state.copy_from_slice(&trial);
                std::mem::swap(&mut r, &mut r_trial);
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(EquilibriumError::LineSearchFailed {
                iteration,
                residual: merit_now.sqrt(),
            });
        }
        iteration += 1;
    }
}
