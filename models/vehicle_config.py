"""A rail vehicle's config: ``[locomotive]``, ``[trailing]`` and ``[[axle]]`` read into one
:class:`VehicleParameters` (its masses, static wheel loads and the quasi-static axle-load transfer under
traction), checked before anything is built (docs/vehicle.md). ``models.vehicle`` builds and runs it and
re-exports every name defined here."""
from __future__ import annotations

import json
import math
import os
import re
import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .parameters import (G_ACCEL, ConfigError, ConfigTypeError, DriveParameters, Wheelset, from_dict, layered,
                         load_config, parse_override, read_input_file)
from .parameters.loading import check_overrides
from .vehicle_rods import check_rods, has_rods, masses

#: Named arrangements: axles per bogie.
ARRANGEMENTS = {"Bo'Bo'": (2, 2), "Co'Co'": (3, 3), "Bo'Bo'Bo'": (2, 2, 2), "Bo'": (2,), "Co'": (3,)}
LOCOMOTIVE_KEYS = ("arrangement", "car_body_mass", "bogie_mass", "resistance_a", "resistance_b", "resistance_c",
                   "load_transfer", "coupler_height", "cg_height", "pivot_height", "pivot_distance", "bogie_wheelbase",
                   "wheel_loads", "rod_stiffness", "rod_damping")
#: ``[trailing]``: the train behind the coupler (INTERFACES-20): its mass and Davis resistance.
TRAILING_KEYS = ("mass", "resistance_a", "resistance_b", "resistance_c")
#: ``locomotive.wheel_loads``: where the static wheel loads come from (docs/vehicle.md, "Wheel loads").
WHEEL_LOADS = ("given", "from-mass", "per-axle")
#: The relative mismatch of Σ N_i against the locomotive's weight above which a config is warned about.
LOAD_MISMATCH = 0.01


