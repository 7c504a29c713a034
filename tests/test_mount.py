"""The drive on the user's body (issue 23 item 5, ``add_drive(mount=)``): a mount held at rest gives today's
results, the angular momentum about the wheelset axis of the whole system (mount's pitch included) is
conserved without the rail, the pitch mode is in Exudyn's eigenvalues as in a hand-built matrix, and a
mount that is not a body of this system or turns about another axis is refused by name."""
import math

import numpy as np
import pytest

import exudyn as exu
import exudyn.solver  # noqa: F401
from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, NodeRigidBodyRxyz, ObjectConnectorCoordinateSpringDamper,
                                  ObjectRigidBody, ObjectRotationalMass1D, SensorNode)

from models import loads_config
from models.exudyn_drive import add_drive, rail_ground, settings_for, timeseries_from_sensors

OVT = exu.OutputVariableType
SIGMA = -1.0  # one external mesh: the motor side turns against the wheels (models.exudyn_drive.mount)


def _system():
    SC = exu.SystemContainer()
    return SC, SC.AddSystem()


def _pitch_body(mbs, inertia, k_pitch=0.0):
    """A bogie's pitch as a Node1D with its inertia [kg m²], on a pitch spring to the rail if k_pitch > 0."""
    node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], name="bogie_pitch"))
    mbs.AddObject(ObjectRotationalMass1D(nodeNumber=node, inertia=inertia, name="bogie_pitch"))
    if k_pitch > 0:
        ground = rail_ground(mbs)
        m0 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
        m1 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[m0, m1], stiffness=k_pitch, damping=0.0))
    return node


def _solve(mbs, d, t_end):
    mbs.Assemble()
    ss = settings_for(d)
    ti = ss.timeIntegration
    ti.endTime = t_end
    ti.numberOfSteps = int(round(t_end / 1e-4))
    ti.verboseMode = 0
    ti.explicit.computeEndOfStepAccelerations = False
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 1e-4
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)


P = loads_config("", ["simulation.t_end=0.1", "initial.twist0=1e-5"])  # a direct-on-line start: large torques


def test_a_mount_held_at_rest_gives_todays_results():
    """A mount of 1e30 kg m² (held at rest: its pitch speed stays under 1e-20) against no mount."""
    SC, mbs = _system()
    today = add_drive(mbs, P)
    _solve(mbs, today, 0.1)
    a = timeseries_from_sensors(mbs, today)[0]
    SC2, mbs2 = _system()
    node = _pitch_body(mbs2, 1e30)
    held = add_drive(mbs2, P, mount=(node, 0))
    s = mbs2.AddSensor(SensorNode(nodeNumber=node, outputVariableType=OVT.Coordinates_t, storeInternal=True,
                                  writeToFile=False))
    _solve(mbs2, held, 0.1)
    b = timeseries_from_sensors(mbs2, held)[0]
    assert np.max(np.abs(mbs2.GetSensorStoredData(s)[:, 1])) < 1e-20
    for col in ("omega_motor", "omega_pinion", "twist", "omega_wheel_l", "T_motor", "T_creep_l", "i_s_alpha"):
        assert np.max(np.abs(b[col] - a[col])) <= 1e-9 * np.max(np.abs(a[col])), col
    assert np.max(np.abs(a["T_motor"])) > 1e4  # the start's torques are large: the held mount took them


@pytest.mark.parametrize("gear, body", [("reduced", "1d"), ("constraint", "1d"), ("reduced", "rxyz")])
def test_angular_momentum_about_the_wheelset_axis_is_conserved_without_the_rail(gear, body):
    """Free pitch (500 kg m², no spring; a Node1D, or the z angle of a free NodeRigidBodyRxyz), contact off:
    the motor's start torque turns the rotor one way and the bogie the other. L = Σ of every inertia times
    its absolute speed about the wheelset axis, written here from the kinematics: rotor, pinion σ·ψ̇ + θ̇
    (turning with the mount, in the opposite sense), gear χ·ψ̇2 + θ̇ (the mesh in the housing), wheels,
    the mount."""
    I_m = 500.0
    SC, mbs = _system()
    if body == "1d":
        node, coord = _pitch_body(mbs, I_m), 0
    else:
        node, coord = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6)), 5
        mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=1e4, inertia=[800.0, 900.0, I_m, 0, 0, 0]))
    d = add_drive(mbs, P, gear=gear, mount=(node, coord))
    s = mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=OVT.Coordinates_t, storeInternal=True,
                                 writeToFile=False))
    d.contact_switch.SetValue(0.0)  # no rail
    if gear == "constraint":
        mbs.Assemble()
        ss = settings_for(d)
        ti = ss.timeIntegration
        ti.endTime, ti.numberOfSteps, ti.verboseMode = 0.1, 1000, 0
        ti.newton.relativeTolerance = ti.newton.absoluteTolerance = 1e-12
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 1e-4
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.TrapezoidalIndex2)
    else:
        _solve(mbs, d, 0.1)
    ts = timeseries_from_sensors(mbs, d)[0]
    th = mbs.GetSensorStoredData(s)[:, 1 + coord]
    n = min(len(ts), len(th))
    dt, chi = P.drivetrain, P.drivetrain.chi
    w1, w2, wl, wr, th = (ts["omega_motor"][:n], ts["omega_pinion"][:n], ts["omega_wheel_l"][:n],
                          ts["omega_wheel_r"][:n], th[:n])
    L = (dt.I_s * (SIGMA * w1 + th) + dt.I_z * (SIGMA * w2 + th) + dt.I_g * (chi * w2 + th)
         + dt.I_kl * wl + dt.I_kr * wr + I_m * th)
    scale = np.max(np.abs(I_m * th))
    assert scale > 10.0  # the bogie did pitch: the reactions reached it
    assert np.max(np.abs(L - L[0])) <= 1e-6 * scale


