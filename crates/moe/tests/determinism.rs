//! Seeds give bit-identical training; the observer sees every epoch; early stopping keeps the
//! best weights.

use moe::{
    EpochInfo, GatingNetwork, Matrix, MixtureOfExperts, MlpParams, NoTrainObserver, Regressor,
    TrainObserver, TrainReport, TrainStart,
};

fn data(n: usize) -> (Matrix, Matrix, Vec<usize>) {
    let xs: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let t = i as f64;
            [
                (t * 0.618).fract() * 2.0 - 1.0,
                (t * 0.755).fract() - 0.5,
                (t * 0.4142).fract(),
            ]
        })
        .collect();
    let ys: Vec<[f64; 2]> = xs
        .iter()
        .map(|x| [(2.0 * x[0]).sin() + x[1], x[2] * x[0] - 3.0])
        .collect();
    let labels = xs.iter().map(|x| usize::from(x[0] > 0.2)).collect();
    (
        Matrix::from_rows(&xs).unwrap(),
        Matrix::from_rows(&ys).unwrap(),
        labels,
    )
}

#[test]
fn same_seed_bit_identical_weights() {
    let (x, y, labels) = data(300);
    let p = MlpParams::new()
        .hidden_layers(vec![16, 8])
        .max_epochs(15)
        .seed(9)
        .check()
        .unwrap();
    let a = p.fit(&x, &y).unwrap();
    let b = p.fit(&x, &y).unwrap();
    assert_eq!(a.mlp().params(), b.mlp().params());
    assert_eq!(a, b);
    let c = p.with_seed(10).fit(&x, &y).unwrap();
    assert_ne!(a.mlp().params(), c.mlp().params());

    let g = MlpParams::gating().max_epochs(10).check().unwrap();
    let ga = GatingNetwork::fit(&g, &x, &labels, 2, &mut NoTrainObserver).unwrap();
    let gb = GatingNetwork::fit(&g, &x, &labels, 2, &mut NoTrainObserver).unwrap();
    assert_eq!(ga, gb);

    let e = MlpParams::expert().max_epochs(10).check().unwrap();
    let ma = MixtureOfExperts::fit(&x, &y, &labels, &e, &g, &mut NoTrainObserver).unwrap();
    let mb = MixtureOfExperts::fit(&x, &y, &labels, &e, &g, &mut NoTrainObserver).unwrap();
    assert_eq!(ma, mb);
    let q = [0.3, 0.1, 0.5];
    assert_eq!(ma.predict(&q).unwrap(), mb.predict(&q).unwrap());
}

/// An owned copy of one [`EpochInfo`]: (epoch, train loss, val loss, improved).
type Epoch = (usize, f64, Option<f64>, bool);

#[derive(Default)]
struct Recorder {
    starts: Vec<(String, usize, usize)>,
    epochs: Vec<Epoch>,
    ends: Vec<(String, TrainReport)>,
}

impl TrainObserver for Recorder {
    fn observe_init(&mut self, info: &TrainStart<'_>) {
        self.starts
            .push((info.model.to_string(), info.n_train, info.n_val));
    }
    fn observe(&mut self, i: &EpochInfo<'_>) {
        assert_eq!(i.model, "probe");
        assert!(i.best_loss <= i.val_loss.unwrap());
        assert!(i.best_epoch <= i.epoch);
        self.epochs
            .push((i.epoch, i.train_loss, i.val_loss, i.improved));
    }
    fn observe_final(&mut self, model: &str, report: &TrainReport) {
        self.ends.push((model.to_string(), report.clone()));
    }
}

#[test]
fn observer_sees_epochs_and_early_stopping_keeps_best() {
    let (x, y, _) = data(400);
    // A high learning rate makes the validation loss noisy, so early stopping triggers.
    let p = MlpParams::new()
        .hidden_layers(vec![32])
        .learning_rate(0.05)
        .max_epochs(500)
        .patience(4)
        .validation_fraction(0.25)
        .check()
        .unwrap();
    let mut rec = Recorder::default();
    let m = p.fit_observed(&x, &y, "probe", &mut rec).unwrap();
    let r = m.report();
    assert_eq!(rec.starts, vec![("probe".to_string(), 300, 100)]);
    assert_eq!(rec.epochs.len(), r.epochs_run);
    assert!(r.stopped_early && r.epochs_run < 500);
    assert_eq!(
        r.epochs_run - 1 - r.best_epoch,
        4,
        "stops `patience` epochs after the best"
    );
    let best = rec
        .epochs
        .iter()
        .map(|e| e.2.unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(r.best_loss, best);
    assert_eq!(rec.epochs[r.best_epoch].2, Some(best));
    assert!(rec.epochs[r.best_epoch].3);
    for (k, e) in rec.epochs.iter().enumerate() {
        assert_eq!(e.0, k);
        assert!(e.1.is_finite());
    }
    assert_eq!(rec.ends.len(), 1);
    assert_eq!(&rec.ends[0].1, r);

    // The kept weights are those of the best epoch: a second run stopped exactly at the best
    // epoch ends with the same weights.
    let q = MlpParams::new()
        .hidden_layers(vec![32])
        .learning_rate(0.05)
        .max_epochs(r.best_epoch + 1)
        .patience(4)
        .validation_fraction(0.25)
        .check()
        .unwrap();
    let m2 = q.fit(&x, &y).unwrap();
    assert_eq!(m.mlp().params(), m2.mlp().params());
}

#[test]
fn closure_observer_and_no_validation_split() {
    let (x, y, _) = data(100);
    let p = MlpParams::new()
        .max_epochs(7)
        .validation_fraction(0.0)
        .check()
        .unwrap();
    let mut seen = Vec::new();
    let mut obs = |i: &EpochInfo<'_>| seen.push((i.epoch, i.val_loss));
    let m = p.fit_observed(&x, &y, "m", &mut obs).unwrap();
    assert_eq!(seen.len(), 7);
    assert!(seen.iter().all(|s| s.1.is_none()));
    assert_eq!(m.report().n_val, 0);
    assert_eq!(m.report().n_train, 100);
    assert_eq!(m.n_params(), 3 * 100 + 100 + 100 * 2 + 2);
}
