//! The quadratic-model search point: a full quadratic q(y) = c + gᵀs + ½ sᵀHs, s = (y − y*)/δ,
//! fitted by least squares to the evaluated points nearest the best point y* (regression
//! models of Conn, Scheinberg & Vicente, *Introduction to Derivative-Free Optimization*,
//! SIAM 2009, ch. 4; used as the search step of direct search by Custódio, Rocha & Vicente,
//! Comput. Optim. Appl. 45 (2010) and by NOMAD's quadratic model search), minimised within
//! the ball of the fitted points and the box. It captures the coupling between variables that
//! the diagonal model of the poll set cannot (a rotated valley, a non-separable quadratic).
//!
//! Decisions: the 2p nearest points (p = (n+1)(n+2)/2 coefficients; at least p + 1) with a
//! ridge of 1e-8 of the normal matrix's mean diagonal; the minimiser is the Newton point when
//! H is positive definite, projected into the region, refined by compass search on q; only
//! +, ×, / and √, so native and wasm propose the same bits.

use nalgebra::{DMatrix, DVector};

fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum()
}

/// Number of coefficients of a quadratic in n variables.
pub fn coefficient_count(n: usize) -> usize {
    (n + 1) * (n + 2) / 2
}

fn features(s: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.push(1.0);
    out.extend_from_slice(s);
    for k in 0..s.len() {
        out.push(0.5 * s[k] * s[k]);
        for l in k + 1..s.len() {
            out.push(s[k] * s[l]);
        }
    }
}

struct Quadratic {
    coefficients: Vec<f64>,
}

impl Quadratic {
    fn value(&self, s: &[f64], scratch: &mut Vec<f64>) -> f64 {
        features(s, scratch);
        scratch
            .iter()
            .zip(&self.coefficients)
            .map(|(a, b)| a * b)
            .sum()
    }
}

