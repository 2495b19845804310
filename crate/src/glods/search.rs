//! The GLODS search step (Custódio & Madeira 2015, §2.1; paper §5.2 and Figure 20): point
//! generators in the normalised box [0,1]^n.
//!
//! - 2^n-centres: call 0 gives the centre of the box and its 2^n vertices (level 0, Figure 20
//!   a); call 1 the 2^n centres of the half-size sub-boxes, coordinates 1/4 and 3/4 (level 1,
//!   Figure 20 b); level g ≥ 2 has the 2^(g n) centres (2k + 1)/2^(g+1) of the boxes of side
//!   2^-g, visited 2^n at a time, one point in each half-box of the first level, so every call
//!   is spread over the whole box (Figure 20 c). A level is finished before the next begins.
//!   The group of level g is chosen by a counter whose base-2^n digits give the offset bits
//!   from the most significant down: coarse spread first, then the gaps in between.
//! - Random: uniform points from the seeded ChaCha8 generator.
//! - Latin hypercube: one point in each of the `m` strata of every coordinate.
//! - Halton: radical inverses in the first n prime bases, index 1, 2, … continued across calls.
//! - Sobol: Antonov–Saleev (Gray-code) construction with the Joe–Kuo direction numbers
//!   (new-joe-kuo-6.21201, dimensions 1–16), the origin skipped, continued across calls.

use rand_chacha::ChaCha8Rng;
use rand_core::RngCore;
use serde::{Deserialize, Serialize};

/// Largest number of variables for the Sobol sequence (size of the direction-number table).
pub const SOBOL_MAX_DIMENSION: usize = 16;

/// Joe–Kuo direction numbers for dimensions 2..=16: (degree s, coefficients a, initial m_k).
const SOBOL_PRIMITIVES: [(u32, u32, &[u32]); SOBOL_MAX_DIMENSION - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
];

const SOBOL_BITS: u32 = 32;

/// Uniform f64 in [0, 1) from 53 random bits.
pub(crate) fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Where every generator stands; serialised with the optimiser so a resumed run continues
/// the same sequences.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SearchProgress {
    /// Calls of the 2^n-centres search made so far at earlier levels are implied by `level`.
    pub level: u32,
    /// Next group of 2^n points within `level` (levels ≥ 2).
    pub group: u64,
    /// Next Halton index (starts at 1).
    pub halton_index: u64,
    /// Next Sobol index (0 is the origin, skipped) and the Gray-code state of the last point.
    pub sobol_index: u64,
    pub sobol_state: Vec<u32>,
}

/// Two to the power n, as the number of vertices of the box.
fn vertex_count(dimension: usize) -> u64 {
    1u64 << dimension
}

/// The next call of the 2^n-centres search (see the module docs).
pub fn two_n_centres(dimension: usize, progress: &mut SearchProgress) -> Vec<Vec<f64>> {
    let corners = vertex_count(dimension);
    let mut points = Vec::new();
    if progress.level == 0 {
        points.push(vec![0.5; dimension]);
        for vertex in 0..corners {
            points.push((0..dimension).map(|i| ((vertex >> i) & 1) as f64).collect());
        }
        progress.level = 1;
        progress.group = 0;
        return points;
    }
    let level = progress.level;
    // Boxes of side 2^-level: per axis 2^level centres; the group fixes the offset (the low
    // level-1 bits of the per-axis index), the 2^n points of a group take both halves.
    let offset_bits = level - 1;
    let half = 1u64 << offset_bits; // indices per half-axis
    let denominator = (1u64 << (level + 1)) as f64;
    let mut offsets = vec![0u64; dimension];
    let mut counter = progress.group;
    for digit_position in 0..offset_bits {
        // Base-2^n digit `digit_position` of the group counter gives bit
        // (offset_bits - 1 - digit_position) of every axis's offset.
        for (axis, offset) in offsets.iter_mut().enumerate() {
            let bit = (counter >> axis) & 1;
            *offset |= bit << (offset_bits - 1 - digit_position);
        }
        counter >>= dimension;
    }
    for corner in 0..corners {
        points.push(
            (0..dimension)
                .map(|axis| {
                    let index = offsets[axis] + ((corner >> axis) & 1) * half;
                    (2 * index + 1) as f64 / denominator
                })
                .collect(),
        );
    }
    // Groups in this level: 2^(n (level - 1)); move to the next level after the last one.
    let groups_in_level = 1u64.checked_shl((dimension as u32).saturating_mul(offset_bits));
    progress.group += 1;
    if let Some(total) = groups_in_level {
        if dimension as u32 * offset_bits < 64 && progress.group >= total {
            progress.level += 1;
            progress.group = 0;
        }
    }
    points
}

/// `count` uniform random points.
pub fn random_points(dimension: usize, count: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    (0..count)
        .map(|_| (0..dimension).map(|_| uniform(rng)).collect())
        .collect()
}

