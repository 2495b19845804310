//! `railopt cv CHANNELS.csv [--study STUDY] [--json]`: the EN 14363 simplified-method
//! post-processing (paper §3.1, Table 3) of a channel file — the simulator's own CSV or
//! accelerations measured on a real vehicle (CONTRACTS.md "Channel CSV file") — printed as the
//! CV table in the layout of the paper's Table 5, or as JSON (`railopt::homologation::CvTable`),
//! so simulated and measured CVs can be compared (paper §6).
//!
//! Settings: the paper's Table 3 with the Table 5 limits (`Settings::paper_table3`), or with
//! `--study` the study's `homologation` section. With `--study` a file without a `zone` column
//! takes the zone of each sample from the study's track at the sample's `s`; a file with a zone
//! column keeps its own zones.
//!
//! The conversion from the study's homologation section to `homologation::Settings` lives here
//! (`settings_from_study`) until the study module provides one; fields the study does not carry
//! (standard deviation form, minimum rate, minimum section duration) keep the paper defaults.

use railopt::homologation::{self, FilterBand, Group, Settings, Statistic};
use railopt::recording::{ReadOptions, Recording};
use railopt::study::{self, report};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `railopt cv`.
#[derive(clap::Args)]
pub struct CvArgs {
    /// Channel CSV file: header `s,t,zone,<channel>,...`, one sample per line, uniform rate.
    pub channels: PathBuf,
    /// Study JSON whose homologation settings (and track, for files without a zone column) to use.
    #[arg(long, value_name = "STUDY")]
    pub study: Option<PathBuf>,
    /// Print the CV table as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command: exit 0 on success, 2 when a file is unreadable or invalid, 1 otherwise.
pub fn run(args: &CvArgs) -> ExitCode {
    match execute(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}

/// The study's homologation section as post-processing settings.
pub fn settings_from_study(section: &study::Homologation) -> Result<Settings, String> {
    let defaults = Settings::paper_table3();
    let mut quantities = Vec::with_capacity(section.quantities.len());
    for (index, quantity) in section.quantities.iter().enumerate() {
        if usize::try_from(quantity.i).ok() != Some(index + 1) {
            return Err(format!("homologation.quantities[{index}].i: is {}, expected {} (quantities are numbered in order from 1)", quantity.i, index + 1));
        }
        let (filter, filter_poles) = match quantity.filter {
            study::Filter::LowPass { cutoff_hz, poles } => (FilterBand::LowPass { cutoff_hz }, poles),
            study::Filter::BandPass { low_hz, high_hz, poles } => (FilterBand::BandPass { low_hz, high_hz }, poles),
        };
        let statistic = match quantity.statistic {
            study::Statistic::MaxAbsPercentiles { low_percent, high_percent } => Statistic::MaxAbsPercentiles { low_percent, high_percent },
            study::Statistic::Rms => Statistic::Rms,
            study::Statistic::Percentile { percent } => Statistic::Percentile { percent },
        };
        let group = match quantity.group {
            study::QuantityGroup::Safety => Group::Safety,
            study::QuantityGroup::Ride => Group::Ride,
        };
        quantities.push(homologation::Quantity {
            name: quantity.name.clone(),
            channel: quantity.channel.clone(),
            filter,
            filter_poles,
            statistic,
            k: quantity.k,
            limit_tangent: quantity.limit_tangent,
            limit_curve: quantity.limit_curve,
            group,
        });
    }
    let settings = Settings {
        quantities,
        exclude_first_tangent: section.exclude_settling_tangent,
        transitions_in_curve_sections: !section.exclude_transitions,
        ..defaults
    };
    settings.validate().map_err(|error| format!("homologation.{error}"))?;
    Ok(settings)
}

fn execute(args: &CvArgs) -> Result<(), (u8, String)> {
    let path = args.channels.display().to_string();
    let (settings, track) = match &args.study {
        None => (Settings::paper_table3(), None),
        Some(study_path) => {
            let name = study_path.display();
            let text = std::fs::read_to_string(study_path).map_err(|e| (2, format!("{name}: {e}")))?;
            let study = study::parse_study(&text).map_err(|e| (2, format!("{name}: {e}")))?;
            let settings = settings_from_study(&study.homologation).map_err(|e| (2, format!("{name}: {e}")))?;
            let base = study_path.parent().map(Path::to_path_buf).unwrap_or_default();
            let read_file = |file: &str| -> Result<String, String> {
                let full = base.join(file);
                std::fs::read_to_string(&full).map_err(|e| format!("{}: {e}", full.display()))
            };
            let track = report::build_track(&study, &read_file).map_err(|e| (2, format!("{name}: {e}")))?;
            (settings, Some(track))
        }
    };
    let text = std::fs::read_to_string(&args.channels).map_err(|e| (2, format!("{path}: {e}")))?;
    let zone_of_distance = |s: f64| track.as_ref().map(|t| t.at(s).zone).unwrap_or(railopt::track::Zone::Transition);
    let options = ReadOptions {
        required_channels: settings.required_channels(),
        zone_of_distance: if track.is_some() { Some(&zone_of_distance) } else { None },
        ..ReadOptions::default()
    };
    let recording = Recording::from_csv_str(&text, &options).map_err(|e| (2, format!("{path}: {e}")))?;
    let table = homologation::evaluate(&recording, &settings).map_err(|e| (2, format!("{path}: {e}")))?;
    if args.json {
        let json = serde_json::to_string_pretty(&table).map_err(|e| (1, format!("cannot write JSON: {e}")))?;
        println!("{json}");
    } else {
        println!("CV table of {path} ({} samples at {} Hz; EN 14363 simplified method, paper Table 3)", recording.len(), recording.sample_rate_hz);
        print!("{}", table.to_text(None));
        println!("{}", if table.all_pass() { "all CVs within their limits" } else { "some CVs exceed their limits" });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    // The paper's study carries Table 3 (CONTRACTS.md); converted, it must be exactly the
    // post-processing defaults.
    #[test]
    fn default_study_settings_are_paper_table3() {
        let converted = settings_from_study(&study::default_study().homologation).unwrap();
        assert_eq!(converted, Settings::paper_table3());
    }

    #[test]
    fn misnumbered_quantities_are_refused() {
        let mut section = study::default_study().homologation;
        section.quantities[3].i = 9;
        assert_eq!(settings_from_study(&section).unwrap_err(), "homologation.quantities[3].i: is 9, expected 4 (quantities are numbered in order from 1)");
        let mut section = study::default_study().homologation;
        section.quantities[2].k = -1.0;
        assert_eq!(settings_from_study(&section).unwrap_err(), "homologation.quantities[2].k: must be finite and >= 0");
    }
}
