//! Track centreline in the horizontal plane (paper §2.2, Figure 3, Figure 4): tangents,
//! transitions whose curvature and cant vary linearly with distance (clothoids), and circular
//! curves of constant radius and cant, the section list repeated N times.
//!
//! At every distance s the centreline gives its position (x, y), heading θ (the angle of the
//! tangent from the x axis, dθ/ds = κ), signed curvature κ (positive when turning left) with its
//! rate dκ/ds, the cant angle φ (rotation of the track plane about the centreline, positive when
//! the right rail is raised, so left curves carry positive cant) with dφ/ds, and the zone.
//! Positions on tangents and curves are closed form; on a clothoid the Fresnel-type integral
//! ∫(cos θ, sin θ) du is evaluated by 6-point Gauss–Legendre quadrature from precomputed knots
//! no more than 0.05 rad of heading apart (error far below 1e-12 m).
//! Beyond the ends (s < 0 or s > length) the centreline continues with the end's curvature and
//! cant (a straight line or a circle), so a vehicle's leading or trailing wheelset may look a
//! little outside the track.

use super::Zone;

/// One section of the layout, as the study describes it; curvature signed (1/m, + left), cant
/// in rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Section {
    Tangent {
        length: f64,
    },
    /// From the previous section's end values linearly to `end_curvature`, `end_cant`.
    Transition {
        length: f64,
        end_curvature: f64,
        end_cant: f64,
    },
    Curve {
        length: f64,
        curvature: f64,
        cant: f64,
    },
}

impl Section {
    pub fn length(&self) -> f64 {
        match *self {
            Section::Tangent { length }
            | Section::Transition { length, .. }
            | Section::Curve { length, .. } => length,
        }
    }
}

/// The geometry of the track centreline at one distance s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Distance along the centreline, m.
    pub s: f64,
    /// Position of the centreline in the horizontal plane, m.
    pub x: f64,
    pub y: f64,
    /// Heading θ, rad.
    pub heading: f64,
    /// Curvature κ = dθ/ds, 1/m (positive to the left).
    pub curvature: f64,
    /// dκ/ds, 1/m².
    pub curvature_rate: f64,
    /// Cant angle φ, rad.
    pub cant: f64,
    /// dφ/ds, rad/m.
    pub cant_rate: f64,
    pub zone: Zone,
}

/// 6-point Gauss–Legendre nodes and weights on [-1, 1].
const GAUSS_NODES: [f64; 6] = [
    -0.932_469_514_203_152,
    -0.661_209_386_466_264_5,
    -0.238_619_186_083_196_9,
    0.238_619_186_083_196_9,
    0.661_209_386_466_264_5,
    0.932_469_514_203_152,
];
const GAUSS_WEIGHTS: [f64; 6] = [
    0.171_324_492_379_170_3,
    0.360_761_573_048_138_6,
    0.467_913_934_572_691,
    0.467_913_934_572_691,
    0.360_761_573_048_138_6,
    0.171_324_492_379_170_3,
];
/// Largest heading change between two quadrature knots of a clothoid, rad.
const MAX_KNOT_HEADING_CHANGE: f64 = 0.05;

/// Most clothoid knots a track may need (16 bytes each: 64 MiB). A transition's knots follow
/// its heading change, |κ0| L + ½ |κ1 − κ0| L; a 2.5e9 m transition would need 10^8 knots.
pub const MAX_TRACK_KNOTS: f64 = 4_194_304.0;

/// An upper bound of the knots [`Centreline::new`] lays for `sections` repeated `repeats` times
/// (infinite when a length is not finite).
pub fn knot_count_bound(sections: &[Section], repeats: u32) -> f64 {
    // The first transition of a repetition after the first starts from the last end.
    let last_end = match sections.last() {
        Some(Section::Transition { end_curvature, .. }) => end_curvature.abs(),
        Some(Section::Curve { curvature, .. }) => curvature.abs(),
        _ => 0.0,
    };
    let mut curvature = last_end;
    let mut knots = 0.0;
    for section in sections {
        if let Section::Transition { length, end_curvature, .. } = *section {
            // |κ0| L + ½ |κ1 − κ0| L ≤ 1.5 (|κ0| + |κ1|) L
            let change = 1.5 * (curvature.abs() + end_curvature.abs()) * length.max(0.0);
            knots += (change / MAX_KNOT_HEADING_CHANGE).ceil() + 2.0;
        }
        curvature = match *section {
            Section::Tangent { .. } => 0.0,
            Section::Transition { end_curvature, .. } => end_curvature,
            Section::Curve { curvature, .. } => curvature,
        };
    }
    let bound = knots * f64::from(repeats.max(1));
    if bound.is_finite() { bound } else { f64::INFINITY }
}

