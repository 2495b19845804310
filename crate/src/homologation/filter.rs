//! Butterworth filters of the EN 14363 / UIC 518 simplified method (paper §3.1, Table 3):
//! low-pass 10, 6 and 20 Hz and band-pass 0.4–4 and 0.4–10 Hz, all 4-pole Butterworth, applied
//! at the recording rate.
//!
//! Design: the analog Butterworth prototype of `poles` poles (even) is split into conjugate
//! pole pairs, each a second-order section s² + s/Q_k + 1 with Q_k = 1 / (2 sin((2k+1)π/(2n))),
//! and each section is mapped to the z plane by the bilinear transform with the corner
//! pre-warped, K = tan(π f_c / f_s), so the digital −3 dB point lies exactly at f_c. The
//! digital magnitude is then |H(f)| = 1 / sqrt(1 + (tan(πf/f_s) / tan(πf_c/f_s))^(2n)) for the
//! low-pass (and the mirror for the high-pass), which in the pass band differs from the analog
//! 1 / sqrt(1 + (f/f_c)^(2n)) by at most 0.07 dB (20 Hz low-pass at 200 Hz, just below the
//! corner; 0.017 dB for 10 Hz, 0.006 dB for 6 Hz).
//!
//! Band-pass: a 4-pole high-pass at the lower corner cascaded with a 4-pole low-pass at the
//! upper corner (the convention described in wheel-rail-data.md §7), not an LP→BP transformed
//! design. Each band edge is then the specified 4-pole Butterworth edge (−3 dB at its corner,
//! 24 dB per octave outside), each edge is pre-warped independently, and the corners of
//! Table 3 are a decade or more apart (0.4–4, 0.4–10 Hz), so the two edges do not interact:
//! at 0.4 Hz the 4 Hz low-pass attenuates by 2·10⁻⁸ dB. A true band-pass of a 2-pole prototype
//! would have only 12 dB per octave per edge; one of a 4-pole prototype is the same 8 poles
//! with the corners coupled through the centre frequency.
//!
//! Phase: the filter is applied causally (forward only), not zero-phase forward–backward.
//! Reasons: (1) the standard specifies the filters by their 4-pole Butterworth magnitude;
//! forward–backward squares the magnitude (−6 dB at the corner, 48 dB per octave), and no
//! rational prototype filtered twice gives exactly the 4-pole Butterworth magnitude
//! (|G|² = (1 + x⁸)^(−1/2) is not rational), so zero-phase filtering would have to change the
//! specified response (a 2-pole prototype run twice with a corrected corner deviates from the
//! 4-pole Butterworth by up to 0.17 dB inside the pass band); (2) the filters of a measuring
//! chain on a real vehicle are causal, so simulated and measured channels processed by
//! `railopt cv` are treated alike; (3) a causal filter can run on a recording chunk by chunk.
//! The price is the group delay, about 2.6/(2π f_c) s at low frequency for the low-pass
//! (69 ms for 6 Hz, 21 ms for 20 Hz: 2 m and 0.6 m of track at 30 m/s), small beside the
//! 50–100 m sections; statistics per section (percentiles, rms) do not depend on phase.
//!
//! Start-up: each section's state starts in the steady state of the first input sample (a
//! constant input gives a constant output from the first sample), so a channel that starts
//! at a non-zero value does not ring; the first settling tangent is excluded from the
//! statistics in any case.

use nalgebra::Complex;
use std::f64::consts::PI;

/// What a filter passes. Corners in Hz; the number of poles per edge is given separately.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FilterBand {
    /// Low-pass [0, cutoff_hz].
    LowPass { cutoff_hz: f64 },
    /// High-pass [cutoff_hz, ∞).
    HighPass { cutoff_hz: f64 },
    /// Band-pass [low_hz, high_hz]: high-pass at `low_hz` cascaded with low-pass at `high_hz`.
    BandPass { low_hz: f64, high_hz: f64 },
}

