//! The quadratic-model search point: a full quadratic q(y) = c + gᵀs + ½ sᵀHs, s = (y − y*)/δ,
//! fitted by least squares to the evaluated points nearest the best point y* (regression
//! models of Conn, Scheinberg & Vicente, *Introduction to Derivative-Free Optimization*,
//! SIAM 2009, ch. 4; used as the search step of direct search by Custódio, Rocha & Vicente,
//! Comput. Optim. Appl. 45 (2010) and by NOMAD's quadratic model search), minimised within
//! the ball of the fitted points and the box. It captures the coupling between variables that
//! the diagonal model of the poll set cannot (a rotated valley, a non-separable quadratic).
//!
//! The trust-region form (`trust_region_point`) takes the minimiser within a given ∞-norm
//! radius instead, and with n + 2 … p points interpolates with the least-Frobenius-norm
//! Hessian (Conn, Scheinberg & Vicente §5.3, the models of Powell's NEWUOA and BOBYQA), so it
//! acts before a full quadratic is determined; the optimiser adapts the radius.
//!
//! The least-change form (`least_change_point`) is the model of Powell's NEWUOA and BOBYQA
//! proper: it interpolates the m nearest points with the Hessian that differs least from the
//! previous model's, so curvature learnt from earlier points is kept while too few points
//! exist for a full quadratic (Powell, *Math. Program.* 100 (2004) 183–215; the optimiser uses
//! it in five or more variables, m = 3n + 1).
//!
//! Decisions: the 2p nearest points (p = (n+1)(n+2)/2 coefficients) with a ridge of 1e-10 of
//! the normal matrix's mean diagonal; the minimiser is the Newton point when H is positive
//! definite, projected into the region, refined by compass search on q; only +, ×, / and √
//! (and an LU solve), so native and wasm propose the same bits.

use super::merge::squared_distance;
use nalgebra::{DMatrix, DVector};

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
    let n = points.get(best)?.len();
    if points.len() < coefficient_count(n) + 1 {
        return None;
    }
    let fit = Fit::new(points, values, best)?;
    let (y, _) = fit.minimise(fit.radius, all_points, min_distance)?;
    Some(y)
}

/// The trust-region step from `points[best]`: the minimiser of the quadratic model within
/// `|y − y*|∞ ≤ trust_radius` and the box, at least `min_distance` from every evaluated point,
/// with the decrease of f the model predicts for it. The model is the regression quadratic of
/// the 2p nearest points once more than p points exist, and with n + 2 … p points the
/// interpolating quadratic of least Frobenius norm of its Hessian (Conn, Scheinberg & Vicente
/// §5.3; Powell's NEWUOA / BOBYQA models), so the steps start before a full quadratic can be
/// determined.
pub fn trust_region_point(
    points: &[Vec<f64>],
    values: &[f64],
    best: usize,
    trust_radius: f64,
    all_points: &[Vec<f64>],
    min_distance: f64,
) -> Option<(Vec<f64>, f64)> {
    let n = points.get(best)?.len();
    if points.len() < n + 2 {
        return None;
    }
    let fit = Fit::new(points, values, best)?;
    fit.minimise(trust_radius, all_points, min_distance)
}

/// The trust-region step of the least-change model from `points[best]`: the quadratic through
/// the `count` points nearest the best (at least n + 2, at most p) whose Hessian differs least
/// in Frobenius norm from `prior` (n × n, row major, normalised coordinates and units of f;
/// empty for none), minimised within `|y − y*|∞ ≤ trust_radius` and the box as
/// [`trust_region_point`] does. Returns the step, the decrease the model predicts and the
/// model's Hessian (the next prior); None as [`trust_region_point`].
pub fn least_change_point(
    points: &[Vec<f64>],
    values: &[f64],
    best: usize,
    count: usize,
    prior: &[f64],
    trust_radius: f64,
    all_points: &[Vec<f64>],
    min_distance: f64,
) -> Option<(Vec<f64>, f64, Vec<f64>)> {
    let n = points.get(best)?.len();
    if points.len() < n + 2 {
        return None;
    }
    let count = count.clamp(n + 2, coefficient_count(n));
    let fit = Fit::least_change(points, values, best, count, prior)?;
    let hessian = fit.hessian();
    let (y, predicted) = fit.minimise(trust_radius, all_points, min_distance)?;
    Some((y, predicted, hessian))
}

/// A quadratic fitted around the best point, in s = (y − y*)/radius and f' = (f − f*)/spread.
struct Fit {
    model: Quadratic,
    centre: Vec<f64>,
    radius: f64,
    spread: f64,
}

