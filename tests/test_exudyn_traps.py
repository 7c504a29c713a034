"""Issue 23: the drive in a user's Exudyn system without traps — Exudyn's own linearization right with its
default settings, the controllers kept beside the user's pre-step function, the per-step allocations, and
the smaller frictions (standstill with the user's vehicle node, named sensors, a wheel given as the vehicle,
the package's runs' console output). Each is checked against something independent: the hand-built matrices,
the reference model, a hand calculation."""
import math
import tomllib

import numpy as np
import pytest

import exudyn as exu
from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, ObjectConnectorCoordinateSpringDamperExt,
                                  ObjectRotationalMass1D)

from models import DriveParameters
from models.exudyn_drive import add_drive, reduction_matrix
from models.reference import matrices
from models.vehicle import add_vehicle, vehicle_from_dict
from models.vehicle_reference import block_matrices

ASYMMETRIC = DriveParameters().replace(drivetrain=dict(k2=2e7, k3=3.5e7, c2=120.0, c3=80.0, I_kl=70.0, chi=0.2))

BOBO = """
[locomotive]
arrangement = "Bo'Bo'"
car_body_mass = 56e3
bogie_mass = 15e3
resistance_a = 3000.0
wheel_loads = "from-mass"
[track]
V = 6.0
adhesion = "polach-dry"
[initial]
state = "rolling"
[[axle]]
index = 2
drivetrain.k2 = 3.0e7
wheelset.r = 0.455
[[axle]]
index = 4
drivetrain.I_kl = 70.0
drivetrain.chi = 0.2
"""


def system():
    SC = exu.SystemContainer()
    return SC, SC.AddSystem()


def _frequencies(M, K):
    """Undamped eigenfrequencies [Hz] of M·q̈ + K·q = 0, ascending (rigid-body modes at 0)."""
    lam = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return np.sort(np.sqrt(np.clip(lam, 0.0, None)) / (2 * math.pi))


def _nonzero(freqs, floor=1.0):
    f = np.sort(np.asarray(freqs, dtype=float))
    return f[f > floor]


# -- item 1: Exudyn's own linearization with its default settings ---------------------------------------
@pytest.mark.parametrize("gear", ["reduced", "constraint"])
def test_plain_exudyn_linearization_of_a_drive_equals_the_hand_built_matrices(gear):
    SC, mbs = system()
    items = add_drive(mbs, ASYMMETRIC, gear=gear)  # the default motor: its charges are ODE2 coordinates too
    mbs.Assemble()
    M, K, _ = mbs.ComputeLinearizedSystem()  # Exudyn's defaults, no settings
    T = reduction_matrix(mbs, items, ASYMMETRIC.drivetrain.chi, M.shape[0])
    I_ref, K_ref, _ = matrices(ASYMMETRIC)
    assert np.max(np.abs(T.T @ K @ T - K_ref)) <= 1e-6 * np.max(np.abs(K_ref))
    assert np.max(np.abs(T.T @ M @ T - I_ref)) <= 1e-6 * np.max(np.abs(I_ref))
    freqs, _ = mbs.ComputeODE2Eigenvalues(convert2Frequencies=True)
    ref = _nonzero(_frequencies(I_ref, K_ref))  # 88.4, 114.0, 199.9 Hz
    assert len(ref) == 3
    assert np.allclose(_nonzero(freqs), ref, rtol=1e-6)


@pytest.mark.parametrize("gear", ["reduced", "constraint"])
def test_plain_exudyn_eigenvalues_of_a_vehicle_of_four_differing_drives_equal_the_hand_built_blocks(gear):
    v = vehicle_from_dict(tomllib.loads(BOBO))
    SC, mbs = system()
    add_vehicle(mbs, v, gear=gear)
    mbs.Assemble()
    freqs, _ = mbs.ComputeODE2Eigenvalues(convert2Frequencies=True)
    Mh, Kh, _ = block_matrices(v)
    ref = _nonzero(_frequencies(Mh, Kh))
    assert len(ref) == 12  # three modes per drive
    assert np.allclose(_nonzero(freqs), ref, rtol=1e-6)


