"""The package's vehicle with its bogie frames on traction rods (``locomotive.rod_stiffness``, ``rod_damping``;
``models.vehicle_rods``, docs/vehicle.md "Bogies on traction rods"): the default (rigid) vehicle bit-identical to
the code before the rods, Exudyn against the hand-built reference, the momentum balance, the stiff-rod limit, the
rod mode by hand and the hand-built matrices, bad input."""
import importlib.util
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import exudyn as exu

from models.exudyn_drive import linearize
from models.initial import initial_state
from models.parameters import ConfigError
from models.timeseries import TimeSeries, unit_of, vehicle_columns
from models.vehicle import add_vehicle, linearized_vehicle, load_vehicle_config, simulate_vehicle, vehicle_from_dict
from models.vehicle_reference import block_matrices
from models.vehicle_rods import masses

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"

#: a Bo'Bo' of four differing axles on rods of a few Hz (5 MN/m: √(k/m_b)/2π = 2.65 Hz for m_b = 18 t)
RODS = """
[locomotive]
arrangement = "{arrangement}"
car_body_mass = 56e3
bogie_mass = 15e3
resistance_a = {res_a}
resistance_b = {res_b}
resistance_c = 6.0
load_transfer = {transfer}
wheel_loads = "from-mass"
rod_stiffness = {k}
rod_damping = {c}
[track]
V = 5.0
adhesion = "{law}"
relaxation_length = {L}
[initial]
state = "rolling"
[simulation]
t_end = {t_end}
[[axle]]
index = 2
drivetrain.k2 = 3.0e7
wheelset.r = 0.455
[[axle]]
index = 3
track.adhesion = "{wet}"
drivetrain.I_s = 2.5
[[axle]]
index = 4
drivetrain.c2 = 80.0
motor.Rr = 0.17
"""


def rods(k=5e6, c=3e4, transfer="true", law="polach-dry", wet="polach-wet", L=0.005, t_end=0.6, res_a=3000.0,
         res_b=60.0, arrangement="Bo'Bo'", extra=()):
    text = RODS.format(k=json(k), c=c, transfer=transfer, law=law, wet=wet, L=L, t_end=t_end, res_a=res_a,
                       res_b=res_b, arrangement=arrangement)
    if arrangement == "Bo'":  # two axles: drop the tables of axles 3 and 4
        text = text[:text.index("[[axle]]\nindex = 3")]
    return vehicle_from_dict(tomllib.loads(text), list(extra))


def json(v):
    return f'"{v}"' if isinstance(v, str) else repr(v)


def _max_rel(a, b, cols):
    """The largest |a − b| over each column's largest |b| (T_ref, NaN on the line, left out)."""
    keep = [j for j, c in enumerate(cols) if not c.endswith("T_ref")]
    a, b = a[:, keep], b[:, keep]
    return float(np.max(np.abs(a - b) / (np.max(np.abs(b), axis=0) + 1e-300)))


