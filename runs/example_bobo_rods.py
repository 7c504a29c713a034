"""Example: a user's Bo'Bo' with bogies on traction rods, built with ``add_drive`` and linearized.

The user's model: a car body (``--body 1d``: a ``Node1D`` mass; ``--body 3d``: a 3D rigid body whose x
coordinate is the longitudinal one), two bogie frames (``Node1D`` masses), each tied to the body by a traction
rod (a spring-damper on the longitudinal coordinates), and four differing drives, each with ``vehicle_node``
on its bogie. ``linearize(mbs, drives)`` gives the mechanical modes from Exudyn's linearization and the
coupled modes with the motors in the synchronous frame; the script compares both with the hand-built block
matrices of ``models.bogie_reference`` and writes the modes.

    python runs/example_bobo_rods.py [--body 1d|3d] [--V 10] [--out DIR] [--force]
"""
import argparse
import csv
import math
from pathlib import Path

import numpy as np

import exudyn as exu
import exudyn.solver  # noqa: F401
from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, NodeRigidBodyRxyz, ObjectConnectorCoordinateSpringDamper,
                                  ObjectMass1D, ObjectRigidBody)

from models import load_config
from models.bogie_reference import bogie_block_matrices, electromechanical_matrix, frequencies
from models.exudyn_drive import add_drive, linearize
from models.initial import initial_state
from models.output import add_out_options, script_out

HERE = Path(__file__).resolve().parent
M_BODY, M_BOGIES = 60e3, (12e3, 13e3)           # kg: an assumed car body and two bogie frames
K_RODS, C_RODS = (4e6, 5e6), (2e4, 3e4)         # N/m, N s/m: assumed traction rods
BOGIE_OF = (0, 0, 1, 1)
DIFFER = ([], ["drivetrain.k2=5e7", "drivetrain.k3=5e7"], ["drivetrain.I_s=2.5"], ["drivetrain.c2=80", "motor.Rr=0.17"])


def build(params, V, body):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()

    def mass(name, m):
        n = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialVelocities=[V], name=name))
        mbs.AddObject(ObjectMass1D(nodeNumber=n, mass=m, name=name))
        return n

    if body == "3d":
        n_body = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6, initialVelocities=[V] + [0.0] * 5,
                                               name="body"))
        J = M_BODY * np.array([3.0, 16.0, 16.0]) ** 2 / 12
        mbs.AddObject(ObjectRigidBody(nodeNumber=n_body, mass=M_BODY, inertia=[*J, 0.0, 0.0, 0.0], name="body"))
    else:
        n_body = mass("body", M_BODY)
    m_body = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_body, coordinate=0))
    bogies = [mass(f"bogie{j + 1}", m) for j, m in enumerate(M_BOGIES)]
    for j, (n, k, c) in enumerate(zip(bogies, K_RODS, C_RODS)):
        m_bogie = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
        mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_body, m_bogie], stiffness=k, damping=c,
                                                            name=f"rod{j + 1}"))
    drives = [add_drive(mbs, p, vehicle_node=bogies[b], name=f"axle{i + 1}", sensors=False)
              for i, (p, b) in enumerate(zip(params, BOGIE_OF))]
    mbs.Assemble()
    return SC, mbs, drives


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--body", choices=("1d", "3d"), default="1d", help="the car body: a 1D mass or a 3D rigid body")
    ap.add_argument("--V", type=float, default=10.0, help="vehicle speed [m/s] (default 10)")
    add_out_options(ap, "out/example_bobo_rods")
    args = ap.parse_args(argv)
    if not args.V > 0:
        ap.error(f"--V = {args.V}: must be > 0")
    out = script_out(ap, args, inputs=[HERE / "base.toml"])
    params = [load_config(HERE / "base.toml", [f"track.V={args.V}"] + o) for o in DIFFER]
    SC, mbs, drives = build(params, args.V, args.body)
    lin = linearize(mbs, drives)

    omegas = [(initial_state(p)[6], initial_state(p)[7]) for p in params]
    M, K, D = bogie_block_matrices(params, BOGIE_OF, M_BODY, M_BOGIES, K_RODS, C_RODS, include_creep=True,
                                   state=(omegas, [args.V, args.V]))
    A = electromechanical_matrix(M, K, D, params, [initial_state(p)[4] for p in params])

    def away(f):
        return f[np.hypot(2 * math.pi * f[:, 0], f[:, 1]) > 1e-2]
    for what, modes, ref in (("mechanical", lin.mechanical_modes, frequencies((M, K, D))),
                             ("coupled", lin.modes, frequencies(A))):
        f = away(np.array([(m.frequency_Hz, m.growth_rate) for m in modes]))
        ref = away(ref)
        print(f"{what}: {len(f)} modes; largest deviation from the hand-built matrices "
              f"{np.max(np.abs(f[:, 0] - ref[:, 0])):.2e} Hz, {np.max(np.abs(f[:, 1] - ref[:, 1])):.2e} 1/s")
    if lin.free:
        print(f"free coordinates dropped: {', '.join(lin.free)}")
    with open(out / "modes.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["label", "frequency_Hz", "growth_rate_1_per_s", "damping_ratio"])
        for m in lin.modes:
            if m.frequency_Hz > 0.1:
                w.writerow([m.label, f"{m.frequency_Hz:.6f}", f"{m.growth_rate:.6f}", f"{m.damping_ratio:.6f}"])
                print(f"{m.frequency_Hz:9.3f} Hz  {m.growth_rate:9.3f} 1/s  {m.label}")
    print(f"written: {out}/modes.csv")
    return lin


if __name__ == "__main__":
    main()