impl FilterBand {
    /// Short human-readable description, e.g. "low-pass 10 Hz", "band-pass 0.4-4 Hz".
    pub fn describe(&self) -> String {
        match *self {
            FilterBand::LowPass { cutoff_hz } => format!("low-pass {cutoff_hz} Hz"),
            FilterBand::HighPass { cutoff_hz } => format!("high-pass {cutoff_hz} Hz"),
            FilterBand::BandPass { low_hz, high_hz } => format!("band-pass {low_hz}-{high_hz} Hz"),
        }
    }
}

/// Why a filter cannot be designed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FilterError {
    #[error("sample rate {sample_rate_hz} Hz: must be finite and > 0")]
    BadSampleRate { sample_rate_hz: f64 },
    #[error("corner frequency {cutoff_hz} Hz: must be > 0 and below the Nyquist frequency {nyquist_hz} Hz")]
    BadCorner { cutoff_hz: f64, nyquist_hz: f64 },
    #[error("corner frequency {cutoff_hz} Hz: below {min_hz} Hz ({MIN_CORNER_RATIO:e} of the {sample_rate_hz} Hz sample rate) the second-order sections lose their precision in f64 and the filter diverges")]
    CornerTooLow { cutoff_hz: f64, min_hz: f64, sample_rate_hz: f64 },
    #[error("band-pass {low_hz}-{high_hz} Hz: the lower corner must be below the upper corner")]
    InvertedBand { low_hz: f64, high_hz: f64 },
    #[error("filter order {poles}: must be an even number of poles >= 2")]
    BadOrder { poles: u32 },
}

/// One digital biquad, H(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderSection {
    pub b0: f64,
    pub b1: f64,
    pub b2: f64,
    pub a1: f64,
    pub a2: f64,
}

impl SecondOrderSection {
    /// Complex response at z = e^{jω}, ω = 2π f / f_s.
    fn response(&self, omega: f64) -> Complex<f64> {
        let z1 = Complex::new(libm::cos(omega), -libm::sin(omega)); // z⁻¹
        let z2 = z1 * z1;
        let numerator = Complex::new(self.b0, 0.0) + z1 * self.b1 + z2 * self.b2;
        let denominator = Complex::new(1.0, 0.0) + z1 * self.a1 + z2 * self.a2;
        numerator / denominator
    }

    /// Gain for a constant input (z = 1).
    fn dc_gain(&self) -> f64 {
        (self.b0 + self.b1 + self.b2) / (1.0 + self.a1 + self.a2)
    }
}

/// A cascade of second-order sections at a given sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    pub band: FilterBand,
    pub poles_per_edge: u32,
    pub sample_rate_hz: f64,
    pub sections: Vec<SecondOrderSection>,
}

/// Quality factors of the conjugate pole pairs of an n-pole Butterworth prototype.
fn prototype_quality_factors(poles: u32) -> Vec<f64> {
    let n = f64::from(poles);
    (0..poles / 2)
        .map(|k| 1.0 / (2.0 * libm::sin((2.0 * f64::from(k) + 1.0) * PI / (2.0 * n))))
        .collect()
}

/// Lowest corner as a fraction of the sample rate. An 8-pole low-pass at 1e-5 f_s still passes a
/// step with a gain error of 7e-8; at 1e-7 f_s it overshoots by 1.4e-3 and at 1e-9 f_s the
/// cascade diverges to NaN (poles at 1 − O(K) rounded onto the unit circle).
pub const MIN_CORNER_RATIO: f64 = 1e-5;

fn check_corner(cutoff_hz: f64, sample_rate_hz: f64) -> Result<(), FilterError> {
    let nyquist_hz = sample_rate_hz / 2.0;
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist_hz) {
        return Err(FilterError::BadCorner {
            cutoff_hz,
            nyquist_hz,
        });
    }
    let min_hz = MIN_CORNER_RATIO * sample_rate_hz;
    if cutoff_hz < min_hz {
        return Err(FilterError::CornerTooLow {
            cutoff_hz,
            min_hz,
            sample_rate_hz,
        });
    }
    Ok(())
}

