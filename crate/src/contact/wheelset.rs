//! One contact evaluation of a whole wheelset, shaped for the equations of motion: pose and
//! rates in, per wheel and per candidate (tread, flange) the geometry, the Hertz normal force
//! with eq. (4) damping, the creepages, the Polach creep forces, and the resultant on the
//! wheelset. Frames and signs: see the module doc of [`crate::contact`].

use nalgebra::Vector3;
use serde::Serialize;

use super::geometry::{deepest_of, global_minima_sampled, local_minimum, Minimum, PatchAverage, PatchNodes, RailPlacement, RegionSamples, SidePose, SilhouettePoint, WheelFrame, WheelsetGeometry, MAXIMUM_MINIMA};
use super::hertz::{combined_modulus, hertz_shape_tabulated, normal_force};
use super::kalker::KalkerTable;
use super::polach::{kalker_linear_forces, polach_forces, CreepForces, CreepInput};
use super::ContactError;
use crate::profile::{RailProfile, WheelProfile};

/// Tangential contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CreepModel {
    /// Polach with spin, saturating at μN (the paper's, reference \[29\]).
    Polach,
    /// Kalker's linear theory (no saturation; valid for small creepages only).
    KalkerLinear,
}

/// Material and friction data of the contact (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ContactSettings {
    /// Coefficient of friction μ.
    pub friction: f64,
    /// Young's modulus E of wheel and rail steel (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
    /// Coefficient of restitution e of eq. (4).
    pub restitution: f64,
    /// δ̇⁻ of eq. (4) for rolling contact (m/s); see the module doc.
    pub reference_indentation_rate: f64,
    /// Floor of the rolling speed used to normalise creepages (m/s), so that creep forces stay
    /// finite (and act as viscous dampers) at standstill.
    pub minimum_rolling_speed: f64,
    pub creep_model: CreepModel,
    /// Factor k (0 < k ≤ 1) on Kalker's creep coefficients C11, C22, C23, C33 for both creep
    /// models: Kalker's linear forces become k times the theory's, and Polach's gradient ε
    /// becomes k ε, which is Polach's reduction factor with k_A = k_S = k (Polach, Wear 258,
    /// 2005; reference data §5). 1 is Kalker's theory for clean dry steel.
    #[serde(default = "unit_creep_coefficient_factor")]
    pub creep_coefficient_factor: f64,
}

fn unit_creep_coefficient_factor() -> f64 {
    1.0
}

impl Default for ContactSettings {
    /// Dry steel: μ = 0.3, E = 210 GPa, ν = 0.3, e = 0.5, δ̇⁻ = 0.1 m/s, 1 m/s speed floor,
    /// Kalker's coefficients unreduced (k = 1).
    fn default() -> Self {
        ContactSettings { friction: 0.3, youngs_modulus: 210e9, poisson_ratio: 0.3, restitution: 0.5, reference_indentation_rate: 0.1, minimum_rolling_speed: 1.0, creep_model: CreepModel::Polach, creep_coefficient_factor: 1.0 }
    }
}

impl ContactSettings {
    /// Shear modulus G = E / (2 (1 + ν)) (8.1e10 Pa for steel, reference §3 gives 8.0e10).
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    fn validate(&self) -> Result<(), ContactError> {
        let checks: [(&'static str, f64, bool, &'static str); 7] = [
            ("friction", self.friction, self.friction >= 0.0 && self.friction <= 2.0, "0 … 2"),
            ("youngs_modulus", self.youngs_modulus, self.youngs_modulus > 1e9 && self.youngs_modulus < 1e13, "> 1e9 and < 1e13 Pa"),
            ("poisson_ratio", self.poisson_ratio, self.poisson_ratio >= 0.0 && self.poisson_ratio <= 0.5, "0 … 0.5"),
            ("restitution", self.restitution, self.restitution >= 0.0 && self.restitution <= 1.0, "0 … 1"),
            ("reference_indentation_rate", self.reference_indentation_rate, self.reference_indentation_rate > 0.0, "> 0 m/s"),
            ("minimum_rolling_speed", self.minimum_rolling_speed, self.minimum_rolling_speed > 0.0, "> 0 m/s"),
            ("creep_coefficient_factor", self.creep_coefficient_factor, self.creep_coefficient_factor > 0.0 && self.creep_coefficient_factor <= 1.0, "> 0 and ≤ 1"),
        ];
        for (field, value, ok, range) in checks {
            if !ok || !value.is_finite() {
                return Err(ContactError::OutOfRange { field, value, range });
            }
        }
        Ok(())
    }
}

/// The position and direction of one rail at the wheelset's s (irregularities), track frame.
/// Geometry only: the rail's steel does not move, so these change where the contact is and how
/// its normal and rolling direction lie, never the wheel's slip (module docs of
/// [`crate::contact`], "Creepages").
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct RailState {
    /// Lateral deviation of the rail (m, +y = to the left).
    pub lateral: f64,
    /// Vertical deviation of the rail (m, +z = up).
    pub vertical: f64,
    /// Slopes of the deviations along the track, d(deviation)/ds (–): the rail's yaw and
    /// pitch relative to the track frame.
    pub lateral_slope: f64,
    pub vertical_slope: f64,
}

