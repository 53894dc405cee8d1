#!/usr/bin/env python3
"""What the Python call adds to the C++ registration: the median of Registration.register()
(timed in Python, NumPy arrays in, result arrays out) against the median of the same C++ calls
timed in C++ (setInputSource, setInputTarget, align on clouds converted once), on the same pairs,
alternating so that both see the same machine load; then both with the fitness (PCL's
getFitnessScore() against reading RegistrationResult.fitness, computed when first read).

    PYTHONPATH=BUILD/python python3 python/benchmarks/bench_register.py DATASET_ROOT \\
        [--sequence 00] [--pairs 5] [--repeats 5] [--threads 1]

DATASET_ROOT is a KITTI-layout root (BUILD/pwclo_synth --out ROOT --frames 6 writes one).
"""
import argparse
import os
import pathlib
import platform
import statistics
import time

import pcl_pwclo


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("root")
    p.add_argument("--sequence", default="00")
    p.add_argument("--pairs", type=int, default=5)
    p.add_argument("--repeats", type=int, default=5, help="runs per pair and side")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--refinement", default="gicp")
    a = p.parse_args()

    paths = sorted((pathlib.Path(a.root) / "sequences" / a.sequence / "velodyne").glob("*.bin"))[: a.pairs + 1]
    scans = [pcl_pwclo.read_velodyne_bin(s) for s in paths]
    pairs = list(zip(scans[1:], scans[:-1]))
    reg = pcl_pwclo.Registration(threads=a.threads, refinement=a.refinement)
    reg.register(*pairs[0])  # warm-up (first-use allocations)

    rows = []
    for fitness in (True, False):
        cpp, py = [], []
        for _ in range(a.repeats):
            for s, t in pairs:
                cpp += reg._time_align(s, t, 1, fitness)[0]
                t0 = time.perf_counter()
                r = reg.register(s, t)
                if fitness:
                    r.fitness  # computed when first read
                py.append(1e3 * (time.perf_counter() - t0))
        rows.append((fitness, statistics.median(cpp), statistics.median(py)))

    print(f"{len(pairs)} pairs x {a.repeats} runs, {len(scans[0])} points a scan, threads {a.threads}, "
          f"refinement {a.refinement}; {platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    print("what is timed                        C++ median   Python median   Python adds")
    for fitness, c, q in rows:
        what = "align + getFitnessScore / .fitness" if fitness else "align / register()"
        print(f"{what:<36} {c:8.1f} ms    {q:8.1f} ms    {100 * (q - c) / c:+6.1f} %")


if __name__ == "__main__":
    main()
