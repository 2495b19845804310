//! Polach's creep-force model with spin (Polach, "A fast wheel–rail forces calculation computer
//! code", Vehicle System Dynamics Suppl. 33, 1999, and Polach 2000; the paper's reference \[29\]),
//! in the form of reference data §5, with Kalker's coefficients of [`super::kalker`].
//!
//! Sign convention (Kalker's): creepages are the velocity of the wheel surface relative to the
//! rail at the contact, divided by the rolling speed; spin is the relative angular velocity
//! about the contact normal (pointing from the rail into the wheel) divided by the rolling speed.
//! The returned forces act **on the wheel** and oppose the slip: in the small-creepage limit
//! `Fx = −G a b C11 ξ`, `Fy = −G a b C22 η − G (ab)^1.5 C23 φ`.
//!
//! The spin moment is not part of Polach's method; it is returned as Kalker's linear coupling
//! term `Mz = G (ab)^1.5 C23 η` (C32 = −C23), reduced by the same saturation ratio F/F_linear as
//! the creep force. Kalker's C33 spin–spin term is not included (its table is not in the
//! reference data); the moment is three orders of magnitude below the force-times-semi-axis
//! scale and does not enter the paper's results.

use super::kalker::KalkerCoefficients;
use core::f64::consts::PI;

/// Tangential contact forces on the wheel in the contact frame (N, N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct CreepForces {
    pub longitudinal: f64,
    pub lateral: f64,
    pub spin_moment: f64,
}

/// Inputs of one creep-force evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepInput {
    pub normal_force: f64,
    /// Semi-axes (m): `a` along the rolling direction, `b` lateral.
    pub a: f64,
    pub b: f64,
    /// Longitudinal and lateral creepage ξ, η (–) and spin φ (1/m).
    pub longitudinal_creepage: f64,
    pub lateral_creepage: f64,
    pub spin_creepage: f64,
    pub friction: f64,
    pub shear_modulus: f64,
}

/// Polach creep forces (reference §5).
pub fn polach_forces(input: &CreepInput, coefficients: &KalkerCoefficients) -> CreepForces {
    let q = input.normal_force;
    let mu = input.friction;
    if !(q > 0.0) || !(mu > 0.0) {
        return CreepForces::default();
    }
    let (a, b, g) = (input.a, input.b, input.shear_modulus);
    let (sx, sy, phi) = (
        input.longitudinal_creepage,
        input.lateral_creepage,
        input.spin_creepage,
    );
    let s = (sx * sx + sy * sy).sqrt();
    let corrected = sy + phi * a;
    let syc = if corrected.abs() > sy.abs() {
        corrected
    } else {
        sy
    };
    let sc = (sx * sx + syc * syc).sqrt();
    if sc == 0.0 {
        return CreepForces::default();
    }
    let c = if s > 0.0 {
        ((coefficients.c11 * sx / s).powi(2) + (coefficients.c22 * sy / s).powi(2)).sqrt()
    } else {
        coefficients.c22
    };
    let epsilon = PI / 4.0 * g * a * b * c * sc / (q * mu);
    let force = 2.0 * q * mu / PI * (epsilon / (1.0 + epsilon * epsilon) + libm::atan(epsilon));
    let linear = g * a * b * c * sc;
    let saturation = if linear > 0.0 { force / linear } else { 1.0 };

    let spin_force = if phi != 0.0 {
        let km = 1.0 + 6.3 * (1.0 - libm::exp(-a / b));
        let em = 8.0 * b * (a * b).sqrt() * g * coefficients.c23 * syc.abs() / (3.0 * km * q * mu);
        let d = (em * em - 1.0) / (em * em + 1.0);
        let bracket = em * (-d * d * d / 3.0 + d * d / 2.0 - 1.0 / 6.0) + {
            let w = (1.0 - d * d).max(0.0);
            w * w.sqrt()
        } / 3.0;
        9.0 / 16.0 * a * mu * km * bracket * q * phi / sc
    } else {
        0.0
    };
    CreepForces {
        longitudinal: -force * sx / sc,
        lateral: -force * sy / sc - spin_force,
        spin_moment: g * (a * b) * (a * b).sqrt() * coefficients.c23 * sy * saturation,
    }
}