/// One unrolled segment of the centreline.
#[derive(Debug, Clone)]
struct Segment {
    start_s: f64,
    length: f64,
    x0: f64,
    y0: f64,
    heading0: f64,
    curvature0: f64,
    /// dκ/ds (0 on tangents and curves).
    curvature_rate: f64,
    cant0: f64,
    cant_rate: f64,
    zone: Zone,
    /// Clothoids only: knot spacing and the positions at the knots (knot 0 = segment start).
    knot_spacing: f64,
    knots: Vec<(f64, f64)>,
}

impl Segment {
    fn heading(&self, u: f64) -> f64 {
        self.heading0 + self.curvature0 * u + 0.5 * self.curvature_rate * u * u
    }

    /// Position at local distance u (may be negative or beyond the length for the end
    /// extensions, which have zero curvature rate).
    fn position(&self, u: f64) -> (f64, f64) {
        if self.curvature_rate == 0.0 {
            let (dx, dy) = arc_offset(self.heading0, self.curvature0, u);
            return (self.x0 + dx, self.y0 + dy);
        }
        let index = if self.knot_spacing > 0.0 {
            libm::floor(u / self.knot_spacing)
        } else {
            0.0
        };
        let last = self.knots.len().saturating_sub(1);
        let index = if index < 0.0 {
            0
        } else {
            (index as usize).min(last)
        };
        let (kx, ky) = self.knots.get(index).copied().unwrap_or((self.x0, self.y0));
        let from = index as f64 * self.knot_spacing;
        let (dx, dy) = self.integrate(from, u);
        (kx + dx, ky + dy)
    }

    /// ∫_a^b (cos θ, sin θ) du by Gauss–Legendre.
    fn integrate(&self, a: f64, b: f64) -> (f64, f64) {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let (mut sx, mut sy) = (0.0, 0.0);
        for (node, weight) in GAUSS_NODES.iter().zip(GAUSS_WEIGHTS.iter()) {
            let theta = self.heading(mid + half * node);
            sx += weight * libm::cos(theta);
            sy += weight * libm::sin(theta);
        }
        (half * sx, half * sy)
    }

    fn point(&self, s: f64) -> TrackPoint {
        let u = s - self.start_s;
        let (x, y) = self.position(u);
        TrackPoint {
            s,
            x,
            y,
            heading: self.heading(u),
            curvature: self.curvature0 + self.curvature_rate * u,
            curvature_rate: self.curvature_rate,
            cant: self.cant0 + self.cant_rate * u,
            cant_rate: self.cant_rate,
            zone: self.zone,
        }
    }
}

/// Offset of a circular arc (or line when κ = 0) of length u from heading θ0:
/// chord 2 sin(κu/2)/κ in the direction θ0 + κu/2 (no cancellation for small κ).
fn arc_offset(heading0: f64, curvature: f64, u: f64) -> (f64, f64) {
    let half_angle = 0.5 * curvature * u;
    let chord = if half_angle.abs() < 1e-6 {
        // sin(a)/a = 1 − a²/6 + a⁴/120 to within 1e-26 for |a| < 1e-6.
        u * (1.0 - half_angle * half_angle / 6.0)
    } else {
        2.0 * libm::sin(half_angle) / curvature
    };
    let direction = heading0 + half_angle;
    (chord * libm::cos(direction), chord * libm::sin(direction))
}

/// The centreline of the whole track.
#[derive(Debug, Clone)]
pub struct Centreline {
    segments: Vec<Segment>,
    length: f64,
    /// Extension beyond the end (constant curvature and cant).
    tail: Segment,
}

