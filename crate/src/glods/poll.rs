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
        PollDirections::Coordinate => (0..dimension)
            .map(|i| {
                (0..dimension)
                    .map(|j| if i == j { 1.0 } else { 0.0 })
                    .collect()
            })
            .collect(),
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
                .map(|i| {
                    (0..dimension)
                        .map(|j| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j])
                        .collect()
                })
                .collect()
        }
    };
    let mut set = basis.clone();
    set.extend(
        basis
            .into_iter()
            .map(|d| d.into_iter().map(|c| -c).collect::<Vec<f64>>()),
    );
    set
}

/// The poll points y + α d that lie inside [0,1]^n, in the order of D.
pub fn poll_points(centre: &[f64], step: f64, directions: &[Vec<f64>]) -> Vec<Vec<f64>> {
    indexed_poll_points(centre, step, directions, None)
        .into_iter()
        .map(|(_, p)| p)
        .collect()
}

/// The poll points inside [0,1]^n with the index of their direction in D; with `first`, that
/// direction (the last successful one) is polled first and the others keep their order.
pub fn indexed_poll_points(
    centre: &[f64],
    step: f64,
    directions: &[Vec<f64>],
    first: Option<usize>,
) -> Vec<(usize, Vec<f64>)> {
    let mut order: Vec<usize> = (0..directions.len()).collect();
    if let Some(k) = first.filter(|&k| k < directions.len()) {
        order.retain(|&i| i != k);
        order.insert(0, k);
    }
    order
        .into_iter()
        .map(|i| {
            (
                i,
                centre
                    .iter()
                    .zip(&directions[i])
                    .map(|(c, di)| c + step * di)
                    .collect::<Vec<f64>>(),
            )
        })
        .filter(|(_, p)| p.iter().all(|&c| (0.0..=1.0).contains(&c)))
        .collect()
}

/// The minimiser of the diagonal quadratic model through a failed poll (Custódio & Vicente's
/// use of poll-set information to build a model search): along each pair ±d_i the parabola
/// through f(y − α d_i), f(y), f(y + α d_i) has its vertex at
/// t_i = α (f₋ − f₊) / (2 (f₊ − 2 f + f₋)); the model point is y + Σ t_i d_i, clipped to the
/// box. Pairs with a value missing (outside the box, failed) or without positive curvature
/// contribute nothing; each |t_i| is at most α; None when no pair contributes.
pub fn diagonal_model_point(
    centre: &[f64],
    value: f64,
    step: f64,
    directions: &[Vec<f64>],
    lookup: impl Fn(&[f64]) -> Option<f64>,
) -> Option<Vec<f64>> {
    let n = centre.len();
    if directions.len() != 2 * n {
        return None;
    }
    let mut point = centre.to_vec();
    let mut moved = false;
    for i in 0..n {
        let plus: Vec<f64> = centre
            .iter()
            .zip(&directions[i])
            .map(|(c, di)| c + step * di)
            .collect();
        let minus: Vec<f64> = centre
            .iter()
            .zip(&directions[i + n])
            .map(|(c, di)| c + step * di)
            .collect();
        let (Some(f_plus), Some(f_minus)) = (lookup(&plus), lookup(&minus)) else {
            continue;
        };
        let curvature = f_plus - 2.0 * value + f_minus;
        // Curvature lost in rounding is no curvature.
        let scale = f_plus.abs() + value.abs() + f_minus.abs();
        if !(f_plus.is_finite() && f_minus.is_finite() && curvature > 1e-12 * scale) {
            continue;
        }
        // The vertex, kept within the poll step (a trust region of radius α per pair).
        let t = (step * (f_minus - f_plus) / (2.0 * curvature)).clamp(-step, step);
        if t != 0.0 && t.is_finite() {
            for (p, d) in point.iter_mut().zip(&directions[i]) {
                *p += t * d;
            }
            moved = true;
        }
    }
    if !moved {
        return None;
    }
    point.iter_mut().for_each(|p| *p = p.clamp(0.0, 1.0));
    Some(point)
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
            assert!(
                (p[0] - e[0]).abs() < 1e-15 && (p[1] - e[1]).abs() < 1e-15,
                "{p:?} vs {e:?}"
            );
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

    /// Hand-worked: f(y) = (y1 − 0.53)² + 2 (y2 − 0.46)² is its own diagonal quadratic model,
    /// so the model point through the poll set around (0.5, 0.5) with α = 0.1 is the minimiser.
    #[test]
    fn diagonal_model_recovers_a_separable_quadratic() {
        let f = |y: &[f64]| (y[0] - 0.53).powi(2) + 2.0 * (y[1] - 0.46).powi(2);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let d = directions(2, PollDirections::Coordinate, &mut rng);
        let centre = [0.5, 0.5];
        let point = diagonal_model_point(&centre, f(&centre), 0.1, &d, |y| Some(f(y)))
            .expect("model point");
        assert!(
            (point[0] - 0.53).abs() < 1e-12 && (point[1] - 0.46).abs() < 1e-12,
            "{point:?} vs (0.53, 0.46)"
        );
        // Without curvature (a plane) there is no model point.
        assert_eq!(
            diagonal_model_point(&centre, 0.0, 0.1, &d, |y| Some(y[0] + y[1] - 1.0)),
            None
        );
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
                assert!(
                    (dot - expected).abs() < 1e-12,
                    "d{i}·d{j} = {dot}, expected {expected}"
                );
            }
            for k in 0..4 {
                assert_eq!(d[i + 4][k], -d[i][k]);
            }
        }
    }
}
