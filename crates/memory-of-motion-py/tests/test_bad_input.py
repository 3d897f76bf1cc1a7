"""Bad input raises a Python exception with a message that says what was wrong; nothing crashes."""

import math

import numpy as np
import pytest
import scipy.sparse

import memory_of_motion as mom

Err = mom.MemoryOfMotionError


def test_error_is_a_value_error():
    assert issubclass(Err, ValueError)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(X=np.full((4, 4), np.nan), distance_matrix=True), "NaN at row 0, column 0"),
        (dict(X=np.ones((3, 4)), distance_matrix=True), "square"),
        (dict(X=np.zeros((5, 5)) + np.eye(5), distance_matrix=True), "diagonal"),
        (dict(X=np.zeros(5)), "2-D"),
        (dict(X=np.random.default_rng(0).random((6, 2)), thresh=-1.0), "thresh"),
        (dict(X=np.random.default_rng(0).random((6, 2)), thresh=math.nan), "thresh"),
        (dict(X=np.random.default_rng(0).random((6, 2)), coeff=4), "prime"),
        (dict(X=np.random.default_rng(0).random((6, 2)), maxdim=-1), "maxdim"),
        (dict(X=np.random.default_rng(0).random((6, 2)), n_perm=10), "greedy permutation"),
        (dict(X=np.random.default_rng(0).random((6, 2)), n_perm=-2), "strictly positive"),
        (dict(X=np.random.default_rng(0).random((6, 2)), metric="cosine"), "metric"),
        (dict(X=np.random.default_rng(0).random((6, 2)), n_threads=0), "thread"),
        (dict(X=np.random.default_rng(0).random((6, 2)), memory_cap_mb=-1), "memory_cap_mb"),
    ],
)
def test_ripser_refuses(kwargs, match):
    with pytest.raises(Err, match=match):
        mom.ripser(**kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(coeff=-3), dict(coeff=2**40), dict(maxdim=2**70), dict(n_threads=-1), dict(n_threads=10**6),
        dict(n_perm=3.5), dict(coeff=2.0), dict(maxdim="1"),
    ],
)
def test_ripser_out_of_range_integers_are_value_errors(kwargs):
    with pytest.raises(Err, match=next(iter(kwargs))):
        mom.ripser(np.random.default_rng(0).random((8, 2)), **kwargs)


def test_ripser_refuses_inf_negative_and_complex():
    D = np.array([[0.0, 1.0, np.inf], [1.0, 0.0, 2.0], [np.inf, 2.0, 0.0]])
    with pytest.raises(Err):
        mom.ripser(D, distance_matrix=True)
    with pytest.raises(Err):
        mom.ripser(-np.abs(D - np.eye(3)) * (1 - np.eye(3)), distance_matrix=True)
    with pytest.raises(Err, match="complex"):
        mom.ripser(np.ones((4, 2)) * 1j)


def test_ripser_sparse_refusals():
    S = scipy.sparse.coo_matrix(([1.0, 2.0], ([0, 1], [1, 1])), shape=(3, 3))
    with pytest.raises(Err, match="diagonal"):
        mom.ripser(S, distance_matrix=True)
    S = scipy.sparse.coo_matrix(([1.0], ([0], [1])), shape=(3, 3))
    with pytest.raises(Err, match="distance matrix"), pytest.warns(UserWarning, match="square"):
        mom.ripser(S)
    with pytest.raises(Err, match="sparse"):
        mom.ripser(S, distance_matrix=True, n_perm=2)
    S = scipy.sparse.coo_matrix(([np.nan], ([0], [1])), shape=(3, 3))
    with pytest.raises(Err):
        mom.ripser(S, distance_matrix=True)
    S = scipy.sparse.coo_matrix(([1.0], ([0], [5])), shape=(3, 6))
    with pytest.raises(Err, match="square"):
        mom.ripser(S, distance_matrix=True)


def test_ripser_memory_cap_is_a_memory_error():
    X = np.random.default_rng(1).random((400, 3))
    with pytest.raises(MemoryError):
        mom.ripser(X, maxdim=2, memory_cap_mb=0.01)


