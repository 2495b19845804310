//! Bounds on every size of a study that drives work or memory, checked before anything
//! expensive. Counts (bodies, elements, measurement points, sections, quantities, design
//! variables, profile and irregularity points) are compared first; a document beyond a count
//! bound is not checked further, so a 50 000-body study is refused in microseconds. Then the
//! costs a run implies are estimated from the lengths, the speed range V(NCA) over the design
//! domain and the output rate — simulated time = length / speed, integrator steps, recorded
//! bytes, the dense equilibrium Jacobian — and a study beyond a bound is refused with its
//! cost in the message (`track: the run would simulate 2.7e5 s … and record 17 GB; the limit
//! is …`). Everything here is O(1) or O(n) in the document and copes with NaN, ±∞ and 1e308
//! (f64 arithmetic, `!(x <= limit)`). The values and their reasons are in `docs/limits.md`.

// `!(a <= b)` is meant throughout: it is also true when a value is NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::schema::*;
use super::FieldError;

/// Longest track section, m. A clothoid's quadrature knots grow with its length (one per
/// 0.05 rad of heading change); 100 km is longer than any real section.
pub const MAX_SECTION_LENGTH_M: f64 = 100_000.0;
/// Longest track (sections × repeats), m. Measured lines of tens of km are real use; the
/// paper's track is 2 000 m. At 100 km the run, not the track, is the cost (below).
pub const MAX_TRACK_LENGTH_M: f64 = 100_000.0;
/// Most sections in the document (each is a segment of the centreline per repetition).
pub const MAX_SECTIONS: usize = 10_000;
/// Most segments of the laid-out centreline (sections × repeats; the track builder's bound).
pub const MAX_SEGMENTS: f64 = crate::track::MAX_SEGMENTS;
/// Most rigid bodies. A vehicle has one carbody, a few bogie frames and their wheelsets; the
/// static equilibrium's dense Jacobian is (3 n)² · 8 bytes (1.3 MB at 64 bodies, 180 GB at
/// 50 000) and every step's cost grows with n.
pub const MAX_BODIES: usize = 64;
/// Most spring-dampers (every one is evaluated at every right-hand side).
pub const MAX_SPRING_DAMPERS: usize = 1_024;
/// Most measurement points (each records two channels at every output sample).
pub const MAX_MEASUREMENT_POINTS: usize = 256;
/// Most homologation quantities (each is filtered and sorted per track section).
pub const MAX_QUANTITIES: usize = 256;
/// Most design variables: six suspension groups × (k, c) and the NCA are 13 distinct ones;
/// the 2^n-centres search grows as 2^n.
pub const MAX_DESIGN_VARIABLES: usize = 13;
/// Most points of an imported wheel or rail profile (a measured profile has a few hundred).
pub const MAX_PROFILE_POINTS: usize = 100_000;
/// Most embedded irregularity samples (100 km every 25 mm; each is four f64 columns).
pub const MAX_IRREGULARITY_SAMPLES: usize = 4_000_000;
/// Lowest running speed, m/s (3.6 km/h). Creepages are slip velocities divided by the rolling
/// speed, so the contact stiffens as V → 0, and the simulated time L / V grows without bound
/// (0.31 m/s on the paper's 2 000 m track is 1.8 h simulated).
pub const MIN_SPEED_MPS: f64 = 1.0;
/// Highest running speed, m/s (612 km/h, above the 574.8 km/h wheel–rail record).
pub const MAX_SPEED_MPS: f64 = 170.0;
/// Longest simulated time of one run, s (100 km at 100 km/h; the paper's run is 54 s).
pub const MAX_SIMULATED_TIME_S: f64 = 3_600.0;
/// Largest recording of one run, bytes: samples × (channels + s, t, zone) × 8. The page holds
/// it in a wasm32 heap of at most 4 GB, where a growing vector briefly needs twice its size and
/// the CSV export copies it; the paper's run records 3.4 MB, an hour at 200 Hz with the paper's
/// 36 channels 225 MB.
pub const MAX_RECORDING_BYTES: f64 = 5e8;
/// Range of `run.budget.steps_per_simulated_second`: at least the 200 of the largest step
/// (5 ms), at most 10⁶ (an hour simulated would then be 3.6·10⁹ steps, days of computing).
pub const BUDGET_STEPS_PER_SECOND_RANGE: (f64, f64) = (200.0, 1e6);
/// Largest `run.budget.wall_seconds` (a day): a budget is an end, not an open door.
pub const MAX_BUDGET_WALL_SECONDS: f64 = 86_400.0;
/// Steps per simulated second measured on the paper's runs (1 200–1 500, rejected steps
/// included): the estimate of a run's steps in the messages, not a bound.
pub const TYPICAL_STEPS_PER_SIMULATED_SECOND: f64 = 1_500.0;

