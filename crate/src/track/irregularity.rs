//! Rail irregularities (paper §2.2, Figure 5, Figure 10): the lateral and vertical deviation of
//! each rail from its nominal position as functions of the distance s, from a measured record
//! or synthesised from a power spectral density (reference §6).
//!
//! Sign convention: lateral deviations positive to the left (the track's y axis), vertical
//! deviations positive up; metres inside the crate, millimetres in files.
//!
//! Synthesis (reference §6): r(x) = Σ_k sqrt(2 S(Ω_k) ΔΩ) cos(Ω_k x + φ_k) with phases φ_k
//! uniform in [0, 2π) from `ChaCha8Rng::seed_from_u64(seed)`, Ω_k = 2πk/P on the harmonics of a
//! period P ≥ the track length with at least 1000 harmonics in the band [2π/λmax, 2π/λmin]
//! (so P ≥ 1000 / (1/λmin − 1/λmax)). Because the Ω_k are harmonics of P, the sum is one
//! inverse FFT on a uniform grid of N = 2^m points, spacing ≤ λmin/16; a natural cubic spline
//! through the grid (plus three wrapped samples at each end) then evaluates the irregularity
//! and its slope in O(1) per call. Over one period the mean square equals Σ S(Ω_k) ΔΩ exactly,
//! the band integral of the PSD by the midpoint rule.
//! - ERRI B176 (low / high disturbance): vertical profile z_v (S_v), alignment y_a (S_a),
//!   cross level angle θ (S_cl, rad) and gauge variation g (S_g, m, the cross-level form with A_g
//!   and without the 1/b²) are independent; left/right rails: vertical z_v ± b θ, lateral
//!   y_a ± g/2 (left +), b = 0.75 m.
//! - FRA classes 1–6: the reference gives the vertical spectrum only; it is used for the
//!   vertical profile and, with the same A_v, for the alignment; both rails move together (no
//!   cross level or gauge variation). This is a simplification, stated here.
//!
//! None on the first tangent (the vehicle settles there, paper §4.1): the deviations are
//! multiplied by a quintic smoothstep w(s) = 10t³ − 15t⁴ + 6t⁵, t = (s − s₀)/blend_length,
//! which is 0 before the end s₀ of the first tangent, rises to 1 over `blend_length` metres
//! with continuous slope and curvature, and is 1 after.
//!
//! Measured records: CSV with header `s,left_lateral,left_vertical,right_lateral,right_vertical`
//! (s in m along the whole track, deviations in mm), `#` comment lines, s strictly increasing;
//! interpolated by a natural cubic spline, held constant beyond the last sample.

// `!(a < b)` is meant throughout: it is also true when a value is NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

use super::fft;
use super::spline::CubicSpline;
use super::TrackError;

/// Power spectral densities of reference §6.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spectrum {
    ErriB176Low,
    ErriB176High,
    /// FRA class 1..=6.
    Fra(u8),
}

/// ERRI B176 constants (reference §6), Ω in rad/m.
const ERRI_OMEGA_C: f64 = 0.8246;
const ERRI_OMEGA_R: f64 = 0.0206;
const ERRI_OMEGA_S: f64 = 0.438;
/// Half the distance between the rails' contact points used with the cross-level spectrum, m.
pub const ERRI_HALF_RAIL_DISTANCE: f64 = 0.75;
/// FRA constants: S_v = k A_v Ωc² / (Ω² (Ω² + Ωc²)).
const FRA_K: f64 = 0.25;
const FRA_OMEGA_C: f64 = 0.8245;
/// FRA A_v for classes 1..6 in cm²·rad/m.
const FRA_AV_CM2: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];

/// Minimum number of harmonics in the band (reference §6: 1000–2000).
pub const MIN_HARMONICS: f64 = 1000.0;
/// Grid points per shortest wavelength.
const POINTS_PER_SHORTEST_WAVELENGTH: f64 = 16.0;
/// Largest synthesis grid (2^22 points, 32 MB per component).
pub const MAX_GRID_POINTS: usize = 1 << 22;

