//! The channel table a run produces and the homologation consumes (paper §3.1: the dynamic
//! response "obtained with a reporting frequency of 200 Hz"; CONTRACTS.md "Channel CSV file").
//!
//! A [`Recording`] holds, for every output sample at a uniform rate, the distance along the
//! track `s` (m), the time `t` (s), the [`Zone`] of the track at `s`, and any number of named
//! channels (accelerations in m/s², forces in N, displacements in m, angles in rad) as
//! columns. The same table comes from the simulator or from accelerations measured on a real
//! vehicle, so both go through the same post-processing.
//!
//! CSV format: optional comment lines starting with `#` (the writer puts
//! `# sample_rate_hz=<rate>` first, then the recording's own comments), a header line
//! `s,t,zone,<channel>,...`, then one comma-separated line per sample. Numbers are written in
//! Rust's shortest round-trip form, so write → read reproduces every value bit for bit.
//! Reading validates everything and names the line and column of the first fault.

// `!(a < b)` is meant: it also rejects NaN, which `a >= b` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::track::Zone;
use std::fmt::Write as _;

/// Relative tolerance on each time step against 1 / rate (sampling jitter allowed in a file).
pub const DEFAULT_RATE_TOLERANCE: f64 = 1e-3;

const RATE_COMMENT_KEY: &str = "sample_rate_hz";

/// One named column of samples.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Channel {
    pub name: String,
    pub values: Vec<f64>,
}

/// Channels sampled at a uniform rate along the track.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Recording {
    /// Samples per second (the paper and the standards: at least 200 Hz).
    pub sample_rate_hz: f64,
    /// Distance along the track centreline at each sample, m (non-decreasing).
    pub s: Vec<f64>,
    /// Time at each sample, s (uniform steps of 1 / sample_rate_hz).
    pub t: Vec<f64>,
    /// Zone of the track at each sample.
    pub zone: Vec<Zone>,
    /// Named channels, each as long as `t`.
    pub channels: Vec<Channel>,
    /// Free-text comment lines (without the leading `#`), e.g. the study name.
    pub comments: Vec<String>,
}

/// What is wrong with a recording or a channel file. Lines are 1-based file lines.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordingError {
    #[error("the file is empty: expected a header line `s,t,zone,<channel>,...`")]
    Empty,
    #[error("line {line} (header): missing column \"{column}\"")]
    MissingColumn { line: usize, column: String },
    #[error("line {line} (header): column \"{column}\" appears twice")]
    DuplicateColumn { line: usize, column: String },
    #[error("channel \"{name}\" appears twice")]
    DuplicateChannel { name: String },
    #[error("line {line} (header): empty column name at position {position}")]
    EmptyColumnName { line: usize, position: usize },
    #[error("line {line}: {found} fields, expected {expected} (one per header column)")]
    FieldCount {
        line: usize,
        found: usize,
        expected: usize,
    },
    #[error("line {line}, column \"{column}\": not a number: \"{text}\"")]
    NotANumber {
        line: usize,
        column: String,
        text: String,
    },
    #[error("line {line}, column \"{column}\": not a finite number: \"{text}\"")]
    NotFinite {
        line: usize,
        column: String,
        text: String,
    },
    #[error("line {line}, column \"zone\": unknown zone \"{text}\" (expected tangent, transition or curve)")]
    UnknownZone { line: usize, text: String },
    #[error("line {line}: comment `# {RATE_COMMENT_KEY}=...` has a bad rate \"{text}\": must be a finite number > 0")]
    BadRateComment { line: usize, text: String },
    #[error("too short: {samples} sample(s), at least 2 are needed to establish the sample rate")]
    TooShort { samples: usize },
    #[error("line {line}, column \"t\": time step {step} s is not uniform: expected {expected} s (rate {rate_hz} Hz) within a relative {tolerance}")]
    NonUniformTime {
        line: usize,
        step: f64,
        expected: f64,
        rate_hz: f64,
        tolerance: f64,
    },
    #[error("column \"t\": time goes from {first} s to {last} s; it must increase to establish the sample rate")]
    TimeDoesNotAdvance { first: f64, last: f64 },
    #[error("line {line}, column \"s\": distance {s} m is below the previous sample's {previous} m (s must not decrease)")]
    DecreasingDistance { line: usize, s: f64, previous: f64 },
    #[error("sample rate {found_hz} Hz: expected {expected_hz} Hz")]
    WrongRate { found_hz: f64, expected_hz: f64 },
    #[error("sample rate {rate_hz} Hz: must be finite and > 0")]
    BadRate { rate_hz: f64 },
    #[error("column \"{column}\": {found} samples, expected {expected} (as many as t)")]
    LengthMismatch {
        column: String,
        found: usize,
        expected: usize,
    },
    #[error("sample {index}, column \"{column}\": not a finite number ({value})")]
    NonFiniteSample {
        index: usize,
        column: String,
        value: f64,
    },
    #[error("column \"{column}\" is required")]
    MissingChannel { column: String },
    #[error("channel name \"{name}\": must be non-empty, without commas, quotes, line breaks or surrounding spaces, and not s, t or zone")]
    BadChannelName { name: String },
}

