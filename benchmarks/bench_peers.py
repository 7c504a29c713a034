"""The package against peers on the same equations, in one run: scipy ``solve_ivp`` (RK45, and DOP853 with
``--dop853``) with a numba-compiled right-hand side (the package's own, ``models.kernels.rhs_at``), the
reference solver, the hand-written floor (``benchmarks/floor.py``) and exudyn-rk4.

    python benchmarks/bench_peers.py [--repeat 3] [--t-end 10] [--rtol 1e-6] [--dop853] [--no-exudyn]

Base case from the magnetised start, 10 s simulated. The fixed-step paths use h = 1e-4; scipy's adaptive
methods run at ``rtol`` (atol = rtol·max(1, |y0|) per state), which gives about the same accuracy on the
smooth part of the run (printed: the relative difference of the final motor speed and stator current to
the reference; the dry law's jump at zero creep makes the saturated cycle chaotic, so after the cycle sets
in any two integrators part ways). Medians of ``--repeat`` interleaved rounds; ratios to the reference.
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "benchmarks")]

from numba import njit  # noqa: E402

from floor import floor_args, make_floor  # noqa: E402
from models import DriveParameters, simulate  # noqa: E402
from models.compiled import supply as _supply  # noqa: E402
from models.kernels import N_STATES, drive_plant, rhs_at  # noqa: E402
from models.reference import initial_state  # noqa: E402


@njit  # not cached on disk: it is compiled from the package's files (models/numba_cache.py)
def _f(t, y, plant):
    dy = np.empty(y.shape[0])
    ua, ub = _supply(t, plant.km)
    rhs_at(ua, ub, y, dy, plant)
    return dy


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--dop853", action="store_true")
    ap.add_argument("--no-exudyn", action="store_true")
    args = ap.parse_args()
    from scipy.integrate import solve_ivp
    p = DriveParameters().replace(simulation=dict(t_end=args.t_end, h=1e-4, output_dt=5e-4),
                                  initial=dict(currents="steady-state", twist0=1e-5))
    kargs = (drive_plant(p),)
    y0 = np.zeros(N_STATES + 1)
    y0[:N_STATES] = initial_state(p)
    atol = args.rtol * np.maximum(1.0, np.abs(y0))
    _f(0.0, y0, *kargs)
    floor = make_floor(0, False, False, False, False)
    P, cl, cr, u_amp, w_e = floor_args(p)
    n_steps = int(round(args.t_end / 1e-4))
    dummy = np.zeros(3)
    floor(10, 1e-4, 5, np.empty((3, 16)), y0.copy(), P, cl, cr, u_amp, w_e, 1, (), dummy, dummy, (), dummy, dummy, dummy)
    simulate(p.replace(simulation=dict(t_end=0.01)), "reference", progress=False)
    if not args.no_exudyn:
        simulate(p.replace(simulation=dict(t_end=0.01)), "exudyn-rk4", progress=False)

    def ivp(method):
        def run():
            t0 = time.perf_counter()
            sol = solve_ivp(lambda t, y: _f(t, y, *kargs), (0.0, args.t_end), y0.copy(), method=method,
                            rtol=args.rtol, atol=atol)
            wall = time.perf_counter() - t0
            return wall, sol.y[:, -1], f"{sol.nfev} right-hand sides"
        return run

    def reference():
        r = simulate(p, "reference", progress=False)
        return r.wall_time, None, f"{r.steps} steps"

    def exudyn():
        r = simulate(p, "exudyn-rk4", progress=False)
        return r.wall_time, None, f"{r.steps} steps"

    def floor_run():
        y = y0.copy()
        t0 = time.perf_counter()
        floor(n_steps, 1e-4, 5, np.empty((n_steps // 5 + 1, 16)), y, P, cl, cr, u_amp, w_e, 1, (), dummy, dummy, (),
              dummy, dummy, dummy)
        return time.perf_counter() - t0, y, f"{n_steps} steps"

    paths = {"reference (specialised numba RK4)": reference, "hand-written floor (numba RK4)": floor_run}
    if not args.no_exudyn:
        paths["exudyn-rk4"] = exudyn
    paths[f"scipy solve_ivp RK45, numba rhs, rtol {args.rtol:g}"] = ivp("RK45")
    if args.dop853:
        paths[f"scipy solve_ivp DOP853, numba rhs, rtol {args.rtol:g}"] = ivp("DOP853")
    times = {k: [] for k in paths}
    notes, finals = {}, {}
    for _ in range(args.repeat):
        for name, run in paths.items():
            wall, y, note = run()
            times[name].append(wall)
            notes[name] = note
            if y is not None:
                finals[name] = y
    ref = simulate(p, "reference", progress=False).timeseries.data[-1]
    from models.timeseries import COLUMNS
    ref_y = np.array([ref[COLUMNS.index("omega_motor")], ref[COLUMNS.index("i_s_alpha")]])
    base = statistics.median(times["reference (specialised numba RK4)"])
    print(f"cores: {os.cpu_count()}; base case, magnetised start, {args.t_end:g} s simulated; medians of "
          f"{args.repeat} interleaved rounds")
    print(f"{'path':48s} {'wall':>9s} {'x reference':>11s}  notes")
    for name in paths:
        m = statistics.median(times[name])
        extra = ""
        if name in finals:
            y = finals[name]
            d = np.max(np.abs(y[[4, 8]] - ref_y) / np.maximum(1.0, np.abs(ref_y)))
            extra = f"; final omega, i_s_alpha vs reference: rel. diff {d:.1e}"
        print(f"{name:48s} {m:8.3f}s {m / base:10.2f}x  {notes[name]}{extra}")


if __name__ == "__main__":
    main()
