//! Hertz elliptic contact (reference data §4; Johnson, *Contact Mechanics*, 1985, §4.2) and
//! the Lankarani–Nikravesh hysteresis damping of the paper's eq. (4).
//!
//! From the relative curvatures A (rolling direction) and B (lateral) the ellipse
//! eccentricity e is found from B/A = [E(e)/(1−e²) − K(e)] / [K(e) − E(e)] (or the inverse
//! when A > B), with K and E the complete elliptic integrals of the first and second kind
//! (arithmetic–geometric mean, exact to rounding). Then, for a normal load N,
//! `a_long = m c0`, `a_short = n c0`, `c0 = [3 N / (4 E* (A + B))]^(1/3)`,
//! `m = [2 E(e) / (π (1 − e²))]^(1/3)`, `n = m sqrt(1 − e²)`, and the approach
//! `δ = 3 N K(e) / (2 π E* a_long)`, so that `N = K_H δ^1.5`.
//! `E* = 1 / ((1 − ν₁²)/E₁ + (1 − ν₂²)/E₂)` = `E / (2 (1 − ν²))` for wheel and rail of one steel.
//!
//! m, n and K(e)/m depend on the curvature ratio alone. [`hertz_shape`] solves the ratio
//! equation exactly (Newton on the axis ratio, AGM at every iterate); the contact evaluates
//! [`hertz_shape_tabulated`], which interpolates the three factors in a cubic Hermite table
//! of the exact values and slopes ([`HertzTable`], 64 nodes per octave of B/A up to 2¹²):
//! within 7e-10 of the exact shape and smooth in the curvatures. K_H needs only a square root
//! of the curvature sum and the semi-axes one cube root of the load.

use core::f64::consts::PI;

/// Complete elliptic integrals K(k) and E(k) of modulus k (0 ≤ k < 1) by the AGM.
pub fn complete_elliptic_integrals(k: f64) -> (f64, f64) {
    let mut a = 1.0;
    let mut b = (1.0 - k * k).max(0.0).sqrt();
    let mut c = k;
    let mut sum = 0.5 * c * c; // Σ 2^(n−1) c_n², starting with n = 0
    let mut power = 0.5;
    for _ in 0..40 {
        if c.abs() < 1e-16 {
            break;
        }
        let a_next = 0.5 * (a + b);
        let b_next = (a * b).sqrt();
        c = 0.5 * (a - b);
        a = a_next;
        b = b_next;
        power *= 2.0;
        sum += power * c * c;
    }
    let complete_first = PI / (2.0 * a);
    (complete_first, complete_first * (1.0 - sum))
}

/// Shape of a Hertz contact, independent of the load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzShape {
    /// Stiffness K_H of `N = K_H δ^1.5` (N/m^1.5).
    pub stiffness: f64,
    /// m or n of the semi-axis in the rolling direction (a) and the lateral one (b).
    factor_longitudinal: f64,
    factor_lateral: f64,
    /// 3 / (4 E* (A + B)) (1/N): a = factor · (N · load_scale)^(1/3).
    load_scale: f64,
}

impl HertzShape {
    /// Semi-axes (a along rolling, b lateral), m, for a normal load N ≥ 0 (one cube root).
    #[inline]
    pub fn semi_axes(&self, normal_force: f64) -> (f64, f64) {
        let c = libm::cbrt(normal_force.max(0.0) * self.load_scale);
        (self.factor_longitudinal * c, self.factor_lateral * c)
    }

    /// Semi-axis in the rolling direction per unit load^(1/3) (m/N^(1/3)).
    pub fn semi_axis_longitudinal_per_load(&self) -> f64 {
        self.factor_longitudinal * libm::cbrt(self.load_scale)
    }

    /// Lateral semi-axis per unit load^(1/3) (m/N^(1/3)).
    pub fn semi_axis_lateral_per_load(&self) -> f64 {
        self.factor_lateral * libm::cbrt(self.load_scale)
    }
}

