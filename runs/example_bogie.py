"""Example: a two-wheelset bogie — two drives in one Exudyn system pushing one vehicle mass.

Each ``add_drive`` gets its own name (``front``, ``rear``): every node, object, marker and sensor it adds is
prefixed with it, so the two drives live side by side; both push the same vehicle node, which a running
resistance holds back (``add_vehicle_mass``; the drives and the vehicle share the system's one rail ground).
The rear axle has softer axle halves, so each wheelset vibrates at its own frequency.

    python runs/example_bogie.py [--t-end 1] [--out DIR] [--force]
"""
import argparse
from pathlib import Path

import exudyn as exu
import exudyn.solver  # noqa: F401
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from models import load_config  # noqa: E402
from models.exudyn_drive import add_drive, add_vehicle_mass, settings_for, timeseries_from_sensors  # noqa: E402
from models.output import add_out_options, script_out  # noqa: E402
from models.timeseries import dominant_frequency  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--t-end", type=float, default=1.0, help="simulated time [s] (default 1)")
    add_out_options(ap, "out/example_bogie")
    args = ap.parse_args(argv)
    if not args.t_end > 0:
        ap.error(f"--t-end = {args.t_end}: must be > 0")
    out = script_out(ap, args, inputs=[HERE / "base.toml"])  # before the run: never over an earlier result
    common = [f"simulation.t_end={args.t_end}", 'initial.currents="steady-state"', "simulation.output_dt=2e-4"]
    front = load_config(HERE / "base.toml", common)
    rear = load_config(HERE / "base.toml", common + ["drivetrain.k2=2e7", "drivetrain.k3=2e7"])

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    # the vehicle: 40 t for the bogie's two wheelsets, with a running resistance
    vehicle = add_vehicle_mass(mbs, front.replace(vehicle={"mass": 40e3, "resistance_a": 4000.0}))[0]
    drives = [add_drive(mbs, front, name="front", vehicle_node=vehicle),
              add_drive(mbs, rear, name="rear", vehicle_node=vehicle)]
    mbs.Assemble()

    ss = settings_for(drives)
    ti = ss.timeIntegration
    ti.endTime = args.t_end
    ti.numberOfSteps = int(round(args.t_end / front.simulation.h))
    ti.verboseMode = 0
    ti.explicit.computeEndOfStepAccelerations = False
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = front.simulation.output_dt
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)

    series = {}
    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True, constrained_layout=True)
    for d in drives:
        ts, E_el = timeseries_from_sensors(mbs, d)
        ts.write_csv(out / f"{d.name}.csv")
        series[d.name] = ts
        f = dominant_frequency(ts)
        print(f"{d.name}: twist at {f:.1f} Hz, mean creep {ts['slip_l'].mean():.4f}, E_el = {E_el / 1e3:.1f} kWs")
        ax[1].plot(ts.t, 1e3 * ts["twist"], lw=0.6, label=f"{d.name} ({f:.0f} Hz)")
        ax[2].plot(ts.t, ts["slip_l"], label=d.name)
    ts = series["front"]
    ax[0].plot(ts.t, ts["V"], color="k")
    ax[0].set_ylabel("V [m/s]")
    ax[1].set_ylabel("twist [mrad]")
    ax[1].legend(loc="upper right")
    ax[2].set_ylabel("creep s [–]")
    ax[2].set_xlabel("time t [s]")
    fig.suptitle("Two-wheelset bogie: two drives on one vehicle mass")
    fig.savefig(out / "bogie.png", dpi=120)
    print(f"V: {ts['V'][0]:.3f} -> {ts['V'][-1]:.3f} m/s; written: {out}/front.csv, rear.csv, bogie.png")
    return series


if __name__ == "__main__":
    main()
