"""`memory_of_motion.ripser` against ripser.py (the pinned test dependency ripser==0.6.15), the oracle."""

import itertools
import math

import numpy as np
import pytest
import ripser as ripser_py
import scipy.sparse
from scipy.spatial.distance import cdist

import memory_of_motion as mom
from conftest import sorted_dgm


def assert_same_diagrams(ours, theirs, exact=True):
    assert len(ours["dgms"]) == len(theirs["dgms"])
    for dim, (a, b) in enumerate(zip(ours["dgms"], theirs["dgms"])):
        assert a.dtype == np.float64 and a.ndim == 2 and a.shape[1] == 2
        a, b = sorted_dgm(a), sorted_dgm(b)
        assert a.shape == b.shape, f"H{dim}: {a.shape[0]} intervals against ripser.py's {b.shape[0]}"
        if exact:
            np.testing.assert_array_equal(a, b, err_msg=f"H{dim}")
        else:
            # One float32 step of the distances (see the docstring's differences).
            np.testing.assert_allclose(a, b, rtol=2e-7, atol=0, err_msg=f"H{dim}")


def circle_cloud(rng, n, noise=0.1, dim=2):
    t = rng.uniform(0, 2 * np.pi, n)
    pts = np.column_stack([np.cos(t), np.sin(t)] + [np.zeros(n)] * (dim - 2))
    return pts + noise * rng.standard_normal((n, dim))


@pytest.mark.parametrize("n,dim,maxdim", [(40, 2, 1), (60, 3, 2), (25, 5, 2), (80, 2, 1)])
def test_point_clouds_match_ripser_py_on_the_same_distances(rng, n, dim, maxdim):
    X = rng.standard_normal((n, dim)) if dim > 2 else circle_cloud(rng, n)
    D = cdist(X, X)  # the direct formula, as ours: identical float32 distances
    ours = mom.ripser(X, maxdim=maxdim)
    theirs = ripser_py.ripser(D, maxdim=maxdim, distance_matrix=True)
    assert_same_diagrams(ours, theirs)
    assert ours["num_edges"] == theirs["num_edges"]
    # And against ripser.py's own point-cloud path (scikit-learn's distance formula).
    assert_same_diagrams(ours, ripser_py.ripser(X, maxdim=maxdim), exact=False)


@pytest.mark.parametrize("metric", ["manhattan", "chebyshev", "l1", "cityblock", "l2"])
def test_metrics(rng, metric):
    X = rng.standard_normal((35, 3))
    ours = mom.ripser(X, maxdim=1, metric=metric)
    theirs = ripser_py.ripser(X, maxdim=1, metric=metric)
    assert_same_diagrams(ours, theirs, exact=False)


@pytest.mark.parametrize("coeff", [2, 3, 5])
@pytest.mark.parametrize("collapse", [False, True])
def test_dense_distance_matrices_coefficients(rng, coeff, collapse):
    # A projective plane sample has torsion: Z/2 and Z/3 give different H1 and H2.
    X = rng.standard_normal((70, 4))
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    D = np.minimum(cdist(X, X), cdist(X, -X))  # RP^3 metric
    ours = mom.ripser(D, maxdim=2, coeff=coeff, distance_matrix=True, collapse_edges=collapse)
    theirs = ripser_py.ripser(D, maxdim=2, coeff=coeff, distance_matrix=True)
    assert_same_diagrams(ours, theirs)
    assert ours["dperm2all"] is D


@pytest.mark.parametrize("thresh", [0.0, 0.3, 0.8, 1.5, math.inf])
def test_thresholds(rng, thresh):
    X = circle_cloud(rng, 50, noise=0.2)
    D = cdist(X, X)
    ours = mom.ripser(D, maxdim=1, thresh=thresh, distance_matrix=True)
    theirs = ripser_py.ripser(D, maxdim=1, thresh=thresh, distance_matrix=True)
    assert_same_diagrams(ours, theirs)
    assert ours["num_edges"] == theirs["num_edges"]


def test_float32_and_integer_input_are_accepted(rng):
    D = cdist(*(2 * [rng.standard_normal((30, 2))]))
    a = mom.ripser(D.astype(np.float32), distance_matrix=True)
    b = ripser_py.ripser(D.astype(np.float32), distance_matrix=True)
    assert_same_diagrams(a, b)
    Di = np.round(10 * D).astype(np.int64)
    assert_same_diagrams(
        mom.ripser(Di, distance_matrix=True), ripser_py.ripser(Di, distance_matrix=True)
    )


