#!/usr/bin/env python3
"""Registers two Open3D point clouds with PWCLO-Net and writes them merged (PLY).

    examples/python/open3d_register.py SOURCE TARGET [--out merged.ply]

SOURCE and TARGET are anything Open3D reads (PCD, PLY, XYZ...) or KITTI velodyne .bin files, in
the sensor frame (x forward, y left, z up). An o3d.geometry.PointCloud goes in as
numpy.asarray(pcd.points): an (N, 3) float64 view of Open3D's own buffer, read without a copy.
Open3D is imported when the example runs (Debian 12: apt-get install python3-open3d).
"""
import argparse
import sys

import numpy as np

import pcl_pwclo


def load(o3d, path):
    if str(path).endswith(".bin"):  # KITTI velodyne: Open3D does not read it
        pcd = o3d.geometry.PointCloud()
        pcd.points = o3d.utility.Vector3dVector(pcl_pwclo.read_velodyne_bin(path)[:, :3].astype(np.float64))
        return pcd
    pcd = o3d.io.read_point_cloud(str(path))
    if pcd.is_empty():
        raise SystemExit(f"{path}: Open3D read no point")
    return pcd


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("source")
    p.add_argument("target")
    p.add_argument("--out", default="merged.ply")
    p.add_argument("--threads", type=int, default=1)
    a = p.parse_args()
    try:
        import open3d as o3d
    except ImportError:
        print("open3d_register.py needs Open3D: apt-get install python3-open3d (Debian 12) or pip install open3d",
              file=sys.stderr)
        return 2

    source, target = load(o3d, a.source), load(o3d, a.target)
    reg = pcl_pwclo.Registration(threads=a.threads)
    result = reg.register(np.asarray(source.points), np.asarray(target.points))
    print(f"transform (source -> target):\n{np.array2string(result.transform, precision=4, suppress_small=True)}")

    source.transform(result.transform)  # into the target's frame
    source.paint_uniform_color([0.9, 0.3, 0.1])
    target.paint_uniform_color([0.1, 0.4, 0.9])
    o3d.io.write_point_cloud(a.out, source + target)
    # Open3D's own point-to-point distance as a check of the alignment
    eval_ = o3d.pipelines.registration.evaluate_registration(source, target, 0.5, np.eye(4))
    print(f"wrote {a.out}: {len(source.points) + len(target.points)} points; "
          f"Open3D inlier RMSE {eval_.inlier_rmse:.3f} m, fitness {eval_.fitness:.3f} (0.5 m pairs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
