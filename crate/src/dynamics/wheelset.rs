//! Wheel–rail loads as [`ExternalForces`]: for each wheelset, a track frame is found
//! ([`TrackFrames`], e.g. [`ReferenceFrame::on_track`] at the wheelset's distance s), the
//! wheelset's motion is expressed in it ([`ReferenceFrame::relative_motion`]: lateral and
//! vertical displacement, roll, yaw, their rates, the spin), a contact model returns the
//! resultant force and moment about the wheelset's centre of mass in frame axes (paper §2.3,
//! eq. 3–4 and the creep forces), and the adapter applies them to the wheelset in global axes.
//! This is the whole coupling between the contact module, which works in the local track
//! frame, and the multibody equations.

use super::frame::{ReferenceFrame, RelativeMotion};
use super::state::BodyState;
use super::system::{BodyLoad, ExternalForces};
use nalgebra::Vector3;

/// Where the track frame of a wheelset is.
pub trait TrackFrames {
    /// The frame for wheelset number `wheelset` (index into the adapter's list) whose body
    /// is in state `body`.
    fn frame_for(&mut self, wheelset: usize, body: &BodyState) -> ReferenceFrame;
}

/// A wheel–rail contact model working in the track frame.
pub trait WheelsetContactModel {
    type Error: std::error::Error + 'static;
    /// Resultant (force, moment about the wheelset's centre of mass) on wheelset number
    /// `wheelset`, both in frame axes. The model may keep per-wheel results (Q, Y, contact
    /// points) of its last call for the recording.
    fn wheelset_load(
        &mut self,
        time: f64,
        wheelset: usize,
        frame: &ReferenceFrame,
        motion: &RelativeMotion,
        body: &BodyState,
    ) -> Result<(Vector3<f64>, Vector3<f64>), Self::Error>;
}

/// Applies a [`WheelsetContactModel`] to the wheelset bodies `wheelset_bodies` (body
/// indices, in the contact model's wheelset order).
#[derive(Debug, Clone)]
pub struct WheelsetForces<T, C> {
    pub wheelset_bodies: Vec<usize>,
    pub frames: T,
    pub contact: C,
}

impl<T: TrackFrames, C: WheelsetContactModel> ExternalForces for WheelsetForces<T, C> {
    type Error = C::Error;

    fn add_loads(
        &mut self,
        time: f64,
        bodies: &[BodyState],
        loads: &mut [BodyLoad],
    ) -> Result<(), C::Error> {
        for (wheelset, &body_index) in self.wheelset_bodies.iter().enumerate() {
            let (Some(body), Some(_)) = (bodies.get(body_index), loads.get(body_index)) else {
                continue;
            };
            let frame = self.frames.frame_for(wheelset, body);
            let motion = frame.relative_motion(body);
            let (force, moment) = self
                .contact
                .wheelset_load(time, wheelset, &frame, &motion, body)?;
            let load = frame.load_to_global(&force, &moment);
            if let Some(target) = loads.get_mut(body_index) {
                target.force += load.force;
                target.moment += load.moment;
            }
        }
        Ok(())
    }
}
