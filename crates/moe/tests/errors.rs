//! Clear errors on bad input: wrong dimensions, NaN, empty datasets, too few samples.

use moe::{GatingNetwork, KnnParams, Matrix, MlpParams, MoeError, NoTrainObserver, Regressor};

fn small() -> (Matrix, Matrix) {
    let x =
        Matrix::from_rows(&[[0.0, 1.0], [1.0, 0.5], [2.0, -1.0], [3.0, 0.0], [4.0, 2.0]]).unwrap();
    let y = Matrix::from_rows(&[[1.0], [2.0], [3.0], [4.0], [5.0]]).unwrap();
    (x, y)
}

#[test]
fn nan_is_rejected_with_its_position() {
    let err = Matrix::from_rows(&[[0.0, 1.0], [f64::NAN, 0.0]]).unwrap_err();
    assert!(
        matches!(err, MoeError::NonFinite { row: 1, col: 0, .. }),
        "{err}"
    );
    let (x, y) = small();
    let m = MlpParams::new()
        .max_epochs(2)
        .check()
        .unwrap()
        .fit(&x, &y)
        .unwrap();
    let err = m.predict(&[0.0, f64::NEG_INFINITY]).unwrap_err();
    assert!(matches!(err, MoeError::NonFinite { col: 1, .. }), "{err}");
    assert!(err.to_string().contains("column 1"));
}

#[test]
fn wrong_dimensions() {
    let (x, y) = small();
    let p = MlpParams::new().max_epochs(2).check().unwrap();
    let y4 = y.select_rows(&[0, 1, 2, 3]).unwrap();
    assert!(matches!(
        p.fit(&x, &y4),
        Err(MoeError::DimensionMismatch {
            expected: 5,
            got: 4,
            ..
        })
    ));
    let m = p.fit(&x, &y).unwrap();
    assert!(matches!(
        m.predict(&[1.0]),
        Err(MoeError::DimensionMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(m.predict_batch(&Matrix::zeros(3, 3)).is_err());
    let mut out = [0.0; 2];
    assert!(m.predict_into(&[1.0, 2.0], &mut out).is_err());
    assert!(KnnParams::new().check().unwrap().fit(&x, &y4).is_err());
    let err = GatingNetwork::fit(&p, &x, &[0, 1, 0], 2, &mut NoTrainObserver).unwrap_err();
    assert!(matches!(err, MoeError::DimensionMismatch { .. }), "{err}");
    let err = GatingNetwork::fit(&p, &x, &[0, 1, 0, 1, 2], 2, &mut NoTrainObserver).unwrap_err();
    assert!(
        matches!(
            err,
            MoeError::InvalidLabel {
                index: 4,
                label: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn empty_and_tiny_datasets() {
    let p = MlpParams::new().max_epochs(2).check().unwrap();
    let e = Matrix::zeros(0, 2);
    let ey = Matrix::zeros(0, 1);
    assert!(matches!(p.fit(&e, &ey), Err(MoeError::EmptyDataset { .. })));
    assert!(matches!(
        KnnParams::new().check().unwrap().fit(&e, &ey),
        Err(MoeError::EmptyDataset { .. })
    ));
    assert!(matches!(
        GatingNetwork::fit(&p, &e, &[], 2, &mut NoTrainObserver),
        Err(MoeError::EmptyDataset { .. })
    ));
    let one = Matrix::from_rows(&[[1.0, 2.0]]).unwrap();
    let one_y = Matrix::from_rows(&[[1.0]]).unwrap();
    assert!(matches!(
        p.fit(&one, &one_y),
        Err(MoeError::TooFewSamples { .. })
    ));
    // Without a validation split one sample is enough.
    let p0 = MlpParams::new()
        .max_epochs(2)
        .validation_fraction(0.0)
        .check()
        .unwrap();
    assert!(p0.fit(&one, &one_y).is_ok());
}

#[test]
fn divergence_is_reported() {
    let (x, y) = small();
    // One Adam step of size ~1e300 makes every later loss overflow.
    let p = MlpParams::new()
        .learning_rate(1e300)
        .max_epochs(5)
        .check()
        .unwrap();
    let err = p
        .fit_observed(&x, &y, "wild", &mut NoTrainObserver)
        .unwrap_err();
    assert!(
        matches!(&err, MoeError::Diverged { model, epoch: 0 } if model == "wild"),
        "{err}"
    );
}
