//! Rail heads 54E1 (UIC 54) and 60E1 (UIC 60) of EN 13674-1 built from their arcs (reference
//! data §2): crown R300 centred at (0, −300 mm), a tangent R80 arc, a tangent R13 arc ending on
//! the 1:20 head flank; the field side is the mirror image. Beyond the R13 end the head flank
//! continues as its 1:20 tangent line.

use super::ProfilePoint;

/// A symmetric rail head made of three arcs per side (lengths in m, gauge side y < 0).
#[derive(Debug, Clone, PartialEq)]
pub struct RailHead {
    /// |y| where the R300 crown meets the R80 arc.
    crown_end: f64,
    crown_radius: f64,
    /// R80 centre (|y|, z).
    middle_centre: (f64, f64),
    middle_radius: f64,
    /// |y| where the R80 arc meets the R13 arc.
    middle_end: f64,
    corner_centre: (f64, f64),
    corner_radius: f64,
    /// |y| of the R13 end (half head width).
    corner_end: f64,
}

impl RailHead {
    /// 54E1 (UIC 54), table of reference §2.
    pub fn e54e1() -> RailHead {
        RailHead {
            crown_end: 10.012e-3,
            crown_radius: 0.300,
            middle_centre: (7.342e-3, -80.123e-3),
            middle_radius: 0.080,
            middle_end: 24.864e-3,
            corner_centre: (22.016e-3, -14.749e-3),
            corner_radius: 0.013,
            corner_end: 35.000e-3,
        }
    }

    /// 60E1 (UIC 60), table of reference §2.
    pub fn e60e1() -> RailHead {
        RailHead {
            crown_end: 10.228e-3,
            crown_radius: 0.300,
            middle_centre: (7.501e-3, -80.128e-3),
            middle_radius: 0.080,
            middle_end: 26.027e-3,
            corner_centre: (23.016e-3, -14.949e-3),
            corner_radius: 0.013,
            corner_end: 36.000e-3,
        }
    }

    pub fn range(&self) -> (f64, f64) {
        (-self.corner_end, self.corner_end)
    }

    /// Upper arc `zc + sqrt(R² − (u − uc)²)` in the half-profile coordinate u = |y|.
    #[inline]
    fn arc(u: f64, centre: (f64, f64), radius: f64) -> (f64, f64, f64) {
        let d = u - centre.0;
        let w = (radius * radius - d * d).max(1e-18);
        let root = w.sqrt();
        (centre.1 + root, -d / root, -radius * radius / (w * root))
    }

    /// The arc (centre, radius) under the half-profile coordinate u = |y|, `None` on the 1:20
    /// flank beyond the R13 end.
    #[inline]
    fn arc_at(&self, u: f64) -> Option<((f64, f64), f64)> {
        if u <= self.crown_end {
            Some(((0.0, -self.crown_radius), self.crown_radius))
        } else if u <= self.middle_end {
            Some((self.middle_centre, self.middle_radius))
        } else if u <= self.corner_end {
            Some((self.corner_centre, self.corner_radius))
        } else {
            None
        }
    }

    #[inline]
    fn eval_half(&self, u: f64) -> (f64, f64, f64) {
        match self.arc_at(u) {
            Some((centre, radius)) => Self::arc(u, centre, radius),
            None => {
                // 1:20 flank: tangent line of the R13 end
                let (z, dz, _) = Self::arc(self.corner_end, self.corner_centre, self.corner_radius);
                (z + dz * (u - self.corner_end), dz, 0.0)
            }
        }
    }

    /// Only the height of [`Self::eval`] (the same operations, so the same bits): the gap
    /// samples of the contact search need no slope.
    #[inline]
    pub fn height(&self, y: f64) -> f64 {
        let u = y.abs();
        match self.arc_at(u) {
            Some((centre, radius)) => {
                let d = u - centre.0;
                centre.1 + (radius * radius - d * d).max(1e-18).sqrt()
            }
            None => self.eval_half(u).0,
        }
    }

    /// Height, slope and second derivative at lateral coordinate `y` (m).
    #[inline]
    pub fn eval(&self, y: f64) -> ProfilePoint {
        let (z, dz, ddz) = self.eval_half(y.abs());
        let sign = if y < 0.0 { -1.0 } else { 1.0 };
        ProfilePoint {
            z,
            slope: sign * dz,
            second_derivative: ddz,
        }
    }
}
