//! The GLODS poll step (Custódio & Madeira 2015, §2.1; paper §5.2 and Figure 21): trial
//! points y + α d around a poll centre along a positive spanning set D, either the 2n
//! coordinate directions [I, −I] or a rotated orthonormal basis [H, −H] (H a Householder
//! reflection of a random unit vector). Trial points outside [0,1]^n are not evaluated.

use rand_chacha::ChaCha8Rng;

use super::config::PollDirections;
use super::search::uniform;

/// The positive spanning set D, as 2n unit vectors in the order d_1 … d_n, −d_1 … −d_n.
pub fn directions(dimension: usize, kind: PollDirections, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    let basis: Vec<Vec<f64>> = match kind {
        PollDirections::Coordinate => {
            (0..dimension).map(|i| (0..dimension).map(|j| if i == j { 1.0 } else { 0.0 }).collect()).collect()
        }
        PollDirections::Rotated => {
            // v ~ N(0, I) by Box–Muller, normalised; H = I − 2 v vᵀ is orthogonal.
            let mut v: Vec<f64> = (0..dimension)
                .map(|_| {
                    let u1 = 1.0 - uniform(rng); // (0, 1]
                    let u2 = uniform(rng);
                    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
                })
                .collect();
            let norm = v.iter().map(|c| c * c).sum::<f64>().sqrt();
            if norm > 0.0 {
                v.iter_mut().for_each(|c| *c /= norm);
            } else {
                v[0] = 1.0;
            }
            (0..dimension)
                .map(|i| (0..dimension).map(|j| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j]).collect())
                .collect()
        }
    };
    let mut set = basis.clone();
    set.extend(basis.into_iter().map(|d| d.into_iter().map(|c| -c).collect::<Vec<f64>>()));
    set
}

/// The poll points y + α d that lie inside [0,1]^n, in the order of D.
pub fn poll_points(centre: &[f64], step: f64, directions: &[Vec<f64>]) -> Vec<Vec<f64>> {
    directions
        .iter()
        .map(|d| centre.iter().zip(d).map(|(c, di)| c + step * di).collect::<Vec<f64>>())
        .filter(|p| p.iter().all(|&c| (0.0..=1.0).contains(&c)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;

    /// Hand-worked (Figure 21, n = 2): around (0.5, 0.5) with α = 0.1 the poll set is
    /// (0.6, 0.5), (0.5, 0.6), (0.4, 0.5), (0.5, 0.4).
    #[test]
    fn coordinate_poll_around_the_centre() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let d = directions(2, PollDirections::Coordinate, &mut rng);
        let points = poll_points(&[0.5, 0.5], 0.1, &d);
        let expected = [[0.6, 0.5], [0.5, 0.6], [0.4, 0.5], [0.5, 0.4]];
        assert_eq!(points.len(), 4);
        for (p, e) in points.iter().zip(expected) {
            assert!((p[0] - e[0]).abs() < 1e-15 && (p[1] - e[1]).abs() < 1e-15, "{p:?} vs {e:?}");
        }
    }

    /// At the vertex (0, 0) only the two inward directions stay in the box.
    #[test]
    fn poll_points_outside_the_box_are_dropped() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let d = directions(2, PollDirections::Coordinate, &mut rng);
        let points = poll_points(&[0.0, 0.0], 0.25, &d);
        assert_eq!(points, vec![vec![0.25, 0.0], vec![0.0, 0.25]]);
    }

    /// The rotated basis is orthonormal: HᵀH = I to rounding, and D = [H, −H].
    #[test]
    fn rotated_directions_are_orthonormal() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let d = directions(4, PollDirections::Rotated, &mut rng);
        assert_eq!(d.len(), 8);
        for i in 0..4 {
            for j in 0..4 {
                let dot: f64 = d[i].iter().zip(&d[j]).map(|(a, b)| a * b).sum();
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((dot - expected).abs() < 1e-12, "d{i}·d{j} = {dot}, expected {expected}");
            }
            for k in 0..4 {
                assert_eq!(d[i + 4][k], -d[i][k]);
            }
        }
    }
}