/// B/A as a function of the axis ratio k' = b/a ≤ 1 (e² = 1 − k'²), with K(e) and E(e).
#[inline]
fn curvature_ratio(axis_ratio: f64) -> (f64, f64, f64) {
    let e = (1.0 - axis_ratio * axis_ratio).max(0.0).sqrt();
    let (k, ek) = complete_elliptic_integrals(e);
    ((ek / (axis_ratio * axis_ratio) - k) / (k - ek), k, ek)
}

/// Hertz shape for relative curvatures `a_curv` (rolling direction) and `b_curv` (lateral),
/// both > 0 (1/m), and the combined modulus `e_star` (Pa), from the exact solve of the ratio
/// equation ([`exact_shape_functions`]).
pub fn hertz_shape(a_curv: f64, b_curv: f64, e_star: f64) -> HertzShape {
    let ratio = a_curv.max(b_curv) / a_curv.min(b_curv);
    shape_from_functions(a_curv, b_curv, e_star, &exact_shape_functions(ratio))
}

/// As [`hertz_shape`], with the load-independent factors m, n and K/m interpolated in a
/// table of the exact ones ([`HertzTable`]): what the contact evaluates at every right-hand
/// side. Beyond the table (a curvature ratio above 2¹²) the exact solve is used.
pub fn hertz_shape_tabulated(a_curv: f64, b_curv: f64, e_star: f64) -> HertzShape {
    let ratio = a_curv.max(b_curv) / a_curv.min(b_curv);
    let functions = match HertzTable::shared().at(ratio) {
        Some(functions) => functions,
        None => exact_shape_functions(ratio),
    };
    shape_from_functions(a_curv, b_curv, e_star, &functions)
}

/// The dimensionless factors of a Hertz ellipse as functions of the curvature ratio
/// R = larger / smaller relative curvature ≥ 1 (Johnson §4.2): the semi-axes are `m c0`
/// (along the smaller curvature) and `n c0`, and K(e)/m gives the approach
/// δ = 3 N K(e) / (2 π E* m c0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeFunctions {
    pub m: f64,
    pub n: f64,
    pub k_over_m: f64,
}

/// The shape from its factors: with c0 = [3 / (4 E* (A + B))]^(1/3) per unit load^(1/3) the
/// semi-axes are m c0 N^(1/3) and n c0 N^(1/3), and the approach per load^(2/3) is
/// 3 (K/m) / (2 π E* c0), so K_H = (2 π E* / (3 K/m))^(3/2) · [3 / (4 E* (A + B))]^(1/2) — a
/// square root, no cube root.
fn shape_from_functions(a_curv: f64, b_curv: f64, e_star: f64, functions: &ShapeFunctions) -> HertzShape {
    let load_scale = 3.0 / (4.0 * e_star * (a_curv + b_curv));
    let t = 2.0 * PI * e_star / (3.0 * functions.k_over_m);
    let stiffness = t * t.sqrt() * load_scale.sqrt();
    // m along the smaller curvature
    let (factor_longitudinal, factor_lateral) = if a_curv <= b_curv { (functions.m, functions.n) } else { (functions.n, functions.m) };
    HertzShape { stiffness, factor_longitudinal, factor_lateral, load_scale }
}

/// dR/du from K, E at u: [(K/u − 2E/u³)(K − E) + (E/u² − K) E/u] / (K − E)².
#[inline]
fn ratio_derivative(u: f64, k: f64, ek: f64) -> f64 {
    let d = k - ek;
    ((k / u - 2.0 * ek / (u * u * u)) * d + (ek / (u * u) - k) * ek / u) / (d * d)
}

/// The exact axis ratio u = k' for curvature ratio `ratio` ≥ 1 and K(e), E(e) there: Newton's
/// method on R(u) = ratio with the analytic dR/du, from Johnson's approximation
/// u ≈ R^(−2/3), K and E by the AGM at every iterate, until the step is below 1e-14 u.
fn exact_axis_ratio(ratio: f64) -> (f64, f64, f64) {
    if !(ratio > 1.0 + 1e-12) {
        return (1.0, PI / 2.0, PI / 2.0);
    }
    let mut u = libm::pow(ratio, -2.0 / 3.0).min(1.0 - 1e-12);
    for _ in 0..60 {
        let (value, k, ek) = curvature_ratio(u);
        let step = -(value - ratio) / ratio_derivative(u, k, ek);
        if !step.is_finite() {
            break;
        }
        u = (u + step).clamp(0.25 * u, 0.5 * (1.0 + u));
        if step.abs() < 1e-14 * u {
            break;
        }
    }
    let (_, k, ek) = curvature_ratio(u);
    (u, k, ek)
}

