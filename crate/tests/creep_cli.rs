#![cfg(not(target_arch = "wasm32"))]
//! `railopt creep` against Kalker's exact theory: the 18 cases of
//! `../shared/reference/creep-exact-theory.md` (CONTACT, E.A.H. Vollebregt's implementation
//! of Kalker's exact 3-D rolling contact theory; N = 36.8 kN, a = 5.72 mm, b = 2.51 mm,
//! E = 210 GPa, ν = 0.3, μ = 0.3), run through the command's JSON in one call, with the
//! tolerances of the creep-model task: forces within 7 % (translational creepage) or 16 % (spin)
//! of the exact value, Mz within 35 % where the exact |Mz| exceeds 2 N·m, and the exact sign of
//! Mz in every row. Bad input exits with code 2 and a message naming the flag.

use std::process::Command;

fn railopt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_railopt"))
}

/// One row of the exact-theory table: creepages ξ, η, φ (1/m); Fx/μN, Fy/μN; Mz (N·m, on the
/// wheel). The ξ rows carry no Mz in the reference (zero by symmetry): `None`.
struct Exact {
    creepages: [f64; 3],
    fx: f64,
    fy: f64,
    mz: Option<f64>,
    spin: bool,
}

// Copied from ../shared/reference/creep-exact-theory.md (CONTACT, grid 92 × 40).
const EXACT: [(f64, f64, f64, f64, f64, Option<f64>); 18] = [
    (1e-4, 0.0, 0.0, -0.0577, 0.0, None),
    (3e-4, 0.0, 0.0, -0.1668, 0.0, None),
    (1e-3, 0.0, 0.0, -0.4861, 0.0, None),
    (2e-3, 0.0, 0.0, -0.7898, 0.0, None),
    (5e-3, 0.0, 0.0, -1.0000, 0.0, None),
    (1e-2, 0.0, 0.0, -1.0000, 0.0, None),
    (0.0, 1e-4, 0.0, 0.0, -0.0560, Some(1.26)),
    (0.0, 3e-4, 0.0, 0.0, -0.1620, Some(3.37)),
    (0.0, 1e-3, 0.0, 0.0, -0.4730, Some(7.15)),
    (0.0, 2e-3, 0.0, 0.0, -0.7726, Some(6.38)),
    (0.0, 5e-3, 0.0, 0.0, -1.0000, Some(0.36)),
    (0.0, 1e-2, 0.0, 0.0, -1.0000, Some(0.17)),
    (0.0, 0.0, 0.1, 0.0, -0.1216, Some(-1.24)),
    (0.0, 0.0, 0.5, 0.0, -0.5802, Some(-5.68)),
    (0.0, 0.0, 1.0, 0.0, -0.7447, Some(-12.90)),
    (0.0, 0.0, 2.0, 0.0, -0.5504, Some(-19.72)),
    (1e-3, 1e-3, 0.0, -0.4487, -0.4337, Some(5.09)),
    (0.0, 1e-3, 1.0, 0.0, -0.8542, Some(-8.89)),
];

/// Floor of the force reference (in μN) for the relative tolerance, so that the components the
/// exact theory gives as 0 (printed +0.0000, i.e. |F| < 5e-5 μN) are held to 7 % (16 %) of
/// 0.01 μN ≈ 110 N · 0.07: the model gives them as exactly 0 by symmetry anyway.
const FORCE_FLOOR: f64 = 0.01;

fn exact_table() -> Vec<Exact> {
    EXACT
        .iter()
        .map(|&(xi, eta, phi, fx, fy, mz)| Exact {
            creepages: [xi, eta, phi],
            fx,
            fy,
            mz,
            spin: phi != 0.0,
        })
        .collect()
}