impl Fit {
    fn new(points: &[Vec<f64>], values: &[f64], best: usize) -> Option<Fit> {
        let p = coefficient_count(points.get(best)?.len());
        let near = Neighbourhood::new(points, values, best, 2 * p)?;
        let coefficients = if near.scaled.len() > p {
            regression(&near.scaled, &near.targets, p)?
        } else {
            least_frobenius_interpolation(&near.scaled, &near.targets)?
        };
        near.into_fit(coefficients)
    }

    /// The least-change model through the `count` nearest points (n + 2 ≤ count ≤ p): the
    /// least-Frobenius interpolation of what the prior quadratic ½ sᵀ H₀ s leaves, plus H₀.
    fn least_change(
        points: &[Vec<f64>],
        values: &[f64],
        best: usize,
        count: usize,
        prior: &[f64],
    ) -> Option<Fit> {
        let n = points.get(best)?.len();
        let mut near = Neighbourhood::new(points, values, best, count)?;
        // The prior in the model's coordinates: s = (y − y*)/radius, f' = (f − f*)/spread.
        let scale = near.radius * near.radius / near.spread;
        let prior: Vec<f64> = if prior.len() == n * n {
            prior.iter().map(|h| h * scale).collect()
        } else {
            vec![0.0; n * n]
        };
        for (s, target) in near.scaled.iter().zip(near.targets.iter_mut()) {
            let mut curvature = 0.0;
            for k in 0..n {
                for l in 0..n {
                    curvature += s[k] * prior[k * n + l] * s[l];
                }
            }
            *target -= 0.5 * curvature;
        }
        let mut coefficients = least_frobenius_interpolation(&near.scaled, &near.targets)?;
        let mut index = n + 1;
        for k in 0..n {
            for l in k..n {
                coefficients[index] += prior[k * n + l];
                index += 1;
            }
        }
        near.into_fit(coefficients)
    }

    /// The model's Hessian in normalised coordinates and units of f (n × n, row major).
    fn hessian(&self) -> Vec<f64> {
        let n = self.centre.len();
        let scale = self.spread / (self.radius * self.radius);
        let mut hessian = vec![0.0; n * n];
        let mut index = n + 1;
        for k in 0..n {
            for l in k..n {
                let h = self.model.coefficients[index] * scale;
                hessian[k * n + l] = h;
                hessian[l * n + k] = h;
                index += 1;
            }
        }
        hessian
    }

