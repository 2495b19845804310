//! Track model (paper §2.2, Figure 3, Figure 4, Figure 5; §3.2 eq. 5–6; §4.1).
//!
//! A [`Track`] is built from a plain [`TrackDefinition`] (the study module makes one from a
//! document): the centreline of tangents, clothoid transitions and circular curves repeated N
//! times ([`geometry`]), the gauge and rail cant, and the rail irregularities
//! ([`irregularity`]). The dynamics calls [`Track::at`] and [`Track::irregularities_at`] at
//! every step; both are O(1)–O(log n) with no dependence on the number of harmonics.
//! [`speed`] holds eq. 5 and 6. This module knows nothing of JSON.
//!
//! Conventions: s is the distance along the centreline from the start (m); the centreline
//! lies in the horizontal plane (no vertical alignment), the cant φ rotates the track plane
//! about the centreline; rail cant β tilts each rail towards the track centre by atan(1/n).

// `!(a < b)` is meant throughout: it is also true when a value is NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod fft;
pub mod geometry;
pub mod irregularity;
pub mod speed;
mod spline;
mod zone;

pub use geometry::{Centreline, Section, TrackPoint, ZoneSpan};
pub use irregularity::{
    IrregularitySpec, MeasuredIrregularities, RailDeviations, RailIrregularities, Spectrum,
};
pub use speed::{non_compensated_acceleration, speed_from_nca, GRAVITY};
pub use zone::Zone;

use thiserror::Error;

/// Errors of the track model.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TrackError {
    /// A number outside its physical range.
    #[error("{field}: {value} {reason}")]
    Parameter {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// A malformed measured-irregularity CSV.
    #[error("line {line}{}: {message}", if column.is_empty() { String::new() } else { format!(", column \"{column}\"") })]
    Csv {
        line: usize,
        column: String,
        message: String,
    },
    /// A measured record that does not fit the track.
    #[error("measured irregularities: {message}")]
    Record { message: String },
    /// The synthesis grid would be too large.
    #[error("irregularity synthesis would need {points} grid points (limit {limit}); raise wavelength_min or shorten the track")]
    GridTooLarge { points: usize, limit: usize },
    /// The layout has no length.
    #[error("the track has no sections of positive length")]
    Empty,
}

/// Everything a track is made of, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackDefinition {
    pub sections: Vec<Section>,
    pub repeats: u32,
    /// m.
    pub gauge: f64,
    /// Rail cant β, rad (atan(1/40) for 1:40).
    pub rail_cant: f64,
    pub irregularities: IrregularitySpec,
}

/// The track: centreline, gauge, rail cant and irregularities.
#[derive(Debug, Clone)]
pub struct Track {
    centreline: Centreline,
    gauge: f64,
    rail_cant: f64,
    irregularities: RailIrregularities,
}

/// Orthonormal, right-handed frame of the track at one s: `tangent` along the centreline in the
/// direction of increasing s, `lateral` in the canted track plane towards the left rail,
/// `normal` perpendicular to the track plane, upwards (tangent × lateral = normal). Positive
/// cant φ tilts the plane so the right rail is higher: lateral = cos φ n_h − sin φ e_z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackFrame {
    pub origin: [f64; 3],
    pub tangent: [f64; 3],
    pub lateral: [f64; 3],
    pub normal: [f64; 3],
}

/// The D1 wavelength band of EN 13848 (3–25 m).
pub const D1_BAND: (f64, f64) = (3.0, 25.0);

/// Sampled geometry (for plots and files); all vectors have the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrackSamples {
    pub s: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub heading: Vec<f64>,
    pub curvature: Vec<f64>,
    pub cant: Vec<f64>,
    pub zone: Vec<Zone>,
    /// m.
    pub left_lateral: Vec<f64>,
    pub left_vertical: Vec<f64>,
    pub right_lateral: Vec<f64>,
    pub right_vertical: Vec<f64>,
}

