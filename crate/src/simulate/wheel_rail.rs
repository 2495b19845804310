//! The wheel–rail forces of a run as an [`ExternalForces`] provider for the multibody system:
//! for each wheelset, at every right-hand side,
//!
//! 1. **track following** — the wheelset's distance s along the track is the orthogonal
//!    projection of its centre of mass onto the centreline in the horizontal plane, found by
//!    Newton's method warm-started from the previous s (`s ← s + Δ_along / (1 − κ Δ_across)`,
//!    to 1e-9 m, at most 8 iterations);
//! 2. **local track frame** at s ([`ReferenceFrame::on_track`]: heading, cant, moving along the
//!    track at the wheelset's own rate ṡ = t·v / (1 − κ d), so the longitudinal relative rate
//!    vanishes and the contact's forward speed is the wheelset's);
//! 3. the wheelset's pose and rates relative to that frame ([`ReferenceFrame::relative_motion`]:
//!    lateral y, vertical z − r0, roll, yaw, their rates, the spin Ω = β̇ about the axle) and the
//!    rail irregularities at s with their slopes d(deviation)/ds (geometry: they turn the rail's
//!    local direction, they are no velocity of the rail);
//! 4. the contact evaluation of [`crate::contact::ContactModel::evaluate`] with this wheelset's
//!    warm-start cache; its resultant force and moment (track frame, about the wheelset centre)
//!    go back to global axes onto the wheelset body.
//!
//! **Constant speed** (paper §4.1: each run at the speed V(NCA)): a traction/braking torque
//! about each wheelset's axle, reacted on the bogie frame it runs in (a bogie-mounted drive),
//! equal to r0 times the longitudinal force F = −(M/n) [2ζω (v̄ − V) + ω² (s̄ − s̄₀ − V (t − t₀))]
//! per wheelset — a critically damped (ζ = 1) position/speed controller on the mean distance s̄
//! and mean rate v̄ of the n wheelsets, M the vehicle mass, ω the controller bandwidth
//! (1 rad/s by default, well below the 0.4 Hz lower edge of the homologation band-passes, so
//! the controller does not enter the recorded accelerations). The drive acts, as on a real
//! vehicle, through longitudinal creep; it only compensates the small running resistance of
//! the creep forces in curves (a few hundred N).
//!
//! A state with non-finite values gives non-finite loads (and no contact call), so the
//! integrator rejects the step rather than the contact search seeing NaN.

use crate::contact::{ContactModel, RailState, WheelsetContact, WheelsetContactCache, WheelsetState};
use crate::dynamics::{BodyLoad, BodyState, ExternalForces, ReferenceFrame};
use crate::track::{Track, TrackPoint};
use nalgebra::Vector3;
use std::convert::Infallible;

/// The constant-speed drive (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedControl {
    /// Target speed V, m/s.
    pub speed: f64,
    /// Time t₀ and mean distance s̄₀ at the start of the run.
    pub start_time: f64,
    pub start_distance: f64,
    /// Mass M/n driven per wheelset, kg.
    pub mass_per_wheelset: f64,
    /// Bandwidth ω, rad/s.
    pub bandwidth: f64,
}

/// One wheelset's link to the track, as of the last evaluation.
#[derive(Debug, Clone)]
pub struct WheelsetLink {
    /// Body index of the wheelset.
    pub body: usize,
    /// Body that takes the reaction of the drive torque (its bogie frame), if any.
    pub reaction_body: Option<usize>,
    /// Distance along the track, m (also the warm start of the next projection).
    pub s: f64,
    /// ṡ, m/s.
    pub s_rate: f64,
    /// The track geometry at s.
    pub track_point: Option<TrackPoint>,
    /// The wheelset's pose and rates in the track frame (what the contact was given).
    pub state: WheelsetState,
    /// The contact result, `None` before the first evaluation or after a non-finite state.
    pub contact: Option<WheelsetContact>,
    cache: WheelsetContactCache,
}

