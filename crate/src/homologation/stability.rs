//! Running stability (EN 14363:2005 §5.5.3, UIC 518): an assessment of any run's channels,
//! separate from the paper's 16-quantity CV table (it is not part of the DP index or the
//! objective).
//!
//! What it models. A vehicle that hunts shows a self-excited, nearly harmonic lateral motion
//! at one frequency f0 (the instability frequency). The standard's running-stability criteria
//! band-pass a lateral channel around f0 and take its rms over a sliding window of track:
//!
//! - **simplified method**: the bogie-frame lateral acceleration ÿ+ above a wheelset
//!   (channels `ay_bogie_w1`, `ay_bogie_w4`), band-passed f0 ± 2 Hz, rms over 100 m windows
//!   moved in 10 m steps; limit (ÿ+s)rms,lim = ½ (12 − m+/5) m/s², m+ the bogie mass in t;
//! - **normal method**: the sum of guiding forces ΣY of each wheelset (`sumY_w1` ...),
//!   band-passed f0 ± 2 Hz, rms over 100 m windows moved in 10 m steps; limit
//!   (ΣY)rms,lim = ½ (10 + P0/3) kN, P0 the static axle load in kN.
//!
//! A channel passes when its largest window rms is at most the limit; the assessment passes
//! when every channel does.
//!
//! Sources, honestly. These formulas are written from memory of public descriptions of
//! EN 14363:2005 / UIC 518 (and of the shared reference, wheel-rail-data.md §7, which gives
//! the peak limit 12 − m+/5), not from the standard's text: the rms limits as half the peak
//! limits (12 − m+/5 for the bogie frame; Prud'homme's 10 + P0/3 for ΣY, there without the
//! factor α of freight wagons), the f0 ± 2 Hz band and the 100 m / 10 m windows are the
//! commonly described conventions. Verify against the standard before presenting results as
//! a homologation. The choices below are this implementation's, where the descriptions are
//! silent:
//!
//! - **f0** is detected per channel from the whole recording: the channel is band-passed
//!   0.5–20 Hz (4-pole Butterworth, [`Butterworth`]) and f0 is the frequency of the largest
//!   value of its Hann-windowed periodogram on a 0.01 Hz grid between 0.5 and 20 Hz
//!   (direct DFT at each grid frequency). A periodogram rather than zero crossings, because
//!   broad-band track excitation adds crossings and biases a crossing count upwards, whereas
//!   a hunting limit cycle is a sharp spectral peak. For a stable vehicle there is no
//!   instability and f0 is simply the dominant frequency of the response.
//! - **band**: 4-pole Butterworth band-pass (high-pass at f0 − 2 Hz cascaded with low-pass at
//!   f0 + 2 Hz, as the CV filters of [`super::filter`]); when f0 − 2 Hz is below 0.5 Hz the
//!   lower corner is 0.5 Hz (the lower end of the detection range), so that quasi-static
//!   curving forces are not taken as instability. Note the centre f0 of a ±2 Hz 4-pole band
//!   is not at unit gain when f0 is not small beside 2 Hz: |H(f0)| = 0.995 at 2.5 Hz,
//!   0.98 at 4 Hz, 0.96 at 5 Hz (both edges are −3 dB at their corners).
//! - **phase**: the filters are causal, as for the CV table ([`super::filter`] explains why),
//!   each starting in the steady state of the first sample; the rms does not depend on phase.
//!   The high-pass start-up transient lies in the first window(s); it is not removed (the
//!   first tangent of a simulated run is a settling stretch anyway).
//! - **windows** are by distance s: window k holds the samples with
//!   s_first + 10 k ≤ s < s_first + 10 k + 100 m, for every k whose window ends at or before
//!   the last sample's s (plus half a sample of tolerance); the position reported is the
//!   window's centre. A recording shorter than one window is refused.

// `!(a < b)` is meant: it also rejects NaN, which `a >= b` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::filter::{Butterworth, FilterBand, FilterError};
use crate::recording::Recording;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// Which criterion a channel is assessed by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StabilityMethod {
    /// Bogie-frame lateral acceleration ÿ+, m/s².
    Simplified,
    /// Sum of guiding forces ΣY of a wheelset, N.
    Normal,
}