/// Bilinear-transformed sections of one edge (low-pass or high-pass), corner pre-warped.
fn edge_sections(
    cutoff_hz: f64,
    sample_rate_hz: f64,
    poles: u32,
    high_pass: bool,
) -> Vec<SecondOrderSection> {
    let k = libm::tan(PI * cutoff_hz / sample_rate_hz);
    prototype_quality_factors(poles)
        .into_iter()
        .map(|q| {
            let norm = 1.0 / (1.0 + k / q + k * k);
            let a1 = 2.0 * (k * k - 1.0) * norm;
            let a2 = (1.0 - k / q + k * k) * norm;
            if high_pass {
                SecondOrderSection {
                    b0: norm,
                    b1: -2.0 * norm,
                    b2: norm,
                    a1,
                    a2,
                }
            } else {
                let b0 = k * k * norm;
                SecondOrderSection {
                    b0,
                    b1: 2.0 * b0,
                    b2: b0,
                    a1,
                    a2,
                }
            }
        })
        .collect()
}

impl Butterworth {
    /// Designs the filter; `poles_per_edge` is 4 for EN 14363.
    pub fn design(
        band: FilterBand,
        poles_per_edge: u32,
        sample_rate_hz: f64,
    ) -> Result<Butterworth, FilterError> {
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(FilterError::BadSampleRate { sample_rate_hz });
        }
        if poles_per_edge < 2 || !poles_per_edge.is_multiple_of(2) {
            return Err(FilterError::BadOrder {
                poles: poles_per_edge,
            });
        }
        let sections = match band {
            FilterBand::LowPass { cutoff_hz } => {
                check_corner(cutoff_hz, sample_rate_hz)?;
                edge_sections(cutoff_hz, sample_rate_hz, poles_per_edge, false)
            }
            FilterBand::HighPass { cutoff_hz } => {
                check_corner(cutoff_hz, sample_rate_hz)?;
                edge_sections(cutoff_hz, sample_rate_hz, poles_per_edge, true)
            }
            FilterBand::BandPass { low_hz, high_hz } => {
                check_corner(low_hz, sample_rate_hz)?;
                check_corner(high_hz, sample_rate_hz)?;
                if low_hz >= high_hz {
                    return Err(FilterError::InvertedBand { low_hz, high_hz });
                }
                let mut sections = edge_sections(low_hz, sample_rate_hz, poles_per_edge, true);
                sections.extend(edge_sections(
                    high_hz,
                    sample_rate_hz,
                    poles_per_edge,
                    false,
                ));
                sections
            }
        };
        Ok(Butterworth {
            band,
            poles_per_edge,
            sample_rate_hz,
            sections,
        })
    }

    /// Magnitude of the implemented digital filter at `frequency_hz`, from its coefficients.
    pub fn magnitude(&self, frequency_hz: f64) -> f64 {
        let omega = 2.0 * PI * frequency_hz / self.sample_rate_hz;
        self.sections
            .iter()
            .map(|section| section.response(omega))
            .fold(Complex::new(1.0, 0.0), |acc, h| acc * h)
            .norm()
    }

    /// Magnitude of the analog Butterworth filter the design implements:
    /// 1/sqrt(1 + (f/f_c)^(2n)) per low-pass edge, 1/sqrt(1 + (f_c/f)^(2n)) per high-pass edge.
    pub fn analog_magnitude(&self, frequency_hz: f64) -> f64 {
        let two_n = 2.0 * f64::from(self.poles_per_edge);
        let low = |corner: f64| 1.0 / (1.0 + libm::pow(frequency_hz / corner, two_n)).sqrt();
        let high = |corner: f64| 1.0 / (1.0 + libm::pow(corner / frequency_hz, two_n)).sqrt();
        match self.band {
            FilterBand::LowPass { cutoff_hz } => low(cutoff_hz),
            FilterBand::HighPass { cutoff_hz } => high(cutoff_hz),
            FilterBand::BandPass { low_hz, high_hz } => high(low_hz) * low(high_hz),
        }
    }

    /// Filters `input` causally (direct form II transposed, one section after the other), each
    /// section starting in the steady state of the first sample.
    pub fn apply(&self, input: &[f64]) -> Vec<f64> {
        let mut signal = input.to_vec();
        for section in &self.sections {
            let Some(&first) = signal.first() else {
                return signal;
            };
            let steady = section.dc_gain() * first;
            let mut z1 = steady - section.b0 * first;
            let mut z2 = section.b2 * first - section.a2 * steady;
            for value in signal.iter_mut() {
                let x = *value;
                let y = section.b0 * x + z1;
                z1 = section.b1 * x - section.a1 * y + z2;
                z2 = section.b2 * x - section.a2 * y;
                *value = y;
            }
        }
        signal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn db(ratio: f64) -> f64 {
        20.0 * libm::log10(ratio)
    }

    /// The Table 3 filters at the paper's 200 Hz (paper §3.1).
    fn table3_filters() -> Vec<Butterworth> {
        [
            FilterBand::LowPass { cutoff_hz: 10.0 },
            FilterBand::LowPass { cutoff_hz: 6.0 },
            FilterBand::LowPass { cutoff_hz: 20.0 },
            FilterBand::BandPass {
                low_hz: 0.4,
                high_hz: 4.0,
            },
            FilterBand::BandPass {
                low_hz: 0.4,
                high_hz: 10.0,
            },
        ]
        .into_iter()
        .map(|band| Butterworth::design(band, 4, 200.0).unwrap())
        .collect()
    }

    fn pass_band(filter: &Butterworth) -> (f64, f64) {
        match filter.band {
            FilterBand::LowPass { cutoff_hz } => (0.01, cutoff_hz),
            FilterBand::HighPass { cutoff_hz } => (cutoff_hz, filter.sample_rate_hz / 4.0),
            FilterBand::BandPass { low_hz, high_hz } => (low_hz, high_hz),
        }
    }

    // Butterworth definition: |H(f_c)| = 1/sqrt(2) (−3.01 dB) at every corner, and the
    // magnitude 1/sqrt(1+(f/f_c)^8) of a 4-pole filter within 0.1 dB over the pass band
    // ("what must be shown"). Measured from the implemented coefficients.
    #[test]
    fn coefficient_response_matches_analog_butterworth_within_0_1_db() {
        for filter in table3_filters() {
            let (low, high) = pass_band(&filter);
            let mut worst: f64 = 0.0;
            for step in 0..=400 {
                let f = low * libm::pow(high / low, f64::from(step) / 400.0);
                let error = (db(filter.magnitude(f)) - db(filter.analog_magnitude(f))).abs();
                assert!(
                    error < 0.1,
                    "{}: at {f} Hz digital {} dB, analog {} dB",
                    filter.band.describe(),
                    db(filter.magnitude(f)),
                    db(filter.analog_magnitude(f))
                );
                worst = worst.max(error);
            }
            let corners: Vec<f64> = match filter.band {
                FilterBand::LowPass { cutoff_hz } | FilterBand::HighPass { cutoff_hz } => {
                    vec![cutoff_hz]
                }
                FilterBand::BandPass { low_hz, high_hz } => vec![low_hz, high_hz],
            };
            for corner in corners {
                let at_corner = db(filter.magnitude(corner));
                assert!(
                    (at_corner - db(1.0 / 2f64.sqrt())).abs() < 0.01,
                    "{}: {at_corner} dB at corner {corner} Hz, expected -3.01 dB",
                    filter.band.describe()
                );
            }
            println!(
                "{}: worst pass-band deviation from analog {worst:.4} dB",
                filter.band.describe()
            );
        }
    }

    // Out of band the 4-pole edges fall by 24 dB per octave (Butterworth asymptote 20·n·log10(f/f_c));
    // the bilinear transform only adds attenuation towards Nyquist.
    #[test]
    fn stop_band_attenuation_at_least_analog() {
        let low_pass =
            Butterworth::design(FilterBand::LowPass { cutoff_hz: 10.0 }, 4, 200.0).unwrap();
        for f in [20.0, 40.0, 80.0] {
            let digital = db(low_pass.magnitude(f));
            let analog = db(low_pass.analog_magnitude(f));
            assert!(
                digital <= analog + 1e-9,
                "at {f} Hz digital {digital} dB, analog {analog} dB"
            );
        }
        // One octave above the corner: analog 10·log10(1+2^8) = 24.1 dB.
        let octave = db(low_pass.analog_magnitude(20.0));
        assert!(
            (octave + 24.1).abs() < 0.05,
            "analog attenuation at one octave {octave} dB"
        );
    }

    /// Amplitude of the best-fitting sine of frequency f (least squares on a·sin + b·cos), exact
    /// for a stationary sine over any number of samples.
    fn fitted_amplitude(samples: &[f64], f: f64, fs: f64, first_index: usize) -> f64 {
        let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (k, y) in samples.iter().enumerate() {
            let phase = 2.0 * PI * f * (first_index + k) as f64 / fs;
            let (s, c) = (libm::sin(phase), libm::cos(phase));
            ss += s * s;
            sc += s * c;
            cc += c * c;
            ys += y * s;
            yc += y * c;
        }
        let det = ss * cc - sc * sc;
        let a = (ys * cc - yc * sc) / det;
        let b = (yc * ss - ys * sc) / det;
        (a * a + b * b).sqrt()
    }

    // A sine of amplitude A at frequency f leaves a linear filter as a sine of amplitude A·|H(f)|
    // once the start-up transient has decayed: peak A|H| and rms A|H|/sqrt(2).
    #[test]
    fn filtered_sines_have_the_analytic_amplitude() {
        let fs = 200.0;
        for filter in table3_filters() {
            let (low, high) = pass_band(&filter);
            let low = low.max(0.4);
            for f in [low, (low * high).sqrt(), high, high * 1.5] {
                let amplitude = 2.0;
                // 60 s of signal; measure over the last 20 s (the 0.4 Hz edge's transient decays
                // as exp(-2π·0.4·0.38·t): below 1e-6 after 10 s).
                let n = (60.0 * fs) as usize;
                let tail_start = n - (20.0 * fs) as usize;
                let input: Vec<f64> = (0..n)
                    .map(|k| amplitude * libm::sin(2.0 * PI * f * k as f64 / fs))
                    .collect();
                let output = filter.apply(&input);
                let tail = &output[tail_start..];
                let expected = amplitude * filter.magnitude(f);
                let fitted = fitted_amplitude(tail, f, fs, tail_start);
                assert!(
                    db(fitted / expected).abs() < 0.001,
                    "{} at {f} Hz: amplitude {fitted}, expected {expected}",
                    filter.band.describe()
                );
                // rms of the stationary output: the sampled mean of sin² over the tail
                let rms = (tail.iter().map(|y| y * y).sum::<f64>() / tail.len() as f64).sqrt();
                let periods = 20.0 * f;
                // over Θ = 2π·periods radians the mean of sin² is 1/2 − Δsin(2θ)/(4Θ): at most
                // 1/Θ relative error in the mean square for a non-integer number of periods
                let rms_bound = 1.0 / (2.0 * PI * periods) + 1e-6;
                assert!(
                    (rms * rms / (expected * expected / 2.0) - 1.0).abs() < rms_bound,
                    "{} at {f} Hz: rms {rms}, expected {}",
                    filter.band.describe(),
                    expected / 2f64.sqrt()
                );
                // The sampled peak of a sine lies within cos(π f/fs) of its amplitude.
                let peak = tail.iter().fold(0.0f64, |m, y| m.max(y.abs()));
                let sampling_loss = libm::cos(PI * f / fs);
                assert!(
                    peak <= expected * 1.000_001 && peak >= expected * sampling_loss * 0.999_999,
                    "{} at {f} Hz: peak {peak}, expected {expected}",
                    filter.band.describe()
                );
                // and against the analog Butterworth, within 0.1 dB in the pass band and at the corners
                if f <= high {
                    let analog = amplitude * filter.analog_magnitude(f);
                    assert!(
                        db(fitted / analog).abs() < 0.1,
                        "{} at {f} Hz: amplitude {fitted} vs analog {analog}",
                        filter.band.describe()
                    );
                }
            }
        }
    }

    // Steady-state start: a constant input passes a low-pass unchanged (DC gain 1) and is removed
    // by a band-pass (DC gain 0) from the very first sample.
    #[test]
    fn constant_input_starts_in_steady_state() {
        let input = vec![9.81; 500];
        let low_pass =
            Butterworth::design(FilterBand::LowPass { cutoff_hz: 6.0 }, 4, 200.0).unwrap();
        for (k, y) in low_pass.apply(&input).iter().enumerate() {
            assert!((y - 9.81).abs() < 1e-9, "sample {k}: {y}, expected 9.81");
        }
        let band_pass = Butterworth::design(
            FilterBand::BandPass {
                low_hz: 0.4,
                high_hz: 4.0,
            },
            4,
            200.0,
        )
        .unwrap();
        for (k, y) in band_pass.apply(&input).iter().enumerate() {
            assert!(y.abs() < 1e-9, "sample {k}: {y}, expected 0");
        }
    }

    #[test]
    fn impossible_designs_are_refused() {
        assert_eq!(
            Butterworth::design(FilterBand::LowPass { cutoff_hz: 120.0 }, 4, 200.0),
            Err(FilterError::BadCorner {
                cutoff_hz: 120.0,
                nyquist_hz: 100.0
            })
        );
        assert_eq!(
            Butterworth::design(
                FilterBand::BandPass {
                    low_hz: 4.0,
                    high_hz: 0.4
                },
                4,
                200.0
            ),
            Err(FilterError::InvertedBand {
                low_hz: 4.0,
                high_hz: 0.4
            })
        );
        assert_eq!(
            Butterworth::design(FilterBand::LowPass { cutoff_hz: 10.0 }, 3, 200.0),
            Err(FilterError::BadOrder { poles: 3 })
        );
        assert_eq!(
            Butterworth::design(FilterBand::LowPass { cutoff_hz: 10.0 }, 4, 0.0),
            Err(FilterError::BadSampleRate {
                sample_rate_hz: 0.0
            })
        );
    }

    // Below MIN_CORNER_RATIO of the sample rate the design is refused (at 1e-9 of it the
    // 8-pole cascade gave NaN); at the floor an 8-pole low-pass still passes a step exactly.
    #[test]
    fn a_corner_below_the_precision_floor_is_refused_and_the_floor_is_stable() {
        let error = Butterworth::design(FilterBand::LowPass { cutoff_hz: 1e-9 }, 8, 200.0).unwrap_err();
        assert!(matches!(error, FilterError::CornerTooLow { .. }), "{error}");
        assert!(error.to_string().contains("below 0.002 Hz"), "{error}");
        let error = Butterworth::design(FilterBand::BandPass { low_hz: 1e-4, high_hz: 4.0 }, 4, 200.0).unwrap_err();
        assert!(matches!(error, FilterError::CornerTooLow { .. }), "{error}");
        let floor = Butterworth::design(FilterBand::LowPass { cutoff_hz: MIN_CORNER_RATIO * 200.0 }, 8, 200.0).expect("at the floor");
        let out = floor.apply(&vec![1.0; 400_000]);
        let last = *out.last().expect("samples");
        assert!(out.iter().all(|v| v.is_finite()) && (last - 1.0).abs() < 1e-5, "{last}");
    }
}