@pytest.mark.parametrize("fmt", ["coo", "csr", "csc"])
@pytest.mark.parametrize("coeff", [2, 3])
def test_sparse_distance_matrices(rng, fmt, coeff):
    X = circle_cloud(rng, 60, noise=0.15)
    D = cdist(X, X)
    D[D > 0.9] = 0  # keep the short edges only
    S = scipy.sparse.coo_matrix(np.triu(D, 1))
    S = getattr(S, "to" + fmt)()
    ours = mom.ripser(S, maxdim=1, coeff=coeff, distance_matrix=True)
    theirs = ripser_py.ripser(S, maxdim=1, coeff=coeff, distance_matrix=True)
    assert_same_diagrams(ours, theirs)
    assert ours["num_edges"] == theirs["num_edges"]


def test_asymmetric_dense_matrices_read_the_upper_triangle_as_ripser_py(rng):
    A = rng.random((30, 30))
    A = A + A.T
    A[np.tril_indices(30, -1)] *= 3.0  # the triangles now disagree
    np.fill_diagonal(A, 0.0)
    ours = mom.ripser(A, maxdim=1, distance_matrix=True)
    theirs = ripser_py.ripser(A, maxdim=1, distance_matrix=True)
    assert_same_diagrams(ours, theirs)


@pytest.mark.parametrize("triangle", ["upper", "lower", "both"])
def test_sparse_triangles_and_explicit_zeros(rng, triangle):
    X = circle_cloud(rng, 40, noise=0.15)
    D = cdist(X, X)
    D[D > 1.0] = 0
    pick = {"upper": np.triu(D, 1), "lower": np.tril(D, -1), "both": D}[triangle]
    rows, cols = np.nonzero(pick)
    # Explicit zeros as well (edges of length 0), at two pairs not stored yet: ripser.py 0.6.15 loops
    # forever on a COO matrix with duplicate entries, so none is duplicated.
    zi, zj = np.nonzero((pick == 0) & ~np.eye(40, dtype=bool) & (np.triu(np.ones((40, 40)), 1) > 0))
    rows, cols = np.append(rows, zi[:2]), np.append(cols, zj[:2])
    vals = np.append(pick[np.nonzero(pick)], [0.0, 0.0])
    S = scipy.sparse.coo_matrix((vals, (rows, cols)), shape=D.shape)
    for M in (S, S.tocsr()):
        ours = mom.ripser(M, maxdim=1, distance_matrix=True)
        theirs = ripser_py.ripser(M, maxdim=1, distance_matrix=True)
        assert_same_diagrams(ours, theirs)
        assert ours["num_edges"] == theirs["num_edges"]


def test_threshold_beyond_float32_is_the_default(rng):
    D = cdist(*(2 * [rng.standard_normal((30, 2))]))
    for thresh in (1e39, 1e300):
        ours = mom.ripser(D, maxdim=1, thresh=thresh, distance_matrix=True)
        theirs = ripser_py.ripser(D, maxdim=1, thresh=thresh, distance_matrix=True)
        assert_same_diagrams(ours, theirs)
        assert ours["num_edges"] == theirs["num_edges"]


def test_sparse_symmetric_input_and_threshold(rng):
    X = rng.standard_normal((45, 2))
    D = cdist(X, X)
    D[D > 1.2] = 0
    S = scipy.sparse.csr_matrix(D)  # both triangles given
    for thresh in [math.inf, 0.7]:
        ours = mom.ripser(S, maxdim=1, thresh=thresh, distance_matrix=True)
        theirs = ripser_py.ripser(S, maxdim=1, thresh=thresh, distance_matrix=True)
        assert_same_diagrams(ours, theirs)


@pytest.mark.parametrize("n_perm", [10, 25, 59])
@pytest.mark.parametrize("distance_matrix", [False, True])
def test_greedy_permutation(rng, n_perm, distance_matrix):
    X = circle_cloud(rng, 60, noise=0.1)
    D = cdist(X, X)
    inp = D if distance_matrix else X
    ours = mom.ripser(inp, maxdim=1, n_perm=n_perm, distance_matrix=distance_matrix)
    # ripser.py's greedy permutation on the same distances (its point-cloud path would use
    # scikit-learn's formula and could pick a different point on a near-tie).
    theirs = ripser_py.ripser(D, maxdim=1, n_perm=n_perm, distance_matrix=True)
    np.testing.assert_array_equal(ours["idx_perm"], theirs["idx_perm"])
    np.testing.assert_allclose(ours["r_cover"], theirs["r_cover"], rtol=1e-12)
    assert ours["dperm2all"].shape == (n_perm, 60)
    np.testing.assert_allclose(ours["dperm2all"], theirs["dperm2all"], rtol=1e-12)
    assert_same_diagrams(ours, theirs)


def _edge_key(a, b):
    return (a, b) if a < b else (b, a)