@dataclass(frozen=True)
class VehicleParameters:
    """A vehicle: the axles per bogie (front first), masses, running resistance, load-transfer geometry,
    the trailing load and one ``DriveParameters`` per driven axle (front first). See docs/vehicle.md for
    units, defaults and sources. Each axle's ``[vehicle]`` section is its share of the vehicle (mass (car
    body + bogies + trailing load)/n plus its wheelset, resistance (locomotive + trailing)/n), so each axle
    alone is a valid single-drive config."""

    bogies: tuple                      # axles per bogie, front first, e.g. (2, 2)
    axles: tuple                       # DriveParameters per axle, front first
    car_body_mass: float = 60.0e3      # kg
    bogie_mass: float = 15.0e3         # kg per bogie (frame, motors' stators are in the car/bogie mass)
    resistance_a: float = 0.0          # N       the locomotive's own running resistance (Davis)
    resistance_b: float = 0.0          # N·s/m
    resistance_c: float = 0.0          # N·s²/m²
    load_transfer: bool = False        # the axle-load transfer under traction
    coupler_height: float = 1.06       # m above rail: the drawbar / coupler (UIC buffer height ≈ 1.06 m)
    cg_height: float = 1.8             # m above rail: the car body's centre of gravity (its inertia acts there)
    pivot_height: float = 0.5          # m above rail: where the bogie passes the traction force to the body
    pivot_distance: float = 10.0       # m between the bogie pivots (first to last)
    bogie_wheelbase: float = 2.8       # m, first to last axle of a bogie
    wheel_loads: str = "given"         # WHEEL_LOADS: where the static wheel loads come from
    trailing_mass: float = 0.0         # kg, [trailing] mass: the train behind the coupler; 0: a solo locomotive
    trailing_resistance_a: float = 0.0  # N       [trailing] Davis resistance of the train
    trailing_resistance_b: float = 0.0  # N·s/m
    trailing_resistance_c: float = 0.0  # N·s²/m²
    arrangement: str = ""
    # the traction rod between each bogie frame and the car body, longitudinal (models.vehicle_rods); assumed,
    # typical values: runs/locomotive_bobo_rods.toml
    rod_stiffness: float | str = "rigid"  # N/m, or "rigid": the bogies rigidly part of the body (one coordinate)
    rod_damping: float = 0.0           # N·s/m (with a rod only)

    def __post_init__(self):
        if not self.bogies or any(int(n) < 1 for n in self.bogies):
            raise ConfigError(f"locomotive.arrangement = {self.arrangement or list(self.bogies)!r}: no axles; allowed: "
                              f"{', '.join(ARRANGEMENTS)} or a list of axles per bogie, e.g. [2, 2]")
        if len(self.axles) != sum(self.bogies):
            raise ConfigError(f"{len(self.axles)} axle parameter sets for {sum(self.bogies)} axles")
        meshed = [i + 1 for i, a in enumerate(self.axles) if a.drivetrain.mesh_stiffness is not None]
        if meshed:  # the vehicle's kernel and its Exudyn assembly carry the rigid gear only (models.gear_mesh)
            raise ConfigError(f"axle {meshed[0]}: drivetrain.mesh_stiffness = "
                              f"{self.axles[meshed[0] - 1].drivetrain.mesh_stiffness!r}: the gear mesh with backlash "
                              f"is built for one drive (wheelset-drive simulate of a drive config), not yet for a "
                              f"vehicle; allowed in a vehicle: the rigid gear (leave mesh_stiffness unset)")
        for key, bound in (("car_body_mass", "> 0 [kg]"), ("bogie_mass", ">= 0 [kg] (0: the bogies' mass lumped "
                                                                          "into the car body)"),
                           ("resistance_a", ">= 0"), ("resistance_b", ">= 0"), ("resistance_c", ">= 0"),
                           ("coupler_height", "> 0 [m]"), ("cg_height", "> 0 [m]"), ("pivot_height", "> 0 [m]"),
                           ("pivot_distance", "> 0 [m]"), ("bogie_wheelbase", "> 0 [m]")):
            _check_number(f"locomotive.{key}", getattr(self, key), bound)
        for key in TRAILING_KEYS:
            _check_number(f"trailing.{key}", getattr(self, "trailing_" + key), ">= 0")
        check_rods(self)
        trailing_res = (self.trailing_resistance_a, self.trailing_resistance_b, self.trailing_resistance_c)
        if self.trailing_mass > 0 and not any(trailing_res):
            raise ConfigError(f"trailing.mass = {self.trailing_mass:g} kg without resistance data: give trailing."
                              f"resistance_a [N], resistance_b [N·s/m] and resistance_c [N·s²/m²] (Davis a + b·V + "
                              f"c·V²), at least one > 0; a train without running resistance is not a train")
        if self.trailing_mass == 0 and any(trailing_res):
            raise ConfigError(f"trailing resistance {trailing_res} without trailing.mass: give trailing.mass > 0 [kg] "
                              f"(the train the resistance belongs to), or add the resistance to locomotive.resistance_a/b/c")
        if self.wheel_loads not in WHEEL_LOADS:
            raise ConfigError(f"locomotive.wheel_loads = {self.wheel_loads!r}: unknown; allowed: "
                              f"{', '.join(repr(w) for w in WHEEL_LOADS)} (docs/vehicle.md)")
        saturation = {getattr(p.motor, "saturation", "linear") for p in self.axles}
        if len(saturation) > 1:  # the vehicle's kernel is compiled for one motor model (electric/jitable.py)
            raise ConfigError(f"the axles' motor.saturation differ ({', '.join(sorted(saturation))}): a vehicle's motors "
                              f"must all be linear or all saturate (each may have its own curve); give "
                              f"motor.saturation in the base config, not per axle")
        V = {round(p.V, 12) for p in self.axles}
        if len(V) != 1:
            raise ConfigError(f"the axles start at different vehicle speeds {sorted(V)} m/s: give track.V (or s0) in "
                              f"the base config, not per axle, so that the vehicle has one initial speed")
        self._check_wheel_loads()

    def _check_wheel_loads(self):
        """``from-mass``: the axles carry the derived loads; ``given``: Σ N_i is the locomotive's weight within
        :data:`LOAD_MISMATCH`, else a :class:`~models.checks.DriveWarning` names both; ``per-axle``: unchecked."""
        if self.wheel_loads == "from-mass":
            for i, (p, Q) in enumerate(zip(self.axles, self.static_wheel_loads())):
                if not (math.isclose(_wheel_Q(p, "l"), Q, rel_tol=1e-12)
                        and math.isclose(_wheel_Q(p, "r"), Q, rel_tol=1e-12)):
                    raise ConfigError(f"locomotive.wheel_loads = \"from-mass\" but axle {i + 1} carries Q = "
                                      f"({_wheel_Q(p, 'l'):g}, {_wheel_Q(p, 'r'):g}) N, not the {Q:g} N "
                                      f"of the masses: build the vehicle with vehicle_from_dict, which derives them")
        if self.wheel_loads != "given":
            return
        weight = self.locomotive_mass * G_ACCEL
        loads = self.wheel_load_sum()
        if abs(loads - weight) > LOAD_MISMATCH * weight:
            from .checks import DriveWarning
            Q = self.static_wheel_loads()
            warnings.warn(
                f"the wheel loads add up to {loads / 1e3:.1f} kN (Σ (wheelset.Q_l + Q_r + wheelset.m·g) over "
                f"{self.n_axles} axles) but the locomotive weighs {weight / 1e3:.1f} kN (m·g, m = "
                f"{self.locomotive_mass / 1e3:g} t of car body, bogies and wheelsets): {loads / weight:.2f}× its "
                f"weight, so the adhesion limit is {loads / weight:.2f}× and the relative load transfer "
                f"{weight / loads:.2f}× what the masses give. Set locomotive.wheel_loads = \"from-mass\" "
                f"(Q = {min(Q):.0f} N per wheel here), correct wheelset.Q, or set locomotive.wheel_loads = "
                f"\"per-axle\" if the loads are meant not to match the mass", DriveWarning, stacklevel=3)

    @property
    def n_axles(self) -> int:
        return len(self.axles)

    @property
    def locomotive_mass(self) -> float:
        """The locomotive's mass [kg]: car body, bogies and every wheelset's mass (``wheelset.m``)."""
        return self.car_body_mass + len(self.bogies) * self.bogie_mass + sum(p.wheelset.m for p in self.axles)

    @property
    def mass(self) -> float:
        """Translational mass of the vehicle node [kg]: the locomotive and the trailing load coupled rigidly to it."""
        return self.locomotive_mass + self.trailing_mass

    @property
    def rods(self) -> bool:
        """Whether the bogies ride on traction rods, each with its own coordinate (``models.vehicle_rods``)."""
        return has_rods(self)

    @property
    def resistance(self) -> tuple:
        """(a, b, c) of the whole train's Davis resistance: the locomotive's and the trailing load's."""
        return (self.resistance_a + self.trailing_resistance_a, self.resistance_b + self.trailing_resistance_b,
                self.resistance_c + self.trailing_resistance_c)

    def static_wheel_loads(self) -> np.ndarray:
        """Per axle, front first, the load Q [N] on each of its wheels from the masses: the car body's weight over
        the pivots in equal shares (its centre of gravity midway; for two bogies that is the static balance, for
        more the equal-springs assumption), each bogie's share and its own weight over its axles in equal
        shares. With ``wheelset.m`` on top (N_i = Q_i + m_ws/2·g) the wheels carry the locomotive's weight."""
        nb = len(self.bogies)
        return np.array([(self.car_body_mass / nb + self.bogie_mass) * G_ACCEL / (2 * n)
                         for n in self.bogies for _ in range(n)])

    def wheel_load_sum(self) -> float:
        """Σ N_i [N] over every wheel: the static wheel loads Q_l + Q_r plus each wheelset's weight."""
        return sum(p.wheel_normal_force("l") + p.wheel_normal_force("r") for p in self.axles)

    @property
    def V0(self) -> float:
        return self.axles[0].V

    @property
    def axle_names(self) -> tuple:
        """The drives' names, front first: ``axle1`` … ``axleN``."""
        return tuple(f"axle{i + 1}" for i in range(self.n_axles))

    def to_toml(self) -> str:
        """TOML text of the resolved vehicle, loadable again with :func:`load_vehicle_config`: ``[locomotive]``,
        ``[trailing]`` (with a trailing load), the front axle's drive sections as the base
        (``DriveParameters.to_toml``, without its ``[vehicle]`` share, which the loader derives, and without
        the wheel loads where they are derived) and an ``[[axle]]`` table of each other axle's differences."""
        rigid = () if self.rods else ("rod_stiffness", "rod_damping")  # a rigid vehicle's text as before the rods
        loco = {"arrangement": self.arrangement or list(self.bogies),
                **{k: getattr(self, k) for k in LOCOMOTIVE_KEYS if k != "arrangement" and k not in rigid}}
        lines = ["# wheelset-drive resolved vehicle; units and sources: docs/vehicle.md, docs/parameters.md", "",
                 "[locomotive]"] + [f"{k} = {json.dumps(v)}" for k, v in loco.items()] + [""]
        if self.trailing_mass > 0:
            lines += ["[trailing]"] + [f"{k} = {json.dumps(getattr(self, 'trailing_' + k))}"
                                       for k in TRAILING_KEYS] + [""]
        skip = ("wheelset.Q", "wheelset.Q_l", "wheelset.Q_r") if self.wheel_loads == "from-mass" else ()
        base, base_lines = _toml_keys(self.axles[0].to_toml(), skip)
        lines += base_lines + [""]
        for i, p in enumerate(self.axles[1:], start=2):
            changed = [f"{k} = {v}" for k, v in _toml_keys(p.to_toml(), skip)[0].items() if base.get(k) != v]
            if changed:
                lines += ["[[axle]]", f"index = {i}"] + changed + [""]
        return "\n".join(lines)

    @property
    def simulation(self):
        """The run's ``[simulation]`` settings (h, t_end, output_dt, solver): the front axle's, which every run
        of the vehicle uses."""
        return self.axles[0].simulation

    def _geometry(self):
        """(X_b: each pivot's distance from the body's centre, forward > 0; x_i: each axle's distance from its
        pivot; each axle's bogie), front first."""
        nb = len(self.bogies)
        X = np.linspace(0.5 * self.pivot_distance, -0.5 * self.pivot_distance, nb) if nb > 1 else np.zeros(1)
        x = np.concatenate([np.linspace(0.5 * self.bogie_wheelbase, -0.5 * self.bogie_wheelbase, n) if n > 1
                            else np.zeros(1) for n in self.bogies])
        which = np.concatenate([np.full(n, b) for b, n in enumerate(self.bogies)])
        return X, x, which

    def _transfer(self, F, F_bogie, R_locomotive, R_trailing):
        """ΔQ_i [N] per axle for the total tractive force ``F``, each bogie's tractive force ``F_bogie`` (by
        bogie), the locomotive's running resistance ``R_locomotive`` and the trailing load's ``R_trailing`` [N];
        each argument enters linearly (the moment balances of :meth:`axle_load_changes`)."""
        X, x, which = self._geometry()
        a = (F - R_locomotive - R_trailing) / self.mass            # the train's acceleration
        Z = R_trailing + self.trailing_mass * a                     # the drawbar pull at h_c
        M_body = (Z * (self.coupler_height - self.pivot_height)
                  + self.car_body_mass * a * (self.cg_height - self.pivot_height))
        sX = float(np.sum(X * X))
        m_ws = np.array([p.wheelset.m for p in self.axles])
        r = np.array([0.5 * (p.wheel_radius("l") + p.wheel_radius("r")) for p in self.axles])
        dQ = np.empty(self.n_axles)
        for b, n_b in enumerate(self.bogies):
            on = which == b
            m_run = self.bogie_mass + float(m_ws[on].sum())         # bogie frame (motors) and its wheelsets
            P_b = F_bogie[b] - R_locomotive * n_b / self.n_axles - m_run * a
            M_bogie = P_b * self.pivot_height + m_run * a * float(r[on].mean())
            if sX == 0.0:  # one bogie under the body: the pivot passes the body's moment on
                M_bogie += M_body
            dP = -M_body * X[b] / sX if sX > 0 else 0.0
            sx = float(np.sum(x[on] ** 2))
            dQ[on] = dP / n_b - (M_bogie * x[on] / sx if sx > 0 else 0.0)
        return dQ

    def axle_load_changes(self, forces, R_locomotive=0.0, R_trailing=0.0):
        """ΔQ_i [N] of each axle (both wheels together; each wheel takes ΔQ_i/2) for the axles' tractive
        forces ``forces`` (n_axles,) [N], front first, and the running resistances [N] of the locomotive and
        of the trailing load at the current speed. Quasi-static: the train accelerates at
        a = (F − R_loco − R_trail)/m (m = :attr:`mass`, F = Σ forces), and d'Alembert's inertia forces act at
        their centres of gravity. The moment balances (docs/vehicle.md), heights above the rail:

            drawbar pull      Z   = R_trail + m_trail·a                      at the coupler, h_c
            car body (mass m_c, inertia at h_cg), about the pivots' height h_p, pivots at X_b (forward > 0):
                Σ X_b·ΔP_b = −M_c,  M_c = Z·(h_c − h_p) + m_c·a·(h_cg − h_p),  ΔP_b = −M_c·X_b / Σ X_k²
            bogie b with its n_b wheelsets (frame, motors and wheelsets: m_b' = m_b + Σ m_ws, inertia at the
            axle height r̄; the locomotive's resistance at the rail, R_loco/n per axle), axles at x_i from
            its pivot, about the rail below its pivot:
                P_b = F_b − R_loco·n_b/n − m_b'·a                          (the pivot's pull on the body)
                Σ x_i·ΔQ_i = −M_b,  M_b = P_b·h_p + m_b'·a·r̄,  ΔQ_i = ΔP_b/n_b − M_b·x_i / Σ x_j²

        Together Σ ΔQ_i = 0 and Σ (X_b + x_i)·ΔQ_i = −(Z·h_c + m_c·a·h_cg + Σ_b m_b'·a·r̄_b): the rail loads
        balance the drawbar pull and every inertia force at its own height, whatever h_p. Neglected: the pitch
        of the body and bogies (quasi-static), the rotating parts' angular-momentum change (for an axle and
        its motor ≈ I_red·a/r, under 0.1 % of F·h_c), the aerodynamic part of R_loco acting above the rail, the
        bogie frame's centre of gravity off the axle height. With one bogie its pivot carries the body's
        moment; with more than two bogies the body's reactions are linear in X_b (equal secondary springs)."""
        forces = np.asarray(forces, dtype=float)
        which = self._geometry()[2]
        F_bogie = np.array([forces[which == b].sum() for b in range(len(self.bogies))])
        return self._transfer(float(forces.sum()), F_bogie, R_locomotive, R_trailing)

    def transfer_coefficients(self):
        """(C, which): ΔQ_i = C[i, 0]·F + C[i, 1]·F_b(i) + C[i, 2]·R_loco + C[i, 3]·R_trail, the form the
        reference kernel evaluates every step (``models.kernels``); each column is :meth:`_transfer` of one
        unit input, exact since each input enters linearly."""
        nb = len(self.bogies)
        which = self._geometry()[2]
        zero = np.zeros(nb)
        C = np.column_stack([self._transfer(1.0, zero, 0.0, 0.0), self._transfer(0.0, np.ones(nb), 0.0, 0.0),
                             self._transfer(0.0, zero, 1.0, 0.0), self._transfer(0.0, zero, 0.0, 1.0)])
        return C, which

    def running_resistances(self, V):
        """(R_loco, R_trail) [N] at the speed V: each Davis resistance, regularized at rest as the vehicle
        node's (``models.contact.running_resistance``)."""
        from .contact import running_resistance
        v_min = self.axles[0].track.creep_speed_min
        return (running_resistance(V, self.resistance_a, self.resistance_b, self.resistance_c, v_min),
                running_resistance(V, self.trailing_resistance_a, self.trailing_resistance_b,
                                   self.trailing_resistance_c, v_min))