/// Wheelset state relative to the local track frame at its position (see module doc).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct WheelsetState {
    /// Lateral displacement of the wheelset centre (m, +y left).
    pub lateral: f64,
    /// Vertical displacement of the centre from its nominal height r0 above the running plane (m, +z up).
    pub vertical: f64,
    /// Roll about track x (rad, right-handed: positive lifts the left wheel).
    pub roll: f64,
    /// Yaw about track z (rad, right-handed: positive turns the wheelset's heading to the left,
    /// the left wheel moves backward).
    pub yaw: f64,
    pub lateral_rate: f64,
    pub vertical_rate: f64,
    pub roll_rate: f64,
    pub yaw_rate: f64,
    /// Speed of the track frame along the track (m/s).
    pub forward_speed: f64,
    /// Angular velocity of the wheelset about its own axle (rad/s), ≈ V / r0 for forward rolling.
    pub spin: f64,
    /// Angular velocity of the local track frame itself, in its axes (rad/s): ≈ (cant rate, 0,
    /// V × curvature) in transitions and curves. Zero on tangent track.
    pub track_angular_velocity: [f64; 3],
    pub left_rail: RailState,
    pub right_rail: RailState,
}

/// Which of a wheel's two potential contacts (paper Figure 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Candidate {
    Tread,
    Flange,
}

/// Creepages of one contact (Kalker's definition, see [`super::polach`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Creepages {
    pub longitudinal: f64,
    pub lateral: f64,
    /// Spin (1/m).
    pub spin: f64,
}

/// One potential contact: geometry always (when a local gap minimum exists in the region),
/// forces when the indentation is positive. Points and vectors in the track frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactPoint {
    pub candidate: Candidate,
    /// A local minimum of the gap exists in this region of the wheel profile.
    pub found: bool,
    /// Indentation > 0 (eq. 3).
    pub in_contact: bool,
    /// Profile coordinates of the contact: wheel `s` (m from the tape circle, + field side) and
    /// rail `y` (m in the upright rail frame, − gauge side).
    pub wheel_profile_coordinate: f64,
    pub rail_profile_coordinate: f64,
    pub wheel_point: Vector3<f64>,
    pub rail_point: Vector3<f64>,
    /// Unit normal at the contact, from the rail into the wheel.
    pub normal: Vector3<f64>,
    /// Gap along the canted rail's z axis (m; negative = interpenetration).
    pub gap: f64,
    /// Normal indentation δ (m; positive = contact).
    pub indentation: f64,
    /// dδ/dt (m/s).
    pub indentation_rate: f64,
    /// Contact angle (rad): angle of the normal from the track's z axis, positive when it leans
    /// towards the track centre (tread ≈ 0.025–0.05, flange ≈ 1.2).
    pub contact_angle: f64,
    /// Wheel radius at the contact point (m).
    pub rolling_radius: f64,
    /// Hertz relative curvatures A (rolling direction) and B (lateral) (1/m).
    pub curvature_longitudinal: f64,
    pub curvature_lateral: f64,
    /// Semi-axes a (rolling direction) and b (lateral) of the contact ellipse (m).
    pub semi_axis_longitudinal: f64,
    pub semi_axis_lateral: f64,
    /// K_H of N = K_H δ^1.5 (N/m^1.5).
    pub hertz_stiffness: f64,
    /// Normal force, eq. (4) (N).
    pub normal_force: f64,
    pub creepages: Creepages,
    /// Creep forces on the wheel in the contact frame (x_c = track x, y_c = n × x_c, n).
    pub creep_forces: CreepForces,
    /// Total contact force on the wheel (normal + creep) in the track frame (N).
    pub force: Vector3<f64>,
    /// Its moment about the wheelset centre, plus the spin moment, in the track frame (N·m).
    pub moment: Vector3<f64>,
}

impl ContactPoint {
    fn empty(candidate: Candidate) -> ContactPoint {
        ContactPoint {
            candidate,
            found: false,
            in_contact: false,
            wheel_profile_coordinate: f64::NAN,
            rail_profile_coordinate: f64::NAN,
            wheel_point: Vector3::zeros(),
            rail_point: Vector3::zeros(),
            normal: Vector3::z(),
            gap: f64::INFINITY,
            indentation: 0.0,
            indentation_rate: 0.0,
            contact_angle: 0.0,
            rolling_radius: f64::NAN,
            curvature_longitudinal: 0.0,
            curvature_lateral: 0.0,
            semi_axis_longitudinal: 0.0,
            semi_axis_lateral: 0.0,
            hertz_stiffness: 0.0,
            normal_force: 0.0,
            creepages: Creepages::default(),
            creep_forces: CreepForces::default(),
            force: Vector3::zeros(),
            moment: Vector3::zeros(),
        }
    }
}

/// Both candidates of one wheel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WheelContact {
    pub tread: ContactPoint,
    pub flange: ContactPoint,
}