/// m, n and K/m at curvature ratio `ratio` ≥ 1 from the exact axis ratio u:
/// m = [2 E(e) / (π u²)]^(1/3), n = m u.
pub fn exact_shape_functions(ratio: f64) -> ShapeFunctions {
    let (u, k, ek) = exact_axis_ratio(ratio);
    functions_at(u, k, ek)
}

/// m, n and K/m at the axis ratio u with K(e), E(e) there.
fn functions_at(u: f64, k: f64, ek: f64) -> ShapeFunctions {
    if u >= 1.0 {
        return ShapeFunctions { m: 1.0, n: 1.0, k_over_m: PI / 2.0 };
    }
    let m = libm::cbrt(2.0 * ek / (PI * u * u));
    ShapeFunctions { m, n: m * u, k_over_m: k / m }
}

/// d(m, n, K/m)/dR at the axis ratio u, with K, E and `functions` (from [`functions_at`])
/// there: from dK/du = (uK − E/u)/e², dE/du = u(K − E)/e² and dR/du ([`ratio_derivative`]).
/// At R = 1 (a circle) their limits, from the series K, E = π/2 (1 ± e²/4 + …) and
/// R = 1 + 3e²/4 + …: dm/dR = 1/3, dn/dR = −1/3, d(K/m)/dR = 0.
fn slopes_at(u: f64, k: f64, ek: f64, functions: &ShapeFunctions) -> ShapeFunctions {
    if u >= 1.0 {
        return ShapeFunctions { m: 1.0 / 3.0, n: -1.0 / 3.0, k_over_m: 0.0 };
    }
    let e2 = 1.0 - u * u;
    let dk = (u * k - ek / u) / e2;
    let de = u * (k - ek) / e2;
    let du_dr = 1.0 / ratio_derivative(u, k, ek);
    let m = functions.m;
    let dm = m / 3.0 * (de / ek - 2.0 / u);
    let dn = dm * u + m;
    let dkm = (dk - k / m * dm) / m;
    ShapeFunctions { m: dm * du_dr, n: dn * du_dr, k_over_m: dkm * du_dr }
}

/// Intervals per octave of the curvature ratio in [`HertzTable`].
const TABLE_INTERVALS_PER_OCTAVE: usize = 64;
/// Octaves of the curvature ratio in [`HertzTable`]: R from 1 to 2¹² (b/a down to about
/// 1/250; the contact keeps B ≥ A/20, and the R13 gauge corner against the wheel gives
/// B/A ≈ 35).
const TABLE_OCTAVES: usize = 12;

/// m, n and K/m of [`ShapeFunctions`] and their slopes at the nodes R = 2^k (1 + j/64),
/// k = 0..12, interpolated by cubic Hermite polynomials: continuous with a continuous slope
/// in R, so in the wheelset's pose, and within 1e-9 of the exact values (test
/// `tabulated_shape_matches_the_exact_solve`), where the exact solve needs the AGM at every
/// Newton iterate and a cube root. The node comes from the binary exponent and
/// mantissa of R: exact arithmetic, the same on every target.
#[derive(Debug, Clone)]
pub struct HertzTable {
    /// Per node: the values and their slopes d/dR.
    nodes: Vec<(ShapeFunctions, ShapeFunctions)>,
}

