"""A rail vehicle of several driven wheelsets: its config (``[locomotive]`` and ``[[axle]]``), the Exudyn
builder :func:`add_vehicle`, the static axle-load transfer under traction, the vehicle's time series and
its ``exudyn-rk4`` / ``exudyn-implicit`` run (docs/vehicle.md).

Each axle is one drive of ``models.exudyn_drive.add_drive`` with its own :class:`DriveParameters` (one
parameter type: the base drive config with the axle's overrides), named ``axle1`` … ``axleN`` from the
front. All drives push one vehicle node (a ``Node1D`` of the whole vehicle's translational mass), which
the running resistance holds back.
"""
from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .parameters import (SOLVERS, ConfigError, DriveParameters, Wheelset, from_dict, layered, load_config,
                         parse_override, read_input_file)
from .results import Progress, SimulationResult, run_steps
from .timeseries import INDEX, TimeSeries

#: Named arrangements: axles per bogie.
ARRANGEMENTS = {"Bo'Bo'": (2, 2), "Co'Co'": (3, 3), "Bo'Bo'Bo'": (2, 2, 2), "Bo'": (2,), "Co'": (3,)}
LOCOMOTIVE_KEYS = ("arrangement", "car_body_mass", "bogie_mass", "resistance_a", "resistance_b", "resistance_c",
                   "load_transfer", "coupler_height", "pivot_height", "pivot_distance", "bogie_wheelbase")


