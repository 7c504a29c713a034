"""A rail vehicle of several driven wheelsets: its config (``[locomotive]`` and ``[[axle]]``), the Exudyn
builder :func:`add_vehicle`, the static axle-load transfer under traction, the vehicle's time series and
its ``exudyn-rk4`` / ``exudyn-implicit`` run (docs/vehicle.md).

Each axle is one drive of ``models.exudyn_drive.add_drive`` with its own :class:`DriveParameters` (one
parameter type: the base drive config with the axle's overrides), named ``axle1`` … ``axleN`` from the
front. All drives push one vehicle node (a ``Node1D`` of the whole train's translational mass: the
locomotive and its ``[trailing]`` load, coupled rigidly at the coupler), which the train's running resistance
holds back. The static wheel loads come from the masses or are checked against them
(``locomotive.wheel_loads``); the load transfer under traction is quasi-static, with the car body's inertia at
its centre of gravity (``cg_height``) and the drawbar pull at the coupler (:meth:`VehicleParameters.axle_load_changes`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .parameters import SOLVERS, ConfigError, ConfigTypeError
from .parameters.errors import check_flag
from .results import Progress, SimulationResult, run_steps
from .timeseries import INDEX, TimeSeries
from .vehicle_rods import add_bogies, add_motion_sensors, check_names, masses, motion_columns
from .vehicle_config import (  # noqa: F401  (re-exported: models.vehicle is the config's public path too)
    ARRANGEMENTS, LOCOMOTIVE_KEYS, TRAILING_KEYS, WHEEL_LOADS, LOAD_MISMATCH, VehicleParameters, _wheel_Q,
    _check_number, _toml_keys, MAX_AXLES_PER_BOGIE, MAX_DRIVEN_AXLES, parse_arrangement, _within_limits, _merge,
    is_vehicle_config, vehicle_from_dict, _derived_loads, read_vehicle_toml, load_vehicle_config, _check_path,
    load_drive_or_vehicle)

# ----------------------------------------------------------------------------------------------
# The Exudyn builder
# ----------------------------------------------------------------------------------------------
@dataclass
class VehicleItems:
    """What :func:`add_vehicle` added: the drives (front first), the vehicle node (with rods: the car body's)
    and resistance, and with rods each bogie's node and rod, front first."""

    vehicle: VehicleParameters
    drives: list = field(default_factory=list)
    node: object = None
    resistance: object = None
    symbolic: list = field(default_factory=list)
    sensors: dict = field(default_factory=dict)
    bogies: list = field(default_factory=list)
    rods: list = field(default_factory=list)


def add_vehicle(mbs, vehicle: VehicleParameters, gear="reduced", sensors=True, name="vehicle",
                creep_function="symbolic", mounts=None) -> VehicleItems:
    """Add the whole vehicle to ``mbs``: one vehicle node of the translational mass with its running
    resistance, and a drive per axle (``axle1`` … from the front) pushing it (the node carries the trailing
    load too, and the resistance is the whole train's). With ``vehicle.load_transfer`` each wheel's load
    follows the quasi-static load transfer (:meth:`VehicleParameters.axle_load_changes`) of the tractive
    forces and the resistances at the start of every step. With ``vehicle.rods`` the node is the car body's (car
    body and trailing load) and each bogie (frame and wheelsets) is a node of its own on a traction rod to it
    (``models.vehicle_rods``); each drive's ``vehicle_node`` is its bogie. ``mounts``: None, or one
    ``add_drive(mount=)`` per axle, front first (each the ``(node, coordinate)`` of the body its stator and
    gearbox sit on, or None). No assembly, no solve."""
    from .exudyn_drive import add_drive, add_vehicle_mass, drive_tractive_force
    if not isinstance(vehicle, VehicleParameters):
        raise ConfigError(f"add_vehicle(vehicle={vehicle!r:.60}): must be a VehicleParameters (load_vehicle_config)")
    from .exudyn_drive.items import _drive_name, check_system
    check_system("add_vehicle", mbs)
    check_flag("add_vehicle", "sensors", sensors)
    if not isinstance(name, str) or not name or "." in name:
        raise ConfigTypeError(f"add_vehicle(name={name!r:.60}): must be a non-empty str without '.', e.g. 'vehicle'")
    for i in range(vehicle.n_axles):  # every name checked before anything is added
        _drive_name(mbs, f"axle{i + 1}")
    if mounts is None:
        mounts = [None] * vehicle.n_axles
    elif not isinstance(mounts, (list, tuple)) or len(mounts) != vehicle.n_axles:
        raise ValueError(f"add_vehicle(mounts={mounts!r:.80}): one mount per axle ({vehicle.n_axles}, front first; "
                         f"each an add_drive(mount=) (node, coordinate) or None), or None for none")
    from .exudyn_drive.mount import _mount_spec
    for i, mount in enumerate(mounts):  # each mount checked, too, before anything is added
        if mount is not None:
            try:
                _mount_spec(mbs, mount, None)
            except ValueError as exc:
                raise ValueError(f"add_vehicle(mounts=...): axle{i + 1}'s {exc}") from None
    if vehicle.rods:
        check_names(mbs, vehicle, name)
    base = vehicle.axles[0]
    a, b, c = vehicle.resistance
    m_node = masses(vehicle)[0] if vehicle.rods else vehicle.mass
    vp = base.replace(vehicle={"mass": m_node, "resistance_a": a, "resistance_b": b, "resistance_c": c})
    node, res, uf = add_vehicle_mass(mbs, vp, name=name)
    items = VehicleItems(vehicle=vehicle, node=node, resistance=res, symbolic=[uf])
    pushed = [node] * vehicle.n_axles  # the node each axle pushes
    if vehicle.rods:
        items.bogies, items.rods = add_bogies(mbs, vehicle, node, name)
        pushed = [items.bogies[b] for b in vehicle._geometry()[2]]
    loads = [None] * vehicle.n_axles
    if vehicle.load_transfer:
        import exudyn as exu
        state = {"t": None, "dQ": np.zeros(vehicle.n_axles)}

        def transfer(mbs, t):
            if state["t"] != t:
                forces = [drive_tractive_force(mbs, d) for d in items.drives]
                V = float(np.atleast_1d(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t))[0])
                state["dQ"] = vehicle.axle_load_changes(forces, *vehicle.running_resistances(V))
                state["t"] = t
            return state["dQ"]

        for i, p in enumerate(vehicle.axles):
            N0 = (p.wheel_normal_force("l"), p.wheel_normal_force("r"))
            loads[i] = (lambda mbs, t, i=i, N0=N0: (N0[0] + 0.5 * transfer(mbs, t)[i],
                                                    N0[1] + 0.5 * transfer(mbs, t)[i]))
    for p, axle, load, on, mount in zip(vehicle.axles, vehicle.axle_names, loads, pushed, mounts):
        items.drives.append(add_drive(mbs, p, gear=gear, vehicle_node=on, sensors=sensors, name=axle,
                                      normal_force=load, creep_function=creep_function, mount=mount))
    if vehicle.rods and sensors:
        add_motion_sensors(mbs, items.drives[0], node, items.bogies, name)
    return items


