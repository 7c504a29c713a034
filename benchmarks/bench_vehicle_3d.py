"""exudyn-rk4 cost per simulated second of 1, 2, 4 and 8 drives on a 1D and on a 3D vehicle, in one run
(issue 23, item 3: the 3D vehicle at most 1.3x the 1D cost per drive, the cost linear in the drives within
15 %).

    python benchmarks/bench_vehicle_3d.py [--repeat 5] [--t-end 1] [--no-relaxation] [--python]

Each vehicle carries n base drives (Polach's dry law, rolling start at 6 m/s; creep relaxation 5 mm unless
``--no-relaxation``) on one vehicle coordinate: "1d" a ``Node1D`` + ``ObjectMass1D``; "rxyz" and "rotvec"
a free rigid body (``ObjectRigidBody`` of the same mass, ``vehicle_node=(body, 0)``) on a
``NodeRigidBodyRxyz`` (Euler angles: a mass matrix that depends on the state, so Exudyn's explicit solver
builds and factorizes the whole system's mass matrix at every stage) or a ``NodeRigidBodyRotVecLG``
(rotation vector, Lie-group RK44: a constant mass matrix, factorized once). Their contacts are split
into symbolic objects (``models.exudyn_drive.contact_split``). ``--python`` adds the Rxyz vehicle with the
Python creep function (the path before the split). Time is the process's CPU time (``time.process_time``) of
``SolveDynamic``, so that a machine shared with other runs slows the figures less than wall time would. "1d+rxyz" is the 1D vehicle with a free Rxyz body beside
it, connected to nothing: what the state-dependent mass matrix costs alone. Times ``SolveDynamic`` only (CPU time), sensors off;
rounds interleaved, medians printed with the ratios to 1d per drive count and t(n) / (n t(1)), then the cost of
each added drive (the slope from 1 to 8, without the body's once-only cost) and the largest deviation of t(n)
from a straight line a + b·n.
"""
import argparse
import os
import statistics
import time

import numpy as np

import exudyn as exu
from exudyn.itemInterface import Node1D, NodeRigidBodyRotVecLG, NodeRigidBodyRxyz, ObjectMass1D, ObjectRigidBody

from models import loads_config
from models.exudyn_drive import add_drive, settings_for

DRIVES = (1, 2, 4, 8)
MASS_PER_DRIVE = 30e3  # kg


def run(kind, n, relax, t_end, creep_function="symbolic"):
    extra = ['track.adhesion="polach-dry"', "track.V=6.0", 'initial.state="rolling"']
    p = loads_config("", extra + (["track.relaxation_length=0.005"] if relax else []))
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    mass = MASS_PER_DRIVE * n
    if kind.startswith("1d"):
        node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[6.0]))
        mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=mass))
        spec = node
        if kind == "1d+rxyz":  # a free Euler-angle body beside, connected to nothing: its cost alone
            other = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6))
            mbs.AddObject(ObjectRigidBody(nodeNumber=other, mass=mass, inertia=[1e5, 1e5, 1e5, 0, 0, 0]))
    else:
        make = NodeRigidBodyRxyz if kind == "rxyz" else NodeRigidBodyRotVecLG
        node = mbs.AddNode(make(referenceCoordinates=[0.0] * 6, initialVelocities=[6.0, 0, 0, 0, 0, 0]))
        mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=mass, inertia=[1e5, 1e5, 1e5, 0, 0, 0]))
        spec = (node, 0)
    drives = [add_drive(mbs, p, vehicle_node=spec, sensors=False, creep_function=creep_function) for _ in range(n)]
    assert all(d.creep_function == creep_function for d in drives)
    mbs.Assemble()
    ss = settings_for(drives)
    ti = ss.timeIntegration
    ti.endTime = t_end
    ti.numberOfSteps = int(round(t_end / 1e-4))
    ti.verboseMode = 0
    ti.explicit.computeEndOfStepAccelerations = False
    ss.solution.file.write = False
    t0 = time.process_time()
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    return (time.process_time() - t0) / t_end


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--no-relaxation", action="store_true", help="without creep relaxation")
    ap.add_argument("--python", action="store_true", help="also the 3D vehicle with the Python creep function")
    args = ap.parse_args()
    relax = not args.no_relaxation
    kinds = [("1d", "symbolic"), ("rxyz", "symbolic"), ("rotvec", "symbolic"), ("1d+rxyz", "symbolic")] + ([("rxyz", "python")] if args.python else [])
    times = {(k, f, n): [] for k, f in kinds for n in DRIVES}
    run("rxyz", 1, relax, 0.01)  # warm up
    for _ in range(args.repeat):
        for key in times:
            times[key].append(run(key[0], key[2], relax, args.t_end, key[1]))
    print(f"cores: {os.cpu_count()}; exudyn-rk4, {args.t_end:g} s simulated at h = 1e-4, Polach dry"
          f"{', relaxation 5 mm' if relax else ', no relaxation'}, median of {args.repeat} interleaved rounds")
    print(f"{'vehicle':>15s} {'drives':>6s} {'CPU s/sim. s':>13s} {'per drive':>10s} {'/ (n x one)':>12s} "
          f"{'/ 1d':>6s}")
    med = {key: statistics.median(v) for key, v in times.items()}
    for k, f in kinds:
        one = med[(k, f, 1)]
        for n in DRIVES:
            m = med[(k, f, n)]
            print(f"{k + ' ' + f:>15s} {n:6d} {m:13.4f} {m / n:10.4f} {m / (n * one):12.3f} "
                  f"{m / med[('1d', 'symbolic', n)]:6.2f}")
    # the cost of one more drive, without what the vehicle body costs once: the slope from 1 to 8 drives,
    # and how far t(n) strays from the straight line a + b·n through the four points (least squares)
    print(f"{'vehicle':>15s} {'per added drive':>16s} {'/ 1d':>6s} {'max |t - (a + b n)| / t':>24s}")
    n_arr = np.array(DRIVES, dtype=float)
    slope_1d = (med[("1d", "symbolic", 8)] - med[("1d", "symbolic", 1)]) / 7.0
    for k, f in kinds:
        t = np.array([med[(k, f, n)] for n in DRIVES])
        b, a = np.polyfit(n_arr, t, 1)
        slope = (t[-1] - t[0]) / 7.0
        print(f"{k + ' ' + f:>15s} {slope:16.4f} {slope / slope_1d:6.2f} {np.max(np.abs(t - (a + b * n_arr)) / t):24.3f}")


if __name__ == "__main__":
    main()