/// A Latin hypercube of `count` points: each coordinate has exactly one point in each of the
/// `count` strata [k/count, (k+1)/count).
pub fn latin_hypercube(dimension: usize, count: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    let mut points = vec![vec![0.0; dimension]; count];
    for axis in 0..dimension {
        let mut strata: Vec<usize> = (0..count).collect();
        // Fisher–Yates shuffle.
        for i in (1..count).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            strata.swap(i, j);
        }
        for (point, &stratum) in points.iter_mut().zip(&strata) {
            point[axis] = (stratum as f64 + uniform(rng)) / count as f64;
        }
    }
    points
}

/// The first `count` primes.
fn first_primes(count: usize) -> Vec<u64> {
    let mut primes = Vec::with_capacity(count);
    let mut candidate = 2u64;
    while primes.len() < count {
        if primes
            .iter()
            .take_while(|&&p| p * p <= candidate)
            .all(|&p| !candidate.is_multiple_of(p))
        {
            primes.push(candidate);
        }
        candidate += 1;
    }
    primes
}

/// Radical inverse of `index` in `base` (van der Corput).
pub fn radical_inverse(mut index: u64, base: u64) -> f64 {
    let mut value = 0.0;
    let mut scale = 1.0 / base as f64;
    while index > 0 {
        value += (index % base) as f64 * scale;
        index /= base;
        scale /= base as f64;
    }
    value
}

/// The next `count` Halton points.
pub fn halton(dimension: usize, count: usize, progress: &mut SearchProgress) -> Vec<Vec<f64>> {
    let bases = first_primes(dimension);
    if progress.halton_index == 0 {
        progress.halton_index = 1;
    }
    let mut points = Vec::with_capacity(count);
    for _ in 0..count {
        let index = progress.halton_index;
        points.push(bases.iter().map(|&b| radical_inverse(index, b)).collect());
        progress.halton_index += 1;
    }
    points
}

/// Direction numbers v_{j,k} (scaled by 2^32) for the first `dimension` Sobol coordinates.
fn sobol_directions(dimension: usize) -> Vec<[u32; SOBOL_BITS as usize]> {
    let mut table = Vec::with_capacity(dimension);
    let mut first = [0u32; SOBOL_BITS as usize];
    for (k, v) in first.iter_mut().enumerate() {
        *v = 1u32 << (SOBOL_BITS - 1 - k as u32);
    }
    table.push(first);
    for &(degree, coefficients, initial) in
        SOBOL_PRIMITIVES.iter().take(dimension.saturating_sub(1))
    {
        let s = degree as usize;
        let mut v = [0u32; SOBOL_BITS as usize];
        for k in 0..SOBOL_BITS as usize {
            if k < s {
                v[k] = initial[k] << (SOBOL_BITS - 1 - k as u32);
            } else {
                let mut value = v[k - s] ^ (v[k - s] >> s);
                for bit in 1..s {
                    if (coefficients >> (s - 1 - bit)) & 1 == 1 {
                        value ^= v[k - bit];
                    }
                }
                v[k] = value;
            }
        }
        table.push(v);
    }
    table
}

