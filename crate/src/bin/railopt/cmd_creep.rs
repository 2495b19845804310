//! `railopt creep --load N (--semi-axes A,B | --curvatures A,B) --creepages ξ,η,φ
//! [--creepages …] --friction μ [--youngs-modulus PA] [--poisson-ratio ν]
//! [--model polach|kalker-linear] [--json]`: the creep forces of one contact, on the wheel in
//! the contact frame (Fx, Fy in N, spin moment Mz in N·m), for one or more creepage cases
//! (`--creepages` may be repeated; φ in 1/m). The ellipse is given (semi-axes in mm, a along
//! the rolling direction) or follows from Hertz's solution for the relative curvatures (1/m).
//! Exit code 2 on invalid input, with a message naming the flag.

use crate::cli::studies_common::{finish, parse_list, print_json, Failure};
use railopt::contact::hertz::{combined_modulus, hertz_shape};
use railopt::contact::kalker::kalker_coefficients;
use railopt::contact::polach::{kalker_linear_forces, polach_forces, CreepForces, CreepInput};
use std::process::ExitCode;

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Model {
    /// Polach with spin, saturating at μN.
    Polach,
    /// Kalker's linear theory (small creepages only).
    KalkerLinear,
}

#[derive(clap::Args)]
pub struct CreepArgs {
    /// Normal load N (N), > 0.
    #[arg(long, allow_hyphen_values = true)]
    pub load: f64,
    /// Contact semi-axes a,b (mm): a along the rolling direction, b lateral.
    #[arg(long, value_name = "A,B", allow_hyphen_values = true)]
    pub semi_axes: Option<String>,
    /// Hertz relative curvatures A,B (1/m): A along the rolling direction, B lateral.
    #[arg(long, value_name = "A,B", allow_hyphen_values = true)]
    pub curvatures: Option<String>,
    /// Creepages ξ,η,φ (φ in 1/m); repeat for several cases.
    #[arg(
        long,
        value_name = "XI,ETA,PHI",
        required = true,
        allow_hyphen_values = true
    )]
    pub creepages: Vec<String>,
    /// Coefficient of friction μ, in (0, 2].
    #[arg(long, allow_hyphen_values = true)]
    pub friction: f64,
    /// Young's modulus of wheel and rail (Pa).
    #[arg(long, default_value_t = 210e9, allow_hyphen_values = true)]
    pub youngs_modulus: f64,
    /// Poisson's ratio of wheel and rail, in [0, 0.5).
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    pub poisson_ratio: f64,
    /// Creep force law.
    #[arg(long, value_enum, default_value_t = Model::Polach)]
    pub model: Model,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &CreepArgs) -> ExitCode {
    finish(execute(args))
}

fn check(flag: &str, value: f64, ok: bool, range: &str) -> Result<(), Failure> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err((2, format!("{flag} {value}: out of range ({range})")))
    }
}

fn pair(flag: &str, text: &str, unit: &str) -> Result<(f64, f64), Failure> {
    match parse_list(flag, text)?.as_slice() {
        &[first, second] if first > 0.0 && second > 0.0 => Ok((first, second)),
        &[first, second] => Err((
            2,
            format!("{flag} {first},{second}: both values must be > 0 ({unit})"),
        )),
        values => Err((
            2,
            format!("{flag}: two values expected ({unit}), got {}", values.len()),
        )),
    }
}