/// Options of [`Recording::from_csv_str`].
pub struct ReadOptions<'a> {
    /// Refuse the file unless its rate is this (within `rate_tolerance`).
    pub expected_rate_hz: Option<f64>,
    /// Channels that must be present (checked on the header, so the error names line 1).
    pub required_channels: Vec<String>,
    /// Zone of a distance along the track, used when the file has no `zone` column (measured
    /// data with the track taken from a study). Without it the zone column is required.
    pub zone_of_distance: Option<&'a dyn Fn(f64) -> Zone>,
    /// Relative tolerance on every time step against 1 / rate.
    pub rate_tolerance: f64,
}

impl Default for ReadOptions<'_> {
    fn default() -> Self {
        ReadOptions {
            expected_rate_hz: None,
            required_channels: Vec::new(),
            zone_of_distance: None,
            rate_tolerance: DEFAULT_RATE_TOLERANCE,
        }
    }
}

/// Whether `name` can be a column of the channels CSV (no commas, quotes, line breaks, …).
pub fn valid_channel_name(name: &str) -> bool {
    !name.is_empty()
        && name.trim() == name
        && !name.contains([',', '"', '\n', '\r'])
        && !["s", "t", "zone"].contains(&name)
}

fn parse_number(text: &str, line: usize, column: &str) -> Result<f64, RecordingError> {
    let trimmed = text.trim();
    let value: f64 = trimmed.parse().map_err(|_| RecordingError::NotANumber {
        line,
        column: column.to_string(),
        text: trimmed.to_string(),
    })?;
    if !value.is_finite() {
        return Err(RecordingError::NotFinite {
            line,
            column: column.to_string(),
            text: trimmed.to_string(),
        });
    }
    Ok(value)
}

/// Checks that every step of `t` is 1 / rate within `tolerance`; `lines[k]` is sample k's line.
fn check_uniform_time(
    t: &[f64],
    rate_hz: f64,
    tolerance: f64,
    lines: Option<&[usize]>,
) -> Result<(), RecordingError> {
    let expected = 1.0 / rate_hz;
    for k in 1..t.len() {
        let step = t[k] - t[k - 1];
        if !((step * rate_hz - 1.0).abs() <= tolerance) {
            let line = lines.and_then(|l| l.get(k).copied()).unwrap_or(k + 1);
            return Err(RecordingError::NonUniformTime {
                line,
                step,
                expected,
                rate_hz,
                tolerance,
            });
        }
    }
    Ok(())
}

impl Recording {
    /// Builds a recording, checking lengths, finite values, uniform time and non-decreasing s.
    pub fn new(
        sample_rate_hz: f64,
        s: Vec<f64>,
        t: Vec<f64>,
        zone: Vec<Zone>,
        channels: Vec<Channel>,
    ) -> Result<Recording, RecordingError> {
        let recording = Recording {
            sample_rate_hz,
            s,
            t,
            zone,
            channels,
            comments: Vec::new(),
        };
        recording.validate()?;
        Ok(recording)
    }