/// Settings of the assessment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StabilitySettings {
    /// Bogie mass m+, kg (the limit takes it in t).
    pub bogie_mass_kg: f64,
    /// Static axle load P0, N (the limit takes it in kN).
    pub axle_load_n: f64,
    /// Bogie-frame lateral acceleration channels (simplified method).
    pub simplified_channels: Vec<String>,
    /// ΣY channels (normal method).
    pub normal_channels: Vec<String>,
    /// Sliding window length, m (100).
    pub window_m: f64,
    /// Window step, m (10).
    pub step_m: f64,
    /// Half width of the band around f0, Hz (2).
    pub half_band_hz: f64,
    /// Range in which f0 is searched, Hz (0.5–20).
    pub search_low_hz: f64,
    pub search_high_hz: f64,
    /// Grid of the f0 search, Hz (0.01).
    pub search_step_hz: f64,
    /// Poles of each Butterworth edge (4).
    pub filter_poles: u32,
}

impl StabilitySettings {
    /// The module's conventions with the given masses and channels.
    pub fn new(
        bogie_mass_kg: f64,
        axle_load_n: f64,
        simplified_channels: Vec<String>,
        normal_channels: Vec<String>,
    ) -> StabilitySettings {
        StabilitySettings {
            bogie_mass_kg,
            axle_load_n,
            simplified_channels,
            normal_channels,
            window_m: 100.0,
            step_m: 10.0,
            half_band_hz: 2.0,
            search_low_hz: 0.5,
            search_high_hz: 20.0,
            search_step_hz: 0.01,
            filter_poles: 4,
        }
    }

    /// The conventions with the channels `recording` has: `ay_bogie_w*` for the simplified
    /// method and `sumY_w*` for the normal method, in the recording's order.
    pub fn for_recording(
        recording: &Recording,
        bogie_mass_kg: f64,
        axle_load_n: f64,
    ) -> StabilitySettings {
        let names = |prefix: &str| {
            recording
                .channels
                .iter()
                .filter(|c| c.name.starts_with(prefix))
                .map(|c| c.name.clone())
                .collect::<Vec<_>>()
        };
        StabilitySettings::new(
            bogie_mass_kg,
            axle_load_n,
            names("ay_bogie_w"),
            names("sumY_w"),
        )
    }

    /// (ÿ+s)rms,lim = ½ (12 − m+/5) m/s², m+ in t.
    pub fn simplified_limit(&self) -> f64 {
        simplified_rms_limit(self.bogie_mass_kg)
    }

    /// (ΣY)rms,lim = ½ (10 + P0/3) kN, returned in N.
    pub fn normal_limit(&self) -> f64 {
        normal_rms_limit(self.axle_load_n)
    }

    fn validate(&self) -> Result<(), StabilityError> {
        let positive = |field: &str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(StabilityError::BadSetting {
                    field: field.to_string(),
                    message: format!("{value} must be a positive finite number"),
                })
            }
        };
        positive("bogie_mass_kg", self.bogie_mass_kg)?;
        positive("axle_load_n", self.axle_load_n)?;
        positive("window_m", self.window_m)?;
        positive("step_m", self.step_m)?;
        positive("half_band_hz", self.half_band_hz)?;
        positive("search_low_hz", self.search_low_hz)?;
        positive("search_step_hz", self.search_step_hz)?;
        if !(self.search_high_hz > self.search_low_hz) {
            return Err(StabilityError::BadSetting {
                field: "search_high_hz".into(),
                message: format!(
                    "{} must be above search_low_hz {}",
                    self.search_high_hz, self.search_low_hz
                ),
            });
        }
        if !(self.simplified_limit() > 0.0) {
            return Err(StabilityError::BadSetting {
                field: "bogie_mass_kg".into(),
                message: format!(
                    "{} kg gives a non-positive limit ½ (12 − m+/5) = {} m/s²",
                    self.bogie_mass_kg,
                    self.simplified_limit()
                ),
            });
        }
        if self.simplified_channels.is_empty() && self.normal_channels.is_empty() {
            return Err(StabilityError::BadSetting {
                field: "channels".into(),
                message: "no ay_bogie_w* or sumY_w* channel to assess".into(),
            });
        }
        Ok(())
    }
}

/// ½ (12 − m+/5) m/s², m+ = `bogie_mass_kg` / 1000 t.
pub fn simplified_rms_limit(bogie_mass_kg: f64) -> f64 {
    0.5 * (12.0 - bogie_mass_kg / 1000.0 / 5.0)
}