def _check_cocycle(D, cocycle, birth, death, coeff):
    """Ripser's representative of an H1 interval [birth, death): restricted to the complex at any t in
    [birth, death) (edges and triangles of diameter <= t) it is a nonzero cocycle (its coboundary
    vanishes on every triangle of the complex)."""
    values = {}
    for a, b, c in cocycle:
        assert a != b and 0 < c < coeff
        values[_edge_key(int(a), int(b))] = int(c) if a > b else (-int(c)) % coeff
    assert values, "empty cocycle"
    n = D.shape[0]
    ts = [birth] if not np.isfinite(death) else [birth, 0.5 * (birth + death)]
    for t in ts:
        at_t = {e: v for e, v in values.items() if D[e] <= t}
        assert at_t, f"the cocycle vanishes on the complex at {t}"
        for i, j, k in itertools.combinations(range(n), 3):
            if max(D[i, j], D[i, k], D[j, k]) > t:
                continue
            # (delta z)(i, j, k) = z(j, k) - z(i, k) + z(i, j), with z(a, b) for a < b oriented a -> b.
            s = at_t.get((j, k), 0) - at_t.get((i, k), 0) + at_t.get((i, j), 0)
            assert s % coeff == 0, f"coboundary nonzero on triangle {(i, j, k)} at {t}"


@pytest.mark.parametrize("coeff", [2, 3])
def test_cocycles_are_representatives(rng, coeff):
    X = circle_cloud(rng, 30, noise=0.15)
    D = cdist(X, X).astype(np.float32).astype(np.float64)
    ours = mom.ripser(D, maxdim=1, coeff=coeff, do_cocycles=True, distance_matrix=True)
    theirs = ripser_py.ripser(D, maxdim=1, coeff=coeff, do_cocycles=True, distance_matrix=True)
    assert_same_diagrams(ours, theirs)
    assert len(ours["cocycles"]) == 2
    assert ours["cocycles"][0] == [] or all(c.shape[1] == 2 for c in ours["cocycles"][0])
    h1 = ours["dgms"][1]
    assert len(ours["cocycles"][1]) == len(h1)
    for (birth, death), cocycle in zip(h1, ours["cocycles"][1]):
        assert cocycle.dtype == np.int64 and cocycle.shape[1] == 3
        # ripser.py lists a simplex's vertices in decreasing order.
        assert np.all(cocycle[:, 0] > cocycle[:, 1])
        _check_cocycle(D, cocycle, birth, death, coeff)
    # The same oracle check holds for ripser.py's, so it is the documented freedom, not ours.
    for (birth, death), cocycle in zip(theirs["dgms"][1], theirs["cocycles"][1]):
        _check_cocycle(D, cocycle, birth, death, coeff)
    # On these inputs the representatives are ripser.py's own, entry for entry.
    def by_interval(r):
        return {tuple(b): sorted(map(tuple, c.tolist())) for b, c in zip(r["dgms"][1], r["cocycles"][1])}
    assert by_interval(ours) == by_interval(theirs)


def test_cocycles_under_greedy_permutation_use_original_indices(rng):
    X = circle_cloud(rng, 50, noise=0.1)
    ours = mom.ripser(X, maxdim=1, do_cocycles=True, n_perm=20)
    idx = ours["idx_perm"]
    D = cdist(X, X).astype(np.float32).astype(np.float64)
    D_sub = D[np.ix_(idx, idx)]
    local = {int(v): i for i, v in enumerate(idx)}
    assert len(ours["cocycles"][1]) == len(ours["dgms"][1]) > 0
    for (birth, death), cocycle in zip(ours["dgms"][1], ours["cocycles"][1]):
        assert set(cocycle[:, :2].ravel().tolist()) <= set(local)
        # Back in the subsample's own numbering, it is a representative of the subsample's complex.
        c = cocycle.copy()
        c[:, :2] = np.vectorize(local.get)(cocycle[:, :2])
        _check_cocycle(D_sub, c, birth, death, 2)


def test_threads_do_not_change_the_diagrams(rng):
    X = rng.standard_normal((120, 3))
    one = mom.ripser(X, maxdim=2)
    for k in (2, 3):
        assert_same_diagrams(mom.ripser(X, maxdim=2, n_threads=k), one)


def test_essential_classes_have_infinite_deaths(rng):
    X = rng.standard_normal((20, 2))
    X[10:] += 100.0  # two far clusters: two essential H0 classes under a threshold
    r = mom.ripser(X, maxdim=0, thresh=10.0)
    assert np.isinf(r["dgms"][0][:, 1]).sum() == 2
    assert r["dgms"][0].dtype == np.float64


def test_ripser_py_warnings_are_kept(rng):
    with pytest.warns(UserWarning, match="square"):
        mom.ripser(rng.standard_normal((5, 5)))
    with pytest.warns(UserWarning, match="transpose"):
        mom.ripser(rng.standard_normal((3, 8)))
