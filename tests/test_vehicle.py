"""Issue 12: several drives in one Exudyn system, attached to the user's bodies, and the vehicle builder;
each checked against something independent (the hand-built multi-drive reference, the vehicle's momentum
balance, the hand-built block matrices, a moment balance, the 1D twin of a 3D model)."""
import importlib.util
import tomllib
from pathlib import Path

import numpy as np
import pytest

import exudyn as exu
from exudyn.itemInterface import (MarkerNodeCoordinate, MarkerNodePosition, Node1D, NodePoint, NodePointGround,
                                  NodeRigidBodyEP, NodeRigidBodyRxyz, ObjectMass1D)

from models import load_config, loads_config
from models.exudyn_drive import add_drive, add_vehicle_mass, settings_for, timeseries_from_sensors
from models.initial import initial_state
from models.parameters import ConfigError
from models.vehicle import (VehicleParameters, add_vehicle, linearized_vehicle, parse_arrangement, simulate_vehicle,
                            vehicle_from_dict)
from models.vehicle_reference import block_matrices

ROOT = Path(__file__).resolve().parents[1]

BOBO = """
[locomotive]
arrangement = "Bo'Bo'"
car_body_mass = 56e3
bogie_mass = 15e3
resistance_a = 3000.0
resistance_b = 60.0
resistance_c = 6.0
load_transfer = {transfer}
wheel_loads = "from-mass"
cg_height = 1.8
{trailing}
[track]
V = 5.0
adhesion = "{law}"
relaxation_length = {L}
[initial]
state = "rolling"
[simulation]
t_end = {t_end}
[[axle]]
index = 3
track.adhesion = "{wet}"
[[axle]]
index = 2
drivetrain.k2 = 3.0e7
wheelset.r = 0.455
"""


#: a 300 t train behind the coupler (Davis resistance of a freight train, docs/vehicle.md)
TRAIN = "[trailing]\nmass = 300e3\nresistance_a = 4000.0\nresistance_b = 90.0\nresistance_c = 8.0"


def bobo(transfer="true", law="polach-dry", wet="polach-wet", L=0.005, t_end=0.2, extra=(), trailing=""):
    return vehicle_from_dict(tomllib.loads(BOBO.format(transfer=transfer, law=law, wet=wet, L=L, t_end=t_end,
                                                       trailing=trailing)), list(extra))


def system():
    SC = exu.SystemContainer()
    return SC, SC.AddSystem()


def _max_rel(a, b, cols):
    keep = [j for j, c in enumerate(cols) if not c.endswith("T_ref")]
    a, b = a[:, keep], b[:, keep]
    return float(np.max(np.abs(a - b) / (np.max(np.abs(b), axis=0) + 1e-300)))


def test_an_axle_may_give_its_speed_as_V_over_a_base_given_as_s0():
    """The one layering rule of the speed (parameters.layered) holds for an [[axle]] table as for --set: an
    axle's V replaces the base's s0 instead of being refused as "given together"; the vehicle's one initial
    speed is then checked on its own, with its own message."""
    base = tomllib.loads(BOBO.format(transfer="false", law="dry", wet="wet", L=0.0, t_end=0.1, trailing=""))
    del base["track"]["V"]
    base["track"]["s0"] = 0.1
    base["axle"] = []
    V0 = vehicle_from_dict(base).axles[0].V
    base["axle"] = [{"index": 4, "track": {"V": V0}}]
    v = vehicle_from_dict(base)
    assert v.axles[0].track.s0 == 0.1 and v.axles[0].track.V is None
    assert v.axles[3].track.V == V0 and v.axles[3].track.s0 is None
    base["axle"] = [{"index": 4, "track": {"V": V0 + 1.0}}]
    with pytest.raises(ConfigError, match="different vehicle speeds"):
        vehicle_from_dict(base)


