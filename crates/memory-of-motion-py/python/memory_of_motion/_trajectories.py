"""Trajectory distances and the paper's clustering by persistent homology on ``(N, T, D)`` arrays."""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Union

import numpy as np

from . import _native


def _options(options: Dict[str, Any]) -> Dict[str, Any]:
    """Checks the keywords that Python would otherwise turn into OverflowError / TypeError."""
    from ._ripser import MAX_THREADS, _integer

    for key in ("join_starts", "join_ends"):
        v = options.get(key)
        if v is not None and not isinstance(v, (str, bool, np.bool_)):
            raise _native.MemoryOfMotionError(
                f'{key} = {v!r}: must be "auto", "yes" or "no" (or True / False)'
            )
    if options.get("n_threads") is not None:
        options["n_threads"] = _integer("n_threads", options["n_threads"], low=1, high=MAX_THREADS)
    for key in ("resample", "knot_stride", "filtration_trajectory_stride", "filtration_knot_stride", "max_dim"):
        if options.get(key) is not None:
            options[key] = _integer(key, options[key], low=0, high=2**32)
    if options.get("dims") is not None:
        options["dims"] = [_integer("dims", d, low=0, high=2**32) for d in options["dims"]]
    return options


def _trajectories(trajectories: Any) -> np.ndarray:
    if np.iscomplexobj(trajectories):
        raise _native.MemoryOfMotionError("trajectories are complex: they must be real")
    t = np.ascontiguousarray(trajectories, dtype=np.float64)
    if t.ndim != 3:
        raise _native.MemoryOfMotionError(
            f"trajectories must be an array of shape (N, T, D), got shape {t.shape}"
        )
    return t


_OPTION_DOC = """
    Options (keywords; ``None`` keeps the library's default)
    -------------------------------------------------------
    dims : list of int          Dimensions kept, in this order (default: all).
    weights : list of float     Per-dimension weights after the selection (default: 1).
    resample : int              Resample every trajectory to this many knots (natural cubic spline).
    knot_stride : int           Keep every k-th knot (and the last).
    simplify : float            Douglas-Peucker tolerance.
    join_starts, join_ends : "auto" | "yes" | "no"
                                Join (distance 0) the first / last segments of trajectories that share
                                their start / end point (default "auto": those within the tolerance).
    join_rel_tolerance : float  Shared means within this fraction of the bounding-box diagonal (1e-9).
    join_tolerance : float      Absolute join tolerance (overrides the relative one).
    filtration_trajectory_stride, filtration_knot_stride : int
                                Persistent homology on every s-th trajectory and k-th knot only.
    cutoff_ratio : float        Half-life rule: stop at a lifetime below this fraction of the previous
                                accepted one (0.8).
    min_lifetime : float        Half-life rule: stop at a lifetime below this (0.1).
    max_dim : int               Highest homology dimension (1).
    threshold : float           Filtration threshold (default: the enclosing radius).
    collapse : bool             Edge collapse before the persistent homology (True).
    n_threads : int             Threads of the local pools (1; results do not depend on it).
    memory_cap_mb : float       Cap on the persistent homology's memory.
    max_matrix_mb : float       Cap on one distance matrix (4096).
"""


def segment_distance_matrix(
    trajectories: Any, *, dtype: Union[type, str] = np.float32, **options: Any
) -> np.ndarray:
    """The ``(S, S)`` distance matrix of all segments of all trajectories.

    ``trajectories`` is ``(N, T, D)``; segments are numbered trajectory by trajectory, so
    ``S = N (T - 1)`` without preprocessing. Consecutive segments of a trajectory are at distance 0 and
    shared starts and ends are joined (the paper's post-processing for time series). ``dtype`` float32
    (the default, as the clustering computes it) or float64 selects the precision of the computation;
    the result is a float64 array either way, ready for ``ripser(D, distance_matrix=True)``.
    """
    float32 = np.dtype(dtype) == np.float32
    if not float32 and np.dtype(dtype) != np.float64:
        raise _native.MemoryOfMotionError(f"dtype must be float32 or float64, got {dtype}")
    return _native.segment_distance_matrix(_trajectories(trajectories), float32, _options(options))


def trajectory_distances(trajectories: Any, **options: Any) -> np.ndarray:
    """The ``(N, N)`` distance between trajectories: the Hausdorff distance between their segment sets
    under the same post-processing (what single linkage labels with)."""
    return _native.trajectory_distances(_trajectories(trajectories), _options(options))


def cluster_trajectories(trajectories: Any, **options: Any) -> Dict[str, Any]:
    """Clusters trajectories ``(N, T, D)`` by their topology, as the paper does.

    The number of clusters comes from the persistent H1 of the segment distance matrix (the half-life
    rule); every trajectory is labelled by single linkage on :func:`trajectory_distances`.

    Returns a dict: ``num_clusters``, ``labels`` (int64, by first appearance), ``h1`` and ``h0``
    (``(k, 2)`` diagrams, ``inf`` for essential classes), ``h1_lifetimes`` (decreasing),
    ``accepted_bars``, ``cut_lifetime``, ``separating_distance``, ``linkage_cut_distance``,
    ``n_segments``, ``n_filtration_trajectories``, ``n_trajectories``, ``joined_start_pairs``,
    ``joined_end_pairs``, ``timings`` (seconds per step) and ``warnings``.
    """
    return _native.cluster_trajectories(_trajectories(trajectories), _options(options))


for _f in (segment_distance_matrix, trajectory_distances, cluster_trajectories):
    _f.__doc__ = (_f.__doc__ or "") + _OPTION_DOC
