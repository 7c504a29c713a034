"""Example: a Bo'Bo' locomotive accelerating, one axle on a wet rail, with the axle-load transfer.

Runs ``runs/locomotive_bobo.toml`` (docs/vehicle.md) with ``models.vehicle`` and plots the vehicle speed,
each axle's creep and each axle's wheel load: the wet axle (axle 3, the rear bogie's leading axle) creeps
more, and under traction the leading axle of each bogie is unloaded.

    python runs/example_locomotive.py [--solver exudyn-rk4] [--t-end 1] [--out DIR] [--force]
"""
import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from models import simulate  # noqa: E402
from models.output import add_out_options, script_out  # noqa: E402
from models.vehicle import load_vehicle_config  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--solver", default="exudyn-rk4", choices=("exudyn-rk4", "exudyn-implicit", "reference"))
    ap.add_argument("--t-end", type=float, default=1.0, help="simulated time [s] (default 1)")
    add_out_options(ap, "out/example_locomotive")
    args = ap.parse_args(argv)
    if not args.t_end > 0:
        ap.error(f"--t-end = {args.t_end}: must be > 0")
    vehicle = load_vehicle_config(HERE / "locomotive_bobo.toml", [f"simulation.t_end={args.t_end}"])
    out = script_out(ap, args, inputs=[HERE / "locomotive_bobo.toml"])  # before the run
    result = simulate(vehicle, args.solver, progress=False)
    ts = result.timeseries
    ts.write_csv(out / "timeseries.csv")
    t = ts.t
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True, constrained_layout=True)
    ax[0].plot(t, ts["V"], color="k")
    ax[0].set_ylabel("V [m/s]")
    for a, p in zip(ts.drive_names, vehicle.axles):
        label = a + (" (wet)" if "wet" in str(p.track.adhesion) else "")
        ax[1].plot(t, ts[a + ".slip_l"], label=label)
        ax[2].plot(t, 1e-3 * ts[a + ".N_l"], label=label)
    ax[1].set_ylabel("creep s [–]")
    ax[1].legend(loc="upper right")
    ax[2].set_ylabel("wheel load N_l [kN]")
    ax[2].set_xlabel("time t [s]")
    fig.suptitle(f"{vehicle.arrangement}: {vehicle.mass / 1e3:g} t, {args.solver}")
    fig.savefig(out / "locomotive.png", dpi=120)
    mid = len(t) // 2
    print(f"{args.solver}: V {ts['V'][0]:.3f} -> {ts['V'][-1]:.3f} m/s in {result.wall_time:.2f} s wall")
    for a, E in zip(ts.drive_names, result.E_el_drives):
        print(f"  {a}: creep at t = {t[mid]:.2f} s {ts[a + '.slip_l'][mid]:.4f}, wheel load "
              f"{ts[a + '.N_l'][mid] / 1e3:.1f} kN, E_el {E / 1e3:.1f} kWs")
    print(f"written: {out}/timeseries.csv, {out}/locomotive.png")
    return vehicle, result


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    main()