/// Result of one wheelset evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WheelsetContact {
    pub left: WheelContact,
    pub right: WheelContact,
    /// Resultant contact force on the wheelset (track frame, N).
    pub force: Vector3<f64>,
    /// Resultant moment about the wheelset centre (track frame, N·m).
    pub moment: Vector3<f64>,
}

impl WheelsetContact {
    /// No contact found on either wheel.
    pub fn empty() -> WheelsetContact {
        let wheel = WheelContact { tread: ContactPoint::empty(Candidate::Tread), flange: ContactPoint::empty(Candidate::Flange) };
        WheelsetContact { left: wheel, right: wheel, force: Vector3::zeros(), moment: Vector3::zeros() }
    }
}

/// Node spacing of the contact patch averages (m) in the tread region, where a Hertz patch is
/// 10–14 mm wide, and in the flange region, where it is about 3.5 mm wide (see [`PatchNodes`]).
const TREAD_PATCH_STEP: f64 = 1.0e-3;
const FLANGE_PATCH_STEP: f64 = 0.5e-3;

/// Share ε of the deepest interpenetration that spans a contact patch: the patch is where the
/// rigid interpenetration exceeds (1 − ε) δ (Kik & Piotrowski's virtual penetration, ε = 0.55,
/// fitted there to the Hertz ellipse). See [`PatchNodes`].
const VIRTUAL_PENETRATION: f64 = 0.55;

/// Local gap minima tracked per region between global searches (the deepest ones).
const TRACKED_MINIMA: usize = 4;

#[derive(Debug, Clone, Copy, Default)]
struct CandidateCache {
    /// Profile coordinates of the region's tracked local gap minima (by increasing s).
    minima: [Option<f64>; TRACKED_MINIMA],
}

#[derive(Debug, Clone, Copy, Default)]
struct WheelCache {
    candidates: [CandidateCache; 2],
    searched_at: Option<SidePose>,
    /// Pose changes after which the regions are searched again (see [`is_stale`]).
    limits: StaleLimits,
}

/// Warm-start memory of one wheelset (keep one per wheelset between evaluations). It only
/// speeds the search up: a stale or empty cache gives the same contact (to the solver tolerance
/// of 1 nm in the profile coordinate) through the global search.
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelsetContactCache {
    wheels: [WheelCache; 2],
    /// Number of global searches performed (diagnostics).
    pub global_searches: u64,
}

/// Changes of the wheel's pose relative to its rail beyond which its regions are searched
/// globally again (a new local gap minimum — the flange — may have appeared): lateral and
/// vertical (m, wheel relative to rail), roll and yaw (rad). Near an untracked minimum the
/// limits shrink so that it cannot overtake the tracked ones unseen: the gap margin G between
/// them allows a lateral motion G/|slope difference| (a lateral shift Δy changes a gap by
/// about −slope·Δy in the rail frame; the slope difference taken at least 0.1), a roll G / 0.05 m (two points of one wheel lie at most
/// 50 mm apart laterally) and a yaw G / 1.3 m (flange lead r·tan γ ≤ 0.47 m × 2.7); a region
/// without a minimum, whose lowest gap lies G above the contact, allows G/3 laterally (a born
/// minimum's slope is unknown; 3 bounds the tangent of a flange angle). Lower limits 5 µm and
/// 5 µrad: near a jump the search is global at every step.
const STALE_LIMITS: StaleLimits = StaleLimits { lateral: 2.5e-4, vertical: 2.5e-4, roll: 5.0e-4, yaw: 2.0e-3 };

#[derive(Debug, Clone, Copy, PartialEq)]
struct StaleLimits {
    lateral: f64,
    vertical: f64,
    roll: f64,
    yaw: f64,
}

impl Default for StaleLimits {
    fn default() -> Self {
        STALE_LIMITS
    }
}

fn is_stale(now: &SidePose, then: &SidePose, limits: &StaleLimits) -> bool {
    ((now.lateral - now.rail_lateral) - (then.lateral - then.rail_lateral)).abs() > limits.lateral
        || ((now.vertical - now.rail_vertical) - (then.vertical - then.rail_vertical)).abs() > limits.vertical
        || (now.roll - then.roll).abs() > limits.roll
        || (now.yaw - then.yaw).abs() > limits.yaw
}

/// Wheel and rail profiles, wheelset geometry and material: everything the contact needs.
#[derive(Debug, Clone)]
pub struct ContactModel {
    pub wheel: WheelProfile,
    pub rail: RailProfile,
    pub geometry: WheelsetGeometry,
    pub settings: ContactSettings,
    placement: RailPlacement,
    e_star: f64,
    shear_modulus: f64,
    kalker: KalkerTable,
    /// The tread and flange regions' global-search samples (see [`Self::regions`]).
    region_samples: [RegionSamples; 2],
    /// The nodes of the tread and flange regions' contact patch averages.
    patch_nodes: [PatchNodes; 2],
}

