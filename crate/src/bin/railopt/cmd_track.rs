//! `railopt track STUDY [--json] [--csv FILE] [--step M]`: builds the study's track (paper
//! §2.2, Table 4) and prints its length, zones, the speed for the study's NCA (eq. 6) and the
//! standard deviation of each rail irregularity in the D1 band (3–25 m); `--csv` writes the
//! sampled geometry. Exit code 2 on an invalid study or irregularity file.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use railopt::study::{self, report};

#[derive(Args)]
pub struct TrackArgs {
    /// Path of the study JSON.
    study: PathBuf,
    /// Print the summary as JSON (the shape of the wasm track_summary).
    #[arg(long)]
    json: bool,
    /// Write the sampled geometry to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Sampling step of the CSV, m.
    #[arg(long, default_value_t = 0.5)]
    step: f64,
}

pub fn run(args: TrackArgs) -> ExitCode {
    match execute(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}

fn execute(args: &TrackArgs) -> Result<(), (u8, String)> {
    let text = study::files::read_limited(&args.study, study::files::MAX_FILE_BYTES).map_err(|e| (2, e))?;
    let study =
        study::parse_study(&text).map_err(|e| (2, format!("{}: {e}", args.study.display())))?;
    let base = args
        .study
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let read_file = |name: &str| railopt::study::files::read_relative_to(&base, name);
    let track = report::build_track(&study, &read_file).map_err(|e| (2, e.to_string()))?;
    let summary = report::track_summary(&study, &track).map_err(|e| (2, e.to_string()))?;
    if args.json {
        let json = serde_json::to_string_pretty(&summary).map_err(|e| (1, e.to_string()))?;
        println!("{json}");
    } else {
        println!(
            "track of study \"{}\": {:.3} m",
            study.name, summary.length_m
        );
        println!(
            "speed {:.3} m/s ({:.1} km/h) for NCA {} m/s²",
            summary.speed_mps,
            summary.speed_mps * 3.6,
            summary.nca_mps2
        );
        for zone in &summary.zones {
            println!(
                "  {:<10} {:>10.3} .. {:>10.3} m",
                zone.zone, zone.start_m, zone.end_m
            );
        }
        let std = &summary.irregularity_std_d1_mm;
        println!(
            "irregularity std in D1 (3-25 m), mm: left lateral {:.3}, left vertical {:.3}, right lateral {:.3}, right vertical {:.3}",
            std.left_lateral, std.left_vertical, std.right_lateral, std.right_vertical
        );
    }
    if let Some(path) = &args.csv {
        let samples =
            report::track_samples(&track, args.step).map_err(|e| (2, format!("--step: {e}")))?;
        write_csv(path, &study.name, &samples)
            .map_err(|e| (1, format!("{}: {e}", path.display())))?;
    }
    Ok(())
}

fn write_csv(path: &Path, name: &str, samples: &report::TrackSamplesReport) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "# study: {name}")?;
    writeln!(
        out,
        "s,x,y,heading,curvature,cant,zone,left_lateral_mm,left_vertical_mm,right_lateral_mm,right_vertical_mm"
    )?;
    for i in 0..samples.s_m.len() {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            samples.s_m[i],
            samples.x_m[i],
            samples.y_m[i],
            samples.heading_rad[i],
            samples.curvature_per_m[i],
            samples.cant_rad[i],
            samples.zone[i],
            samples.left_lateral_mm[i],
            samples.left_vertical_mm[i],
            samples.right_lateral_mm[i],
            samples.right_vertical_mm[i]
        )?;
    }
    out.flush()
}
