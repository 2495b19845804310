//! Contact geometry of one wheel on one rail (paper §2.3, eq. 2 and 3): placement of the
//! canted rails from the gauge, the wheel's silhouette seen along the rail, and the search for
//! the tread and flange contact points.
//!
//! The rail is a cylinder along the track's x axis, so the distance from any wheel point to it
//! depends only on the point's (y, z). The closest wheel points therefore lie on the wheel's
//! *silhouette* — the points where the wheel's surface normal has no x component — and eq. (2)
//! reduces to a plane problem between the silhouette curve and the rail profile: for each
//! profile coordinate `s` the silhouette angle θ(s) solves `c·N(s, θ) = 0` in closed form
//! (`c` = track x in wheelset axes), and the contact is where the silhouette's slope equals the
//! rail's (common normal) — a root of `h(s) = slope_wheel − slope_rail`, a minimum of the gap
//! `g(s)` measured along the rail's own z axis. The normal indentation is `δ = −g cos α` with α
//! the slope angle of the rail there (exact for locally flat surfaces, error O(δ²κ)). The
//! longitudinal offset of the silhouette point is the flange lead under yaw.
//!
//! Both wheels are computed in *side coordinates*: for the right wheel the track's y axis is
//! mirrored (y' = −y; roll and yaw change sign), so one code path serves both wheels.

use crate::profile::{ProfilePoint, RailProfile, WheelProfile};

/// Geometry of a wheelset and its track (SI units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WheelsetGeometry {
    /// Nominal rolling radius r0 at the tape circle (m); the paper's vehicle: 0.45.
    pub nominal_rolling_radius: f64,
    /// Distance between the inner faces (flange backs) of the two wheels (m); 1.360.
    pub flange_back_spacing: f64,
    /// Distance from the flange back to the tape circle (m); 0.070 for S1002 (EN 13715).
    pub tape_circle_offset: f64,
    /// Track gauge between the rails' gauge faces (m); 1.435.
    pub track_gauge: f64,
    /// Depth below the top of rail at which the gauge is measured (m); 0.014 (EN 13848-1).
    pub gauge_measuring_depth: f64,
    /// Inclination of each rail towards the track centre (rad); 1:40 → atan(1/40).
    pub rail_cant: f64,
}

impl WheelsetGeometry {
    /// The paper's vehicle on standard-gauge track with rail cant `1 : cant_ratio`.
    pub fn standard(nominal_rolling_radius: f64, cant_ratio: f64) -> WheelsetGeometry {
        WheelsetGeometry {
            nominal_rolling_radius,
            flange_back_spacing: 1.360,
            tape_circle_offset: 0.070,
            track_gauge: 1.435,
            gauge_measuring_depth: 0.014,
            rail_cant: libm::atan(1.0 / cant_ratio),
        }
    }

    /// Lateral distance of a tape circle from the wheelset centre (m): 0.750 for 1360 + 2·70.
    pub fn tape_circle_lateral(&self) -> f64 {
        0.5 * self.flange_back_spacing + self.tape_circle_offset
    }
}

/// The pose of one wheel relative to its rail, in side coordinates (see module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SidePose {
    pub lateral: f64,
    pub vertical: f64,
    pub roll: f64,
    pub yaw: f64,
    pub rail_lateral: f64,
    pub rail_vertical: f64,
}

/// Everything that is constant for one wheel at one evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WheelFrame {
    /// Wheelset rotation (side coordinates), row-major: R = Rz(yaw) Rx(roll).
    pub rotation: [[f64; 3]; 3],
    pub centre: [f64; 3],
    c1: f64,
    c2: f64,
    c3: f64,
    /// 1 / √(c1² + c3²).
    inverse_c_norm: f64,
    pub rail_origin: (f64, f64),
    cant_cos: f64,
    cant_sin: f64,
    tape_circle: f64,
    nominal_radius: f64,
}

