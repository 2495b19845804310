//! Statistics of the EN 14363 simplified method (paper §3.1, Table 3): per track section the
//! 0.15 % and 99.85 % values of the cumulative distribution (the larger magnitude), the rms,
//! or the 50 % value; per zone the characteristic value CV = mean + K·std over the sections.
//!
//! Percentile definition: linear interpolation between order statistics, the continuous
//! empirical distribution whose k-th of n sorted samples (k = 0..n−1) sits at probability
//! k/(n−1) (Hyndman & Fan 1996, definition 7; the default of NumPy, R and Excel PERCENTILE).
//! For p % the position is h = (n−1)·p/100 and the value x[⌊h⌋] + (h−⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋]).
//! It is continuous in p, exact for the minimum (0 %) and maximum (100 %), and for a section of
//! n samples the 0.15 % value stays inside the data (with n < 667 it interpolates between the
//! two smallest samples rather than extrapolating).
//!
//! Standard deviation over sections: the sample standard deviation (divisor n − 1) by default.
//! The sections are a sample from the population of sections the vehicle will meet, and
//! mean + K·s with the sample s is the usual form of a characteristic value (a one-sided
//! statistical bound); with the few sections of a test track (8 in the paper) the population
//! form (divisor n) would under-estimate the spread by sqrt(7/8) ≈ 0.94. A single section has
//! no spread: its std is 0 and CV is its value. The population form is available as a setting.

/// Divisor of the standard deviation over sections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spread {
    /// Sample standard deviation, divisor n − 1 (0 for a single section).
    Sample,
    /// Population standard deviation, divisor n.
    Population,
}

/// The per-section statistic of a quantity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Statistic {
    /// max(|P_lower|, |P_upper|), percentages of the cumulative distribution (0.15, 99.85).
    MaxAbsPercentiles { low_percent: f64, high_percent: f64 },
    /// Root mean square sqrt(Σx²/n) of the filtered signal (mean not removed: band-passed
    /// signals have none).
    Rms,
    /// |P_percent| (50 for the quasi-static value): magnitude, so left- and right-hand curves
    /// count alike.
    Percentile { percent: f64 },
}

impl Statistic {
    /// Short human-readable description.
    pub fn describe(&self) -> String {
        match *self {
            Statistic::MaxAbsPercentiles {
                low_percent,
                high_percent,
            } => format!("max(|P{low_percent}|, |P{high_percent}|)"),
            Statistic::Rms => "rms".to_string(),
            Statistic::Percentile { percent } => format!("|P{percent}|"),
        }
    }

    /// The statistic of one section's samples; `None` for an empty section.
    pub fn of_section(&self, samples: &[f64]) -> Option<f64> {
        match *self {
            Statistic::MaxAbsPercentiles {
                low_percent,
                high_percent,
            } => {
                let sorted = sorted(samples);
                let lower = percentile_of_sorted(&sorted, low_percent)?;
                let upper = percentile_of_sorted(&sorted, high_percent)?;
                Some(lower.abs().max(upper.abs()))
            }
            Statistic::Rms => rms(samples),
            Statistic::Percentile { percent } => {
                percentile_of_sorted(&sorted(samples), percent).map(f64::abs)
            }
        }
    }
}

fn sorted(samples: &[f64]) -> Vec<f64> {
    let mut values = samples.to_vec();
    values.sort_by(f64::total_cmp);
    values
}

/// The p % value of ascending `sorted` samples (definition 7 above); `None` when empty or
/// p outside [0, 100].
pub fn percentile_of_sorted(sorted: &[f64], percent: f64) -> Option<f64> {
    if sorted.is_empty() || !(0.0..=100.0).contains(&percent) {
        return None;
    }
    let position = (sorted.len() - 1) as f64 * percent / 100.0;
    let below = position.floor();
    let fraction = position - below;
    let index = below as usize;
    let low = *sorted.get(index)?;
    let high = sorted.get(index + 1).copied().unwrap_or(low);
    Some(low + fraction * (high - low))
}

/// The p % value of unsorted samples.
pub fn percentile(samples: &[f64], percent: f64) -> Option<f64> {
    percentile_of_sorted(&sorted(samples), percent)
}

/// Root mean square; `None` when empty.
pub fn rms(samples: &[f64]) -> Option<f64> {
    if samples.is_empty() {
        return None;
    }
    Some((samples.iter().map(|x| x * x).sum::<f64>() / samples.len() as f64).sqrt())
}

/// Mean and standard deviation of section values; `None` when there are none.
pub fn mean_and_std(values: &[f64], spread: Spread) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let squares: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    let divisor = match spread {
        Spread::Sample => n - 1.0,
        Spread::Population => n,
    };
    let std = if values.len() < 2 {
        0.0
    } else {
        (squares / divisor).sqrt()
    };
    Some((mean, std))
}

