"""Trajectory distances and the persistent-homology clustering on (N, T, D) arrays."""

import numpy as np
import pytest

import memory_of_motion as mom


def two_way_paths(rng, n_per_side=10, knots=25, noise=0.02):
    """Paths from (-2, y0) to (2, 0) passing above (label 1) or below (label 0) a hole at the origin."""
    t = np.linspace(0.0, 1.0, knots)
    paths, truth = [], []
    for side in (1, 0):
        for _ in range(n_per_side):
            y0 = rng.uniform(-0.3, 0.3)
            h = (1.0 if side else -1.0) * rng.uniform(0.9, 1.2)
            x = -2.0 + 4.0 * t
            y = y0 * (1 - t) + h * np.sin(np.pi * t) + noise * rng.standard_normal(knots) * np.sin(np.pi * t)
            paths.append(np.column_stack([x, y]))
            truth.append(side)
    return np.stack(paths), np.array(truth)


def _point_segment(p, a, b):
    ab = b - a
    den = ab @ ab
    s = 0.0 if den == 0 else np.clip((p - a) @ ab / den, 0.0, 1.0)
    return np.linalg.norm(p - (a + s * ab))


def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def brute_segment_distance_2d(a, b, c, d):
    """Closest distance of segments ab and cd in the plane: 0 if they cross, else the least of the
    four endpoint-to-segment distances."""
    d1, d2 = _cross(c, d, a), _cross(c, d, b)
    d3, d4 = _cross(a, b, c), _cross(a, b, d)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return 0.0
    return min(_point_segment(a, c, d), _point_segment(b, c, d), _point_segment(c, a, b), _point_segment(d, a, b))


def test_segment_matrix_against_brute_force(rng):
    trajs = rng.standard_normal((4, 6, 2)).cumsum(axis=1)
    D = mom.segment_distance_matrix(trajs, dtype=np.float64, join_starts="no", join_ends="no")
    n, t = trajs.shape[:2]
    s = n * (t - 1)
    assert D.shape == (s, s) and D.dtype == np.float64
    np.testing.assert_array_equal(D, D.T)
    np.testing.assert_array_equal(np.diagonal(D), 0.0)
    for i in range(s):
        for j in range(i):
            ti, ki, tj, kj = i // (t - 1), i % (t - 1), j // (t - 1), j % (t - 1)
            if ti == tj and abs(ki - kj) == 1:
                assert D[i, j] == 0.0  # consecutive segments of a trajectory
                continue
            want = brute_segment_distance_2d(trajs[ti, ki], trajs[ti, ki + 1], trajs[tj, kj], trajs[tj, kj + 1])
            assert D[i, j] == pytest.approx(want, abs=1e-9), (i, j)
    D32 = mom.segment_distance_matrix(trajs, join_starts="no", join_ends="no")
    np.testing.assert_allclose(D32, D, rtol=1e-6, atol=1e-6)


def test_shared_starts_are_joined(rng):
    trajs = rng.standard_normal((3, 5, 3))
    trajs[:, 0] = trajs[0, 0]  # one start for all
    D = mom.segment_distance_matrix(trajs)
    firsts = [k * 4 for k in range(3)]
    assert all(D[a, b] == 0.0 for a in firsts for b in firsts)
    D_no = mom.segment_distance_matrix(trajs, join_starts="no")
    assert D_no[firsts[1], firsts[0]] == pytest.approx(
        mom.segment_distance_matrix(trajs[:2], join_starts="no")[4, 0]
    )


def test_trajectory_distances_are_hausdorff_of_segment_sets(rng):
    trajs = rng.standard_normal((5, 7, 2)).cumsum(axis=1)
    opts = dict(join_starts="no", join_ends="no")
    S = mom.segment_distance_matrix(trajs, dtype=np.float64, **opts)
    H = mom.trajectory_distances(trajs, **opts)
    n, m = 5, 6
    assert H.shape == (n, n)
    for a in range(n):
        for b in range(n):
            block = S[a * m:(a + 1) * m, b * m:(b + 1) * m]
            want = max(block.min(axis=1).max(), block.min(axis=0).max())
            assert H[a, b] == pytest.approx(want, abs=1e-9)


def test_two_way_paths_give_two_clusters(rng):
    trajs, truth = two_way_paths(rng)
    r = mom.cluster_trajectories(trajs)
    assert r["num_clusters"] == 2
    labels = r["labels"]
    assert labels.dtype == np.int64 and labels.shape == (20,)
    # Labels are the truth up to renaming.
    assert len(set(zip(labels.tolist(), truth.tolist()))) == 2
    lifetimes = r["h1_lifetimes"]
    assert np.all(np.diff(lifetimes) <= 0)
    assert lifetimes[0] > 0.5  # the hole of radius ~1 between the two families
    assert r["h1"].shape[1] == 2 and r["n_segments"] == 20 * 24 and r["n_trajectories"] == 20
    assert set(r["timings"]) and all(v >= 0 for v in r["timings"].values())


def test_one_family_is_one_cluster(rng):
    trajs, truth = two_way_paths(rng)
    r = mom.cluster_trajectories(trajs[truth == 1])
    assert r["num_clusters"] == 1
    assert np.all(r["labels"] == 0)


def test_clustering_is_deterministic_and_thread_independent(rng):
    trajs, _ = two_way_paths(rng)
    a = mom.cluster_trajectories(trajs, n_threads=1)
    b = mom.cluster_trajectories(trajs, n_threads=2)
    np.testing.assert_array_equal(a["labels"], b["labels"])
    np.testing.assert_array_equal(a["h1"], b["h1"])


def test_options_are_applied(rng):
    trajs, truth = two_way_paths(rng)
    # Clustering the x coordinate alone cannot see the hole.
    r = mom.cluster_trajectories(trajs, dims=[0])
    assert r["num_clusters"] == 1
    r = mom.cluster_trajectories(trajs, resample=10, knot_stride=1)
    assert r["n_segments"] == 20 * 9 and r["num_clusters"] == 2