/// The minimiser of the regression quadratic around `points[best]` (normalised coordinates),
/// at least `min_distance` from every point of `all_points`; None with fewer than p + 1 finite
/// points, a singular fit or no predicted decrease.
pub fn quadratic_model_point(
    points: &[Vec<f64>],
    values: &[f64],
    best: usize,
    all_points: &[Vec<f64>],
    min_distance: f64,
) -> Option<Vec<f64>> {
    let centre = points.get(best)?;
    let n = centre.len();
    let p = coefficient_count(n);
    if points.len() < p + 1 {
        return None;
    }
    let mut order: Vec<usize> = (0..points.len()).collect();
    let distances: Vec<f64> = points.iter().map(|y| squared_distance(y, centre)).collect();
    order.sort_by(|&a, &b| distances[a].total_cmp(&distances[b]).then(a.cmp(&b)));
    order.truncate((2 * p).min(points.len()));
    let radius = order
        .iter()
        .map(|&i| distances[i])
        .fold(0.0, f64::max)
        .sqrt();
    if !(radius > 0.0) {
        return None;
    }
    // Values relative to the best, scaled by their spread, so the ridge is scale-free.
    let f_best = values[best];
    let spread = order
        .iter()
        .map(|&i| (values[i] - f_best).abs())
        .fold(0.0, f64::max);
    if !(spread > 0.0 && spread.is_finite()) {
        return None;
    }
    let mut normal = DMatrix::<f64>::zeros(p, p);
    let mut rhs = DVector::<f64>::zeros(p);
    let mut row = Vec::with_capacity(p);
    for &i in &order {
        let s: Vec<f64> = points[i]
            .iter()
            .zip(centre)
            .map(|(y, c)| (y - c) / radius)
            .collect();
        features(&s, &mut row);
        let target = (values[i] - f_best) / spread;
        for a in 0..p {
            rhs[a] += row[a] * target;
            for b in 0..p {
                normal[(a, b)] += row[a] * row[b];
            }
        }
    }
    let ridge = 1e-10 * (0..p).map(|a| normal[(a, a)]).sum::<f64>() / p as f64;
    for a in 0..p {
        normal[(a, a)] += ridge;
    }
    let coefficients = normal.cholesky()?.solve(&rhs);
    if coefficients.iter().any(|c| !c.is_finite()) {
        return None;
    }
    let model = Quadratic {
        coefficients: coefficients.iter().copied().collect(),
    };
    // Region: |s| ≤ 1 componentwise and the box [0, 1]^n.
    let lower: Vec<f64> = centre
        .iter()
        .map(|c| ((0.0 - c) / radius).max(-1.0))
        .collect();
    let upper: Vec<f64> = centre
        .iter()
        .map(|c| ((1.0 - c) / radius).min(1.0))
        .collect();
    let project = |s: &mut Vec<f64>| {
        for k in 0..n {
            s[k] = s[k].clamp(lower[k], upper[k]);
        }
    };
    let mut scratch = Vec::with_capacity(p);
    let mut start = vec![0.0; n];
    if let Some(newton) = newton_point(&model.coefficients, n) {
        let mut s = newton;
        project(&mut s);
        if model.value(&s, &mut scratch) < model.value(&start, &mut scratch) {
            start = s;
        }
    }
    // Compass search on q in the region.
    let mut s = start;
    let mut q = model.value(&s, &mut scratch);
    let mut step = 0.25;
    let mut evaluations = 0;
    while step >= 1e-7 && evaluations < 4000 {
        let mut improved = false;
        for k in 0..n {
            for sign in [1.0, -1.0] {
                let mut trial = s.clone();
                trial[k] = (trial[k] + sign * step).clamp(lower[k], upper[k]);
                evaluations += 1;
                let value = model.value(&trial, &mut scratch);
                if value < q {
                    s = trial;
                    q = value;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    if !(q < 0.0) {
        return None;
    }
    let y: Vec<f64> = centre
        .iter()
        .zip(&s)
        .map(|(c, sk)| (c + radius * sk).clamp(0.0, 1.0))
        .collect();
    let nearest = all_points
        .iter()
        .map(|a| squared_distance(a, &y))
        .fold(f64::INFINITY, f64::min)
        .sqrt();
    (nearest >= min_distance).then_some(y)
}

/// −H⁻¹g when H is positive definite.
fn newton_point(coefficients: &[f64], n: usize) -> Option<Vec<f64>> {
    let gradient = DVector::from_iterator(n, coefficients[1..=n].iter().copied());
    let mut hessian = DMatrix::<f64>::zeros(n, n);
    let mut index = n + 1;
    for k in 0..n {
        hessian[(k, k)] = coefficients[index];
        index += 1;
        for l in k + 1..n {
            hessian[(k, l)] = coefficients[index];
            hessian[(l, k)] = coefficients[index];
            index += 1;
        }
    }
    let step = hessian.cholesky()?.solve(&(-gradient));
    step.iter()
        .all(|v| v.is_finite())
        .then(|| step.iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a non-separable quadratic (a rotated, ill-conditioned bowl with its minimum at
    /// (0.3, 0.7, 0.45)), sampled at 2p scattered points, the model is exact and its
    /// minimiser is the bowl's minimum to rounding.
    #[test]
    fn the_model_point_of_a_rotated_quadratic_is_its_minimum() {
        let minimum = [0.3, 0.7, 0.45];
        let bowl = |y: &[f64]| {
            let d: Vec<f64> = y.iter().zip(&minimum).map(|(a, b)| a - b).collect();
            5.0 + 10.0 * (d[0] + d[1]).powi(2)
                + (d[0] - d[1]).powi(2)
                + 3.0 * (d[2] - 0.5 * d[0]).powi(2)
        };
        let mut points = Vec::new();
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..20 {
            points.push(vec![next(), next(), next()]);
        }
        let values: Vec<f64> = points.iter().map(|y| bowl(y)).collect();
        let best = (0..values.len())
            .min_by(|&a, &b| values[a].total_cmp(&values[b]))
            .unwrap();
        let y =
            quadratic_model_point(&points, &values, best, &points, 1e-6).expect("a model point");
        for (a, b) in y.iter().zip(&minimum) {
            assert!(
                (a - b).abs() < 1e-6,
                "model point {y:?}, minimum {minimum:?}"
            );
        }
    }

    #[test]
    fn too_few_points_give_no_model_point() {
        let points = vec![
            vec![0.1, 0.2],
            vec![0.3, 0.1],
            vec![0.5, 0.5],
            vec![0.9, 0.2],
            vec![0.4, 0.8],
        ];
        let values = vec![1.0, 2.0, 0.5, 3.0, 2.5];
        assert!(quadratic_model_point(&points, &values, 2, &points, 1e-6).is_none());
    }
}
