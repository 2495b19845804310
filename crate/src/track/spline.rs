//! Natural cubic interpolating spline (C², exact for cubics between knots away from the
//! ends), with O(1) lookup on a uniform grid and O(log n) on arbitrary knots. Used so that the
//! irregularities cost a constant few operations per evaluation, however many harmonics made
//! them.

// `!(a < b)` is meant throughout: it is also true when a value is NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// Value and first derivative at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplineValue {
    pub value: f64,
    pub slope: f64,
}

#[derive(Debug, Clone)]
pub struct CubicSpline {
    knots: Vec<f64>,
    values: Vec<f64>,
    /// Second derivatives at the knots.
    curvatures: Vec<f64>,
    /// Some((first knot, spacing)) when the knots are uniform.
    uniform: Option<(f64, f64)>,
}

impl CubicSpline {
    /// Interpolates `values` at strictly increasing `knots` (at least 2; the caller checks).
    pub fn new(knots: Vec<f64>, values: Vec<f64>) -> CubicSpline {
        let n = knots.len().min(values.len());
        let mut curvatures = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for the interior second derivatives (Thomas algorithm).
            let mut diagonal = vec![0.0; n];
            let mut rhs = vec![0.0; n];
            let mut upper = vec![0.0; n];
            for i in 1..n - 1 {
                let h0 = knots[i] - knots[i - 1];
                let h1 = knots[i + 1] - knots[i];
                let lower = h0 / 6.0;
                let mut d = (h0 + h1) / 3.0;
                let mut r = (values[i + 1] - values[i]) / h1 - (values[i] - values[i - 1]) / h0;
                if i > 1 {
                    let factor = lower / diagonal[i - 1];
                    d -= factor * upper[i - 1];
                    r -= factor * rhs[i - 1];
                }
                diagonal[i] = d;
                rhs[i] = r;
                upper[i] = h1 / 6.0;
            }
            for i in (1..n - 1).rev() {
                let next = if i + 1 < n - 1 {
                    curvatures[i + 1]
                } else {
                    0.0
                };
                curvatures[i] = (rhs[i] - upper[i] * next) / diagonal[i];
            }
        }
        CubicSpline {
            knots,
            values,
            curvatures,
            uniform: None,
        }
    }

    /// Interpolates samples spaced `step` apart from `start`.
    pub fn uniform(start: f64, step: f64, values: Vec<f64>) -> CubicSpline {
        let knots = (0..values.len()).map(|i| start + step * i as f64).collect();
        let mut spline = CubicSpline::new(knots, values);
        spline.uniform = Some((start, step));
        spline
    }

    /// Value and slope at x; outside the knots the end value is held (slope 0).
    pub fn at(&self, x: f64) -> SplineValue {
        let n = self.knots.len().min(self.values.len());
        if n == 0 {
            return SplineValue {
                value: 0.0,
                slope: 0.0,
            };
        }
        if n == 1 || !(x > self.knots[0]) {
            return SplineValue {
                value: self.values[0],
                slope: 0.0,
            };
        }
        if x >= self.knots[n - 1] {
            return SplineValue {
                value: self.values[n - 1],
                slope: 0.0,
            };
        }
        let i = match self.uniform {
            Some((start, step)) => (libm::floor((x - start) / step).max(0.0) as usize).min(n - 2),
            None => self
                .knots
                .partition_point(|&k| k <= x)
                .saturating_sub(1)
                .min(n - 2),
        };
        let (x0, x1) = (self.knots[i], self.knots[i + 1]);
        let h = x1 - x0;
        let a = (x1 - x) / h;
        let b = (x - x0) / h;
        let (m0, m1) = (self.curvatures[i], self.curvatures[i + 1]);
        let (y0, y1) = (self.values[i], self.values[i + 1]);
        let value = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let slope = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        SplineValue { value, slope }
    }
}

#[cfg(test)]
mod tests {
    use super::CubicSpline;

    /// A sampled sine with 16 points per wavelength is interpolated to O(h⁴):
    /// (2π/16)⁴/384 ≈ 6e-5 of its amplitude (standard cubic-spline error bound).
    #[test]
    fn interpolates_a_sine_to_fourth_order() {
        let wavelength = 3.0;
        let step = wavelength / 16.0;
        let omega = 2.0 * std::f64::consts::PI / wavelength;
        let values = (0..400)
            .map(|i| libm::sin(omega * step * i as f64))
            .collect();
        let spline = CubicSpline::uniform(0.0, step, values);
        let mut worst: f64 = 0.0;
        let mut worst_slope: f64 = 0.0;
        for j in 0..2000 {
            let x = 10.0 + j as f64 * 0.0273;
            let v = spline.at(x);
            worst = worst.max((v.value - libm::sin(omega * x)).abs());
            worst_slope = worst_slope.max((v.slope - omega * libm::cos(omega * x)).abs() / omega);
        }
        assert!(worst < 1e-4, "interpolation error {worst} exceeds 1e-4");
        assert!(
            worst_slope < 1e-3,
            "slope error {worst_slope} (relative) exceeds 1e-3"
        );
    }

    /// Non-uniform knots give the same interpolant as the uniform lookup for the same knots.
    #[test]
    fn uniform_lookup_matches_search() {
        let values: Vec<f64> = (0..50).map(|i| libm::cos(0.3 * i as f64)).collect();
        let uniform = CubicSpline::uniform(2.0, 0.5, values.clone());
        let searched = CubicSpline::new((0..50).map(|i| 2.0 + 0.5 * i as f64).collect(), values);
        for j in 0..500 {
            let x = 2.0 + j as f64 * 0.049;
            let (a, b) = (uniform.at(x).value, searched.at(x).value);
            assert!((a - b).abs() < 1e-14, "x = {x}: {a} vs {b}");
        }
    }
}
