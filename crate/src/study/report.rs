//! Track reports of a study in the shapes CONTRACTS.md fixes for the page and the CLI:
//! the summary (length, zones, the speed for the study's NCA by paper eq. 6, the standard
//! deviation of each rail irregularity in the EN 13848 D1 band 3–25 m) and the sampled
//! geometry (curvature and cant as in paper Figure 3, irregularities as in Figure 10).

use serde::Serialize;

use super::{Study, StudyError};
use crate::track::{Track, D1_BAND};

/// One zone span, m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZoneReport {
    pub zone: &'static str,
    pub start_m: f64,
    pub end_m: f64,
}

/// Standard deviations of the rail irregularities, mm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RailStdReport {
    pub left_lateral: f64,
    pub left_vertical: f64,
    pub right_lateral: f64,
    pub right_vertical: f64,
}

/// `track_summary` of CONTRACTS.md.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackSummary {
    pub length_m: f64,
    pub speed_mps: f64,
    pub nca_mps2: f64,
    pub zones: Vec<ZoneReport>,
    pub irregularity_std_d1_mm: RailStdReport,
}

/// `track_samples` of CONTRACTS.md: equal-length arrays.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackSamplesReport {
    pub s_m: Vec<f64>,
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub heading_rad: Vec<f64>,
    pub curvature_per_m: Vec<f64>,
    pub cant_rad: Vec<f64>,
    pub zone: Vec<&'static str>,
    pub left_lateral_mm: Vec<f64>,
    pub left_vertical_mm: Vec<f64>,
    pub right_lateral_mm: Vec<f64>,
    pub right_vertical_mm: Vec<f64>,
}

/// Builds the study's track.
pub fn build_track(
    study: &Study,
    read_file: &dyn Fn(&str) -> Result<String, String>,
) -> Result<Track, StudyError> {
    Ok(Track::build(&study.track_definition(read_file)?)?)
}

/// The summary of the study's track.
pub fn track_summary(study: &Study, track: &Track) -> Result<TrackSummary, StudyError> {
    let speed = study.speed_for_nca(study.run.nca)?;
    let std = track.irregularity_std_in_band(D1_BAND.0, D1_BAND.1);
    Ok(TrackSummary {
        length_m: track.length(),
        speed_mps: speed,
        nca_mps2: study.run.nca,
        zones: track
            .zones()
            .into_iter()
            .map(|z| ZoneReport {
                zone: z.zone.as_str(),
                start_m: z.start,
                end_m: z.end,
            })
            .collect(),
        irregularity_std_d1_mm: RailStdReport {
            left_lateral: std[0] * 1e3,
            left_vertical: std[1] * 1e3,
            right_lateral: std[2] * 1e3,
            right_vertical: std[3] * 1e3,
        },
    })
}

/// The track sampled every `step_m` metres.
pub fn track_samples(track: &Track, step_m: f64) -> Result<TrackSamplesReport, StudyError> {
    let samples = track.samples(step_m)?;
    let mm = |values: Vec<f64>| values.into_iter().map(|v| v * 1e3).collect();
    Ok(TrackSamplesReport {
        s_m: samples.s,
        x_m: samples.x,
        y_m: samples.y,
        heading_rad: samples.heading,
        curvature_per_m: samples.curvature,
        cant_rad: samples.cant,
        zone: samples.zone.into_iter().map(|z| z.as_str()).collect(),
        left_lateral_mm: mm(samples.left_lateral),
        left_vertical_mm: mm(samples.left_vertical),
        right_lateral_mm: mm(samples.right_lateral),
        right_vertical_mm: mm(samples.right_vertical),
    })
}