/// ½ (10 + P0/3) kN with P0 = `axle_load_n` / 1000 kN, returned in N.
pub fn normal_rms_limit(axle_load_n: f64) -> f64 {
    0.5 * (10.0 + axle_load_n / 1000.0 / 3.0) * 1000.0
}

/// Why the assessment cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilityError {
    #[error("recording: {0}")]
    Recording(#[from] crate::recording::RecordingError),
    #[error("{field}: {message}")]
    BadSetting { field: String, message: String },
    #[error("channel \"{channel}\" is not in the recording")]
    MissingChannel { channel: String },
    #[error("channel \"{channel}\": sample {index} (s = {s_m} m) is {value}, not a finite number")]
    NonFinite {
        channel: String,
        index: usize,
        s_m: f64,
        value: f64,
    },
    #[error("s: the recording covers {length_m} m, shorter than one {window_m} m window")]
    TooShort { length_m: f64, window_m: f64 },
    #[error("channel \"{channel}\": {source}")]
    Filter {
        channel: String,
        source: FilterError,
    },
}

/// The result of one channel.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ChannelStability {
    pub channel: String,
    pub method: StabilityMethod,
    /// Detected instability (dominant) frequency, Hz.
    pub f0_hz: f64,
    /// The band-pass applied.
    pub band: FilterBand,
    /// Largest window rms, in the channel's unit (m/s² or N).
    pub max_rms: f64,
    /// Centre of the window of the largest rms, m.
    pub max_at_s_m: f64,
    /// rms limit, in the channel's unit.
    pub limit: f64,
    /// max_rms / limit.
    pub ratio: f64,
    pub pass: bool,
    /// Number of windows.
    pub windows: usize,
}

/// All channels and the verdict.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StabilityAssessment {
    pub bogie_mass_kg: f64,
    pub axle_load_n: f64,
    pub window_m: f64,
    pub step_m: f64,
    pub channels: Vec<ChannelStability>,
    /// Every channel within its limit.
    pub pass: bool,
}

impl StabilityAssessment {
    /// Rows of text, one per channel, then the verdict.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "Running stability (EN 14363 §5.5.3 conventions; band f0 ± 2 Hz, rms over {} m windows every {} m; not part of DP)",
            self.window_m, self.step_m
        );
        let _ = writeln!(
            out,
            "{:<12} {:<10} {:>7} {:>13} {:>11} {:>9} {:>11} {:>6} {:>5}",
            "channel", "method", "f0 Hz", "band Hz", "max rms", "at s m", "limit", "ratio", ""
        );
        for c in &self.channels {
            let (scale, unit) = match c.method {
                StabilityMethod::Simplified => (1.0, "m/s2"),
                StabilityMethod::Normal => (1e-3, "kN"),
            };
            let band = match c.band {
                FilterBand::BandPass { low_hz, high_hz } => format!("{low_hz:.2}-{high_hz:.2}"),
                other => other.describe(),
            };
            let method = match c.method {
                StabilityMethod::Simplified => "simplified",
                StabilityMethod::Normal => "normal",
            };
            let _ = writeln!(
                out,
                "{:<12} {:<10} {:>7.2} {:>13} {:>6.3} {:<4} {:>9.1} {:>6.3} {:<4} {:>6.3} {:>5}",
                c.channel,
                method,
                c.f0_hz,
                band,
                c.max_rms * scale,
                unit,
                c.max_at_s_m,
                c.limit * scale,
                unit,
                c.ratio,
                if c.pass { "pass" } else { "FAIL" }
            );
        }
        let _ = writeln!(
            out,
            "{}",
            if self.pass {
                "running stability: all channels within their limits"
            } else {
                "running stability: some channels exceed their limits"
            }
        );
        out
    }
}