def _golden_cases():
    spec = importlib.util.spec_from_file_location("make_vehicle_default", DATA / "make_vehicle_default.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# -- the default: today's vehicle, bit for bit ---------------------------------------------------------------
@pytest.mark.parametrize("case", ["line", "foc"])
@pytest.mark.parametrize("solver", ["reference", "exudyn-rk4"])
def test_a_default_vehicle_is_bit_identical_to_the_code_before_the_rods(case, solver):
    """tests/data/vehicle_default.npz was written by main at a70d4c9 (before the rods; tests/data/
    make_vehicle_default.py): the rigid default gives the same time series to the last bit."""
    make = _golden_cases()
    text, overrides = {name: (t, o) for name, t, o in make.CASES}[case]
    v = make.vehicle(text, overrides, ROOT)
    assert not v.rods and v.rod_stiffness == "rigid"
    old = np.load(DATA / "vehicle_default.npz")
    ts = simulate_vehicle(v, solver).timeseries
    assert tuple(old[f"{case}/{solver}/columns"]) == ts.columns
    assert np.array_equal(ts.data, old[f"{case}/{solver}"], equal_nan=True)


# -- Exudyn against the reference ----------------------------------------------------------------------------
@pytest.mark.parametrize("transfer, law, wet, L", [("true", "polach-dry", "polach-wet", 0.005),
                                                   ("false", "dry", "wet", 0.0)])
def test_a_rod_vehicle_in_exudyn_equals_the_hand_built_reference(transfer, law, wet, L):
    """A rolling start of four differing axles on rods of a few Hz: every column to 1e-6 of its largest value,
    the bogies' own columns included; and the rods matter (the bogies swing against the body)."""
    v = rods(transfer=transfer, law=law, wet=wet, L=L)
    r, e = simulate_vehicle(v, "reference"), simulate_vehicle(v, "exudyn-rk4")
    cols = r.timeseries.columns
    assert cols == e.timeseries.columns == vehicle_columns(v.axle_names, 2)
    dev = _max_rel(e.timeseries.data, r.timeseries.data, cols)
    print(f"measured: exudyn-rk4 vs reference {dev:.2e} of each column's largest value")
    assert dev < 1e-6
    assert np.allclose(e.E_el_drives, r.E_el_drives, rtol=1e-6)
    ts = r.timeseries
    stretch = ts["bogie1.x"] - ts["x_vehicle"]
    assert np.ptp(stretch) > 1e-3  # metres of rod: k = 5 MN/m under tens of kN
    assert np.ptp(ts["bogie1.V"] - ts["V"]) > 1e-3  # the rod mode is excited


def test_a_rod_vehicle_from_standstill_under_foc_equals_the_reference():
    """runs/locomotive_bobo_rods.toml: four inverter-fed axles from standstill on rods, axle 3 wet."""
    v = load_vehicle_config(ROOT / "runs" / "locomotive_bobo_rods.toml", ["simulation.t_end=0.6"])
    assert v.rods and v.V0 == 0.0 and all(p.foc for p in v.axles)
    r = simulate_vehicle(v, "reference").timeseries
    e = simulate_vehicle(v, "exudyn-rk4").timeseries
    dev = _max_rel(e.data, r.data, r.columns)
    print(f"measured: exudyn-rk4 vs reference {dev:.2e} of each column's largest value")
    assert dev < 1e-6
    assert r["V"][-1] > 0.1 and r["bogie2.V"][-1] > 0.1


# -- physics -------------------------------------------------------------------------------------------------
def test_the_momentum_balance_of_every_mass_closes():
    """From the time series' own columns: m_c·ΔV_c + Σ m_j·ΔV_j = ∫ (Σ creep forces − F_res(V_c)) dt (the rods
    are internal), and each bogie alone m_j·ΔV_j = ∫ (its axles' creep forces − k·(x_j − x_c) − c·(V_j − V_c)) dt."""
    from models.contact import running_resistance
    v = rods(t_end=0.5)
    ts = simulate_vehicle(v, "exudyn-rk4").timeseries
    m_c, m_b = masses(v)
    assert math.isclose(m_c + m_b.sum(), v.mass, rel_tol=1e-15)
    t = ts.t

    def integral(f):
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))
    creep = [sum(ts[f"axle{k + 1}.T_creep_{s}"] / p.wheel_radius(s) for s in "lr") for k, p in enumerate(v.axles)]
    R = np.array([running_resistance(V, *v.resistance, 0.1) for V in ts["V"]])
    momentum = m_c * (ts["V"][-1] - ts["V"][0]) + sum(m * (ts[f"bogie{j + 1}.V"][-1] - ts[f"bogie{j + 1}.V"][0])
                                                      for j, m in enumerate(m_b))
    impulse = integral(sum(creep) - R)
    print(f"measured: momentum {momentum:.6g} N s, impulse {impulse:.6g} N s, {abs(momentum / impulse - 1):.2e}")
    assert impulse > 1e3 and abs(momentum - impulse) < 1e-4 * abs(impulse)  # trapezoidal rows of 5e-4 s
    for j, m in enumerate(m_b):
        rod = v.rod_stiffness * (ts[f"bogie{j + 1}.x"] - ts["x_vehicle"]) + v.rod_damping * (ts[f"bogie{j + 1}.V"]
                                                                                               - ts["V"])
        own = integral(creep[2 * j] + creep[2 * j + 1] - rod)
        dp = m * (ts[f"bogie{j + 1}.V"][-1] - ts[f"bogie{j + 1}.V"][0])
        print(f"measured: bogie{j + 1} m·ΔV {dp:.6g} N s, ∫(creep − rod) dt {own:.6g} N s")
        assert abs(dp - own) < 1e-4 * integral(np.abs(creep[2 * j] + creep[2 * j + 1]))