#[test]
fn creep_forces_against_kalkers_exact_theory() {
    let table = exact_table();
    let mut command = railopt();
    command.args([
        "creep",
        "--load",
        "36800",
        "--semi-axes",
        "5.72,2.51",
        "--friction",
        "0.3",
        "--youngs-modulus",
        "210e9",
        "--poisson-ratio",
        "0.3",
        "--json",
    ]);
    for row in &table {
        let [xi, eta, phi] = row.creepages;
        command.arg("--creepages").arg(format!("{xi},{eta},{phi}"));
    }
    let output = command.output().expect("runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let value: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    assert_eq!(value["model"], "polach");
    let c33 = value["kalker"]["c33"].as_f64().expect("C33");
    assert!((c33 / 0.787 - 1.0).abs() < 0.10, "C33 {c33}");
    let cases = value["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), table.len());

    let mut failures = Vec::new();
    println!(
        "{:<22} {:>8} {:>8} {:>7} | {:>8} {:>8} {:>7} | {:>8} {:>8} {:>7}",
        "creepage", "Fx/μN", "exact", "err", "Fy/μN", "exact", "err", "Mz N·m", "exact", "err"
    );
    for (row, case) in table.iter().zip(cases) {
        let fx = case["fx_over_mu_n"].as_f64().expect("Fx");
        let fy = case["fy_over_mu_n"].as_f64().expect("Fy");
        let mz = case["mz_nm"].as_f64().expect("Mz");
        let [xi, eta, phi] = row.creepages;
        let label = format!("ξ={xi} η={eta} φ={phi}");
        let tolerance = if row.spin { 0.16 } else { 0.07 };
        // signed: positive when the model's magnitude exceeds the exact one
        let relative = |model: f64, exact: f64| {
            (model - exact)
                / if exact.abs() >= FORCE_FLOOR {
                    exact
                } else {
                    FORCE_FLOOR
                }
        };
        let (ex, ey) = (relative(fx, row.fx), relative(fy, row.fy));
        for (name, error) in [("Fx", ex), ("Fy", ey)] {
            if error.abs() > tolerance {
                failures.push(format!("{label}: {name} off by {:.1} %", error * 100.0));
            }
        }
        let mz_column = match row.mz {
            Some(exact) => {
                if exact.abs() > 2.0 && ((mz - exact) / exact).abs() > 0.35 {
                    failures.push(format!("{label}: Mz {mz:.3} exact {exact}"));
                }
                if mz.signum() != exact.signum() || mz == 0.0 {
                    failures.push(format!("{label}: Mz {mz:.3} has not the sign of {exact}"));
                }
                format!("{mz:8.3} {exact:8.2} {:6.1}%", (mz - exact) / exact * 100.0)
            }
            None => {
                // pure ξ: the exact Mz is zero by symmetry (not tabulated); so is the model's
                if mz.abs() > 1e-9 {
                    failures.push(format!("{label}: Mz {mz} should vanish"));
                }
                format!("{mz:8.3} {:>8} {:>7}", "(0)", "")
            }
        };
        println!(
            "{label:<22} {fx:8.4} {:8.4} {:6.1}% | {fy:8.4} {:8.4} {:6.1}% | {mz_column}",
            row.fx,
            ex * 100.0,
            row.fy,
            ey * 100.0,
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The same contact from Hertz's solution: the curvatures that give a = 5.72 mm, b = 2.51 mm
/// at 36.8 kN are not round numbers, so only the ellipse's plausibility and the linear model's
/// C33 term are checked (pure spin: Mz = −G (ab)² C33 φ).
#[test]
fn creep_from_curvatures_with_the_linear_model() {
    let output = railopt()
        .args([
            "creep",
            "--load",
            "36800",
            "--curvatures",
            "1.1,5.0",
            "--creepages",
            "0,0,1",
            "--friction",
            "0.3",
            "--model",
            "kalker-linear",
            "--json",
        ])
        .output()
        .expect("runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let value: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    assert_eq!(value["semi_axes_source"], "hertz");
    let axes = value["semi_axes_mm"].as_array().expect("axes");
    let (a, b) = (axes[0].as_f64().unwrap(), axes[1].as_f64().unwrap());
    // the smaller curvature along x: the longer semi-axis there, both of a few mm
    assert!(a > b && b > 1.0 && a < 20.0, "a {a} b {b}");
    let g = value["shear_modulus_pa"].as_f64().unwrap();
    let c33 = value["kalker"]["c33"].as_f64().unwrap();
    let mz = value["cases"][0]["mz_nm"].as_f64().unwrap();
    let ab = a * b * 1e-6;
    let linear = -g * ab * ab * c33;
    assert!((mz / linear - 1.0).abs() < 1e-12, "Mz {mz} linear {linear}");
}

/// Exit code and stderr of `railopt creep` with the good arguments below, `flag` replaced by
/// `value` (or left out when `value` is empty).
fn creep_with(flag: &str, value: &str) -> (Option<i32>, String) {
    let good = [
        ("--load", "36800"),
        ("--semi-axes", "5.72,2.51"),
        ("--creepages", "0.001,0,0"),
        ("--friction", "0.3"),
    ];
    let mut args = vec!["creep".to_string()];
    for (name, default) in good {
        let given = if name == flag { value } else { default };
        if !given.is_empty() {
            args.push(format!("{name}={given}"));
        }
    }
    if !good.iter().any(|(name, _)| *name == flag) && !value.is_empty() {
        args.push(format!("{flag}={value}"));
    }
    let output = railopt().args(&args).output().expect("runs");
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn creep_refuses_bad_input() {
    assert_eq!(creep_with("--json", "").0, Some(0));
    for (flag, value) in [
        ("--load", ""),            // missing
        ("--load", "heavy"),       // not a number
        ("--load", "-5"),          // negative
        ("--semi-axes", "0,2.51"), // a ≤ 0
        ("--semi-axes", "5.72"),   // one value
        ("--semi-axes", "5.72,x"), // not a number
        ("--friction", "2.5"),     // μ outside 0..2
        ("--friction", "0"),
        ("--friction", ""),
        ("--creepages", ""),        // at least one case
        ("--creepages", "0.001,0"), // three values
        ("--poisson-ratio", "0.7"),
        ("--youngs-modulus", "-1"),
        ("--model", "carter"),
    ] {
        let (code, message) = creep_with(flag, value);
        assert_eq!(code, Some(2), "{flag} {value}: {message}");
        assert!(message.contains(flag), "{flag} {value}: {message}");
    }
    // both or neither of --semi-axes and --curvatures
    for (flag, value) in [("--curvatures", "1.1,5"), ("--semi-axes", "")] {
        let (code, message) = creep_with(flag, value);
        assert_eq!(code, Some(2), "{flag} {value}: {message}");
        assert!(
            message.contains("--semi-axes") && message.contains("--curvatures"),
            "{message}"
        );
    }
}