/// One point of the wheel silhouette and its relation to the rail.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SilhouettePoint {
    /// Wheel point (side coordinates).
    pub point: [f64; 3],
    /// Wheel outward normal (side coordinates).
    pub wheel_normal: [f64; 3],
    /// Rail profile coordinate under the wheel point.
    pub rail_y: f64,
    pub rail: ProfilePoint,
    pub wheel: ProfilePoint,
    pub radius: f64,
    /// Gap along the rail's z axis (m, negative = penetration).
    pub gap: f64,
    /// Slope mismatch wheel − rail in rail coordinates (zero at the contact).
    pub mismatch: f64,
}

/// Rail placement shared by both rails (side coordinates of the left rail).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RailPlacement {
    pub origin: (f64, f64),
    pub cant_cos: f64,
    pub cant_sin: f64,
}

impl RailPlacement {
    /// Places the canted rail so that its gauge point (gauge-side point `depth` below the top of
    /// rail) lies at y = gauge/2 and its top at z = 0 (the track frame's running plane).
    pub fn new(rail: &RailProfile, geometry: &WheelsetGeometry) -> RailPlacement {
        let (cant_sin, cant_cos) = (libm::sin(geometry.rail_cant), libm::cos(geometry.rail_cant));
        let height = |y: f64| cant_sin * y + cant_cos * rail.curve.eval(y).z;
        let (lo, hi) = rail.curve.range();
        // top of rail: maximise height by golden section on the head
        let (mut a, mut b) = (lo, hi);
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..200 {
            let x1 = b - ratio * (b - a);
            let x2 = a + ratio * (b - a);
            if height(x1) < height(x2) {
                a = x1;
            } else {
                b = x2;
            }
        }
        let top_y = 0.5 * (a + b);
        let top = height(top_y);
        let target = top - geometry.gauge_measuring_depth;
        // gauge point: step towards the gauge side until below the measuring depth, then bisect
        let mut outer = top_y;
        let mut step = 1e-3;
        while height(outer) > target && outer > lo - 0.1 {
            outer -= step;
            step *= 1.2;
        }
        let (mut inner, mut outer_y) = (top_y, outer);
        for _ in 0..100 {
            let mid = 0.5 * (inner + outer_y);
            if height(mid) > target {
                inner = mid;
            } else {
                outer_y = mid;
            }
        }
        let gauge_y = 0.5 * (inner + outer_y);
        let gauge_lateral = cant_cos * gauge_y - cant_sin * rail.curve.eval(gauge_y).z;
        RailPlacement { origin: (0.5 * geometry.track_gauge - gauge_lateral, -top), cant_cos, cant_sin }
    }

    /// Side coordinates (y, z) of a rail profile point.
    pub fn to_side(&self, origin: (f64, f64), y: f64, z: f64) -> (f64, f64) {
        (origin.0 + self.cant_cos * y - self.cant_sin * z, origin.1 + self.cant_sin * y + self.cant_cos * z)
    }
}

impl WheelFrame {
    pub fn new(pose: &SidePose, placement: &RailPlacement, geometry: &WheelsetGeometry) -> WheelFrame {
        let trig = (libm::sin(pose.yaw), libm::cos(pose.yaw), libm::sin(pose.roll), libm::cos(pose.roll));
        WheelFrame::with_trig(pose, placement, geometry, trig)
    }

    /// As [`Self::new`] with (sin ψ, cos ψ, sin φ, cos φ) of the pose given.
    pub fn with_trig(pose: &SidePose, placement: &RailPlacement, geometry: &WheelsetGeometry, trig: (f64, f64, f64, f64)) -> WheelFrame {
        let (sy, cy, sr, cr) = trig;
        // Rz(ψ) Rx(φ)
        let rotation = [[cy, -sy * cr, sy * sr], [sy, cy * cr, -cy * sr], [0.0, sr, cr]];
        // c = Rᵀ e_x = first row of R
        let (c1, c2, c3) = (rotation[0][0], rotation[0][1], rotation[0][2]);
        WheelFrame {
            rotation,
            centre: [0.0, pose.lateral, geometry.nominal_rolling_radius + pose.vertical],
            c1,
            c2,
            c3,
            inverse_c_norm: 1.0 / (c1 * c1 + c3 * c3).sqrt(),
            rail_origin: (placement.origin.0 + pose.rail_lateral, placement.origin.1 + pose.rail_vertical),
            cant_cos: placement.cant_cos,
            cant_sin: placement.cant_sin,
            tape_circle: geometry.tape_circle_lateral(),
            nominal_radius: geometry.nominal_rolling_radius,
        }
    }

