//! Natural cubic spline through a profile's points: continuous height, slope and curvature
//! (C²), as issue 3 asks of imported profiles. Outside the knots the curve continues along its
//! end tangent.

use super::ProfilePoint;

/// Natural cubic interpolating spline `z(y)` on strictly increasing knots (m).
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    y: Vec<f64>,
    z: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// Builds the spline; `y` must be strictly increasing with at least 3 knots (checked by the
    /// importer, which reports errors with the profile name).
    pub(crate) fn new(y: Vec<f64>, z: Vec<f64>) -> CubicSpline {
        let n = y.len();
        let mut m = vec![0.0; n];
        if n >= 3 {
            // tridiagonal system for interior second derivatives (Thomas algorithm)
            let mut c_prime = vec![0.0; n];
            let mut d_prime = vec![0.0; n];
            for i in 1..n - 1 {
                let h0 = y[i] - y[i - 1];
                let h1 = y[i + 1] - y[i];
                let a = h0 / 6.0;
                let b = (h0 + h1) / 3.0;
                let c = h1 / 6.0;
                let d = (z[i + 1] - z[i]) / h1 - (z[i] - z[i - 1]) / h0;
                let denom = b - a * c_prime[i - 1];
                c_prime[i] = c / denom;
                d_prime[i] = (d - a * d_prime[i - 1]) / denom;
            }
            for i in (1..n - 1).rev() {
                m[i] = d_prime[i] - c_prime[i] * m[i + 1];
            }
        }
        CubicSpline { y, z, m }
    }

    pub fn range(&self) -> (f64, f64) {
        (self.y[0], self.y[self.y.len() - 1])
    }

    /// The knots (y, z) in m.
    pub fn knots(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.y.iter().copied().zip(self.z.iter().copied())
    }

    #[inline]
    fn eval_segment(&self, i: usize, t: f64) -> ProfilePoint {
        let h = self.y[i + 1] - self.y[i];
        let a = (self.y[i + 1] - t) / h;
        let b = (t - self.y[i]) / h;
        let z = a * self.z[i]
            + b * self.z[i + 1]
            + ((a * a * a - a) * self.m[i] + (b * b * b - b) * self.m[i + 1]) * h * h / 6.0;
        let slope = (self.z[i + 1] - self.z[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * self.m[i]
            + (3.0 * b * b - 1.0) / 6.0 * h * self.m[i + 1];
        let second_derivative = a * self.m[i] + b * self.m[i + 1];
        ProfilePoint { z, slope, second_derivative }
    }

    /// Height, slope and second derivative at `t` (m).
    pub fn eval(&self, t: f64) -> ProfilePoint {
        let n = self.y.len();
        let (lo, hi) = self.range();
        if t <= lo {
            let end = self.eval_segment(0, lo);
            return ProfilePoint { z: end.z + end.slope * (t - lo), slope: end.slope, second_derivative: 0.0 };
        }
        if t >= hi {
            let end = self.eval_segment(n - 2, hi);
            return ProfilePoint { z: end.z + end.slope * (t - hi), slope: end.slope, second_derivative: 0.0 };
        }
        // binary search for the segment
        let i = match self.y.binary_search_by(|probe| probe.total_cmp(&t)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i - 1,
        };
        self.eval_segment(i, t)
    }
}