/// The costs a run of the study implies (estimates; NaN when the inputs are invalid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunCost {
    /// Track length, m.
    pub track_length_m: f64,
    /// Lowest speed over run.nca and the NCA design variable's bounds, m/s.
    pub min_speed_mps: f64,
    pub max_speed_mps: f64,
    /// Simulated time at the lowest speed, s.
    pub simulated_time_s: f64,
    /// Integrator steps at the typical rate.
    pub steps: f64,
    /// Output samples at the lowest speed.
    pub samples: f64,
    /// Recorded bytes.
    pub recording_bytes: f64,
    /// Bytes of the dense static-equilibrium Jacobian.
    pub jacobian_bytes: f64,
}

impl RunCost {
    fn describe(&self) -> String {
        format!(
            "the run would simulate {} s at {} m/s, take about {} steps and record {}",
            number(self.simulated_time_s),
            number(self.min_speed_mps),
            number(self.steps),
            bytes(self.recording_bytes)
        )
    }
}

/// About three significant digits, exponent notation from 10⁵ (1e308 stays short).
fn number(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() >= 1e5 || (x != 0.0 && x.abs() < 1e-2) {
        format!("{x:.2e}")
    } else {
        let decimals = if x.abs() >= 100.0 {
            0
        } else if x.abs() >= 10.0 {
            1
        } else {
            2
        };
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// Bytes in kB, MB, GB or TB (decimal).
fn bytes(b: f64) -> String {
    if !b.is_finite() {
        return format!("{b} bytes");
    }
    for (unit, scale) in [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)] {
        if b >= scale {
            return format!("{} {unit}", number(b / scale));
        }
    }
    format!("{} bytes", number(b))
}

fn section_length(section: &TrackSection) -> f64 {
    match section {
        TrackSection::Tangent { length }
        | TrackSection::Transition { length, .. }
        | TrackSection::Curve { length, .. } => *length,
    }
}

/// Recorded channels of a vehicle: ay, az per measurement point, seven per wheelset.
fn channel_count(v: &Vehicle) -> usize {
    let wheelsets = v
        .bodies
        .iter()
        .filter(|b| b.role == BodyRole::Wheelset)
        .count();
    2 * v.measurement_points.len() + 7 * wheelsets
}

/// The speed range over `run.nca` and the NCA design variable's bounds, with the field that
/// gives each end; None when no speed follows (validation reports why).
fn speed_range(study: &Study) -> Option<((f64, String), (f64, String))> {
    let (radius, cant) = study.speed_reference_curve()?;
    let mut candidates = vec![(study.run.nca, "run.nca".to_string())];
    for (index, dv) in study.design_variables.iter().enumerate() {
        if dv.kind == DesignVariableKind::Nca {
            if let Some(lower) = dv.lower {
                candidates.push((lower, format!("design_variables[{index}].lower")));
            }
            if let Some(upper) = dv.upper {
                candidates.push((upper, format!("design_variables[{index}].upper")));
            }
        }
    }
    let mut low: Option<(f64, String)> = None;
    let mut high: Option<(f64, String)> = None;
    for (nca, path) in candidates {
        let speed = crate::track::speed_from_nca(nca, radius, cant).ok()?;
        if low.as_ref().is_none_or(|(v, _)| speed < *v) {
            low = Some((speed, path.clone()));
        }
        if high.as_ref().is_none_or(|(v, _)| speed > *v) {
            high = Some((speed, path));
        }
    }
    Some((low?, high?))
}

/// The costs of a run of `study` (O(n) in the document, no allocation beyond a few strings).
pub fn run_cost(study: &Study) -> RunCost {
    let section_sum: f64 = study.track.sections.iter().map(section_length).sum();
    let track_length_m = section_sum * f64::from(study.track.repeats);
    let (min_speed_mps, max_speed_mps) = match speed_range(study) {
        Some(((low, _), (high, _))) => (low, high),
        None => (f64::NAN, f64::NAN),
    };
    let simulated_time_s = track_length_m / min_speed_mps;
    let samples = simulated_time_s * study.run.output_rate_hz;
    let columns = channel_count(&study.vehicle) as f64 + 3.0;
    let unknowns = 3.0 * study.vehicle.bodies.len() as f64;
    RunCost {
        track_length_m,
        min_speed_mps,
        max_speed_mps,
        simulated_time_s,
        steps: simulated_time_s * TYPICAL_STEPS_PER_SIMULATED_SECOND,
        samples,
        recording_bytes: samples * columns * 8.0,
        jacobian_bytes: unknowns * unknowns * 8.0,
    }
}

fn count(errors: &mut Vec<FieldError>, path: &str, n: usize, limit: usize, why: &str) {
    if n > limit {
        errors.push(FieldError {
            path: path.into(),
            message: format!("{n} entries; the limit is {limit} ({why})"),
        });
    }
}

/// The bounds of the study: its errors, and whether a count bound failed, in which case the
/// document is too large to check further (the caller returns these errors alone).
pub fn check(study: &Study) -> (Vec<FieldError>, bool) {
    let mut errors = Vec::new();
    let v = &study.vehicle;
    let jacobian = {
        let n = 3.0 * v.bodies.len() as f64;
        bytes(n * n * 8.0)
    };
    count(
        &mut errors,
        "vehicle.bodies",
        v.bodies.len(),
        MAX_BODIES,
        &format!("the static equilibrium's dense Jacobian would take {jacobian}"),
    );
    count(&mut errors, "vehicle.spring_dampers", v.spring_dampers.len(), MAX_SPRING_DAMPERS, "each is evaluated at every step");
    count(&mut errors, "vehicle.measurement_points", v.measurement_points.len(), MAX_MEASUREMENT_POINTS, "each records two channels");
    count(&mut errors, "track.sections", study.track.sections.len(), MAX_SECTIONS, "each is a segment of the centreline per repetition");
    count(&mut errors, "homologation.quantities", study.homologation.quantities.len(), MAX_QUANTITIES, "each is filtered per track section");
    count(&mut errors, "design_variables", study.design_variables.len(), MAX_DESIGN_VARIABLES, "six suspension groups × k, c and the NCA");
    for (path, profile) in [
        ("wheel_rail.wheel_profile.points_mm", match &study.wheel_rail.wheel_profile {
            WheelProfile::Points { points_mm } => points_mm.len(),
            WheelProfile::S1002 => 0,
        }),
        ("wheel_rail.rail_profile.points_mm", match &study.wheel_rail.rail_profile {
            RailProfile::Points { points_mm } => points_mm.len(),
            _ => 0,
        }),
    ] {
        count(&mut errors, path, profile, MAX_PROFILE_POINTS, "a measured profile has a few hundred points");
    }
    if let Irregularities::Samples { s, .. } = &study.track.irregularities {
        count(&mut errors, "track.irregularities.s", s.len(), MAX_IRREGULARITY_SAMPLES, "100 km every 25 mm");
    }
    if !errors.is_empty() {
        return (errors, true);
    }

    let cost = run_cost(study);
    let mut push = |path: String, message: String| errors.push(FieldError { path, message });
    let mut sections_ok = true;
    for (index, section) in study.track.sections.iter().enumerate() {
        let length = section_length(section);
        // NaN and ≤ 0 are validation's ("must be > 0"); here only what is too long.
        if length > MAX_SECTION_LENGTH_M {
            sections_ok = false;
            push(
                format!("track.sections[{index}].length"),
                format!(
                    "{} m; the limit is {} m for one section (a clothoid's quadrature knots and the run grow with the length{})",
                    number(length),
                    number(MAX_SECTION_LENGTH_M),
                    if cost.min_speed_mps.is_finite() {
                        format!("; {}", cost.describe())
                    } else {
                        String::new()
                    }
                ),
            );
        }
    }
    let segments = study.track.sections.len() as f64 * f64::from(study.track.repeats);
    if !(segments <= MAX_SEGMENTS) {
        push(
            "track.repeats".into(),
            format!(
                "{} repeats of {} sections lay out {} segments; the limit is {}",
                study.track.repeats,
                study.track.sections.len(),
                number(segments),
                number(MAX_SEGMENTS)
            ),
        );
    }
    if sections_ok && !cost.track_length_m.is_nan() && !(cost.track_length_m <= MAX_TRACK_LENGTH_M) {
        push(
            "track".into(),
            format!(
                "{} m long (sections × repeats); the limit is {} m{}",
                number(cost.track_length_m),
                number(MAX_TRACK_LENGTH_M),
                if cost.min_speed_mps.is_finite() {
                    format!(" ({})", cost.describe())
                } else {
                    String::new()
                }
            ),
        );
    }
    if let Some(budget) = &study.run.budget {
        let (low, high) = BUDGET_STEPS_PER_SECOND_RANGE;
        if let Some(rate) = budget.steps_per_simulated_second {
            if !(rate >= low && rate <= high) {
                push(
                    "run.budget.steps_per_simulated_second".into(),
                    format!("must be between {} and {} (got {rate})", number(low), number(high)),
                );
            }
        }
        if let Some(wall) = budget.wall_seconds {
            if !(wall > 0.0 && wall <= MAX_BUDGET_WALL_SECONDS) {
                push(
                    "run.budget.wall_seconds".into(),
                    format!("must be > 0 and at most {MAX_BUDGET_WALL_SECONDS} s (got {wall})"),
                );
            }
        }
    }
    if let Some(((low, low_path), (high, high_path))) = speed_range(study) {
        if !(low >= MIN_SPEED_MPS) {
            push(
                low_path.clone(),
                format!(
                    "gives the speed {} m/s; the lowest is {} m/s (creepages are divided by the rolling speed, and {})",
                    number(low),
                    number(MIN_SPEED_MPS),
                    cost.describe()
                ),
            );
        }
        if !(high <= MAX_SPEED_MPS) {
            push(
                high_path,
                format!(
                    "gives the speed {} m/s; the highest is {} m/s",
                    number(high),
                    number(MAX_SPEED_MPS)
                ),
            );
        }
        let time_known = cost.track_length_m <= MAX_TRACK_LENGTH_M && low >= MIN_SPEED_MPS;
        if time_known && !(cost.simulated_time_s <= MAX_SIMULATED_TIME_S) {
            push(
                low_path,
                format!(
                    "{}; the limit is {} s of simulated time",
                    cost.describe(),
                    number(MAX_SIMULATED_TIME_S)
                ),
            );
        }
        if time_known
            && cost.simulated_time_s <= MAX_SIMULATED_TIME_S
            && study.run.output_rate_hz.is_finite()
            && !(cost.recording_bytes <= MAX_RECORDING_BYTES)
        {
            push(
                "run.output_rate_hz".into(),
                format!(
                    "{}; the limit is {} of recording ({} samples × {} channels at {} Hz)",
                    cost.describe(),
                    bytes(MAX_RECORDING_BYTES),
                    number(cost.samples),
                    channel_count(v),
                    number(study.run.output_rate_hz)
                ),
            );
        }
    }
    (errors, false)
}