    #[inline]
    fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [
            r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
        ]
    }

    /// The silhouette point of the wheel at profile coordinate `s` and its gap to the rail.
    #[inline]
    pub fn silhouette(&self, wheel: &WheelProfile, rail: &RailProfile, s: f64) -> SilhouettePoint {
        self.silhouette_of(wheel.curve.eval(s), rail, s)
    }

    /// Silhouette angle θ(s) (sin, cos) and the wheel radius for the profile point at `s`.
    #[inline(always)]
    fn silhouette_angle(&self, profile: &ProfilePoint) -> (f64, f64, f64) {
        let radius = self.nominal_radius + profile.z;
        let radius_slope = profile.slope; // dρ/dy_w for a wheel whose flange faces −y
        let q = (self.c2 * radius_slope * self.inverse_c_norm).clamp(-0.999, 0.999);
        let cq = (1.0 - q * q).sqrt();
        let sin_t = (self.c3 * cq + self.c1 * q) * self.inverse_c_norm;
        let cos_t = (self.c1 * cq - self.c3 * q) * self.inverse_c_norm;
        (sin_t, cos_t, radius)
    }

    /// The silhouette point at `s` in side coordinates and its (y, z) in the canted rail frame.
    #[inline(always)]
    fn silhouette_position(&self, s: f64, sin_t: f64, cos_t: f64, radius: f64) -> ([f64; 3], f64, f64) {
        let local = [radius * sin_t, self.tape_circle + s, -radius * cos_t];
        let offset = self.rotate(local);
        let point = [self.centre[0] + offset[0], self.centre[1] + offset[1], self.centre[2] + offset[2]];
        let dy = point[1] - self.rail_origin.0;
        let dz = point[2] - self.rail_origin.1;
        let rail_y = self.cant_cos * dy + self.cant_sin * dz;
        let rail_z = -self.cant_sin * dy + self.cant_cos * dz;
        (point, rail_y, rail_z)
    }

    /// As [`Self::silhouette`] with the wheel profile point at `s` already evaluated.
    #[inline]
    pub fn silhouette_of(&self, profile: ProfilePoint, rail: &RailProfile, s: f64) -> SilhouettePoint {
        let (sin_t, cos_t, radius) = self.silhouette_angle(&profile);
        let radius_slope = profile.slope;
        let (point, rail_y, rail_z) = self.silhouette_position(s, sin_t, cos_t, radius);
        let inv = 1.0 / (1.0 + radius_slope * radius_slope).sqrt();
        let normal_local = [sin_t * inv, -radius_slope * inv, -cos_t * inv];
        let wheel_normal = self.rotate(normal_local);
        let normal_y = self.cant_cos * wheel_normal[1] + self.cant_sin * wheel_normal[2];
        let normal_z = -self.cant_sin * wheel_normal[1] + self.cant_cos * wheel_normal[2];
        let rail_point = rail.curve.eval(rail_y);
        let wheel_slope = -normal_y / normal_z.min(-1e-9);
        SilhouettePoint {
            point,
            wheel_normal,
            rail_y,
            rail: rail_point,
            wheel: profile,
            radius,
            gap: rail_z - rail_point.z,
            mismatch: wheel_slope - rail_point.slope,
        }
    }

    /// Only the gap of [`Self::silhouette_of`] (the same operations, so the same bits), for
    /// the sampling of the global search.
    #[inline]
    fn silhouette_gap(&self, profile: &ProfilePoint, rail: &RailProfile, s: f64) -> f64 {
        let (sin_t, cos_t, radius) = self.silhouette_angle(profile);
        let (_, rail_y, rail_z) = self.silhouette_position(s, sin_t, cos_t, radius);
        rail_z - rail.curve.height(rail_y)
    }
}

/// Result of a search for the local gap minimum in one region.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Minimum {
    pub s: f64,
    pub point: SilhouettePoint,
}

const ROOT_TOLERANCE: f64 = 1e-9;

