#!/usr/bin/env python3
"""Splits the KITTI r_rel of one result into its axes (docs/experiments.md, "Pitch and roll from the
data's own motion"). Usage: r_rel_axes.py GT_POSES.txt RESULT.txt

For every record of the metric as pwclo_eval computes it for --lengths 10,...,80 (start every 10
frames, segment end at the first frame past the length), the rotation error
E = (P_a^-1 P_b)^-1 (G_a^-1 G_b) as a rotation vector; prints r_rel and the mean |component| / length
per axis in deg/100 m (KITTI camera frame: x pitch, y yaw, z roll). Plain Python, no numpy."""
# prints the mean |component| per axis / length in deg/100 m (camera frame: x pitch, y yaw, z roll).
import math, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kitti_poses import load, mul, inv, rotvec
gt=load(sys.argv[1]); res=load(sys.argv[2])
dist=[0.0]
for i in range(1,len(gt)):
    d=math.sqrt(sum((gt[i][k][3]-gt[i-1][k][3])**2 for k in range(3))); dist.append(dist[-1]+d)
acc=[0,0,0]; n=0; tot=0
for a in range(0,len(gt),10):
    for L in range(10,90,10):
        b=next((j for j in range(a,len(gt)) if dist[j]>dist[a]+L),None)
        if b is None: continue
        E=mul(inv(mul(inv(res[a]),res[b])), mul(inv(gt[a]),gt[b]))
        r=rotvec(E)
        for k in range(3): acc[k]+=abs(r[k])/L
        tot+=math.sqrt(sum(x*x for x in r))/L; n+=1
f=180/math.pi*100
print("r_rel %.2f  |x| pitch %.2f  |y| yaw %.2f  |z| roll %.2f  (deg/100 m, %d records)"%(tot/n*f, acc[0]/n*f, acc[1]/n*f, acc[2]/n*f, n))
