#!/usr/bin/env python3
"""Per-pair errors and end drift of odometry results against reference poses, for short real
sequences where the KITTI segment metric says little (scripts/accurate-mode.sh).

Usage: pair_errors.py GT.txt RESULT.txt [RESULT.txt ...]   (KITTI 3x4 poses, one frame a line)
       pair_errors.py --against-best TOL_CM TOL_DEG GT.txt RESULT.txt A.txt B.txt

The second form counts the pairs where RESULT is worse than the better of A and B (per pair, in
translation or rotation) by more than the tolerances, and prints the largest such excess.

For each result: the median and p90 over the pairs (i-1 -> i) of the translation error [cm] and
rotation error [deg] of the relative pose, and the end drift: the distance between the last
estimated and the last reference position, in % of the reference path length; and the median time
a pair from pwclo_odometry's summary beside the result (NN_summary.txt for NN.txt; "-" without one).
The poses must be in one frame for both (the real sets' calib.txt holds an identity Tr). Plain
Python."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import kitti_poses as kp  # noqa: E402


def quantile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float("nan")


def evaluate(gt, est):
    n = min(len(gt), len(est))
    t_err, r_err = [], []
    for i in range(1, n):
        e = kp.mul(kp.inv(kp.relative(gt, i)), kp.relative(est, i))
        t_err.append(100.0 * math.sqrt(sum(e[k][3] ** 2 for k in range(3))))
        tr = e[0][0] + e[1][1] + e[2][2]
        r_err.append(math.degrees(math.acos(max(-1.0, min(1.0, (tr - 1) / 2)))))
    path = sum(math.sqrt(sum((gt[i][k][3] - gt[i - 1][k][3]) ** 2 for k in range(3))) for i in range(1, n))
    end = math.sqrt(sum((gt[n - 1][k][3] - est[n - 1][k][3]) ** 2 for k in range(3)))
    return quantile(t_err, 0.5), quantile(t_err, 0.9), quantile(r_err, 0.5), quantile(r_err, 0.9), 100.0 * end / path


def pair_errors(gt, est):
    out = []
    for i in range(1, min(len(gt), len(est))):
        e = kp.mul(kp.inv(kp.relative(gt, i)), kp.relative(est, i))
        tr = e[0][0] + e[1][1] + e[2][2]
        out.append((100.0 * math.sqrt(sum(e[k][3] ** 2 for k in range(3))),
                    math.degrees(math.acos(max(-1.0, min(1.0, (tr - 1) / 2))))))
    return out


def against_best(tol_cm, tol_deg, gt_path, result, a, b):
    gt = kp.load(gt_path)
    r, ea, eb = (pair_errors(gt, kp.load(p)) for p in (result, a, b))
    worse, worst_t, worst_r = 0, 0.0, 0.0
    for (rt, rr), (at, ar), (bt, br) in zip(r, ea, eb):
        dt, dr = rt - min(at, bt), rr - min(ar, br)
        worst_t, worst_r = max(worst_t, dt), max(worst_r, dr)
        worse += dt > tol_cm or dr > tol_deg
    print("%s: %d of %d pairs worse than the better of %s and %s by more than %.2f cm / %.3f deg "
          "(largest excess %.2f cm, %.3f deg)" % (result, worse, len(r), a, b, tol_cm, tol_deg, worst_t, worst_r))


def ms_per_pair(result):
    """ms_per_pair_median of the pwclo_odometry summary beside `result`, or None."""
    summary = os.path.splitext(result)[0] + "_summary.txt"
    if not os.path.exists(summary):
        return None
    with open(summary) as f:
        for line in f:
            if line.startswith("ms_per_pair_median"):
                return float(line.split()[1])
    return None


def main():
    if len(sys.argv) == 8 and sys.argv[1] == "--against-best":
        against_best(float(sys.argv[2]), float(sys.argv[3]), *sys.argv[4:8])
        return
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    gt = kp.load(sys.argv[1])
    print("%-40s %9s %9s %9s %9s %9s %9s" % ("result", "t med cm", "t p90 cm", "r med deg", "r p90 deg", "drift %",
                                             "ms/pair"))
    for path in sys.argv[2:]:
        ms = ms_per_pair(path)
        print("%-40s %9.2f %9.2f %9.3f %9.3f %9.2f %9s" % ((path,) + evaluate(gt, kp.load(path)) +
                                                       ("-" if ms is None else "%.1f" % ms,)))


if __name__ == "__main__":
    main()