/// Dominant frequency of `samples` (already band-limited) between `low_hz` and `high_hz`: the
/// peak of the Hann-windowed periodogram on a grid of `step_hz`.
pub fn dominant_frequency(
    samples: &[f64],
    rate_hz: f64,
    low_hz: f64,
    high_hz: f64,
    step_hz: f64,
) -> f64 {
    let n = samples.len();
    if n < 2 {
        return low_hz;
    }
    let mean = samples.iter().sum::<f64>() / n as f64;
    let windowed: Vec<f64> = samples
        .iter()
        .enumerate()
        .map(|(k, x)| {
            let w = 0.5 - 0.5 * libm::cos(2.0 * PI * k as f64 / (n - 1) as f64);
            (x - mean) * w
        })
        .collect();
    let count = ((high_hz - low_hz) / step_hz).floor() as usize + 1;
    let mut best = (low_hz, f64::NEG_INFINITY);
    for index in 0..count {
        let f = low_hz + index as f64 * step_hz;
        // Goertzel recursion for the DFT at f.
        let omega = 2.0 * PI * f / rate_hz;
        let coefficient = 2.0 * libm::cos(omega);
        let (mut s1, mut s2) = (0.0, 0.0);
        for &x in &windowed {
            let s0 = x + coefficient * s1 - s2;
            s2 = s1;
            s1 = s0;
        }
        let power = s1 * s1 + s2 * s2 - coefficient * s1 * s2;
        if power > best.1 {
            best = (f, power);
        }
    }
    best.0
}

/// rms of `values` over windows of `window_m` moved by `step_m` along `s` (module docs):
/// (window centre, rms) per window; empty when the recording is shorter than one window.
/// `tolerance_m` lets the last window end that far beyond the last sample.
pub fn sliding_rms(
    s: &[f64],
    values: &[f64],
    window_m: f64,
    step_m: f64,
    tolerance_m: f64,
) -> Vec<(f64, f64)> {
    let (Some(&first), Some(&last)) = (s.first(), s.last()) else {
        return Vec::new();
    };
    if !(last + tolerance_m >= first + window_m) || values.len() != s.len() {
        return Vec::new();
    }
    let windows = ((last + tolerance_m - first - window_m) / step_m).floor() as usize + 1;
    let mut out = Vec::with_capacity(windows);
    let (mut lo, mut hi) = (0usize, 0usize);
    for k in 0..windows {
        let start = first + k as f64 * step_m;
        let end = start + window_m;
        while lo < s.len() && s[lo] < start {
            lo += 1;
        }
        hi = hi.max(lo);
        while hi < s.len() && s[hi] < end {
            hi += 1;
        }
        if let Some(rms) = super::statistics::rms(&values[lo..hi]) {
            out.push((start + 0.5 * window_m, rms));
        }
    }
    out
}

/// The largest of [`sliding_rms`]: (rms, window centre, number of windows).
pub fn sliding_rms_max(
    s: &[f64],
    values: &[f64],
    window_m: f64,
    step_m: f64,
    tolerance_m: f64,
) -> Option<(f64, f64, usize)> {
    let windows = sliding_rms(s, values, window_m, step_m, tolerance_m);
    let mut best: Option<(f64, f64)> = None;
    for &(at, rms) in &windows {
        if best.is_none_or(|(b, _)| rms > b) {
            best = Some((rms, at));
        }
    }
    best.map(|(rms, at)| (rms, at, windows.len()))
}

