"""``models.exudyn_drive.system_modes.linearize`` on a user's Bo'Bo' with bogies on rods, against the
hand-built block matrices of ``models.bogie_reference`` (docs/vehicle.md, "A user's vehicle of several
bodies, linearized")."""
import math
from pathlib import Path

import numpy as np
import pytest

import exudyn as exu
import exudyn.solver  # noqa: F401
from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, NodePointGround, NodeRigidBodyRxyz,
                                  ObjectConnectorCoordinate, ObjectConnectorCoordinateSpringDamper,
                                  ObjectConnectorCoordinateSpringDamperExt, ObjectMass1D,
                                  ObjectRigidBody)

from models import load_config
from models.bogie_reference import bogie_block_matrices, electromechanical_matrix, frequencies
from models.exudyn_drive import add_drive, add_vehicle_mass
from models.exudyn_drive.system_modes import linearize
from models.initial import initial_state

ROOT = Path(__file__).resolve().parents[1]

V = 10.0
RES_B, RES_C = 150.0, 8.0  # N s/m, N s²/m²: F_res'(V) = b + 2·c·V
M_BODY, M_BOGIES, K_RODS, C_RODS = 60e3, (12e3, 13e3), (4e6, 5e6), (2e4, 3e4)
BOGIE_OF = (0, 0, 1, 1)
#: four differing drives: stiffer, softer axle, a heavier rotor, another rotor resistance and axle damping
DIFFER = ([], ["drivetrain.k2=5e7", "drivetrain.k3=5e7"], ["drivetrain.I_s=2.5", "drivetrain.k1=3.5e6"],
          ["drivetrain.c2=80", "motor.Rr=0.17", "wheelset.Q=38e3"])


def axles(extra=()):
    return [load_config(ROOT / "runs" / "base.toml", [f"track.V={V}", *extra, *o]) for o in DIFFER]