def test_a_very_stiff_rod_approaches_the_rigid_vehicle():
    """k = 1e9 N/m: every bogie's and the body's position within 2·δ of the rigid vehicle's, δ = F_max/k the rod's
    static deflection under the largest bogie tractive force of the rigid run (2: a suddenly applied load on a
    spring overshoots to twice its static deflection); and the rod's own 5 MN/m moves them far more."""
    k = 1e9
    v = rods(k="rigid", c=0.0, t_end=0.3)
    rigid = simulate_vehicle(v, "reference").timeseries
    which = v._geometry()[2]
    F_bogie = [sum(rigid[f"axle{a + 1}.T_creep_{s}"] / p.wheel_radius(s)
                   for a, p in enumerate(v.axles) if which[a] == j for s in "lr") for j in range(2)]
    delta = max(float(np.max(np.abs(F))) for F in F_bogie) / k
    assert delta > 1e-6  # tens of kN
    for stiffness, within in ((k, True), (5e6, False)):
        ts = simulate_vehicle(rods(k=stiffness, c=3e4 * math.sqrt(stiffness / 5e6), t_end=0.3),
                              "reference").timeseries
        worst = max(float(np.max(np.abs(ts[c] - rigid["x_vehicle"]))) for c in ("x_vehicle", "bogie1.x", "bogie2.x"))
        print(f"measured: k = {stiffness:g} N/m: largest position difference {worst:.3e} m, 2·δ = {2 * delta:.3e} m")
        assert (worst <= 2 * delta) is within, (stiffness, worst, delta)


def test_the_rod_mode_by_hand_with_the_contact_off():
    """One bogie on its rod, no creep, no resistance, no rod damping: the mode at √(k·(1/m_b + 1/m_c))/2π with
    m_b = bogie frame + its wheelsets, m_c = the car body, in Exudyn's linearization of add_vehicle and in the
    reference's hand-built matrices."""
    from models.bogie_reference import frequencies
    k = 5e6
    v = rods(k=k, c=0.0, res_a=0.0, res_b=0.0, transfer="false", arrangement="Bo'",
             extra=["locomotive.resistance_c=0.0"])
    m_b = 15e3 + sum(p.wheelset.m for p in v.axles)
    f_hand = math.sqrt(k * (1 / m_b + 1 / 56e3)) / (2 * math.pi)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_vehicle(mbs, v, sensors=False)
    mbs.Assemble()
    lin = linearize(mbs, items.drives, include_creep=False, electrical=False)
    rod = [m.frequency_Hz for m in lin.mechanical_modes if 0.5 < m.frequency_Hz < 20]
    print(f"measured: rod mode {rod} Hz, by hand {f_hand:.9f} Hz")
    assert len(rod) == 1 and abs(rod[0] - f_hand) < 1e-6  # Hz
    f_ref = frequencies(block_matrices(v))[:, 0]
    assert np.min(np.abs(f_ref - f_hand)) < 1e-6


def test_exudyns_linearization_of_the_rod_vehicle_equals_its_hand_built_matrices():
    """linearize(mbs, items.drives) on add_vehicle's Bo'Bo' on rods (creep and running resistance in): M, K, D
    on (φ of each axle, x of each bogie, x_c) against block_matrices, and the eigenfrequencies to 1e-6 Hz;
    the package's own one-coordinate reduction refuses the rod vehicle, pointing to linearize."""
    from models.bogie_reference import frequencies
    v = rods(transfer="false", L=0.0, extra=["track.V=6.0"])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_vehicle(mbs, v, sensors=False)
    mbs.Assemble()
    omegas = [(initial_state(p)[6], initial_state(p)[7]) for p in v.axles]
    Mh, Kh, Dh = block_matrices(v, include_creep=True, state=(omegas, [6.0, 6.0], 6.0))
    lin = linearize(mbs, items.drives, include_creep=True, electrical=False)
    names = [f"axle{k + 1}.{q}" for k in range(4) for q in ("rotor", "pinion", "wheel_l", "wheel_r")] + \
        ["vehicle_bogie1", "vehicle_bogie2", "vehicle"]
    for what, a, b in zip("MKD", lin.ordered(names), (Mh, Kh, Dh)):
        print(f"measured: {what} {np.max(np.abs(a - b)) / np.max(np.abs(b)):.2e} of its largest entry")
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b))
    f = np.array([(m.frequency_Hz, m.growth_rate) for m in lin.mechanical_modes])
    f_ref = frequencies((Mh, Kh, Dh))

    def away(x):
        return x[np.hypot(2 * math.pi * x[:, 0], x[:, 1]) > 1e-2]
    f, f_ref = away(f), away(f_ref)
    assert f.shape == f_ref.shape
    print(f"measured: eigenfrequencies {np.max(np.abs(f[:, 0] - f_ref[:, 0])):.2e} Hz; rod modes "
          f"{[round(x, 4) for x in f_ref[:, 0] if 1.0 < x < 10.0]} Hz")
    assert np.max(np.abs(f[:, 0] - f_ref[:, 0])) < 1e-6
    assert any(1.0 < x < 10.0 for x in f_ref[:, 0])  # the rod modes are among them
    with pytest.raises(ConfigError, match="linearize"):
        linearized_vehicle(mbs, items)