@dataclass(frozen=True)
class VehicleParameters:
    """A vehicle: the axles per bogie (front first), masses, running resistance, load-transfer geometry
    and one ``DriveParameters`` per driven axle (front first). See docs/vehicle.md for units, defaults.
    Each axle's ``[vehicle]`` section is its share of the vehicle (mass (car body + bogies)/n plus its
    wheelset, resistance / n), so each axle alone is a valid single-drive config."""

    bogies: tuple                      # axles per bogie, front first, e.g. (2, 2)
    axles: tuple                       # DriveParameters per axle, front first
    car_body_mass: float = 60.0e3      # kg
    bogie_mass: float = 15.0e3         # kg per bogie (frame, motors' stators are in the car/bogie mass)
    resistance_a: float = 0.0          # N
    resistance_b: float = 0.0          # N·s/m
    resistance_c: float = 0.0          # N·s²/m²
    load_transfer: bool = False        # the static axle-load transfer under traction
    coupler_height: float = 1.06       # m above rail: the drawbar / coupler (UIC buffer height ≈ 1.06 m)
    pivot_height: float = 0.5          # m above rail: where the bogie passes the traction force to the body
    pivot_distance: float = 10.0       # m between the bogie pivots (first to last)
    bogie_wheelbase: float = 2.8       # m, first to last axle of a bogie
    arrangement: str = ""

    def __post_init__(self):
        if not self.bogies or any(int(n) < 1 for n in self.bogies):
            raise ConfigError(f"locomotive.arrangement = {self.arrangement or list(self.bogies)!r}: no axles; allowed: "
                              f"{', '.join(ARRANGEMENTS)} or a list of axles per bogie, e.g. [2, 2]")
        if len(self.axles) != sum(self.bogies):
            raise ConfigError(f"{len(self.axles)} axle parameter sets for {sum(self.bogies)} axles")
        for key in ("car_body_mass", "bogie_mass", "resistance_a", "resistance_b", "resistance_c"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"locomotive.{key} = {v!r}: must be a number >= 0")
        for key in ("coupler_height", "pivot_height", "pivot_distance", "bogie_wheelbase"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
                raise ConfigError(f"locomotive.{key} = {v!r}: must be a number > 0 [m]")
        V = {round(p.V, 12) for p in self.axles}
        if len(V) != 1:
            raise ConfigError(f"the axles start at different vehicle speeds {sorted(V)} m/s: give track.V (or s0) in "
                              f"the base config, not per axle, so that the vehicle has one initial speed")
        if self.mass <= 0:
            raise ConfigError("the vehicle's mass is zero: give locomotive.car_body_mass or bogie_mass > 0")

    @property
    def n_axles(self) -> int:
        return len(self.axles)

    @property
    def mass(self) -> float:
        """Translational mass [kg]: car body, bogies and every wheelset's mass (``wheelset.m``)."""
        return self.car_body_mass + len(self.bogies) * self.bogie_mass + sum(p.wheelset.m for p in self.axles)

    @property
    def V0(self) -> float:
        return self.axles[0].V

    @property
    def axle_names(self) -> tuple:
        """The drives' names, front first: ``axle1`` … ``axleN``."""
        return tuple(f"axle{i + 1}" for i in range(self.n_axles))

    def to_toml(self) -> str:
        """TOML text of the resolved vehicle, loadable again with :func:`load_vehicle_config`: ``[locomotive]``,
        the front axle's drive sections as the base (``DriveParameters.to_toml``, without its ``[vehicle]``
        share, which the loader derives) and an ``[[axle]]`` table of each other axle's differences from it."""
        loco = {"arrangement": self.arrangement or list(self.bogies),
                **{k: getattr(self, k) for k in LOCOMOTIVE_KEYS if k != "arrangement"}}
        lines = ["# wheelset-drive resolved vehicle; units and sources: docs/vehicle.md, docs/parameters.md", "",
                 "[locomotive]"] + [f"{k} = {json.dumps(v)}" for k, v in loco.items()] + [""]
        base, base_lines = _toml_keys(self.axles[0].to_toml())
        lines += base_lines + [""]
        for i, p in enumerate(self.axles[1:], start=2):
            changed = [f"{k} = {v}" for k, v in _toml_keys(p.to_toml())[0].items() if base.get(k) != v]
            if changed:
                lines += ["[[axle]]", f"index = {i}"] + changed + [""]
        return "\n".join(lines)

    @property
    def simulation(self):
        """The run's ``[simulation]`` settings (h, t_end, output_dt, solver): the front axle's, which every run
        of the vehicle uses."""
        return self.axles[0].simulation

    def _coefficients(self):
        """Per axle: (ΔQ per unit total force F, ΔQ per unit force F_b of its own bogie, its bogie's index),
        from the static moment balances (docs/vehicle.md):

            bogie b (pivot at X_b from the body's centre, forward > 0), axle i at x_i from its pivot:
            ΔP_b = −F·(h_c − h_p)·X_b / Σ X_k²           (car body: drawbar pull at h_c, pivots at h_p)
            ΔQ_i = ΔP_b / n_b − F_b·h_p·x_i / Σ_b x_j²    (bogie: rail forces at 0, pivot at h_p)
        """
        nb = len(self.bogies)
        X = np.linspace(0.5 * self.pivot_distance, -0.5 * self.pivot_distance, nb) if nb > 1 else np.zeros(1)
        sX = float(np.sum(X * X))
        body, bogie, which = [], [], []
        for b, n in enumerate(self.bogies):
            x = np.linspace(0.5 * self.bogie_wheelbase, -0.5 * self.bogie_wheelbase, n) if n > 1 else np.zeros(1)
            sx = float(np.sum(x * x))
            dP = -(self.coupler_height - self.pivot_height) * X[b] / sX if sX > 0 else 0.0
            for xi in x:
                body.append(dP / n)
                bogie.append(-self.pivot_height * xi / sx if sx > 0 else 0.0)
                which.append(b)
        return np.array(body), np.array(bogie), np.array(which)

    def axle_load_changes(self, forces):
        """ΔQ_i [N] of each axle (both wheels together; each wheel takes ΔQ_i/2) for the axles' tractive
        forces ``forces`` (n_axles,) [N], front first."""
        body, bogie, which = self._coefficients()
        forces = np.asarray(forces, dtype=float)
        F = float(forces.sum())
        Fb = np.array([forces[which == b].sum() for b in range(len(self.bogies))])
        return body * F + bogie * Fb[which]


def _toml_keys(text):
    """({"section.key": value text}, the text's lines) of a drive's ``to_toml`` text, without its ``[vehicle]``
    section (a vehicle's drive takes its share of the vehicle from ``[locomotive]``)."""
    keys, lines, section = {}, [], None
    for line in text.splitlines():
        if line.startswith("["):
            section = line.strip("[]")
        if section in (None, "vehicle"):
            continue
        lines.append(line)
        if " = " in line and not line.startswith("#"):
            key, value = line.split(" = ", 1)
            keys[f"{section}.{key}"] = value
    return keys, lines


def parse_arrangement(value):
    """Axles per bogie of ``"Bo'Bo'"``, ``"Co'Co'"``, any ``Bo'`` / ``Co'`` / ``Do'`` sequence, or a list of ints."""
    allowed = (f"{', '.join(repr(a) for a in ARRANGEMENTS)}, another sequence of Bo' / Co' / Do' bogies, or a "
               f"list of axles per bogie, e.g. [2, 2]")
    if isinstance(value, str):
        if value in ARRANGEMENTS:
            return ARRANGEMENTS[value]
        parts = re.findall(r"([BCD])o'", value)
        if parts and "".join(p + "o'" for p in parts) == value.replace(" ", ""):
            return tuple({"B": 2, "C": 3, "D": 4}[p] for p in parts)
        raise ConfigError(f"locomotive.arrangement = {value!r}: unknown; allowed: {allowed}")
    if isinstance(value, (list, tuple)) and all(isinstance(n, int) and not isinstance(n, bool) for n in value):
        if not value or any(n < 1 for n in value) or sum(value) == 0:
            raise ConfigError(f"locomotive.arrangement = {list(value)!r}: zero axles; allowed: {allowed}")
        return tuple(value)
    raise ConfigError(f"locomotive.arrangement = {value!r}: allowed: {allowed}")


def _merge(base, over, where):
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in base.items()}
    for section, values in over.items():
        if not isinstance(values, dict):
            raise ConfigError(f"{where}: {section} = {values!r}: give a table of section keys, e.g. "
                              f"track.adhesion = \"wet\"")
        below = out.get(section, {})
        if not isinstance(below, dict):
            raise ConfigError(f"{where}: the base config's {section} = {below!r} is not a table of section keys")
        out[section] = layered(section, below, values)  # an axle's track.V replaces the base's s0, and back
    return out