    /// The model's minimiser within `|y − y*|∞ ≤ half_width` and the box; with its predicted
    /// decrease in units of f. None without a predicted decrease or too close to a point.
    fn minimise(
        &self,
        half_width: f64,
        all_points: &[Vec<f64>],
        min_distance: f64,
    ) -> Option<(Vec<f64>, f64)> {
        let (centre, radius, n) = (&self.centre, self.radius, self.centre.len());
        let model = &self.model;
        let width = half_width / radius;
        // Region: |s| ≤ width componentwise and the box [0, 1]^n.
        let lower: Vec<f64> = centre
            .iter()
            .map(|c| ((0.0 - c) / radius).max(-width))
            .collect();
        let upper: Vec<f64> = centre
            .iter()
            .map(|c| ((1.0 - c) / radius).min(width))
            .collect();
        let project = |s: &mut Vec<f64>| {
            for k in 0..n {
                s[k] = s[k].clamp(lower[k], upper[k]);
            }
        };
        let mut scratch = Vec::with_capacity(model.coefficients.len());
        let origin = vec![0.0; n];
        let q_origin = model.value(&origin, &mut scratch);
        let mut start = origin;
        if let Some(newton) = newton_point(&model.coefficients, n) {
            let mut s = newton;
            project(&mut s);
            if model.value(&s, &mut scratch) < q_origin {
                start = s;
            }
        }
        // Compass search on q in the region.
        let mut s = start;
        let mut q = model.value(&s, &mut scratch);
        let mut step = 0.25 * width.min(1.0);
        let floor = 1e-7 * width.min(1.0);
        let mut evaluations = 0;
        while step >= floor && evaluations < 4000 {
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
        // The regression's value at the centre is not exactly f*: the decrease is measured
        // from q(0) for the trust region, and below f* for the plain model point.
        if !(q < 0.0 && q < q_origin) {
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
        (nearest >= min_distance).then_some((y, (q_origin - q) * self.spread))
    }
}

/// The points nearest the best, scaled for fitting: s = (y − y*)/radius with radius the
/// distance of the farthest, f' = (f − f*)/spread (values relative to the best, scaled by their
/// spread, so the ridge is scale-free).
struct Neighbourhood {
    centre: Vec<f64>,
    radius: f64,
    spread: f64,
    scaled: Vec<Vec<f64>>,
    targets: Vec<f64>,
}

impl Neighbourhood {
    fn new(points: &[Vec<f64>], values: &[f64], best: usize, count: usize) -> Option<Self> {
        let centre = points.get(best)?.clone();
        let mut order: Vec<usize> = (0..points.len()).collect();
        let distances: Vec<f64> = points
            .iter()
            .map(|y| squared_distance(y, &centre))
            .collect();
        order.sort_by(|&a, &b| distances[a].total_cmp(&distances[b]).then(a.cmp(&b)));
        order.truncate(count.min(points.len()));
        let radius = order
            .iter()
            .map(|&i| distances[i])
            .fold(0.0, f64::max)
            .sqrt();
        if !(radius > 0.0) {
            return None;
        }
        let f_best = values[best];
        let spread = order
            .iter()
            .map(|&i| (values[i] - f_best).abs())
            .fold(0.0, f64::max);
        if !(spread > 0.0 && spread.is_finite()) {
            return None;
        }
        let scaled = order
            .iter()
            .map(|&i| {
                points[i]
                    .iter()
                    .zip(&centre)
                    .map(|(y, c)| (y - c) / radius)
                    .collect()
            })
            .collect();
        let targets = order
            .iter()
            .map(|&i| (values[i] - f_best) / spread)
            .collect();
        Some(Neighbourhood {
            centre,
            radius,
            spread,
            scaled,
            targets,
        })
    }

    fn into_fit(self, coefficients: Vec<f64>) -> Option<Fit> {
        if coefficients.iter().any(|c| !c.is_finite()) {
            return None;
        }
        Some(Fit {
            model: Quadratic { coefficients },
            centre: self.centre,
            radius: self.radius,
            spread: self.spread,
        })
    }
}

/// Least-squares coefficients (p of them) of the features of `scaled` against `targets`, with
/// a ridge of 1e-10 of the normal matrix's mean diagonal.
fn regression(scaled: &[Vec<f64>], targets: &[f64], p: usize) -> Option<Vec<f64>> {
    let mut normal = DMatrix::<f64>::zeros(p, p);
    let mut rhs = DVector::<f64>::zeros(p);
    let mut row = Vec::with_capacity(p);
    for (s, &target) in scaled.iter().zip(targets) {
        features(s, &mut row);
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
    Some(coefficients.iter().copied().collect())
}

/// The quadratic through the m points (n + 2 ≤ m ≤ p) whose Hessian has the least Frobenius
/// norm: H = Σ λ_i s_i s_iᵀ with [A X; Xᵀ 0] [λ; c; g] = [f; 0; 0], A_ij = ½ (s_iᵀ s_j)²,
/// X_i = (1, s_i) (Conn, Scheinberg & Vicente, eq. 5.7). Coefficients in `features` order.
fn least_frobenius_interpolation(scaled: &[Vec<f64>], targets: &[f64]) -> Option<Vec<f64>> {
    let m = scaled.len();
    let n = scaled.first()?.len();
    let size = m + n + 1;
    let mut system = DMatrix::<f64>::zeros(size, size);
    let mut rhs = DVector::<f64>::zeros(size);
    for i in 0..m {
        for j in 0..m {
            let dot: f64 = scaled[i].iter().zip(&scaled[j]).map(|(a, b)| a * b).sum();
            system[(i, j)] = 0.5 * dot * dot;
        }
        system[(i, m)] = 1.0;
        system[(m, i)] = 1.0;
        for k in 0..n {
            system[(i, m + 1 + k)] = scaled[i][k];
            system[(m + 1 + k, i)] = scaled[i][k];
        }
        rhs[i] = targets[i];
    }
    let solution = system.lu().solve(&rhs)?;
    let mut coefficients = Vec::with_capacity(coefficient_count(n));
    coefficients.push(solution[m]);
    coefficients.extend((0..n).map(|k| solution[m + 1 + k]));
    for k in 0..n {
        for l in k..n {
            let h: f64 = (0..m)
                .map(|i| solution[i] * scaled[i][k] * scaled[i][l])
                .sum();
            coefficients.push(h);
        }
    }
    Some(coefficients)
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

    /// `count` points in n variables, uniform in [low, low + width)^n (a seeded LCG).
    fn scattered_points(seed: u64, count: usize, n: usize, low: f64, width: f64) -> Vec<Vec<f64>> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..count)
            .map(|_| (0..n).map(|_| low + width * next()).collect())
            .collect()
    }

    /// The index of the least value (the first of equal ones).
    fn least(values: &[f64]) -> usize {
        (0..values.len())
            .min_by(|&a, &b| values[a].total_cmp(&values[b]))
            .expect("values")
    }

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
        let points = scattered_points(12345, 20, 3, 0.0, 1.0);
        let values: Vec<f64> = points.iter().map(|y| bowl(y)).collect();
        let best = least(&values);
        let y =
            quadratic_model_point(&points, &values, best, &points, 1e-6).expect("a model point");
        for (a, b) in y.iter().zip(&minimum) {
            assert!(
                (a - b).abs() < 1e-6,
                "model point {y:?}, minimum {minimum:?}"
            );
        }
    }