def test_trajectory_refusals():
    good = np.random.default_rng(2).random((3, 5, 2))
    with pytest.raises(Err, match=r"\(N, T, D\)"):
        mom.cluster_trajectories(good[0])
    bad = good.copy()
    bad[1, 2, 0] = np.inf
    with pytest.raises(Err, match="finite"):
        mom.segment_distance_matrix(bad)
    with pytest.raises(Err, match="unknown|known"):
        mom.cluster_trajectories(good, no_such_option=3)
    with pytest.raises(Err, match="dims"):
        mom.cluster_trajectories(good, dims=[0, 7])
    with pytest.raises(Err, match="cutoff"):
        mom.cluster_trajectories(good, cutoff_ratio=2.0)
    with pytest.raises(Err, match="join_starts"):
        mom.cluster_trajectories(good, join_starts="sometimes")
    with pytest.raises(Err, match="dtype"):
        mom.segment_distance_matrix(good, dtype=np.int32)
    with pytest.raises(Err, match="option weights"):
        mom.segment_distance_matrix(good, weights="heavy")
    with pytest.raises(Err):
        mom.cluster_trajectories(np.zeros((2, 1, 2)))  # one knot: no segment
    with pytest.raises(Err, match="join_starts"):
        mom.cluster_trajectories(good, join_starts=1)
    with pytest.raises(Err, match="n_threads"):
        mom.cluster_trajectories(good, n_threads=10**6)
    with pytest.raises(Err, match="resample"):
        mom.cluster_trajectories(good, resample=-4)


def _memory(n=6, t=4, nx=2, nu=1):
    rng = np.random.default_rng(3)
    xs = rng.random((n, t + 1, nx))
    return xs[:, 0].copy(), xs, rng.random((n, t, nu)), np.array([0, 1] * (n // 2))


def test_fit_refusals():
    x0s, xs, us, labels = _memory()
    with pytest.raises(Err, match="one per solution"):
        mom.WarmStartModel.fit(x0s[:-1], xs, us, labels)
    with pytest.raises(Err, match="knot"):
        mom.WarmStartModel.fit(x0s, xs, us[:, :-1], labels)
    with pytest.raises(Err, match="labels"):
        mom.WarmStartModel.fit(x0s, xs, us, labels.astype(float))
    with pytest.raises(Err, match="labels"):
        mom.WarmStartModel.fit(x0s, xs, us, -labels)
    bad = xs.copy()
    bad[0, 1, 1] = np.nan
    with pytest.raises(Err, match="finite"):
        mom.WarmStartModel.fit(x0s, bad, us, labels)
    with pytest.raises(Err):
        mom.WarmStartModel.fit(x0s, xs, us, np.array([0, 2] * 3))  # class 1 missing
    with pytest.raises(Err, match="labels"):
        mom.WarmStartModel.fit(x0s, xs, us, np.array([0, 2**63] * 3, dtype=np.uint64))
    with pytest.raises(Err, match="seed"):
        mom.WarmStartModel.fit(x0s, xs, us, labels, seed=-1)
    with pytest.raises(Err, match="max_epochs"):
        mom.WarmStartModel.fit(x0s, xs, us, labels, max_epochs=-1)


def test_predict_load_and_solve_refusals(tmp_path):
    x0s, xs, us, labels = _memory(n=12)
    model = mom.WarmStartModel.fit(x0s, xs, us, labels, max_epochs=5)
    with pytest.raises(Err, match="entries|dimension"):
        model.predict(np.zeros(3))
    with pytest.raises(Err, match="method"):
        model.predict(x0s[0], "oracle")
    with pytest.raises(Err, match="top"):
        model.predict_ranked(x0s[0], top=-1)
    with pytest.raises(Err, match="max_iter"):
        mom.solve("paper-cartpole", np.zeros(4), max_iter=-1)
    with pytest.raises(OSError):
        mom.WarmStartModel.load(tmp_path / "missing.model")
    garbage = tmp_path / "garbage.model"
    garbage.write_bytes(b"not a model file at all" * 10)
    with pytest.raises(Err):
        mom.WarmStartModel.load(garbage)
    path = tmp_path / "m.model"
    model.save(path)
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(Err):
        mom.WarmStartModel.load(path)
    with pytest.raises(OSError):
        model.save(tmp_path / "no" / "such" / "dir" / "m.model")
    with pytest.raises(Err, match="family"):
        mom.solve("no-such-family", np.zeros(4))
    with pytest.raises(Err):
        mom.solve("paper-cartpole", np.zeros(3))
    with pytest.raises(Err, match="solver"):
        mom.solve("paper-cartpole", np.zeros(4), solver="newton")
    with pytest.raises(Err):
        mom.solve("paper-cartpole", np.zeros(4), init_us=np.zeros((3, 1)))
