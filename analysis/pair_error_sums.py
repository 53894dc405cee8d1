#!/usr/bin/env python3
"""How one-pair rotation errors add up (docs/experiments.md, "Pitch and roll from the data's own
motion"). Usage: pair_error_sums.py PAIRS.csv [PAIRS.csv ...] (pwclo_eval's pairs.csv, one method)

Per axis of the signed one-pair rotation error: mean, standard deviation, the standard deviation
of its sums over 20 consecutive pairs (every 5th start) against sqrt(20) x sd (what independent
errors give), and the lag-1 autocorrelation. Plain Python."""
import csv, sys, math
for path in sys.argv[1:]:
    rows=list(csv.DictReader(open(path)))
    for ax in 'xyz':
        e=[float(r['relative_r_%s_deg'%ax]) for r in rows]
        n=len(e); m=sum(e)/n
        sd=math.sqrt(sum((x-m)**2 for x in e)/n)
        w=20; sums=[sum(e[i:i+w])-w*m for i in range(0,n-w,5)]
        sdw=math.sqrt(sum(s*s for s in sums)/len(sums))
        ac1=sum((e[i]-m)*(e[i+1]-m) for i in range(n-1))/(n-1)/sd**2
        print("%s axis %s: mean %+.4f sd %.4f  20-pair sum sd %.4f (iid %.4f)  lag-1 corr %+.2f"%(path,ax,m,sd,sdw,sd*math.sqrt(w),ac1))
