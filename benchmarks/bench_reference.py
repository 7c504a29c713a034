"""The reference kernel against a hand-written floor kernel (``benchmarks/floor.py``), per adhesion law and with
the contact features and FOC on, 10 s simulated at h = 1e-4, in one run.

    python benchmarks/bench_reference.py [--repeat 5] [--t-end 10]

Rounds are interleaved (every case and path once per round), medians are reported, and the ratio
reference / floor is taken in this same run. The reference's time is ``SimulationResult.wall_time`` (the
integration, as the package runs it: chunks, the divergence check after every step, the output rows); the
floor's is its kernel call. The largest difference of the floor's final state to the reference's is printed
as a check that both integrate the same equations.
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "benchmarks")]  # this checkout's package, not an installed one
from floor import floor_args, make_floor  # noqa: E402

from models import loads_config, simulate  # noqa: E402
from models.contact import contact_tables  # noqa: E402
from models.reference import foc_control, initial_state  # noqa: E402

START = ['initial.currents="steady-state"', "initial.twist0=1e-5", "simulation.output_dt=5e-4"]
FEATURES = ["track.relaxation_length=0.005", "track.creep_regularization=0.0025", "vehicle.mass=20e3",
            "vehicle.resistance_a=4000", "vehicle.resistance_c=6"]
CASES = {
    "dry (Eq. 4)": [],
    "wet (Eq. 4)": ['track.adhesion="wet"'],
    "polach-dry": ['track.adhesion="polach-dry"'],
    "polach-wet": ['track.adhesion="polach-wet"'],
    "dry + relaxation, reg., vehicle": FEATURES,
    "polach-dry + features": ['track.adhesion="polach-dry"'] + FEATURES,
    "dry + features + FOC": FEATURES + ['supply.kind="foc"', "supply.T_s=5e-4"],
}


def floor_case(p):
    ct = contact_tables(p)
    law = int(ct.kinds[ct.law_l])
    run = make_floor(law, ct.relaxation_length > 0, ct.vehicle_mass > 0, ct.s_reg > 0, p.foc)
    P, cl, cr, u_amp, w_e = floor_args(p)
    n_steps = int(round(p.simulation.t_end / p.simulation.h))
    stride = int(round(p.simulation.output_dt / p.simulation.h))
    y0 = np.zeros(17)
    y0[:16] = initial_state(p)
    if p.foc:
        c = foc_control(p)
        n_sub, cp, fstate, fout, tp, tstate, tout, hold = c.n_sub, c.cp, c.fstate, c.fout, c.tp, c.tstate, c.tout, c.hold
    else:
        n_sub, cp, fstate, fout, tp, tstate, tout, hold = 1, None, None, None, None, None, None, None
        cp = tp = ()
        fstate = fout = tstate = tout = hold = np.zeros(3)

    def call(n=n_steps):
        y = y0.copy()
        out = np.empty((n // stride + 1, 16))
        st = [fstate.copy(), fout.copy(), tstate.copy(), tout.copy(), hold.copy()]
        t0 = time.perf_counter()
        run(n, p.simulation.h, stride, out, y, P, cl, cr, u_amp, w_e, n_sub, cp, st[0], st[1], tp, st[2], st[3], st[4])
        return time.perf_counter() - t0, y
    call(10)  # compile
    return call


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=10.0)
    args = ap.parse_args()
    cases = {name: loads_config("", START + [f"simulation.t_end={args.t_end}"] + extra) for name, extra in CASES.items()}
    floors, times = {}, {}
    for name, p in cases.items():
        t0 = time.perf_counter()
        simulate(p.replace(simulation=dict(t_end=0.01)), "reference", progress=False)
        load = time.perf_counter() - t0
        floors[name] = floor_case(p)
        times[name] = {"ref": [], "floor": [], "load": load}
    diffs = {}
    for _ in range(args.repeat):
        for name, p in cases.items():
            r = simulate(p, "reference", progress=False)
            times[name]["ref"].append(r.wall_time)
            ft, y = floors[name]()
            times[name]["floor"].append(ft)
            last = r.timeseries.data[-1]
            from models.timeseries import COLUMNS
            ref_states = np.array([last[COLUMNS.index(c)] for c in ("omega_motor", "i_s_alpha")])
            diffs[name] = float(np.max(np.abs(ref_states - y[[4, 8]]) / np.maximum(1.0, np.abs(ref_states))))
    print(f"cores: {os.cpu_count()}; {args.t_end:g} s simulated at h = 1e-4, medians of {args.repeat} interleaved "
          f"rounds")
    print(f"{'case':34s} {'reference':>10s} {'floor':>10s} {'ratio':>6s}  {'kernel load':>11s}  floor check")
    for name in cases:
        ref, fl = statistics.median(times[name]["ref"]), statistics.median(times[name]["floor"])
        print(f"{name:34s} {ref:9.4f}s {fl:9.4f}s {ref / fl:6.2f}  {times[name]['load']:10.2f}s  "
              f"rel. diff of final omega, i_s_alpha {diffs[name]:.1e}")


if __name__ == "__main__":
    main()