def linearized_vehicle(mbs, items: VehicleItems, include_creep=False):
    """Exudyn's (M, K, D) of the whole system (``ComputeLinearizedSystem``, ``settings_for``) reduced to
    (φ_1 … φ_4 of each axle, front first, then the vehicle position x) at the current state; compare with
    ``models.vehicle_reference.block_matrices``. ``include_creep=False`` switches every drive's contact
    off for the linearization."""
    from .exudyn_drive import reduction_matrix, settings_for
    switches = [d.contact_switch for d in items.drives]

    def set_all(v):
        for sw in switches:
            sw.SetValue(v) if hasattr(sw, "SetValue") else sw.__setitem__(0, v)
    if not include_creep:
        set_all(0.0)
    try:
        M, K, D = mbs.ComputeLinearizedSystem(settings_for(items))
    finally:
        if not include_creep:
            set_all(1.0)
    n = len(items.drives)
    T = np.zeros((M.shape[0], 4 * n + 1))
    for k, d in enumerate(items.drives):
        T[:, 4 * k:4 * k + 4] = reduction_matrix(mbs, d, d.params.drivetrain.chi, M.shape[0])
    T[mbs.GetNodeODE2Index(items.node), -1] = 1.0
    _refuse_clamped(mbs, items, T, M)
    return T.T @ M @ T, T.T @ K @ T, T.T @ D @ T


