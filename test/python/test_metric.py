"""kitti_metric on pose arrays against pwclo_eval (the C++ tool) on the same poses as files."""
import json
import subprocess

import numpy as np
import pytest

import pcl_pwclo


def _rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _trajectories(n=420, seed=5):
    """A camera-frame drive of ~1 m a frame turning about y (KITTI's up), and a drifting estimate."""
    rng = np.random.default_rng(seed)
    gt = np.tile(np.eye(4), (n, 1, 1))
    est = gt.copy()
    for i in range(1, n):
        step = np.eye(4)
        step[:3, :3] = _rot_y(0.01 * np.sin(i / 40.0))
        step[:3, 3] = [0.02 * np.sin(i / 15.0), 0.0, 1.0 + 0.1 * np.sin(i / 25.0)]
        noise = np.eye(4)
        noise[:3, :3] = _rot_y(rng.normal(0, 2e-4))
        noise[:3, 3] = rng.normal(0, 0.01, 3)
        gt[i] = gt[i - 1] @ step
        est[i] = est[i - 1] @ step @ noise
    return gt, est


def _write(path, poses):
    np.savetxt(path, poses[:, :3, :].reshape(-1, 12), fmt="%.17g")


@pytest.mark.parametrize("options,flags", [
    ({}, []),
    ({"lengths": [10.0, 20.0, 50.0], "step": 3}, ["--lengths", "10,20,50", "--step", "3"]),
    ({"precision": "devkit-float32"}, ["--devkit-precision"]),
])
def test_metric_matches_pwclo_eval(tool, tmp_path, options, flags):
    gt, est = _trajectories()
    (tmp_path / "gt").mkdir()
    (tmp_path / "method").mkdir()
    _write(tmp_path / "gt" / "00.txt", gt)
    _write(tmp_path / "method" / "00.txt", est)
    subprocess.run([tool("pwclo_eval"), "--gt-dir", str(tmp_path / "gt"), "--result-dir", str(tmp_path / "method"),
                    "--out", str(tmp_path / "eval"), "--no-plots", *flags], check=True, stdout=subprocess.DEVNULL)
    cpp = json.loads((tmp_path / "eval" / "metrics.json").read_text())["methods"][0]["sequences"][0]
    # the arrays as read back from the files (17 digits: the same doubles)
    m = pcl_pwclo.kitti_metric(pcl_pwclo.read_poses(tmp_path / "gt" / "00.txt"),
                               pcl_pwclo.read_poses(tmp_path / "method" / "00.txt"), **options)
    assert m["records"] == cpp["records"] > 0
    assert m["frames"] == cpp["frames"] == len(gt)
    for key in ("t_rel_pct", "r_rel_deg_per_100m", "ate_m", "path_length_m"):
        assert m[key] == pytest.approx(cpp[key], rel=1e-12, abs=1e-15), key
    for entry in cpp["per_length"]:
        t, r, count = m["per_length"][entry["length_m"]]
        if entry["t_rel_pct"] is None:
            assert np.isnan(t)
        else:
            assert t == pytest.approx(entry["t_rel_pct"], rel=1e-12)
            assert r == pytest.approx(entry["r_rel_deg_per_100m"], rel=1e-12)
    # the in-memory arrays (not read back) give the same to rounding
    m2 = pcl_pwclo.kitti_metric(gt, est, **options)
    assert m2["t_rel_pct"] == pytest.approx(m["t_rel_pct"], rel=1e-9)


def test_metric_shapes_and_errors():
    gt, est = _trajectories(n=150)
    a = pcl_pwclo.kitti_metric(gt, est)
    b = pcl_pwclo.kitti_metric(gt[:, :3, :], est[:, :3, :].reshape(-1, 12))
    for key in ("t_rel_pct", "r_rel_deg_per_100m", "records", "ate_m", "frames"):
        assert a[key] == b[key], key
    np.testing.assert_array_equal(np.array(list(a["per_length"].values())), np.array(list(b["per_length"].values())))
    assert pcl_pwclo.kitti_metric(gt, gt)["t_rel_pct"] == 0.0
    short = pcl_pwclo.kitti_metric(gt[:20], est[:20])  # 20 m: no 100 m segment
    assert short["records"] == 0 and np.isnan(short["t_rel_pct"])
    with pytest.raises(ValueError, match="gt has 150 poses and result 149"):
        pcl_pwclo.kitti_metric(gt, est[:-1])
    with pytest.raises(ValueError, match=r"\(n, 4, 4\), \(n, 3, 4\) or \(n, 12\)"):
        pcl_pwclo.kitti_metric(gt[:, :2, :], est[:, :2, :])
    with pytest.raises(ValueError, match="precision"):
        pcl_pwclo.kitti_metric(gt, est, precision="float16")
    scaled = gt.copy()
    scaled[5, :3, :3] *= 2.0  # not a rotation
    with pytest.raises(pcl_pwclo.Error):
        pcl_pwclo.kitti_metric(scaled, est)