/// Solves mismatch(s) = 0 on a bracket with mismatch(lo) < 0 < mismatch(hi) (Illinois).
fn refine(frame: &WheelFrame, wheel: &WheelProfile, rail: &RailProfile, mut lo: f64, mut f_lo: f64, mut hi: f64, mut f_hi: f64) -> Minimum {
    let mut side = 0i8;
    let mut best = frame.silhouette(wheel, rail, if -f_lo < f_hi { lo } else { hi });
    let mut best_s = if -f_lo < f_hi { lo } else { hi };
    for _ in 0..60 {
        if hi - lo < ROOT_TOLERANCE {
            break;
        }
        let mut s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(s > lo && s < hi) {
            s = 0.5 * (lo + hi);
        }
        let p = frame.silhouette(wheel, rail, s);
        best = p;
        best_s = s;
        if p.mismatch == 0.0 {
            break;
        }
        if p.mismatch < 0.0 {
            lo = s;
            f_lo = p.mismatch;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = s;
            f_hi = p.mismatch;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    Minimum { s: best_s, point: best }
}

/// Sampling step of the global search (m).
pub(crate) const GLOBAL_STEP: f64 = 2.0e-3;

/// Global search: samples the gap every [`GLOBAL_STEP`] over `[lo, hi]`, then refines the
/// smallest sample. Returns `None` when the smallest gap lies on the region's boundary (no
/// local minimum inside: the contact, if any, belongs to the neighbouring region) unless
/// `allow_boundary`.
pub(crate) fn global_minimum(frame: &WheelFrame, wheel: &WheelProfile, rail: &RailProfile, lo: f64, hi: f64, allow_boundary: bool) -> Option<Minimum> {
    global_minima_sampled(frame, wheel, rail, &RegionSamples::new(wheel, lo, hi), allow_boundary).deepest()
}

/// Most samples of one global search.
const MAXIMUM_SAMPLES: usize = 128;

/// The sample points of one region's global search and the wheel profile at each: a function
/// of the wheel profile and the region alone, so a contact model computes it once (the
/// profile fields of a [`super::ContactModel`] are not changed after construction).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RegionSamples {
    lo: f64,
    count: usize,
    step: f64,
    /// Wheel profile at `lo + step·i`, i = 0..=count.
    profile: Vec<ProfilePoint>,
}

impl RegionSamples {
    /// Samples every [`GLOBAL_STEP`] (at most [`MAXIMUM_SAMPLES`]) over `[lo, hi]`.
    pub fn new(wheel: &WheelProfile, lo: f64, hi: f64) -> RegionSamples {
        let count = (((hi - lo) / GLOBAL_STEP).ceil() as usize).clamp(2, MAXIMUM_SAMPLES - 1);
        let step = (hi - lo) / count as f64;
        let profile = (0..=count).map(|i| wheel.curve.eval(lo + step * i as f64)).collect();
        RegionSamples { lo, count, step, profile }
    }

    #[inline]
    fn at(&self, i: usize) -> f64 {
        self.lo + self.step * i as f64
    }

    /// The full silhouette point at sample `i` (wheel profile from the table).
    #[inline]
    fn silhouette(&self, frame: &WheelFrame, wheel: &WheelProfile, rail: &RailProfile, i: usize) -> SilhouettePoint {
        let s = self.at(i);
        match self.profile.get(i) {
            Some(profile) => frame.silhouette_of(*profile, rail, s),
            None => frame.silhouette(wheel, rail, s),
        }
    }
}

/// Most local gap minima one region's global search keeps.
pub(crate) const MAXIMUM_MINIMA: usize = 8;

/// Every refined local gap minimum of one region (in the order of their samples, so by
/// increasing `s`). Every sampled local minimum is refined (a sharp, conformal basin — the
/// throat on the gauge corner — may hide its bottom between samples).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RegionSearch {
    pub minima: [Option<Minimum>; MAXIMUM_MINIMA],
    /// The lowest sampled gap of the region (m), also when it lies on the boundary: a minimum
    /// born later inside the region cannot start below it.
    pub lowest_gap: f64,
}

