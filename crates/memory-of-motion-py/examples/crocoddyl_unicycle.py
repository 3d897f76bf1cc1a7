"""A memory of motion for a Crocoddyl problem with two solution modes, end to end.

A unicycle drives from the left of a round obstacle to a goal on its right. It can pass above or below
the obstacle: two locally optimal families of solutions, a textbook multimodal problem. This script

1. solves ``n_train`` random starts with Crocoddyl's ``SolverBoxFDDP`` (cold: the start state at every
   knot, zero controls), in Python;
2. clusters the solutions' paths by their topology with :func:`memory_of_motion.cluster_trajectories`
   (the hole around the obstacle is one long-lived H1 class: two clusters);
3. fits the Mixture-of-Experts and the class-agnostic baselines (:class:`memory_of_motion.WarmStartModel`);
4. solves ``n_test`` new starts with Crocoddyl from the cold guess and from each method's ``predict``
   (``solver.solve(init_xs, init_us)``) and prints the iterations.

Run it with ``python examples/crocoddyl_unicycle.py`` (needs ``crocoddyl==3.2.1 pin==4.0.0
libpinocchio==4.0.0``; the default Pinocchio 4.1.0 segfaults inside ``solve()``).
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any, Dict, List

import numpy as np

import crocoddyl
import memory_of_motion as mom

DT = 0.1
HORIZON = 40
OBSTACLE_RADIUS = 0.5
SAFETY = 0.25  # the penalty acts within OBSTACLE_RADIUS + SAFETY of the centre
GOAL = np.array([2.0, 0.0, 0.0])
W_CONTROL = 0.1
W_OBSTACLE = 200.0
W_GOAL = 100.0
U_LB = np.array([-3.0, -4.0])  # forward speed (m/s), turn rate (rad/s)
U_UB = np.array([3.0, 4.0])


class UnicycleObstacle(crocoddyl.ActionModelAbstract):
    """Unicycle ``(x, y, heading)`` with controls ``(speed, turn rate)``, explicit Euler steps of ``DT``,
    costs as Gauss-Newton residuals: control effort and a one-sided penalty ``max(0, R - |p|)`` on the
    distance to the obstacle at the origin; the terminal model charges the distance to the goal."""

    def __init__(self, terminal: bool = False) -> None:
        nr = 3  # terminal: goal (3); running: control (2) + obstacle (1)
        crocoddyl.ActionModelAbstract.__init__(self, crocoddyl.StateVector(3), 2, nr)
        self.terminal = terminal
        self.u_lb = U_LB.copy()
        self.u_ub = U_UB.copy()

    @staticmethod
    def _obstacle(x: np.ndarray):
        d = float(np.hypot(x[0], x[1]))
        gap = OBSTACLE_RADIUS + SAFETY - d
        if gap <= 0.0 or d == 0.0:
            return 0.0, np.zeros(3)
        s = np.sqrt(W_OBSTACLE)
        jac = np.array([-x[0] / d, -x[1] / d, 0.0]) * s
        return s * gap, jac

    def calc(self, data, x, u=None):
        if self.terminal or u is None:
            r = np.sqrt(W_GOAL) * (x - GOAL)
            data.r[:] = r
            data.cost = 0.5 * float(r @ r)
            data.xnext[:] = x
            return
        v, w = u
        th = x[2]
        data.xnext[:] = x + DT * np.array([v * np.cos(th), v * np.sin(th), w])
        r_obs, _ = self._obstacle(x)
        r = np.concatenate([np.sqrt(W_CONTROL) * np.asarray(u), [r_obs]])
        data.r[:] = r
        data.cost = 0.5 * float(r @ r)

    def calcDiff(self, data, x, u=None):
        if self.terminal or u is None:
            data.Lx[:] = W_GOAL * (x - GOAL)
            data.Lxx[:, :] = W_GOAL * np.eye(3)
            data.Fx[:, :] = np.eye(3)
            return
        v, w = u
        th = x[2]
        data.Fx[:, :] = np.array(
            [[1.0, 0.0, -DT * v * np.sin(th)], [0.0, 1.0, DT * v * np.cos(th)], [0.0, 0.0, 1.0]]
        )
        data.Fu[:, :] = np.array([[DT * np.cos(th), 0.0], [DT * np.sin(th), 0.0], [0.0, DT]])
        r_obs, j_obs = self._obstacle(x)
        data.Lx[:] = r_obs * j_obs
        data.Lxx[:, :] = np.outer(j_obs, j_obs)
        data.Lu[:] = W_CONTROL * np.asarray(u)
        data.Luu[:, :] = W_CONTROL * np.eye(2)
        data.Lxu[:, :] = 0.0


RUNNING = UnicycleObstacle()
TERMINAL = UnicycleObstacle(terminal=True)


def sample_starts(n: int, rng: np.random.Generator) -> np.ndarray:
    """Starts left of the obstacle: x = -2, y in [-0.4, 0.4], heading in [-0.3, 0.3]."""
    return np.column_stack(
        [np.full(n, -2.0), rng.uniform(-0.4, 0.4, n), rng.uniform(-0.3, 0.3, n)]
    )


def crocoddyl_solve(x0: np.ndarray, init_xs=None, init_us=None, max_iter: int = 200) -> Dict[str, Any]:
    """One Crocoddyl BoxFDDP solve; the cold guess is ``x0`` at every knot and zero controls."""
    problem = crocoddyl.ShootingProblem(np.asarray(x0, dtype=float), [RUNNING] * HORIZON, TERMINAL)
    solver = crocoddyl.SolverBoxFDDP(problem)
    solver.th_stop = 1e-9
    if init_xs is None:
        init_xs = [np.asarray(x0, dtype=float)] * (HORIZON + 1)
        init_us = [np.zeros(2)] * HORIZON
    else:
        init_xs = [np.asarray(x, dtype=float) for x in init_xs]
        init_us = [np.asarray(u, dtype=float) for u in init_us]
    t = time.perf_counter()
    converged = solver.solve(init_xs, init_us, max_iter, False)
    elapsed = time.perf_counter() - t
    return {
        "converged": bool(converged),
        "iterations": int(solver.iter),
        "cost": float(solver.cost),
        "seconds": elapsed,
        "xs": np.array(solver.xs),
        "us": np.array(solver.us),
    }


def side(xs: np.ndarray) -> int:
    """Ground truth of a path: 1 above the obstacle, 0 below (the sign of y where the path passes x = 0)."""
    k = int(np.argmin(np.abs(xs[:, 0])))
    return int(xs[k, 1] > 0.0)


def run(n_train: int = 40, n_test: int = 10, seed: int = 0, verbose: bool = True) -> Dict[str, Any]:
    rng = np.random.default_rng(seed)
    x0_train = sample_starts(n_train, rng)
    sols = [crocoddyl_solve(x0) for x0 in x0_train]
    keep = [i for i, s in enumerate(sols) if s["converged"]]
    x0_train = x0_train[keep]
    xs = np.stack([sols[i]["xs"] for i in keep])
    us = np.stack([sols[i]["us"] for i in keep])
    truth = np.array([side(x) for x in xs])

    # The paths (x, y) cluster by the hole the obstacle leaves between them.
    clusters = mom.cluster_trajectories(xs[:, :, :2])
    labels = clusters["labels"]
    model = mom.WarmStartModel.fit(x0_train, xs, us, labels, family="crocoddyl-unicycle", seed=seed)

    x0_test = sample_starts(n_test, rng)
    methods = ["cold", "mlp", "knn", "moe"]
    table: Dict[str, List[Dict[str, Any]]] = {m: [] for m in methods}
    for x0 in x0_test:
        for m in methods:
            if m == "cold":
                r = crocoddyl_solve(x0)
            else:
                gx, gu = model.predict(x0, m)
                r = crocoddyl_solve(x0, gx, gu)
            table[m].append(
                {"iterations": r["iterations"], "converged": r["converged"], "cost": r["cost"],
                 "seconds": r["seconds"]}
            )
    summary = {
        "n_train": int(len(keep)),
        "num_clusters": int(clusters["num_clusters"]),
        "h1_lifetimes": [float(v) for v in clusters["h1_lifetimes"][:3]],
        "truth_counts": [int((truth == 0).sum()), int((truth == 1).sum())],
        "labels_match_truth": bool(
            len(set(zip(labels.tolist(), truth.tolist()))) == clusters["num_clusters"]
        ),
        "methods": {
            m: {
                "mean_iterations": float(np.mean([r["iterations"] for r in rows])),
                "median_iterations": float(np.median([r["iterations"] for r in rows])),
                "converged": int(sum(r["converged"] for r in rows)),
                "mean_cost": float(np.mean([r["cost"] for r in rows])),
                "mean_ms": 1e3 * float(np.mean([r["seconds"] for r in rows])),
            }
            for m, rows in table.items()
        },
    }
    if verbose:
        print(
            f"memory: {summary['n_train']} Crocoddyl solutions, {summary['num_clusters']} clusters "
            f"(top H1 lifetimes {', '.join(f'{v:.3f}' for v in summary['h1_lifetimes'])}), "
            f"above/below {summary['truth_counts'][1]}/{summary['truth_counts'][0]}"
        )
        print(f"{'method':<6} {'mean it':>8} {'median it':>10} {'converged':>10} {'mean cost':>10} {'ms':>8}")
        for m, s in summary["methods"].items():
            print(
                f"{m:<6} {s['mean_iterations']:>8.1f} {s['median_iterations']:>10.1f} "
                f"{s['converged']:>6}/{n_test:<3} {s['mean_cost']:>10.3f} {s['mean_ms']:>8.1f}"
            )
    return summary


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--train", type=int, default=40)
    p.add_argument("--test", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", help="also write the summary to this file")
    a = p.parse_args()
    summary = run(a.train, a.test, a.seed)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(summary, f, indent=2)


if __name__ == "__main__":
    main()