def _hand_matrices(dt, I_m, k_pitch):
    """M, K of (ψ1, ψ2, φ_l, φ_r, θ) from T = ½I_s(ψ̇1 + σθ̇)² + ½I_z(ψ̇2 + σθ̇)² + ½I_g(χψ̇2 + θ̇)² + ½I_kl φ̇_l²
    + ½I_kr φ̇_r² + ½I_m θ̇² and V = ½k1(ψ1 − ψ2)² + ½k2(φ_l − θ − χψ2)² + ½k3(φ_r − θ − χψ2)² + ½k_θ θ²."""
    chi, s = dt.chi, SIGMA
    M = np.zeros((5, 5))
    M[0, 0], M[0, 4] = dt.I_s, dt.I_s * s
    M[1, 1], M[1, 4] = dt.I_z + dt.I_g * chi ** 2, dt.I_z * s + dt.I_g * chi
    M[2, 2], M[3, 3] = dt.I_kl, dt.I_kr
    M[4, 4] = dt.I_s + dt.I_z + dt.I_g + I_m
    M[4, 0], M[4, 1] = M[0, 4], M[1, 4]
    K = np.zeros((5, 5))
    K[np.ix_([0, 1], [0, 1])] += dt.k1 * np.array([[1, -1], [-1, 1]])
    for j, k in ((2, dt.k2), (3, dt.k3)):
        b = np.zeros(5)
        b[j], b[1], b[4] = 1.0, -chi, -1.0
        K += k * np.outer(b, b)
    K[4, 4] += k_pitch
    return M, K


def test_the_bogie_pitch_mode_is_in_exudyns_eigenvalues():
    """Exudyn's undamped eigenfrequencies (ComputeODE2Eigenvalues, settings_for) of the drive on a bogie
    on a pitch spring equal those of the hand-built matrices; the pitch mode is among them, and without
    the mount it is not."""
    I_m, k_pitch = 800.0, 4.0e6
    SC, mbs = _system()
    node = _pitch_body(mbs, I_m, k_pitch)
    d = add_drive(mbs, P, motor="ode1", mount=(node, 0))  # only mechanical ODE2 coordinates
    mbs.Assemble()
    freqs, _ = mbs.ComputeODE2Eigenvalues(settings_for(d), convert2Frequencies=True)
    M, K = _hand_matrices(P.drivetrain, I_m, k_pitch)
    ref = np.sort(np.sqrt(np.clip(np.linalg.eigvals(np.linalg.solve(M, K)).real, 0.0, None)) / (2 * math.pi))
    got = np.sort(np.asarray(freqs))
    assert got.size == 5 and got[0] == pytest.approx(0.0, abs=1e-3)
    assert np.allclose(got[1:], ref[1:], rtol=1e-8)
    pitch_alone = math.sqrt(k_pitch / (I_m + P.drivetrain.I_s + P.drivetrain.I_z + P.drivetrain.I_g)) / (2 * math.pi)
    SC0, mbs0 = _system()
    d0 = add_drive(mbs0, P, motor="ode1")
    mbs0.Assemble()
    f0 = np.sort(np.asarray(mbs0.ComputeODE2Eigenvalues(settings_for(d0), convert2Frequencies=True)[0]))
    assert f0.size == 4  # without the mount: no pitch mode
    assert min(abs(f - pitch_alone) for f in got) < 0.5 * pitch_alone  # a low mode near the bogie's own


def test_a_mount_is_refused_by_name():
    SC, mbs = _system()
    with pytest.raises(ValueError, match="mount = 99: not a node of this system"):
        add_drive(mbs, P, mount=(99, 0))
    bare = mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
    with pytest.raises(ValueError, match="carries no object, so it is not a body of this system"):
        add_drive(mbs, P, mount=(bare, 0))
    body = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6))
    mbs.AddObject(ObjectRigidBody(nodeNumber=body, mass=1e4, inertia=[1e3, 1e3, 1e3, 0, 0, 0]))
    with pytest.raises(ValueError, match="coordinate 3 turns about x, but the wheelset axis is z"):
        add_drive(mbs, P, mount=(body, 3))
    with pytest.raises(ValueError, match="coordinate 0 of a RigidBodyRxyz node is not a rotation-angle"):
        add_drive(mbs, P, mount=(body, 0))
    assert mbs.systemData.NumberOfObjects() == 1  # nothing added by the refused calls
    d = add_drive(mbs, P, mount=(body, 5))  # the pitch about z: accepted
    assert (int(d.mount[0]), d.mount[1]) == (int(body), 5)
