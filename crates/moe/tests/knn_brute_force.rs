//! The KNN regressor agrees with a brute-force reference (sort every distance).

use moe::{KnnRegressor, Matrix, Regressor, Standardizer};
use proptest::prelude::*;

/// Reference: standardise, compute every squared distance, sort by (distance, index).
fn brute_force(x: &Matrix, y: &Matrix, k: usize, q: &[f64]) -> (Vec<usize>, Vec<f64>) {
    let s = Standardizer::fit(x).unwrap();
    let z = s.transform(x).unwrap();
    let mut qz = q.to_vec();
    s.transform_in_place(&mut qz).unwrap();
    let mut d: Vec<(f64, usize)> = z
        .iter_rows()
        .enumerate()
        .map(|(i, r)| (r.iter().zip(&qz).map(|(a, b)| (a - b) * (a - b)).sum(), i))
        .collect();
    d.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let idx: Vec<usize> = d[..k].iter().map(|e| e.1).collect();
    let mut mean = vec![0.0; y.cols()];
    for &i in &idx {
        for (m, v) in mean.iter_mut().zip(y.row(i).unwrap()) {
            *m += v;
        }
    }
    mean.iter_mut().for_each(|m| *m /= k as f64);
    (idx, mean)
}

/// Coordinates on a coarse integer grid, so that equal distances (ties) are common.
fn dataset() -> impl Strategy<Value = (usize, usize, Vec<f64>, Vec<f64>, usize, Vec<f64>)> {
    (1usize..40, 1usize..4, 1usize..3).prop_flat_map(|(n, d, p)| {
        (
            Just(n),
            Just(d),
            prop::collection::vec((-3i32..=3).prop_map(f64::from), n * d),
            prop::collection::vec(-10.0f64..10.0, n * p),
            1..=n,
            prop::collection::vec((-3i32..=3).prop_map(f64::from), d),
        )
    })
}

proptest! {
    #[test]
    fn knn_matches_brute_force((n, d, xs, ys, k, q) in dataset()) {
        let x = Matrix::new(n, d, xs).unwrap();
        let p = ys.len() / n;
        let y = Matrix::new(n, p, ys).unwrap();
        let model = KnnRegressor::with_k(&x, &y, k).unwrap();
        let (idx, mean) = brute_force(&x, &y, k, &q);
        prop_assert_eq!(model.neighbors(&q).unwrap(), idx);
        let pred = model.predict(&q).unwrap();
        for (a, b) in pred.iter().zip(&mean) {
            prop_assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{} vs {}", a, b);
        }
    }
}