def test_the_reduced_forms_axle_halves_keep_the_former_time_series_bit_for_bit(monkeypatch):
    """The user function only moves Exudyn's Jacobian off its analytic form: against the former connector (no
    user function, built here) a self-excited run is identical to the last bit, so the paper's outputs are."""
    import models.exudyn_drive.builder as builder
    from models import exudyn_solver

    def former(mbs, items, side, k, c, chi):
        m = items.markers
        return ObjectConnectorCoordinateSpringDamperExt(markerNumbers=[m["pinion"], m["wheel_" + side]],
                                                        stiffness=k, damping=c, factor0=chi, factor1=1.0)
    p = ASYMMETRIC.replace(simulation=dict(t_end=0.3), initial=dict(currents="steady-state"))
    today = exudyn_solver.simulate(p, "exudyn-rk4", progress=False).timeseries.data
    monkeypatch.setattr(builder, "_reduced_axle_half", former)
    before = exudyn_solver.simulate(p, "exudyn-rk4", progress=False).timeseries.data
    assert today.shape == before.shape and np.array_equal(today, before, equal_nan=True)


def test_exudyns_ext_connector_jacobian_still_ignores_its_factors():
    """The minimal reproduction of docs/exudyn.md: two unit inertias, an Ext spring k on q1 − χ·q0. Exact
    stiffness k·[[χ², −χ], [−χ, 1]]; Exudyn 1.13.6's analytic Jacobian gives k·[[1, −1], [−1, 1]] as if
    the factors were 1. Should Exudyn fix it, this fails: then docs/exudyn.md's note can go."""
    k, chi = 1000.0, 0.25
    SC, mbs = system()
    nodes = [mbs.AddNode(Node1D(referenceCoordinates=[0.0])) for _ in range(2)]
    markers = [mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in nodes]
    for n in nodes:
        mbs.AddObject(ObjectRotationalMass1D(nodeNumber=n, inertia=1.0))
    mbs.AddObject(ObjectConnectorCoordinateSpringDamperExt(markerNumbers=markers, stiffness=k, factor0=chi,
                                                           factor1=1.0))
    mbs.Assemble()
    _, K, _ = mbs.ComputeLinearizedSystem()
    exact = k * np.array([[chi * chi, -chi], [-chi, 1.0]])
    assert np.allclose(K, k * np.array([[1.0, -1.0], [-1.0, 1.0]]))
    assert not np.allclose(K, exact)


# -- item 2: the controllers beside the user's pre-step function ----------------------------------------
FOC = ['supply.kind="foc"', "supply.T_s=5e-4", 'initial.currents="steady-state"', "simulation.t_end=0.1",
       "simulation.output_dt=5e-4"]


def _own_run(params, attach=None, vehicle_node=None):
    """A user's own script: the drive, then ``attach(mbs, items, fn)`` (``fn`` a pre-step function of the
    user's that records its calls), one ``SolveDynamic`` with RK44 at the parameters' step and output step;
    returns (time series, the user's call times, the system, the drive)."""
    from models.exudyn_drive import timeseries_from_sensors
    from models.exudyn_solver import solver_settings
    SC, mbs = system()
    node = vehicle_node(mbs) if vehicle_node is not None else None
    items = add_drive(mbs, params, vehicle_node=node)
    calls = []

    def mine(mbs, t):
        calls.append(t)
        return True
    if attach is not None:
        attach(mbs, items, mine)
    mbs.Assemble()
    s = params.simulation
    ss = solver_settings(items, "exudyn-rk4", s.output_dt)
    ss.timeIntegration.endTime = s.t_end
    ss.timeIntegration.numberOfSteps = int(round(s.t_end / s.h))
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    mbs.variables["SC"] = SC  # the container outlives the caller's use of mbs
    return timeseries_from_sensors(mbs, items)[0], calls, mbs, items


