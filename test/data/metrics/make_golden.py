#!/usr/bin/env python3
"""How test/data/metrics/04_perturbed_seed42.txt and the numbers in test_metrics_kitti.cpp were made.

  python3 test/data/metrics/make_golden.py [PATH_TO_kitti_ref.py's folder, default ../shared/tools]

1. kitti_ref.perturb(GT 04, seed 42): a random-walk drift of the real sequence 04.
2. Each rotation re-orthonormalised (Gram-Schmidt on the rows), so that the stored file is a set of
   rotations (kitti_ref.perturb's own output is orthonormal only to the ground truth's ~1.5e-7).
   make_devkit_golden.py makes the trajectories that are NOT orthonormal (the devkit-mode goldens).
3. kitti_ref.records() with its transpose inverse swapped for a general 4x4 inverse (Gauss-Jordan),
   as the devkit's Matrix::inv: the real ground truth is orthonormal only to ~3e-7, which moves
   r_rel of the 10..80 m segments by ~0.4 % under a transpose inverse.
The tests do not run this script; they store its output.
"""
import math, os, sys

sys.path.insert(0, sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../../../shared/tools"))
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


def inv_general(m):
    n = 4
    a = [list(map(float, m[i])) + [1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(a[r][c]))
        a[c], a[p] = a[p], a[c]
        a[c] = [x / a[c][c] for x in a[c]]
        for r in range(n):
            if r != c and a[r][c] != 0.0:
                f = a[r][c]
                a[r] = [x - f * y for x, y in zip(a[r], a[c])]
    return [row[n:] for row in a]


gt = K.load(GT)
K.save([orthonormal_rows(P) for P in K.perturb(gt, 42)], OUT)
res = K.load(OUT)
K.inv = inv_general
for lengths, step in [((100, 200, 300, 400, 500, 600, 700, 800), 10), ((10, 20, 30, 40, 50, 60, 70, 80), 5)]:
    r = K.records(gt, res, lengths, step)
    n = len(r)
    print("lengths", lengths, "step", step, "records", n, "t (fraction)", repr(sum(x[0] for x in r) / n),
          "r (rad/m)", repr(sum(x[1] for x in r) / n))