def is_vehicle_config(data: dict) -> bool:
    return "locomotive" in data or "axle" in data or (isinstance(data.get("vehicle"), dict)
                                                        and "arrangement" in data["vehicle"])


def vehicle_from_dict(data: dict, overrides=()) -> VehicleParameters:
    """A :class:`VehicleParameters` from a TOML table: ``[locomotive]`` (or ``[vehicle]`` with an
    ``arrangement``), ``[[axle]]`` overrides (``index`` = 1-based axle number, then dotted section keys),
    and the base drive sections. ``overrides``: ``--set section.key=value`` on the base (every axle)."""
    data = dict(data)
    loco = data.pop("locomotive", None)
    if loco is None:
        loco = data.pop("vehicle", None)
    if not isinstance(loco, dict) or "arrangement" not in loco:
        raise ConfigError("a vehicle config needs a [locomotive] section with an arrangement, e.g. "
                          "arrangement = \"Bo'Bo'\"")
    for key in loco:
        if key not in LOCOMOTIVE_KEYS:
            raise ConfigError(f"unknown key locomotive.{key}; allowed: {', '.join(LOCOMOTIVE_KEYS)}")
    if isinstance(data.get("vehicle"), dict) and data["vehicle"]:
        raise ConfigError(f"[vehicle] {data['vehicle']!r} beside [locomotive]: in a vehicle config the masses and the "
                          f"running resistance are the [locomotive] keys car_body_mass, bogie_mass, resistance_a/b/c")
    axle_tables = data.pop("axle", [])
    if not isinstance(axle_tables, list):
        raise ConfigError("axle overrides must be an array of tables: [[axle]] with index = 1, 2, ...")
    for item in overrides:
        section, key, value = parse_override(item)
        if section in ("locomotive", "vehicle"):
            loco[key] = value
        else:
            data.setdefault(section, {})[key] = value
    bogies = parse_arrangement(loco["arrangement"])
    n = sum(bogies)
    per_axle = [{} for _ in range(n)]
    for j, table in enumerate(axle_tables):
        table = dict(table)
        idx = table.pop("index", None)
        if not isinstance(idx, int) or isinstance(idx, bool) or not 1 <= idx <= n:
            raise ConfigError(f"[[axle]] #{j + 1}: index = {idx!r}: must be an axle number 1..{n} (front first)")
        per_axle[idx - 1] = _merge(per_axle[idx - 1], table, f"[[axle]] index = {idx}")
    kwargs = {k: v for k, v in loco.items() if k != "arrangement"}
    defaults = VehicleParameters.__dataclass_fields__

    def number(key):
        v = kwargs.get(key, defaults[key].default)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0:
            raise ConfigError(f"locomotive.{key} = {v!r}: must be a number >= 0")
        return float(v)
    sprung = number("car_body_mass") + len(bogies) * number("bogie_mass")
    axles = []
    for i in range(n):
        merged = _merge(data, per_axle[i], f"axle {i + 1}")
        # each axle's [vehicle] is its share of the vehicle (mass, resistance): a drive config of its own
        m_axle = merged.get("wheelset", {}).get("m", Wheelset().m) if isinstance(merged.get("wheelset"), dict) \
            else Wheelset().m
        merged["vehicle"] = {"mass": sprung / n + float(m_axle) if isinstance(m_axle, (int, float)) else m_axle,
                             "resistance_a": number("resistance_a") / n, "resistance_b": number("resistance_b") / n,
                             "resistance_c": number("resistance_c") / n}
        try:
            axles.append(from_dict(merged))
        except ConfigError as exc:
            raise ConfigError(f"axle {i + 1}: {exc}") from None
    for k, v in kwargs.items():
        if k != "load_transfer" and isinstance(v, int) and not isinstance(v, bool):
            kwargs[k] = float(v)
    if not isinstance(kwargs.get("load_transfer", False), bool):
        raise ConfigError(f"locomotive.load_transfer = {kwargs['load_transfer']!r}: must be true or false")
    return VehicleParameters(bogies=bogies, axles=tuple(axles), arrangement=str(loco["arrangement"]), **kwargs)


