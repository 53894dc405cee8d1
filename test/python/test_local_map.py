"""Odometry against a local map from Python: the generated sequence's poses recovered, the C++
tool's poses on the same scans, the map's shape, bad input."""
import subprocess

import numpy as np
import pytest

import pcl_pwclo
from conftest import SYNTH_FRAMES, motion_error


def test_local_map_odometry_recovers_the_poses_and_matches_pwclo_odometry(sequence, tool, tmp_path):
    odo = pcl_pwclo.LocalMapOdometry(threads=1)
    poses = odo.run(sequence.scan(i) for i in range(SYNTH_FRAMES))
    assert poses.shape == (SYNTH_FRAMES, 4, 4)
    np.testing.assert_array_equal(poses[0], np.eye(4))
    for j in range(1, SYNTH_FRAMES):
        t_err, r_err = motion_error(sequence.lidar_poses[j], poses[j])
        assert t_err < 0.05 and r_err < 0.3, (j, t_err, r_err)  # measured: below 0.01 m, 0.05 deg
    assert odo.converged
    np.testing.assert_array_equal(odo.pose, poses[-1])
    m = odo.map()
    assert m.dtype == np.float32 and m.shape == (odo.map_size, 3) and odo.map_size > 1000

    out = tmp_path / "map"
    subprocess.run([tool("pwclo_odometry"), "--method", "pwclo", "--map", "--dataset", str(sequence.root),
                    "--sequence", "00", "--out", str(out), "--threads", "1", "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    cpp = pcl_pwclo.kitti_lidar_poses(pcl_pwclo.read_poses(out / "00.txt"), sequence.tr)
    np.testing.assert_allclose(poses, cpp, atol=1e-6)

    odo.reset()
    assert odo.map_size == 0
    np.testing.assert_array_equal(odo.register_scan(sequence.scan(2)), np.eye(4))


@pytest.mark.parametrize("option, flag, moves", [("deskew", "--map-deskew", 1e-4),
                                                  ("adaptive_threshold", "--map-adaptive-threshold", 1e-5)])
def test_local_map_odometry_options_are_pwclo_odometry_flags(sequence, tool, tmp_path, option, flag, moves):
    plain = pcl_pwclo.LocalMapOdometry(threads=1).run(sequence.scan(i) for i in range(SYNTH_FRAMES))
    poses = pcl_pwclo.LocalMapOdometry(threads=1, **{option: True}).run(sequence.scan(i) for i in range(SYNTH_FRAMES))
    # The option changes the poses (the deskew moves the points of this unskewed sequence; the
    # threshold, widened a little at 10 Hz, the first pass: measured 8e-5), and as the tool's flag does.
    assert np.abs(poses - plain).max() > moves
    out = tmp_path / "map"
    subprocess.run([tool("pwclo_odometry"), "--method", "pwclo", "--map", flag, "--dataset",
                    str(sequence.root), "--sequence", "00", "--out", str(out), "--threads", "1", "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    cpp = pcl_pwclo.kitti_lidar_poses(pcl_pwclo.read_poses(out / "00.txt"), sequence.tr)
    np.testing.assert_allclose(poses, cpp, atol=1e-6)


def test_local_map_odometry_bad_input():
    with pytest.raises(pcl_pwclo.Error, match="insertion weight must be in"):
        pcl_pwclo.LocalMapOdometry(insert_weight=2.0)
    with pytest.raises(pcl_pwclo.Error, match="radius must be > 0 m"):
        pcl_pwclo.LocalMapOdometry(map_radius=-1.0)
    odo = pcl_pwclo.LocalMapOdometry()
    with pytest.raises(ValueError):
        odo.register_scan(np.zeros((5, 2), np.float32))