impl RegionSearch {
    /// The minimum with the lowest gap (the first of equal ones).
    pub fn deepest(&self) -> Option<Minimum> {
        deepest_of(&self.minima)
    }
}

/// The minimum with the lowest gap among `minima` (the first of equal ones).
pub(crate) fn deepest_of(minima: &[Option<Minimum>]) -> Option<Minimum> {
    let mut best: Option<Minimum> = None;
    for m in minima.iter().flatten() {
        if best.map_or(true, |b| m.point.gap < b.point.gap) {
            best = Some(*m);
        }
    }
    best
}

/// The global search of one region sampled beforehand ([`RegionSamples`]): only the gap is
/// computed at the samples (same bits as the full silhouette point), the full point where a
/// sample starts a refinement.
pub(crate) fn global_minima_sampled(frame: &WheelFrame, wheel: &WheelProfile, rail: &RailProfile, samples: &RegionSamples, allow_boundary: bool) -> RegionSearch {
    let count = samples.count;
    let mut gaps = [f64::INFINITY; MAXIMUM_SAMPLES];
    let mut lowest_gap = f64::INFINITY;
    for (i, (slot, profile)) in gaps.iter_mut().zip(&samples.profile).enumerate() {
        *slot = frame.silhouette_gap(profile, rail, samples.at(i));
        lowest_gap = lowest_gap.min(*slot);
    }
    // refine each sampled local minimum (boundaries included: an interior minimum may lie
    // within the first step)
    let mut found: [Option<Minimum>; MAXIMUM_MINIMA] = [None; MAXIMUM_MINIMA];
    let mut n = 0;
    for i in 0..=count {
        let left_ok = i == 0 || gaps[i] <= gaps[i - 1];
        let right_ok = i == count || gaps[i] <= gaps[i + 1];
        if left_ok && right_ok && n < found.len() {
            if let Some(m) = global_refine(frame, wheel, rail, samples, i, allow_boundary) {
                // the same minimum reached from two neighbouring samples counts once
                if !found[..n].iter().flatten().any(|other| (other.s - m.s).abs() < 1e-7) {
                    found[n] = Some(m);
                    n += 1;
                }
            }
        }
    }
    RegionSearch { minima: found, lowest_gap }
}

fn global_refine(frame: &WheelFrame, wheel: &WheelProfile, rail: &RailProfile, samples: &RegionSamples, best_index: usize, allow_boundary: bool) -> Option<Minimum> {
    let count = samples.count;
    let at = |i: usize| samples.at(i);
    if best_index == 0 || best_index == count {
        let s = at(best_index);
        let p = samples.silhouette(frame, wheel, rail, best_index);
        // the smallest sample on the boundary may still have an interior minimum within the
        // first step: the gap falls into the region there (mismatch < 0 at lo, > 0 at hi)
        let inner_index = if best_index == 0 { 1 } else { count - 1 };
        let inner = at(inner_index);
        let q = samples.silhouette(frame, wheel, rail, inner_index);
        if best_index == 0 && p.mismatch < 0.0 && q.mismatch > 0.0 {
            return Some(refine(frame, wheel, rail, s, p.mismatch, inner, q.mismatch));
        }
        if best_index == count && p.mismatch > 0.0 && q.mismatch < 0.0 {
            return Some(refine(frame, wheel, rail, inner, q.mismatch, s, p.mismatch));
        }
        return if allow_boundary { Some(Minimum { s, point: p }) } else { None };
    }
    let (a, b) = (at(best_index - 1), at(best_index + 1));
    // Newton from the best sample, kept if it stays in the sampled bracket
    if let Some(found) = local_minimum(frame, wheel, rail, a, b, at(best_index)) {
        return Some(found);
    }
    let (pa, pb) = (samples.silhouette(frame, wheel, rail, best_index - 1), samples.silhouette(frame, wheel, rail, best_index + 1));
    if pa.mismatch < 0.0 && pb.mismatch > 0.0 {
        Some(refine(frame, wheel, rail, a, pa.mismatch, b, pb.mismatch))
    } else {
        // mismatch not bracketed (a kink in an imported profile): golden section on the gap
        let (mut x0, mut x1) = (a, b);
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let l = x1 - ratio * (x1 - x0);
            let r = x0 + ratio * (x1 - x0);
            if frame.silhouette(wheel, rail, l).gap < frame.silhouette(wheel, rail, r).gap {
                x1 = r;
            } else {
                x0 = l;
            }
        }
        let s = 0.5 * (x0 + x1);
        Some(Minimum { s, point: frame.silhouette(wheel, rail, s) })
    }
}