/// The independent components of a track irregularity spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// Vertical profile (mean of the two rails), m.
    VerticalProfile,
    /// Alignment (mean lateral position of the two rails), m.
    Alignment,
    /// Cross level angle, rad.
    CrossLevel,
    /// Gauge variation, m.
    Gauge,
}

impl Spectrum {
    /// One-sided PSD of `component` at wavenumber Ω (rad/m), in unit²/(rad/m).
    pub fn density(self, component: Component, omega: f64) -> f64 {
        let w2 = omega * omega;
        match self {
            Spectrum::ErriB176Low | Spectrum::ErriB176High => {
                let (aa, av, ag) = if self == Spectrum::ErriB176Low {
                    (2.119e-7, 4.032e-7, 5.32e-8)
                } else {
                    (6.125e-7, 1.080e-6, 1.032e-7)
                };
                let c2 = ERRI_OMEGA_C * ERRI_OMEGA_C;
                let base = c2 / ((w2 + ERRI_OMEGA_R * ERRI_OMEGA_R) * (w2 + c2));
                let cross = base * w2 / (w2 + ERRI_OMEGA_S * ERRI_OMEGA_S);
                let b2 = ERRI_HALF_RAIL_DISTANCE * ERRI_HALF_RAIL_DISTANCE;
                match component {
                    Component::VerticalProfile => av * base,
                    Component::Alignment => aa * base,
                    Component::CrossLevel => av / b2 * cross,
                    Component::Gauge => ag * cross,
                }
            }
            Spectrum::Fra(class) => {
                let index = usize::from(class.clamp(1, 6) - 1);
                let av = FRA_AV_CM2.get(index).copied().unwrap_or(0.0) * 1e-4;
                let c2 = FRA_OMEGA_C * FRA_OMEGA_C;
                match component {
                    Component::VerticalProfile | Component::Alignment => {
                        FRA_K * av * c2 / (w2 * (w2 + c2))
                    }
                    Component::CrossLevel | Component::Gauge => 0.0,
                }
            }
        }
    }

    /// ∫ S dΩ over the band by adaptive-free composite Simpson (20 000 panels), unit².
    pub fn band_variance(
        self,
        component: Component,
        wavelength_min: f64,
        wavelength_max: f64,
    ) -> f64 {
        let (a, b) = (
            2.0 * std::f64::consts::PI / wavelength_max,
            2.0 * std::f64::consts::PI / wavelength_min,
        );
        let panels = 20_000;
        let h = (b - a) / panels as f64;
        let mut sum = self.density(component, a) + self.density(component, b);
        for i in 1..panels {
            let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += weight * self.density(component, a + h * i as f64);
        }
        sum * h / 3.0
    }
}

/// Period P and grid size N of the synthesis for a track of `length` m, or Err(N) when the
/// grid would exceed [`MAX_GRID_POINTS`].
pub fn grid_size_for(
    length: f64,
    wavelength_min: f64,
    wavelength_max: f64,
) -> Result<(f64, usize), usize> {
    let harmonic_period = MIN_HARMONICS / (1.0 / wavelength_min - 1.0 / wavelength_max);
    let period = length.max(harmonic_period);
    let wanted = libm::ceil(period / (wavelength_min / POINTS_PER_SHORTEST_WAVELENGTH));
    if !(wanted.is_finite() && wanted <= MAX_GRID_POINTS as f64) {
        return Err(if wanted.is_finite() && wanted < usize::MAX as f64 {
            wanted as usize
        } else {
            usize::MAX
        });
    }
    Ok((period, (wanted as usize).max(2).next_power_of_two()))
}

/// Lateral and vertical deviation of each rail, m, and their slopes d/ds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RailDeviations {
    pub left_lateral: f64,
    pub left_vertical: f64,
    pub right_lateral: f64,
    pub right_vertical: f64,
    pub left_lateral_slope: f64,
    pub left_vertical_slope: f64,
    pub right_lateral_slope: f64,
    pub right_vertical_slope: f64,
}

impl RailDeviations {
    /// The four deviations in the order left lateral, left vertical, right lateral, right vertical.
    pub fn values(&self) -> [f64; 4] {
        [
            self.left_lateral,
            self.left_vertical,
            self.right_lateral,
            self.right_vertical,
        ]
    }
}

