"""The contact over a rigid-body vehicle node stays symbolic (issue 23 item 3): Exudyn 1.13.6 crashes on
reading a symbolic vector of 8 or more entries (reproduced here in a subprocess), so the contact is split
into symbolic objects of at most 7 coordinates (``models.exudyn_drive.contact_split``). The split runs
equal the 1D vehicle's and the Python creep function's."""
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import exudyn as exu
from exudyn.itemInterface import (Node1D, NodeRigidBodyEP, NodeRigidBodyRotVecLG, NodeRigidBodyRxyz, ObjectMass1D,
                                  ObjectRigidBody)

from models import loads_config
from models.exudyn_drive import add_drive, settings_for, timeseries_from_sensors

PROBE = """
import exudyn as exu
v = exu.symbolic.Vector([0.0] * {n})
print(v[{n} - 1])
"""


@pytest.mark.parametrize("n, crashes", [(7, False), (8, True)])
def test_the_exudyn_limit_the_split_works_around(n, crashes):
    """Reading a symbolic vector of 8 entries kills the process (free(): invalid pointer); of 7 it works.
    If this starts passing for 8, Exudyn has fixed it and the split may go."""
    run = subprocess.run([sys.executable, "-c", textwrap.dedent(PROBE.format(n=n))], capture_output=True,
                         text=True, timeout=120)
    assert (run.returncode != 0) == crashes, run.stderr[-300:]


def _run(kind, relax, creep_function="symbolic", n_drives=2, t_end=0.05):
    p = loads_config("", ["track.V=6.0", 'track.adhesion="polach-dry"', 'initial.state="rolling"']
                     + (["track.relaxation_length=0.005"] if relax else []))
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    mass = 30e3 * n_drives
    if kind == "1d":
        node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[6.0]))
        mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=mass))
        spec = node
    else:
        make = {"rxyz": NodeRigidBodyRxyz, "rotvec": NodeRigidBodyRotVecLG}[kind]
        node = mbs.AddNode(make(referenceCoordinates=[0.0] * 6, initialVelocities=[6.0, 0, 0, 0, 0, 0]))
        mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=mass, inertia=[1e4, 1e4, 1e4, 0, 0, 0]))
        spec = (node, 0)
    rear = p.replace(drivetrain={"k2": 2e7, "k3": 2e7})  # two differing drives on one body
    drives = [add_drive(mbs, q, vehicle_node=spec, creep_function=creep_function, name=f"axle{i + 1}")
              for i, q in enumerate((p, rear)[:n_drives])]
    mbs.Assemble()
    ss = settings_for(drives)
    ti = ss.timeIntegration
    ti.endTime, ti.numberOfSteps, ti.verboseMode = t_end, int(round(t_end / 1e-4)), 0
    ti.explicit.computeEndOfStepAccelerations = False
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 5e-4
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    return mbs, drives, [timeseries_from_sensors(mbs, d)[0] for d in drives]


def _function_types(mbs, d):
    return {part: mbs.GetObject(obj)["forceUserFunction"]["type"] for part, obj in d.objects.items()
            if part.startswith("contact")}


@pytest.mark.parametrize("relax", [False, True], ids=["no-relaxation", "relaxation"])
@pytest.mark.parametrize("kind", ["rxyz", "rotvec"])
def test_a_rigid_body_vehicle_keeps_the_symbolic_contact_and_equals_the_1d_run(kind, relax):
    """Two drives on one rigid body (x free): the split contact's run equals the same vehicle as a Node1D
    (whose contact is one object, unchanged) to 1e-9 of each column's range, and the Python function's
    run on the same body (the path before the split); every contact object's function is symbolic."""
    _, _, ref = _run("1d", relax)
    mbs, drives, got = _run(kind, relax)
    _, _, py = _run(kind, relax, creep_function="python")
    for d in drives:
        assert d.creep_function == "symbolic"
        types = _function_types(mbs, d)
        assert set(types.values()) == {"Symbolic"}, types
        assert set(types) == ({"contact"} if relax else {"contact_l", "contact_r"})
        assert any("split into symbolic objects" in note for note in d.notes)
    for a, b, c in zip(got, ref, py):
        for col in ("V", "x_vehicle", "twist", "omega_wheel_l", "omega_wheel_r", "T_creep_l", "T_creep_r",
                    "omega_motor"):
            scale = np.max(np.abs(b[col]))
            assert np.max(np.abs(a[col] - b[col])) <= 1e-9 * scale, col
            assert np.max(np.abs(a[col] - c[col])) <= 1e-9 * scale, col
    assert ref[0]["V"][-1] != ref[0]["V"][0]  # the creep moved the vehicle
    assert abs(got[0]["T_creep_l"][-1]) > 1e3  # and carried a torque


def test_a_seven_coordinate_node_keeps_the_python_contact_with_a_note():
    """An Euler-parameter node has 7 coordinates: with a wheel no object of at most 7 holds it."""
    p = loads_config("", ["track.V=6.0", 'initial.state="rolling"'])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    node = mbs.AddNode(NodeRigidBodyEP(referenceCoordinates=[0.0] * 3 + [1.0, 0, 0, 0],
                                       initialVelocities=[6.0] + [0.0] * 6))
    mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=3e4, inertia=[1e4, 1e4, 1e4, 0, 0, 0]))
    d = add_drive(mbs, p, vehicle_node=(node, 0))
    assert d.creep_function == "python"
    assert any("no split" in note for note in d.notes)


@pytest.mark.parametrize("kind, noted", [("1d", False), ("rotvec", False), ("rxyz", True), ("ep", True)])
def test_a_body_whose_mass_matrix_depends_on_its_angles_is_noted(kind, noted):
    """Euler angles and Euler parameters have an angle-dependent mass matrix (Exudyn then factorises the whole
    system's mass matrix at every explicit stage: ≈ 3x the cost per drive, docs/exudyn.md); a Node1D and a
    rotation-vector node have a constant one. Only the first two get the note."""
    p = loads_config("", ["track.V=6.0", 'initial.state="rolling"'])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    if kind == "1d":
        node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[6.0]))
        mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=3e4))
        spec = node
    else:
        if kind == "ep":
            node = mbs.AddNode(NodeRigidBodyEP(referenceCoordinates=[0.0] * 3 + [1.0, 0, 0, 0],
                                               initialVelocities=[6.0] + [0.0] * 6))
        else:
            make = {"rxyz": NodeRigidBodyRxyz, "rotvec": NodeRigidBodyRotVecLG}[kind]
            node = mbs.AddNode(make(referenceCoordinates=[0.0] * 6, initialVelocities=[6.0, 0, 0, 0, 0, 0]))
        mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=3e4, inertia=[1e4, 1e4, 1e4, 0, 0, 0]))
        spec = (node, 0)
    d = add_drive(mbs, p, vehicle_node=spec, sensors=False)
    assert any("mass matrix depends on its angles" in note for note in d.notes) == noted, d.notes
