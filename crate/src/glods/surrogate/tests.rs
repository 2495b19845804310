use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

use super::*;

fn grid(n_side: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    for i in 0..n_side {
        for j in 0..n_side {
            out.push(vec![
                (i as f64 + 0.3) / n_side as f64,
                (j as f64 + 0.6) / n_side as f64,
            ]);
        }
    }
    out
}

/// A cubic RBF with a linear tail interpolates its data and reproduces linear functions
/// exactly (Powell 1992, the polynomial precision of the augmented interpolant).
#[test]
fn the_cubic_model_interpolates_its_data_and_reproduces_a_linear_function() {
    let points = grid(5);
    let linear = |y: &[f64]| 3.0 - 2.0 * y[0] + 0.5 * y[1];
    let values: Vec<f64> = points.iter().map(|p| linear(p)).collect();
    let model = CubicRbf::fit(&points, &values).expect("fits");
    for (p, v) in points.iter().zip(&values) {
        assert!((model.value(p) - v).abs() < 1e-9);
    }
    for y in [[0.05, 0.95], [0.5, 0.5], [0.99, 0.01]] {
        assert!((model.value(&y) - linear(&y)).abs() < 1e-8, "at {y:?}");
    }
    let bumpy: Vec<f64> = points
        .iter()
        .map(|p| (p[0] - 0.4).powi(2) * 7.0 + p[1].powi(3))
        .collect();
    let model = CubicRbf::fit(&points, &bumpy).expect("fits");
    for (p, v) in points.iter().zip(&bumpy) {
        assert!((model.value(p) - v).abs() < 1e-9 * v.abs().max(1.0));
    }
}

#[test]
fn too_few_or_coincident_points_give_no_model() {
    assert!(CubicRbf::fit(&[vec![0.1, 0.2], vec![0.3, 0.4]], &[1.0, 2.0]).is_none());
    let same = vec![vec![0.5, 0.5]; 6];
    assert!(CubicRbf::fit(&same, &[1.0; 6]).is_none());
}

/// On a quadratic bowl with its minimum at (0.62, 0.27), sampled on a coarse grid that does
/// not contain it, the model's minimiser lands next to the true minimiser and the exploring
/// point far from every evaluated point; both keep the minimum distance and stay in the box.
#[test]
fn the_model_minimiser_finds_the_bottom_of_a_bowl_and_the_explorer_goes_where_nothing_is() {
    let points = grid(4);
    let bowl = |y: &[f64]| (y[0] - 0.62).powi(2) + 2.0 * (y[1] - 0.27).powi(2);
    let values: Vec<f64> = points.iter().map(|p| bowl(p)).collect();
    let best = (0..values.len())
        .min_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap();
    let input = SurrogateInput {
        points: &points,
        values: &values,
        best,
        local_scale: 0.1,
        min_distance: 1e-3,
        all_points: &points,
        explore_weight: Some(0.0),
    };
    let proposals = propose(&input, &mut ChaCha8Rng::seed_from_u64(3));
    assert_eq!(proposals.len(), 2);
    let minimiser = &proposals[0];
    let error = ((minimiser[0] - 0.62).powi(2) + (minimiser[1] - 0.27).powi(2)).sqrt();
    assert!(
        error < 0.02,
        "minimiser {minimiser:?} is {error} from the bowl's bottom"
    );
    let nearest = |y: &[f64]| {
        points
            .iter()
            .map(|p| squared_distance(p, y).sqrt())
            .fold(f64::INFINITY, f64::min)
    };
    // With w = 0 the explorer maximises the distance to the data: on a 4 × 4 grid offset by
    // (0.3, 0.6)/4 the farthest corner of the box is ≥ 0.15 from every node.
    assert!(nearest(&proposals[1]) > 0.14, "explorer {:?}", proposals[1]);
    for p in &proposals {
        assert!(p.iter().all(|&c| (0.0..=1.0).contains(&c)));
        assert!(nearest(p) >= 1e-3);
    }
}

/// The proposals are a function of the data and the generator's state only.
#[test]
fn the_same_data_and_seed_give_the_same_proposals_bit_for_bit() {
    let points = grid(3);
    let values: Vec<f64> = points.iter().map(|p| (p[0] * 9.0).sin() + p[1]).collect();
    let input = SurrogateInput {
        points: &points,
        values: &values,
        best: 0,
        local_scale: 0.05,
        min_distance: 1e-3,
        all_points: &points,
        explore_weight: Some(0.5),
    };
    let a = propose(&input, &mut ChaCha8Rng::seed_from_u64(9));
    let b = propose(&input, &mut ChaCha8Rng::seed_from_u64(9));
    assert_eq!(a, b);
}