#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl ContactModel {
    /// Checks the geometry and material and places the rails.
    pub fn new(wheel: WheelProfile, rail: RailProfile, geometry: WheelsetGeometry, settings: ContactSettings) -> Result<ContactModel, ContactError> {
        let checks: [(&'static str, f64, bool, &'static str); 6] = [
            ("nominal_rolling_radius", geometry.nominal_rolling_radius, geometry.nominal_rolling_radius > 0.1 && geometry.nominal_rolling_radius < 1.5, "> 0.1 and < 1.5 m"),
            ("flange_back_spacing", geometry.flange_back_spacing, geometry.flange_back_spacing > 0.5 && geometry.flange_back_spacing < 2.0, "> 0.5 and < 2 m"),
            ("tape_circle_offset", geometry.tape_circle_offset, geometry.tape_circle_offset > 0.0 && geometry.tape_circle_offset < 0.2, "> 0 and < 0.2 m"),
            ("track_gauge", geometry.track_gauge, geometry.track_gauge > geometry.flange_back_spacing && geometry.track_gauge < 2.0, "above the flange back spacing and < 2 m"),
            ("gauge_measuring_depth", geometry.gauge_measuring_depth, geometry.gauge_measuring_depth > 0.0 && geometry.gauge_measuring_depth < 0.05, "> 0 and < 0.05 m"),
            ("rail_cant", geometry.rail_cant, geometry.rail_cant.abs() < 0.1, "|β| < 0.1 rad, i.e. 1:n with n > 9.97"),
        ];
        for (field, value, ok, range) in checks {
            if !ok || !value.is_finite() {
                return Err(ContactError::OutOfRange { field, value, range });
            }
        }
        settings.validate()?;
        let placement = RailPlacement::new(&rail, &geometry);
        let (lo, hi) = wheel.search_range;
        let region_samples = [RegionSamples::new(&wheel, wheel.flange_split, hi), RegionSamples::new(&wheel, lo, wheel.flange_split)];
        Ok(ContactModel {
            region_samples,
            patch_nodes: [PatchNodes::new(&wheel, wheel.flange_split, hi, TREAD_PATCH_STEP), PatchNodes::new(&wheel, lo, wheel.flange_split, FLANGE_PATCH_STEP)],
            e_star: combined_modulus(settings.youngs_modulus, settings.poisson_ratio),
            shear_modulus: settings.shear_modulus(),
            kalker: KalkerTable::for_poisson(settings.poisson_ratio),
            wheel,
            rail,
            geometry,
            settings,
            placement,
        })
    }

    /// Lateral position (track y, m) and height of the left rail's profile origin (crown top)
    /// for a rail without irregularity; the right rail is its mirror image.
    pub fn rail_origin(&self) -> (f64, f64) {
        self.placement.origin
    }

    /// Side coordinates of a rail profile point for a rail whose origin is at `origin`.
    pub(crate) fn placement_to_side(&self, origin: (f64, f64), y: f64, z: f64) -> (f64, f64) {
        self.placement.to_side(origin, y, z)
    }

    pub(crate) fn side_pose(state: &WheelsetState, right: bool) -> SidePose {
        if right {
            SidePose { lateral: -state.lateral, vertical: state.vertical, roll: -state.roll, yaw: -state.yaw, rail_lateral: -state.right_rail.lateral, rail_vertical: state.right_rail.vertical }
        } else {
            SidePose { lateral: state.lateral, vertical: state.vertical, roll: state.roll, yaw: state.yaw, rail_lateral: state.left_rail.lateral, rail_vertical: state.left_rail.vertical }
        }
    }

    pub(crate) fn frame(&self, pose: &SidePose) -> WheelFrame {
        WheelFrame::new(pose, &self.placement, &self.geometry)
    }

    /// As [`Self::frame`] with sin/cos of the side pose's yaw and roll already known.
    fn frame_with_trig(&self, pose: &SidePose, trig: (f64, f64, f64, f64)) -> WheelFrame {
        WheelFrame::with_trig(pose, &self.placement, &self.geometry, trig)
    }

    /// The regions (s ranges) of the tread and flange candidates.
    pub(crate) fn regions(&self) -> [(f64, f64); 2] {
        let (lo, hi) = self.wheel.search_range;
        [(self.wheel.flange_split, hi), (lo, self.wheel.flange_split)]
    }

    /// Evaluates both wheels of a wheelset. `cache` carries the previous solution (warm start).
    pub fn evaluate(&self, state: &WheelsetState, cache: &mut WheelsetContactCache) -> WheelsetContact {
        let trig = (libm::sin(state.yaw), libm::cos(state.yaw), libm::sin(state.roll), libm::cos(state.roll));
        let mut result = WheelsetContact::empty();
        self.evaluate_into(state, trig, cache, &mut result);
        result
    }

    /// As [`Self::evaluate`], written into `result` (a [`WheelsetContact`] is about 1.5 kB:
    /// the equations of motion keep one per wheelset instead of copying it), with
    /// (sin ψ, cos ψ, sin φ, cos φ) of the state's yaw and roll known (the multibody side has
    /// them).
    pub fn evaluate_into(&self, state: &WheelsetState, trig: (f64, f64, f64, f64), cache: &mut WheelsetContactCache, result: &mut WheelsetContact) {
        let velocity_centre = {
            let centre = [0.0, state.lateral, self.geometry.nominal_rolling_radius + state.vertical];
            let carried = cross(state.track_angular_velocity, centre);
            [state.forward_speed + carried[0], state.lateral_rate + carried[1], state.vertical_rate + carried[2]]
        };
        // absolute angular velocity: ω_track + ψ̇ e_z + φ̇ Rz(ψ) e_x + Ω R e_y (R = Rz Rx)
        let (sy, cy, sr, cr) = trig;
        let axle = [-sy * cr, cy * cr, sr];
        let w = state.track_angular_velocity;
        let angular_velocity = [
            w[0] + state.roll_rate * cy + state.spin * axle[0],
            w[1] + state.roll_rate * sy + state.spin * axle[1],
            w[2] + state.yaw_rate + state.spin * axle[2],
        ];
        let rolling_speed = velocity_centre[0].abs().max(self.settings.minimum_rolling_speed);
        let kinematics = Kinematics { centre: [0.0, state.lateral, self.geometry.nominal_rolling_radius + state.vertical], velocity_centre, angular_velocity, rolling_speed };

        *result = WheelsetContact::empty();
        for (index, right) in [false, true].into_iter().enumerate() {
            let mut pose = Self::side_pose(state, right);
            // mirrored side: yaw and roll change sign, so their sines do
            let sign = if right { -1.0 } else { 1.0 };
            let rail_state = if right { &state.right_rail } else { &state.left_rail };
            // a sloped rail: the search sees the wheel's yaw relative to the rail (module docs)
            let rail_axes = RailAxes::of(rail_state, sign, [0.0, pose.lateral, self.geometry.nominal_rolling_radius + pose.vertical]);
            let trig = match &rail_axes {
                None => (sign * sy, cy, sign * sr, cr),
                Some(axes) => {
                    pose.yaw -= axes.yaw;
                    (sign * sy * axes.yaw_cos - cy * axes.yaw_sin, cy * axes.yaw_cos + sign * sy * axes.yaw_sin, sign * sr, cr)
                }
            };
            let frame = self.frame_with_trig(&pose, trig);
            let wheel_cache = &mut cache.wheels[index];
            let search_timer = crate::perf::time(crate::perf::Section::Search);
            let stale = match &wheel_cache.searched_at {
                None => true,
                Some(then) => is_stale(&pose, then, &wheel_cache.limits),
            };
            let regions = self.regions();
            let mut minima: [[Option<Minimum>; TRACKED_MINIMA]; 2] = [[None; TRACKED_MINIMA]; 2];
            let mut need_global = stale;
            if !stale {
                'regions: for (k, (lo, hi)) in regions.into_iter().enumerate() {
                    for (slot, tracked) in wheel_cache.candidates[k].minima.iter().enumerate() {
                        if let Some(s) = *tracked {
                            let found = local_minimum(&frame, &self.wheel, &self.rail, lo, hi, s);
                            // two tracked minima that meet have merged (a maximum between them vanished)
                            let merged = found.is_some_and(|m| minima[k][..slot].iter().flatten().any(|other| (other.s - m.s).abs() < 1e-7));
                            if found.is_none() || merged {
                                need_global = true;
                                break 'regions;
                            }
                            minima[k][slot] = found;
                        }
                    }
                }
            }
            if need_global {
                let _global_timer = crate::perf::time(crate::perf::Section::GlobalSearch);
                // competitors inside a region, and regions without a minimum whose lowest
                // (boundary) gap is near the wheel's contact — where one may be born
                let mut margin = f64::INFINITY;
                let mut lateral = f64::INFINITY;
                let mut lowest = [f64::INFINITY; 2];
                let mut deepest: [Option<Minimum>; 2] = [None, None];
                for (k, samples) in self.region_samples.iter().enumerate() {
                    let search = global_minima_sampled(&frame, &self.wheel, &self.rail, samples, false);
                    minima[k] = tracked_minima(&search.minima);
                    deepest[k] = search.deepest();
                    lowest[k] = search.lowest_gap;
                    // every tracked minimum is followed at each evaluation: only an untracked
                    // one can overtake unseen
                    let (untracked_margin, untracked_lateral) = untracked_competition(&search.minima, &minima[k]);
                    margin = margin.min(untracked_margin);
                    lateral = lateral.min(untracked_lateral);
                }
                let contact_gap = deepest.iter().flatten().map(|m| m.point.gap).fold(f64::INFINITY, f64::min);
                for k in 0..2 {
                    if deepest[k].is_none() && contact_gap.is_finite() {
                        let birth = (lowest[k] - contact_gap).max(0.0);
                        margin = margin.min(birth);
                        lateral = lateral.min(birth / 3.0);
                    }
                }
                wheel_cache.limits = StaleLimits {
                    lateral: lateral.clamp(5e-6, STALE_LIMITS.lateral),
                    vertical: STALE_LIMITS.vertical,
                    roll: (margin / 0.05).clamp(5e-6, STALE_LIMITS.roll),
                    yaw: (margin / 1.3).clamp(5e-6, STALE_LIMITS.yaw),
                };
                wheel_cache.searched_at = Some(pose);
                cache.global_searches += 1;
            }
            for k in 0..2 {
                wheel_cache.candidates[k].minima = minima[k].map(|m| m.map(|m| m.s));
            }
            drop(search_timer);
            // written in place: a WheelsetContact is about 1.5 kB
            let wheel = if right { &mut result.right } else { &mut result.left };
            for (k, point) in [&mut wheel.tread, &mut wheel.flange].into_iter().enumerate() {
                let Some(deepest) = deepest_of(&minima[k]) else { continue };
                let mut seeds = [0.0; TRACKED_MINIMA];
                let mut seed_count = 0;
                for m in minima[k].iter().flatten().filter(|m| m.point.gap < 0.0) {
                    seeds[seed_count] = m.s;
                    seed_count += 1;
                }
                // the virtual interpenetration of Kik and Piotrowski: ε of the deepest one
                let threshold = (1.0 - VIRTUAL_PENETRATION) * -deepest.point.gap;
                let patch_timer = crate::perf::time(crate::perf::Section::Patch);
                let patch = if seed_count > 0 { self.patch_nodes[k].average(&frame, &self.rail, regions[k], &seeds[..seed_count], threshold) } else { None };
                match patch {
                    Some(patch) => {
                        // the patch's centre, at the deepest interpenetration (module docs)
                        let mut centre = frame.silhouette(&self.wheel, &self.rail, patch.s);
                        centre.gap = deepest.point.gap;
                        drop(patch_timer);
                        self.contact_point(point, &Minimum { s: patch.s, point: centre }, Some(&patch), right, rail_state, rail_axes.as_ref(), &kinematics);
                    }
                    None => {
                        drop(patch_timer);
                        self.contact_point(point, &deepest, None, right, rail_state, rail_axes.as_ref(), &kinematics)
                    }
                }
            }
        }
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        for wheel in [&result.left, &result.right] {
            for point in [&wheel.tread, &wheel.flange] {
                force += point.force;
                moment += point.moment;
            }
        }
        result.force = force;
        result.moment = moment;
    }

    /// Geometry, normal and creep forces at one located gap minimum, written into `point` (whose
    /// candidate it is). `axes`: the rail's local direction when it is sloped (the minimum was
    /// found relative to it).
    #[allow(clippy::too_many_arguments)]
    fn contact_point(&self, point: &mut ContactPoint, minimum: &Minimum, patch: Option<&PatchAverage>, right: bool, rail_state: &RailState, axes: Option<&RailAxes>, kinematics: &Kinematics) {
        let _timer = crate::perf::time(crate::perf::Section::ContactPoint);
        let candidate = point.candidate;
        let p: &SilhouettePoint = &minimum.point;
        let mirror = if right { -1.0 } else { 1.0 };
        // rail surface point below the wheel point (along the canted rail's z axis)
        let rail_side = self.placement.to_side((self.placement.origin.0 + mirror * rail_state.lateral, self.placement.origin.1 + rail_state.vertical), p.rail_y, p.rail.z);
        // normal from the rail into the wheel: the rail's, in its own (y, z) plane
        let normal_side = [0.0, -p.wheel_normal[1], -p.wheel_normal[2]];
        let normal_length = (normal_side[1] * normal_side[1] + normal_side[2] * normal_side[2]).sqrt();
        let normal_side = [0.0, normal_side[1] / normal_length, normal_side[2] / normal_length];
        // side coordinates back to the track frame (the right side is mirrored in y); on a
        // sloped rail the points, the normal and the rolling direction turn with the rail
        // about the wheelset centre
        let to_track = |v: [f64; 3]| [v[0], mirror * v[1], v[2]];
        let (wheel_point, rail_point, normal, rolling_axis) = match axes {
            None => (to_track(p.point), to_track([p.point[0], rail_side.0, rail_side.1]), to_track(normal_side), [1.0, 0.0, 0.0]),
            Some(axes) => (
                to_track(axes.about_centre(p.point)),
                to_track(axes.about_centre([p.point[0], rail_side.0, rail_side.1])),
                to_track(axes.rotate(normal_side)),
                to_track(axes.rotate([1.0, 0.0, 0.0])),
            ),
        };
        let slope_cos = 1.0 / (1.0 + p.rail.slope * p.rail.slope).sqrt();
        let indentation = -p.gap * slope_cos;
        // contact angle: positive when the normal leans towards the track centre
        let contact_angle = libm::atan2(-mirror * normal[1], normal[2]);

        // the wheel material's absolute velocity at the contact point; the rail's is zero
        let r = [wheel_point[0] - kinematics.centre[0], wheel_point[1] - kinematics.centre[1], wheel_point[2] - kinematics.centre[2]];
        let rotation_part = cross(kinematics.angular_velocity, r);
        let velocity = [kinematics.velocity_centre[0] + rotation_part[0], kinematics.velocity_centre[1] + rotation_part[1], kinematics.velocity_centre[2] + rotation_part[2]];
        // the rate of the gap at the contact: the relative material velocity along the normal
        let indentation_rate = -dot(velocity, normal);
        let v = kinematics.rolling_speed;
        let (lateral_axis, longitudinal_slip) = match axes {
            // n × x_c with x_c = track x
            None => ([0.0, normal[2], -normal[1]], velocity[0]),
            Some(_) => (cross(normal, rolling_axis), dot(velocity, rolling_axis)),
        };
        let creepages = Creepages { longitudinal: longitudinal_slip / v, lateral: dot(velocity, lateral_axis) / v, spin: dot(kinematics.angular_velocity, normal) / v };

        // Hertz curvatures: wheel rolling-direction curvature cos(γw)/ρ, lateral profile
        // curvatures of wheel and rail (convex positive); the rail is straight along x.
        let wheel_longitudinal = 1.0 / (p.radius * (1.0 + p.wheel.slope * p.wheel.slope).sqrt());
        let curvature_longitudinal = 0.5 * wheel_longitudinal;
        let lateral_sum = match patch {
            Some(patch) => patch_lateral_curvature(patch, minimum, slope_cos),
            None => 0.5 * (p.wheel.convex_curvature() + p.rail.convex_curvature()),
        };
        // conformal (concave wheel hugging the rail) or saddle contacts leave Hertz theory:
        // the lateral relative curvature is held at ≥ 5 % of the longitudinal one (b/a ≲ 10)
        let curvature_lateral = lateral_sum.max(0.05 * curvature_longitudinal);

        *point = ContactPoint {
            candidate,
            found: true,
            in_contact: indentation > 0.0,
            wheel_profile_coordinate: minimum.s,
            rail_profile_coordinate: p.rail_y,
            wheel_point: Vector3::from(wheel_point),
            rail_point: Vector3::from(rail_point),
            normal: Vector3::from(normal),
            gap: p.gap,
            indentation,
            indentation_rate,
            contact_angle,
            rolling_radius: p.radius,
            curvature_longitudinal,
            curvature_lateral,
            creepages,
            ..ContactPoint::empty(candidate)
        };
        if indentation <= 0.0 {
            return;
        }
        let hertz_timer = crate::perf::time(crate::perf::Section::Hertz);
        let shape = hertz_shape_tabulated(curvature_longitudinal, curvature_lateral, self.e_star);
        let elastic = shape.stiffness * indentation * indentation.sqrt();
        let normal_force = normal_force(shape.stiffness, indentation, indentation_rate, self.settings.restitution, self.settings.reference_indentation_rate);
        let (a, b) = shape.semi_axes(elastic);
        let coefficients = self.kalker.coefficients(a, b).scaled(self.settings.creep_coefficient_factor);
        drop(hertz_timer);
        let polach_timer = crate::perf::time(crate::perf::Section::Polach);
        let input = CreepInput { normal_force, a, b, longitudinal_creepage: creepages.longitudinal, lateral_creepage: creepages.lateral, spin_creepage: creepages.spin, friction: self.settings.friction, shear_modulus: self.shear_modulus };
        let creep = match self.settings.creep_model {
            CreepModel::Polach => polach_forces(&input, &coefficients),
            CreepModel::KalkerLinear => kalker_linear_forces(&input, &coefficients),
        };
        drop(polach_timer);
        let force = match axes {
            None => [
                creep.longitudinal + creep.lateral * lateral_axis[0] + normal_force * normal[0],
                creep.lateral * lateral_axis[1] + normal_force * normal[1],
                creep.lateral * lateral_axis[2] + normal_force * normal[2],
            ],
            Some(_) => [
                creep.longitudinal * rolling_axis[0] + creep.lateral * lateral_axis[0] + normal_force * normal[0],
                creep.longitudinal * rolling_axis[1] + creep.lateral * lateral_axis[1] + normal_force * normal[1],
                creep.longitudinal * rolling_axis[2] + creep.lateral * lateral_axis[2] + normal_force * normal[2],
            ],
        };
        let arm = cross(r, force);
        let moment = [arm[0] + creep.spin_moment * normal[0], arm[1] + creep.spin_moment * normal[1], arm[2] + creep.spin_moment * normal[2]];
        point.semi_axis_longitudinal = a;
        point.semi_axis_lateral = b;
        point.hertz_stiffness = shape.stiffness;
        point.normal_force = normal_force;
        point.creep_forces = creep;
        point.force = Vector3::from(force);
        point.moment = Vector3::from(moment);
    }
}