/// A measured record, deviations in m.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredIrregularities {
    pub s: Vec<f64>,
    pub left_lateral: Vec<f64>,
    pub left_vertical: Vec<f64>,
    pub right_lateral: Vec<f64>,
    pub right_vertical: Vec<f64>,
}

/// Where the irregularities come from.
#[derive(Debug, Clone, PartialEq)]
pub enum IrregularitySpec {
    None,
    Measured {
        record: MeasuredIrregularities,
        blend_length: f64,
    },
    Synthetic {
        spectrum: Spectrum,
        seed: u64,
        wavelength_min: f64,
        wavelength_max: f64,
        blend_length: f64,
    },
}

/// The CSV header of a measured record.
pub const CSV_COLUMNS: [&str; 5] = [
    "s",
    "left_lateral",
    "left_vertical",
    "right_lateral",
    "right_vertical",
];

/// Parses a measured record (module docs); errors name the line and column.
pub fn parse_measured_csv(text: &str) -> Result<MeasuredIrregularities, TrackError> {
    let mut header_seen = false;
    let mut columns: [Vec<f64>; 5] = Default::default();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = trimmed.split(',').map(str::trim).collect();
        if !header_seen {
            if cells != CSV_COLUMNS {
                return Err(TrackError::Csv {
                    line,
                    column: String::new(),
                    message: format!(
                        "header must be \"{}\" (got \"{}\")",
                        CSV_COLUMNS.join(","),
                        crate::study::files::excerpt(trimmed)
                    ),
                });
            }
            header_seen = true;
            continue;
        }
        if cells.len() != CSV_COLUMNS.len() {
            return Err(TrackError::Csv {
                line,
                column: String::new(),
                message: format!(
                    "expected {} values, found {}",
                    CSV_COLUMNS.len(),
                    cells.len()
                ),
            });
        }
        for (column, cell) in cells.iter().enumerate() {
            let name = CSV_COLUMNS[column];
            let value: f64 = cell.parse().map_err(|_| TrackError::Csv {
                line,
                column: name.to_string(),
                message: format!("not a number: \"{}\"", crate::study::files::excerpt(cell)),
            })?;
            if !value.is_finite() {
                return Err(TrackError::Csv {
                    line,
                    column: name.to_string(),
                    message: format!("not finite: \"{}\"", crate::study::files::excerpt(cell)),
                });
            }
            if column > 0 && value.abs() > 1000.0 {
                return Err(TrackError::Csv {
                    line,
                    column: name.to_string(),
                    message: format!("{value} mm is more than a metre; deviations are in mm"),
                });
            }
            if column == 0 {
                if let Some(previous) = columns[0].last() {
                    if !(value > *previous) {
                        return Err(TrackError::Csv {
                            line,
                            column: name.to_string(),
                            message: format!("s must increase ({value} after {previous})"),
                        });
                    }
                }
            }
            columns[column].push(if column == 0 { value } else { value * 1e-3 });
        }
    }
    if !header_seen {
        return Err(TrackError::Csv {
            line: 1,
            column: String::new(),
            message: "empty file: no header".to_string(),
        });
    }
    if columns[0].len() < 2 {
        return Err(TrackError::Csv {
            line: text.lines().count().max(1),
            column: String::new(),
            message: format!("needs at least 2 samples (got {})", columns[0].len()),
        });
    }
    let [s, left_lateral, left_vertical, right_lateral, right_vertical] = columns;
    Ok(MeasuredIrregularities {
        s,
        left_lateral,
        left_vertical,
        right_lateral,
        right_vertical,
    })
}

/// Smooth fade-in (module docs): 0 before `start`, 1 after `start + length`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Blend {
    start: f64,
    length: f64,
}

impl Blend {
    /// Weight and its slope.
    fn at(&self, s: f64) -> (f64, f64) {
        if s <= self.start {
            return (0.0, 0.0);
        }
        if !(self.length > 0.0) || s >= self.start + self.length {
            return (1.0, 0.0);
        }
        let t = (s - self.start) / self.length;
        let t2 = t * t;
        let weight = t2 * t * (10.0 - 15.0 * t + 6.0 * t2);
        let slope = 30.0 * t2 * (1.0 - t) * (1.0 - t) / self.length;
        (weight, slope)
    }
}

