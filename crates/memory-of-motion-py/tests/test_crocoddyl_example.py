"""The Crocoddyl example runs end to end: a memory solved by Crocoddyl's BoxFDDP, clustered into its two
modes, a Mixture-of-Experts fitted on them, and warm starts of Crocoddyl that take fewer iterations."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))

import crocoddyl_unicycle  # noqa: E402


def test_crocoddyl_warm_start_takes_fewer_iterations_than_cold():
    s = crocoddyl_unicycle.run(n_train=30, n_test=6, seed=1, verbose=False)
    assert s["n_train"] >= 25
    assert min(s["truth_counts"]) > 0, "both modes must be in the memory"
    assert s["num_clusters"] == 2 and s["labels_match_truth"], s
    m = s["methods"]
    assert m["moe"]["converged"] == 6
    assert m["moe"]["mean_iterations"] < m["cold"]["mean_iterations"], m
    # The MoE's guess is already near the optimum of its mode: at most the cold start's cost.
    assert m["moe"]["mean_cost"] <= m["cold"]["mean_cost"] * (1 + 1e-6), m
