"""The reduced gear form's axle halves: the constant-matrix ``ObjectGenericODE2`` (today's form, exact in
Exudyn's own linearization) against the ``ObjectConnectorCoordinateSpringDamperExt`` it replaced (issue 23
item 1), on vehicles of 1, 2 and 4 drives, exudyn-rk4, in one run.

    python benchmarks/bench_axle_half.py [--repeat 5] [--t-end 2]

The vehicles are those of ``benchmarks/bench_vehicle.py`` (Polach's dry law, creep relaxation, rolling start
at 6 m/s). The former form is rebuilt here by swapping the builder's axle-half function for one that returns
the former connector (same force: k·Δ + c·Δ̇ on Δ = q_wheel − χ·q_pinion). Prints the median wall time per
simulated second of each form (integration only: ``SimulationResult.wall_time``; rounds interleaved) and
their ratio new / former.
"""
import argparse
import os
import statistics

from exudyn.itemInterface import ObjectConnectorCoordinateSpringDamperExt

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


def run(v, form, t_end):
    builder._reduced_axle_half = NEW if form == "new" else former_axle_half
    try:
        return simulate_vehicle(v, "exudyn-rk4").wall_time / t_end
    finally:
        builder._reduced_axle_half = NEW


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=2.0)
    args = ap.parse_args()
    cases = {n: vehicle(a, args.t_end, False) for n, a in CASES.items()}
    run(vehicle([1], 0.01, False), "new", 0.01)  # warm up
    times = {(n, f): [] for n in cases for f in ("former", "new")}
    for _ in range(args.repeat):
        for n, v in cases.items():
            for f in ("former", "new"):
                times[n, f].append(run(v, f, args.t_end))
    print(f"cores: {os.cpu_count()}; exudyn-rk4, {args.t_end:g} s simulated at h = 1e-4, median of {args.repeat} "
          f"interleaved rounds")
    print(f"{'drives':>6s} {'former s/sim s':>15s} {'new s/sim s':>12s} {'new / former':>13s}")
    for n in cases:
        a, b = statistics.median(times[n, "former"]), statistics.median(times[n, "new"])
        print(f"{n:6d} {a:15.4f} {b:12.4f} {b / a:13.3f}")


if __name__ == "__main__":
    main()