/// The evaluator of the four rail deviations along the track.
#[derive(Debug, Clone)]
pub struct RailIrregularities {
    /// Splines of left lateral, left vertical, right lateral, right vertical (empty: none).
    rails: Vec<CubicSpline>,
    /// Period of synthesised irregularities (s is wrapped into [0, P)); None for measured.
    period: Option<f64>,
    blend: Blend,
}

impl RailIrregularities {
    /// No irregularities.
    pub fn none() -> RailIrregularities {
        RailIrregularities {
            rails: Vec::new(),
            period: None,
            blend: Blend {
                start: 0.0,
                length: 0.0,
            },
        }
    }

    /// Builds the evaluator for a track of `length` m whose first tangent ends at `settle_end`.
    pub fn build(
        spec: &IrregularitySpec,
        length: f64,
        settle_end: f64,
    ) -> Result<RailIrregularities, TrackError> {
        match spec {
            IrregularitySpec::None => Ok(RailIrregularities::none()),
            IrregularitySpec::Measured {
                record,
                blend_length,
            } => {
                let n = record.s.len();
                for (name, column) in [
                    ("left_lateral", &record.left_lateral),
                    ("left_vertical", &record.left_vertical),
                    ("right_lateral", &record.right_lateral),
                    ("right_vertical", &record.right_vertical),
                ] {
                    if column.len() != n {
                        return Err(TrackError::Record {
                            message: format!(
                                "{name} has {} values for {n} positions",
                                column.len()
                            ),
                        });
                    }
                }
                if n < 2 || record.s.windows(2).any(|w| !(w[1] > w[0])) {
                    return Err(TrackError::Record {
                        message: "positions s must be at least 2 and strictly increasing"
                            .to_string(),
                    });
                }
                let first = record.s[0];
                let last = record.s[n - 1];
                if first > settle_end || last < length {
                    return Err(TrackError::Record {
                        message: format!(
                            "the record covers s = {first} … {last} m but the track needs {settle_end} … {length} m (from the end of the first tangent to the end)"
                        ),
                    });
                }
                let rails = [
                    &record.left_lateral,
                    &record.left_vertical,
                    &record.right_lateral,
                    &record.right_vertical,
                ]
                .iter()
                .map(|column| CubicSpline::new(record.s.clone(), column.to_vec()))
                .collect();
                Ok(RailIrregularities {
                    rails,
                    period: None,
                    blend: Blend {
                        start: settle_end,
                        length: *blend_length,
                    },
                })
            }
            IrregularitySpec::Synthetic {
                spectrum,
                seed,
                wavelength_min,
                wavelength_max,
                blend_length,
            } => {
                if !(wavelength_min.is_finite()
                    && *wavelength_min > 0.0
                    && wavelength_max > wavelength_min
                    && wavelength_max.is_finite())
                {
                    return Err(TrackError::Parameter {
                        field: "wavelength_min",
                        value: *wavelength_min,
                        reason: "needs 0 < wavelength_min < wavelength_max",
                    });
                }
                let (period, points) = grid_size_for(length, *wavelength_min, *wavelength_max)
                    .map_err(|points| TrackError::GridTooLarge {
                        points,
                        limit: MAX_GRID_POINTS,
                    })?;
                let grids = synthesise(
                    *spectrum,
                    *seed,
                    *wavelength_min,
                    *wavelength_max,
                    period,
                    points,
                );
                let step = period / points as f64;
                const WRAP: usize = 3;
                let rails = grids
                    .iter()
                    .map(|grid| {
                        let mut values = Vec::with_capacity(points + 2 * WRAP + 1);
                        for i in 0..points + 2 * WRAP + 1 {
                            values.push(grid[(i + points - WRAP) % points]);
                        }
                        CubicSpline::uniform(-(WRAP as f64) * step, step, values)
                    })
                    .collect();
                Ok(RailIrregularities {
                    rails,
                    period: Some(period),
                    blend: Blend {
                        start: settle_end,
                        length: *blend_length,
                    },
                })
            }
        }
    }