def test_foc_beside_the_users_pre_step_function_gives_the_references_torque():
    from models import loads_config, simulate
    from models.exudyn_drive import add_user_prestep
    p = loads_config("", FOC)
    ts, calls, _, _ = _own_run(p, lambda mbs, items, fn: add_user_prestep(mbs, fn))
    ref = simulate(p, "reference", progress=False).timeseries
    n_steps = int(round(p.simulation.t_end / p.simulation.h))
    assert len(calls) == n_steps and calls[0] == pytest.approx(p.simulation.h)  # Exudyn's t: the step's end
    for col in ("T_motor", "i_s_alpha", "omega_motor", "T_ref"):
        scale = np.max(np.abs(ref[col]))
        assert scale > 0 and np.max(np.abs(ts[col] - ref[col])) <= 1e-6 * scale, col


def test_a_pre_step_function_set_before_the_drive_is_kept_and_said():
    from models import loads_config, simulate
    from models.checks import DriveWarning
    p = loads_config("", FOC[:-2] + ["simulation.t_end=0.02", "simulation.output_dt=5e-4"])
    SC, mbs = system()
    calls = []
    mbs.SetPreStepUserFunction(lambda mbs, t: calls.append(t) or True)
    with pytest.warns(DriveWarning, match="add_user_prestep"):
        items = add_drive(mbs, p)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime, ss.timeIntegration.numberOfSteps = 0.02, 200
    ss.solution.file.write = False
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    assert len(calls) == 200 and items.controller.version == 40  # T_s = 5e-4: 40 samples in 20 ms


def test_a_kept_pre_step_function_that_calls_run_controllers_itself_runs_them_once_per_step():
    """The former remedy (call run_controllers from your own function), set before add_drive: no recursion,
    one sample per T_s."""
    from models import loads_config
    from models.checks import DriveWarning
    from models.exudyn_drive import run_controllers
    p = loads_config("", FOC[:-2] + ["simulation.t_end=0.02", "simulation.output_dt=5e-4"])
    SC, mbs = system()
    calls = []

    def mine(mbs, t):
        calls.append(t)
        return run_controllers(mbs, t)
    mbs.SetPreStepUserFunction(mine)
    with pytest.warns(DriveWarning):
        items = add_drive(mbs, p)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime, ss.timeIntegration.numberOfSteps = 0.02, 200
    ss.solution.file.write = False
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    assert len(calls) == 200 and items.controller.version == 40


def test_a_pre_step_function_that_replaces_the_drives_is_reported_at_solve_time():
    from models import loads_config
    from models.exudyn_drive import PreStepReplaced
    p = loads_config("", FOC)
    with pytest.raises(exu.ExudynError) as err:
        _own_run(p, lambda mbs, items, fn: mbs.SetPreStepUserFunction(fn))
    cause = err.value.__cause__
    assert isinstance(cause, PreStepReplaced)
    assert "'mine'" in str(cause) and "add_user_prestep" in str(cause) and "0 Nm" in str(cause)


# -- item 4: the per-step allocations ---------------------------------------------------------------------
def _allocations_per_step(build, h=1e-4):
    """(arrays, vectors, matrices) Exudyn allocates per RK44 step of the system ``build(mbs)`` adds: the
    difference of ``exudyn.special.InfoStat`` between a run of 400 and one of 200 steps, over 200."""
    from models.exudyn_solver import solver_settings
    counts = []
    for n_steps in (200, 400):
        SC, mbs = system()
        drives = build(mbs)
        mbs.Assemble()
        ss = solver_settings(drives, "exudyn-rk4", 5 * h)
        ss.timeIntegration.endTime, ss.timeIntegration.numberOfSteps = n_steps * h, n_steps
        before = np.array(exu.special.InfoStat(False))
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
        counts.append(np.array(exu.special.InfoStat(False)) - before)
    return (counts[1] - counts[0])[[0, 2, 4]] / 200