# -- 1. names ---------------------------------------------------------------------------------------
def test_two_drives_get_their_own_prefixed_names_and_share_one_rail_ground():
    p = loads_config("")
    SC, mbs = system()
    a = add_drive(mbs, p)
    b = add_drive(mbs, p, name="rear")
    node = add_vehicle_mass(mbs, p.replace(vehicle={"mass": 1e4}))[0]
    add_vehicle_mass(mbs, p.replace(vehicle={"mass": 1e4}), name="second")
    assert (a.name, b.name) == ("axle1", "rear")
    assert "axle1.rotor" in a.item_names and "rear.phi_motor" in b.item_names and "rear.contact" in b.item_names
    assert all(n.startswith("axle1.") for n in a.item_names) and not set(a.item_names) & set(b.item_names)
    grounds = [i for i in range(mbs.systemData.NumberOfNodes()) if mbs.GetNode(i)["nodeType"] == "PointGround"]
    assert len(grounds) == 1 and mbs.GetNode(grounds[0])["name"] == "rail"
    assert node is not None
    mbs.Assemble()  # no name clash anywhere


def test_a_duplicate_or_colliding_name_is_refused_before_assembly():
    p = loads_config("")
    SC, mbs = system()
    add_drive(mbs, p, name="axle1")
    with pytest.raises(ValueError, match=r"'axle1'.*already in this system"):
        add_drive(mbs, p, name="axle1")
    mbs.AddNode(Node1D(referenceCoordinates=[0.0], name="front.rotor"))
    with pytest.raises(ValueError, match=r"already has items named front.rotor"):
        add_drive(mbs, p, name="front")
    with pytest.raises(ValueError, match="without '.'"):
        add_drive(mbs, p, name="a.b")
    with pytest.raises(ValueError, match="already has items named vehicle"):
        mbs.AddNode(Node1D(referenceCoordinates=[0.0], name="vehicle"))
        add_vehicle_mass(mbs, p.replace(vehicle={"mass": 1e4}))
    mbs.AddNode(Node1D(referenceCoordinates=[0.0], name="rail"))
    with pytest.raises(ValueError, match="rail ground must be a NodePointGround"):
        add_vehicle_mass(mbs, p.replace(vehicle={"mass": 1e4}), name="car")


# -- 2. attaching: node types ------------------------------------------------------------------------
@pytest.mark.parametrize("make, spec, match", [
    (lambda m: m.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6)), lambda n: n, "say which one"),
    (lambda m: m.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6)), lambda n: (n, 3),
     "not a translation coordinate"),
    (lambda m: m.AddNode(NodeRigidBodyEP(referenceCoordinates=[0.0] * 3 + [1.0, 0, 0, 0])), lambda n: (n, 7),
     "not a translation coordinate"),
    (lambda m: m.AddNode(NodePointGround()), lambda n: n, "PointGround node"),
    (lambda m: m.AddNode(NodePoint(referenceCoordinates=[0.0] * 3)), lambda n: (n, 1.0), "int index"),
    (lambda m: m.AddNode(NodePoint(referenceCoordinates=[0.0] * 3)), lambda n: "vehicle", "allowed"),
    (lambda m: m.AddNode(NodePoint(referenceCoordinates=[0.0] * 3)),
     lambda n: exu.MarkerIndex(0), "Position marker"),
])
def test_a_wrong_vehicle_node_is_refused_with_what_is_allowed(make, spec, match):
    SC, mbs = system()
    node = make(mbs)
    mbs.AddMarker(MarkerNodePosition(nodeNumber=node)) if "Point" in mbs.GetNode(node)["nodeType"] else None
    with pytest.raises(ValueError, match=match):
        add_drive(mbs, loads_config(""), vehicle_node=spec(node))


def test_wheel_nodes_need_rotation_coordinates():
    SC, mbs = system()
    body = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6))
    body2 = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6))
    with pytest.raises(ValueError, match="not a rotation-angle coordinate"):
        add_drive(mbs, loads_config(""), wheel_nodes=(body, body2, 0))
    with pytest.raises(ValueError, match="same coordinate"):
        add_drive(mbs, loads_config(""), wheel_nodes=(body, body, 5))
    ep = mbs.AddNode(NodeRigidBodyEP(referenceCoordinates=[0.0] * 3 + [1.0, 0, 0, 0]))
    with pytest.raises(ValueError, match="none"):
        add_drive(mbs, loads_config(""), wheel_nodes=(ep, body, 5))


