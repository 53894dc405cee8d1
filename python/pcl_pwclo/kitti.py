"""The KITTI odometry layout in NumPy (as include/pcl_pwclo/dataset/kitti.h reads it).

    ROOT/sequences/NN/velodyne/NNNNNN.bin   float32 x y z reflectance, sensor frame
    ROOT/sequences/NN/calib.txt             P0: P1: P2: P3: Tr:  (12 numbers each)
    ROOT/poses/NN.txt                       camera-frame poses, 12 numbers per line
"""
import numpy as np


def read_velodyne_bin(path):
    """A KITTI velodyne .bin as an (N, 4) float32 array (x y z reflectance)."""
    data = np.fromfile(path, dtype="<f4")
    if data.size % 4:
        raise ValueError(f"{path}: {data.size * 4} bytes is not a whole number of 16-byte points")
    return data.reshape(-1, 4)


def read_poses(path):
    """A KITTI pose file (12 numbers a line, row-major [R|t]) as (n, 4, 4) float64."""
    rows = np.loadtxt(path, dtype=np.float64, ndmin=2)
    if rows.shape[1] != 12:
        raise ValueError(f"{path}: {rows.shape[1]} numbers a line, a KITTI pose has 12")
    poses = np.tile(np.eye(4), (rows.shape[0], 1, 1))
    poses[:, :3, :] = rows.reshape(-1, 3, 4)
    return poses


def read_calibration_tr(path):
    """calib.txt's Tr (velodyne -> cam0) as a 4x4 float64."""
    with open(path) as f:
        for line in f:
            if line.startswith("Tr:"):
                T = np.eye(4)
                T[:3, :] = np.array(line.split()[1:13], dtype=np.float64).reshape(3, 4)
                return T
    raise ValueError(f"{path}: no 'Tr:' line")


def kitti_lidar_poses(camera_poses, tr):
    """Camera-frame poses (n, 4, 4) as LiDAR-frame poses Tr^-1 P Tr.

    Row j of the result maps scan j into scan 0's frame; the motion of scan j into scan j-1 is
    inv(L[j-1]) @ L[j] (KittiSequence::relativeLidar).
    """
    tr = np.asarray(tr, dtype=np.float64)
    return np.linalg.inv(tr) @ np.asarray(camera_poses, dtype=np.float64) @ tr