impl Track {
    pub fn build(definition: &TrackDefinition) -> Result<Track, TrackError> {
        if !(definition.gauge.is_finite() && definition.gauge > 0.0) {
            return Err(TrackError::Parameter {
                field: "gauge",
                value: definition.gauge,
                reason: "must be > 0",
            });
        }
        if !definition.rail_cant.is_finite() {
            return Err(TrackError::Parameter {
                field: "rail_cant",
                value: definition.rail_cant,
                reason: "must be finite",
            });
        }
        for section in &definition.sections {
            let length = section.length();
            if !(length.is_finite() && length > 0.0) {
                return Err(TrackError::Parameter {
                    field: "length",
                    value: length,
                    reason: "must be > 0",
                });
            }
        }
        let knots = geometry::knot_count_bound(&definition.sections, definition.repeats);
        if !(knots <= geometry::MAX_TRACK_KNOTS) {
            return Err(TrackError::Parameter {
                field: "length",
                value: knots,
                reason: "clothoid knots would be needed for the transitions' heading change (at most 4194304: shorten the transitions or lower their curvature)",
            });
        }
        let centreline = Centreline::new(&definition.sections, definition.repeats);
        if !(centreline.length() > 0.0) {
            return Err(TrackError::Empty);
        }
        let irregularities = RailIrregularities::build(
            &definition.irregularities,
            centreline.length(),
            centreline.settling_tangent_end(),
        )?;
        Ok(Track {
            centreline,
            gauge: definition.gauge,
            rail_cant: definition.rail_cant,
            irregularities,
        })
    }

    pub fn length(&self) -> f64 {
        self.centreline.length()
    }

    pub fn gauge(&self) -> f64 {
        self.gauge
    }

    /// Rail cant β, rad.
    pub fn rail_cant(&self) -> f64 {
        self.rail_cant
    }

    /// Nominal geometry at s.
    pub fn at(&self, s: f64) -> TrackPoint {
        self.centreline.at(s)
    }

    /// The track frame at s (see [`TrackFrame`]), cant included, irregularities not.
    pub fn frame(&self, s: f64) -> TrackFrame {
        let point = self.at(s);
        let (sin_heading, cos_heading) = (libm::sin(point.heading), libm::cos(point.heading));
        let (sin_cant, cos_cant) = (libm::sin(point.cant), libm::cos(point.cant));
        // Horizontal left normal n_h = (−sin θ, cos θ, 0); the cant turns (n_h, z) about the
        // tangent so that positive cant raises the right rail.
        TrackFrame {
            origin: [point.x, point.y, 0.0],
            tangent: [cos_heading, sin_heading, 0.0],
            lateral: [-sin_heading * cos_cant, cos_heading * cos_cant, -sin_cant],
            normal: [-sin_heading * sin_cant, cos_heading * sin_cant, cos_cant],
        }
    }

    /// Global position of the point `lateral` m to the left of the centreline and `height` m
    /// above the canted track plane at s (e.g. a rail's nominal reference point, to which the
    /// caller adds [`Track::irregularities_at`] along `lateral` and `normal`).
    pub fn point_in_track_frame(&self, s: f64, lateral: f64, height: f64) -> [f64; 3] {
        let frame = self.frame(s);
        let mut p = frame.origin;
        for ((coordinate, l), n) in p.iter_mut().zip(frame.lateral).zip(frame.normal) {
            *coordinate += lateral * l + height * n;
        }
        p
    }

    /// Rail deviations at s (zero on the first tangent).
    pub fn irregularities_at(&self, s: f64) -> RailDeviations {
        self.irregularities.at(s)
    }

    pub fn irregularities(&self) -> &RailIrregularities {
        &self.irregularities
    }

    pub fn zones(&self) -> Vec<ZoneSpan> {
        self.centreline.zones()
    }

    /// End of the first tangent, where the vehicle settles (§4.1).
    pub fn settling_tangent_end(&self) -> f64 {
        self.centreline.settling_tangent_end()
    }