def test_vehicle_speed_from_a_rigid_body_coordinate_and_a_marker_equals_the_node1d_run():
    """The same vehicle as a Node1D, as (rigid-body node, 0) and as a coordinate marker: same numbers."""
    p = loads_config("", ["simulation.t_end=0.05", "track.V=6.0", 'track.adhesion="polach-dry"',
                          'initial.state="rolling"'])
    mass = 30e3
    runs = []
    for kind in ("1d", "rigid", "marker", "lie"):
        SC, mbs = system()
        if kind == "1d":
            node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[6.0]))
            mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=mass))
            spec = node
        else:
            from exudyn.itemInterface import ObjectRigidBody
            from exudyn.itemInterface import NodeRigidBodyRotVecLG
            make = NodeRigidBodyRotVecLG if kind == "lie" else NodeRigidBodyRxyz  # Lie group: explicit RK44 takes it
            node = mbs.AddNode(make(referenceCoordinates=[0.0] * 6, initialVelocities=[6.0, 0, 0, 0, 0, 0]))
            mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=mass, inertia=[1e4, 1e4, 1e4, 0, 0, 0]))
            spec = (node, 0) if kind == "rigid" else mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        d = add_drive(mbs, p, vehicle_node=spec)
        mbs.Assemble()
        ss = settings_for(d)
        ss.timeIntegration.endTime = 0.05
        ss.timeIntegration.numberOfSteps = 500
        ss.timeIntegration.verboseMode = 0
        ss.solution.file.write = False
        ss.timeIntegration.explicit.computeEndOfStepAccelerations = False
        ss.solution.sensors.writePeriod = 5e-4
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
        runs.append(timeseries_from_sensors(mbs, d)[0])
        if kind != "1d":
            assert d.creep_function == "symbolic" and "contact_l" in d.objects  # 8+ coordinates: split, still symbolic
    for ts in runs[1:]:
        for col in ("V", "x_vehicle", "twist", "T_creep_l", "omega_motor"):
            assert np.allclose(ts[col], runs[0][col], rtol=1e-9, atol=1e-12 * np.max(np.abs(runs[0][col]))), col
    assert runs[0]["V"][-1] != runs[0]["V"][0]  # the creep moved the vehicle


def test_the_users_rigid_body_wheelset_equals_its_1d_twin():
    """runs/example_rigid_body.py: a 3D car body and two rigid-body wheels on revolute joints (implicit)
    against the same vehicle from 1D items (the drive's own wheels and a Node1D mass)."""
    spec = importlib.util.spec_from_file_location("example_rigid_body", ROOT / "runs" / "example_rigid_body.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    p = loads_config("", ["simulation.t_end=0.05", 'initial.currents="steady-state"', 'track.adhesion="polach-dry"',
                          "track.creep_regularization=0.002"])
    a, b = ex.run(p, rigid=True), ex.run(p, rigid=False)
    for col in ("V", "x_vehicle", "twist", "omega_wheel_l", "omega_wheel_r", "T_creep_l", "omega_motor"):
        assert np.max(np.abs(a[col] - b[col])) <= 1e-8 * np.max(np.abs(b[col])), col
    assert a["V"][-1] != a["V"][0]


