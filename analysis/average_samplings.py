#!/usr/bin/env python3
"""Averages several odometry results of one sequence pair by pair (docs/experiments.md, "The level
ground cut": do the errors of different point samplings cancel?). Usage:
average_samplings.py GT_POSES.txt OUT.txt RESULT.txt RESULT.txt [...]

Each pair's relative motion is the normalised sum of the results' quaternions (sign-aligned to the
first) and the mean of their translations; OUT.txt is the trajectory they compose, for pwclo_eval.
Prints the correlation of the first two results' one-pair rotation errors per axis (1: the
samplings err alike, averaging cannot help). Plain Python."""
import math, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import kitti_poses as kp

gt = kp.load(sys.argv[1])
results = [kp.load(p) for p in sys.argv[3:]]
errors = [[[e - t for e, t in zip(kp.rotvec_deg(kp.relative(r, i)), kp.rotvec_deg(kp.relative(gt, i)))]
           for i in range(1, len(gt))] for r in results[:2]]
for k, name in enumerate(["x pitch", "y yaw", "z roll"]):
    a, b = [v[k] for v in errors[0]], [v[k] for v in errors[-1]]
    ma, mb = sum(a) / len(a), sum(b) / len(b)
    c = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    c /= math.sqrt(sum((x - ma) ** 2 for x in a) * sum((y - mb) ** 2 for y in b))
    print("%-7s correlation of the one-pair errors of the first two results: %.3f" % (name, c))
pose = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
out = [pose]
for i in range(1, len(results[0])):
    rels = [kp.relative(r, i) for r in results]
    qs = [kp.quaternion(m) for m in rels]
    qs = [q if sum(a * b for a, b in zip(q, qs[0])) >= 0 else [-x for x in q] for q in qs]
    q = [sum(qq[k] for qq in qs) for k in range(4)]
    n = math.sqrt(sum(x * x for x in q))
    t = [sum(m[k][3] for m in rels) / len(rels) for k in range(3)]
    pose = kp.mul(pose, kp.from_quaternion([x / n for x in q], t))
    out.append(pose)
kp.write(sys.argv[2], out)
