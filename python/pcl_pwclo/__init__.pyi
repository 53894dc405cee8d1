# Type stub of the package pcl_pwclo (python/src/module.cpp, python/pcl_pwclo/*.py).
from typing import Dict, Iterable, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Points = npt.NDArray[Union[np.float32, np.float64]]  # (N, 3) or (N, 4): x y z [intensity]
_Poses = npt.ArrayLike  # (n, 4, 4), (n, 3, 4) or (n, 12)

class Error(RuntimeError):
    """pcl_pwclo::Error from the C++ library (bad input or option), with its message."""

class RegistrationResult:
    @property
    def transform(self) -> npt.NDArray[np.float64]: ...  # (4, 4): source -> target frame
    @property
    def fitness(self) -> float: ...  # PCL's getFitnessScore(), m^2 (computed when first read)
    def fitness_score(self, max_range: float = ...) -> float: ...  # getFitnessScore(max_range)
    @property
    def converged(self) -> bool: ...
    @property
    def mask_points(self) -> npt.NDArray[np.float32]: ...  # (M, 3), source frame
    @property
    def mask_weights(self) -> npt.NDArray[np.float32]: ...  # (M,)
    @property
    def level_transforms(self) -> List[npt.NDArray[np.float64]]: ...  # 4 x (4, 4)
    @property
    def ground_aligned(self) -> bool: ...
    @property
    def refinement_start(self) -> int: ...
    @property
    def refinement_iterations(self) -> int: ...

class OdometryResult:
    @property
    def poses(self) -> npt.NDArray[np.float64]: ...  # (n, 4, 4), scan 0's frame
    @property
    def relatives(self) -> npt.NDArray[np.float64]: ...  # (n, 4, 4), scan j -> scan j-1
    @property
    def converged(self) -> npt.NDArray[np.bool_]: ...  # (n,)
    @property
    def register_ms(self) -> npt.NDArray[np.float64]: ...  # (n,)

class Registration:
    model_path: str
    num_points: int
    ground_alignment: bool
    refinement: str  # "none", "point-to-plane", "gicp", "vgicp", "pcl-gicp"
    refinement_iterations: int
    seed: int
    threads: int
    minimum_range: float
    device: str
    max_iterations: int
    guess_prewarp: bool
    guess_warped_start: bool
    mount_yaw: float
    @property
    def ground_cut(self) -> float: ...
    def __init__(
        self,
        *,
        model_path: Optional[str] = None,
        num_points: int = 0,
        ground_alignment: bool = False,
        refinement: str = "gicp",
        refinement_iterations: int = 30,
        seed: int = 1,
        threads: int = 0,
        minimum_range: float = 1.0,
        device: str = "cpu",
        sensor_height: Optional[float] = None,
        max_iterations: int = 1,
        guess_prewarp: bool = False,
    ) -> None: ...
    def register(
        self,
        source: _Points,
        target: _Points,
        guess: Optional[npt.ArrayLike] = None,
    ) -> RegistrationResult: ...
    def odometry(self, scans: Iterable[_Points], *, guess: str = "auto") -> OdometryResult: ...
    def set_sensor_height(self, height_m: float) -> None: ...

def odometry(scans: Iterable[_Points], *, guess: str = "auto", **options: object) -> OdometryResult: ...

class LocalMapOdometry:
    def __init__(
        self,
        *,
        model_path: Optional[str] = None,
        threads: int = 0,
        minimum_range: float = 1.0,
        insert_weight: float = 0.5,
        map_voxel: float = 0.5,
        map_points_per_voxel: int = 8,
        map_radius: float = 50.0,
        deskew: bool = False,
        adaptive_threshold: bool = False,
    ) -> None: ...
    def register_scan(self, scan: _Points) -> npt.NDArray[np.float64]: ...
    def run(self, scans: Iterable[_Points]) -> npt.NDArray[np.float64]: ...
    @property
    def pose(self) -> npt.NDArray[np.float64]: ...
    @property
    def last_motion(self) -> npt.NDArray[np.float64]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def map_size(self) -> int: ...
    def map(self) -> npt.NDArray[np.float32]: ...
    def reset(self) -> None: ...
def kitti_metric(
    gt: _Poses,
    result: _Poses,
    *,
    lengths: Optional[List[float]] = None,
    step: int = 10,
    precision: str = "double",
) -> Dict[str, object]: ...
def default_model_path() -> str: ...

# pcl_pwclo.kitti (NumPy readers of the KITTI layout)
def read_velodyne_bin(path: str) -> npt.NDArray[np.float32]: ...
def read_poses(path: str) -> npt.NDArray[np.float64]: ...
def read_calibration_tr(path: str) -> npt.NDArray[np.float64]: ...
def kitti_lidar_poses(camera_poses: npt.ArrayLike, tr: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