/// Approximate derivative of the slope mismatch with respect to s (exact for a level, unyawed
/// wheelset): wheel slope angle α_w = atan(−f'), seen in the canted rail frame.
#[inline]
fn mismatch_derivative(frame: &WheelFrame, p: &SilhouettePoint) -> f64 {
    let wheel_slope = p.mismatch + p.rail.slope;
    let df = p.wheel.slope;
    let wheel_term = (1.0 + wheel_slope * wheel_slope) * (-p.wheel.second_derivative) / (1.0 + df * df);
    let rail_y_rate = frame.cant_cos - frame.cant_sin * df;
    wheel_term - p.rail.second_derivative * rail_y_rate
}

/// Warm start: from the previous contact coordinate, a Newton step on the slope mismatch with
/// the derivative of [`mismatch_derivative`], then secant steps (superlinear), steps limited to
/// 2 mm, converged at 1 nm. Fails (None) when a step leaves the region, the mismatch is not
/// increasing (not a minimum) or ten steps do not converge — the caller then searches globally.
pub(crate) fn local_minimum(frame: &WheelFrame, wheel: &WheelProfile, rail: &RailProfile, lo: f64, hi: f64, start: f64) -> Option<Minimum> {
    let mut s = start;
    let mut previous: Option<(f64, f64)> = None;
    for _ in 0..10 {
        if !(s > lo && s < hi) {
            return None;
        }
        let p = frame.silhouette(wheel, rail, s);
        let model_slope = mismatch_derivative(frame, &p);
        if !(model_slope > 0.0) {
            return None;
        }
        let slope = match previous {
            Some((s0, h0)) if s != s0 => {
                let secant = (p.mismatch - h0) / (s - s0);
                if secant > 0.0 && secant.is_finite() { secant } else { model_slope }
            }
            _ => model_slope,
        };
        let step = -p.mismatch / slope;
        if step.abs() > 2e-3 {
            return None;
        }
        if step.abs() < ROOT_TOLERANCE {
            return Some(Minimum { s, point: p });
        }
        previous = Some((s, p.mismatch));
        s += step;
    }
    None
}


/// The fixed nodes `s_j = lo + j·step` of a region of the wheel profile at which the
/// interpenetration of a contact patch is sampled, and the wheel profile at each (computed
/// once per contact model).
///
/// A contact's point is the centre of its patch: the average of the nodes where the rigid
/// interpenetration d = −gap exceeds (1 − ε) δ, δ the deepest interpenetration (Kik and
/// Piotrowski's virtual penetration, ε = 0.55), weighted by (d − (1 − ε) δ)³. On S1002 against
/// 54E1 at 1:40 the gap function of the tread region has two or three local minima within a
/// few µm of each other over 10 mm (lateral shifts of 0.6–0.7 mm and 4.3 mm): the deepest of
/// them jumps by up to 10 mm, while the loaded patch, whose interpenetration (≈ 50 µm) covers
/// them all, moves smoothly. Weighted over fixed nodes, the centre is a continuous function of
/// the wheelset pose (a node enters and leaves the patch with weight zero), so the equations
/// of motion have no jump there and the step-size control converges. The cube makes the
/// weight C² where a node enters: for a Hertz patch of half-width w sampled every h, the
/// centre's error against the exact one is below 0.3 µm at w/h = 3.4 and below 0.01 µm at
/// w/h = 11. The patch's second moment gives its lateral curvature (see [`PatchAverage`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PatchNodes {
    lo: f64,
    /// Node spacing (m).
    step: f64,
    /// Wheel profile at node j.
    profile: Vec<ProfilePoint>,
}

/// Most nodes one patch average visits on either side of a seed (40 mm of profile).
const MAXIMUM_PATCH_HALF_NODES: usize = 80;

