"""Warm-start models fitted on arrays, their files (shared with the `mom` command line) and `solve`."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import memory_of_motion as mom

REPO = Path(__file__).resolve().parents[3]


def mom_binary():
    """The `mom` command line: $MOM_BIN (the test script sets it), else the release build."""
    path = os.environ.get("MOM_BIN")
    if path:
        assert Path(path).is_file(), f"MOM_BIN={path} does not exist"
        return path
    path = REPO / "target" / "release" / "mom"
    if not path.is_file():
        pytest.skip("no mom binary: build it with `cargo build --release -p memory-of-motion` or set MOM_BIN")
    return str(path)


@pytest.fixture(scope="module")
def cartpole_memory():
    """30 solutions of the paper's cart-pole swing-up from random starts, labelled by swing direction."""
    rng = np.random.default_rng(7)
    half = np.array([1.0, np.pi, 1.0, np.pi / 2])
    x0s, xs, us = [], [], []
    while len(x0s) < 30:
        x0 = rng.uniform(-half, half)
        r = mom.solve("paper-cartpole", x0)
        if r["converged"]:
            x0s.append(x0)
            xs.append(r["xs"])
            us.append(r["us"])
    x0s, xs, us = np.array(x0s), np.array(xs), np.array(us)
    # Which way the pole swings up: the sign of its mean angular velocity.
    labels = (xs[:, :, 3].mean(axis=1) > 0).astype(np.int64)
    assert 0 < labels.sum() < 30
    return x0s, xs, us, labels


@pytest.fixture(scope="module")
def model(cartpole_memory):
    x0s, xs, us, labels = cartpole_memory
    return mom.WarmStartModel.fit(x0s, xs, us, labels, family="paper-cartpole", seed=3, max_epochs=80)


def test_families():
    fams = mom.families()
    assert {"paper-cartpole", "quadrotor-maze", "paper-quadrotor", "crocoddyl-cartpole"} <= set(fams)


def test_solve_cold_and_warm(cartpole_memory):
    x0s, xs, us, _ = cartpole_memory
    cold = mom.solve("paper-cartpole", x0s[0])
    assert cold["converged"] and cold["iterations"] > 1
    assert cold["xs"].shape == xs[0].shape and cold["us"].shape == us[0].shape
    np.testing.assert_array_equal(cold["xs"][0], x0s[0])
    # From its own solution the solver converges again at once, never to a higher cost. (The project's
    # default stops once the squared control gradient is below 5e-5, so a restart may still polish the
    # cost in its sixth digit: 4.1726645 -> 4.1726514 on this start.)
    warm = mom.solve("paper-cartpole", x0s[0], cold["xs"], cold["us"])
    assert warm["converged"] and warm["iterations"] < cold["iterations"]
    assert warm["cost"] <= cold["cost"] * (1 + 1e-12)
    assert (cold["cost"] - warm["cost"]) / cold["cost"] < 1e-5
    for solver in ("fddp", "boxddp", "ddp"):
        assert mom.solve("paper-cartpole", x0s[0], solver=solver, max_iter=500)["iterations"] >= 1


def test_model_shapes_and_properties(model, cartpole_memory):
    x0s, xs, us, _ = cartpole_memory
    assert (model.family, model.nx, model.nu, model.n_clusters) == ("paper-cartpole", 4, 1, 2)
    assert model.horizon == us.shape[1]
    assert "paper-cartpole" in repr(model)
    for method in ("moe", "mlp", "knn", "cold"):
        gx, gu = model.predict(x0s[1], method)
        assert gx.shape == xs.shape[1:] and gu.shape == us.shape[1:]
        assert np.all(np.isfinite(gx)) and np.all(np.isfinite(gu))
        np.testing.assert_array_equal(gx[0], x0s[1])
    _, cold_u = model.predict(x0s[1], "cold")
    np.testing.assert_array_equal(cold_u, 0.0)


def test_predict_ranked(model, cartpole_memory):
    x0 = cartpole_memory[0][2]
    ranked = model.predict_ranked(x0, top=2)
    assert [r["cluster"] for r in ranked] in ([0, 1], [1, 0])
    p = [r["probability"] for r in ranked]
    assert p[0] >= p[1] and sum(p) == pytest.approx(1.0, abs=1e-9)
    gx, gu = model.predict(x0, "moe")
    np.testing.assert_array_equal(ranked[0]["xs"], gx)
    np.testing.assert_array_equal(ranked[0]["us"], gu)


def test_fit_is_deterministic_for_a_seed(cartpole_memory, model):
    x0s, xs, us, labels = cartpole_memory
    again = mom.WarmStartModel.fit(x0s, xs, us, labels, family="paper-cartpole", seed=3, max_epochs=80)
    for method in ("moe", "mlp", "knn"):
        for a, b in zip(model.predict(x0s[4], method), again.predict(x0s[4], method)):
            np.testing.assert_array_equal(a, b)


def test_warm_start_from_the_model_beats_cold_on_average(model):
    rng = np.random.default_rng(11)
    half = np.array([1.0, np.pi, 1.0, np.pi / 2])
    cold_it, warm_it = [], []
    for _ in range(10):
        x0 = rng.uniform(-half, half)
        cold = mom.solve("paper-cartpole", x0)
        gx, gu = model.predict(x0, "moe")
        warm = mom.solve("paper-cartpole", x0, gx, gu)
        cold_it.append(cold["iterations"])
        warm_it.append(warm["iterations"])
    assert np.mean(warm_it) < np.mean(cold_it), (warm_it, cold_it)


def test_save_load_roundtrip_and_the_command_line_reads_it(model, cartpole_memory, tmp_path):
    path = tmp_path / "cartpole.model"
    model.save(path)
    loaded = mom.WarmStartModel.load(path)
    x0 = cartpole_memory[0][5]
    for method in ("moe", "mlp", "knn"):
        for a, b in zip(model.predict(x0, method), loaded.predict(x0, method)):
            np.testing.assert_array_equal(a, b)
    with pytest.raises(mom.MemoryOfMotionError, match="quadrotor-maze"):
        mom.WarmStartModel.load(path, family="quadrotor-maze")
    out = subprocess.run(
        [mom_binary(), "warmstart", "--model", str(path), "--x0", ",".join(repr(float(v)) for v in x0),
         "--method", "moe", "--solve", "--json"],
        capture_output=True, text=True, check=True,
    )
    res = json.loads(out.stdout)
    gx, gu = model.predict(x0, "moe")
    np.testing.assert_array_equal(np.array(res["xs"]), gx)
    # `mom warmstart` knows the family's control bounds (the paper cart-pole's +-10 N) and clamps the
    # predicted controls to them; `predict` returns the model's raw output.
    np.testing.assert_array_equal(np.array(res["us"]), np.clip(gu, -10.0, 10.0))
    assert res["solution"]["converged"]