def _wheel_Q(p, side):
    """The static load Q [N] of wheel ``side`` of drive ``p`` (``wheelset.Q_l``/``Q_r`` or ``Q``)."""
    own = p.wheelset.Q_l if side == "l" else p.wheelset.Q_r
    return float(p.wheelset.Q if own is None else own)


def _check_number(name, v, bound):
    """Refuse ``v`` unless a finite number satisfying ``bound`` ("> 0 …" or ">= 0 …"), naming ``name``."""
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    if not ok or (v <= 0 if bound.startswith(">") and not bound.startswith(">=") else v < 0):
        raise ConfigError(f"{name} = {v!r}: must be a number {bound}")


def _toml_keys(text, skip=()):
    """({"section.key": value text}, the text's lines) of a drive's ``to_toml`` text, without its ``[vehicle]``
    section (a vehicle's drive takes its share of the vehicle from ``[locomotive]``) and the ``skip`` keys."""
    keys, lines, section = {}, [], None
    for line in text.splitlines():
        if line.startswith("["):
            section = line.strip("[]")
        if section in (None, "vehicle"):
            continue
        if " = " in line and not line.startswith("#"):
            key, value = line.split(" = ", 1)
            if f"{section}.{key}" in skip:
                continue
            keys[f"{section}.{key}"] = value
        lines.append(line)
    return keys, lines


