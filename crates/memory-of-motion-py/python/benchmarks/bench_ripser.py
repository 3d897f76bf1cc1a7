"""memory_of_motion.ripser against ripser.py and giotto-ph, on the same arrays, in one run.

In-process call time of each library's Python entry point (the median of ``--reps`` calls after one
untimed call; on inputs where ripser.py needs over 5 s, the first call itself), identical diagrams checked on every input. Inputs: random point clouds and the segment
distance matrices of the paper's systems' trajectories (1000 and 2500 segments). Writes a JSON file and
prints a table of ratios.

    python crates/memory-of-motion-py/python/benchmarks/bench_ripser.py --out results/python-bench.json
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from typing import Any, Callable, Dict, List

import numpy as np

import memory_of_motion as mom


def _sorted(d: np.ndarray) -> np.ndarray:
    d = np.asarray(d, dtype=np.float64).reshape(-1, 2)
    return d[np.lexsort((d[:, 1], d[:, 0]))]


def _same(a: List[np.ndarray], b: List[np.ndarray]) -> bool:
    return len(a) == len(b) and all(
        _sorted(x).shape == _sorted(y).shape and np.array_equal(_sorted(x), _sorted(y)) for x, y in zip(a, b)
    )


def _time(f: Callable[[], Any], reps: int) -> float:
    """Median of ``reps`` timed calls (the caller made the warm-up call)."""
    ts = []
    for _ in range(max(reps, 1)):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def two_way_paths(rng: np.random.Generator, n: int, knots: int) -> np.ndarray:
    """Paths around a hole, above and below (the shape of the paper's cart-pole and maze memories)."""
    t = np.linspace(0.0, 1.0, knots)
    out = []
    for k in range(n):
        h = (1.0 if k % 2 else -1.0) * rng.uniform(0.8, 1.2)
        y0 = rng.uniform(-0.3, 0.3)
        x = -2.0 + 4.0 * t
        y = y0 * (1 - t) + h * np.sin(np.pi * t)
        z = 0.3 * rng.standard_normal() * np.sin(2 * np.pi * t)
        out.append(np.column_stack([x, y, z]))
    return np.stack(out)


def cartpole_states(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` solutions of the paper's cart-pole swing-up from random starts (Box-FDDP), in the clustering's
    SO(2) form ``[x, cos th, sin th, xd / 10, thd / 10]``."""
    half = np.array([1.0, np.pi, 1.0, np.pi / 2])
    out = []
    while len(out) < n:
        r = mom.solve("paper-cartpole", rng.uniform(-half, half))
        if r["converged"]:
            xs = r["xs"]
            out.append(np.column_stack(
                [xs[:, 0], np.cos(xs[:, 1]), np.sin(xs[:, 1]), 0.1 * xs[:, 2], 0.1 * xs[:, 3]]
            ))
    return np.stack(out)


def inputs(rng: np.random.Generator, quick: bool) -> Dict[str, Dict[str, Any]]:
    cases: Dict[str, Dict[str, Any]] = {}
    for n, dim in [(500, 2), (1000, 3), (300, 8)]:
        cases[f"cloud_{n}x{dim}"] = {"X": rng.standard_normal((n, dim)), "distance_matrix": False, "maxdim": 1}
    cases["cloud_150x4_h2"] = {"X": rng.standard_normal((150, 4)), "distance_matrix": False, "maxdim": 2}
    # Segment matrices as the clustering builds them (consecutive segments at 0, shared ends joined):
    # smooth paths around a hole, and real cart-pole solutions resampled to 26 knots.
    for segments, (n, knots) in [(1000, (40, 26)), (2500, (100, 26))]:
        D = mom.segment_distance_matrix(two_way_paths(rng, n, knots))
        assert D.shape == (segments, segments)
        cases[f"paths_segments_{segments}"] = {"X": D, "distance_matrix": True, "maxdim": 1}
    if not quick:
        D = mom.segment_distance_matrix(cartpole_states(rng, 40), resample=26)
        assert D.shape == (1000, 1000)
        cases["cartpole_segments_1000"] = {"X": D, "distance_matrix": True, "maxdim": 1}
    return cases


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--slow-reps", type=int, default=0,
                   help="timed calls on inputs where one call exceeds 5 s (0: time the single call)")
    p.add_argument("--only", help="comma-separated input names to run (default: all)")
    p.add_argument("--quick", action="store_true", help="leave out the real cart-pole segment matrix")
    p.add_argument("--skip", default="",
                   help="comma-separated INPUT:TOOL pairs not to run (e.g. cartpole_segments_1000:giotto_ph_collapse, "
                        "662 s per call); their times are null")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="write the results as JSON here")
    a = p.parse_args()

    import ripser as ripser_py
    from gph import ripser_parallel

    rng = np.random.default_rng(a.seed)
    rows = []
    only = set(a.only.split(",")) if a.only else None
    for name, c in inputs(rng, a.quick).items():
        if only is not None and name not in only:
            continue
        X, dm, maxdim = c["X"], c["distance_matrix"], c["maxdim"]
        ours = lambda: mom.ripser(X, maxdim=maxdim, distance_matrix=dm)  # noqa: E731
        ours_c = lambda: mom.ripser(X, maxdim=maxdim, distance_matrix=dm, collapse_edges=True)  # noqa: E731
        theirs = lambda: ripser_py.ripser(X, maxdim=maxdim, distance_matrix=dm)  # noqa: E731
        metric = "precomputed" if dm else "euclidean"
        giotto = lambda: ripser_parallel(X, maxdim=maxdim, metric=metric, n_threads=1)  # noqa: E731
        giotto_c = lambda: ripser_parallel(X, maxdim=maxdim, metric=metric, n_threads=1, collapse_edges=True)  # noqa: E731
        fns = [("ripser_py", theirs), ("giotto_ph", giotto), ("giotto_ph_collapse", giotto_c),
               ("ours", ours), ("ours_collapse", ours_c)]
        skip = {t for pair in a.skip.split(",") if pair for i, t in [pair.split(":", 1)] if i == name}
        fns = [(k, f) for k, f in fns if k not in skip or k in ("ripser_py", "ours", "ours_collapse")]
        first: Dict[str, float] = {}
        dgms: Dict[str, Any] = {}
        for k, f in fns:
            t0 = time.perf_counter()
            dgms[k] = f()["dgms"]
            first[k] = time.perf_counter() - t0
        ref = dgms["ripser_py"]
        same = {k: _same(dgms[k], ref) for k, _ in fns[1:]}
        slow = first["ripser_py"] > 5.0
        reps = a.slow_reps if slow else a.reps
        # The first calls were the untimed warm-up; on slow inputs with --slow-reps 0 they are the timing.
        t: Dict[str, Any] = {k: (first[k] if slow and reps == 0 else _time(f, reps)) for k, f in fns}
        for k in skip:
            t.setdefault(k, None)
        nan = float("nan")
        g, gc = t.get("giotto_ph") or nan, t.get("giotto_ph_collapse") or nan
        best = min(t["ours"], t["ours_collapse"])
        row = {
            "input": name,
            "n": int(X.shape[0]),
            "maxdim": maxdim,
            "seconds": t,
            "identical_diagrams": same,
            "timed_calls": 1 if slow and reps == 0 else reps,
            "speedup_vs_ripser_py": t["ripser_py"] / t["ours"],
            "speedup_vs_ripser_py_collapse": t["ripser_py"] / t["ours_collapse"],
            "speedup_vs_giotto_ph": g / t["ours"],
            "speedup_vs_giotto_ph_collapse": gc / t["ours_collapse"],
            "best_speedup_vs_ripser_py": t["ripser_py"] / best,
            "best_speedup_vs_giotto_ph": min(g, gc) / best,
        }
        print(
            f"{name:<22} ripser.py {t['ripser_py']:8.3f}s  giotto-ph {g:8.3f}s / {gc:8.3f}s  "
            f"ours {t['ours']:8.3f}s  ours+collapse {t['ours_collapse']:8.3f}s  "
            f"x ripser.py {row['speedup_vs_ripser_py']:5.1f} / {row['speedup_vs_ripser_py_collapse']:5.1f}  "
            f"x giotto {row['speedup_vs_giotto_ph']:5.2f} / {row['speedup_vs_giotto_ph_collapse']:5.2f}  "
            f"same {same}",
            flush=True,
        )
        # Skipped tools' ratios are NaN above; JSON gets null.
        rows.append({k: (None if isinstance(v, float) and v != v else v) for k, v in row.items()})
        _write(a, rows)


def _write(a: argparse.Namespace, rows: List[Dict[str, Any]]) -> None:
    """Writes the rows so far (atomically), so that an interrupted run keeps what it measured."""
    result = {
        "format": "memory-of-motion python ripser benchmark",
        "version": 1,
        "machine": platform.platform(),
        "python": platform.python_version(),
        "reps": a.reps,
        "slow_reps": a.slow_reps,
        "seed": a.seed,
        "rows": rows,
    }
    if a.out:
        import os
        import tempfile

        d = os.path.dirname(os.path.abspath(a.out))
        os.makedirs(d, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump(result, f, indent=2)
        os.replace(tmp, a.out)


if __name__ == "__main__":
    main()