def test_a_normal_force_function_is_applied_each_step():
    """N(t) as a function: a drive whose load halves agrees with one built with the halved load."""
    p = loads_config("", ["simulation.t_end=0.02", 'track.adhesion="polach-dry"', "track.V=6.0"])
    N0 = p.wheel_normal_force("l")
    out = []
    for nf in (lambda mbs, t: (0.5 * N0, 0.5 * N0), 0.5 * N0):
        SC, mbs = system()
        d = add_drive(mbs, p, normal_force=nf)
        mbs.Assemble()
        ss = settings_for(d)
        ss.timeIntegration.endTime = 0.02
        ss.timeIntegration.numberOfSteps = 200
        ss.timeIntegration.verboseMode = 0
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 5e-4
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
        out.append(timeseries_from_sensors(mbs, d)[0])
    # the pre-step function sets N at the start of every step, the first included: both runs are the same
    assert np.allclose(out[0]["omega_wheel_l"], out[1]["omega_wheel_l"], rtol=1e-12)
    with pytest.raises(ValueError, match="normal_force"):
        add_drive(system()[1], p, normal_force=-1.0)


# -- 4./5. the vehicle against the reference --------------------------------------------------------
@pytest.mark.parametrize("transfer, law, wet, L, trailing", [("true", "polach-dry", "polach-wet", 0.005, ""),
                                                             ("true", "dry", "wet", 0.0, TRAIN),
                                                             ("false", "polach-dry", "polach-wet", 0.0, TRAIN)])
def test_bobo_exudyn_equals_the_hand_built_multi_drive_reference(transfer, law, wet, L, trailing):
    """Exudyn against the hand-built reference, solo and with a trailing train (its mass on the vehicle node,
    its resistance on the train, its drawbar pull in the load transfer of both models)."""
    v = bobo(transfer, law, wet, L, trailing=trailing)
    r, e = simulate_vehicle(v, "reference"), simulate_vehicle(v, "exudyn-rk4")
    cols_r, ref, E_r = r.timeseries.columns, r.timeseries.data, r.E_el_drives
    assert cols_r == e.timeseries.columns
    assert _max_rel(e.timeseries.data, ref, cols_r) < 1e-6
    assert np.allclose(e.E_el_drives, E_r, rtol=1e-6) and np.isclose(e.E_el, sum(E_r), rtol=1e-6)
    idx = {c: j for j, c in enumerate(cols_r)}
    # the wet axle differs from the others, and the load transfer moved load from the front
    assert abs(ref[-1, idx["axle3.slip_l"]] - ref[-1, idx["axle1.slip_l"]]) > 1e-4
    if transfer == "true":
        assert ref[-1, idx["axle1.N_l"]] < ref[-1, idx["axle2.N_l"]]
        N_total = sum(ref[:, idx[f"axle{k}.N_{s}"]] for k in range(1, 5) for s in "lr")
        assert np.allclose(N_total, N_total[0], rtol=1e-12)  # the load moves, the weight stays


def test_the_vehicle_momentum_balance_holds():
    """m·ΔV = ∫ (Σ creep forces − F_res) dt, from the time series' own columns."""
    v = bobo("true", "polach-dry", "polach-wet", 0.005, t_end=0.3)
    ts = simulate_vehicle(v, "exudyn-rk4").timeseries
    t, V = ts.t, ts["V"]
    F = sum(ts[f"axle{k + 1}.T_creep_{s}"] / p.wheel_radius(s) for k, p in enumerate(v.axles) for s in "lr")
    from models.contact import running_resistance
    F = F - np.array([running_resistance(x, v.resistance_a, v.resistance_b, v.resistance_c, 0.1) for x in V])
    impulse = float(np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(t)))
    assert V[-1] - V[0] > 0.01
    assert abs(v.mass * (V[-1] - V[0]) - impulse) < 2e-3 * abs(impulse)