/// Assesses the running stability of `recording` (module docs).
pub fn assess(
    recording: &Recording,
    settings: &StabilitySettings,
) -> Result<StabilityAssessment, StabilityError> {
    settings.validate()?;
    let rate_hz = recording.sample_rate_hz;
    let sample_distance = |index: usize| recording.s.get(index).copied().unwrap_or(f64::NAN);
    // Non-finite samples name the channel (Recording::validate would too, less precisely).
    let mut wanted: Vec<(&String, StabilityMethod)> = Vec::new();
    wanted.extend(
        settings
            .simplified_channels
            .iter()
            .map(|c| (c, StabilityMethod::Simplified)),
    );
    wanted.extend(
        settings
            .normal_channels
            .iter()
            .map(|c| (c, StabilityMethod::Normal)),
    );
    for (channel, _) in &wanted {
        let samples = recording
            .channel(channel)
            .ok_or_else(|| StabilityError::MissingChannel {
                channel: channel.to_string(),
            })?;
        if let Some((index, &value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StabilityError::NonFinite {
                channel: channel.to_string(),
                index,
                s_m: sample_distance(index),
                value,
            });
        }
    }
    recording.validate()?;
    let tolerance_m = if recording.s.len() >= 2 {
        0.5 * (recording.s[recording.s.len() - 1] - recording.s[0]) / (recording.s.len() - 1) as f64
    } else {
        0.0
    };
    let length_m = match (recording.s.first(), recording.s.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    if !(length_m + tolerance_m >= settings.window_m) {
        return Err(StabilityError::TooShort {
            length_m,
            window_m: settings.window_m,
        });
    }
    let filter_error = |channel: &str| {
        let channel = channel.to_string();
        move |source| StabilityError::Filter { channel, source }
    };
    let mut results = Vec::with_capacity(wanted.len());
    for (channel, method) in wanted {
        let samples = recording.channel(channel).unwrap_or(&[]);
        let search = Butterworth::design(
            FilterBand::BandPass {
                low_hz: settings.search_low_hz,
                high_hz: settings.search_high_hz,
            },
            settings.filter_poles,
            rate_hz,
        )
        .map_err(filter_error(channel))?;
        let f0_hz = dominant_frequency(
            &search.apply(samples),
            rate_hz,
            settings.search_low_hz,
            settings.search_high_hz,
            settings.search_step_hz,
        );
        let band = FilterBand::BandPass {
            low_hz: (f0_hz - settings.half_band_hz).max(settings.search_low_hz),
            high_hz: f0_hz + settings.half_band_hz,
        };
        let filtered = Butterworth::design(band, settings.filter_poles, rate_hz)
            .map_err(filter_error(channel))?
            .apply(samples);
        let (max_rms, max_at_s_m, windows) = sliding_rms_max(
            &recording.s,
            &filtered,
            settings.window_m,
            settings.step_m,
            tolerance_m,
        )
        .ok_or(StabilityError::TooShort {
            length_m,
            window_m: settings.window_m,
        })?;
        let limit = match method {
            StabilityMethod::Simplified => settings.simplified_limit(),
            StabilityMethod::Normal => settings.normal_limit(),
        };
        results.push(ChannelStability {
            channel: channel.clone(),
            method,
            f0_hz,
            band,
            max_rms,
            max_at_s_m,
            limit,
            ratio: max_rms / limit,
            pass: max_rms <= limit,
            windows,
        });
    }
    Ok(StabilityAssessment {
        bogie_mass_kg: settings.bogie_mass_kg,
        axle_load_n: settings.axle_load_n,
        window_m: settings.window_m,
        step_m: settings.step_m,
        pass: results.iter().all(|c| c.pass),
        channels: results,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::Channel;
    use crate::simulate::{Scenario, Simulation, SimulationSettings};
    use crate::track::Zone;

    const RATE: f64 = 200.0;

    fn recording_of(speed: f64, channels: Vec<(&str, Vec<f64>)>) -> Recording {
        let n = channels[0].1.len();
        let t: Vec<f64> = (0..n).map(|k| k as f64 / RATE).collect();
        let s: Vec<f64> = t.iter().map(|t| speed * t).collect();
        Recording::new(
            RATE,
            s,
            t,
            vec![Zone::Tangent; n],
            channels
                .into_iter()
                .map(|(name, values)| Channel {
                    name: name.to_string(),
                    values,
                })
                .collect(),
        )
        .expect("recording")
    }

    fn sine(n: usize, start: usize, amplitude: f64, f_hz: f64) -> Vec<f64> {
        (0..n)
            .map(|k| {
                if k < start {
                    0.0
                } else {
                    amplitude * libm::sin(2.0 * PI * f_hz * k as f64 / RATE)
                }
            })
            .collect()
    }

    /// Runs the default study (one T1 section, 250 m) at design point `x`.
    fn simulated(x: &[f64]) -> Recording {
        let mut study = crate::study::default_study();
        study.track.repeats = 1;
        let no_files = |name: &str| Err(format!("no file {name}"));
        let scenario = Scenario::build(&study, Some(x), &no_files).expect("scenario");
        let mut simulation =
            Simulation::new(scenario, &SimulationSettings::default()).expect("simulation");
        simulation.run_to_end(2000);
        assert!(simulation.derailment().is_none(), "run derailed");
        simulation.recording().expect("recording")
    }

    // The paper's vehicle: 3 t bogie frames, 30 t in all on 4 wheelsets (default study).
    const BOGIE_KG: f64 = 3000.0;
    const AXLE_N: f64 = 30_000.0 * 9.81 / 4.0;

    #[test]
    fn limits_are_half_the_peak_limits() {
        // Paper Table 3: peak limit 12 − 3/5 = 11.4 m/s² for a 3 t bogie; half is 5.7.
        assert!((simplified_rms_limit(3000.0) - 5.7).abs() < 1e-12);
        // 30 t on 4 wheelsets: P0 = 73.575 kN; ½ (10 + 73.575/3) = 17.2625 kN.
        let limit = normal_rms_limit(AXLE_N);
        assert!((limit - 17_262.5).abs() < 1e-6, "{limit}");
        assert!((limit / 1000.0 - 17.26).abs() < 0.005);
    }

    // A sine of amplitude A has rms A/√2 (exact over a whole number of periods). f = 2.4 Hz at
    // V = 40 m/s: a 100 m window is 2.5 s = 6 periods (500 samples), and the band found
    // around f0 ≈ 2.4 Hz, 0.5–4.4 Hz, has |H(2.4 Hz)| = 0.996 (4-pole edges, module docs).
    // The filter is causal and the sine starts at t = 0, so the windows that overlap the first
    // 100 m (the high-pass start-up transient) are skipped in the per-window check.
    #[test]
    fn a_sine_gives_its_rms_in_every_window() {
        let (speed, f, amplitude) = (40.0, 2.4, 1.5);
        let n = (1000.0 / speed * RATE) as usize + 1;
        let recording = recording_of(speed, vec![("ay_bogie_w1", sine(n, 0, amplitude, f))]);
        let settings = StabilitySettings::new(BOGIE_KG, AXLE_N, vec!["ay_bogie_w1".into()], vec![]);
        let result = assess(&recording, &settings).expect("assessment");
        let c = &result.channels[0];
        assert!((c.f0_hz - f).abs() <= 0.011, "f0 {} Hz", c.f0_hz);
        let expected = amplitude / 2f64.sqrt();
        let FilterBand::BandPass { low_hz, high_hz } = c.band else {
            panic!("band {:?}", c.band)
        };
        let filtered = Butterworth::design(c.band, 4, RATE)
            .unwrap()
            .apply(recording.channel("ay_bogie_w1").unwrap());
        assert_eq!((low_hz, high_hz), (0.5, c.f0_hz + 2.0));
        let windows = sliding_rms(&recording.s, &filtered, 100.0, 10.0, 0.5 * speed / RATE);
        assert_eq!(windows.len(), 91, "windows 0–100 m ... 900–1000 m");
        let mut checked = 0;
        for &(centre, rms) in windows.iter().filter(|w| w.0 - 50.0 >= 100.0) {
            assert!(
                (rms / expected - 1.0).abs() < 0.01,
                "window at {centre} m: rms {rms} vs {expected}"
            );
            checked += 1;
        }
        assert_eq!(checked, 81);
        // The largest window (the transient included) is also within 1 %.
        assert!(
            (c.max_rms / expected - 1.0).abs() < 0.01,
            "max rms {} vs {expected}",
            c.max_rms
        );
        assert!(c.pass && result.pass);
    }

    // Zero up to 500 m, then a sine: every window that ends before 500 m has rms 0 (the causal
    // filter's output is exactly zero there) and the largest rms lies in a window in the sine.
    #[test]
    fn the_largest_window_is_where_the_sine_is() {
        let speed = 40.0;
        let n = (1000.0 / speed * RATE) as usize + 1;
        let start = (500.0 / speed * RATE) as usize;
        let recording = recording_of(speed, vec![("sumY_w1", sine(n, start, 20_000.0, 3.0))]);
        let settings = StabilitySettings::new(BOGIE_KG, AXLE_N, vec![], vec!["sumY_w1".into()]);
        let result = assess(&recording, &settings).expect("assessment");
        let c = &result.channels[0];
        assert!((c.f0_hz - 3.0).abs() < 0.05, "f0 {}", c.f0_hz);
        assert!(
            c.max_at_s_m - 50.0 >= 500.0 - 1e-9,
            "largest window centred at {} m",
            c.max_at_s_m
        );
        let filtered = Butterworth::design(c.band, 4, RATE)
            .unwrap()
            .apply(recording.channel("sumY_w1").unwrap());
        for (centre, rms) in sliding_rms(&recording.s, &filtered, 100.0, 10.0, 0.1) {
            if centre + 50.0 <= 500.0 {
                assert_eq!(rms, 0.0, "window at {centre} m");
            }
        }
        // 20 kN amplitude: rms about 14.1 kN, below the 17.26 kN limit of the paper's vehicle.
        assert!(
            c.pass && (c.max_rms - 14_142.0).abs() < 300.0,
            "{}",
            c.max_rms
        );
    }

    #[test]
    fn bad_inputs_are_errors_naming_the_field() {
        let speed = 40.0;
        let n = (300.0 / speed * RATE) as usize;
        let ok = recording_of(speed, vec![("ay_bogie_w1", sine(n, 0, 1.0, 3.0))]);
        let settings =
            |m: f64, p: f64| StabilitySettings::new(m, p, vec!["ay_bogie_w1".into()], vec![]);
        let message = |r: &Recording, s: &StabilitySettings| assess(r, s).unwrap_err().to_string();
        assert!(message(&ok, &settings(0.0, AXLE_N)).starts_with("bogie_mass_kg:"));
        assert!(message(&ok, &settings(BOGIE_KG, -1.0)).starts_with("axle_load_n:"));
        assert!(message(&ok, &settings(f64::NAN, AXLE_N)).starts_with("bogie_mass_kg:"));
        let short = recording_of(speed, vec![("ay_bogie_w1", sine(400, 0, 1.0, 3.0))]);
        let e = assess(&short, &settings(BOGIE_KG, AXLE_N)).unwrap_err();
        assert!(matches!(e, StabilityError::TooShort { .. }), "{e}");
        let mut bad = ok.clone();
        bad.channels[0].values[10] = f64::NAN;
        let e = message(&bad, &settings(BOGIE_KG, AXLE_N));
        assert!(
            e.contains("\"ay_bogie_w1\"") && e.contains("sample 10"),
            "{e}"
        );
        let missing = StabilitySettings::new(BOGIE_KG, AXLE_N, vec![], vec!["sumY_w9".into()]);
        assert!(message(&ok, &missing).contains("sumY_w9"));
    }

    // The default study, one T1 section (250 m): the original design x = [1e6, 1e6, 1e6, 0.5]
    // hunts at V(NCA 0.5) = 36.88 m/s; x = [1.9e6, 0.215e6, 1.897e6, 0.066] is stable.
    // Finding (README, module report): with the f0 ± 2 Hz filters the hunting run stays BELOW
    // the limits (ÿ+ W4 1.82 m/s² vs 5.7, ΣY W4 5.4 kN vs 17.26 kN over 250 m; on 2000 m, and
    // at NCA 1 to 2, the flange-limited cycle saturates near 4 m/s² and 10.5 kN, ratio ≤ 0.77).
    // So this asserts what holds: both pass, and the hunting run's ratios are many times the
    // stable run's — not that the hunting run fails.
    #[test]
    fn hunting_run_is_far_above_a_stable_run_but_within_the_limits() {
        let assessed = |x: &[f64]| {
            let recording = simulated(x);
            let settings = StabilitySettings::for_recording(&recording, BOGIE_KG, AXLE_N);
            assert_eq!(settings.simplified_channels, ["ay_bogie_w1", "ay_bogie_w4"]);
            assert_eq!(settings.normal_channels.len(), 4);
            assess(&recording, &settings).expect("assessment")
        };
        let hunting = assessed(&[1e6, 1e6, 1e6, 0.5]);
        let stable = assessed(&[1.9e6, 0.215e6, 1.897e6, 0.066]);
        let worst = |a: &StabilityAssessment, method| {
            a.channels
                .iter()
                .filter(|c| c.method == method)
                .map(|c| c.ratio)
                .fold(0.0, f64::max)
        };
        for method in [StabilityMethod::Simplified, StabilityMethod::Normal] {
            let (h, s) = (worst(&hunting, method), worst(&stable, method));
            assert!(h > 5.0 * s, "{method:?}: hunting ratio {h} vs stable {s}");
        }
        // The hunting frequency: about 3.6–3.8 Hz (a kinematic wavelength near 10 m at 36.88 m/s).
        for c in &hunting.channels {
            assert!(
                (3.0..4.5).contains(&c.f0_hz),
                "{}: f0 {}",
                c.channel,
                c.f0_hz
            );
        }
        assert!(
            hunting.pass && stable.pass,
            "{}\n{}",
            hunting.to_text(),
            stable.to_text()
        );
    }
}