    /// On the 2n + 1 points y* and y* ± h e_k the terms s_k s_l vanish, so the interpolating
    /// quadratics differ only in their off-diagonal Hessian; the least-Frobenius one sets it to
    /// 0 and is therefore a separable bowl itself: its trust-region step (radius large
    /// enough) is the bowl's minimum.
    #[test]
    fn the_least_frobenius_model_of_a_separable_bowl_on_the_coordinate_stencil_is_exact() {
        let minimum = [0.42, 0.55, 0.61];
        let weights = [1.0, 30.0, 900.0];
        let bowl = |y: &[f64]| -> f64 {
            y.iter()
                .zip(&minimum)
                .zip(&weights)
                .map(|((a, b), w)| w * (a - b) * (a - b))
                .sum::<f64>()
                + 2.0
        };
        let centre = vec![0.5, 0.5, 0.5];
        let mut points = vec![centre.clone()];
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let mut y = centre.clone();
                y[k] += sign * 0.05;
                points.push(y);
            }
        }
        let values: Vec<f64> = points.iter().map(|y| bowl(y)).collect();
        let best = least(&values);
        let (y, predicted) =
            trust_region_point(&points, &values, best, 0.5, &points, 1e-9).expect("a step");
        for (a, b) in y.iter().zip(&minimum) {
            assert!((a - b).abs() < 1e-9, "step {y:?}, minimum {minimum:?}");
        }
        let decrease = values[best] - bowl(&y);
        assert!(
            (predicted - decrease).abs() < 1e-9 * decrease,
            "predicted {predicted}, actual {decrease}"
        );
    }

    /// With n + 2 ≤ m ≤ p points the least-Frobenius quadratic interpolates: its value at
    /// each point is the point's value.
    #[test]
    fn the_least_frobenius_model_interpolates_its_points() {
        let mut state = 99u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let n = 4;
        for m in [n + 2, 2 * n + 1, coefficient_count(n)] {
            let points: Vec<Vec<f64>> = (0..m).map(|_| (0..n).map(|_| next()).collect()).collect();
            let targets: Vec<f64> = (0..m).map(|_| next()).collect();
            let model = Quadratic {
                coefficients: least_frobenius_interpolation(&points, &targets).expect("a model"),
            };
            let mut scratch = Vec::new();
            for (s, f) in points.iter().zip(&targets) {
                let q = model.value(s, &mut scratch);
                assert!((q - f).abs() < 1e-9, "m = {m}: q = {q}, f = {f}");
            }
        }
    }

    /// A rotated, ill-conditioned bowl in five variables, f = 7 + ½ (y − m)ᵀ H (y − m), with
    /// H = Σ_k w_k v_k v_kᵀ for orthonormal v_k (a Householder reflection of the axes).
    fn rotated_bowl_5d() -> (Vec<f64>, Vec<f64>) {
        let n = 5;
        let minimum = vec![0.31, 0.62, 0.47, 0.55, 0.38];
        let weights = [1.0, 4.0, 20.0, 90.0, 400.0];
        let u: Vec<f64> = {
            let raw = [1.0, -2.0, 0.5, 1.5, -1.0];
            let norm = raw.iter().map(|v| v * v).sum::<f64>().sqrt();
            raw.iter().map(|v| v / norm).collect()
        };
        let mut hessian = vec![0.0; n * n];
        for k in 0..n {
            // v_k = e_k − 2 u_k u (column k of the reflection I − 2 u uᵀ).
            let v: Vec<f64> = (0..n)
                .map(|i| f64::from(u8::from(i == k)) - 2.0 * u[k] * u[i])
                .collect();
            for i in 0..n {
                for j in 0..n {
                    hessian[i * n + j] += weights[k] * v[i] * v[j];
                }
            }
        }
        (minimum, hessian)
    }

    fn bowl_value(y: &[f64], minimum: &[f64], hessian: &[f64]) -> f64 {
        let n = y.len();
        let d: Vec<f64> = y.iter().zip(minimum).map(|(a, b)| a - b).collect();
        let mut q = 0.0;
        for i in 0..n {
            for j in 0..n {
                q += d[i] * hessian[i * n + j] * d[j];
            }
        }
        7.0 + 0.5 * q
    }

    /// A quadratic with Hessian H₀ is interpolated by c + gᵀs + ½ sᵀH₀s, so with H₀ as the
    /// prior the least change is none: from only n + 2 points the model is the function
    /// itself, its step (radius large enough) the minimum, its predicted decrease the actual
    /// one and its Hessian H₀ (Powell 2004, the least-change property). The least-Frobenius
    /// model of the same points, with no prior, misses the minimum.
    #[test]
    fn the_least_change_model_with_the_true_hessian_as_prior_is_exact_from_n_plus_2_points() {
        let (minimum, hessian) = rotated_bowl_5d();
        let points = scattered_points(2024, 7, 5, 0.2, 0.6);
        let values: Vec<f64> = points
            .iter()
            .map(|y| bowl_value(y, &minimum, &hessian))
            .collect();
        let best = least(&values);
        let (y, predicted, model_hessian) =
            least_change_point(&points, &values, best, 7, &hessian, 1.0, &points, 1e-9)
                .expect("a step");
        for (a, b) in y.iter().zip(&minimum) {
            assert!((a - b).abs() < 1e-8, "step {y:?}, minimum {minimum:?}");
        }
        let decrease = values[best] - bowl_value(&y, &minimum, &hessian);
        assert!(
            (predicted - decrease).abs() < 1e-8 * decrease,
            "predicted {predicted}, actual {decrease}"
        );
        for (a, b) in model_hessian.iter().zip(&hessian) {
            assert!((a - b).abs() < 1e-7 * 400.0, "Hessian {model_hessian:?}");
        }
        let (plain, _) =
            trust_region_point(&points, &values, best, 1.0, &points, 1e-9).expect("a step");
        let miss = plain
            .iter()
            .zip(&minimum)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(miss > 1e-2, "least-Frobenius step {plain:?}");
    }

    /// With no prior the least-change model is the least-Frobenius one: through the same
    /// points both give the same step, bit for bit.
    #[test]
    fn without_a_prior_the_least_change_step_is_the_least_frobenius_step() {
        let (minimum, hessian) = rotated_bowl_5d();
        let points = scattered_points(77, 12, 5, 0.4, 0.2);
        let values: Vec<f64> = points
            .iter()
            .map(|y| bowl_value(y, &minimum, &hessian))
            .collect();
        let best = least(&values);
        let (a, pa, _) = least_change_point(&points, &values, best, 12, &[], 0.05, &points, 1e-9)
            .expect("a step");
        let (b, pb) =
            trust_region_point(&points, &values, best, 0.05, &points, 1e-9).expect("a step");
        assert_eq!(a, b);
        assert_eq!(pa.to_bits(), pb.to_bits());
    }

    /// The step stays inside the trust region (∞-norm) and the box.
    #[test]
    fn the_trust_region_step_stays_within_its_radius() {
        let minimum = [0.9, 0.1];
        let bowl = |y: &[f64]| (y[0] - minimum[0]).powi(2) + 4.0 * (y[1] - minimum[1]).powi(2);
        let points = vec![
            vec![0.3, 0.5],
            vec![0.35, 0.5],
            vec![0.25, 0.5],
            vec![0.3, 0.55],
            vec![0.3, 0.45],
        ];
        let values: Vec<f64> = points.iter().map(|y| bowl(y)).collect();
        let best = least(&values);
        let radius = 0.02;
        let (y, predicted) =
            trust_region_point(&points, &values, best, radius, &points, 1e-9).expect("a step");
        for (a, b) in y.iter().zip(&points[best]) {
            assert!(
                (a - b).abs() <= radius * (1.0 + 1e-12),
                "{y:?} from {:?}",
                points[best]
            );
        }
        assert!(predicted > 0.0 && bowl(&y) < values[best]);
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