    /// Checks a recording however it was made (the fields are public and it deserialises
    /// from JSON): rate, equal lengths, finite values, uniform time, non-decreasing s, channel
    /// names. Sample k is reported as line k + 1.
    pub fn validate(&self) -> Result<(), RecordingError> {
        let rate_hz = self.sample_rate_hz;
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(RecordingError::BadRate { rate_hz });
        }
        let n = self.t.len();
        if n < 2 {
            return Err(RecordingError::TooShort { samples: n });
        }
        for (column, len) in [("s", self.s.len()), ("zone", self.zone.len())] {
            if len != n {
                return Err(RecordingError::LengthMismatch {
                    column: column.to_string(),
                    found: len,
                    expected: n,
                });
            }
        }
        for (position, channel) in self.channels.iter().enumerate() {
            if !valid_channel_name(&channel.name) {
                return Err(RecordingError::BadChannelName {
                    name: channel.name.clone(),
                });
            }
            if channel.values.len() != n {
                return Err(RecordingError::LengthMismatch {
                    column: channel.name.clone(),
                    found: channel.values.len(),
                    expected: n,
                });
            }
            if self.channels[..position]
                .iter()
                .any(|other| other.name == channel.name)
            {
                return Err(RecordingError::DuplicateChannel {
                    name: channel.name.clone(),
                });
            }
        }
        let columns = [("s", &self.s), ("t", &self.t)]
            .into_iter()
            .chain(self.channels.iter().map(|c| (c.name.as_str(), &c.values)));
        for (column, values) in columns {
            if let Some((index, value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(RecordingError::NonFiniteSample {
                    index,
                    column: column.to_string(),
                    value: *value,
                });
            }
        }
        check_uniform_time(&self.t, rate_hz, DEFAULT_RATE_TOLERANCE, None)?;
        for k in 1..n {
            if self.s[k] < self.s[k - 1] {
                return Err(RecordingError::DecreasingDistance {
                    line: k + 1,
                    s: self.s[k],
                    previous: self.s[k - 1],
                });
            }
        }
        Ok(())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The samples of channel `name`, if recorded.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.values.as_slice())
    }

    /// Writes the CSV file (CONTRACTS.md format).
    pub fn to_csv_string(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# {RATE_COMMENT_KEY}={:?}", self.sample_rate_hz);
        for comment in &self.comments {
            for line in comment.lines() {
                let _ = writeln!(out, "# {line}");
            }
        }
        out.push_str("s,t,zone");
        for channel in &self.channels {
            out.push(',');
            out.push_str(&channel.name);
        }
        out.push('\n');
        for k in 0..self.len() {
            let (Some(s), Some(t), Some(zone)) = (self.s.get(k), self.t.get(k), self.zone.get(k))
            else {
                break;
            };
            let _ = write!(out, "{s:?},{t:?},{}", zone.as_str());
            for channel in &self.channels {
                let value = channel.values.get(k).copied().unwrap_or(f64::NAN);
                let _ = write!(out, ",{value:?}");
            }
            out.push('\n');
        }
        out
    }

    /// Reads a CSV file, validating every line (see [`RecordingError`] for what is refused).
    pub fn from_csv_str(text: &str, options: &ReadOptions) -> Result<Recording, RecordingError> {
        let mut comments = Vec::new();
        let mut declared_rate: Option<f64> = None;
        let mut header: Option<(usize, Vec<String>)> = None;
        let mut s = Vec::new();
        let mut t = Vec::new();
        let mut zone = Vec::new();
        let mut sample_lines = Vec::new();
        let mut channel_values: Vec<Vec<f64>> = Vec::new();
        let mut columns = (0usize, 0usize, None::<usize>); // positions of s, t, zone
        let mut channel_positions: Vec<usize> = Vec::new();

        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let content = raw.trim_end_matches('\r');
            if let Some(comment) = content.strip_prefix('#') {
                let comment = comment.strip_prefix(' ').unwrap_or(comment);
                if let Some(rate_text) = comment
                    .trim()
                    .strip_prefix(RATE_COMMENT_KEY)
                    .and_then(|r| r.trim_start().strip_prefix('='))
                {
                    let rate_text = rate_text.trim();
                    match rate_text.parse::<f64>() {
                        Ok(rate) if rate.is_finite() && rate > 0.0 => declared_rate = Some(rate),
                        _ => {
                            return Err(RecordingError::BadRateComment {
                                line,
                                text: rate_text.to_string(),
                            })
                        }
                    }
                } else {
                    comments.push(comment.to_string());
                }
                continue;
            }
            if content.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = content.split(',').collect();
            match &header {
                None => {
                    let names: Vec<String> = fields.iter().map(|f| f.trim().to_string()).collect();
                    for (position, name) in names.iter().enumerate() {
                        if name.is_empty() {
                            return Err(RecordingError::EmptyColumnName {
                                line,
                                position: position + 1,
                            });
                        }
                        if names[..position].contains(name) {
                            return Err(RecordingError::DuplicateColumn {
                                line,
                                column: name.clone(),
                            });
                        }
                    }
                    let find = |wanted: &str| names.iter().position(|n| n == wanted);
                    let s_at = find("s").ok_or(RecordingError::MissingColumn {
                        line,
                        column: "s".into(),
                    })?;
                    let t_at = find("t").ok_or(RecordingError::MissingColumn {
                        line,
                        column: "t".into(),
                    })?;
                    let zone_at = find("zone");
                    if zone_at.is_none() && options.zone_of_distance.is_none() {
                        return Err(RecordingError::MissingColumn {
                            line,
                            column: "zone".into(),
                        });
                    }
                    for required in &options.required_channels {
                        if find(required).is_none() {
                            return Err(RecordingError::MissingColumn {
                                line,
                                column: required.clone(),
                            });
                        }
                    }
                    columns = (s_at, t_at, zone_at);
                    channel_positions = (0..names.len())
                        .filter(|p| *p != s_at && *p != t_at && Some(*p) != zone_at)
                        .collect();
                    channel_values = vec![Vec::new(); channel_positions.len()];
                    header = Some((line, names));
                }
                Some((_, names)) => {
                    if fields.len() != names.len() {
                        return Err(RecordingError::FieldCount {
                            line,
                            found: fields.len(),
                            expected: names.len(),
                        });
                    }
                    let field = |p: usize| fields.get(p).copied().unwrap_or("");
                    let name = |p: usize| names.get(p).map(String::as_str).unwrap_or("");
                    let distance = parse_number(field(columns.0), line, "s")?;
                    let time = parse_number(field(columns.1), line, "t")?;
                    let sample_zone = match columns.2 {
                        Some(p) => {
                            let text = field(p).trim();
                            Zone::parse(text).ok_or(RecordingError::UnknownZone {
                                line,
                                text: text.to_string(),
                            })?
                        }
                        None => match options.zone_of_distance {
                            Some(zone_of) => zone_of(distance),
                            None => {
                                return Err(RecordingError::MissingColumn {
                                    line,
                                    column: "zone".into(),
                                })
                            }
                        },
                    };
                    for (values, &position) in channel_values.iter_mut().zip(&channel_positions) {
                        values.push(parse_number(field(position), line, name(position))?);
                    }
                    if let Some(&previous) = s.last() {
                        if distance < previous {
                            return Err(RecordingError::DecreasingDistance {
                                line,
                                s: distance,
                                previous,
                            });
                        }
                    }
                    s.push(distance);
                    t.push(time);
                    zone.push(sample_zone);
                    sample_lines.push(line);
                }
            }
        }
        let Some((_, names)) = header else {
            return Err(RecordingError::Empty);
        };
        let n = t.len();
        if n < 2 {
            return Err(RecordingError::TooShort { samples: n });
        }
        let rate_hz = match declared_rate {
            Some(rate) => rate,
            None => {
                let (first, last) = (t[0], t[n - 1]);
                (n - 1) as f64 / (last - first)
            }
        };
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(RecordingError::TimeDoesNotAdvance {
                first: t[0],
                last: t[n - 1],
            });
        }
        check_uniform_time(&t, rate_hz, options.rate_tolerance, Some(&sample_lines))?;
        if let Some(expected_hz) = options.expected_rate_hz {
            if !((rate_hz / expected_hz - 1.0).abs() <= options.rate_tolerance) {
                return Err(RecordingError::WrongRate {
                    found_hz: rate_hz,
                    expected_hz,
                });
            }
        }
        let channels = channel_positions
            .iter()
            .zip(channel_values)
            .map(|(&p, values)| Channel {
                name: names.get(p).cloned().unwrap_or_default(),
                values,
            })
            .collect();
        Ok(Recording {
            sample_rate_hz: rate_hz,
            s,
            t,
            zone,
            channels,
            comments,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_recording() -> Recording {
        let n = 50;
        let rate = 200.0;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / rate).collect();
        let s: Vec<f64> = t.iter().map(|t| 29.3 * t).collect();
        let zone = (0..n)
            .map(|k| {
                if k < 20 {
                    Zone::Tangent
                } else if k < 30 {
                    Zone::Transition
                } else {
                    Zone::Curve
                }
            })
            .collect();
        let channels = vec![
            Channel {
                name: "ay_bogie_w1".into(),
                values: (0..n)
                    .map(|k| libm::sin(k as f64 * 0.37) * 1.234_567_891_234e-3)
                    .collect(),
            },
            Channel {
                name: "az_carbody_front".into(),
                values: (0..n).map(|k| (k as f64).powi(3) * 1e-7 - 0.1).collect(),
            },
        ];
        let mut recording = Recording::new(rate, s, t, zone, channels).unwrap();
        recording.comments.push("study: paper default".into());
        recording
    }

    // CONTRACTS.md: the CSV carries every value; writing and reading back must reproduce the
    // recording bit for bit (shortest round-trip formatting of f64).
    #[test]
    fn csv_write_read_round_trips_exactly() {
        let recording = sample_recording();
        let text = recording.to_csv_string();
        let back = Recording::from_csv_str(&text, &ReadOptions::default()).unwrap();
        assert_eq!(
            back, recording,
            "round trip changed the recording; file:\n{text}"
        );
        assert!(
            text.lines()
                .any(|l| l == "s,t,zone,ay_bogie_w1,az_carbody_front"),
            "header missing in:\n{text}"
        );
    }

    fn read(text: &str) -> Result<Recording, RecordingError> {
        Recording::from_csv_str(text, &ReadOptions::default())
    }

    #[test]
    fn malformed_files_are_refused_with_line_and_column() {
        let good = "s,t,zone,ay\n0,0,tangent,0.1\n0.1,0.005,tangent,0.2\n0.2,0.01,curve,0.3\n";
        assert!(read(good).is_ok());
        let cases: Vec<(&str, RecordingError)> = vec![
            ("", RecordingError::Empty),
            ("# only a comment\n", RecordingError::Empty),
            ("s,zone,ay\n0,tangent,1\n", RecordingError::MissingColumn { line: 1, column: "t".into() }),
            ("t,zone,ay\n0,tangent,1\n", RecordingError::MissingColumn { line: 1, column: "s".into() }),
            ("s,t,ay\n0,0,1\n", RecordingError::MissingColumn { line: 1, column: "zone".into() }),
            ("s,t,zone,ay,ay\n", RecordingError::DuplicateColumn { line: 1, column: "ay".into() }),
            ("s,t,zone,,ay\n", RecordingError::EmptyColumnName { line: 1, position: 4 }),
            ("s,t,zone,ay\n0,0,tangent,0.1\n0.1,0.005,tangent,abc\n", RecordingError::NotANumber { line: 3, column: "ay".into(), text: "abc".into() }),
            ("s,t,zone,ay\n0,0,tangent,0.1\n0.1,0.005,tangent,NaN\n", RecordingError::NotFinite { line: 3, column: "ay".into(), text: "NaN".into() }),
            ("s,t,zone,ay\n0,0,tangent,0.1\n0.1,0.005,bridge,0.2\n", RecordingError::UnknownZone { line: 3, text: "bridge".into() }),
            ("s,t,zone,ay\n0,0,tangent,0.1\n0.1,0.005,tangent\n", RecordingError::FieldCount { line: 3, found: 3, expected: 4 }),
            ("s,t,zone,ay\n0,0,tangent,0.1\n", RecordingError::TooShort { samples: 1 }),
            ("s,t,zone,ay\n0,0,tangent,0.1\n0.1,0.005,tangent,0.2\n0.1,0.005,tangent,0.2\n0.2,0.01,tangent,0.2\n", RecordingError::NonUniformTime { line: 3, step: 0.005, expected: 0.01 / 3.0, rate_hz: 300.0, tolerance: DEFAULT_RATE_TOLERANCE }),
            ("s,t,zone,ay\n0.2,0,tangent,0.1\n0.1,0.005,tangent,0.2\n", RecordingError::DecreasingDistance { line: 3, s: 0.1, previous: 0.2 }),
            ("# sample_rate_hz=fast\ns,t,zone,ay\n", RecordingError::BadRateComment { line: 1, text: "fast".into() }),
            ("s,t,zone,ay\n0,1,tangent,0.1\n0.1,1,tangent,0.2\n", RecordingError::TimeDoesNotAdvance { first: 1.0, last: 1.0 }),
        ];
        for (text, expected) in cases {
            match read(text) {
                Err(error) => {
                    // Compare the variant and its fields; floats in NonUniformTime are checked by message.
                    if let (
                        RecordingError::NonUniformTime { line, rate_hz, .. },
                        RecordingError::NonUniformTime {
                            line: l2,
                            rate_hz: r2,
                            ..
                        },
                    ) = (&error, &expected)
                    {
                        assert_eq!((line, rate_hz), (l2, r2), "file:\n{text}");
                    } else {
                        assert_eq!(error, expected, "file:\n{text}");
                    }
                    assert!(!error.to_string().is_empty());
                }
                Ok(recording) => panic!(
                    "accepted a malformed file:\n{text}\nas {recording:?}; expected {expected}"
                ),
            }
        }
    }

    #[test]
    fn messages_name_line_and_column() {
        let error = read("s,t,zone,ay\n0,0,tangent,0.1\n0.1,0.005,tangent,x1\n").unwrap_err();
        assert_eq!(
            error.to_string(),
            "line 3, column \"ay\": not a number: \"x1\""
        );
        let error = read("s,t,zone\n0,0,tangent\n").unwrap_err();
        assert_eq!(
            error.to_string(),
            "too short: 1 sample(s), at least 2 are needed to establish the sample rate"
        );
    }

    #[test]
    fn declared_and_expected_rates_are_checked() {
        // A 100 Hz file declared as 200 Hz: the step 0.01 s is twice 1/200 s.
        let text = "# sample_rate_hz=200\ns,t,zone,ay\n0,0,tangent,0\n1,0.01,tangent,0\n";
        match read(text) {
            Err(RecordingError::NonUniformTime { line: 4, .. }) => {}
            other => panic!("expected a non-uniform time error on line 4, got {other:?}"),
        }
        let text = "s,t,zone,ay\n0,0,tangent,0\n1,0.01,tangent,0\n2,0.02,tangent,0\n";
        let options = ReadOptions {
            expected_rate_hz: Some(200.0),
            ..ReadOptions::default()
        };
        match Recording::from_csv_str(text, &options) {
            Err(RecordingError::WrongRate {
                found_hz,
                expected_hz,
            }) => assert!(
                (found_hz - 100.0).abs() < 1e-9 && expected_hz == 200.0,
                "{found_hz} {expected_hz}"
            ),
            other => panic!("expected a wrong-rate error, got {other:?}"),
        }
    }

    #[test]
    fn required_channels_are_checked_on_the_header() {
        let text = "s,t,zone,ay_bogie_w1\n0,0,tangent,0\n1,0.005,tangent,0\n";
        let options = ReadOptions {
            required_channels: vec!["ay_bogie_w1".into(), "ay_carbody_front".into()],
            ..ReadOptions::default()
        };
        assert_eq!(
            Recording::from_csv_str(text, &options),
            Err(RecordingError::MissingColumn {
                line: 1,
                column: "ay_carbody_front".into()
            })
        );
    }

    #[test]
    fn zones_can_come_from_the_track() {
        let text = "s,t,ay\n0,0,0.5\n60,0.005,0.25\n";
        let zone_of = |s: f64| {
            if s < 50.0 {
                Zone::Tangent
            } else {
                Zone::Transition
            }
        };
        let options = ReadOptions {
            zone_of_distance: Some(&zone_of),
            ..ReadOptions::default()
        };
        let recording = Recording::from_csv_str(text, &options).unwrap();
        assert_eq!(recording.zone, vec![Zone::Tangent, Zone::Transition]);
        assert_eq!(recording.channel("ay"), Some(&[0.5, 0.25][..]));
    }

    #[test]
    fn constructor_refuses_inconsistent_columns() {
        let t = vec![0.0, 0.005, 0.01];
        let s = vec![0.0, 1.0, 2.0];
        let zone = vec![Zone::Tangent; 3];
        let short = vec![Channel {
            name: "ay".into(),
            values: vec![0.0, 1.0],
        }];
        assert_eq!(
            Recording::new(200.0, s.clone(), t.clone(), zone.clone(), short),
            Err(RecordingError::LengthMismatch {
                column: "ay".into(),
                found: 2,
                expected: 3
            })
        );
        let bad_name = vec![Channel {
            name: "a,y".into(),
            values: vec![0.0; 3],
        }];
        assert_eq!(
            Recording::new(200.0, s.clone(), t.clone(), zone.clone(), bad_name),
            Err(RecordingError::BadChannelName { name: "a,y".into() })
        );
        assert!(matches!(
            Recording::new(100.0, s, t, zone, vec![]),
            Err(RecordingError::NonUniformTime { .. })
        ));
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod round_trip_properties {
    use super::*;
    use proptest::prelude::*;

    fn any_finite() -> impl Strategy<Value = f64> {
        prop_oneof![
            proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
            -20.0f64..20.0,
        ]
    }

    proptest! {
        // CONTRACTS.md CSV: any finite values, any zones, any rate survive write → read bit for bit.
        #[test]
        fn any_recording_round_trips(
            rate in prop_oneof![Just(200.0), Just(500.0), 50.0f64..2000.0],
            steps in proptest::collection::vec(0.0f64..5.0, 2..40),
            zones in proptest::collection::vec(0u8..3, 40),
            values in proptest::collection::vec(any_finite(), 3 * 40),
            channel_count in 1usize..4,
        ) {
            let n = steps.len();
            let t: Vec<f64> = (0..n).map(|k| k as f64 / rate).collect();
            let s: Vec<f64> = steps.iter().scan(0.0, |acc, step| { *acc += step; Some(*acc) }).collect();
            let zone: Vec<Zone> = zones[..n].iter().map(|z| [Zone::Tangent, Zone::Transition, Zone::Curve][*z as usize]).collect();
            let channels: Vec<Channel> = (0..channel_count).map(|c| Channel { name: format!("ch_{c}"), values: values[c * 40..c * 40 + n].to_vec() }).collect();
            let recording = Recording::new(rate, s, t, zone, channels).unwrap();
            let back = Recording::from_csv_str(&recording.to_csv_string(), &ReadOptions::default()).unwrap();
            prop_assert_eq!(back, recording);
        }
    }
}
