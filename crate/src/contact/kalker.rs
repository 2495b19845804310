//! Kalker's linear creep coefficients C11, C22, C23 (Kalker 1990, table E.3, as given in the
//! reference data §3), interpolated over the semi-axis ratio and Poisson's ratio.
//!
//! Within each half of the table (a/b ≤ 1 and b/a ≤ 1) the coefficients are interpolated
//! linearly in g = min(a/b, b/a); between the three Poisson columns (ν = 0, 0.25, 0.5) a
//! quadratic through 1/C is used (the reference's "usual choice"). Outside g ∈ [0.1, 1] the end
//! row is used (clamped), so very elongated ellipses get the g = 0.1 values.

/// (g, [C11 ν=0, .25, .5], [C22 …], [C23 …]) for a/b = g ≤ 1 (the first half of table E.3).
// Kalker's C22 at g = 0.5 and 0.6 is printed as 3.14: a table value, not π.
#[allow(clippy::approx_constant)]
const A_OVER_B: [(f64, [f64; 3], [f64; 3], [f64; 3]); 10] = [
    (
        0.1,
        [2.51, 3.31, 4.85],
        [2.51, 2.52, 2.53],
        [0.334, 0.473, 0.731],
    ),
    (
        0.2,
        [2.59, 3.37, 4.81],
        [2.59, 2.63, 2.66],
        [0.483, 0.603, 0.809],
    ),
    (
        0.3,
        [2.68, 3.44, 4.80],
        [2.68, 2.75, 2.81],
        [0.607, 0.715, 0.889],
    ),
    (
        0.4,
        [2.78, 3.53, 4.82],
        [2.78, 2.88, 2.98],
        [0.720, 0.823, 0.977],
    ),
    (
        0.5,
        [2.88, 3.62, 4.83],
        [2.88, 3.01, 3.14],
        [0.827, 0.929, 1.07],
    ),
    (
        0.6,
        [2.98, 3.72, 4.91],
        [2.98, 3.14, 3.31],
        [0.930, 1.03, 1.18],
    ),
    (
        0.7,
        [3.09, 3.81, 4.97],
        [3.09, 3.28, 3.48],
        [1.03, 1.14, 1.29],
    ),
    (
        0.8,
        [3.19, 3.91, 5.05],
        [3.19, 3.41, 3.65],
        [1.13, 1.25, 1.40],
    ),
    (
        0.9,
        [3.29, 4.01, 5.12],
        [3.29, 3.54, 3.82],
        [1.23, 1.36, 1.51],
    ),
    (
        1.0,
        [3.40, 4.12, 5.20],
        [3.40, 3.67, 3.98],
        [1.33, 1.47, 1.63],
    ),
];

/// Same for b/a = g ≤ 1 (second half of table E.3), g increasing.
const B_OVER_A: [(f64, [f64; 3], [f64; 3], [f64; 3]); 10] = [
    (
        0.1,
        [10.7, 11.7, 12.9],
        [10.7, 12.8, 16.0],
        [12.2, 14.6, 18.0],
    ),
    (
        0.2,
        [6.96, 7.78, 8.82],
        [6.96, 8.14, 9.79],
        [5.72, 6.63, 7.89],
    ),
    (
        0.3,
        [5.57, 6.34, 7.34],
        [5.57, 6.40, 7.51],
        [3.79, 4.32, 5.01],
    ),
    (
        0.4,
        [4.84, 5.57, 6.57],
        [4.84, 5.48, 6.31],
        [2.88, 3.24, 3.70],
    ),
    (
        0.5,
        [4.37, 5.10, 6.11],
        [4.37, 4.90, 5.56],
        [2.35, 2.62, 2.96],
    ),
    (
        0.6,
        [4.06, 4.78, 5.80],
        [4.06, 4.50, 5.04],
        [2.01, 2.23, 2.50],
    ),
    (
        0.7,
        [3.82, 4.54, 5.58],
        [3.82, 4.21, 4.67],
        [1.76, 1.95, 2.18],
    ),
    (
        0.8,
        [3.65, 4.36, 5.42],
        [3.65, 3.99, 4.39],
        [1.58, 1.75, 1.94],
    ),
    (
        0.9,
        [3.51, 4.22, 5.30],
        [3.51, 3.81, 4.16],
        [1.44, 1.59, 1.77],
    ),
    (
        1.0,
        [3.40, 4.12, 5.20],
        [3.40, 3.67, 3.98],
        [1.33, 1.47, 1.63],
    ),
];

/// Kalker's coefficients for one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalkerCoefficients {
    pub c11: f64,
    pub c22: f64,
    pub c23: f64,
}

