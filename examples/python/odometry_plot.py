#!/usr/bin/env python3
"""Scan-to-scan odometry over a KITTI-layout sequence, plotted against the ground truth (PNG).

    examples/python/odometry_plot.py DATASET_ROOT [--sequence 00] [--frames N] [--out odometry.png]

DATASET_ROOT holds sequences/NN/velodyne/*.bin, sequences/NN/calib.txt and (optional) poses/NN.txt,
as KITTI or pwclo_synth writes them (e.g. `pwclo_synth --out /tmp/synth --frames 20`). Prints the
KITTI metric (short segments for a short sequence) when the ground truth is there.
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # headless: write the PNG, open no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pcl_pwclo  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("root")
    p.add_argument("--sequence", default="00")
    p.add_argument("--frames", type=int, default=0, help="first N scans (0: all)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default="odometry.png")
    a = p.parse_args()

    root = pathlib.Path(a.root)
    seq = root / "sequences" / a.sequence
    paths = sorted((seq / "velodyne").glob("*.bin"))
    if a.frames:
        paths = paths[: a.frames]
    if len(paths) < 2:
        raise SystemExit(f"{seq / 'velodyne'}: fewer than 2 scans")
    tr = pcl_pwclo.read_calibration_tr(seq / "calib.txt")

    reg = pcl_pwclo.Registration(threads=a.threads)
    odo = reg.odometry(pcl_pwclo.read_velodyne_bin(p) for p in paths)  # each scan read when needed
    est = odo.poses  # LiDAR frame of scan 0
    print(f"{len(paths)} scans, {np.median(odo.register_ms[1:]):.0f} ms a pair (median), "
          f"path {np.sum(np.linalg.norm(np.diff(est[:, :3, 3], axis=0), axis=1)):.1f} m")

    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(est[:, 0, 3], est[:, 1, 3], "-o", ms=2, label="PWCLO-Net")
    gt_file = root / "poses" / f"{a.sequence}.txt"
    if gt_file.exists():
        gt = pcl_pwclo.kitti_lidar_poses(pcl_pwclo.read_poses(gt_file)[: len(paths)], tr)
        ax.plot(gt[:, 0, 3], gt[:, 1, 3], "--", label="ground truth")
        # the metric wants camera-frame poses (KITTI's): Tr P Tr^-1
        cam = tr @ est @ np.linalg.inv(tr)
        path_m = np.sum(np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1))
        lengths = None if path_m > 800 else [max(1.0, round(path_m / 4))]  # KITTI's 100..800 m need a long drive
        m = pcl_pwclo.kitti_metric(pcl_pwclo.read_poses(gt_file)[: len(paths)], cam, lengths=lengths, step=1)
        seg = "100..800 m" if lengths is None else f"{lengths[0]:g} m"
        print(f"t_rel {m['t_rel_pct']:.2f} %, r_rel {m['r_rel_deg_per_100m']:.2f} deg/100 m over {seg} segments "
              f"({m['records']} records), ATE {m['ate_m']:.3f} m")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    ax.set_title(f"sequence {a.sequence}, scan 0's frame")
    fig.savefig(a.out, dpi=100, bbox_inches="tight")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
