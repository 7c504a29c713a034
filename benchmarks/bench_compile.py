"""Compile time of the reference kernels on first use, per combination, each in a fresh process with an empty
numba cache (``NUMBA_CACHE_DIR`` a new folder), then the same case again from that cache.

    python benchmarks/bench_compile.py

The time is that of the first ``simulate(params, "reference")`` of a 0.01 s run: the kernel's compilation (or
its load from the cache) and the time-series functions, imports excluded.
"""
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FEATURES = ["track.relaxation_length=0.005", "track.creep_regularization=0.0025", "vehicle.mass=20e3"]
CASES = {
    "dry (Eq. 4)": [],
    "polach-dry": ['track.adhesion="polach-dry"'],
    "dry + relaxation, reg., vehicle": FEATURES,
    "dry + features + FOC": FEATURES + ['supply.kind="foc"', "supply.T_s=5e-4"],
}
CODE = """
import sys, time
sys.path.insert(0, {root!r})
from models import loads_config, simulate
p = loads_config("", {sets!r} + ["simulation.t_end=0.01", 'initial.currents="steady-state"'])
t = time.perf_counter()
simulate(p, "reference", progress=False)
print(time.perf_counter() - t)
"""


def main():
    print(f"{'case':34s} {'first use':>10s} {'from cache':>11s}")
    for name, sets in CASES.items():
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            code = CODE.format(root=str(ROOT), sets=sets)
            first, again = (float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                                 capture_output=True, text=True).stdout.split()[-1])
                            for _ in range(2))
        print(f"{name:34s} {first:9.2f}s {again:10.2f}s")


if __name__ == "__main__":
    main()
