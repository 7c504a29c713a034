"""The reduced gear form's axle halves (issue 23 item 1), three forms of the same torque k·Δ + c·Δ̇ on
Δ = q_wheel − χ·q_pinion, on vehicles of 1, 2 and 4 drives, exudyn-rk4, in one run:

- ``former``: the ``ObjectConnectorCoordinateSpringDamperExt`` with ``factor0 = χ`` (before issue 23; Exudyn's
  analytic Jacobian of it ignores the factors);
- ``today``: the same connector with its force as a symbolic user function (``builder._reduced_axle_half``:
  the former time series bit for bit, Exudyn differentiates it numerically, to about 1e-9);
- ``generic-ode2``: an ``ObjectGenericODE2`` with the constant stiffness and damping matrices (the exact
  Jacobian, but the time series change at the rounding level; the alternative not taken, docs/exudyn.md).

    python benchmarks/bench_axle_half.py [--repeat 7] [--t-end 2]

The vehicles are those of ``benchmarks/bench_vehicle.py`` (Polach's dry law, creep relaxation, rolling start
at 6 m/s). The other forms are built by swapping the builder's axle-half function. Prints the median CPU time
of the process per simulated second of each form (build and solve; rounds interleaved) and the ratios to the
former form.
"""
import argparse
import os
import statistics
import time

import numpy as np
from exudyn.itemInterface import ObjectConnectorCoordinateSpringDamperExt, ObjectGenericODE2

import models.exudyn_drive.builder as builder
from models.vehicle import simulate_vehicle

from bench_vehicle import vehicle

CASES = {1: [1], 2: [2], 4: "Bo'Bo'"}
NEW = builder._reduced_axle_half


def former_axle_half(mbs, items, side, k, c, chi):
    """The axle half as it was before issue 23: the Ext connector with factor0 = χ."""
    m = items.markers
    return ObjectConnectorCoordinateSpringDamperExt(markerNumbers=[m["pinion"], m["wheel_" + side]], stiffness=k,
                                                    damping=c, factor0=chi, factor1=1.0,
                                                    name=items.name + ".axle_" + side)


def generic_ode2_axle_half(mbs, items, side, k, c, chi):
    """The alternative: constant matrices k·S and c·S, S = [[χ², −χ], [−χ, 1]] on (pinion, wheel), and a
    Jacobian function that adds nothing (Exudyn then adds the matrices themselves: exact)."""
    n_pinion, n_wheel = items.nodes["pinion"], items.nodes["wheel_" + side]
    size = 1 + len(mbs.GetNode(n_wheel)["referenceCoordinates"])
    j = 1 + items.wheel_coordinates["wheel_" + side]
    shape = np.zeros((size, size))
    shape[0, 0], shape[0, j], shape[j, 0], shape[j, j] = chi * chi, -chi, -chi, 1.0
    zero = np.zeros((size, size))
    return ObjectGenericODE2(nodeNumbers=[n_pinion, n_wheel], massMatrix=zero, stiffnessMatrix=k * shape,
                             dampingMatrix=c * shape, jacobianUserFunction=lambda *args: zero,
                             name=items.name + ".axle_" + side)


FORMS = {"former": former_axle_half, "today": NEW, "generic-ode2": generic_ode2_axle_half}


def run(v, form, t_end):
    """CPU seconds of this process per simulated second for the whole run (build, assembly, solve):
    ``time.process_time`` is less disturbed than the wall time by the other processes of a shared machine."""
    builder._reduced_axle_half = FORMS[form]
    try:
        t0 = time.process_time()
        simulate_vehicle(v, "exudyn-rk4")
        return (time.process_time() - t0) / t_end
    finally:
        builder._reduced_axle_half = NEW


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=2.0)
    args = ap.parse_args()
    cases = {n: vehicle(a, args.t_end, False) for n, a in CASES.items()}
    run(vehicle([1], 0.01, False), "today", 0.01)  # warm up
    times = {(n, f): [] for n in cases for f in FORMS}
    for _ in range(args.repeat):
        for n, v in cases.items():
            for f in FORMS:
                times[n, f].append(run(v, f, args.t_end))
    print(f"cores: {os.cpu_count()}; exudyn-rk4, {args.t_end:g} s simulated at h = 1e-4, median of {args.repeat} "
          f"interleaved rounds, CPU seconds per simulated second")
    print(f"{'drives':>6s} " + " ".join(f"{f + ' s/sim s':>20s}" for f in FORMS)
          + " " + " ".join(f"{f + ' / former':>20s}" for f in FORMS if f != "former"))
    for n in cases:
        med = {f: statistics.median(times[n, f]) for f in FORMS}
        print(f"{n:6d} " + " ".join(f"{med[f]:20.4f}" for f in FORMS)
              + " " + " ".join(f"{med[f] / med['former']:20.3f}" for f in FORMS if f != "former"))
    print("the same, fastest round of each (less disturbed by the machine's other jobs):")
    for n in cases:
        best = {f: min(times[n, f]) for f in FORMS}
        print(f"{n:6d} " + " ".join(f"{best[f]:20.4f}" for f in FORMS)
              + " " + " ".join(f"{best[f] / best['former']:20.3f}" for f in FORMS if f != "former"))


if __name__ == "__main__":
    main()
