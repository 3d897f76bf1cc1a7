"""Warm-start models fitted on arrays, and one solve of a built-in problem family."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _native
from ._ripser import _integer


def _f64(a: Any, ndim: int, name: str) -> np.ndarray:
    if np.iscomplexobj(a):
        raise _native.MemoryOfMotionError(f"{name} is complex: it must be real")
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.ndim != ndim:
        raise _native.MemoryOfMotionError(f"{name} must have {ndim} dimensions, got shape {a.shape}")
    return a


class WarmStartModel:
    """Warm-start predictors of one system: a Mixture-of-Experts over the solutions' classes (the
    gate's most probable class picks the expert), a single MLP and a KNN regressor as baselines.

    Fit it on solutions and labels (for instance those of :func:`cluster_trajectories`), predict an
    initial guess ``(xs, us)`` for a new start state, hand it to a solver (Crocoddyl's
    ``solver.solve(list(xs), list(us))``). Files written by :meth:`save` are the model files of
    ``mom train`` / ``mom warmstart``.
    """

    def __init__(self, native: "_native.WarmStartModel") -> None:
        self._native = native

    @classmethod
    def fit(
        cls,
        x0s: Any,
        xs: Any,
        us: Any,
        labels: Any,
        *,
        family: str = "python",
        cold_control: Optional[Any] = None,
        seed: int = 0,
        max_epochs: Optional[int] = None,
    ) -> "WarmStartModel":
        """Fits every predictor.

        x0s : (n, nx) start states; xs : (n, T + 1, nx) state trajectories; us : (n, T, nu) control
        trajectories; labels : (n,) classes 0..k-1 (every class present). ``family`` names the problem
        family in the model file (a built-in name lets ``mom warmstart --solve`` use the model);
        ``cold_control`` (nu,) is the control of the ``"cold"`` method (default zeros). Training is
        deterministic for ``seed``; ``max_epochs`` caps every network's epochs (default 300).
        """
        x0s = _f64(x0s, 2, "x0s")
        xs = _f64(xs, 3, "xs")
        us = _f64(us, 3, "us")
        labels = np.ascontiguousarray(labels)
        if labels.ndim != 1 or not np.issubdtype(labels.dtype, np.integer):
            raise _native.MemoryOfMotionError(
                f"labels must be a 1-D array of integers, got shape {labels.shape} and dtype {labels.dtype}"
            )
        if len(labels) and (int(labels.max()) >= 2**31 or int(labels.min()) < 0):
            raise _native.MemoryOfMotionError(
                f"labels range over [{int(labels.min())}, {int(labels.max())}]; labels are 0, 1, 2, ... "
                "(one per class)"
            )
        seed = _integer("seed", seed, low=0, high=2**64 - 1)
        if max_epochs is not None:
            max_epochs = _integer("max_epochs", max_epochs, low=1, high=2**32)
        nu = us.shape[2]
        cold = np.zeros(nu) if cold_control is None else _f64(cold_control, 1, "cold_control")
        native = _native.WarmStartModel.fit(
            x0s, xs, us, labels.astype(np.int64), family, cold, seed, max_epochs
        )
        return cls(native)

    def predict(self, x0: Any, method: str = "moe") -> Tuple[np.ndarray, np.ndarray]:
        """The initial guess of ``method`` (``"moe"``, ``"mlp"``, ``"knn"`` or ``"cold"``) for start
        ``x0``: states ``(T + 1, nx)`` (the first row is ``x0``) and controls ``(T, nu)``. The controls are
        the model's raw output: clamp them to your problem's bounds (``mom warmstart`` clamps them to a
        built-in family's bounds, with a warning, for starts outside the training range)."""
        return self._native.predict(_f64(x0, 1, "x0"), method)

    def predict_ranked(self, x0: Any, top: int = 2) -> List[Dict[str, Any]]:
        """The guesses of the gate's ``top`` most probable classes, most probable first: dicts with
        ``cluster``, ``probability``, ``xs`` and ``us`` (try them in parallel when the gate hesitates)."""
        return self._native.predict_ranked(_f64(x0, 1, "x0"), _integer("top", top, low=1, high=2**32))

    def save(self, path: Any) -> None:
        """Writes the model file (versioned, checksummed, atomic)."""
        self._native.save(str(path))

    @classmethod
    def load(cls, path: Any, family: Optional[str] = None) -> "WarmStartModel":
        """Reads a model file, refusing one of another family when ``family`` is given."""
        return cls(_native.WarmStartModel.load(str(path), family))

    @property
    def family(self) -> str:
        return self._native.family

    @property
    def nx(self) -> int:
        return self._native.nx

    @property
    def nu(self) -> int:
        return self._native.nu

    @property
    def horizon(self) -> int:
        return self._native.horizon

    @property
    def n_clusters(self) -> int:
        return self._native.n_clusters

    def __repr__(self) -> str:
        return repr(self._native)


def families() -> List[str]:
    """The names of the built-in problem families (``solve``'s ``family``)."""
    return list(_native.families())


def solve(
    family: str,
    x0: Any,
    init_xs: Optional[Any] = None,
    init_us: Optional[Any] = None,
    *,
    solver: str = "boxfddp",
    max_iter: int = 1000,
    settings: str = "",
) -> Dict[str, Any]:
    """Solves a built-in family's problem (``families()``) from start ``x0`` with ``solver``
    (``"boxfddp"``, ``"boxddp"``, ``"fddp"``, ``"ddp"``), cold or from the guess ``init_us`` (and
    ``init_xs``). Returns ``converged``, ``iterations``, ``cost``, ``stop``, ``reason``, ``xs``, ``us``.
    ``settings`` is the family's settings as JSON (``""``: its defaults)."""
    return _native.solve(
        family,
        _f64(x0, 1, "x0"),
        None if init_xs is None else _f64(init_xs, 2, "init_xs"),
        None if init_us is None else _f64(init_us, 2, "init_us"),
        solver,
        _integer("max_iter", max_iter, low=1, high=2**32),
        settings,
    )