    /// True when there are no irregularities.
    pub fn is_none(&self) -> bool {
        self.rails.is_empty()
    }

    /// Where the irregularities start to fade in, and over how many metres.
    pub fn blend(&self) -> (f64, f64) {
        (self.blend.start, self.blend.length)
    }

    /// The four deviations and slopes at s (a few dozen flops).
    pub fn at(&self, s: f64) -> RailDeviations {
        if self.rails.len() != 4 {
            return RailDeviations::default();
        }
        let (weight, weight_slope) = self.blend.at(s);
        if weight == 0.0 {
            return RailDeviations::default();
        }
        let x = match self.period {
            Some(period) => s - period * libm::floor(s / period),
            None => s,
        };
        let mut v = [(0.0, 0.0); 4];
        for (slot, rail) in v.iter_mut().zip(&self.rails) {
            let value = rail.at(x);
            *slot = (
                weight * value.value,
                weight * value.slope + weight_slope * value.value,
            );
        }
        RailDeviations {
            left_lateral: v[0].0,
            left_vertical: v[1].0,
            right_lateral: v[2].0,
            right_vertical: v[3].0,
            left_lateral_slope: v[0].1,
            left_vertical_slope: v[1].1,
            right_lateral_slope: v[2].1,
            right_vertical_slope: v[3].1,
        }
    }
}

/// A uniform random number in [0, 1) from the top 53 bits.
fn unit_uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// One component sampled on the grid x_n = n P/N, n = 0..N (module docs).
pub fn synthesise_component(
    spectrum: Spectrum,
    component: Component,
    rng: &mut ChaCha8Rng,
    wavelength_min: f64,
    wavelength_max: f64,
    period: f64,
    points: usize,
) -> Vec<f64> {
    let two_pi = 2.0 * std::f64::consts::PI;
    let delta_omega = two_pi / period;
    let first = libm::ceil(period / wavelength_max) as usize;
    let last = (libm::floor(period / wavelength_min) as usize).min(points / 2 - 1);
    let mut re = vec![0.0; points];
    let mut im = vec![0.0; points];
    for k in first.max(1)..=last {
        let omega = delta_omega * k as f64;
        let amplitude = (2.0 * spectrum.density(component, omega) * delta_omega).sqrt();
        let phase = two_pi * unit_uniform(rng);
        re[k] = amplitude * libm::cos(phase);
        im[k] = amplitude * libm::sin(phase);
    }
    // Σ_k a_k cos(2π kn/N + φ_k) = Re Σ_k a_k e^{iφ_k} e^{+2πi kn/N}.
    fft::transform(&mut re, &mut im, true);
    re
}

/// The four rail deviations on the grid: [left lateral, left vertical, right lateral, right vertical].
fn synthesise(
    spectrum: Spectrum,
    seed: u64,
    wavelength_min: f64,
    wavelength_max: f64,
    period: f64,
    points: usize,
) -> [Vec<f64>; 4] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut component = |c| {
        synthesise_component(
            spectrum,
            c,
            &mut rng,
            wavelength_min,
            wavelength_max,
            period,
            points,
        )
    };
    let vertical = component(Component::VerticalProfile);
    let alignment = component(Component::Alignment);
    let cross_level = component(Component::CrossLevel);
    let gauge = component(Component::Gauge);
    let b = ERRI_HALF_RAIL_DISTANCE;
    let mut left_lateral = Vec::with_capacity(points);
    let mut left_vertical = Vec::with_capacity(points);
    let mut right_lateral = Vec::with_capacity(points);
    let mut right_vertical = Vec::with_capacity(points);
    for n in 0..points {
        left_lateral.push(alignment[n] + 0.5 * gauge[n]);
        right_lateral.push(alignment[n] - 0.5 * gauge[n]);
        left_vertical.push(vertical[n] + b * cross_level[n]);
        right_vertical.push(vertical[n] - b * cross_level[n]);
    }
    [left_lateral, left_vertical, right_lateral, right_vertical]
}