/// The next `count` Sobol points (the origin, index 0, is skipped).
pub fn sobol(dimension: usize, count: usize, progress: &mut SearchProgress) -> Vec<Vec<f64>> {
    let directions = sobol_directions(dimension);
    if progress.sobol_state.len() != dimension {
        progress.sobol_state = vec![0; dimension];
        progress.sobol_index = 0;
    }
    let scale = 1.0 / (1u64 << SOBOL_BITS) as f64;
    let mut points = Vec::with_capacity(count);
    while points.len() < count {
        // Gray code: point i+1 = point i XOR v[c], c = index of the lowest zero bit of i.
        let c = (!progress.sobol_index).trailing_zeros().min(SOBOL_BITS - 1) as usize;
        for (state, v) in progress.sobol_state.iter_mut().zip(&directions) {
            *state ^= v[c];
        }
        progress.sobol_index += 1;
        points.push(
            progress
                .sobol_state
                .iter()
                .map(|&s| s as f64 * scale)
                .collect(),
        );
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;

    /// Paper §5.2, Figure 20 (n = 2): (a) the centre and the four vertices, (b) the centres of
    /// the four quadrants, (c) one centre of the sixteen level-2 boxes in each quadrant.
    #[test]
    fn two_n_centres_for_two_variables_match_figure_20() {
        let mut progress = SearchProgress::default();
        let level0 = two_n_centres(2, &mut progress);
        let expected0 = vec![
            vec![0.5, 0.5],
            vec![0.0, 0.0],
            vec![1.0, 0.0],
            vec![0.0, 1.0],
            vec![1.0, 1.0],
        ];
        assert_eq!(level0, expected0, "level 0: centre and vertices");
        let level1 = two_n_centres(2, &mut progress);
        let expected1 = vec![
            vec![0.25, 0.25],
            vec![0.75, 0.25],
            vec![0.25, 0.75],
            vec![0.75, 0.75],
        ];
        assert_eq!(level1, expected1, "level 1: quadrant centres");
        let level2 = two_n_centres(2, &mut progress);
        let expected2 = vec![
            vec![0.125, 0.125],
            vec![0.625, 0.125],
            vec![0.125, 0.625],
            vec![0.625, 0.625],
        ];
        assert_eq!(
            level2, expected2,
            "level 2, first call: one sub-box centre per quadrant"
        );
        // The four calls of level 2 together give all 16 centres (2k+1)/8, each once.
        let mut all: Vec<Vec<f64>> = level2;
        for _ in 0..3 {
            all.extend(two_n_centres(2, &mut progress));
        }
        let mut keys: Vec<(u64, u64)> = all
            .iter()
            .map(|p| ((p[0] * 8.0) as u64, (p[1] * 8.0) as u64))
            .collect();
        keys.sort();
        keys.dedup();
        assert_eq!(
            keys.len(),
            16,
            "level 2 visits 16 distinct centres: {all:?}"
        );
        assert!(
            all.iter()
                .all(|p| p.iter().all(|&c| ((c * 8.0) as u64) % 2 == 1)),
            "odd eighths only: {all:?}"
        );
        assert_eq!(progress.level, 3, "level 2 finished after four calls");
    }

    /// glods.md: for n = 4, 17 points on the first call and 16 on each later one.
    #[test]
    fn two_n_centres_counts_for_four_variables() {
        let mut progress = SearchProgress::default();
        assert_eq!(two_n_centres(4, &mut progress).len(), 17);
        for _ in 0..20 {
            assert_eq!(two_n_centres(4, &mut progress).len(), 16);
        }
    }

    #[test]
    fn latin_hypercube_has_one_point_per_stratum() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let points = latin_hypercube(3, 10, &mut rng);
        for axis in 0..3 {
            let mut strata: Vec<usize> = points.iter().map(|p| (p[axis] * 10.0) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..10).collect::<Vec<_>>(), "axis {axis}");
        }
    }

    /// Halton in bases 2 and 3: 1/2, 1/4, 3/4 and 1/3, 2/3, 1/9 (van der Corput by hand).
    #[test]
    fn halton_first_points() {
        let mut progress = SearchProgress::default();
        let points = halton(2, 3, &mut progress);
        let expected = [[0.5, 1.0 / 3.0], [0.25, 2.0 / 3.0], [0.75, 1.0 / 9.0]];
        for (p, e) in points.iter().zip(expected) {
            assert!(
                (p[0] - e[0]).abs() < 1e-15 && (p[1] - e[1]).abs() < 1e-15,
                "{p:?} vs {e:?}"
            );
        }
    }

    /// Points 1..8 of the unscrambled Sobol sequence in 3 dimensions as SciPy 1.x
    /// `scipy.stats.qmc.Sobol(d=3, scramble=False).random(8)[1:]` prints them (same Joe–Kuo
    /// direction numbers, same Gray-code order).
    #[test]
    fn sobol_matches_scipy_reference_points() {
        let mut progress = SearchProgress::default();
        let points = sobol(3, 7, &mut progress);
        let expected = [
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        for (p, e) in points.iter().zip(expected) {
            assert_eq!(
                p.as_slice(),
                e.as_slice(),
                "sobol point {p:?} vs scipy {e:?}"
            );
        }
    }

    /// Points 100 and 255 in all 16 dimensions, from SciPy 1.17
    /// `qmc.Sobol(d=16, scramble=False).random(256)[[100, 255]]`: exercises every entry of the
    /// direction-number table, degrees 1 to 6.
    #[test]
    fn sobol_sixteen_dimensions_match_scipy() {
        let expected_100 = [
            0.4140625, 0.2578125, 0.7734375, 0.7265625, 0.8828125, 0.7421875, 0.0234375, 0.4765625,
            0.6328125, 0.6953125, 0.4609375, 0.6796875, 0.4765625, 0.8515625, 0.3203125, 0.4921875,
        ];
        let expected_255 = [
            0.00390625, 0.99609375, 0.76953125, 0.57421875, 0.61328125, 0.98046875, 0.88671875,
            0.17578125, 0.44140625, 0.35546875, 0.13671875, 0.16796875, 0.19921875, 0.63671875,
            0.61328125, 0.51953125,
        ];
        let mut progress = SearchProgress::default();
        let points = sobol(16, 255, &mut progress);
        assert_eq!(points[99].as_slice(), expected_100.as_slice(), "point 100");
        assert_eq!(points[254].as_slice(), expected_255.as_slice(), "point 255");
    }
}