    /// Samples at s = 0, step, 2·step, … up to the length (the end included).
    pub fn samples(&self, step: f64) -> Result<TrackSamples, TrackError> {
        let length = self.length();
        if !(step.is_finite() && step > 0.0) {
            return Err(TrackError::Parameter {
                field: "step",
                value: step,
                reason: "must be > 0",
            });
        }
        let count = libm::floor(length / step) as usize + 1;
        if count > 10_000_000 {
            return Err(TrackError::Parameter {
                field: "step",
                value: step,
                reason: "gives more than 10 million samples",
            });
        }
        let mut samples = TrackSamples::default();
        let mut positions: Vec<f64> = (0..count).map(|i| step * i as f64).collect();
        if positions
            .last()
            .is_some_and(|last| length - last > 1e-9 * length)
        {
            positions.push(length);
        }
        for s in positions {
            let point = self.at(s);
            let deviation = self.irregularities_at(s);
            samples.s.push(s);
            samples.x.push(point.x);
            samples.y.push(point.y);
            samples.heading.push(point.heading);
            samples.curvature.push(point.curvature);
            samples.cant.push(point.cant);
            samples.zone.push(point.zone);
            samples.left_lateral.push(deviation.left_lateral);
            samples.left_vertical.push(deviation.left_vertical);
            samples.right_lateral.push(deviation.right_lateral);
            samples.right_vertical.push(deviation.right_vertical);
        }
        Ok(samples)
    }

    /// Standard deviation (m) of each rail deviation [left lateral, left vertical, right
    /// lateral, right vertical] in the wavelength band [λmin, λmax], over the part of the track
    /// where the irregularities are fully faded in (after the first tangent and the blend).
    /// The deviations are sampled every λmin/16 (coarser beyond ~200 km), zero-padded to twice the length and filtered
    /// by an ideal (brick-wall) band-pass in the frequency domain.
    pub fn irregularity_std_in_band(&self, wavelength_min: f64, wavelength_max: f64) -> [f64; 4] {
        if self.irregularities.is_none()
            || !(wavelength_min > 0.0 && wavelength_max > wavelength_min)
        {
            return [0.0; 4];
        }
        let (blend_start, blend_length) = self.irregularities.blend();
        let start = blend_start + blend_length.max(0.0);
        let end = self.length();
        if !(end > start) {
            return [0.0; 4];
        }
        // λmin/16, coarsened on tracks beyond about 200 km so the transform stays ≤ 2^21 points.
        let step = (wavelength_min / 16.0).max((end - start) / (1 << 20) as f64);
        let count = (libm::floor((end - start) / step) as usize + 1).min(1 << 20);
        let points = (2 * count).next_power_of_two();
        let mut result = [0.0; 4];
        for (rail, value) in result.iter_mut().enumerate() {
            let mut re = vec![0.0; points];
            let mut im = vec![0.0; points];
            for (i, slot) in re.iter_mut().take(count).enumerate() {
                *slot = self.irregularities_at(start + step * i as f64).values()[rail];
            }
            fft::transform(&mut re, &mut im, false);
            let period = step * points as f64;
            for k in 0..points {
                let bin = k.min(points - k) as f64;
                let omega = 2.0 * std::f64::consts::PI * bin / period;
                let inside = omega >= 2.0 * std::f64::consts::PI / wavelength_max
                    && omega <= 2.0 * std::f64::consts::PI / wavelength_min;
                if !inside {
                    re[k] = 0.0;
                    im[k] = 0.0;
                }
            }
            fft::transform(&mut re, &mut im, true);
            let scale = 1.0 / points as f64;
            let mean_square = re
                .iter()
                .take(count)
                .map(|v| (v * scale) * (v * scale))
                .sum::<f64>()
                / count as f64;
            *value = mean_square.sqrt();
        }
        result
    }
}