impl HertzTable {
    fn build() -> HertzTable {
        let count = TABLE_OCTAVES * TABLE_INTERVALS_PER_OCTAVE;
        let nodes = (0..=count)
            .map(|i| {
                let octave = i / TABLE_INTERVALS_PER_OCTAVE;
                let j = i % TABLE_INTERVALS_PER_OCTAVE;
                let ratio = (1u64 << octave) as f64 * (1.0 + j as f64 / TABLE_INTERVALS_PER_OCTAVE as f64);
                let (u, k, ek) = exact_axis_ratio(ratio);
                let functions = functions_at(u, k, ek);
                (functions, slopes_at(u, k, ek, &functions))
            })
            .collect();
        HertzTable { nodes }
    }

    /// The table, built on first use (769 exact solves, about a millisecond).
    pub fn shared() -> &'static HertzTable {
        static TABLE: std::sync::OnceLock<HertzTable> = std::sync::OnceLock::new();
        TABLE.get_or_init(HertzTable::build)
    }

    /// Interpolated factors at curvature ratio `ratio`; `None` outside [1, 2¹²) or for NaN.
    pub fn at(&self, ratio: f64) -> Option<ShapeFunctions> {
        if !(ratio >= 1.0 && ratio < (1u64 << TABLE_OCTAVES) as f64) {
            return None;
        }
        // R = 2^octave (1 + fraction), fraction in [0, 1)
        let bits = ratio.to_bits();
        let octave = (((bits >> 52) & 0x7ff) as usize).checked_sub(1023)?;
        let fraction = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000) - 1.0;
        let scaled = fraction * TABLE_INTERVALS_PER_OCTAVE as f64;
        let j = (scaled as usize).min(TABLE_INTERVALS_PER_OCTAVE - 1);
        let t = scaled - j as f64;
        let index = octave * TABLE_INTERVALS_PER_OCTAVE + j;
        let (left, left_slope) = self.nodes.get(index)?;
        let (right, right_slope) = self.nodes.get(index + 1)?;
        let width = (1u64 << octave) as f64 / TABLE_INTERVALS_PER_OCTAVE as f64;
        // cubic Hermite basis on [node, node + width]
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let blend = |a: f64, da: f64, b: f64, db: f64| h00 * a + h10 * width * da + h01 * b + h11 * width * db;
        Some(ShapeFunctions {
            m: blend(left.m, left_slope.m, right.m, right_slope.m),
            n: blend(left.n, left_slope.n, right.n, right_slope.n),
            k_over_m: blend(left.k_over_m, left_slope.k_over_m, right.k_over_m, right_slope.k_over_m),
        })
    }
}

/// Combined modulus E* for two bodies of the same material.
pub fn combined_modulus(youngs_modulus: f64, poisson_ratio: f64) -> f64 {
    youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio))
}

