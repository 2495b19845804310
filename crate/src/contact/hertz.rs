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
    /// Semi-axis in the rolling direction (a) and lateral (b) per unit load^(1/3): a = a1 N^(1/3).
    pub semi_axis_longitudinal_per_load: f64,
    pub semi_axis_lateral_per_load: f64,
}

impl HertzShape {
    /// Semi-axes (a along rolling, b lateral), m, for a normal load N ≥ 0.
    #[inline]
    pub fn semi_axes(&self, normal_force: f64) -> (f64, f64) {
        let scale = libm::cbrt(normal_force.max(0.0));
        (
            self.semi_axis_longitudinal_per_load * scale,
            self.semi_axis_lateral_per_load * scale,
        )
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
/// both > 0 (1/m), and the combined modulus `e_star` (Pa).
pub fn hertz_shape(a_curv: f64, b_curv: f64, e_star: f64) -> HertzShape {
    hertz_shape_from(a_curv, b_curv, e_star, None)
}

/// What the previous solve of a contact leaves for the next one: the curvature ratio B/A (≥ 1),
/// the axis ratio u = k' that solved it and dR/du there (a first-order predictor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzMemory {
    pub curvature_ratio: f64,
    pub axis_ratio: f64,
    pub derivative: f64,
}

/// dR/du from K, E at u: [(K/u − 2E/u³)(K − E) + (E/u² − K) E/u] / (K − E)².
#[inline]
fn ratio_derivative(u: f64, k: f64, ek: f64) -> f64 {
    let d = k - ek;
    ((k / u - 2.0 * ek / (u * u * u)) * d + (ek / (u * u) - k) * ek / u) / (d * d)
}

/// Newton step from `u` with K, E known there: returns the corrected (u, K, E) when the step is
/// below 1e-5 u — K and E carried to the new point by their exact derivatives
/// dK/du = (uK − E/u)/e², dE/du = u(K − E)/e², so that all three are accurate to O(step²)
/// ≈ 1e-10 — or `None` when a further evaluation is needed.
#[inline]
fn final_step(u: f64, k: f64, ek: f64, step: f64) -> Option<(f64, f64, f64)> {
    if step.abs() >= 1e-5 * u {
        return None;
    }
    let e2 = 1.0 - u * u;
    let dk = (u * k - ek / u) / e2;
    let de = u * (k - ek) / e2;
    Some((u + step, k + dk * step, ek + de * step))
}

/// Newton solve of R(u) = target from `u`; returns (u, K, E, dR/du).
fn solve_axis_ratio(target: f64, mut u: f64) -> (f64, f64, f64, f64) {
    let mut result = (u, PI / 2.0, PI / 2.0, -1.5 * target / u);
    for _ in 0..40 {
        let (ratio, k, ek) = curvature_ratio(u);
        let derivative = ratio_derivative(u, k, ek);
        result = (u, k, ek, derivative);
        let step = -(ratio - target) / derivative;
        if !step.is_finite() {
            break;
        }
        if let Some((u1, k1, ek1)) = final_step(u, k, ek, step) {
            return (u1, k1, ek1, derivative);
        }
        u = (u + step).clamp(0.25 * u, 0.5 * (1.0 + u));
    }
    result
}

/// As [`hertz_shape`], warm-started from a previous axis ratio k' = short/long in (0, 1].
///
/// The axis ratio u = k' solves the exact ratio equation B/A = R(u) with
/// R = [E(e)/u² − K(e)] / [K(e) − E(e)], e² = 1 − u², by Newton's method with the analytic
/// derivative (from dK/de and dE/de) of `ratio_derivative`, started from the guess or from
/// Johnson's approximation u ≈ (A/B)^(2/3), until the step is below 1e-5 u (then quadratic
/// convergence and the Taylor update of K and E leave errors ~1e-10).
pub fn hertz_shape_from(a_curv: f64, b_curv: f64, e_star: f64, guess: Option<f64>) -> HertzShape {
    let memory = guess.map(|g| HertzMemory {
        curvature_ratio: 1.0 / (g * g.sqrt()),
        axis_ratio: g,
        derivative: f64::INFINITY,
    });
    hertz_shape_predicted(a_curv, b_curv, e_star, memory.as_ref()).0
}

/// As [`hertz_shape`], predicted from the previous solve of the same contact: Newton's method
/// starts from the first-order prediction u + ΔR / (dR/du), which during a simulation is close
/// enough for one evaluation of K and E and the final step of `final_step`.
pub fn hertz_shape_predicted(
    a_curv: f64,
    b_curv: f64,
    e_star: f64,
    previous: Option<&HertzMemory>,
) -> (HertzShape, HertzMemory) {
    let (small, large) = if a_curv <= b_curv {
        (a_curv, b_curv)
    } else {
        (b_curv, a_curv)
    };
    let target = large / small;
    let (axis_ratio, k, ek, derivative) = if target < 1.0 + 1e-9 {
        (1.0, PI / 2.0, PI / 2.0, f64::NEG_INFINITY)
    } else {
        let predicted = previous.and_then(|memory| {
            let u = memory.axis_ratio + (target - memory.curvature_ratio) / memory.derivative;
            // keep a prediction that Johnson's relation R ≈ u^(−3/2) puts within 30 % of the target
            (u > 0.0 && u < 1.0 && ((1.0 / (u * u.sqrt())) / target - 1.0).abs() < 0.3).then_some(u)
        });
        match predicted {
            Some(u) => solve_axis_ratio(target, u),
            None => solve_axis_ratio(target, libm::pow(target, -2.0 / 3.0)),
        }
    };
    let memory = HertzMemory {
        curvature_ratio: target,
        axis_ratio,
        derivative,
    };
    let m = if axis_ratio >= 1.0 {
        1.0
    } else {
        libm::cbrt(2.0 * ek / (PI * axis_ratio * axis_ratio))
    };
    let n = m * axis_ratio;
    let c0 = libm::cbrt(3.0 / (4.0 * e_star * (a_curv + b_curv)));
    let long = m * c0; // semi-major axis, along the smaller curvature
    let short = n * c0;
    let approach_per_load = 3.0 * k / (2.0 * PI * e_star * long);
    let stiffness = 1.0 / (approach_per_load * approach_per_load.sqrt());
    let (along_rolling, lateral) = if a_curv <= b_curv {
        (long, short)
    } else {
        (short, long)
    };
    (
        HertzShape {
            stiffness,
            semi_axis_longitudinal_per_load: along_rolling,
            semi_axis_lateral_per_load: lateral,
        },
        memory,
    )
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
            let m = shape.semi_axis_longitudinal_per_load / c0;
            let n = shape.semi_axis_lateral_per_load / c0;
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
                .semi_axis_longitudinal_per_load
                .min(shape.semi_axis_lateral_per_load)
                / shape
                    .semi_axis_longitudinal_per_load
                    .max(shape.semi_axis_lateral_per_load);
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

    /// The warm start converges to the same ellipse from any previous axis ratio.
    #[test]
    fn warm_started_shape_is_independent_of_the_guess() {
        for ratio in [1.001, 1.5, 3.0, 10.0, 60.0, 400.0] {
            let cold = hertz_shape(1.0, ratio, 1e11);
            for guess in [0.02, 0.3, 0.7, 0.999] {
                let warm = hertz_shape_from(1.0, ratio, 1e11, Some(guess));
                assert!(
                    (warm.stiffness / cold.stiffness - 1.0).abs() < 1e-10,
                    "B/A {ratio}, guess {guess}: {} vs {}",
                    warm.stiffness,
                    cold.stiffness
                );
                assert!(
                    (warm.semi_axis_lateral_per_load / cold.semi_axis_lateral_per_load - 1.0).abs()
                        < 1e-10
                );
            }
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
