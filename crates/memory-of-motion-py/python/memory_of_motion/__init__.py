"""memory_of_motion: warm-starts for optimal control from a memory of motion.

The fast parts of the Rust workspace for numpy arrays:

- :func:`ripser`: persistent homology with ripser.py's signature and return dictionary (a drop-in);
- :func:`segment_distance_matrix`, :func:`trajectory_distances`, :func:`cluster_trajectories`: the
  paper's clustering of trajectories ``(N, T, D)`` by persistent homology;
- :class:`WarmStartModel`: a Mixture-of-Experts per class (and the MLP and KNN baselines) that predicts
  an initial guess ``(xs, us)`` for a start state, for any solver (Crocoddyl's included);
- :func:`solve`: one Box-FDDP solve of a built-in problem family.

Bad input raises :class:`MemoryOfMotionError` (a ``ValueError``) with the message the ``mom`` command
line gives; files raise ``OSError``; a refused memory estimate raises ``MemoryError``.
"""

from ._native import MemoryOfMotionError, __version__
from ._ripser import ripser
from ._trajectories import cluster_trajectories, segment_distance_matrix, trajectory_distances
from ._models import WarmStartModel, families, solve

__all__ = [
    "MemoryOfMotionError",
    "WarmStartModel",
    "__version__",
    "cluster_trajectories",
    "families",
    "ripser",
    "segment_distance_matrix",
    "solve",
    "trajectory_distances",
]
