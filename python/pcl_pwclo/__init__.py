"""PWCLO-Net deep LiDAR odometry (pcl_pwclo) for NumPy arrays.

    import numpy as np, pcl_pwclo
    reg = pcl_pwclo.Registration(threads=1)
    result = reg.register(scan_j, scan_j_minus_1)   # (N, 3) / (N, 4) float32 or float64
    result.transform                                # 4x4 float64, scan j -> scan j-1

Registration wraps the C++ pcl_pwclo::PWCLORegistration (include/pcl_pwclo/registration.h) with
the same options; odometry() runs it scan to scan; kitti_metric() is pwclo_eval's metric on pose
arrays. The KITTI-layout helpers (read_velodyne_bin, read_poses, read_calibration_tr,
kitti_lidar_poses) are plain NumPy. docs/python.md describes it all.
"""
from ._pcl_pwclo import (  # noqa: F401  (the extension, python/src/module.cpp)
    Error,
    LocalMapOdometry,
    OdometryResult,
    Registration,
    RegistrationResult,
    default_model_path,
    kitti_metric,
)
from .kitti import kitti_lidar_poses, read_calibration_tr, read_poses, read_velodyne_bin  # noqa: F401

__all__ = [
    "Error",
    "LocalMapOdometry",
    "OdometryResult",
    "Registration",
    "RegistrationResult",
    "default_model_path",
    "kitti_metric",
    "kitti_lidar_poses",
    "odometry",
    "read_calibration_tr",
    "read_poses",
    "read_velodyne_bin",
]


def odometry(scans, *, guess="auto", **options):
    """Scan-to-scan odometry over an iterable of (N, 3) / (N, 4) arrays with a new Registration.

    options are Registration's keyword arguments (model_path, threads, refinement, ...); guess as
    Registration.odometry. Returns an OdometryResult (poses in scan 0's frame).
    """
    return Registration(**options).odometry(scans, guess=guess)