impl Centreline {
    /// Lays out `sections` repeated `repeats` times from the origin, heading along +x.
    /// Lengths must be > 0 (the study validates this); a non-positive length makes an empty
    /// segment that is never selected.
    pub fn new(sections: &[Section], repeats: u32) -> Centreline {
        let mut segments = Vec::with_capacity(sections.len() * repeats as usize);
        let (mut s, mut x, mut y, mut heading) = (0.0, 0.0, 0.0, 0.0);
        let (mut curvature, mut cant) = (0.0, 0.0);
        let mut first = true;
        for _ in 0..repeats {
            for section in sections {
                let length = section.length().max(0.0);
                let (curvature0, cant0, curvature1, cant1, zone) = match *section {
                    Section::Tangent { .. } => (0.0, 0.0, 0.0, 0.0, Zone::Tangent),
                    Section::Transition {
                        end_curvature,
                        end_cant,
                        ..
                    } => {
                        let (k0, c0) = if first { (0.0, 0.0) } else { (curvature, cant) };
                        (k0, c0, end_curvature, end_cant, Zone::Transition)
                    }
                    Section::Curve {
                        curvature: k,
                        cant: c,
                        ..
                    } => (k, c, k, c, Zone::Curve),
                };
                let (curvature_rate, cant_rate) = if length > 0.0 {
                    ((curvature1 - curvature0) / length, (cant1 - cant0) / length)
                } else {
                    (0.0, 0.0)
                };
                let mut segment = Segment {
                    start_s: s,
                    length,
                    x0: x,
                    y0: y,
                    heading0: heading,
                    curvature0,
                    curvature_rate,
                    cant0,
                    cant_rate,
                    zone,
                    knot_spacing: 0.0,
                    knots: Vec::new(),
                };
                if curvature_rate != 0.0 {
                    let heading_change =
                        curvature0.abs() * length + 0.5 * curvature_rate.abs() * length * length;
                    let pieces =
                        libm::ceil(heading_change / MAX_KNOT_HEADING_CHANGE).max(1.0) as usize;
                    segment.knot_spacing = length / pieces as f64;
                    segment.knots.push((x, y));
                    let (mut kx, mut ky) = (x, y);
                    for piece in 0..pieces {
                        let a = piece as f64 * segment.knot_spacing;
                        let (dx, dy) = segment.integrate(a, a + segment.knot_spacing);
                        kx += dx;
                        ky += dy;
                        segment.knots.push((kx, ky));
                    }
                }
                let (x1, y1) = segment.position(length);
                heading = segment.heading(length);
                x = x1;
                y = y1;
                curvature = curvature1;
                cant = cant1;
                s += length;
                first = false;
                segments.push(segment);
            }
        }
        let tail_zone = segments
            .last()
            .map_or(Zone::Tangent, |segment| segment.zone);
        let tail = Segment {
            start_s: s,
            length: f64::INFINITY,
            x0: x,
            y0: y,
            heading0: heading,
            curvature0: curvature,
            curvature_rate: 0.0,
            cant0: cant,
            cant_rate: 0.0,
            zone: tail_zone,
            knot_spacing: 0.0,
            knots: Vec::new(),
        };
        Centreline {
            segments,
            length: s,
            tail,
        }
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The geometry at distance s (O(log segments), a dozen libm calls on a clothoid).
    pub fn at(&self, s: f64) -> TrackPoint {
        if s >= self.length || !s.is_finite() {
            let mut point = self.tail.point(if s.is_finite() { s } else { self.length });
            point.curvature_rate = 0.0;
            point.cant_rate = 0.0;
            return point;
        }
        if s < 0.0 {
            // Backwards extension: constant curvature and cant of the start.
            return match self.segments.first() {
                Some(first) => {
                    let (dx, dy) = arc_offset(first.heading0, first.curvature0, s);
                    TrackPoint {
                        s,
                        x: first.x0 + dx,
                        y: first.y0 + dy,
                        heading: first.heading0 + first.curvature0 * s,
                        curvature: first.curvature0,
                        curvature_rate: 0.0,
                        cant: first.cant0,
                        cant_rate: 0.0,
                        zone: first.zone,
                    }
                }
                None => self.tail.point(s),
            };
        }
        let index = self
            .segments
            .partition_point(|segment| segment.start_s <= s)
            .saturating_sub(1);
        match self.segments.get(index) {
            Some(segment) => segment.point(s),
            None => self.tail.point(s),
        }
    }

    /// The zones as spans `(zone, start, end)`, neighbours of the same zone merged.
    pub fn zones(&self) -> Vec<ZoneSpan> {
        let mut spans: Vec<ZoneSpan> = Vec::new();
        for segment in self.segments.iter().filter(|segment| segment.length > 0.0) {
            let end = segment.start_s + segment.length;
            match spans.last_mut() {
                Some(last) if last.zone == segment.zone => last.end = end,
                _ => spans.push(ZoneSpan {
                    zone: segment.zone,
                    start: segment.start_s,
                    end,
                }),
            }
        }
        spans
    }

    /// End of the first section when it is a tangent (where the vehicle settles, §4.1), else 0.
    pub fn settling_tangent_end(&self) -> f64 {
        match self.segments.first() {
            Some(first) if first.zone == Zone::Tangent => first.length,
            _ => 0.0,
        }
    }
}

/// A stretch of track of one zone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneSpan {
    pub zone: Zone,
    pub start: f64,
    pub end: f64,
}