def load_vehicle_config(path, overrides=()) -> VehicleParameters:
    text = read_input_file(Path(path)).decode("utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return vehicle_from_dict(data, overrides)


def load_drive_or_vehicle(path, overrides=()) -> DriveParameters | VehicleParameters:
    """A vehicle config's ``VehicleParameters`` (``[locomotive]`` + ``[[axle]]``), or else a drive config's
    ``DriveParameters`` (``load_config``, which also gives the message for a file that is not valid TOML)."""
    try:
        data = tomllib.loads(read_input_file(Path(path)).decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError):
        data = {}
    return vehicle_from_dict(data, overrides) if is_vehicle_config(data) else load_config(path, overrides)


# ----------------------------------------------------------------------------------------------
# The Exudyn builder
# ----------------------------------------------------------------------------------------------
@dataclass
class VehicleItems:
    """What :func:`add_vehicle` added: the drives (front first), the vehicle node and resistance."""

    vehicle: VehicleParameters
    drives: list = field(default_factory=list)
    node: object = None
    resistance: object = None
    symbolic: list = field(default_factory=list)
    sensors: dict = field(default_factory=dict)


def add_vehicle(mbs, vehicle: VehicleParameters, gear="reduced", sensors=True, name="vehicle",
                creep_function="symbolic") -> VehicleItems:
    """Add the whole vehicle to ``mbs``: one vehicle node of the translational mass with its running
    resistance, and a drive per axle (``axle1`` … from the front) pushing it. With
    ``vehicle.load_transfer`` each wheel's load follows the static load transfer of the tractive force at
    the start of every step. No assembly, no solve."""
    from .exudyn_drive import add_drive, add_vehicle_mass, drive_tractive_force
    if not isinstance(vehicle, VehicleParameters):
        raise ConfigError(f"add_vehicle(vehicle={vehicle!r:.60}): must be a VehicleParameters (load_vehicle_config)")
    from .exudyn_drive.items import _drive_name
    for i in range(vehicle.n_axles):  # every name checked before anything is added
        _drive_name(mbs, f"axle{i + 1}")
    base = vehicle.axles[0]
    vp = base.replace(vehicle={"mass": vehicle.mass, "resistance_a": vehicle.resistance_a,
                               "resistance_b": vehicle.resistance_b, "resistance_c": vehicle.resistance_c})
    node, res, uf = add_vehicle_mass(mbs, vp, name=name)
    items = VehicleItems(vehicle=vehicle, node=node, resistance=res, symbolic=[uf])
    loads = [None] * vehicle.n_axles
    if vehicle.load_transfer:
        state = {"t": None, "dQ": np.zeros(vehicle.n_axles)}

        def transfer(mbs, t):
            if state["t"] != t:
                forces = [drive_tractive_force(mbs, d) for d in items.drives]
                state["dQ"] = vehicle.axle_load_changes(forces)
                state["t"] = t
            return state["dQ"]

        for i, p in enumerate(vehicle.axles):
            N0 = (p.wheel_normal_force("l"), p.wheel_normal_force("r"))
            loads[i] = (lambda mbs, t, i=i, N0=N0: (N0[0] + 0.5 * transfer(mbs, t)[i],
                                                    N0[1] + 0.5 * transfer(mbs, t)[i]))
    for p, axle, load in zip(vehicle.axles, vehicle.axle_names, loads):
        items.drives.append(add_drive(mbs, p, gear=gear, vehicle_node=node, sensors=sensors, name=axle,
                                      normal_force=load, creep_function=creep_function))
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
    return T.T @ M @ T, T.T @ K @ T, T.T @ D @ T


def vehicle_timeseries(mbs, items: VehicleItems, data=None):
    """The vehicle's time series (``models.timeseries.vehicle_columns``: ``t``, ``V``, ``x_vehicle``, then
    ``axleK.<column>`` for each drive column but those three, and each drive's wheel loads) from the drives'
    sensors, and each drive's electric energy ∫p_el dt [J], front first. ``data``: the drives' sensor data
    (``sensor_data``), by default what the sensors hold."""
    from .exudyn_drive import timeseries_from_sensors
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
    return TimeSeries.of_vehicle(drives), energies


def simulate_vehicle(vehicle: VehicleParameters, solver="exudyn-rk4", progress=False) -> SimulationResult:
    """Run the vehicle with ``solver`` (one of ``models.parameters.SOLVERS``): a ``SimulationResult`` whose
    time series has the vehicle's columns. Raises ``SimulationDiverged`` with the rows before the first
    non-finite or unphysical state of any drive. ``models.simulate.simulate`` calls it, with the checks
    before the run."""
    if not isinstance(vehicle, VehicleParameters):
        raise ConfigError(f"simulate_vehicle(vehicle={vehicle!r:.60}): must be a VehicleParameters "
                          f"(load_vehicle_config)")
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
                              E_el_drives=tuple(energies))
    if run.failure is None:
        return result
    hint = (" (with exudyn-implicit use track.creep_regularization > 0 or a Polach law: Newton cannot pass the "
            "dry law's jump at zero creep)" if solver == "exudyn-implicit" else "")
    result.keep_physical_rows(lambda k, row: float(run.data[k]["motor"][row, 5]))
    raise result.diverged(f"{solver} vehicle run diverged: {run.failure}{hint}")