/// Quadratic through 1/C at ν = 0, 0.25, 0.5 (Lagrange form), evaluated at ν.
#[inline]
fn across_poisson(values: [f64; 3], poisson_ratio: f64) -> f64 {
    let (x0, x1, x2) = (0.0, 0.25, 0.5);
    let nu = poisson_ratio;
    let l0 = (nu - x1) * (nu - x2) / ((x0 - x1) * (x0 - x2));
    let l1 = (nu - x0) * (nu - x2) / ((x1 - x0) * (x1 - x2));
    let l2 = (nu - x0) * (nu - x1) / ((x2 - x0) * (x2 - x1));
    1.0 / (l0 / values[0] + l1 / values[1] + l2 / values[2])
}

/// The table collapsed onto one Poisson's ratio (the quadratic through 1/C done once), for
/// repeated look-ups in the contact evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalkerTable {
    a_over_b: [KalkerCoefficients; 10],
    b_over_a: [KalkerCoefficients; 10],
}

impl KalkerTable {
    pub fn for_poisson(poisson_ratio: f64) -> KalkerTable {
        let collapse = |table: &[(f64, [f64; 3], [f64; 3], [f64; 3]); 10]| {
            let mut out = [KalkerCoefficients {
                c11: 0.0,
                c22: 0.0,
                c23: 0.0,
            }; 10];
            for (row, target) in table.iter().zip(out.iter_mut()) {
                *target = KalkerCoefficients {
                    c11: across_poisson(row.1, poisson_ratio),
                    c22: across_poisson(row.2, poisson_ratio),
                    c23: across_poisson(row.3, poisson_ratio),
                };
            }
            out
        };
        KalkerTable {
            a_over_b: collapse(&A_OVER_B),
            b_over_a: collapse(&B_OVER_A),
        }
    }

    /// Coefficients for semi-axes `a` (rolling direction) and `b` (lateral).
    #[inline]
    pub fn coefficients(&self, a: f64, b: f64) -> KalkerCoefficients {
        let (table, g) = if a <= b {
            (&self.a_over_b, a / b)
        } else {
            (&self.b_over_a, b / a)
        };
        let g = if g.is_finite() {
            g.clamp(0.1, 1.0)
        } else {
            1.0
        };
        let position = (g - 0.1) / 0.1;
        let index = (position.floor() as usize).min(8);
        let t = position - index as f64;
        let (lower, upper) = (&table[index], &table[index + 1]);
        KalkerCoefficients {
            c11: lower.c11 + t * (upper.c11 - lower.c11),
            c22: lower.c22 + t * (upper.c22 - lower.c22),
            c23: lower.c23 + t * (upper.c23 - lower.c23),
        }
    }
}

/// Coefficients for semi-axes `a` (rolling direction) and `b` (lateral) and Poisson's ratio.
pub fn kalker_coefficients(a: f64, b: f64, poisson_ratio: f64) -> KalkerCoefficients {
    KalkerTable::for_poisson(poisson_ratio).coefficients(a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table nodes are reproduced exactly (Kalker 1990 table E.3 via reference §3).
    #[test]
    fn table_nodes_are_reproduced() {
        let c = kalker_coefficients(0.5, 1.0, 0.25);
        assert!(
            (c.c11 - 3.62).abs() < 1e-12
                && (c.c22 - 3.01).abs() < 1e-12
                && (c.c23 - 0.929).abs() < 1e-12,
            "{c:?}"
        );
        let c = kalker_coefficients(1.0, 0.3, 0.5);
        assert!(
            (c.c11 - 7.34).abs() < 1e-12
                && (c.c22 - 7.51).abs() < 1e-12
                && (c.c23 - 5.01).abs() < 1e-12,
            "{c:?}"
        );
        let c = kalker_coefficients(1.0, 1.0, 0.0);
        assert!((c.c11 - 3.40).abs() < 1e-12, "{c:?}");
    }

    /// Between nodes the values lie between the neighbours (monotone table).
    #[test]
    fn interpolation_is_bracketed() {
        let c = kalker_coefficients(0.55, 1.0, 0.28);
        let lo = kalker_coefficients(0.5, 1.0, 0.28);
        let hi = kalker_coefficients(0.6, 1.0, 0.28);
        assert!(c.c11 > lo.c11 && c.c11 < hi.c11, "{lo:?} {c:?} {hi:?}");
        let steel = kalker_coefficients(1.0, 1.0, 0.28);
        assert!(steel.c11 > 4.12 && steel.c11 < 5.20, "{steel:?}");
    }
}