/// The wheel–rail contact of every wheelset, plus the speed control (module docs).
#[derive(Debug, Clone)]
pub struct WheelRailForces {
    track: Track,
    contact: ContactModel,
    links: Vec<WheelsetLink>,
    speed_control: Option<SpeedControl>,
    /// Contact evaluations of whole wheelsets so far.
    pub wheelset_evaluations: u64,
    /// Warm-start the contact search from the previous evaluation (faster); `false` starts
    /// every evaluation with an empty cache (a global search), so the contact is a function of
    /// the state alone.
    pub warm_start: bool,
}

/// Projects a horizontal position onto the centreline, warm-started at `guess` (module docs).
pub fn project_onto_centreline(track: &Track, x: f64, y: f64, guess: f64) -> (f64, TrackPoint) {
    let mut s = if guess.is_finite() { guess } else { 0.0 };
    let mut point = track.at(s);
    for _ in 0..8 {
        let (sin, cos) = (libm::sin(point.heading), libm::cos(point.heading));
        let dx = x - point.x;
        let dy = y - point.y;
        let along = dx * cos + dy * sin;
        let across = -dx * sin + dy * cos;
        let denominator = 1.0 - point.curvature * across;
        let step = if denominator > 0.1 { along / denominator } else { along };
        // converged: the point at s is within 1 nm of the projection
        if step.abs() < 1e-9 {
            break;
        }
        s += step;
        point = track.at(s);
    }
    (s, point)
}

impl WheelRailForces {
    /// Links `wheelsets` (body index, reaction body) to the track; s is found at the first
    /// evaluation from `initial_s` (the bodies' distance guesses).
    pub fn new(track: Track, contact: ContactModel, wheelsets: &[(usize, Option<usize>)], initial_s: &[f64]) -> Self {
        let links = wheelsets
            .iter()
            .zip(initial_s)
            .map(|(&(body, reaction_body), &s)| WheelsetLink {
                body,
                reaction_body,
                s,
                s_rate: 0.0,
                track_point: None,
                state: WheelsetState::default(),
                contact: None,
                cache: WheelsetContactCache::default(),
            })
            .collect();
        WheelRailForces { track, contact, links, speed_control: None, wheelset_evaluations: 0, warm_start: true }
    }

    pub fn track(&self) -> &Track {
        &self.track
    }

    pub fn contact_model(&self) -> &ContactModel {
        &self.contact
    }

    pub fn links(&self) -> &[WheelsetLink] {
        &self.links
    }

    /// Switches the constant-speed drive on (or off with `None`).
    pub fn set_speed_control(&mut self, control: Option<SpeedControl>) {
        self.speed_control = control;
    }

    pub fn speed_control(&self) -> Option<SpeedControl> {
        self.speed_control
    }

    /// Mean distance s̄ and mean rate v̄ of the wheelsets as of the last evaluation.
    pub fn mean_distance_and_rate(&self) -> (f64, f64) {
        let n = self.links.len().max(1) as f64;
        let s = self.links.iter().map(|l| l.s).sum::<f64>() / n;
        let v = self.links.iter().map(|l| l.s_rate).sum::<f64>() / n;
        (s, v)
    }

