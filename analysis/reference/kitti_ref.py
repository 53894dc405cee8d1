#!/usr/bin/env python3
"""Independent reference of the KITTI odometry metric, and a trajectory perturber, for the tests.

  kitti_ref.py perturb GT OUT SEED      write GT with a random-walk drift (camera frame)
  kitti_ref.py eval GT RESULT           print: records t_pooled(fraction) r_pooled(rad/m)
Pure standard library, double precision. Written apart from pcl_pwclo's metric (src/metrics/kitti_metric.cpp)
so that the golden values the tests store come from a second implementation; never called by the
project's own code. See analysis/reference/README.md.
"""
import math, random, sys

def load(path):
    poses = []
    for line in open(path):
        v = [float(x) for x in line.split()]
        if len(v) == 13: v = v[1:]
        if len(v) != 12: continue
        poses.append([v[0:4], v[4:8], v[8:12], [0.0, 0.0, 0.0, 1.0]])
    return poses

def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]

def inv(m):
    """General 4x4 inverse (Gauss-Jordan with partial pivoting), as the devkit's Matrix::inv:
    KITTI's rotations carry ~7 digits, so R^T is not their exact inverse."""
    a = [list(map(float, m[i])) + [1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    for c in range(4):
        p = max(range(c, 4), key=lambda r: abs(a[r][c]))
        a[c], a[p] = a[p], a[c]
        d = a[c][c]
        a[c] = [x / d for x in a[c]]
        for r in range(4):
            if r != c and a[r][c] != 0.0:
                f = a[r][c]
                a[r] = [x - f * y for x, y in zip(a[r], a[c])]
    return [row[4:] for row in a]

def records(gt, res, lengths=(100, 200, 300, 400, 500, 600, 700, 800), step=10):
    d = [0.0]
    for a, b in zip(gt, gt[1:]):
        d.append(d[-1] + math.dist([a[i][3] for i in range(3)], [b[i][3] for i in range(3)]))
    out = []
    for f in range(0, len(gt), step):
        for L in lengths:
            last = next((i for i in range(f, len(d)) if d[i] > d[f] + L), -1)
            if last < 0: continue
            e = mul(inv(mul(inv(res[f]), res[last])), mul(inv(gt[f]), gt[last]))
            t = math.sqrt(e[0][3] ** 2 + e[1][3] ** 2 + e[2][3] ** 2)
            c = max(-1.0, min(1.0, (e[0][0] + e[1][1] + e[2][2] - 1) / 2))
            out.append((t / L, math.acos(c) / L, L))
    return out

def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]]

def perturb(gt, seed):
    rng = random.Random(seed)
    out = [gt[0]]
    bias_yaw, bias_fwd = rng.uniform(-2e-4, 2e-4), rng.uniform(0.99, 1.01)
    for a, b in zip(gt, gt[1:]):
        rel = mul(inv(a), b)
        for i in range(3): rel[i][3] *= bias_fwd
        rel[0][3] += rng.gauss(0, 0.01); rel[2][3] += rng.gauss(0, 0.01)
        rel = mul(rel, rot_y(bias_yaw + rng.gauss(0, 5e-4)))
        out.append(mul(out[-1], rel))
    return out

def save(poses, path):
    with open(path, "w") as f:
        for p in poses:
            f.write(" ".join("%.12e" % p[i][j] for i in range(3) for j in range(4)) + "\n")

if __name__ == "__main__":
    if sys.argv[1] == "perturb":
        save(perturb(load(sys.argv[2]), int(sys.argv[4])), sys.argv[3])
    elif sys.argv[1] == "eval":
        r = records(load(sys.argv[2]), load(sys.argv[3]))
        n = len(r)
        print(n, sum(x[0] for x in r) / n if n else float("nan"), sum(x[1] for x in r) / n if n else float("nan"))
