"""Example: the drive on your own 3D rigid bodies — a car body and two wheels on revolute joints.

Your model owns the bodies: a car body (``NodeRigidBodyRxyz``, free to move along the track only) and the
two wheels of one wheelset, each a ``NodeRigidBodyRxyz`` rigid body on a revolute joint to the car body.
The drive adds its rotor, clutch, pinion, gear, axle halves, motor and contact, and uses your wheels'
rotation coordinates (``wheel_nodes=(wheel_l, wheel_r, 5)``) and your car body's x translation
(``vehicle_node=(body, 0)``): it adds no wheel inertia of its own, and its creep forces push your body.

The frame: x along the track (forward), y down, z to the left; a wheel rolling forward turns about +z, so
its Rxyz angle about z (coordinate 5, the third angle: never singular for a spin about z) is the drive's
wheel angle. The joints make it a constrained system: solved with Exudyn's implicit trapezoidal rule
(``exudyn-implicit``: the drive's constraint gear form, and a creep law Newton can pass zero creep on).

    python runs/example_rigid_body.py [--t-end 0.5] [--out DIR] [--force]
"""
import argparse
from pathlib import Path

import numpy as np

import exudyn as exu
import exudyn.solver  # noqa: F401
from exudyn.itemInterface import (MarkerBodyRigid, MarkerNodeRigid, NodePointGround, NodeRigidBodyRxyz,
                                  ObjectGround, ObjectJointGeneric, ObjectRigidBody)

from models import load_config
from models.exudyn_drive import add_drive, settings_for, timeseries_from_sensors
from models.initial import initial_state
from models.output import add_out_options, script_out

HERE = Path(__file__).resolve().parent
BODY_MASS = 20.0e3          # kg, the car body's share of this wheelset
TRACK_GAUGE = 1.5           # m between the wheels' contact points (only the joints' positions)


def build(params, mbs, rigid=True):
    """The user's model and the drive in ``mbs``. ``rigid=False``: the same vehicle as a ``Node1D`` mass with
    the drive's own wheels (the 1D twin of the 3D model, for the cross-check in tests/test_vehicle.py)."""
    y0 = initial_state(params)
    V0 = y0[15]
    d, w = params.drivetrain, params.wheelset
    m_wheel = 0.5 * w.m
    if not rigid:
        from models.exudyn_drive import add_vehicle_mass
        p1 = params.replace(vehicle={"mass": BODY_MASS + w.m})
        node = add_vehicle_mass(mbs, p1)[0]
        return add_drive(mbs, params, gear="constraint", vehicle_node=node)

    ground = mbs.AddObject(ObjectGround(referencePosition=[0, 0, 0]))
    m_ground = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0, 0, 0]))
    # the car body: moves along x only (a generic joint to the ground that leaves x free)
    body = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6, initialVelocities=[V0, 0, 0, 0, 0, 0],
                                         name="car_body"))
    o_body = mbs.AddObject(ObjectRigidBody(nodeNumber=body, mass=BODY_MASS,
                                           inertia=[2e4, 2e4, 2e4, 0, 0, 0], name="car_body"))
    m_body = mbs.AddMarker(MarkerNodeRigid(nodeNumber=body))
    mbs.AddObject(ObjectJointGeneric(markerNumbers=[m_ground, m_body], constrainedAxes=[0, 1, 1, 1, 1, 1],
                                     name="car_body_guide"))
    wheels = []
    for side, J, phi0, omega0, z in (("l", d.I_kl, y0[2], y0[6], 0.5 * TRACK_GAUGE),
                                     ("r", d.I_kr, y0[3], y0[7], -0.5 * TRACK_GAUGE)):
        node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0, 0.0, z, 0.0, 0.0, 0.0],
                                             initialCoordinates=[0, 0, 0, 0, 0, phi0],
                                             initialVelocities=[V0, 0, 0, 0, 0, omega0], name="wheel_" + side))
        obj = mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=m_wheel,
                                            inertia=[0.5 * J, 0.5 * J, J, 0, 0, 0], name="wheel_" + side))
        m_hub = mbs.AddMarker(MarkerBodyRigid(bodyNumber=o_body, localPosition=[0, 0, z]))
        m_wheel_marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=obj, localPosition=[0, 0, 0]))
        # revolute joint about z: everything constrained but the rotation about the wheel's axis
        mbs.AddObject(ObjectJointGeneric(markerNumbers=[m_hub, m_wheel_marker], constrainedAxes=[1, 1, 1, 1, 1, 0],
                                         name="bearing_" + side))
        wheels.append(node)
    return add_drive(mbs, params, gear="constraint", vehicle_node=(body, 0), wheel_nodes=(wheels[0], wheels[1], 5))


def run(params, rigid=True):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    drive = build(params, mbs, rigid)
    mbs.Assemble()
    sim = params.simulation
    ss = settings_for(drive)
    ti = ss.timeIntegration
    ti.endTime = sim.t_end
    ti.numberOfSteps = int(round(sim.t_end / sim.h))
    ti.verboseMode = 0
    ti.newton.relativeTolerance = 1e-10
    ti.newton.absoluteTolerance = 1e-10
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = sim.output_dt
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.TrapezoidalIndex2)
    return timeseries_from_sensors(mbs, drive)[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--t-end", type=float, default=0.5, help="simulated time [s] (default 0.5)")
    add_out_options(ap, "out/example_rigid_body")
    args = ap.parse_args(argv)
    if not args.t_end > 0:
        ap.error(f"--t-end = {args.t_end}: must be > 0")
    out = script_out(ap, args, inputs=[HERE / "base.toml"])  # before the run: never over an earlier result
    params = load_config(HERE / "base.toml", [f"simulation.t_end={args.t_end}", 'initial.currents="steady-state"',
                                              'track.adhesion="polach-dry"', "track.creep_regularization=0.002"])
    ts = run(params)
    ts.write_csv(out / "timeseries.csv")
    tail = ts["twist"][int(0.8 * len(ts)):]
    print(f"V: {ts['V'][0]:.4f} -> {ts['V'][-1]:.4f} m/s, twist amplitude (last 20 %) "
          f"{0.5 * (tail.max() - tail.min()):.3g} rad, mean creep {np.mean(ts['slip_l']):.4f}")
    print(f"written: {out}/timeseries.csv")
    return ts


if __name__ == "__main__":
    main()