def test_load_transfer_obeys_the_whole_vehicles_moment_balance():
    """Σ ΔQ = 0 and Σ ΔQ_i·x_i = −(Z·h_c + m_c·a·h_cg + Σ_b m_b'·a·r̄): the rail loads balance the drawbar pull at
    the coupler and every inertia force at its own height, for any force split, with and without a train
    (tests/test_locomotive.py solves the free bodies one by one)."""
    for arr, base in (("Bo'Bo'", 2.8), ("Co'Co'", 4.0), ([2, 3, 2], 2.6)):
        for m_t, R_t in ((0.0, 0.0), (800e3, 25e3)):
            data = {"locomotive": {"arrangement": arr, "bogie_wheelbase": base, "pivot_distance": 11.0,
                                   "coupler_height": 1.06, "cg_height": 1.7, "pivot_height": 0.6,
                                   "wheel_loads": "from-mass"}}
            if m_t:
                data["trailing"] = {"mass": m_t, "resistance_a": R_t, "resistance_b": 0.0, "resistance_c": 0.0}
            v = vehicle_from_dict(data)
            forces = np.linspace(40e3, 90e3, v.n_axles)
            R_l = 3e3
            dQ = v.axle_load_changes(forces, R_l, R_t)
            nb = len(v.bogies)
            X = np.linspace(5.5, -5.5, nb) if nb > 1 else [0.0]
            x = np.concatenate([X[b] + (np.linspace(0.5 * base, -0.5 * base, n) if n > 1 else [0.0])
                                for b, n in enumerate(v.bogies)])
            a = (forces.sum() - R_l - R_t) / (v.locomotive_mass + m_t)
            running = sum(v.bogie_mass + n * 1500.0 for n in v.bogies) * a * 0.46  # frames + wheelsets at r
            assert abs(dQ.sum()) < 1e-9 * forces.sum()
            assert np.isclose(np.dot(dQ, x), -((R_t + m_t * a) * 1.06 + v.car_body_mass * a * 1.7 + running),
                              rtol=1e-12)
            assert dQ[0] < 0 < dQ[-1]  # the leading axle is unloaded under traction


def test_whole_vehicle_linearization_equals_the_hand_built_blocks():
    v = bobo("false", "polach-dry", "polach-wet", 0.0, extra=["track.V=6.0"])
    omegas = [(initial_state(p)[6], initial_state(p)[7]) for p in v.axles]
    for gear in ("reduced", "constraint"):
        SC, mbs = system()
        items = add_vehicle(mbs, v, gear=gear)
        mbs.Assemble()
        for include in (False, True):
            M, K, D = linearized_vehicle(mbs, items, include_creep=include)
            Mh, Kh, Dh = block_matrices(v, include_creep=include, state=(omegas, v.V0))
            assert M.shape == (17, 17)
            for a, b in ((M, Mh), (K, Kh), (D, Dh)):
                assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b))
            if include:  # the vehicle coupling is there, and it is what the blocks say
                assert abs(D[2, -1]) > 0 and np.isclose(D[2, -1], Dh[2, -1], rtol=1e-4)


def test_whole_vehicle_linearization_refuses_a_system_with_bodies_it_would_clamp():
    """A user's bogie (a mass on a spring to the vehicle node) is not in the reduction: refused, not held at rest."""
    from exudyn.itemInterface import MarkerNodeCoordinate, Node1D, ObjectConnectorCoordinateSpringDamper, ObjectMass1D
    v = bobo("false", "polach-dry", "polach-dry", 0.0, extra=["track.V=6.0"])
    SC, mbs = system()
    items = add_vehicle(mbs, v)
    bogie = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[v.V0]))
    mbs.AddObject(ObjectMass1D(nodeNumber=bogie, mass=3000.0))
    m_bogie = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=bogie, coordinate=0))
    m_body = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=items.node, coordinate=0))
    mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_body, m_bogie], stiffness=5e6, damping=1e4))
    mbs.Assemble()
    with pytest.raises(ConfigError, match=r"1 mechanical coordinate\(s\) beyond the drives.*linearize\(mbs, drives\)"):
        linearized_vehicle(mbs, items)


# -- bad input ---------------------------------------------------------------------------------------
def test_a_vehicle_mixing_saturated_and_linear_motors_is_refused():
    sat = load_config("runs/saturation.toml")
    curve = {"saturation": "curve", "i_m_curve": list(sat.motor.i_m_curve), "psi_m_curve": list(sat.motor.psi_m_curve)}
    table = {"locomotive": {"arrangement": "Bo'Bo'"}, "axle": [{"index": 2, "motor": curve}]}
    with pytest.raises(ConfigError, match="motor.saturation differ"):
        vehicle_from_dict(table)
    table = {"locomotive": {"arrangement": "Bo'Bo'"}, "motor": curve}  # the same curve on every axle is allowed
    assert {p.motor.saturation for p in vehicle_from_dict(table).axles} == {"curve"}


