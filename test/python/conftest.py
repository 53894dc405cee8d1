"""Fixtures of the Python tests (docs/python.md, "Tests"): the build folder, its tools and one
generated KITTI-layout sequence (pwclo_synth, the generator the C++ suites use).

The build folder is $PWCLO_BUILD_DIR (scripts/test.sh sets it), else the one the imported module
was built in (BUILD/python/pcl_pwclo/__init__.py).
"""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import pcl_pwclo

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]
SYNTH_FRAMES = 6  # the tests' pairs (0, 1), (1, 2) and a 6-scan odometry
SYNTH_ARGS = ["--frames", str(SYNTH_FRAMES), "--preset", "urban", "--seed", "11"]  # test/package/run.sh's scene


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: runs the network on several pairs")


@pytest.fixture(scope="session")
def build_dir():
    d = os.environ.get("PWCLO_BUILD_DIR")
    path = pathlib.Path(d) if d else pathlib.Path(pcl_pwclo.__file__).resolve().parents[2]
    assert (path / "CMakeCache.txt").exists(), f"{path} is not a CMake build folder: set PWCLO_BUILD_DIR"
    return path.resolve()


@pytest.fixture(scope="session")
def tool(build_dir):
    def find(name):
        path = build_dir / name
        if not path.exists():
            pytest.fail(f"{path} is not built (ninja -C {build_dir} {name})")
        return str(path)

    return find


class Sequence:
    """A pwclo_synth sequence 00: scans (N, 4) float32 and LiDAR-frame poses (frame 0's frame)."""

    def __init__(self, root):
        self.root = pathlib.Path(root)
        seq = self.root / "sequences" / "00"
        self.scan_paths = sorted((seq / "velodyne").glob("*.bin"))
        self.tr = pcl_pwclo.read_calibration_tr(seq / "calib.txt")
        self.camera_poses = pcl_pwclo.read_poses(self.root / "poses" / "00.txt")
        self.lidar_poses = pcl_pwclo.kitti_lidar_poses(self.camera_poses, self.tr)

    def scan(self, i):
        return pcl_pwclo.read_velodyne_bin(self.scan_paths[i])

    def relative(self, i):
        """The true motion of scan i into scan i-1 (KittiSequence::relativeLidar)."""
        return np.linalg.inv(self.lidar_poses[i - 1]) @ self.lidar_poses[i]


@pytest.fixture(scope="session")
def sequence(tmp_path_factory, tool):
    root = tmp_path_factory.mktemp("synth")
    subprocess.run([tool("pwclo_synth"), "--out", str(root), *SYNTH_ARGS, "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    return Sequence(root)


def motion_error(truth, estimate):
    """(|t| in m, angle in deg) of inv(truth) @ estimate, as test/package/main.cpp measures it."""
    E = np.linalg.inv(truth) @ estimate
    cos = np.clip(0.5 * (np.trace(E[:3, :3]) - 1.0), -1.0, 1.0)
    return float(np.linalg.norm(E[:3, 3])), float(np.degrees(np.arccos(cos)))


@pytest.fixture(scope="session")
def reg():
    """One shared registration (the shipped model, one libtorch thread: deterministic)."""
    return pcl_pwclo.Registration(threads=1)