def user_bobo(params, body="1d", bogies="1d", gear="reduced", motor="charges", constrain=False, rods="plain"):
    """The user's Bo'Bo': a car body (a Node1D mass or a 3D rigid body, free or with its other five
    coordinates held by constraints), two bogie frames on traction rods, four drives on their bogies.
    ``rods="ext"``: each rod an ``…SpringDamperExt`` of stiffness k/4 on 2·x_j − 2·x_c (the same rod)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddNode(NodePointGround(name="ground"))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def part(name, m, kind):
        if kind == "resisted":  # the package's vehicle mass with a Davis resistance, as the user's body
            return add_vehicle_mass(mbs, params[0].replace(vehicle={"mass": m, "resistance_a": 3e3,
                                                                    "resistance_b": RES_B, "resistance_c": RES_C}),
                                    name=name)[0], 0
        if kind == "1d":
            n = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialVelocities=[V],
                                   name=name))
            mbs.AddObject(ObjectMass1D(nodeNumber=n, mass=m, name=name))
            return n, 0
        n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6, initialVelocities=[V] + [0.0] * 5,
                                          name=name))
        J = m * np.array([2.0, 8.0, 8.0]) ** 2 / 12  # a box-like spread of inertia, principal axes
        mbs.AddObject(ObjectRigidBody(nodeNumber=n, mass=m, inertia=[*J, 0.0, 0.0, 0.0], name=name))
        if constrain:
            for j in range(1, 6):
                mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[
                    m_ground, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=j))]))
        return n, 0

    body_node = part("body", M_BODY, body)
    m_body = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=body_node[0], coordinate=0))
    frames = []
    for j, (m, k, c) in enumerate(zip(M_BOGIES, K_RODS, C_RODS)):
        node = part(f"bogie{j + 1}", m, bogies)
        frames.append(node)
        markers = [m_body, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node[0], coordinate=0))]
        if rods == "ext":
            mbs.AddObject(ObjectConnectorCoordinateSpringDamperExt(markerNumbers=markers, stiffness=k / 4,
                                                                   damping=c / 4, factor0=2.0, factor1=2.0))
        else:
            mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=markers, stiffness=k, damping=c,
                                                                name=f"rod{j + 1}"))
    drives = []
    for i, (p, b) in enumerate(zip(params, BOGIE_OF)):
        node, coord = frames[b]
        spec = node if bogies == "1d" else (node, coord)
        drives.append(add_drive(mbs, p, gear=gear, motor=motor, vehicle_node=spec, name=f"axle{i + 1}",
                                sensors=False))
    mbs.Assemble()
    return SC, mbs, drives


ORDER = [f"axle{k + 1}.{q}" for k in range(4) for q in ("rotor", "pinion", "wheel_l", "wheel_r")] + \
    ["bogie1", "bogie2", "body"]


def _order(lin):
    """The linearization's coordinates in the reference's order (x of a rigid body is its coordinate 0)."""
    names = [n[:-3] if n.endswith("[0]") else n for n in lin.coordinates]
    return [names.index(n) for n in ORDER]


def reference(params, include_creep, c_body=0.0):
    omegas = [(initial_state(p)[6], initial_state(p)[7]) for p in params]
    M, K, D = bogie_block_matrices(params, BOGIE_OF, M_BODY, M_BOGIES, K_RODS, C_RODS, include_creep=include_creep,
                                   state=(omegas, [V, V]), c_body=c_body)
    return M, K, D, electromechanical_matrix(M, K, D, params, [initial_state(p)[4] for p in params])


def _nonzero(f):
    """(frequency, growth) rows of the eigenvalues away from zero (a double zero splits by round-off)."""
    return f[np.hypot(2 * math.pi * f[:, 0], f[:, 1]) > 1e-2]


def _of(modes):
    return _nonzero(np.array([(m.frequency_Hz, m.growth_rate) for m in modes]))


def _assert_same(lin, ref, params):
    M, K, D, A = ref
    f_mech, f_ref = _of(lin.mechanical_modes), _nonzero(frequencies((M, K, D)))
    f_all, f_all_ref = _of(lin.modes), _nonzero(frequencies(A))
    assert f_mech.shape == f_ref.shape and f_all.shape == f_all_ref.shape
    assert np.max(np.abs(f_mech[:, 0] - f_ref[:, 0])) < 1e-6      # Hz
    assert np.max(np.abs(f_all[:, 0] - f_all_ref[:, 0])) < 1e-6
    assert np.max(np.abs(f_mech[:, 1] - f_ref[:, 1])) < 1e-4      # 1/s: Exudyn differentiates the contact
    assert np.max(np.abs(f_all[:, 1] - f_all_ref[:, 1])) < 1e-4   # numerically (measured ≤ 1e-5)
    return f_mech, f_all


@pytest.mark.parametrize("include_creep", [False, True])
def test_a_users_bobo_with_bogies_on_rods_equals_the_hand_built_blocks(include_creep):
    params = axles()
    SC, mbs, drives = user_bobo(params)
    lin = linearize(mbs, drives, include_creep=include_creep)
    ref = reference(params, include_creep)
    o = _order(lin)
    assert len(o) == lin.M.shape[0] == 19 and lin.free == []
    for a, b in zip(lin.ordered([lin.coordinates[i] for i in o]), ref[:3]):
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b))
    with pytest.raises(ValueError, match="'bogie9' not among the coordinates"):
        lin.ordered(["bogie1", "bogie9"])
    _assert_same(lin, ref, params)
    # the rods' modes are there (the package's own vehicle clamps the bogies): anti-phase √(k/m)-like
    f_rods = [m.frequency_Hz for m in lin.mechanical_modes if "bogie" in m.label and m.frequency_Hz > 0.1]
    assert len(f_rods) == 2 and 2.5 < f_rods[0] < f_rods[1] < 4.0
    labels = [m.label for m in lin.modes]
    for k in range(1, 5):  # each drive's electrical mode and its electromechanical one, by name
        assert sum(x == f"axle{k} electrical" for x in labels) == 1
        assert sum(x == f"axle{k} electromechanical" for x in labels) == 1
    assert sum("axle-antisymmetric" in x for x in labels) == 4


def test_the_users_own_ext_connector_is_differentiated_numerically():
    """Rods as ``…SpringDamperExt`` with factors 2 in the constraint gear form (for which settings_for sets
    nothing): Exudyn's analytic Jacobian would see k/4; linearize gives the rods' k."""
    params = axles()
    SC, mbs, drives = user_bobo(params, gear="constraint", rods="ext")
    lin = linearize(mbs, drives)
    o = _order(lin)[-3:]  # the bogies and the body (the gear's own node sits in the drives' coordinates)
    ref = reference(params, True)
    assert np.max(np.abs(lin.K[np.ix_(o, o)] - ref[1][-3:, -3:])) <= 1e-6 * max(K_RODS)
    _assert_same(lin, ref, params)
    M, K, D = mbs.ComputeLinearizedSystem()  # Exudyn's default settings: the rods' factors ignored
    i = mbs.GetNodeODE2Index(mbs.GetNodeNumber("bogie1"))
    assert abs(K[i, i] - K_RODS[0] / 4) < 1e-6 * K_RODS[0]


@pytest.mark.parametrize("body, bogies, constrain, gear, motor", [
    ("3d", "1d", False, "reduced", "charges"), ("3d", "3d", True, "reduced", "charges"),
    ("1d", "1d", False, "constraint", "charges"), ("1d", "1d", False, "reduced", "ode1"),
    ("resisted", "1d", False, "reduced", "charges")])
def test_rigid_bodies_constraints_and_forms_give_the_same_modes(body, bogies, constrain, gear, motor):
    params = axles()
    SC, mbs, drives = user_bobo(params, body=body, bogies=bogies, gear=gear, motor=motor, constrain=constrain)
    lin = linearize(mbs, drives)
    _assert_same(lin, reference(params, True, RES_B + 2 * RES_C * V if body == "resisted" else 0.0), params)
    if body == "3d" and not constrain:
        assert lin.free == [f"body[{j}]" for j in range(1, 6)]


def test_the_electrical_modes_are_not_exudyns_snapshot():
    """The synchronous-frame motor's modes differ from what Exudyn's linearization of the stator-frame
    motor gives (that is why linearize replaces the motor's rows): the hand-built 56.8 Hz electrical and
    22.7 Hz electromechanical modes, not a 54–55 Hz one at about −80 1/s."""
    params = axles()
    SC, mbs, drives = user_bobo(params)
    from models.exudyn_drive import settings_for
    M, K, D = mbs.ComputeLinearizedSystem(settings_for(drives))
    f_exu = frequencies((M, K, D))
    lin = linearize(mbs, drives)
    f_lin = np.array([(m.frequency_Hz, m.growth_rate) for m in lin.modes if m.label == "axle1 electrical"])[0]
    f_ref = _nonzero(frequencies(reference(params, True)[3]))
    assert np.min(np.abs(f_ref[:, 0] - f_lin[0])) < 1e-6 and 56 < f_lin[0] < 58 and f_lin[1] < -140
    band = f_exu[(f_exu[:, 0] > 40) & (f_exu[:, 0] < 70)]
    assert band.size and np.all(band[:, 1] > -120)  # Exudyn's snapshot: less damped, another frequency
    assert not np.any((f_exu[:, 0] > 20) & (f_exu[:, 0] < 25))


def test_at_current_restores_the_state_and_takes_the_current_speed():
    params = axles()
    SC, mbs, drives = user_bobo(params)
    sd = mbs.systemData
    q_t = sd.GetODE2Coordinates_t()
    q_t[mbs.GetNodeODE2Index(drives[0].nodes["rotor"])] *= 1.01
    sd.SetODE2Coordinates_t(q_t, configuration=exu.ConfigurationType.Current)
    before = (sd.GetSystemState(exu.ConfigurationType.Current), sd.GetSystemState(exu.ConfigurationType.Initial))
    a = linearize(mbs, drives, at="current")
    after = (sd.GetSystemState(exu.ConfigurationType.Current), sd.GetSystemState(exu.ConfigurationType.Initial))
    for x, y in zip(before, after):
        assert all(np.array_equal(u, v) for u, v in zip(x, y))
    b = linearize(mbs, drives, at="initial")
    ea = [m.eigenvalue for m in a.modes if m.label == "axle1 electrical"][0]
    eb = [m.eigenvalue for m in b.modes if m.label == "axle1 electrical"][0]
    assert abs(ea - eb) > 1e-3  # another rotor speed, another slip: another electrical mode


def test_foc_drives_are_refused_for_the_electrical_part_and_give_mechanical_modes():
    params = axles(["supply.kind=\"foc\""])
    SC, mbs, drives = user_bobo(params)
    with pytest.raises(ValueError, match="axle1.*FOC.*electrical=False"):
        linearize(mbs, drives)
    lin = linearize(mbs, drives, electrical=False)
    assert lin.electrical_drives == [] and lin.A.shape[0] == 2 * 19
    f_ref = _nonzero(frequencies(reference(params, True)[:3]))
    assert np.max(np.abs(_of(lin.modes)[:, 0] - f_ref[:, 0])) < 1e-6


def test_bad_input_is_refused_by_name():
    params = axles()
    SC, mbs, drives = user_bobo(params)
    with pytest.raises(ValueError, match="at='now'.*initial, current"):
        linearize(mbs, drives, at="now")
    with pytest.raises(ValueError, match="drives holds a str"):
        linearize(mbs, ["axle1"])
    with pytest.raises(ValueError, match="drives=\\[\\]"):
        linearize(mbs, [])
    with pytest.raises(ValueError, match="also holds the drives axle3, axle4, not given"):
        linearize(mbs, drives[:2])
    mbs3 = exu.SystemContainer().AddSystem()
    with pytest.raises(ValueError, match="'axle1' is not a drive of this system"):
        linearize(mbs3, drives)


def test_the_example_builds_links_and_writes_the_modes(tmp_path, capsys):
    import importlib.util
    spec = importlib.util.spec_from_file_location("example_bobo_rods", ROOT / "runs" / "example_bobo_rods.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    lin = example.main(["--body", "3d", "--out", str(tmp_path)])
    text = capsys.readouterr().out
    assert lin.free == [f"body[{j}]" for j in range(1, 6)]
    rows = (tmp_path / "modes.csv").read_text().splitlines()
    assert rows[0].startswith("label,frequency_Hz") and any("axle1 electrical" in r for r in rows)
    said = text.splitlines()
    assert said[0] == f"output folder: {tmp_path}"  # said first, before the work
    for line in said[1:3]:  # the example's own comparison with the hand-built matrices
        dev_hz = float(line.split("matrices ")[1].split(" Hz")[0])
        assert dev_hz < 1e-6
