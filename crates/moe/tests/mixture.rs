//! The mixture of experts on a synthetic discontinuous function beats a single MLP of equal
//! size; ranked prediction; caller-built experts.

use moe::{
    ConcatRegressor, Matrix, MixtureOfExperts, MlpParams, MlpRegressor, MoeError, NoTrainObserver,
    Regressor, hidden_width_for_budget, mlp_param_count,
};

/// Smooth base function R^2 -> R^4, bounded away from zero in its first component.
fn f(x: &[f64]) -> [f64; 4] {
    [
        1.0 + 0.5 * (2.0 * x[0]).sin(),
        (1.5 * x[1]).cos(),
        x[0] * x[1] + 1.0,
        0.5 + x[1] * x[1],
    ]
}

/// The label is a function of x (a straight boundary the gate can learn almost exactly);
/// y = +f for label 0, -f for label 1.
///
/// Checked for seeds 0..6: the mixture's test MSE was 0.018-0.085 times the single MLP's, so
/// the asserted factor 0.25 leaves a 3x margin. With a curved boundary
/// (`x0 + 0.3 sin(3 x1) > 0`) the gate misclassified ~1% of test points and the two were on par:
/// the mixture only wins when the gate is accurate.
fn label(x: &[f64]) -> usize {
    usize::from(x[0] + 0.4 * x[1] > 0.1)
}

fn sample(n: usize, offset: u64) -> (Matrix, Matrix, Vec<usize>) {
    let mut xs = Vec::with_capacity(n);
    for i in 0..n as u64 {
        let t = (i + offset) as f64;
        xs.push([
            (t * 0.618_033_988_7).fract() * 2.0 - 1.0,
            (t * 0.754_877_666_2).fract() * 2.0 - 1.0,
        ]);
    }
    let labels: Vec<usize> = xs.iter().map(|x| label(x)).collect();
    let ys: Vec<[f64; 4]> = xs
        .iter()
        .zip(&labels)
        .map(|(x, &l)| {
            let s = if l == 0 { 1.0 } else { -1.0 };
            f(x).map(|v| s * v)
        })
        .collect();
    (
        Matrix::from_rows(&xs).unwrap(),
        Matrix::from_rows(&ys).unwrap(),
        labels,
    )
}

fn mse(model: &dyn Regressor, x: &Matrix, y: &Matrix) -> f64 {
    let p = model.predict_batch(x).unwrap();
    p.as_slice()
        .iter()
        .zip(y.as_slice())
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / y.as_slice().len() as f64
}

#[test]
fn mixture_beats_single_mlp_of_equal_size_on_discontinuous_function() {
    let (x, y, labels) = sample(1500, 0);
    let (xt, yt, _) = sample(1000, 100_000);
    for seed in [0u64, 1, 2] {
        let expert = MlpParams::expert()
            .learning_rate(3e-3)
            .max_epochs(150)
            .patience(15)
            .seed(seed)
            .check()
            .unwrap();
        // The gate monitors its training loss (no validation split): a held-out cross-entropy
        // plateaus before the boundary is sharp.
        let gate = MlpParams::gating()
            .learning_rate(3e-3)
            .max_epochs(300)
            .patience(40)
            .validation_fraction(0.0)
            .seed(seed)
            .check()
            .unwrap();
        let moe =
            MixtureOfExperts::fit(&x, &y, &labels, &expert, &gate, &mut NoTrainObserver).unwrap();
        let budget = moe.n_params();
        let width = hidden_width_for_budget(2, 2, &[4], budget).unwrap();
        let single = MlpParams::new()
            .hidden_layers(vec![width, width])
            .learning_rate(3e-3)
            .max_epochs(150)
            .patience(15)
            .seed(seed)
            .check()
            .unwrap()
            .fit(&x, &y)
            .unwrap();
        let ratio = single.n_params() as f64 / budget as f64;
        assert!((0.9..1.1).contains(&ratio), "capacity ratio {ratio}");
        let (e_moe, e_mlp) = (mse(&moe, &xt, &yt), mse(&single, &xt, &yt));
        assert!(
            e_moe < 0.25 * e_mlp,
            "seed {seed}: mixture test MSE {e_moe} vs single MLP {e_mlp}"
        );
    }
}