MAX_AXLES_PER_BOGIE = 4  # Do', the longest bogie built (four-axle bogies of heavy freight locomotives)
MAX_DRIVEN_AXLES = 16    # two-section heavy-haul locomotives (e.g. 2 × Co'Co') with room; one compiled vehicle


def parse_arrangement(value):
    """Axles per bogie of ``"Bo'Bo'"``, ``"Co'Co'"``, any ``Bo'`` / ``Co'`` / ``Do'`` sequence, or a list of ints."""
    allowed = (f"{', '.join(repr(a) for a in ARRANGEMENTS)}, another sequence of Bo' / Co' / Do' bogies, or a "
               f"list of axles per bogie, e.g. [2, 2]")
    if isinstance(value, str):
        if value in ARRANGEMENTS:
            return ARRANGEMENTS[value]
        parts = re.findall(r"([BCD])o'", value)
        if parts and "".join(p + "o'" for p in parts) == value.replace(" ", ""):
            return _within_limits(tuple({"B": 2, "C": 3, "D": 4}[p] for p in parts), value)
        raise ConfigError(f"locomotive.arrangement = {value!r:.80}: unknown; allowed: {allowed}")
    if isinstance(value, (list, tuple)) and all(isinstance(n, int) and not isinstance(n, bool) for n in value):
        if not value or any(n < 1 for n in value) or sum(value) == 0:
            raise ConfigError(f"locomotive.arrangement = {list(value)!r:.80}: zero axles; allowed: {allowed}")
        return _within_limits(tuple(value), value)
    raise ConfigError(f"locomotive.arrangement = {value!r:.80}: allowed: {allowed}")