/// Hertz's lateral relative curvature B of a contact patch (1/m). From the patch's second
/// moment (see [`PatchAverage`]): the interpenetration measured along the rail's z axis is
/// g = B s² / cos³α in the profile coordinate s (the normal interpenetration is g cos α and the
/// arc length s / cos α, α the rail's slope angle at the patch centre), so
/// B = ε δ_z cos³α / (9 m₂). A patch that spans two tread minima is wide and B small: the
/// near-two-point contact is stiffer than a Hertz contact of the deepest point's curvatures. Where the patch spans fewer than about three nodes the moment is
/// not resolved and B blends (smoothstep in the resolved half-width √(9 m₂) between 1.5 and
/// 2.5 node spacings) into the profiles' curvatures at the patch centre,
/// B = (κ_wheel + κ_rail) / 2. `centre` carries the deepest gap (see `evaluate`).
fn patch_lateral_curvature(patch: &PatchAverage, centre: &Minimum, slope_cos: f64) -> f64 {
    let p = &centre.point;
    let at_point = 0.5 * (p.wheel.convex_curvature() + p.rail.convex_curvature());
    let depth = -p.gap;
    let half_width = (9.0 * patch.second_moment).sqrt();
    let resolution = ((half_width / patch.step - 1.5) / 1.0).clamp(0.0, 1.0);
    if resolution == 0.0 {
        return at_point;
    }
    let from_moment = VIRTUAL_PENETRATION * depth * slope_cos * slope_cos * slope_cos / (9.0 * patch.second_moment);
    let blend = resolution * resolution * (3.0 - 2.0 * resolution);
    blend * from_moment + (1.0 - blend) * at_point
}

