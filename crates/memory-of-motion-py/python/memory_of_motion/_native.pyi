"""Type stubs of the native module (Rust, pyo3). Use the wrappers of ``memory_of_motion``: they check
shapes and dtypes, accept scipy.sparse and keep ripser.py's signature."""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class MemoryOfMotionError(ValueError): ...

_Dgms = List[npt.NDArray[np.float64]]
_Cocycles = List[List[npt.NDArray[np.int64]]]

def rips_dense(
    lower: npt.NDArray[np.float32],
    n: int,
    maxdim: int,
    thresh: Optional[float],
    coeff: int,
    do_cocycles: bool,
    collapse: bool,
    n_threads: int,
    memory_cap_mb: Optional[float],
) -> Tuple[_Dgms, _Cocycles, int]: ...
def rips_sparse(
    rows: npt.NDArray[np.int64],
    cols: npt.NDArray[np.int64],
    values: npt.NDArray[np.float32],
    n: int,
    maxdim: int,
    thresh: Optional[float],
    coeff: int,
    do_cocycles: bool,
    collapse: bool,
    n_threads: int,
    memory_cap_mb: Optional[float],
) -> Tuple[_Dgms, _Cocycles, int]: ...
def point_cloud_distances(X: npt.NDArray[np.float64], metric: str) -> npt.NDArray[np.float64]: ...
def greedy_permutation(
    X: npt.NDArray[np.float64], n_perm: int, distance_matrix: bool, metric: str
) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def segment_distance_matrix(
    trajectories: npt.NDArray[np.float64], float32: bool, options: Optional[Dict[str, Any]] = None
) -> npt.NDArray[np.float64]: ...
def trajectory_distances(
    trajectories: npt.NDArray[np.float64], options: Optional[Dict[str, Any]] = None
) -> npt.NDArray[np.float64]: ...
def cluster_trajectories(
    trajectories: npt.NDArray[np.float64], options: Optional[Dict[str, Any]] = None
) -> Dict[str, Any]: ...
def families() -> List[str]: ...
def solve(
    family: str,
    x0: npt.NDArray[np.float64],
    init_xs: Optional[npt.NDArray[np.float64]] = None,
    init_us: Optional[npt.NDArray[np.float64]] = None,
    solver: str = "boxfddp",
    max_iter: int = 1000,
    settings: str = "",
) -> Dict[str, Any]: ...

class WarmStartModel:
    @staticmethod
    def fit(
        x0s: npt.NDArray[np.float64],
        xs: npt.NDArray[np.float64],
        us: npt.NDArray[np.float64],
        labels: npt.NDArray[np.int64],
        family: str,
        cold_control: npt.NDArray[np.float64],
        seed: int,
        max_epochs: Optional[int] = None,
    ) -> "WarmStartModel": ...
    def predict(
        self, x0: npt.NDArray[np.float64], method: str = "moe"
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def predict_ranked(self, x0: npt.NDArray[np.float64], top: int = 2) -> List[Dict[str, Any]]: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def load(path: str, family: Optional[str] = None) -> "WarmStartModel": ...
    @property
    def family(self) -> str: ...
    @property
    def nx(self) -> int: ...
    @property
    def nu(self) -> int: ...
    @property
    def horizon(self) -> int: ...
    @property
    def n_clusters(self) -> int: ...
