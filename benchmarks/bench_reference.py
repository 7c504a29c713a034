"""Wall time of the reference model for 10 s simulated at h = 1e-4 on the base case (median of runs).

    python benchmarks/bench_reference.py [--repeat 7]
"""
import argparse
import os
import statistics
import time

from models import DriveParameters, simulate


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    p = DriveParameters().replace(simulation={"t_end": 10.0, "h": 1e-4, "output_dt": 5e-4})
    t0 = time.perf_counter()
    simulate(p, progress=False)  # compile or load the numba cache
    first = time.perf_counter() - t0
    kernel, total = [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        r = simulate(p, progress=False)
        total.append(time.perf_counter() - t0)
        kernel.append(r.wall_time)
    print(f"cores: {os.cpu_count()}")
    print(f"first call (compile or cache load + run): {first:.3f} s")
    print(f"reference, 10 s simulated at h = 1e-4: integration median {statistics.median(kernel):.4f} s "
          f"(min {min(kernel):.4f}), with time-series assembly median {statistics.median(total):.4f} s, "
          f"{args.repeat} runs; {10.0 / statistics.median(kernel):.0f}x real time")


if __name__ == "__main__":
    main()