    /// The wheelset's state relative to the track frame at its projected s; the contact result
    /// is stored in the link (it is large: only the frame and the resultant are returned).
    fn evaluate_link(track: &Track, contact: &ContactModel, link: &mut WheelsetLink, body: &BodyState, warm_start: bool) -> Option<(ReferenceFrame, Vector3<f64>, Vector3<f64>)> {
        if !warm_start {
            link.cache = WheelsetContactCache::default();
        }
        let finite = body.position.iter().chain(body.velocity.iter()).chain(body.angular_velocity.iter()).all(|v| v.is_finite())
            && body.rotation.iter().all(|v| v.is_finite());
        if !finite {
            link.contact = None;
            return None;
        }
        let track_timer = crate::perf::time(crate::perf::Section::Track);
        let (s, point) = project_onto_centreline(track, body.position.x, body.position.y, link.s);
        let (sin, cos) = (libm::sin(point.heading), libm::cos(point.heading));
        let across = -(body.position.x - point.x) * sin + (body.position.y - point.y) * cos;
        let along_velocity = body.velocity.x * cos + body.velocity.y * sin;
        let denominator = 1.0 - point.curvature * across;
        let s_rate = if denominator > 0.1 { along_velocity / denominator } else { along_velocity };
        let frame = ReferenceFrame::on_track_with_heading_trig(&point, s_rate, (sin, cos));
        let motion = frame.relative_motion(body);
        let deviations = track.irregularities_at(s);
        let omega_track = frame.vector_to_local(&frame.angular_velocity);
        let state = WheelsetState {
            lateral: motion.position.y,
            vertical: motion.position.z - contact.geometry.nominal_rolling_radius,
            roll: motion.roll,
            yaw: motion.yaw,
            lateral_rate: motion.velocity.y,
            vertical_rate: motion.velocity.z,
            roll_rate: motion.roll_rate,
            yaw_rate: motion.yaw_rate,
            forward_speed: s_rate,
            spin: motion.pitch_rate,
            track_angular_velocity: [omega_track.x, omega_track.y, omega_track.z],
            left_rail: RailState {
                lateral: deviations.left_lateral,
                vertical: deviations.left_vertical,
                lateral_slope: deviations.left_lateral_slope,
                vertical_slope: deviations.left_vertical_slope,
            },
            right_rail: RailState {
                lateral: deviations.right_lateral,
                vertical: deviations.right_vertical,
                lateral_slope: deviations.right_lateral_slope,
                vertical_slope: deviations.right_vertical_slope,
            },
        };
        drop(track_timer);
        let result = link.contact.get_or_insert_with(WheelsetContact::empty);
        let contact_timer = crate::perf::time(crate::perf::Section::Contact);
        contact.evaluate_into(&state, motion.yaw_roll_trig, &mut link.cache, result);
        drop(contact_timer);
        let (force, moment) = (result.force, result.moment);
        link.s = s;
        link.s_rate = s_rate;
        link.track_point = Some(point);
        link.state = state;
        Some((frame, force, moment))
    }
}

impl ExternalForces for WheelRailForces {
    type Error = Infallible;

    fn add_loads(&mut self, time: f64, bodies: &[BodyState], loads: &mut [BodyLoad]) -> Result<(), Infallible> {
        let nan = Vector3::new(f64::NAN, f64::NAN, f64::NAN);
        let mut all_finite = true;
        for link in self.links.iter_mut() {
            let (Some(body), true) = (bodies.get(link.body), link.body < loads.len()) else { continue };
            match Self::evaluate_link(&self.track, &self.contact, link, body, self.warm_start) {
                Some((frame, force, moment)) => {
                    let load = frame.load_to_global(&force, &moment);
                    loads[link.body].force += load.force;
                    loads[link.body].moment += load.moment;
                    self.wheelset_evaluations += 1;
                }
                None => {
                    loads[link.body].force = nan;
                    all_finite = false;
                }
            }
        }
        if let (Some(control), true) = (self.speed_control, all_finite) {
            let (s, v) = self.mean_distance_and_rate();
            let w = control.bandwidth;
            let position_error = s - control.start_distance - control.speed * (time - control.start_time);
            let force = -control.mass_per_wheelset * (2.0 * w * (v - control.speed) + w * w * position_error);
            let arm = self.contact.geometry.nominal_rolling_radius;
            for link in &self.links {
                let Some(body) = bodies.get(link.body) else { continue };
                let axle = body.rotation.column(1).into_owned();
                let torque = axle * (force * arm);
                loads[link.body].moment += torque;
                if let Some(reaction) = link.reaction_body.filter(|r| *r < loads.len()) {
                    loads[reaction].moment -= torque;
                }
            }
        }
        Ok(())
    }
}
