#!/usr/bin/env python3
"""How much of the one-pair rotation error is under-tracking (docs/experiments.md, "The level
ground cut"). Usage: tracking_residual.py GT_POSES.txt RESULT.txt

Per axis of the one-pair rotation vector (KITTI camera frame: x pitch, y yaw, z roll; degrees):
the true motion's standard deviation, the least-squares slope of the estimate on the truth (with
an intercept; pwclo_eval's tracking slope), the error's standard deviation, and the standard
deviation of what the slope leaves (the residual of that fit): the error a perfectly tracking
network with the same noise would have. Plain Python."""
import math, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import kitti_poses as kp


def sd(x):
    m = sum(x) / len(x)
    return math.sqrt(sum((y - m) ** 2 for y in x) / len(x))


gt, res = kp.load(sys.argv[1]), kp.load(sys.argv[2])
true = [kp.rotvec_deg(kp.relative(gt, i)) for i in range(1, len(gt))]
est = [kp.rotvec_deg(kp.relative(res, i)) for i in range(1, len(gt))]
for k, name in enumerate(["x pitch", "y yaw", "z roll"]):
    t, e = [v[k] for v in true], [v[k] for v in est]
    mt, me = sum(t) / len(t), sum(e) / len(e)
    slope = sum((a - mt) * (b - me) for a, b in zip(t, e)) / sum((a - mt) ** 2 for a in t)
    left = [b - me - slope * (a - mt) for a, b in zip(t, e)]
    print("%-7s true sd %.4f  slope %.3f  error sd %.4f  residual sd %.4f  (deg, %d pairs)"
          % (name, sd(t), slope, sd([b - a for a, b in zip(t, e)]), sd(left), len(t)))