/// The interpenetration-weighted averages of one contact patch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PatchAverage {
    /// Profile coordinate of the patch's centre (m): Σ w s / Σ w.
    pub s: f64,
    /// Weighted second moment of the profile coordinate about the centre (m²): for the
    /// interpenetration of a Hertz patch, d(s) = δ − B_s (s − s0)², it is ε δ / (9 B_s) with the
    /// weight (d − (1 − ε) δ)³, so it measures the patch's lateral curvature also where the
    /// profiles are nearly conformal or their curvature jumps (joints of the profile arcs).
    pub second_moment: f64,
    /// Node spacing (m), for the resolution of the moment.
    pub step: f64,
}

impl PatchNodes {
    /// Nodes every `step` over `[lo, hi]`.
    pub fn new(wheel: &WheelProfile, lo: f64, hi: f64, step: f64) -> PatchNodes {
        let count = ((hi - lo) / step).floor().max(0.0) as usize;
        let profile = (0..=count).map(|j| wheel.curve.eval(lo + step * j as f64)).collect();
        PatchNodes { lo, step, profile }
    }

    #[inline]
    fn at(&self, j: usize) -> f64 {
        self.lo + self.step * j as f64
    }

    /// The patch around the penetrating minima `seeds` (gap < 0), restricted to the region
    /// `[lo, hi]`: from each seed the nodes on both sides are visited while their
    /// interpenetration exceeds `threshold` (m); the union of those node runs is averaged with
    /// the weights (d − threshold)³. `None` when no node qualifies (a patch narrower than the
    /// node spacing: the caller then takes the deepest point).
    pub fn average(&self, frame: &WheelFrame, rail: &RailProfile, region: (f64, f64), seeds: &[f64], threshold: f64) -> Option<PatchAverage> {
        let last = self.profile.len().checked_sub(1)?;
        let index_of = |s: f64| ((s - self.lo) / self.step).floor().clamp(0.0, last as f64) as usize;
        let first_node = if region.0 <= self.lo { 0 } else { (((region.0 - self.lo) / self.step).ceil() as usize).min(last) };
        let last_node = index_of(region.1);
        // node runs already visited, as inclusive index ranges
        let mut runs: [(usize, usize); 4] = [(1, 0); 4];
        let mut run_count = 0;
        // moments about the first seed (less cancellation in the second moment)
        let origin = seeds.first().copied().unwrap_or(0.0);
        let (mut total, mut sum_s, mut sum_s2) = (0.0, 0.0, 0.0);
        let mut visit = |j: usize| -> bool {
            let s = self.at(j);
            let gap = frame.silhouette_gap(&self.profile[j], rail, s);
            let d = -gap - threshold;
            if !(d > 0.0) {
                return false;
            }
            let w = d * d * d;
            let x = s - origin;
            total += w;
            sum_s += w * x;
            sum_s2 += w * x * x;
            true
        };
        let covered = |runs: &[(usize, usize)], j: usize| runs.iter().any(|&(a, b)| j >= a && j <= b);
        for &seed in seeds {
            let start = index_of(seed).clamp(first_node, last_node.max(first_node));
            if covered(&runs[..run_count], start) {
                continue;
            }
            // downwards from the node at or below the seed, upwards from the one above
            let mut low = start + 1;
            let mut j = start;
            let mut steps = 0;
            while j >= first_node && steps < MAXIMUM_PATCH_HALF_NODES && !covered(&runs[..run_count], j) && visit(j) {
                low = j;
                steps += 1;
                if j == 0 {
                    break;
                }
                j -= 1;
            }
            let mut high = start;
            let mut j = start + 1;
            let mut steps = 0;
            while j <= last_node && steps < MAXIMUM_PATCH_HALF_NODES && !covered(&runs[..run_count], j) && visit(j) {
                high = j;
                steps += 1;
                j += 1;
            }
            if low <= high && run_count < runs.len() {
                runs[run_count] = (low, high);
                run_count += 1;
            }
        }
        (total > 0.0).then(|| {
            let centre = sum_s / total;
            PatchAverage { s: origin + centre, second_moment: (sum_s2 / total - centre * centre).max(0.0), step: self.step }
        })
    }
}
