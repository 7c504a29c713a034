"""Sweeps with the reference solver, in one run: the whole ``wheelset-drive sweep`` command (start-up
included) for 512 variants × 1 s on 2 processes, and in-process sweeps of 64 variants batched and one at a
time (``run_sweep(batch=False)``), on 1 and 2 processes. Start-up: the whole command for 2 variants × 0.01 s
(interpreter, imports, the kernel loaded from numba's cache, checks, writing), and ``wheelset-drive --help``.
The floor of any numba-based command is measured beside them: a Python process that imports numpy and numba
and calls one trivial function from numba's disk cache (numba's import, its target initialisation, its BLAS
probe, which imports scipy.linalg where scipy is installed, and Python's teardown at exit), as any numba
program runs; the command runs the same way (``sys.exit(main())``).
The commands run with Python's bytecode cache on, as an installed package does (``PYTHONDONTWRITEBYTECODE`` is
dropped from their environment: with it, Python recompiles the package's modules on every start, 0.05 s).

    python benchmarks/bench_sweep.py [--repeat 3] [--variants 512]

Variants: k2 = k3 × c2 = c3, base case otherwise. Each timing runs the whole sweep into a fresh folder (no
resume). Medians of interleaved rounds; variants per second.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout's package, not an installed one

from models import DriveParameters  # noqa: E402
from models.analysis.sweep import run_sweep  # noqa: E402

PARAMS64 = ["k2+k3=1e7:6.9e7:8", "c2+c3=50:400:8"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--variants", type=int, default=512)
    args = ap.parse_args()
    n_c = args.variants // 16
    cmd = [sys.executable, "-m", "models.cli", "sweep", str(ROOT / "runs" / "base.toml"), "--set",
           "simulation.t_end=1.0", "--param", "k2+k3=1e7:6.9e7:16", "--param", f"c2+c3=50:400:{n_c}", "--jobs", "2",
           "--quiet"]
    base = DriveParameters().replace(simulation=dict(t_end=1.0))
    run_sweep(base, ["c2=1,2"], tempfile.mkdtemp(), "reference", jobs=1, progress=False)  # compile / load
    startup = [sys.executable, "-m", "models.cli", "sweep", str(ROOT / "runs" / "base.toml"), "--set",
               "simulation.t_end=0.01", "--param", "c2=10,20", "--jobs", "2", "--quiet"]
    helps = [sys.executable, "-m", "models.cli", "--help"]
    floor_dir = tempfile.mkdtemp(prefix="bench_sweep_floor_")
    Path(floor_dir, "numba_floor.py").write_text("import numpy\nfrom numba import njit\n\n\n@njit(cache=True)\n"
                                               "def one(x):\n    return x + 1.0\n\n\none(1.0)\n")
    floor = [sys.executable, str(Path(floor_dir, "numba_floor.py"))]
    subprocess.run(floor, check=True)  # compile into the cache
    cases = {f"command, {16 * n_c} variants, --jobs 2": None, "start-up: command, 2 variants x 0.01 s": startup,
             "start-up: wheelset-drive --help": helps,
             "start-up floor: numpy + numba + one cached function": floor}
    for batch in (True, False):
        for jobs in (1, 2):
            cases[f"in-process, 64 variants, {'batched' if batch else 'one at a time'}, {jobs} process(es)"] = (batch, jobs)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    times = {k: [] for k in cases}
    for _ in range(args.repeat):
        for name, how in cases.items():
            d = tempfile.mkdtemp(prefix="bench_sweep_")
            t0 = time.perf_counter()
            if how is None:
                subprocess.run(cmd + ["--out", d], check=True, cwd=ROOT, stdout=subprocess.DEVNULL, env=env)
            elif how is helps or how is floor:
                subprocess.run(how, check=True, cwd=ROOT, stdout=subprocess.DEVNULL, env=env)
            elif how is startup:
                subprocess.run(startup + ["--out", d], check=True, cwd=ROOT, stdout=subprocess.DEVNULL, env=env)
            else:
                _, counts = run_sweep(base, PARAMS64, d, "reference", jobs=how[1], progress=False, batch=how[0])
                assert counts["run"] == 64 and counts["failed"] == 0, counts
            times[name].append(time.perf_counter() - t0)
            shutil.rmtree(d)
    print(f"cores: {os.cpu_count()}; reference solver, 1 s simulated per variant, medians of {args.repeat} "
          f"interleaved rounds")
    for name in cases:
        m = statistics.median(times[name])
        runs = ", ".join(f"{x:.2f}" for x in times[name])
        if name.startswith("start-up"):
            print(f"{name:58s} {m:6.2f} s  (runs: {runs})")
            continue
        n = 16 * n_c if cases[name] is None else 64
        print(f"{name:58s} {m:6.2f} s  {n / m:6.1f} variants/s  (runs: {runs})")
    start = statistics.median(times["start-up: command, 2 variants x 0.01 s"])
    bottom = statistics.median(times["start-up floor: numpy + numba + one cached function"])
    print(f"start-up of the command / the floor: {start / bottom:.2f} ({start - bottom:.2f} s the command's own)")


if __name__ == "__main__":
    main()