/// Kalker's linear theory (Kalker 1990; reference §3): `Fx = −G a b C11 ξ`,
/// `Fy = −G a b C22 η − G (ab)^1.5 C23 φ`, `Mz = G (ab)^1.5 C23 η` (C32 = −C23; the C33 spin
/// term is not in the reference table). No saturation.
pub fn kalker_linear_forces(input: &CreepInput, coefficients: &KalkerCoefficients) -> CreepForces {
    if !(input.normal_force > 0.0) {
        return CreepForces::default();
    }
    let ab = input.a * input.b;
    let g = input.shear_modulus;
    CreepForces {
        longitudinal: -g * ab * coefficients.c11 * input.longitudinal_creepage,
        lateral: -g * ab * coefficients.c22 * input.lateral_creepage
            - g * ab * ab.sqrt() * coefficients.c23 * input.spin_creepage,
        spin_moment: g * ab * ab.sqrt() * coefficients.c23 * input.lateral_creepage,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::kalker::kalker_coefficients;

    const G: f64 = 8.0e10; // reference §3, steel
    const NU: f64 = 0.28;

    fn contact(sx: f64, sy: f64, phi: f64) -> (CreepInput, KalkerCoefficients) {
        // a typical tread contact: Q = 36.8 kN, a = 6 mm, b = 4.5 mm
        let input = CreepInput {
            normal_force: 36.8e3,
            a: 6.0e-3,
            b: 4.5e-3,
            longitudinal_creepage: sx,
            lateral_creepage: sy,
            spin_creepage: phi,
            friction: 0.3,
            shear_modulus: G,
        };
        (input, kalker_coefficients(6.0e-3, 4.5e-3, NU))
    }

    /// Small creepage: Kalker's linear theory (reference §3) within 1 %.
    #[test]
    fn small_creepage_equals_kalker_linear_theory() {
        // pure spin against the linear-theory function too
        let (input, c) = contact(0.0, 0.0, 2e-3);
        let (polach, linear) = (polach_forces(&input, &c), kalker_linear_forces(&input, &c));
        assert!(
            (polach.lateral / linear.lateral - 1.0).abs() < 0.01,
            "Fy Polach {} linear {}",
            polach.lateral,
            linear.lateral
        );
        let ab = 6.0e-3 * 4.5e-3;
        let (input, c) = contact(1e-5, 0.0, 0.0);
        let f = polach_forces(&input, &c);
        let kalker = -G * ab * c.c11 * 1e-5;
        assert!(
            (f.longitudinal / kalker - 1.0).abs() < 0.01,
            "Fx {} Kalker {kalker}",
            f.longitudinal
        );
        let (input, c) = contact(0.0, -2e-5, 0.0);
        let f = polach_forces(&input, &c);
        let kalker = G * ab * c.c22 * 2e-5;
        assert!(
            (f.lateral / kalker - 1.0).abs() < 0.01,
            "Fy {} Kalker {kalker}",
            f.lateral
        );
        let (input, c) = contact(0.0, 0.0, 1e-3);
        let f = polach_forces(&input, &c);
        let kalker = -G * ab * ab.sqrt() * c.c23 * 1e-3;
        assert!(
            (f.lateral / kalker - 1.0).abs() < 0.01,
            "Fy from spin {} Kalker {kalker}",
            f.lateral
        );
    }

    /// Large creepage saturates at μQ (Coulomb), reference §5.
    #[test]
    fn large_creepage_saturates_at_friction_limit() {
        let (input, c) = contact(0.03, -0.04, 0.0);
        let f = polach_forces(&input, &c);
        let total = f.longitudinal.hypot(f.lateral);
        let limit = 0.3 * 36.8e3;
        assert!(
            (total / limit - 1.0).abs() < 0.01 && total <= limit * (1.0 + 1e-12),
            "|F| {total} μQ {limit}"
        );
        // direction opposes the creepage
        assert!((f.lateral / f.longitudinal - (-0.04 / 0.03)).abs() < 1e-9 && f.longitudinal < 0.0);
    }

    /// Spin about the upward normal drives the wheel material to +y at the trailing edge, so
    /// the rail pushes the wheel to −y: Fy has the sign of −φ (Kalker's Fy = −C23 φ) and grows
    /// with |φ| until saturation.
    #[test]
    fn spin_gives_lateral_force_of_kalkers_sign() {
        let (input, c) = contact(0.0, 0.0, 0.5);
        let positive = polach_forces(&input, &c);
        let (input, c) = contact(0.0, 0.0, -0.5);
        let negative = polach_forces(&input, &c);
        assert!(
            positive.lateral < 0.0 && negative.lateral > 0.0,
            "Fy(+φ) {} Fy(−φ) {}",
            positive.lateral,
            negative.lateral
        );
        assert!((positive.lateral + negative.lateral).abs() < 1e-9 * positive.lateral.abs());
        // bounded by μQ at every spin; at full sliding pure spin the tractions circle the
        // patch centre and their resultant falls back towards zero (Polach 1999, Fig. 3)
        for phi in [0.1, 1.0, 5.0, 20.0, 100.0] {
            let (input, c) = contact(0.0, 0.0, phi);
            let f = polach_forces(&input, &c);
            assert!(
                f.lateral < 0.0 && f.lateral.abs() <= 0.3 * 36.8e3,
                "φ {phi}: Fy {}",
                f.lateral
            );
        }
    }
}
