//! In-place iterative radix-2 complex FFT, written out so that native and wasm builds perform
//! exactly the same arithmetic (twiddles from `libm`), which makes the synthesised track
//! irregularities bit-identical everywhere.

/// Transforms `re`, `im` (length a power of two) in place:
/// X_k = Σ_n x_n e^{sign·2πi kn/N}, sign = −1 (forward) or +1 (inverse, unscaled).
pub fn transform(re: &mut [f64], im: &mut [f64], inverse: bool) {
    let n = re.len().min(im.len());
    if n < 2 || !n.is_power_of_two() {
        return;
    }
    // Bit reversal.
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let mut size = 2;
    while size <= n {
        let half = size / 2;
        let angle = sign * 2.0 * std::f64::consts::PI / size as f64;
        // Twiddles computed directly (not by recurrence) for accuracy.
        let twiddles: Vec<(f64, f64)> = (0..half)
            .map(|k| (libm::cos(angle * k as f64), libm::sin(angle * k as f64)))
            .collect();
        let mut start = 0;
        while start < n {
            for (k, &(wr, wi)) in twiddles.iter().enumerate() {
                let a = start + k;
                let b = a + half;
                let tr = re[b] * wr - im[b] * wi;
                let ti = re[b] * wi + im[b] * wr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
            start += size;
        }
        size *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::transform;

    /// A single harmonic transforms to one bin of height N (definition of the DFT).
    #[test]
    fn cosine_lands_in_its_bin() {
        let n = 64;
        let k0 = 5;
        let mut re: Vec<f64> = (0..n)
            .map(|i| libm::cos(2.0 * std::f64::consts::PI * (k0 * i) as f64 / n as f64))
            .collect();
        let mut im = vec![0.0; n];
        transform(&mut re, &mut im, false);
        for k in 0..n {
            let expected = if k == k0 || k == n - k0 {
                n as f64 / 2.0
            } else {
                0.0
            };
            assert!(
                (re[k] - expected).abs() < 1e-9 && im[k].abs() < 1e-9,
                "bin {k}: {} {} vs {expected}",
                re[k],
                im[k]
            );
        }
        transform(&mut re, &mut im, true);
        for (i, value) in re.iter().enumerate() {
            let expected =
                n as f64 * libm::cos(2.0 * std::f64::consts::PI * (k0 * i) as f64 / n as f64);
            assert!(
                (value - expected).abs() < 1e-9,
                "sample {i}: {value} vs {expected}"
            );
        }
    }
}