fn execute(args: &CreepArgs) -> Result<(), Failure> {
    check("--load", args.load, args.load > 0.0, "> 0 N")?;
    check(
        "--friction",
        args.friction,
        args.friction > 0.0 && args.friction <= 2.0,
        "0 < μ ≤ 2",
    )?;
    check(
        "--youngs-modulus",
        args.youngs_modulus,
        args.youngs_modulus > 0.0,
        "> 0 Pa",
    )?;
    check(
        "--poisson-ratio",
        args.poisson_ratio,
        (0.0..0.5).contains(&args.poisson_ratio),
        "0 ≤ ν < 0.5",
    )?;
    let (a, b, source) = match (&args.semi_axes, &args.curvatures) {
        (Some(text), None) => {
            let (a, b) = pair("--semi-axes", text, "mm")?;
            (a * 1e-3, b * 1e-3, "given")
        }
        (None, Some(text)) => {
            let (a_curv, b_curv) = pair("--curvatures", text, "1/m")?;
            let e_star = combined_modulus(args.youngs_modulus, args.poisson_ratio);
            let (a, b) = hertz_shape(a_curv, b_curv, e_star).semi_axes(args.load);
            (a, b, "hertz")
        }
        _ => {
            return Err((
                2,
                "give exactly one of --semi-axes and --curvatures".to_string(),
            ))
        }
    };
    let cases = args
        .creepages
        .iter()
        .map(|text| match parse_list("--creepages", text)?.as_slice() {
            &[xi, eta, phi] => Ok((xi, eta, phi)),
            values => Err((
                2,
                format!(
                    "--creepages {text}: three values ξ,η,φ expected, got {}",
                    values.len()
                ),
            )),
        })
        .collect::<Result<Vec<_>, Failure>>()?;

    let shear_modulus = args.youngs_modulus / (2.0 * (1.0 + args.poisson_ratio));
    let coefficients = kalker_coefficients(a, b, args.poisson_ratio);
    let friction_limit = args.friction * args.load;
    let results: Vec<((f64, f64, f64), CreepForces)> = cases
        .iter()
        .map(|&(xi, eta, phi)| {
            let input = CreepInput {
                normal_force: args.load,
                a,
                b,
                longitudinal_creepage: xi,
                lateral_creepage: eta,
                spin_creepage: phi,
                friction: args.friction,
                shear_modulus,
            };
            let forces = match args.model {
                Model::Polach => polach_forces(&input, &coefficients),
                Model::KalkerLinear => kalker_linear_forces(&input, &coefficients),
            };
            ((xi, eta, phi), forces)
        })
        .collect();
    let model = match args.model {
        Model::Polach => "polach",
        Model::KalkerLinear => "kalker-linear",
    };

    if args.json {
        let rows: Vec<serde_json::Value> = results
            .iter()
            .map(|&((xi, eta, phi), f)| {
                serde_json::json!({
                    "longitudinal_creepage": xi,
                    "lateral_creepage": eta,
                    "spin_creepage_per_m": phi,
                    "fx_n": f.longitudinal,
                    "fy_n": f.lateral,
                    "mz_nm": f.spin_moment,
                    "fx_over_mu_n": f.longitudinal / friction_limit,
                    "fy_over_mu_n": f.lateral / friction_limit,
                })
            })
            .collect();
        return print_json(&serde_json::json!({
            "model": model,
            "load_n": args.load,
            "friction": args.friction,
            "youngs_modulus_pa": args.youngs_modulus,
            "poisson_ratio": args.poisson_ratio,
            "shear_modulus_pa": shear_modulus,
            "semi_axes_mm": [a * 1e3, b * 1e3],
            "semi_axes_source": source,
            "kalker": {
                "c11": coefficients.c11,
                "c22": coefficients.c22,
                "c23": coefficients.c23,
                "c33": coefficients.c33,
            },
            "signs": "forces and moment on the wheel, contact frame; Mz about the normal",
            "cases": rows,
        }));
    }
    println!(
        "{model}: N = {} N, μ = {}, μN = {} N, E = {} Pa, ν = {}, G = {:.4e} Pa",
        args.load,
        args.friction,
        friction_limit,
        args.youngs_modulus,
        args.poisson_ratio,
        shear_modulus
    );
    println!(
        "semi-axes a = {:.4} mm, b = {:.4} mm ({source}); Kalker C11 {:.4} C22 {:.4} C23 {:.4} C33 {:.4}",
        a * 1e3,
        b * 1e3,
        coefficients.c11,
        coefficients.c22,
        coefficients.c23,
        coefficients.c33
    );
    println!("forces and moment on the wheel (contact frame, Mz about the normal)");
    println!(
        "{:>10} {:>10} {:>8} {:>11} {:>11} {:>9} {:>8} {:>8}",
        "ξ", "η", "φ 1/m", "Fx N", "Fy N", "Mz N·m", "Fx/μN", "Fy/μN"
    );
    for &((xi, eta, phi), f) in &results {
        println!(
            "{:>10} {:>10} {:>8} {:11.1} {:11.1} {:9.3} {:8.4} {:8.4}",
            xi,
            eta,
            phi,
            // + 0.0: a force of −0.0 prints as 0
            f.longitudinal + 0.0,
            f.lateral + 0.0,
            f.spin_moment + 0.0,
            f.longitudinal / friction_limit + 0.0,
            f.lateral / friction_limit + 0.0
        );
    }
    Ok(())
}