def _refuse_clamped(mbs, items, T, M):
    """Refuse a system with mechanical coordinates beyond the drives and the vehicle node (a user's bogies):
    the reduction would hold them at rest and give false modes (issue 23: 4.25 Hz where they are 5.31 and
    6.80 Hz)."""
    from .exudyn_drive.system_modes import _motor_coordinates
    covered = set(np.nonzero(np.any(T != 0.0, axis=1))[0]) | set(_motor_coordinates(mbs, items.drives))
    extra = [i for i in range(M.shape[0]) if i not in covered and np.any(M[i] != 0.0)]
    if extra:
        raise ConfigError(f"linearized_vehicle: the system has {len(extra)} mechanical coordinate(s) beyond the "
                          f"drives and the vehicle node (ODE2 indices {extra[:6]}{' ...' if len(extra) > 6 else ''}, "
                          f"e.g. the user's bogies or car body); this reduction would hold them at rest and give false "
                          f"modes. Use models.exudyn_drive.linearize(mbs, drives), which keeps every body")


def vehicle_timeseries(mbs, items: VehicleItems, data=None):
    """The vehicle's time series (``models.timeseries.vehicle_columns``: ``t``, ``V``, ``x_vehicle``, then
    ``axleK.<column>`` for each drive column but those three, and each drive's wheel loads; with rods the car
    body's V, x_vehicle and each bogie's ``bogieJ.x``, ``bogieJ.V``) from the drives' sensors, and each drive's
    electric energy ∫p_el dt [J], front first. ``data``: the drives' sensor data (``sensor_data``), by default
    what the sensors hold."""
    from .exudyn_drive import sensor_data, timeseries_from_sensors
    drives, energies = [], []
    for k, d in enumerate(items.drives):
        ts, E = timeseries_from_sensors(mbs, d, data=None if data is None else data[k])
        N = d.wheel_loads(ts.t)
        if "creep" not in d.nodes:  # the law's torque at the held wheel loads (derived_columns: static loads)
            N0 = d.wheel_loads(-1.0)[0]
            ts.data[:, INDEX["T_creep_l"]] *= N[:, 0] / N0[0]
            ts.data[:, INDEX["T_creep_r"]] *= N[:, 1] / N0[1]
        drives.append((d.name, ts, N))
        energies.append(E)
    if not items.vehicle.rods:
        return TimeSeries.of_vehicle(drives), energies
    first = sensor_data(mbs, items.drives[0]) if data is None else data[0]
    body, bogies = motion_columns(first, len(items.bogies))
    return TimeSeries.of_vehicle(drives, body, bogies), energies


def simulate_vehicle(vehicle: VehicleParameters, solver="exudyn-rk4", progress=False) -> SimulationResult:
    """Run the vehicle with ``solver`` (one of ``models.parameters.SOLVERS``): a ``SimulationResult`` whose
    time series has the vehicle's columns. Raises ``SimulationDiverged`` with the rows before the first
    non-finite or unphysical state of any drive. ``models.simulate.simulate`` calls it, with the checks
    before the run."""
    if not isinstance(vehicle, VehicleParameters):
        raise ConfigError(f"simulate_vehicle(vehicle={vehicle!r:.60}): must be a VehicleParameters "
                          f"(load_vehicle_config)")
    check_flag("simulate_vehicle", "progress", progress)
    if solver not in SOLVERS:
        raise ConfigError(f"solver {solver!r}: unknown; allowed: {', '.join(SOLVERS)}")
    if solver == "reference":
        from .vehicle_reference import simulate as ref
        return ref(vehicle, progress=progress)
    import exudyn as exu
    from .exudyn_solver import SOLVER_FORMS, solve_in_pieces
    n_steps, stride = run_steps(vehicle)
    h = vehicle.simulation.h
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_vehicle(mbs, vehicle, gear=SOLVER_FORMS[solver][0])
    mbs.Assemble()
    bar = Progress(solver, n_steps, enabled=progress)
    run = solve_in_pieces(mbs, items.drives, solver, n_steps, stride, h, progress=bar, named=True)
    bar.close()
    ts, energies = vehicle_timeseries(mbs, items, run.data)
    result = SimulationResult(vehicle, ts, solver, n_steps, run.wall_time, sum(energies),
                              E_el_drives=tuple(energies), solver_log=run.console)
    if run.interrupted:  # Ctrl-C: the rows so far
        result.steps = int(round(ts.t[-1] / h)) if len(ts) else 0
        raise result.interrupted(solver)
    if run.failure is None:
        return result
    hint = (" (with exudyn-implicit use track.creep_regularization > 0 or a Polach law: Newton cannot pass the "
            "dry law's jump at zero creep)" if solver == "exudyn-implicit" else "")
    result.keep_physical_rows(lambda k, row: float(run.data[k]["motor"][row, 5]))
    raise result.diverged(f"{solver} vehicle run diverged: {run.failure}{hint}")
