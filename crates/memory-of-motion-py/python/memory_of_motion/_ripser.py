"""A drop-in for ``ripser.ripser`` (ripser.py 0.6) on the ripser-rs engine."""

from __future__ import annotations

import math
import os
import warnings
from typing import Any, Dict, Optional

import numpy as np

from . import _native


#: The most threads a call may ask for (the engine's pools are local; more threads than this only
#: add overhead on any machine this package targets).
MAX_THREADS = max(64, 4 * (os.cpu_count() or 1))


def _integer(name: str, value: Any, low: Optional[int] = 0, high: Optional[int] = None) -> int:
    """``value`` as an int in [low, high], or a MemoryOfMotionError naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise _native.MemoryOfMotionError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        span = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise _native.MemoryOfMotionError(f"{name} = {v}: must be {span}")
    return v


def _is_sparse(X: Any) -> bool:
    # scipy is optional: a scipy.sparse matrix has ``tocoo`` and ``nnz``.
    return hasattr(X, "tocoo") and hasattr(X, "nnz")


def ripser(
    X: Any,
    maxdim: int = 1,
    thresh: float = math.inf,
    coeff: int = 2,
    distance_matrix: bool = False,
    do_cocycles: bool = False,
    metric: str = "euclidean",
    n_perm: Optional[int] = None,
    *,
    collapse_edges: bool = False,
    n_threads: int = 1,
    memory_cap_mb: Optional[float] = None,
) -> Dict[str, Any]:
    """Persistence diagrams of the Vietoris-Rips filtration of ``X``, as ``ripser.ripser`` computes them.

    Parameters
    ----------
    X : ndarray (n_samples, n_features), or a square distance matrix, or a ``scipy.sparse`` distance
        matrix (with ``distance_matrix=True``).
    maxdim : int
        Highest homology dimension (diagrams for 0..maxdim).
    thresh : float
        Largest edge length in the filtration; ``inf`` (the default) uses the enclosing radius for dense
        input (which leaves the diagrams unchanged) and every edge for sparse input.
    coeff : int
        A prime p: coefficients in Z/pZ.
    distance_matrix : bool
        Whether ``X`` is a distance matrix.
    do_cocycles : bool
        Also return representative cocycles.
    metric : str
        For point clouds: ``"euclidean"`` (``"l2"``), ``"manhattan"`` (``"cityblock"``, ``"l1"``) or
        ``"chebyshev"``.
    n_perm : int, optional
        Subsample ``n_perm`` points by the greedy (furthest-point) permutation first.
    collapse_edges : bool
        (extra) Run the edge collapse of Boissonnat and Pritam before the reduction: the same diagrams,
        often much faster on low-dimensional data and trajectory segment matrices.
    n_threads : int
        (extra) Threads of the engine's local pool; the diagrams do not depend on it.
    memory_cap_mb : float, optional
        (extra) Refuse (``MemoryError``) inputs whose up-front memory estimate exceeds this many
        megabytes (default: 16 GiB).

    Returns
    -------
    dict with ``dgms`` (list of ``(k, 2)`` float64 arrays, ``inf`` deaths for essential classes),
    ``cocycles`` (per dimension, one ``(m, d + 2)`` int64 array per interval: the simplex's vertices,
    then its coefficient), ``num_edges``, ``dperm2all``, ``idx_perm`` and ``r_cover``, as ripser.py.

    Differences from ripser.py
    --------------------------
    - Distances are computed, like ripser.py's, in float64 and then rounded to float32 for the
      filtration; but with the direct formula ``sqrt(sum((x - y)**2))`` where scikit-learn uses
      ``sqrt(x.x - 2 x.y + y.y)``, so a point-cloud distance may round to a neighbouring float32 and
      move a birth or death by one float32 step. Distance matrices give identical diagrams (of a
      non-symmetric matrix, both libraries read the upper triangle).
    - ``metric`` accepts the three metrics above, not every scikit-learn metric or a callable: pass a
      distance matrix for any other.
    - Refused where ripser.py goes on: a nonzero diagonal (vertex births, ripser.py's lower-star
      filtration), ``inf`` entries (ripser.py's "no edge": give a sparse matrix without them), negative
      distances, NaN (ripser.py drops NaN sparse entries), an empty matrix (ripser.py returns
      ``[[0, inf]]``), complex input, and ``n_threads`` beyond :data:`MAX_THREADS`.
    - Within a dimension, intervals are listed in Ripser's current order (ripser.py's bundled engine
      is an older Ripser); sort them to compare. Representative cocycles may differ from ripser.py's
      by a coboundary (any representative of the class is valid).
    """
    X = np.asarray(X) if not _is_sparse(X) else X
    if np.iscomplexobj(X):
        raise _native.MemoryOfMotionError("X is complex: distances and coordinates must be real")
    if X.ndim != 2:
        raise _native.MemoryOfMotionError(f"X must be a 2-D array, got shape {X.shape}")
    if distance_matrix:
        if X.shape[0] != X.shape[1]:
            raise _native.MemoryOfMotionError("Distance matrix is not square")
    elif X.shape[0] == X.shape[1]:
        warnings.warn(
            "The input matrix is square, but the distance_matrix flag is off.  Did you mean to "
            "indicate that this was a distance matrix?"
        )
    elif X.shape[0] < X.shape[1]:
        warnings.warn(
            "The input point cloud has more columns than rows; did you mean to transpose?"
        )
    if _is_sparse(X) and not distance_matrix:
        raise _native.MemoryOfMotionError("a sparse matrix must be a distance matrix (distance_matrix=True)")
    if n_perm is not None:
        n_perm = _integer("n_perm", n_perm, low=None)
    if n_perm is not None and n_perm != 0:
        if distance_matrix and _is_sparse(X):
            raise _native.MemoryOfMotionError(
                "Greedy permutation is not supported for sparse distance matrices"
            )
        if n_perm > X.shape[0]:
            raise _native.MemoryOfMotionError(
                "Number of points in greedy permutation is greater than number of points in the point cloud"
            )
        if n_perm < 0:
            raise _native.MemoryOfMotionError(
                "Should be a strictly positive number of points in the greedy permutation"
            )
    maxdim = _integer("maxdim", maxdim, low=0, high=64)
    coeff = _integer("coeff", coeff, low=2, high=2**31 - 1)
    n_threads = _integer("n_threads", n_threads, low=1, high=MAX_THREADS)
    thresh = float(thresh)
    if math.isnan(thresh) or thresh < 0:
        raise _native.MemoryOfMotionError(f"thresh must be >= 0 (or inf), got {thresh}")
    # ripser.py hands the threshold to its engine as a float32 (beyond its range: inf, the default).
    with np.errstate(over="ignore"):
        thresh32 = np.float32(thresh)
    engine_thresh = None if np.isinf(thresh32) else float(thresh32)
    common = dict(
        maxdim=maxdim,
        thresh=engine_thresh,
        coeff=coeff,
        do_cocycles=bool(do_cocycles),
        collapse=bool(collapse_edges),
        n_threads=n_threads,
        memory_cap_mb=memory_cap_mb,
    )
    n_total = X.shape[0]
    idx_perm = np.arange(n_total)
    r_cover = 0.0
    permuted = False
    if _is_sparse(X):
        coo = X.tocoo()
        dgms, cocycles, num_edges = _native.rips_sparse(
            np.ascontiguousarray(coo.row, dtype=np.int64),
            np.ascontiguousarray(coo.col, dtype=np.int64),
            np.ascontiguousarray(coo.data, dtype=np.float32),
            n_total,
            **common,
        )
        dperm2all = X
    else:
        data = np.ascontiguousarray(X, dtype=np.float64)
        if n_perm and n_perm < n_total:
            permuted = True
            idx, radii, dperm2all = _native.greedy_permutation(
                data, int(n_perm), bool(distance_matrix), metric
            )
            idx_perm = idx
            r_cover = float(radii[-1])
            dm = np.ascontiguousarray(dperm2all[:, idx_perm])
        elif distance_matrix:
            dm = data
            dperm2all = X
        else:
            dm = _native.point_cloud_distances(data, metric)
            dperm2all = dm
        n = dm.shape[0]
        nan = np.argwhere(np.isnan(dm))
        if len(nan):
            i, j = nan[0]
            raise _native.MemoryOfMotionError(
                f"the distance matrix is NaN at row {i}, column {j}; distances must be finite numbers"
            )
        if np.any(np.diagonal(dm) != 0):
            raise _native.MemoryOfMotionError(
                "the distance matrix has a nonzero diagonal: vertex births (ripser.py's lower-star "
                "filtration) are not supported"
            )
        # Entry (i, j) for i > j read from the upper triangle, as ripser.py does.
        rows, cols = np.tril_indices(n, -1)
        lower = np.ascontiguousarray(dm[cols, rows], dtype=np.float32)
        dgms, cocycles, num_edges = _native.rips_dense(lower, n, **common)
    if permuted:
        for dim_cocycles in cocycles:
            for c in dim_cocycles:
                c[:, :-1] = idx_perm[c[:, :-1]]
    return {
        "dgms": dgms,
        "cocycles": cocycles,
        "num_edges": num_edges,
        "dperm2all": dperm2all,
        "idx_perm": idx_perm,
        "r_cover": r_cover,
    }