# -- the format and bad input --------------------------------------------------------------------------------
def test_the_bogie_columns_read_back_and_have_units(tmp_path):
    cols = vehicle_columns(("axle1", "axle2"), 1)
    assert cols[-2:] == ("bogie1.x", "bogie1.V") and unit_of("bogie1.x") == "m" and unit_of("bogie1.V") == "m/s"
    ts = TimeSeries(np.arange(3.0 * len(cols)).reshape(3, -1), cols)
    assert ts.drive_names == ("axle1", "axle2") and ts.n_bogies == 1
    ts.write_csv(tmp_path / "ts.csv")
    back = TimeSeries.read_csv(tmp_path / "ts.csv")
    assert back.columns == cols and np.array_equal(back.data, ts.data)


@pytest.mark.parametrize("keys, match", [
    ({"rod_stiffness": -1e6}, r"rod_stiffness = -1000000.0: must be \"rigid\".*> 0"),
    ({"rod_stiffness": 0.0}, r"rod_stiffness = 0.0.*0 would be no rod"),
    ({"rod_stiffness": float("inf")}, r"rod_stiffness = inf"),
    ({"rod_stiffness": "stiff"}, r"rod_stiffness = 'stiff'"),
    ({"rod_stiffness": True}, r"rod_stiffness = True"),
    ({"rod_stiffness": 5e6, "rod_damping": -1.0}, r"rod_damping = -1.0: must be a finite number >= 0"),
    ({"rod_stiffness": 5e6, "rod_damping": float("nan")}, r"rod_damping = nan"),
    ({"rod_damping": 3e4}, r"rod_damping = 30000.0 with rod_stiffness = \"rigid\""),
    ({"rod_stiffness": 5e6, "bogie_mass": 0.0}, r"rod_stiffness = 5000000.0 with bogie_mass = 0.0.*bogie_mass > 0"),
])
def test_bad_rod_values_are_refused_by_name(keys, match):
    with pytest.raises(ConfigError, match=match):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'", **keys}})


def test_a_rod_vehicle_reloads_from_its_resolved_config_and_a_rigid_one_writes_no_rod_keys():
    v = rods(t_end=0.1)
    again = vehicle_from_dict(tomllib.loads(v.to_toml()))
    assert again.rod_stiffness == v.rod_stiffness and again.rod_damping == v.rod_damping and again.rods
    assert "rod_" not in rods(k="rigid", c=0.0).to_toml()


# -- mounts ---------------------------------------------------------------------------------------------------
def _pitch_bodies(mbs, n, inertia):
    from exudyn.itemInterface import Node1D, ObjectRotationalMass1D
    nodes = []
    for k in range(n):
        node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], name=f"pitch{k + 1}"))
        mbs.AddObject(ObjectRotationalMass1D(nodeNumber=node, inertia=inertia, name=f"pitch{k + 1}"))
        nodes.append(node)
    return nodes


def _run(mbs, items, t_end):
    from models.exudyn_solver import solve_in_pieces
    from models.vehicle import vehicle_timeseries
    mbs.Assemble()
    h = items.vehicle.simulation.h
    n = int(round(t_end / h))
    run = solve_in_pieces(mbs, items.drives, "exudyn-rk4", n, 5, h)
    assert run.failure is None
    return vehicle_timeseries(mbs, items, run.data)[0]


