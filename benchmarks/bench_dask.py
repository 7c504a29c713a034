"""A 64-variant sweep (k2 = k3 × c2 = c3, 8 × 8, reference solver, batched) on a local Dask cluster of 1, 2 and
4 worker processes of one thread each, and in this process with ``--jobs 1`` and on the process pool with
``--jobs 2``, in one run, each into a fresh folder (no resume). The Dask times include starting the cluster
and its workers loading the kernel from numba's cache, as ``wheelset-drive sweep --dask-local N`` does; the
workers that ran a task are counted (``counts["dask_workers"]``). Then the same sweeps on a cluster started
before (``--scheduler ADDRESS``), whose workers have loaded the kernel: the start-up apart (the cluster's start
and one 0.01-s run on every worker, ``Client.run``). Every sweep's rows are compared with those of
``--jobs 2`` (all columns but the wall time).

    python benchmarks/bench_dask.py [--t-end 5] [--repeat 1]

Medians of interleaved rounds.
"""
import argparse
import csv
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout's package, not an installed one

from models import DriveParameters  # noqa: E402
from models.analysis.sweep import run_sweep  # noqa: E402

PARAMS64 = ["k2+k3=1e7:6.9e7:8", "c2+c3=50:400:8"]
CASES = {"--jobs 1": dict(jobs=1), "--jobs 2": dict(jobs=2), "--dask-local 1": dict(dask_local=1),
         "--dask-local 2": dict(dask_local=2), "--dask-local 4": dict(dask_local=4), "--scheduler, 1 worker": 1,
         "--scheduler, 2 workers": 2, "--scheduler, 4 workers": 4}


def warm_up():
    """Runs on a worker: one 0.01-s run, so that the kernel is loaded."""
    from models import DriveParameters, simulate
    simulate(DriveParameters().replace(simulation=dict(t_end=0.01)), "reference", progress=False)


def on_cluster(n, base, out):
    """(start-up [s], sweep [s], counts) of the sweep on a local cluster of ``n`` workers started before."""
    from dask.distributed import Client, LocalCluster
    t = time.perf_counter()
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.run(warm_up)
        started = time.perf_counter() - t
        t = time.perf_counter()
        _, counts = run_sweep(base, PARAMS64, out, "reference", progress=False, plot=False,
                              scheduler=cluster.scheduler_address)
        return started, time.perf_counter() - t, counts


def rows(out):
    with open(Path(out) / "sweep.csv", encoding="utf-8") as fh:
        got = list(csv.DictReader(fh))
    for r in got:
        r.pop("wall_time_s")
    return got


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    base = DriveParameters().replace(simulation=dict(t_end=args.t_end))
    run_sweep(base.replace(simulation=dict(t_end=0.01)), ["c2=1,2"], tempfile.mkdtemp(), "reference", jobs=1,
              progress=False, plot=False)  # compile or load the kernel in this process
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start; 64 variants x "
          f"{args.t_end:g} s, h = {base.simulation.h:g} s")
    times = {name: [] for name in CASES}
    startup = {name: [] for name in CASES}
    workers, same = {}, {}
    for _ in range(args.repeat):
        for name, kw in CASES.items():
            out = Path(tempfile.mkdtemp(prefix="bench_dask_")) / "s"
            if isinstance(kw, int):
                started, took, counts = on_cluster(kw, base, out)
                startup[name].append(started)
                times[name].append(took)
            else:
                t = time.perf_counter()
                _, counts = run_sweep(base, PARAMS64, out, "reference", progress=False, plot=False, **kw)
                times[name].append(time.perf_counter() - t)
            workers[name] = counts.get("dask_workers", "-")
            if name == "--jobs 2":
                reference_rows = rows(out)
            same[name] = rows(out)
    print(f"{'case':24s} {'sweep [s]':>10s} {'variants/s':>10s} {'start-up [s]':>12s} {'workers used':>12s} "
          f"{'rows = --jobs 2':>16s}")
    for name in CASES:
        med = statistics.median(times[name])
        up = f"{statistics.median(startup[name]):.2f}" if startup[name] else "in the sweep" if "dask" in name else "-"
        print(f"{name:24s} {med:10.2f} {64 / med:10.2f} {up:>12s} {workers[name]!s:>12s} "
              f"{str(same[name] == reference_rows):>16s}")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