/// How close the region's untracked minima come to its deepest tracked one: the gap margin (m)
/// and the lateral motion that could close it (m), see [`STALE_LIMITS`].
fn untracked_competition(found: &[Option<Minimum>; MAXIMUM_MINIMA], tracked: &[Option<Minimum>; TRACKED_MINIMA]) -> (f64, f64) {
    let Some(deepest) = deepest_of(tracked) else { return (f64::INFINITY, f64::INFINITY) };
    let (mut margin, mut lateral) = (f64::INFINITY, f64::INFINITY);
    for m in found.iter().flatten() {
        if tracked.iter().flatten().any(|t| t.s == m.s) {
            continue;
        }
        let difference = (m.point.gap - deepest.point.gap).max(0.0);
        margin = margin.min(difference);
        lateral = lateral.min(difference / (m.point.rail.slope - deepest.point.rail.slope).abs().max(0.1));
    }
    (margin, lateral)
}

/// The deepest [`TRACKED_MINIMA`] of a region's minima, by increasing s.
fn tracked_minima(found: &[Option<Minimum>; MAXIMUM_MINIMA]) -> [Option<Minimum>; TRACKED_MINIMA] {
    // minima first (by `key`), empty slots last
    let order = |key: fn(&Minimum) -> f64| move |a: &Option<Minimum>, b: &Option<Minimum>| match (a, b) {
        (Some(a), Some(b)) => key(a).total_cmp(&key(b)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    };
    let mut all: [Option<Minimum>; MAXIMUM_MINIMA] = *found;
    all.sort_by(order(|m| m.point.gap));
    let mut kept: [Option<Minimum>; TRACKED_MINIMA] = [None; TRACKED_MINIMA];
    kept.copy_from_slice(&all[..TRACKED_MINIMA]);
    kept.sort_by(order(|m| m.s));
    kept
}

/// The local direction of a rail with irregularities in a wheel's side coordinates: its yaw α
/// (the lateral slope, mirrored on the right side) and pitch θ (the vertical slope, rising
/// ahead), R = Rz(α) Ry(−θ), which turns the rail-aligned frame of the contact search into the
/// side frame about the wheelset centre (first order in the slopes; module docs).
struct RailAxes {
    yaw: f64,
    yaw_sin: f64,
    yaw_cos: f64,
    rotation: [[f64; 3]; 3],
    centre: [f64; 3],
}

impl RailAxes {
    /// `None` for a rail parallel to the track frame (both slopes zero): nothing turns.
    fn of(rail: &RailState, side_sign: f64, centre: [f64; 3]) -> Option<RailAxes> {
        if rail.lateral_slope == 0.0 && rail.vertical_slope == 0.0 {
            return None;
        }
        let yaw_slope = side_sign * rail.lateral_slope;
        let yaw_cos = 1.0 / (1.0 + yaw_slope * yaw_slope).sqrt();
        let yaw_sin = yaw_slope * yaw_cos;
        let pitch_cos = 1.0 / (1.0 + rail.vertical_slope * rail.vertical_slope).sqrt();
        let pitch_sin = rail.vertical_slope * pitch_cos;
        let rotation = [
            [yaw_cos * pitch_cos, -yaw_sin, -yaw_cos * pitch_sin],
            [yaw_sin * pitch_cos, yaw_cos, -yaw_sin * pitch_sin],
            [pitch_sin, 0.0, pitch_cos],
        ];
        Some(RailAxes { yaw: libm::atan(yaw_slope), yaw_sin, yaw_cos, rotation, centre })
    }

    #[inline]
    fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2], r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2], r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2]]
    }

    #[inline]
    fn about_centre(&self, point: [f64; 3]) -> [f64; 3] {
        let c = self.centre;
        let turned = self.rotate([point[0] - c[0], point[1] - c[1], point[2] - c[2]]);
        [c[0] + turned[0], c[1] + turned[1], c[2] + turned[2]]
    }
}

struct Kinematics {
    centre: [f64; 3],
    velocity_centre: [f64; 3],
    angular_velocity: [f64; 3],
    rolling_speed: f64,
}
