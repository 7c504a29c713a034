"""Example: the wheelset drive inside your own Exudyn model, pulling a vehicle mass.

The paper prescribes a constant vehicle speed V (an infinitely heavy vehicle). Here the vehicle is a
real mass: a Node1D whose coordinate is the vehicle position [m]. The drive's creep forces push it,
a running resistance holds it back, and V(t) in the creep law is that node's velocity. As the
vehicle accelerates, the creep falls and the operating point moves along the adhesion curve.

    python runs/example_vehicle_mass.py [--t-end 3] [--mass 20000] [--out DIR] [--force]

The steps are those of any Exudyn script: build, add, assemble, solve, evaluate.
"""
import argparse
from pathlib import Path

import exudyn as exu
import exudyn.solver  # noqa: F401
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from exudyn.itemInterface import LoadCoordinate, MarkerNodeCoordinate, Node1D, ObjectMass1D, SensorNode  # noqa: E402

from models import load_config  # noqa: E402
from models.exudyn_drive import add_drive, timeseries_from_sensors  # noqa: E402
from models.output import add_out_options, script_out  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--t-end", type=float, default=3.0, help="simulated time [s] (default 3)")
    ap.add_argument("--mass", type=float, default=20e3, help="vehicle mass per driven wheelset [kg] (default 20 t)")
    ap.add_argument("--resistance", type=float, default=5e3, help="running resistance [N] (default 5 kN)")
    add_out_options(ap, "out/example_vehicle_mass")
    args = ap.parse_args(argv)
    if not args.t_end > 0 or not args.mass > 0 or args.resistance < 0:
        ap.error(f"--t-end ({args.t_end}) and --mass ({args.mass}) must be > 0, --resistance "
                 f"({args.resistance}) >= 0")
    out = script_out(ap, args, inputs=[HERE / "base.toml"])  # before the run: never over an earlier result

    params = load_config(HERE / "base.toml", [f"simulation.t_end={args.t_end}",
                                              'initial.currents="steady-state"'])
    h = params.simulation.h

    # 1. your model: here only a vehicle mass on a straight track
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    vehicle = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                 initialVelocities=[params.V], name="vehicle"))
    mbs.AddObject(ObjectMass1D(nodeNumber=vehicle, mass=args.mass, name="vehicle"))
    m_vehicle = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=vehicle, coordinate=0))
    mbs.AddLoad(LoadCoordinate(markerNumber=m_vehicle, load=-args.resistance, name="running_resistance"))
    s_speed = mbs.AddSensor(SensorNode(nodeNumber=vehicle, outputVariableType=exu.OutputVariableType.Coordinates_t,
                                       storeInternal=True, writeToFile=False, name="vehicle_speed"))

    # 2. the drive, with its creep reading V from the vehicle node and pushing it
    drive = add_drive(mbs, params, gear="reduced", vehicle_node=vehicle)

    # 3. assemble and solve as usual
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = params.simulation.t_end
    ss.timeIntegration.numberOfSteps = int(round(params.simulation.t_end / h))
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.explicit.computeEndOfStepAccelerations = False
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = params.simulation.output_dt
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)

    # 4. evaluate: the drive's time series plus the vehicle speed
    ts, E_el = timeseries_from_sensors(mbs, drive)  # the drive's sensors; V(t) enters the creep columns
    speed = mbs.GetSensorStoredData(s_speed)
    ts.write_csv(out / "timeseries.csv")

    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True, constrained_layout=True)
    ax[0].plot(speed[:, 0], speed[:, 1], color="k")
    ax[0].set_ylabel("vehicle speed V [m/s]")
    ax[1].plot(ts.t, ts["slip_l"], label="left wheel")
    ax[1].plot(ts.t, ts["slip_r"], label="right wheel", alpha=0.7)
    ax[1].set_ylabel("creep s [–]")
    ax[1].legend(loc="upper right")
    ax[2].plot(ts.t, 1e3 * ts["twist"], lw=0.6)
    ax[2].set_ylabel("twist φ3 − φ4 [mrad]")
    ax[2].set_xlabel("time t [s]")
    fig.suptitle(f"Drive pulling a {args.mass / 1e3:g} t vehicle (dry rail, k2 = k3 = {params.drivetrain.k2:g} Nm/rad)")
    fig.savefig(out / "vehicle_mass.png", dpi=120)
    print(f"V: {speed[0, 1]:.3f} -> {speed[-1, 1]:.3f} m/s, mean creep of the last 10 %: "
          f"{ts['slip_l'][-len(ts) // 10:].mean():.4f}, E_el = {E_el / 1e3:.1f} kWs")
    print(f"written: {out}/timeseries.csv, {out}/vehicle_mass.png")
    return ts, speed


if __name__ == "__main__":
    main()