def test_exudyns_generic_ode2_force_function_allocates_two_vectors_per_evaluation():
    """The minimal reproduction of docs/exudyn.md (for the upstream report): one ``ObjectGenericODE2`` whose
    force function returns zeros allocates 2 vectors per evaluation, 8 per RK44 step, whether the function is
    symbolic or Python; the same object without a force function allocates none. Should Exudyn fix it,
    this fails: then the drives allocate nothing per step (next test) and docs/exudyn.md's note can go."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction
    from exudyn.itemInterface import ObjectGenericODE2

    def build(kind):
        def add(mbs):
            nodes = [mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[1.0])) for _ in range(2)]
            for n in nodes:
                mbs.AddObject(ObjectRotationalMass1D(nodeNumber=n, inertia=1.0))

            def force(mbs, t, itemNumber, q, q_t):
                return [0.0 * t, 0.0 * t]
            uf = 0 if kind == "none" else force
            if kind == "symbolic":
                uf = CreateSymbolicUserFunction(mbs, force, "forceUserFunction", itemTypeName="ObjectGenericODE2")
            mbs.variables["keep"] = uf  # a symbolic function must outlive the solve
            mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=np.zeros((2, 2)), forceUserFunction=uf))
            return []
        return add
    assert np.allclose(_allocations_per_step(build("none"), 1e-3), 0.0, atol=0.02)
    for kind in ("python", "symbolic"):
        assert np.allclose(_allocations_per_step(build(kind), 1e-3), [0.0, 8.0, 0.0], atol=0.02), kind


@pytest.mark.parametrize("n_drives", [2, 4])
def test_drives_allocate_per_step_only_in_exudyns_two_force_functions_each(n_drives):
    """Each drive has two objects with force functions (motor, contact): 16 vectors per step, Exudyn's
    (test above); its axle halves, clutch, inertias and sensors allocate nothing."""
    p = DriveParameters()
    got = _allocations_per_step(lambda mbs: [add_drive(mbs, p) for _ in range(n_drives)])
    assert np.allclose(got, [0.0, 16.0 * n_drives, 0.0], atol=0.02)


# -- item 7: the smaller frictions ----------------------------------------------------------------------------
@pytest.mark.parametrize("extra", [[], ["track.relaxation_length=0.005", 'track.adhesion="polach-dry"']],
                         ids=["law", "relaxation"])
def test_named_sensors_of_twist_axle_and_creep_torques_equal_the_reference(extra):
    from models import loads_config, simulate
    from models.exudyn_drive import add_torque_sensors, sensor_data
    p = loads_config("", ['initial.currents="steady-state"', "simulation.t_end=0.2", "simulation.output_dt=5e-4"]
                     + extra)
    ts, _, mbs, items = _own_run(p, lambda mbs, items, fn: add_torque_sensors(mbs, items))
    data = sensor_data(mbs, items)
    ref = simulate(p, "reference", progress=False).timeseries
    assert [mbs.GetSensor(items.sensors[k])["name"] for k in ("twist", "T_axle", "T_creep")] == \
        ["axle1.twist", "axle1.T_axle", "axle1.T_creep"]
    for key, cols in (("twist", ["twist"]), ("T_axle", ["T_axle_l", "T_axle_r"]),
                      ("T_creep", ["T_creep_l", "T_creep_r"])):
        got = data[key]
        assert got.shape == (len(ref), 1 + len(cols)) and np.allclose(got[:, 0], ref["t"])
        for j, col in enumerate(cols):
            scale = np.max(np.abs(ref[col]))
            assert scale > 0 and np.max(np.abs(got[:, 1 + j] - ref[col])) <= 1e-6 * scale, (key, col)


def _vehicle_of(mass, V0=0.0):
    from exudyn.itemInterface import ObjectMass1D

    def make(mbs):
        node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialVelocities=[V0], name="car"))
        mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=mass, name="car"))
        return node
    return make


def test_a_standstill_start_on_the_users_vehicle_node_equals_the_reference_with_that_mass():
    """vehicle.external = true: track.V = 0 without vehicle.mass; the user's 20 t node (no resistance) gives
    what the reference gives with vehicle.mass = 20 t."""
    from models import loads_config, simulate
    start = ['supply.kind="foc"', "supply.T_s=5e-4", "track.V=0", 'initial.state="rolling"', "control.T_demand=2000",
             "simulation.t_end=0.2", "simulation.output_dt=5e-4"]
    p = loads_config("", start + ["vehicle.external=true"])
    assert p.V == 0.0 and p.vehicle.mass == 0.0
    ts, _, _, _ = _own_run(p, vehicle_node=_vehicle_of(2e4))
    ref = simulate(loads_config("", start + ["vehicle.mass=2e4"]), "reference", progress=False).timeseries
    assert ref["V"][-1] > 0.1  # it moves off
    for col in ("V", "x_vehicle", "T_motor", "omega_wheel_l"):
        scale = np.max(np.abs(ref[col]))
        assert np.max(np.abs(ts[col] - ref[col])) <= 1e-6 * scale, col


def test_standstill_without_a_vehicle_node_and_external_in_the_packages_runs_are_refused():
    from models import ConfigError, loads_config, simulate
    with pytest.raises(ConfigError, match="vehicle.external = true"):
        loads_config("", ["track.V=0"])  # no mass, not external: the message names the remedy
    p = loads_config("", ["track.V=0", 'initial.state="rolling"', "vehicle.external=true"])
    SC, mbs = system()
    with pytest.raises(ValueError, match="vehicle.external = true without add_drive\\(vehicle_node=\\)"):
        add_drive(mbs, p)
    assert mbs.systemData.NumberOfNodes() == 0  # refused before anything was added
    with pytest.raises(ConfigError, match="vehicle.external = true: the vehicle is a node of your own"):
        simulate(p, "reference", progress=False)


def test_a_vehicle_coordinate_given_as_a_wheel_is_refused():
    from models import loads_config
    p = loads_config("", [])
    SC, mbs = system()
    car = _vehicle_of(2e4, p.V)(mbs)
    wheel = mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
    mbs.AddObject(ObjectRotationalMass1D(nodeNumber=wheel, inertia=50.0))
    n_objects = mbs.systemData.NumberOfObjects()
    with pytest.raises(ValueError, match=r"wheel_nodes\[1\].*vehicle's position \(vehicle_node\), a translation"):
        add_drive(mbs, p, vehicle_node=car, wheel_nodes=(wheel, car))
    with pytest.raises(ValueError, match=r"wheel_nodes\[1\].*translational mass 'car' \(ObjectMass1D of 20000 kg\)"):
        add_drive(mbs, p, wheel_nodes=(wheel, car))  # the vehicle node not given as such: its mass tells
    assert mbs.systemData.NumberOfObjects() == n_objects


def test_the_packages_runs_send_exudyns_console_to_the_log_and_say_a_failure_in_their_words(tmp_path, capfd):
    """A 2-drive vehicle run: Exudyn's allocation warning (docs/exudyn.md) lands in exudyn.log, not on the
    terminal; an implicit run that Newton cannot pass says so in the package's words, Exudyn's failure
    banner in its log."""
    from models import SimulationDiverged, simulate
    from models.output import write_run
    v = vehicle_from_dict(tomllib.loads(BOBO.replace('"Bo\'Bo\'"', "[2]").split("[[axle]]")[0]
                                        + "[simulation]\nt_end = 0.5\n"))
    result = simulate(v, "exudyn-rk4", progress=False)
    write_run(tmp_path / "ok", result)
    log = (tmp_path / "ok" / "exudyn.log").read_text()
    assert "memory allocations" in log and "memory allocations" not in capfd.readouterr().out
    with pytest.raises(SimulationDiverged) as info:
        simulate(DriveParameters().replace(simulation=dict(t_end=0.05)), "exudyn-implicit", progress=False)
    assert "Exudyn's implicit solver stopped near t = 0.015" in str(info.value)
    assert "Newton did not converge" in str(info.value) and "exudyn.log" in str(info.value)
    assert "DYNAMIC SOLVER FAILED" in info.value.result.solver_log
    assert "DYNAMIC SOLVER FAILED" not in capfd.readouterr().out
    write_run(tmp_path / "failed", info.value.result)
    assert "(diverged)" in (tmp_path / "failed" / "exudyn.log").read_text().splitlines()[0]
