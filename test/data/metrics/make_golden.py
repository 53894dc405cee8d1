#!/usr/bin/env python3
"""How test/data/metrics/04_perturbed_seed42.txt and the numbers in test_metrics_kitti.cpp were made.

  python3 test/data/metrics/make_golden.py [KITTI_REF_FOLDER, default analysis/reference]

kitti_ref.py (analysis/reference/, the team's independent reference of the metric) does the work:
1. kitti_ref.perturb(GT 04, seed 42): a random-walk drift of the real sequence 04, with the
   rigid-transform (transpose) inverse that kitti_ref used when the file was made (2026-12-13;
   kitti_ref has used a general 4x4 inverse everywhere since 2026-12-16, which moves the
   perturbation by ~1e-7 relative), so that the stored file comes out byte for byte.
2. Each rotation re-orthonormalised (Gram-Schmidt on the rows), so that the stored file is a set of
   rotations (kitti_ref.perturb's own output is orthonormal only to the ground truth's ~1.5e-7).
   make_devkit_golden.py makes the trajectories that are NOT orthonormal (the devkit-mode goldens).
3. kitti_ref.records() with kitti_ref's general 4x4 inverse (Gauss-Jordan), as the devkit's
   Matrix::inv: the real ground truth is orthonormal only to ~3e-7, which moves r_rel of the
   10..80 m segments by ~0.4 % under a transpose inverse.
The tests do not run this script; they store its output. Rerun, it rewrites 04_perturbed_seed42.txt
identically (git diff shows nothing) and prints the numbers in test_metrics_kitti.cpp.
"""
import math, os, sys

sys.path.insert(0, sys.argv[1] if len(sys.argv) > 1 else
                os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../analysis/reference"))
import kitti_ref as K

HERE = os.path.dirname(os.path.abspath(__file__))
GT = os.path.join(HERE, "../../../data/kitti_gt_poses/04.txt")
OUT = os.path.join(HERE, "04_perturbed_seed42.txt")


def orthonormal_rows(P):
    def unit(v):
        n = math.sqrt(sum(x * x for x in v))
        return [x / n for x in v]
    r0 = unit(P[0][:3])
    d = sum(a * b for a, b in zip(P[1][:3], r0))
    r1 = unit([b - d * a for a, b in zip(r0, P[1][:3])])
    r2 = [r0[1] * r1[2] - r0[2] * r1[1], r0[2] * r1[0] - r0[0] * r1[2], r0[0] * r1[1] - r0[1] * r1[0]]
    return [r0 + [P[0][3]], r1 + [P[1][3]], r2 + [P[2][3]], [0.0, 0.0, 0.0, 1.0]]


def inv_rigid(m):
    """[R^T, -R^T t]: the inverse kitti_ref used until 2026-12-16 (step 1)."""
    R = [[m[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * m[k][3] for k in range(3)) for i in range(3)]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


inv_general = K.inv
gt = K.load(GT)
K.inv = inv_rigid
K.save([orthonormal_rows(P) for P in K.perturb(gt, 42)], OUT)
res = K.load(OUT)
K.inv = inv_general
for lengths, step in [((100, 200, 300, 400, 500, 600, 700, 800), 10), ((10, 20, 30, 40, 50, 60, 70, 80), 5)]:
    r = K.records(gt, res, lengths, step)
    n = len(r)
    print("lengths", lengths, "step", step, "records", n, "t (fraction)", repr(sum(x[0] for x in r) / n),
          "r (rad/m)", repr(sum(x[1] for x in r) / n))