def test_a_rod_vehicle_on_mounts_held_at_rest_equals_the_plain_one():
    """add_vehicle(mounts=): every axle's stator and gearbox on a pitch body of 1e30 kg m² (held at rest) gives
    the plain vehicle's time series to 1e-9 of each column's largest value; a wrong count is refused by name."""
    v = rods(t_end=0.1)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    plain = _run(mbs, add_vehicle(mbs, v), 0.1)
    SC2 = exu.SystemContainer()
    mbs2 = SC2.AddSystem()
    nodes = _pitch_bodies(mbs2, 4, 1e30)
    with pytest.raises(ValueError, match=r"mounts=.*one mount per axle \(4"):
        add_vehicle(mbs2, v, mounts=[(nodes[0], 0)])
    held = _run(mbs2, add_vehicle(mbs2, v, mounts=[(n, 0) for n in nodes]), 0.1)
    assert held.columns == plain.columns
    dev = _max_rel(held.data, plain.data, plain.columns)
    print(f"measured: mounts held at rest vs plain {dev:.2e}")
    assert dev < 1e-9
    assert np.max(np.abs(plain["axle1.T_motor"])) > 1e3


def test_a_rod_too_stiff_for_rk4s_step_is_refused_before_the_run(monkeypatch):
    """One bogie on an undamped rod: its mode ω = √(k·(1/m_b + 1/m_c)) (by hand) lies on the imaginary axis, where
    RK4 is stable up to |ωh| = 2√2 (|R(iy)|² = 1 − y⁶/72 + y⁸/576). A rod 5 % stiffer than the one that puts ωh
    there is refused by name before the run, with h_max = 2√2/ω; 5 % softer passes; an implicit solver is not
    refused."""
    import re
    sim = importlib.import_module("models.simulate")
    v0 = rods(c=0.0, arrangement="Bo'", t_end=0.01)
    h = v0.simulation.h
    m_b = 15e3 + sum(p.wheelset.m for p in v0.axles)
    k_edge = (2 * math.sqrt(2) / h) ** 2 / (1 / m_b + 1 / 56e3)
    monkeypatch.setattr(sim, "simulate_vehicle", lambda *a, **k: pytest.fail("the run started"))
    stiff = rods(k=1.05 * k_edge, c=0.0, arrangement="Bo'", t_end=0.01)
    with pytest.raises(ConfigError, match=r"locomotive\.rod_stiffness = .* simulation\.h = .*RK4's stability") as exc:
        sim.simulate(stiff, "reference", progress=False)
    h_max = float(re.search(r"simulation\.h <= ([0-9.e+-]+) s", str(exc.value)).group(1))
    omega = math.sqrt(1.05 * k_edge * (1 / m_b + 1 / 56e3))
    print(f"measured: h_max {h_max:.4g} s, by hand 2√2/ω = {2 * math.sqrt(2) / omega:.4g} s")
    assert h_max == pytest.approx(2 * math.sqrt(2) / omega, rel=2e-3)  # the message's 3 digits
    sim.check_rod_step(rods(k=0.95 * k_edge, c=0.0, arrangement="Bo'", t_end=0.01), "reference")
    sim.check_rod_step(stiff, "exudyn-implicit")
    sim.check_rod_step(rods(k="rigid", c=0.0, arrangement="Bo'", t_end=0.01), "reference")


def test_a_bad_mount_is_refused_before_anything_is_added():
    """add_vehicle(mounts=) with axle 3's mount a node that carries no body: refused naming the axle and the
    mount, and the system holds only what it held before (no drive of axles 1 and 2 left behind)."""
    from exudyn.itemInterface import Node1D
    v = rods(t_end=0.1)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    nodes = _pitch_bodies(mbs, 4, 1e30)
    bare = mbs.AddNode(Node1D(referenceCoordinates=[0.0], name="bare"))
    before = (mbs.systemData.NumberOfNodes(), mbs.systemData.NumberOfObjects())
    mounts = [(nodes[0], 0), (nodes[1], 0), (bare, 0), (nodes[3], 0)]
    with pytest.raises(ValueError, match=r"axle3's mount = \(\d+, 0\): node \d+ carries no object"):
        add_vehicle(mbs, v, mounts=mounts)
    assert (mbs.systemData.NumberOfNodes(), mbs.systemData.NumberOfObjects()) == before