@pytest.mark.parametrize("arrangement, match", [("Ao'Ao'", "unknown"), ([], "zero axles"), ([2, 0], "zero axles"),
                                                ("", "unknown"), (3, "allowed")])
def test_a_bad_arrangement_is_refused(arrangement, match):
    with pytest.raises(ConfigError, match=match):
        vehicle_from_dict({"locomotive": {"arrangement": arrangement}})


def test_bad_vehicle_configs_are_refused():
    with pytest.raises(ConfigError, match="index = 5"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'"}, "axle": [{"index": 5}]})
    with pytest.raises(ConfigError, match="unknown key locomotive.mass"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'", "mass": 1.0}})
    with pytest.raises(ConfigError, match="axle 2: unknown key track.adhesionn"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'"}, "axle": [{"index": 2, "track": {"adhesionn": 1}}]})
    with pytest.raises(ConfigError, match="different vehicle speeds"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'"}, "axle": [{"index": 2, "track": {"V": 3.0}}]})
    with pytest.raises(ConfigError, match="must be a number > 0"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'", "pivot_distance": 0.0}})
    assert parse_arrangement("Co'Co'") == (3, 3) and parse_arrangement("Bo'Bo'Bo'") == (2, 2, 2)
    with pytest.raises(ConfigError):
        VehicleParameters(bogies=(), axles=())


def test_cli_simulates_the_locomotive_with_both_exudyn_solvers(tmp_path):
    from models.cli import main
    for solver in ("exudyn-rk4", "exudyn-implicit"):
        out = tmp_path / solver
        assert main(["simulate", str(ROOT / "runs" / "locomotive_bobo.toml"), "--solver", solver, "--out", str(out),
                     "--set", "simulation.t_end=0.1", "--quiet"]) == 0
        header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
        assert header[:3] == ["t", "V", "x_vehicle"] and "axle4.twist" in header and "axle1.N_l" in header
    a = np.loadtxt(tmp_path / "exudyn-rk4" / "timeseries.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "exudyn-implicit" / "timeseries.csv", delimiter=",", skiprows=1)
    # the vehicle speed: the two methods (RK4, trapezoidal rule at h = 1e-4) agree closely
    assert np.max(np.abs(a[:, 1] - b[:, 1])) < 1e-2 * np.max(np.abs(a[:, 1])) and a[-1, 1] > 0


def test_a_vehicle_run_writes_the_drives_files_its_config_reloads_and_its_summary_has_each_axle(tmp_path):
    """One simulate path: the vehicle's timeseries.csv reads back as a TimeSeries (each axle's series in
    the drive's columns), config.toml is the resolved vehicle (--set included) and reloads to the same
    VehicleParameters, and summary.json has the drive's figures per axle."""
    import json

    from models import TimeSeries
    from models.cli import main
    from models.vehicle import load_vehicle_config
    config = ROOT / "runs" / "locomotive_bobo.toml"
    extra = ["--set", "simulation.t_end=0.05", "--set", "drivetrain.k2=3.5e7"]
    out = tmp_path / "run"
    assert main(["simulate", str(config), "--solver", "reference", "--out", str(out), "--quiet", *extra]) == 0
    ts = TimeSeries.read_csv(out / "timeseries.csv")
    assert ts.drive_names == ("axle1", "axle2", "axle3", "axle4") and len(ts) == 101
    axle3 = ts.drive("axle3")
    assert np.array_equal(axle3["twist"], ts["axle3.twist"]) and np.array_equal(axle3["V"], ts["V"])
    expected = load_vehicle_config(config, ["simulation.t_end=0.05", "drivetrain.k2=3.5e7",
                                            'simulation.solver="reference"'])
    assert load_vehicle_config(out / "config.toml") == expected
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solver"] == "reference" and summary["axles"] == 4 and summary["steps"] == 500
    assert summary["E_el_kWs"] == pytest.approx(sum(summary[f"axle{k}"]["E_el_kWs"] for k in range(1, 5)))
    assert summary["axle3"]["slip_l_mean"] > summary["axle1"]["slip_l_mean"]  # the wet axle creeps more


def test_a_diverged_vehicle_run_from_the_command_line_keeps_its_files(tmp_path):
    from models import TimeSeries
    from models.cli import main
    import json
    config = tmp_path / "bobo.toml"
    config.write_text(BOBO.format(transfer="false", law="dry", wet="wet", L=0.0, t_end=0.3, trailing=""))
    out = tmp_path / "run"
    assert main(["simulate", str(config), "--solver", "exudyn-implicit", "--out", str(out), "--quiet"]) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged" and "vehicle run diverged" in summary["message"]
    ts = TimeSeries.read_csv(out / "timeseries.csv")
    assert 0 < len(ts) and ts.t[-1] == pytest.approx(summary["t_end_s"])


def test_timeseries_without_sensors_is_a_clear_error():
    SC, mbs = system()
    d = add_drive(mbs, loads_config(""), sensors=False)
    mbs.Assemble()
    with pytest.raises(ValueError, match="sensors=False"):
        timeseries_from_sensors(mbs, d)


def test_linearized_mechanics_of_one_drive_inside_a_larger_system_and_the_motor_in_exudyns_matrices():
    """docs/exudyn.md: linearized_mechanics works inside a larger system (here axle 2 of a Bo'Bo'), and with
    the default charges form the motor's inductance matrix is part of Exudyn's own linearization."""
    from models.drivetrain import matrices
    from models.exudyn_drive import linearized_mechanics
    v = bobo("false", "polach-dry", "polach-wet", 0.0, extra=["track.V=6.0"])
    SC, mbs = system()
    items = add_vehicle(mbs, v)
    mbs.Assemble()
    d = items.drives[1]
    M, K, D = linearized_mechanics(mbs, d, d.params)
    for a, b in zip((M, K, D), matrices(d.params)):
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b))
    M_all = mbs.ComputeLinearizedSystem(settings_for(items))[0]
    i = mbs.GetNodeODE2Index(d.nodes["motor"])
    assert np.allclose(M_all[i:i + 4, i:i + 4], d.params.motor.inductance_matrix(), rtol=1e-12)


def test_the_bogie_example_runs_two_named_drives_at_their_own_frequencies(tmp_path):
    spec = importlib.util.spec_from_file_location("example_bogie", ROOT / "runs" / "example_bogie.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    series = ex.main(["--t-end", "0.3", "--out", str(tmp_path)])
    from models.timeseries import dominant_frequency
    f_front, f_rear = dominant_frequency(series["front"]), dominant_frequency(series["rear"])
    assert abs(f_front - 150) < 8 and abs(f_rear - 80) < 8  # each axle mode: k2 = 6.9e7 and 2e7
    assert np.array_equal(series["front"]["V"], series["rear"]["V"])  # one vehicle
    assert (tmp_path / "bogie.png").stat().st_size > 10_000


def test_a_drive_vehicle_section_beside_the_locomotive_is_refused():
    with pytest.raises(ConfigError, match=r"\[vehicle\].*beside \[locomotive\]"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'"}, "vehicle": {"mass": 1e4}})
    v = vehicle_from_dict({"vehicle": {"arrangement": "Co'Co'", "car_body_mass": 80e3}})  # [vehicle] as the section
    assert v.n_axles == 6 and v.mass == 80e3 + 2 * 15e3 + 6 * 1500.0


def test_bobo_under_foc_from_standstill_exudyn_equals_the_reference():
    """runs/locomotive_bobo.toml: four inverter-fed axles from standstill, axle 3 wet, load transfer."""
    from models.vehicle import load_vehicle_config
    v = load_vehicle_config(ROOT / "runs" / "locomotive_bobo.toml", ["simulation.t_end=0.6"])
    assert all(p.foc for p in v.axles) and v.V0 == 0.0
    r = simulate_vehicle(v, "reference").timeseries
    cols, ref = r.columns, r.data
    assert _max_rel(simulate_vehicle(v, "exudyn-rk4").timeseries.data, ref, cols) < 1e-6
    idx = {c: j for j, c in enumerate(cols)}
    assert ref[-1, idx["V"]] > 0.1
    # the wet axle creeps more: 3.8× the leading dry axle at 0.6 s (with the loads from the 92 t mass, 2.4× the
    # old 40 kN per wheel, the same torque needs 2.4× less adhesion: it was 5× and more with those)
    assert ref[-1, idx["axle3.slip_l"]] > 3 * ref[-1, idx["axle1.slip_l"]] > 0


def test_add_vehicle_checks_every_name_before_adding_anything():
    v = bobo("false")
    SC, mbs = system()
    add_drive(mbs, v.axles[0], name="axle3")
    n_before = mbs.systemData.NumberOfNodes()
    with pytest.raises(ValueError, match="'axle3'"):
        add_vehicle(mbs, v)
    assert mbs.systemData.NumberOfNodes() == n_before


def test_a_vehicle_starting_off_the_drives_initial_speed_is_warned_about():
    from models import DriveWarning
    p = loads_config("")  # V from s0: about 5.8 m/s
    SC, mbs = system()
    node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[1.0]))
    with pytest.warns(DriveWarning, match=r"vehicle_node: initial speed 1 .*track.V"):
        add_drive(mbs, p, vehicle_node=node)
    node2 = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[p.V]))
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriveWarning)
        add_drive(mbs, p, vehicle_node=node2)


def test_a_vehicle_run_that_newton_cannot_pass_stops_with_the_rows_before(tmp_path):
    """exudyn-implicit on the dry law from a direct-on-line start: Newton fails at the jump at zero creep;
    the run stops with a clear message and keeps the rows computed."""
    from models import SimulationDiverged
    v = bobo("false", "dry", "wet", 0.0, t_end=0.3)
    with pytest.raises(SimulationDiverged, match="exudyn-implicit vehicle run diverged.*creep_regularization") as info:
        simulate_vehicle(v, "exudyn-implicit")
    result = info.value.result
    data = result.timeseries.data
    assert result.status == "diverged" and result.timeseries.drive_names == v.axle_names
    assert 0 < len(data) and np.all(np.isfinite(data[:, 1]))


def test_a_vehicle_time_series_is_the_one_format_with_each_drive_in_the_drives_columns(tmp_path):
    """TimeSeries holds a drive's COLUMNS or a vehicle's vehicle_columns, nothing else; a vehicle's drive
    series are the drive's format with the vehicle's t, V and x_vehicle."""
    from models import COLUMNS, TimeSeries
    from models.timeseries import vehicle_columns
    cols = vehicle_columns(["front", "rear"])
    data = np.arange(4.0 * len(cols)).reshape(4, len(cols))
    ts = TimeSeries(data, cols)
    assert ts.drive_names == ("front", "rear") and ts.drive("rear").columns == COLUMNS
    assert np.array_equal(ts.drive("rear")["twist"], ts["rear.twist"]) and np.array_equal(ts.drive("front").t, ts.t)
    ts.write_csv(tmp_path / "ts.csv")
    again = TimeSeries.read_csv(tmp_path / "ts.csv")
    assert again.columns == cols and np.array_equal(again.data, data)
    with pytest.raises(KeyError, match="'middle'.*front, rear"):
        ts.drive("middle")
    with pytest.raises(ValueError, match="not a wheelset-drive time series"):
        TimeSeries(data[:, :-1], cols[:-1])
    (tmp_path / "bad.csv").write_text("t,V,x_vehicle,axle1.twist\n0,0,0,0\n")
    with pytest.raises(ValueError, match="not a wheelset-drive time series"):
        TimeSeries.read_csv(tmp_path / "bad.csv")