/// Characteristic value CV = mean + K·std of the section values (EN 14363; paper Table 3 K).
pub fn characteristic_value(section_values: &[f64], k: f64, spread: Spread) -> Option<f64> {
    mean_and_std(section_values, spread).map(|(mean, std)| mean + k * std)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};
    use std::f64::consts::PI;

    // Definition 7 by hand: samples 1..=5 sorted, p = 0.15 %: h = 4·0.0015 = 0.006 → 1.006;
    // p = 99.85 %: h = 3.994 → 4.994; p = 50 % → 3 (the median).
    #[test]
    fn percentiles_by_hand() {
        let samples = [5.0, 1.0, 4.0, 2.0, 3.0];
        let cases = [
            (0.15, 1.006),
            (99.85, 4.994),
            (50.0, 3.0),
            (0.0, 1.0),
            (100.0, 5.0),
            (25.0, 2.0),
            (37.5, 2.5),
        ];
        for (p, expected) in cases {
            let got = percentile(&samples, p).unwrap();
            assert!(
                (got - expected).abs() < 1e-12,
                "P{p}: got {got}, expected {expected}"
            );
        }
        assert_eq!(percentile(&[], 50.0), None);
        assert_eq!(percentile(&samples, 101.0), None);
        let peak = Statistic::MaxAbsPercentiles {
            low_percent: 0.15,
            high_percent: 99.85,
        }
        .of_section(&[-7.0, 1.0, 2.0, 3.0, 4.0])
        .unwrap();
        // lower value −7 + 0.006·8 = −6.952 has the larger magnitude
        assert!((peak - 6.952).abs() < 1e-12, "peak {peak}, expected 6.952");
    }

    // A sampled sine A sin(2πft) over whole periods: rms A/√2; its distribution is the arcsine law,
    // F(x) = 1/2 + asin(x/A)/π, so P99.85 = A sin(π (0.9985 − 1/2)) = 0.999989 A and the median 0.
    #[test]
    fn sine_percentiles_and_rms() {
        let amplitude = 1.7;
        let n = 200 * 50; // 50 s at 200 Hz of a 1.3 Hz sine: 65 whole periods
        let samples: Vec<f64> = (0..n)
            .map(|k| amplitude * libm::sin(2.0 * PI * 1.3 * k as f64 / 200.0))
            .collect();
        let rms_value = rms(&samples).unwrap();
        assert!(
            (rms_value - amplitude / 2f64.sqrt()).abs() < 1e-9,
            "rms {rms_value}, expected {}",
            amplitude / 2f64.sqrt()
        );
        let p_high = percentile(&samples, 99.85).unwrap();
        let expected_high = amplitude * libm::sin(PI * (0.9985 - 0.5));
        assert!(
            (p_high - expected_high).abs() < 2e-4 * amplitude,
            "P99.85 {p_high}, expected {expected_high}"
        );
        let p_low = percentile(&samples, 0.15).unwrap();
        assert!(
            (p_low + expected_high).abs() < 2e-4 * amplitude,
            "P0.15 {p_low}, expected {}",
            -expected_high
        );
        let median = percentile(&samples, 50.0).unwrap();
        assert!(
            median.abs() < 1e-3 * amplitude,
            "median {median}, expected 0"
        );
    }

    /// Standard normal deviates by Box–Muller from a seeded ChaCha8 stream.
    fn gaussian(count: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut uniform = move || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        (0..count)
            .map(|_| {
                let (u1, u2) = (uniform(), uniform());
                sigma * (-2.0 * libm::log(u1)).sqrt() * libm::cos(2.0 * PI * u2)
            })
            .collect()
    }

    // Gaussian noise of σ: rms → σ, P99.85 → 2.9677 σ (Φ⁻¹(0.9985) = 2.96774), median → 0.
    // 400 000 samples: standard error of the rms σ/sqrt(2n) = 0.0011σ; of the 99.85 % quantile
    // sqrt(p(1−p)/n)/φ(2.9677) = 0.0126σ.
    #[test]
    fn gaussian_noise_of_known_sigma() {
        let sigma = 0.35;
        let samples = gaussian(400_000, sigma, 14363);
        let rms_value = rms(&samples).unwrap();
        assert!(
            (rms_value / sigma - 1.0).abs() < 0.005,
            "rms {rms_value}, expected {sigma}"
        );
        let peak = Statistic::MaxAbsPercentiles {
            low_percent: 0.15,
            high_percent: 99.85,
        }
        .of_section(&samples)
        .unwrap();
        assert!(
            (peak / sigma - 2.96774).abs() < 0.06,
            "peak percentile {} σ, expected 2.96774 σ",
            peak / sigma
        );
        let median = percentile(&samples, 50.0).unwrap();
        assert!(median.abs() < 0.01 * sigma, "median {median}, expected 0");
    }

    // Sections with known values 1, 2, 3, 4: mean 2.5, sample std sqrt(5/3) = 1.290994,
    // population std sqrt(5/4) = 1.118034; CV with K = 3: 6.372983 / 5.854102; K = 2.2: 5.340187.
    #[test]
    fn mean_plus_k_std_over_sections() {
        let values = [1.0, 2.0, 3.0, 4.0];
        let cases = [
            (3.0, Spread::Sample, 2.5 + 3.0 * (5.0f64 / 3.0).sqrt()),
            (3.0, Spread::Population, 2.5 + 3.0 * 1.25f64.sqrt()),
            (2.2, Spread::Sample, 2.5 + 2.2 * (5.0f64 / 3.0).sqrt()),
            (0.0, Spread::Sample, 2.5),
        ];
        for (k, spread, expected) in cases {
            let cv = characteristic_value(&values, k, spread).unwrap();
            assert!(
                (cv - expected).abs() < 1e-12,
                "K {k} {spread:?}: CV {cv}, expected {expected}"
            );
        }
        // A single section: std 0, CV = its value whatever K.
        assert_eq!(
            characteristic_value(&[0.797], 3.0, Spread::Sample),
            Some(0.797)
        );
        assert_eq!(characteristic_value(&[], 3.0, Spread::Sample), None);
    }

    // The median statistic is a magnitude: a right-hand curve (negative quasi-static
    // acceleration) counts like a left-hand one.
    #[test]
    fn quasi_static_median_is_a_magnitude() {
        let left = [1.2, 1.3, 1.4];
        let right = [-1.2, -1.3, -1.4];
        let statistic = Statistic::Percentile { percent: 50.0 };
        assert_eq!(statistic.of_section(&left), Some(1.3));
        assert_eq!(statistic.of_section(&right), Some(1.3));
    }
}