def _within_limits(bogies, value):
    """Refuse an arrangement beyond :data:`MAX_AXLES_PER_BOGIE` / :data:`MAX_DRIVEN_AXLES` before any compile."""
    if max(bogies) > MAX_AXLES_PER_BOGIE or sum(bogies) > MAX_DRIVEN_AXLES:
        raise ConfigError(f"locomotive.arrangement = {value!r:.80}: {sum(bogies)} axles, at most {max(bogies)} on a "
                          f"bogie; allowed: 1..{MAX_AXLES_PER_BOGIE} axles per bogie and 1..{MAX_DRIVEN_AXLES} driven "
                          f"axles in one vehicle (a longer train: several vehicles, or the [trailing] load)")
    return bogies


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
    ``arrangement``), ``[trailing]`` (the train behind the coupler), ``[[axle]]`` overrides (``index`` =
    1-based axle number, then dotted section keys), and the base drive sections. ``overrides``: ``--set
    section.key=value`` on the base (every axle), ``locomotive.key=value`` / ``trailing.key=value`` on the
    vehicle. With ``locomotive.wheel_loads = "from-mass"`` each axle's ``wheelset.Q`` is derived from the
    masses (:meth:`VehicleParameters.static_wheel_loads`) and giving it too is refused."""
    data = dict(data)
    loco = data.pop("locomotive", None)
    if loco is None:
        loco = data.pop("vehicle", None)
    if not isinstance(loco, dict) or "arrangement" not in loco:
        import difflib
        near = difflib.get_close_matches("locomotive", [k for k in data if isinstance(k, str)], n=1, cutoff=0.6)
        raise ConfigError("a vehicle config needs a [locomotive] section with an arrangement, e.g. "
                          "arrangement = \"Bo'Bo'\"" + (f"; it has [{near[0]}]: did you mean [locomotive]?" if near
                                                       and near[0] != "locomotive" else ""))
    loco = dict(loco)
    trailing = data.pop("trailing", {})
    if not isinstance(trailing, dict):
        raise ConfigError(f"trailing = {trailing!r}: must be a table [trailing] with {', '.join(TRAILING_KEYS)}")
    trailing = dict(trailing)
    if isinstance(data.get("vehicle"), dict) and data["vehicle"]:
        raise ConfigError(f"[vehicle] {data['vehicle']!r} beside [locomotive]: in a vehicle config the masses and the "
                          f"running resistance are the [locomotive] keys car_body_mass, bogie_mass, resistance_a/b/c")
    axle_tables = data.pop("axle", [])
    if not isinstance(axle_tables, list):
        raise ConfigError(f"axle = {axle_tables!r:.60}: the axle overrides must be an array of tables: [[axle]] with "
                          f"index = 1, 2, ...")
    for item in overrides:
        section, key, value = parse_override(item)
        if section == "axle":
            raise ConfigError(f"--set {item!r}: the [[axle]] tables are a list, not set by --set; a key for every "
                              f"axle: --set section.key=value (e.g. track.adhesion=wet); one axle's: its [[axle]] "
                              f"table in the file")
        target = {"locomotive": loco, "vehicle": loco, "trailing": trailing}.get(section)
        if target is not None:
            target[key] = value
        else:
            data.setdefault(section, {})[key] = value
    for section, table, allowed in (("locomotive", loco, LOCOMOTIVE_KEYS), ("trailing", trailing, TRAILING_KEYS)):
        for key in table:
            if key not in allowed:
                raise ConfigError(f"unknown key {section}.{key}; allowed: {', '.join(allowed)}")
    if trailing and "mass" not in trailing:
        raise ConfigError(f"[trailing] {trailing!r} without mass: give trailing.mass [kg] (the train behind the "
                          f"coupler), or leave [trailing] out for a solo locomotive")
    if trailing:
        _check_number("trailing.mass", trailing["mass"], ">= 0 [kg]")
    if trailing and not any(k in trailing for k in TRAILING_KEYS[1:]):
        raise ConfigError(f"trailing.mass = {trailing['mass']!r} without resistance data: give trailing.resistance_a "
                          f"[N], resistance_b [N·s/m] and resistance_c [N·s²/m²] (Davis a + b·V + c·V²)")
    bogies = parse_arrangement(loco["arrangement"])
    n = sum(bogies)
    per_axle = [{} for _ in range(n)]
    seen = {}
    for j, table in enumerate(axle_tables):
        if not isinstance(table, dict):
            raise ConfigError(f"[[axle]] #{j + 1} = {table!r:.60}: must be a table with index = 1..{n} and section keys")
        table = dict(table)
        idx = table.pop("index", None)
        if not isinstance(idx, int) or isinstance(idx, bool) or not 1 <= idx <= n:
            raise ConfigError(f"[[axle]] #{j + 1}: index = {idx!r}: must be an axle number 1..{n} (front first)")
        if idx in seen:
            raise ConfigError(f"[[axle]] #{j + 1}: index = {idx} is given twice (also [[axle]] #{seen[idx]}); give "
                              f"each axle's differences in one [[axle]] table")
        seen[idx] = j + 1
        per_axle[idx - 1] = _merge(per_axle[idx - 1], table, f"[[axle]] index = {idx}")
    kwargs = {k: v for k, v in loco.items() if k != "arrangement"}
    kwargs.update({"trailing_" + k: v for k, v in trailing.items()})
    defaults = VehicleParameters.__dataclass_fields__

    def number(key):
        v = kwargs.get(key, defaults[key].default)
        where = key.replace("trailing_", "trailing.") if key.startswith("trailing_") else f"locomotive.{key}"
        _check_number(where, v, ">= 0")
        return float(v)
    wheel_loads = kwargs.get("wheel_loads", defaults["wheel_loads"].default)
    if wheel_loads not in WHEEL_LOADS:
        raise ConfigError(f"locomotive.wheel_loads = {wheel_loads!r}: unknown; allowed: "
                          f"{', '.join(repr(w) for w in WHEEL_LOADS)} (docs/vehicle.md)")
    sprung = number("car_body_mass") + len(bogies) * number("bogie_mass")
    carried = sprung + number("trailing_mass")
    resistance = {k: (number(k) + number("trailing_" + k)) / n for k in ("resistance_a", "resistance_b", "resistance_c")}
    which = [b for b, nb in enumerate(bogies) for _ in range(nb)]
    axles = []
    for i in range(n):
        merged = _merge(data, per_axle[i], f"axle {i + 1}")
        if wheel_loads == "from-mass":
            merged["wheelset"] = _derived_loads(merged.get("wheelset", {}), i, which[i], bogies,
                                                number("car_body_mass"), number("bogie_mass"))
        # each axle's [vehicle] is its share of the vehicle (mass, resistance): a drive config of its own
        m_axle = merged.get("wheelset", {}).get("m", Wheelset().m) if isinstance(merged.get("wheelset"), dict) \
            else Wheelset().m
        merged["vehicle"] = {"mass": carried / n + float(m_axle) if isinstance(m_axle, (int, float)) else m_axle,
                             **resistance}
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


def _derived_loads(wheelset, i, bogie, bogies, car_body_mass, bogie_mass):
    """Axle ``i``'s ``[wheelset]`` table with Q from the masses (``wheel_loads = "from-mass"``), refusing a Q
    given too (the one source of the loads)."""
    if not isinstance(wheelset, dict):
        return wheelset  # from_dict names the wrong type
    given = [k for k in ("Q", "Q_l", "Q_r") if k in wheelset]
    if given:
        raise ConfigError(f"axle {i + 1}: wheelset.{given[0]} = {wheelset[given[0]]!r} given, but locomotive."
                          f"wheel_loads = \"from-mass\" derives the wheel loads from the masses: remove wheelset."
                          f"{given[0]}, or set wheel_loads = \"given\" (checked against the mass) or \"per-axle\"")
    Q = (car_body_mass / len(bogies) + bogie_mass) * G_ACCEL / (2 * bogies[bogie])
    return {**wheelset, "Q": Q}


def read_vehicle_toml(path, _seen=()) -> dict:
    """The TOML table of a vehicle config at ``path``, with its ``extends = "other.toml"`` resolved (a path
    relative to this file): the other file's table, this file's sections merged over it key by key, its
    ``[[axle]]`` tables after the other's. So a scenario names the locomotive it runs (e.g. a train's run-up
    extends the locomotive's file) instead of repeating it."""
    path = Path(path)
    try:
        data = tomllib.loads(read_input_file(path).decode("utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"config file {str(path)!r} is not UTF-8 (byte {exc.object[exc.start:exc.start + 1]!r} at "
                          f"offset {exc.start}); TOML must be UTF-8, save it with that encoding") from None
    base = data.pop("extends", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ConfigError(f"{path}: extends = {base!r}: must be the path of a vehicle config, e.g. "
                          f"extends = \"traxx_f140.toml\"")
    target = (path.parent / base).resolve()
    if target in _seen or target == path.resolve():
        raise ConfigError(f"{path}: extends = {base!r} comes back to a file it extends: a loop")
    if not target.is_file():
        raise ConfigError(f"{path}: extends = {base!r}: no such file ({target})")
    out = read_vehicle_toml(target, (*_seen, path.resolve()))
    for key, value in data.items():
        if key == "axle" and isinstance(value, list):
            out["axle"] = list(out.get("axle", [])) + value
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


def load_vehicle_config(path, overrides=()) -> VehicleParameters:
    """The vehicle config at ``path`` (``[locomotive]`` + ``[[axle]]``, or ``extends`` of one), with ``--set``
    style ``overrides``."""
    _check_path(path, "load_vehicle_config")
    check_overrides(overrides, "load_vehicle_config")
    data = read_vehicle_toml(path)
    if not is_vehicle_config(data):
        raise ConfigError(f"{str(path)!r} is a drive's config (no [locomotive] section, no [[axle]] tables): a vehicle "
                          f"config is needed here (e.g. runs/locomotive_bobo.toml); a drive runs with simulate")
    return vehicle_from_dict(data, overrides)


def _check_path(path, where):
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigTypeError(f"{where}(path={path!r:.60}): a {type(path).__name__}; must be a str or pathlib.Path "
                              f"of a TOML file")


def load_drive_or_vehicle(path, overrides=()) -> DriveParameters | VehicleParameters:
    """A vehicle config's ``VehicleParameters`` (``[locomotive]`` + ``[[axle]]``, or ``extends`` of one), or
    else a drive config's ``DriveParameters`` (``load_config``, which also gives the message for a file that
    is not valid TOML)."""
    _check_path(path, "load_drive_or_vehicle")
    try:
        data = tomllib.loads(read_input_file(Path(path)).decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError):
        data = {}
    if "extends" in data:
        data = read_vehicle_toml(path)
    return vehicle_from_dict(data, overrides) if is_vehicle_config(data) else load_config(path, overrides)