#[test]
fn ranked_prediction_and_custom_experts() {
    let (x, y, labels) = sample(600, 7);
    let gate = MlpParams::gating()
        .learning_rate(1e-2)
        .max_epochs(60)
        .check()
        .unwrap();
    let part = MlpParams::expert()
        .learning_rate(1e-2)
        .max_epochs(60)
        .check()
        .unwrap();
    // Two experts per cluster: outputs 0..3 ("states") and 3..4 ("controls").
    let moe = MixtureOfExperts::fit_with(
        &x,
        &y,
        &labels,
        &gate,
        &mut NoTrainObserver,
        |c, xc, yc, obs| {
            let a =
                part.fit_observed(xc, &yc.select_columns(0..3)?, &format!("states {c}"), obs)?;
            let b =
                part.fit_observed(xc, &yc.select_columns(3..4)?, &format!("controls {c}"), obs)?;
            ConcatRegressor::new(a, b)
        },
    )
    .unwrap();
    assert_eq!(moe.n_clusters(), 2);
    assert_eq!(moe.n_outputs(), 4);
    let expected_params = 2 * (mlp_param_count(2, &[50], 3) + mlp_param_count(2, &[50], 1))
        + mlp_param_count(2, &[100], 2);
    assert_eq!(moe.n_params(), expected_params);

    let q = [0.8, 0.1];
    let ranked = moe.predict_ranked(&q, 5).unwrap();
    assert_eq!(ranked.len(), 2);
    assert!(ranked[0].probability >= ranked[1].probability);
    assert!((ranked.iter().map(|r| r.probability).sum::<f64>() - 1.0).abs() < 1e-12);
    assert_eq!(ranked[0].cluster, moe.predict_cluster(&q).unwrap());
    assert_eq!(ranked[0].output, moe.predict(&q).unwrap());
    assert_eq!(ranked[0].cluster, label(&q));
    assert_eq!(moe.predict_ranked(&q, 1).unwrap().len(), 1);
    let other = &ranked[1];
    assert_eq!(
        other.output,
        moe.experts()[other.cluster].predict(&q).unwrap()
    );
}

#[test]
fn mixture_errors() {
    let (x, y, mut labels) = sample(50, 3);
    let p = MlpParams::expert().max_epochs(2).check().unwrap();
    // Label 2 used, label 1 unused: cluster 1 is empty.
    for l in labels.iter_mut() {
        if *l == 1 {
            *l = 2;
        }
    }
    let err = MixtureOfExperts::fit(&x, &y, &labels, &p, &p, &mut NoTrainObserver).unwrap_err();
    assert!(
        matches!(
            err,
            MoeError::EmptyCluster {
                cluster: 1,
                n_clusters: 3
            }
        ),
        "{err}"
    );
    let err =
        MixtureOfExperts::fit(&x, &y, &labels[..49], &p, &p, &mut NoTrainObserver).unwrap_err();
    assert!(matches!(err, MoeError::DimensionMismatch { .. }), "{err}");
    let y_short = y.select_rows(&[0, 1]).unwrap();
    let err =
        MixtureOfExperts::fit(&x, &y_short, &labels, &p, &p, &mut NoTrainObserver).unwrap_err();
    assert!(matches!(err, MoeError::DimensionMismatch { .. }), "{err}");
    // A caller-built expert with the wrong output size is refused.
    let (_, _, good) = sample(50, 3);
    let err = MixtureOfExperts::<MlpRegressor>::fit_with(
        &x,
        &y,
        &good,
        &p,
        &mut NoTrainObserver,
        |_, xc, yc, _| p.fit(xc, &yc.select_columns(0..2)?),
    )
    .unwrap_err();
    assert!(matches!(err, MoeError::DimensionMismatch { .. }), "{err}");

    let moe = MixtureOfExperts::fit(&x, &y, &good, &p, &p, &mut NoTrainObserver).unwrap();
    assert!(matches!(
        moe.predict(&[0.1]),
        Err(MoeError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        moe.predict(&[0.1, f64::NAN]),
        Err(MoeError::NonFinite { col: 1, .. })
    ));
    assert!(moe.predict_ranked(&[f64::INFINITY, 0.0], 2).is_err());
    // from_parts checks the expert count against the gate.
    let err =
        MixtureOfExperts::from_parts(moe.gate().clone(), moe.experts()[..1].to_vec()).unwrap_err();
    assert!(matches!(err, MoeError::DimensionMismatch { .. }), "{err}");
}
