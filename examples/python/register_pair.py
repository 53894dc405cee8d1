#!/usr/bin/env python3
"""Registers two LiDAR scans with PWCLO-Net and prints the motion.

    examples/python/register_pair.py SOURCE.bin TARGET.bin [--refinement gicp] [--threads 1]

SOURCE is the new scan, TARGET the previous one (KITTI velodyne .bin files: float32 x y z
reflectance; any (N, 3) / (N, 4) float array works the same). The transform maps the source's
points into the target's frame.
"""
import argparse
import time

import numpy as np

import pcl_pwclo


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("source")
    p.add_argument("target")
    p.add_argument("--refinement", default="gicp", help="none, gicp, vgicp, point-to-plane or pcl-gicp")
    p.add_argument("--threads", type=int, default=1, help="libtorch threads")
    a = p.parse_args()

    source = pcl_pwclo.read_velodyne_bin(a.source)  # (N, 4) float32, no copy made on the way in
    target = pcl_pwclo.read_velodyne_bin(a.target)
    reg = pcl_pwclo.Registration(refinement=a.refinement, threads=a.threads)
    start = time.perf_counter()
    result = reg.register(source, target)
    ms = 1e3 * (time.perf_counter() - start)

    T = result.transform
    yaw = np.degrees(np.arctan2(T[1, 0], T[0, 0]))
    np.set_printoptions(precision=4, suppress=True)
    print(f"{len(source)} -> {len(target)} points, {a.refinement} refinement, {ms:.0f} ms")
    print(f"transform (source -> target):\n{T}")
    print(f"translation {np.linalg.norm(T[:3, 3]):.3f} m, yaw {yaw:.2f} deg, converged {result.converged}, "
          f"fitness {result.fitness:.4f} m^2")
    w = result.mask_weights
    print(f"embedding mask: {len(w)} points, weights {w.min():.2e} .. {w.max():.2e} (uniform {1 / len(w):.2e})")


if __name__ == "__main__":
    main()