/// Normal force of eq. (4): `N = K δ^1.5 (1 + 3(1 − e²)/4 · δ̇/δ̇⁻)`, clamped at zero (the
/// surfaces cannot pull). `reference_rate` is δ̇⁻ (see the module doc of `contact`).
#[inline]
pub fn normal_force(
    stiffness: f64,
    indentation: f64,
    indentation_rate: f64,
    restitution: f64,
    reference_rate: f64,
) -> f64 {
    if indentation <= 0.0 {
        return 0.0;
    }
    let elastic = stiffness * indentation * indentation.sqrt();
    let damping = 0.75 * (1.0 - restitution * restitution) * indentation_rate / reference_rate;
    (elastic * (1.0 + damping)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: f64 = 210e9;
    const NU: f64 = 0.3;

    /// Abramowitz & Stegun table 17.1: K(sin 45°) = 1.854074677, E(sin 45°) = 1.350643881.
    #[test]
    fn elliptic_integrals_match_abramowitz_stegun() {
        let (k, e) = complete_elliptic_integrals(core::f64::consts::FRAC_1_SQRT_2);
        assert!(
            (k - 1.854074677).abs() < 1e-9 && (e - 1.350643881).abs() < 1e-9,
            "K {k} E {e}"
        );
        let (k0, e0) = complete_elliptic_integrals(0.0);
        assert!((k0 - PI / 2.0).abs() < 1e-15 && (e0 - PI / 2.0).abs() < 1e-15);
    }

    /// Equal curvatures → circular contact a = b and N = (4/3) E* √R δ^1.5 (Johnson eq. 4.22
    /// with 1/R = A + B, reference §4).
    #[test]
    fn equal_radii_give_circular_contact_and_sphere_law() {
        let radius = 0.46; // wheel rolling radius equal to a rail crown radius
        let a_curv = 0.5 / radius;
        let shape = hertz_shape(a_curv, a_curv, combined_modulus(E, NU));
        let (a, b) = shape.semi_axes(50e3);
        assert!((a - b).abs() < 1e-12 * a, "a {a} b {b}");
        let effective_radius = 1.0 / (2.0 * a_curv);
        let expected = 4.0 / 3.0 * combined_modulus(E, NU) * effective_radius.sqrt();
        assert!(
            (shape.stiffness - expected).abs() < 1e-9 * expected,
            "K_H {} expected {expected}",
            shape.stiffness
        );
    }

    /// The m, n table of reference §4 (computed there from complete elliptic integrals).
    #[test]
    fn semi_axis_coefficients_match_reference_table() {
        for (theta_deg, m_ref, n_ref) in [
            (10.0, 6.611, 0.311),
            (30.0, 2.731, 0.493),
            (45.0, 1.926, 0.604),
            (70.0, 1.285, 0.800),
        ] {
            let cos_theta: f64 = libm::cos(theta_deg * PI / 180.0);
            // A + B = 2 → c0 = (3/(8 E*))^(1/3) for N = 1
            let a_curv = 1.0 - cos_theta; // A < B
            let b_curv = 1.0 + cos_theta;
            let e_star = 1e9;
            let shape = hertz_shape(a_curv, b_curv, e_star);
            let c0 = libm::cbrt(3.0 / (4.0 * e_star * 2.0));
            let m = shape.semi_axis_longitudinal_per_load() / c0;
            let n = shape.semi_axis_lateral_per_load() / c0;
            assert!(
                (m - m_ref).abs() < 1e-3 * m_ref.max(1.0) && (n - n_ref).abs() < 1.5e-3,
                "θ {theta_deg}: m {m} ({m_ref}), n {n} ({n_ref})"
            );
        }
    }

    /// Reference §4: tread r = 0.46 m on R300 crown K_H = 9.4e10 N/m^1.5 (δ = 66 µm at 50 kN);
    /// the same wheel on the R13 gauge corner 5.0–5.4e10 with δ about 95–100 µm at 50 kN (the
    /// upper end, 5.4e10, is r = 0.46 m itself on R13; a real flange contact at 60–70° sees the
    /// longer longitudinal radius r/cos γ and is stiffer, which the contact search accounts for).
    #[test]
    fn stiffness_matches_reference_cases() {
        let e_star = combined_modulus(E, NU);
        let tread = hertz_shape(0.5 / 0.46, 0.5 / 0.300, e_star);
        assert!(
            (tread.stiffness / 9.4e10 - 1.0).abs() < 0.01,
            "tread on R300: K_H {:.4e}, reference 9.4e10",
            tread.stiffness
        );
        let indentation = libm::pow(50e3 / tread.stiffness, 2.0 / 3.0);
        assert!(
            (indentation - 66e-6).abs() < 1e-6,
            "δ at 50 kN {indentation}, reference 66 µm"
        );
        let corner = hertz_shape(0.5 / 0.46, 0.5 / 0.013, e_star);
        assert!(
            (corner.stiffness / 5.4e10 - 1.0).abs() < 0.01,
            "r 0.46 m on R13: K_H {:.4e}, reference 5.4e10",
            corner.stiffness
        );
        let corner_indentation = libm::pow(50e3 / corner.stiffness, 2.0 / 3.0);
        assert!(
            corner_indentation > 95e-6 && corner_indentation < 100e-6,
            "δ on R13 at 50 kN {corner_indentation}"
        );
        let middle = hertz_shape(0.5 / 0.46, 0.5 / 0.080, e_star);
        assert!(
            (middle.stiffness / 7.2e10 - 1.0).abs() < 0.01,
            "tread on R80: K_H {:.4e}, reference 7.2e10",
            middle.stiffness
        );
    }

    /// The solved axis ratio satisfies the exact ratio equation: against a 200-step bisection.
    #[test]
    fn axis_ratio_solves_the_exact_equation() {
        for ratio in [1.01, 2.0, 7.5, 40.0, 900.0] {
            let shape = hertz_shape(1.0, ratio, 1e11);
            let u = shape
                .semi_axis_longitudinal_per_load()
                .min(shape.semi_axis_lateral_per_load())
                / shape
                    .semi_axis_longitudinal_per_load()
                    .max(shape.semi_axis_lateral_per_load());
            let (mut lo, mut hi) = (1e-9f64, 1.0 - 1e-15);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if curvature_ratio(mid).0 > ratio {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            let exact = 0.5 * (lo + hi);
            assert!(
                (u / exact - 1.0).abs() < 1e-9,
                "B/A {ratio}: u {u} exact {exact}"
            );
        }
    }

    /// The table's interpolation against the exact solve, on 20 000 log-spaced curvature
    /// ratios from 1 to 4000 and at the nodes' neighbourhood: stiffness and both semi-axes
    /// within 1e-9 (relative), so the tabulated ellipse is the exact one to far below the
    /// other model errors (the patch's curvature, the Kalker table).
    #[test]
    fn tabulated_shape_matches_the_exact_solve() {
        let mut worst: (f64, f64) = (0.0, 1.0);
        let mut ratios: Vec<f64> = (0..20_000).map(|i| libm::pow(4000.0, i as f64 / 19_999.0)).collect();
        ratios.extend([1.0, 1.0 + 1e-5, 1.5, 2.0 - 1e-12, 2.0, 2.0 + 1e-12, 1024.0, 4095.9]);
        for ratio in ratios {
            for (a, b) in [(1.0, ratio), (ratio, 1.0)] {
                let exact = hertz_shape(a, b, 1e11);
                let table = hertz_shape_tabulated(a, b, 1e11);
                for (x, y) in [
                    (table.stiffness, exact.stiffness),
                    (table.semi_axis_longitudinal_per_load(), exact.semi_axis_longitudinal_per_load()),
                    (table.semi_axis_lateral_per_load(), exact.semi_axis_lateral_per_load()),
                ] {
                    let error = (x / y - 1.0).abs();
                    if error > worst.0 {
                        worst = (error, ratio);
                    }
                }
            }
        }
        println!("largest relative error {:e} at B/A {}", worst.0, worst.1);
        assert!(worst.0 < 1e-9, "largest relative error {:e} at B/A {}", worst.0, worst.1);
    }

    /// Crossing the circle (A = B) the semi-axes and the stiffness are smooth: the slopes
    /// of a and K_H in B/A from either side of 1 agree (the swap of the long axis).
    #[test]
    fn tabulated_shape_is_smooth_through_the_circle() {
        let h = 1e-4;
        let shape = |ratio: f64| hertz_shape_tabulated(1.0, ratio, 1e11);
        for pick in [|s: &HertzShape| s.semi_axis_longitudinal_per_load(), |s: &HertzShape| s.stiffness] {
            let below = (pick(&shape(1.0)) - pick(&shape(1.0 - h))) / h;
            let above = (pick(&shape(1.0 + h)) - pick(&shape(1.0))) / h;
            assert!((below - above).abs() < 1e-3 * below.abs().max(above.abs()), "slopes {below} {above}");
        }
    }

    #[test]
    fn damping_follows_eq4_and_never_pulls() {
        let (k, d): (f64, f64) = (1e10, 1e-4);
        let elastic = k * d * d.sqrt();
        let loading = normal_force(k, d, 0.05, 0.5, 0.1);
        assert!(
            (loading - elastic * (1.0 + 0.75 * 0.75 * 0.5)).abs() < 1e-9 * elastic,
            "{loading}"
        );
        assert_eq!(normal_force(k, d, -10.0, 0.5, 0.1), 0.0);
        assert_eq!(normal_force(k, -1e-6, 0.0, 0.5, 0.1), 0.0);
    }
}
