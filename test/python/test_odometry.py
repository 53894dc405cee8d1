"""Scan-to-scan odometry: the known motions, and the C++ tool's poses on the same scans."""
import subprocess

import numpy as np

import pcl_pwclo
from conftest import SYNTH_FRAMES, motion_error


def test_odometry_recovers_motion_and_matches_pwclo_odometry(sequence, tool, tmp_path):
    reg = pcl_pwclo.Registration(threads=1)
    scans = (sequence.scan(i) for i in range(SYNTH_FRAMES))  # any iterable, a generator here
    odo = reg.odometry(scans)
    n = SYNTH_FRAMES
    assert odo.poses.shape == (n, 4, 4) and odo.relatives.shape == (n, 4, 4)
    assert odo.converged.shape == (n,) and odo.converged.dtype == np.bool_ and odo.converged[1:].all()
    np.testing.assert_array_equal(odo.poses[0], np.eye(4))
    for j in range(1, n):
        t_err, r_err = motion_error(sequence.relative(j), odo.relatives[j])
        assert t_err < 0.10 and r_err < 0.5, (j, t_err, r_err)
        np.testing.assert_allclose(odo.poses[j], odo.poses[j - 1] @ odo.relatives[j], atol=1e-12)

    # pwclo_odometry (src/odometry/pwclo_method.cpp) on the same sequence: the same poses
    out = tmp_path / "pwclo"
    subprocess.run([tool("pwclo_odometry"), "--method", "pwclo", "--dataset", str(sequence.root), "--sequence",
                    "00", "--out", str(out), "--threads", "1", "--quiet"], check=True, stdout=subprocess.DEVNULL)
    cpp = pcl_pwclo.kitti_lidar_poses(pcl_pwclo.read_poses(out / "00.txt"), sequence.tr)
    np.testing.assert_allclose(odo.poses, cpp, atol=1e-6)


def test_odometry_function_and_errors(sequence):
    odo = pcl_pwclo.odometry([sequence.scan(0), sequence.scan(1)], threads=1, refinement="none")
    assert odo.poses.shape == (2, 4, 4)
    try:
        pcl_pwclo.odometry([sequence.scan(0), np.zeros((3, 2), np.float32)], threads=1)
    except ValueError as e:
        assert "scan 1" in str(e)
    else:
        raise AssertionError("a bad scan was accepted")
    try:
        pcl_pwclo.odometry([sequence.scan(0)], guess="sideways")
    except ValueError as e:
        assert "auto, identity, constant-velocity" in str(e)
    else:
        raise AssertionError("a bad guess policy was accepted")
