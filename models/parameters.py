"""The drive's one parameter type, :class:`DriveParameters`, loaded from TOML and validated.

Every parameter carries its unit and source here (and in ``electric.InductionMotor`` for the motor).
"paper" means ``shared/paper/self-excited-torsional-vibrations.md``; "MODEL-NOTES" means the project's
reading of it, repeated in ``docs/parameters.md``.

TOML layout (all keys optional; a missing key takes its default)::

    [motor]       Rs Rr Lm Ls Lr pole_pairs U f_supply
    [drivetrain]  I_s I_z I_g I_kl I_kr k1 c1 k2 c2 k3 c3 chi
    [wheelset]    r Q m r_l r_r Q_l Q_r
    [track]       adhesion adhesion_l adhesion_r V s0 relaxation_length creep_regularization
                  creep_speed_min patches
    [vehicle]     mass resistance_a resistance_b resistance_c
    [supply]      kind u_dc modulation_limit T_s psi_r_ref alpha_c i_max k_comp current_controller
                  sampling_correction pwm f_sw
    [control]     T_demand ramp_rate T_max speed_control speed_feedback v_ref kp_speed ki_speed
                  antislip creep_threshold accel_threshold reduce_rate recover_rate k_min V_min
    [simulation]  t_end h output_dt solver
    [initial]     twist0 currents state
"""
from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import numbers
import os
import stat
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from electric import InductionMotor, SupplyFOC, TractionControl

from .adhesion import ADHESION_NAMES, EQ4_SETS, POLACH_SETS, Eq4Law, PolachLaw

G_ACCEL = 9.81  # m/s², gravitational acceleration used in Eq. (2)
SOLVERS = ("reference", "exudyn-rk4", "exudyn-implicit")
INITIAL_CURRENTS = ("zero", "steady-state")
INITIAL_STATES = ("synchronous", "operating-point", "rolling")


class ConfigError(ValueError):
    """A parameter, config key or value that is not allowed. The message names it, its value and what
    is allowed."""


class ConfigTypeError(ConfigError, TypeError):
    """A parameter or argument of the wrong type (``Drivetrain(k2=True)``, ``load_config(3)``): both a
    :class:`ConfigError` and a ``TypeError``; the message names it, its value and the allowed types."""


@functools.lru_cache(maxsize=None)  # per annotation string: a stability map builds thousands of parameter sets
def _allowed_types(annotation: str):
    """The runtime check of a section field's annotation (the modules use postponed annotations, so
    they are strings): ``"float"`` → a real number (not a bool), ``"float | None"`` → also None,
    ``"int"`` → an integer, ``"str"`` → a string; anything else (``object``, ``tuple``) is checked by
    the section's own validation. Returns (predicate, description) or None."""
    parts = {a.strip() for a in str(annotation).split("|")}
    optional = "None" in parts
    parts.discard("None")
    if parts == {"float"}:
        def ok(v):
            return isinstance(v, numbers.Real) and not isinstance(v, bool)
        what = "a number (int or float, not a bool)"
    elif parts == {"int"}:
        def ok(v):
            return isinstance(v, numbers.Integral) and not isinstance(v, bool)
        what = "an integer (not a bool)"
    elif parts == {"str"}:
        def ok(v):
            return isinstance(v, str)
        what = "a string"
    else:
        return None
    if optional:
        return (lambda v: v is None or ok(v)), what + " or None (left out)"
    return ok, what


def check_field_types(section: str, obj) -> None:
    """Refuse a field of the dataclass ``obj`` (a section ``[section]``) whose value does not match its
    annotation, e.g. ``Drivetrain(k2=True)`` or ``Simulation(h="1e-4")``: one generic check for every
    section, read from the dataclass fields."""
    for f, (ok, what) in _type_rules(type(obj)):
        value = getattr(obj, f.name)
        if not ok(value):
            default = f"; default {f.default!r}" if f.default is not dataclasses.MISSING else ""
            raise ConfigTypeError(f"{section}.{f.name} = {value!r} ({type(value).__name__}): must be {what}"
                                  f"{default}")


@functools.lru_cache(maxsize=None)
def _type_rules(cls):
    """(field, (predicate, description)) of the init fields of section ``cls`` that have a type rule."""
    return tuple((f, rule) for f in dataclasses.fields(cls) if f.init
                 for rule in [_allowed_types(f.type)] if rule is not None)


class _Checked:
    """Mixin of the parameter sections: the field types are checked on construction."""

    def __post_init__(self):
        name = next((n for n, c in SECTIONS.items() if c is type(self)), type(self).__name__.lower())
        check_field_types(name, self)


@dataclass(frozen=True)
class Drivetrain(_Checked):
    """Mechanical drivetrain, Eq. (1) and Fig. 1.

    =====  ========  ========  =======================================================================
    name   unit      default   description and source
    =====  ========  ========  =======================================================================
    I_s    kg·m²     2.1       motor rotor inertia, paper Table 2
    I_z    kg·m²     20.2      pinion (driven clutch half and pinion) inertia, paper Table 2
    I_g    kg·m²     43        gear wheel on the axle, paper Table 2
    I_kl   kg·m²     78        left wheel, paper Table 2
    I_kr   kg·m²     78        right wheel, paper Table 2
    k1     Nm/rad    3e6       disc clutch stiffness, paper Sec. 3 ("3000 kNm")
    c1     Nms/rad   100       disc clutch damping, paper Sec. 3 ("Ns/m" is a unit typo, MODEL-NOTES)
    k2     Nm/rad    6.9e7     left axle half stiffness, paper Sec. 3 (G·J/L would give ≈ 6.9e6)
    c2     Nms/rad   50        left axle half damping, paper Table 2
    k3     Nm/rad    6.9e7     right axle half stiffness, paper Sec. 3
    c3     Nms/rad   50        right axle half damping, paper Table 2
    chi    –         0.16      gear ratio, gear angle = chi · pinion angle, paper Table 2 (text: 1:6)
    =====  ========  ========  =======================================================================
    """

    I_s: float = 2.1
    I_z: float = 20.2
    I_g: float = 43.0
    I_kl: float = 78.0
    I_kr: float = 78.0
    k1: float = 3.0e6
    c1: float = 100.0
    k2: float = 6.9e7
    c2: float = 50.0
    k3: float = 6.9e7
    c3: float = 50.0
    chi: float = 0.16


@dataclass(frozen=True)
class Wheelset(_Checked):
    """Wheelset, Eq. (2)–(3), per wheel (the paper writes μ_i(s_i) and m_i: each wheel has its own).

    =====  ====  =======  ==========================================================================
    name   unit  default  description and source
    =====  ====  =======  ==========================================================================
    r      m     0.46     wheel rolling radius of both wheels: assumed (not in the paper), a 920 mm
                          new wheel
    Q      N     40e3     normal load imposed on each wheel, paper Sec. 3
    m      kg    1500     wheelset mass, paper Sec. 3; each wheel carries m/2 (MODEL-NOTES 5)
    r_l    m     –        left wheel's radius, overrides r (worn wheels differ by a few mm)
    r_r    m     –        right wheel's radius, overrides r
    Q_l    N     –        load on the left wheel, overrides Q
    Q_r    N     –        load on the right wheel, overrides Q
    press_fit_slip_torque  Nm  1e5  the torque at which a wheel turns on its press fit, for the report's
                          axle-torque ratio. Assumed, an order of magnitude: the holding torque of a
                          press fit is about its final press-in force times half the seat diameter
                          (friction and contact pressure are the same; e.g. Appl. Sci. 11 (2021) 8862),
                          ~1000 kN × 0.1 m for a 0.2 m seat. Set it from the wheelset's press-fit record
    =====  ====  =======  ==========================================================================

    The wheel normal force is N_i = Q_i + (m/2)·g (MODEL-NOTES 5).
    """

    r: float = 0.46
    Q: float = 40.0e3
    m: float = 1500.0
    r_l: float | None = None
    r_r: float | None = None
    Q_l: float | None = None
    Q_r: float | None = None
    press_fit_slip_torque: float = 1.0e5


@dataclass(frozen=True)
class Track(_Checked):
    """Track, contact and vehicle speed (the contact model: ``models.contact``, ``docs/contact.md``).

    ====================  ====  =======  =============================================================
    name                  unit  default  description and source
    ====================  ====  =======  =============================================================
    adhesion              –     "dry"    law of both wheels: "dry" | "wet" (paper Eq. 4, Table 1) |
                                         "polach-dry" | "polach-wet" (Polach 2005) | an inline table
                                         {a, b_c, d, e, f} for Eq. (4) or {mu0, A, B, kA, kS[, a, b,
                                         G, c11]} for Polach's law
    adhesion_l            –     –        left wheel's law, overrides adhesion (same forms)
    adhesion_r            –     –        right wheel's law, overrides adhesion
    V                     m/s   –        vehicle speed: constant, or the initial speed with a
                                         vehicle mass (MODEL-NOTES 6)
    s0                    –     0.2      nominal creep instead of V: V = r̄·χ·ω_e/p / (1 + s0), r̄
                                         the mean wheel radius. Assumed: on the falling branch of
                                         the dry curve, where self-excitation occurs
    relaxation_length     m     0        L of the creep-force lag (L/V)·dT/dt + T = r·μ·N; 0: the
                                         instantaneous law (the paper). Measured: a few mm
                                         (docs/contact.md)
    creep_regularization  –     0        s_r: for |s| < s_r every law is μ(s_r)·s/s_r, linear
                                         through zero; 0: the law as printed (the paper)
    creep_speed_min       m/s   0.1      the creep's denominator is max(|V|, creep_speed_min), so
                                         that a start from standstill is defined; it does not act
                                         above that speed. Assumed
    patches               –     []       adhesion along the track: a list of {start [m], length
                                         [m], adhesion, wheels = "both" | "left" | "right"}; on a
                                         patch the given wheels run on its law. The vehicle
                                         position is 0 at t = 0
    ====================  ====  =======  =============================================================

    Give V or s0, not both.
    """

    adhesion: object = "dry"
    adhesion_l: object = None
    adhesion_r: object = None
    V: float | None = None
    s0: float | None = 0.2
    relaxation_length: float = 0.0
    creep_regularization: float = 0.0
    creep_speed_min: float = 0.1
    patches: tuple = ()


@dataclass(frozen=True)
class Vehicle(_Checked):
    """The vehicle the drive pulls: m_v·dV/dt = Σ T_i/r_i − (a + b·V + c·V²) (Davis form).

    ============  ========  =======  ================================================================
    name          unit      default  description and source
    ============  ========  =======  ================================================================
    mass          kg        0        vehicle mass per driven wheelset; 0: V constant, an infinitely
                                     heavy vehicle (the paper)
    resistance_a  N         0        running resistance, constant term (Davis; bearings, rolling)
    resistance_b  N·s/m     0        term proportional to V (flange and track losses)
    resistance_c  N·s²/m²   0        term proportional to V² (aerodynamic drag)
    ============  ========  =======  ================================================================

    The constant term acts against the motion and is regularized below ``track.creep_speed_min``
    (a·V/creep_speed_min there) so that a vehicle at rest stays at rest (docs/contact.md).
    """

    mass: float = 0.0
    resistance_a: float = 0.0
    resistance_b: float = 0.0
    resistance_c: float = 0.0


@dataclass(frozen=True)
class Simulation(_Checked):
    """Time integration.

    =========  ====  ===========  ==================================================================
    name       unit  default      description and source
    =========  ====  ===========  ==================================================================
    t_end      s     1.0          duration t_k of Eq. (7): assumed, long enough for the limit cycle
    h          s     1e-4         fixed step of RK4, the paper's method (MODEL-NOTES, time scales)
    output_dt  s     5e-4         time-series sampling; a whole multiple of h
    solver     –     "reference"  "reference" | "exudyn-rk4" | "exudyn-implicit"
    =========  ====  ===========  ==================================================================
    """

    t_end: float = 1.0
    h: float = 1.0e-4
    output_dt: float = 5.0e-4
    solver: str = "reference"


@dataclass(frozen=True)
class Initial(_Checked):
    """Initial state (issue 2): all angles 0 except φ3 = +twist0/2, φ4 = −twist0/2; rotor and pinion
    at synchronous speed ω_e/p; wheels at χ·ω_e/p; all currents 0.

    ========  ====  ========  =======================================================================
    name      unit  default   description and source
    ========  ====  ========  =======================================================================
    twist0    rad   1e-4      initial wheel-to-wheel twist φ3 − φ4 that seeds the axle mode: assumed
    currents  –     "zero"    "zero": the motor is switched on to the line at t = 0 (a
                              direct-on-line transient); "steady-state": the currents start at the
                              equivalent-circuit steady state of the initial (synchronous) rotor
                              speed, i.e. the machine is already magnetised
    state     –     "synchronous"  "synchronous": speeds and angles as above; "operating-point": every
                              state at the drive's steady operating point (``models.steady_state``),
                              the twist seed added on top; currents must then stay "zero" (the
                              default); "rolling": every part turning with the vehicle, the wheels
                              at V/r_i (no creep; a start from standstill has everything at rest)
    ========  ====  ========  =======================================================================
    """

    twist0: float = 1.0e-4
    currents: str = "zero"
    state: str = "synchronous"


SUPPLY_KINDS = ("line", "foc")


@dataclass(frozen=True)
class Supply(SupplyFOC):
    """The motor's supply (``[supply]``): ``kind = "line"`` is Eq. (5) as printed, a fixed-amplitude,
    fixed-frequency sinusoid direct on line (the paper; the default). ``kind = "foc"`` is an inverter
    with rotor-flux-oriented current control, sampled at ``T_s`` with a zero-order hold and a one-sample
    computation delay; its parameters (units, defaults, sources) are those of
    :class:`electric.SupplyFOC`, documented in ``docs/foc.md``; they are ignored with ``kind = "line"``.

    ====  ====  ========  ========================================================================
    name  unit  default   description and source
    ====  ====  ========  ========================================================================
    kind  –     "line"    "line" (paper Eq. 5) | "foc" (paper Sec. 2 names field-oriented control)
    ====  ====  ========  ========================================================================
    """

    kind: str = "line"

    def __post_init__(self):
        check_field_types("supply", self)
        if self.kind not in SUPPLY_KINDS:
            raise ValueError(f"supply.kind = {self.kind!r}: allowed: {', '.join(map(repr, SUPPLY_KINDS))}")
        super().__post_init__()


@dataclass(frozen=True)
class Control(TractionControl):
    """Traction control above the FOC (``[control]``, used with ``supply.kind = "foc"``): a torque
    demand with a ramp, an optional speed controller, anti-slip. The parameters (units, defaults,
    sources) are those of :class:`electric.TractionControl` (``docs/foc.md``), except the wheel radius,
    which is the wheelset's mean radius. The measured wheel speed is χ·ω_motor (a motor-mounted speed
    sensor, as in most traction drives); the vehicle speed is the model's V (an ideal reference speed).
    """

    def __post_init__(self):
        check_field_types("control", self)
        super().__post_init__()


SECTIONS = {"motor": InductionMotor, "drivetrain": Drivetrain, "wheelset": Wheelset, "track": Track,
            "vehicle": Vehicle, "supply": Supply, "control": Control, "simulation": Simulation,
            "initial": Initial}


#: Fields a section has but a config does not set: derived from other sections.
_DERIVED = {Control: ("wheel_radius",)}


@functools.lru_cache(maxsize=None)
def _fields(cls):
    return tuple(f.name for f in dataclasses.fields(cls) if f.init and f.name not in _DERIVED.get(cls, ()))


@functools.lru_cache(maxsize=None)
def _defaults(cls):
    return {f.name: f.default for f in dataclasses.fields(cls)}


@dataclass(frozen=True)
class DriveParameters:
    """The complete, validated parameter set of one drive run. Build it with :func:`load_config`,
    :func:`from_dict`, or ``DriveParameters()`` for the defaults."""

    motor: InductionMotor = field(default_factory=InductionMotor)
    drivetrain: Drivetrain = field(default_factory=Drivetrain)
    wheelset: Wheelset = field(default_factory=Wheelset)
    track: Track = field(default_factory=Track)
    vehicle: Vehicle = field(default_factory=Vehicle)
    supply: Supply = field(default_factory=Supply)
    control: Control = field(default_factory=Control)
    simulation: Simulation = field(default_factory=Simulation)
    initial: Initial = field(default_factory=Initial)

    def __post_init__(self):
        for name, cls in SECTIONS.items():
            value = getattr(self, name)
            if not isinstance(value, cls):
                raise ConfigTypeError(f"DriveParameters({name}={value!r}): must be a {cls.__name__} (the [{name}] "
                                      f"section), e.g. {cls.__name__}(), or use from_dict / loads_config")
        check_field_types("motor", self.motor)  # electric/ knows nothing of ConfigError
        _validate(self)
        if self.control.wheel_radius != self.mean_wheel_radius:  # the traction control's rim speed
            object.__setattr__(self, "control", dataclasses.replace(self.control, wheel_radius=self.mean_wheel_radius))

    @property
    def foc(self) -> bool:
        """The motor is inverter-fed under field-oriented control (``supply.kind = "foc"``)."""
        return self.supply.kind == "foc"

    # -- derived quantities (the one place where they are computed) -----------------------------
    def wheel_radius(self, side: str) -> float:
        """Rolling radius r_i of wheel ``side`` ("l" or "r") [m]."""
        w = self.wheelset
        own = w.r_l if side == "l" else w.r_r
        return float(w.r if own is None else own)

    def wheel_normal_force(self, side: str) -> float:
        """Normal force N_i = Q_i + (m/2)·g of wheel ``side`` [N] (Eq. 2, MODEL-NOTES 5)."""
        w = self.wheelset
        own = w.Q_l if side == "l" else w.Q_r
        return float(w.Q if own is None else own) + 0.5 * w.m * G_ACCEL

    @property
    def normal_force(self) -> float:
        """Normal force N = Q + (m/2)·g [N] of a wheel without its own load (Eq. 2, MODEL-NOTES 5)."""
        return self.wheelset.Q + 0.5 * self.wheelset.m * G_ACCEL

    @property
    def symmetric_wheels(self) -> bool:
        """Both wheels alike: inertia, axle half, radius, load and law (no patch that takes one wheel)."""
        d, t = self.drivetrain, self.track
        laws = (self._law_spec("l"), self._law_spec("r"))
        return (d.I_kl == d.I_kr and d.k2 == d.k3 and d.c2 == d.c3
                and self.wheel_radius("l") == self.wheel_radius("r")
                and self.wheel_normal_force("l") == self.wheel_normal_force("r")
                and laws[0] == laws[1] and all(p.get("wheels", "both") == "both" for p in t.patches))

    @property
    def omega_wheel_nominal(self) -> float:
        """Wheel speed at synchronous motor speed, χ·ω_e/p [rad/s]."""
        return self.drivetrain.chi * self.motor.omega_sync

    @property
    def mean_wheel_radius(self) -> float:
        """r̄ = (r_l + r_r)/2 [m], the radius that ``track.s0`` refers to."""
        return 0.5 * (self.wheel_radius("l") + self.wheel_radius("r"))

    @property
    def V(self) -> float:
        """Vehicle speed [m/s]: given, or from s0 (MODEL-NOTES 6); the initial speed with a vehicle mass."""
        if self.track.V is not None:
            return float(self.track.V)
        return self.mean_wheel_radius * self.omega_wheel_nominal / (1.0 + self.track.s0)

    @property
    def s0(self) -> float:
        """Nominal creep of the mean wheel radius at synchronous motor speed [–]; infinite for a vehicle
        that starts at rest (V = 0)."""
        if self.V == 0.0:
            return math.inf
        return self.mean_wheel_radius * self.omega_wheel_nominal / self.V - 1.0

    def _law_spec(self, side):
        own = self.track.adhesion_l if side == "l" else self.track.adhesion_r
        return self.track.adhesion if own is None else own

    def adhesion_law(self, side: str | None = None):
        """The adhesion law object (``Eq4Law`` or ``PolachLaw``) of wheel ``side`` ("l", "r"), or, with
        ``side=None``, of ``track.adhesion`` at the common load."""
        if side is None:
            return make_adhesion_law(self.track.adhesion, self.normal_force)
        return make_adhesion_law(self._law_spec(side), self.wheel_normal_force(side),
                                 key=f"track.adhesion_{side}" if self._law_spec(side) is not self.track.adhesion
                                 else "track.adhesion")

    def replace(self, **sections) -> "DriveParameters":
        """A copy with whole sections or ``section={key: value}`` dicts replaced. Only the sections given
        are built and validated again (as :func:`from_dict` does); the others are this one's (already
        validated, immutable)."""
        data = self.to_dict()
        for name, values in sections.items():
            if name not in SECTIONS:
                raise ConfigError(_unknown("section", name, SECTIONS))
            if dataclasses.is_dataclass(values):
                values = {f: getattr(values, f) for f in _fields(type(values))}
            if name == "track" and ("V" in values) != ("s0" in values):
                data["track"].pop("s0" if "V" in values else "V", None)  # speed given one way replaces the other
            data[name].update(values)
        built = _build_sections({name: data[name] for name in sections})
        return DriveParameters(**{name: built.get(name, getattr(self, name)) for name in SECTIONS})

    def to_dict(self) -> dict:
        """Nested dict of the given (not derived) parameters; ``None`` entries are dropped."""
        out = {}
        for name in SECTIONS:
            sec = getattr(self, name)
            out[name] = {f: (list(getattr(sec, f)) if f == "patches" else getattr(sec, f))
                         for f in _fields(type(sec)) if getattr(sec, f) is not None}
            if name == "track" and not out[name]["patches"]:
                del out[name]["patches"]
        return out

    def to_toml(self) -> str:
        """TOML text of the resolved parameters, loadable again with :func:`loads_config`."""
        lines = ["# wheelset-drive resolved parameters; units and sources: docs/parameters.md", ""]
        for name, values in self.to_dict().items():
            lines.append(f"[{name}]")
            for key, value in values.items():
                lines.append(f"{key} = {_toml_value(value)}")
            if name == "track":
                lines.append(f"# derived: V = {self.V!r} m/s, s0 = {self.s0!r}, N_l = {self.wheel_normal_force('l')!r} N, "
                             f"N_r = {self.wheel_normal_force('r')!r} N")
            lines.append("")
        return "\n".join(lines)


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("nan" if math.isnan(value) else
                                                         ("inf" if value > 0 else "-inf"))
    return repr(value)


# ----------------------------------------------------------------------------------------------
# Loading
# ----------------------------------------------------------------------------------------------
def _unknown(kind, name, allowed):
    near = difflib.get_close_matches(str(name), list(allowed), n=1, cutoff=0.5)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    return f"unknown {kind} {name!r}{hint} Allowed: {', '.join(allowed)}"


def from_dict(data: dict) -> DriveParameters:
    """Build validated parameters from a nested dict ``{section: {key: value}}``."""
    if not isinstance(data, dict):
        raise ConfigError(f"config must be a table of sections, got {type(data).__name__}")
    return DriveParameters(**_build_sections(data))


def _build_sections(data: dict) -> dict:
    """The validated section objects of ``{section: {key: value}}`` (the sections given only)."""
    sections = {}
    for name, values in data.items():
        if name not in SECTIONS:
            raise ConfigError(_unknown("section", f"[{name}]", [f"[{s}]" for s in SECTIONS]))
        cls = SECTIONS[name]
        if not isinstance(values, dict):
            raise ConfigError(f"[{name}] must be a table of keys, got {values!r}")
        allowed = _fields(cls)
        for key in values:
            if key not in allowed:
                near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
                hint = f" did you mean {name}.{near[0]}?" if near else ""
                raise ConfigError(f"unknown key {name}.{key} = {values[key]!r};{hint} "
                                  f"allowed in [{name}]: {', '.join(allowed)}")
        values = dict(values)
        if name == "track":
            if "V" in values and "s0" in values and values["V"] is not None and values["s0"] is not None:
                raise ConfigError(f"track.V = {values['V']!r} and track.s0 = {values['s0']!r} given together: "
                                  f"give the vehicle speed V [m/s] or the nominal creep s0, not both")
            if values.get("V") is not None:
                values["s0"] = None
        for key, value in values.items():
            _check_type(name, key, value, cls)
        if name == "track" and "patches" in values:
            values["patches"] = tuple(dict(pt) if isinstance(pt, dict) else pt for pt in values["patches"])
        try:
            sections[name] = cls(**values)
        except ValueError as exc:  # the motor validates itself
            raise ConfigError(str(exc)) from None
        except TypeError as exc:
            raise ConfigError(f"[{name}]: {exc}") from None
    return sections


def _check_type(section, key, value, cls):
    default = _defaults(cls)[key]
    where = f"{section}.{key} = {value!r}"
    if key in ("adhesion", "adhesion_l", "adhesion_r"):
        return  # checked in make_adhesion_law
    if key == "patches":
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: must be a list of tables [{{start = 100.0, length = 20.0, adhesion = "
                              f"\"wet\", wheels = \"both\"}}, ...]")
        return
    if key == "solver":
        if value not in SOLVERS:
            raise ConfigError(f"{where}: unknown solver; allowed: {', '.join(SOLVERS)}")
        return
    if key == "state":
        if value not in INITIAL_STATES:
            raise ConfigError(f"{where}: allowed: {', '.join(map(repr, INITIAL_STATES))}")
        return
    if key == "currents":
        if value not in INITIAL_CURRENTS:
            raise ConfigError(f"{where}: allowed: {', '.join(map(repr, INITIAL_CURRENTS))}")
        return
    if key == "kind":
        if value not in SUPPLY_KINDS:
            raise ConfigError(f"{where}: allowed: {', '.join(map(repr, SUPPLY_KINDS))}")
        return
    if key in ("current_controller", "speed_feedback"):
        if not isinstance(value, str):
            raise ConfigError(f"{where}: must be a string")
        return  # the section checks the allowed values
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: must be true or false")
        return
    if key == "pole_pairs":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: must be an integer >= 1")
        return
    if value is None:
        if key in ("V", "s0", "r_l", "r_r", "Q_l", "Q_r"):
            return
        raise ConfigError(f"{section}.{key} is missing (given as none): must be a number"
                          + (f", e.g. the default {default!r}" if default is not None else ""))
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where}: must be a number"
                          + (f" (default {default!r})" if default is not None else ""))


def loads_config(text: str, overrides=(), source="config") -> DriveParameters:
    """Parse TOML ``text`` and apply ``overrides`` (``"section.key=value"`` strings, TOML values)."""
    if not isinstance(text, str):
        raise ConfigTypeError(f"loads_config(text={text!r:.60}): text is a {type(text).__name__}; must be a str "
                              f"of TOML (for a file use load_config)")
    _check_overrides(overrides, "loads_config")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}") from None
    overridden = set()
    for item in overrides:
        section, key, value = parse_override(item)
        if not isinstance(data.get(section, {}), dict):
            raise ConfigError(f"--set {item!r}: [{section}] is not a table")
        data.setdefault(section, {})
        other = "s0" if key == "V" else "V"
        if section == "track" and key in ("V", "s0") and ("track", other) not in overridden:
            # --set of the speed replaces the file's choice of V or s0; both in --set is an error below
            data["track"].pop(other, None)
        data[section][key] = value
        overridden.add((section, key))
    return from_dict(data)


def _check_overrides(overrides, where):
    if isinstance(overrides, (str, bytes)) or not isinstance(overrides, (list, tuple)):
        raise ConfigTypeError(f"{where}: overrides = {overrides!r} ({type(overrides).__name__}): must be a list of "
                              f"\"section.key=value\" strings, e.g. [\"drivetrain.k2=2e7\"]")
    for item in overrides:
        if not isinstance(item, str):
            raise ConfigTypeError(f"{where}: override {item!r} ({type(item).__name__}): each must be a string "
                                  f"\"section.key=value\", e.g. \"drivetrain.k2=2e7\"")


def read_input_file(path, what="config file") -> bytes:
    """The bytes of an input file, refusing before opening anything that is not a regular file (a FIFO or
    a device would block or never end)."""
    path = Path(path)
    check_input_file(path, what)
    try:
        with open(path, "rb") as fh:
            return fh.read()
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None


def check_input_file(path, what="config file") -> None:
    """Refuse, from ``stat`` alone (nothing is opened), an input that is missing, a folder, a FIFO, a device
    or a socket, or a config larger than ``MAX_CONFIG_BYTES``."""
    path = Path(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ConfigError(f"{what} {str(path)!r} is a folder: give a file")
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else "a device" if
                stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
                else "not a regular file")
        raise ConfigError(f"{what} {str(path)!r} is {kind}: give a regular file")
    if st.st_size > MAX_CONFIG_BYTES and what == "config file":
        raise ConfigError(f"{what} {str(path)!r} has {st.st_size} bytes: a drive config is a few kB; allowed: "
                          f"at most {MAX_CONFIG_BYTES} bytes")


MAX_CONFIG_BYTES = 10_000_000


def load_config(path, overrides=()) -> DriveParameters:
    """Load a TOML config file, apply ``--set`` style overrides, validate."""
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigTypeError(f"load_config(path={path!r}): path is a {type(path).__name__}; must be a str or "
                              f"pathlib.Path of a TOML file (for TOML text use loads_config)")
    _check_overrides(overrides, "load_config")
    path = Path(path)
    raw = read_input_file(path)
    if raw.startswith(b"\xef\xbb\xbf"):
        raise ConfigError(f"config file {str(path)!r} starts with a UTF-8 byte-order mark (BOM, bytes EF BB BF), "
                          f"which TOML does not allow: save it as UTF-8 without BOM")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ConfigError(f"config file {str(path)!r} is UTF-16 (it starts with a byte-order mark): TOML must be "
                          f"UTF-8; save it as UTF-8 without BOM")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ConfigError(f"config file {str(path)!r} is not UTF-8: byte {raw[exc.start:exc.start + 1]!r} at offset "
                          f"{exc.start} (line {line}); TOML must be UTF-8, save it with that encoding") from None
    return loads_config(text, overrides, source=str(path))


def parse_override(item: str):
    """``"section.key=value"`` → (section, key, value); the value is read as TOML, else as a string.
    ``none`` unsets the optional keys track.V / track.s0."""
    if "=" not in item or "." not in item.split("=", 1)[0]:
        raise ConfigError(f"--set {item!r}: expected section.key=value, e.g. drivetrain.k2=2e7")
    lhs, rhs = item.split("=", 1)
    section, key = lhs.strip().split(".", 1)
    rhs = rhs.strip()
    if rhs.lower() == "none":
        return section, key, None
    try:
        value = tomllib.loads(f"v = {rhs}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs  # a bare word, e.g. --set track.adhesion=wet
    return section, key, value


# ----------------------------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------------------------
_POSITIVE = {
    "drivetrain": ("I_s", "I_z", "I_g", "I_kl", "I_kr", "k1", "k2", "k3", "chi"),
    "wheelset": ("r", "Q", "press_fit_slip_torque"),
    "track": ("creep_speed_min",),
    "simulation": ("t_end", "h", "output_dt"),
}
_NON_NEGATIVE = {"drivetrain": ("c1", "c2", "c3"), "wheelset": ("m",),
                 "track": ("relaxation_length", "creep_regularization"),
                 "vehicle": ("mass", "resistance_a", "resistance_b", "resistance_c")}
_OPTIONAL_POSITIVE = {"wheelset": ("r_l", "r_r", "Q_l", "Q_r")}
PATCH_KEYS = ("start", "length", "adhesion", "wheels")
#: Plausibility bounds (docs/hardening.md): a nominal creep above S0_MAX is a spinning wheel, not a rolling
#: one; a speed above V_MAX [m/s] is faster than any railway vehicle.
S0_MAX = 10.0
V_MAX = 200.0
PATCH_WHEELS = ("both", "left", "right")


def _validate(p: DriveParameters):
    for section, names in _POSITIVE.items():
        for name in names:
            value = getattr(getattr(p, section), name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"{section}.{name} = {value!r}: must be a finite number > 0")
    for section, names in _NON_NEGATIVE.items():
        for name in names:
            value = getattr(getattr(p, section), name)
            if not (math.isfinite(value) and value >= 0):
                raise ConfigError(f"{section}.{name} = {value!r}: must be a finite number >= 0")
    for section, names in _OPTIONAL_POSITIVE.items():
        for name in names:
            value = getattr(getattr(p, section), name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ConfigError(f"{section}.{name} = {value!r}: must be a finite number > 0 (or left out, "
                                  f"to take {section}.{name[0]})")
    t = p.track
    if t.creep_regularization >= 1.0:
        raise ConfigError(f"track.creep_regularization = {t.creep_regularization!r}: s_r must be in [0, 1); the "
                          f"linear part should span only the creep near zero (Kalker's slope: s_r ~ 1e-3 to 1e-2)")
    _validate_patches(t.patches)
    if t.V is None and t.s0 is None:
        raise ConfigError("track: give the vehicle speed V [m/s] or the nominal creep s0; neither is set")
    if t.V is not None and t.s0 is not None:
        raise ConfigError(f"track.V = {t.V!r} and track.s0 = {t.s0!r} given together: give one")
    moving = p.vehicle.mass > 0
    if t.V is not None and not (math.isfinite(t.V) and (t.V >= 0 if moving else t.V > 0)):
        raise ConfigError(f"track.V = {t.V!r}: the vehicle speed must be a finite number > 0 m/s"
                          + (" (>= 0 with a vehicle mass: a start from standstill)" if moving else
                             "; a start from standstill needs a vehicle mass (vehicle.mass > 0)"))
    if t.s0 is not None and not (math.isfinite(t.s0) and t.s0 > -1.0):
        raise ConfigError(f"track.s0 = {t.s0!r}: the nominal creep must be a finite number > -1")
    if t.s0 is not None and t.s0 > S0_MAX:
        raise ConfigError(f"track.s0 = {t.s0!r}: a nominal creep above {S0_MAX:g} is not a rolling wheel (the wheel "
                          f"would turn {1 + S0_MAX:g} times faster than it rolls); allowed: -1 < s0 <= {S0_MAX:g}, "
                          f"plausible 0.001 to 0.5 (the paper: 0.2)")
    if t.V is not None and t.V > V_MAX:
        raise ConfigError(f"track.V = {t.V!r} m/s: above {V_MAX:g} m/s ({3.6 * V_MAX:g} km/h), faster than any "
                          f"railway vehicle; allowed: 0 < V <= {V_MAX:g} m/s")
    if t.V is not None and not moving and t.V < t.creep_speed_min:
        raise ConfigError(f"track.V = {t.V!r} m/s: below track.creep_speed_min = {t.creep_speed_min!r} m/s the creep "
                          f"is regularized and a constant speed means nothing; allowed without a vehicle mass: "
                          f"track.creep_speed_min <= V <= {V_MAX:g} m/s (a start from standstill: vehicle.mass > 0)")
    if t.V is not None and not moving and p.s0 > S0_MAX:
        raise ConfigError(f"track.V = {t.V!r} m/s gives the nominal creep s0 = {p.s0:.4g} at synchronous speed: above "
                          f"{S0_MAX:g} the wheels would spin, not roll; allowed: V >= {p.mean_wheel_radius * p.omega_wheel_nominal / (1 + S0_MAX):.4g} m/s "
                          f"here (s0 <= {S0_MAX:g})")
    make_adhesion_law(t.adhesion, 1.0)
    for side in ("l", "r"):
        own = t.adhesion_l if side == "l" else t.adhesion_r
        if own is not None:
            make_adhesion_law(own, 1.0, key=f"track.adhesion_{side}")
    s = p.simulation
    if s.h >= s.t_end:
        raise ConfigError(f"simulation.h = {s.h!r} >= simulation.t_end = {s.t_end!r}: the step must be "
                          f"smaller than the duration")
    ratio = s.output_dt / s.h
    if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
        raise ConfigError(f"simulation.output_dt = {s.output_dt!r}: must be a whole multiple of "
                          f"simulation.h = {s.h!r}")
    if s.output_dt > s.t_end * (1 + 1e-12):
        raise ConfigError(f"simulation.output_dt = {s.output_dt!r} > simulation.t_end = {s.t_end!r}: the "
                          f"output step must not exceed the duration")
    runs = s.t_end / s.output_dt
    if abs(runs - round(runs)) > 1e-6 * max(1.0, runs):
        raise ConfigError(f"simulation.t_end = {s.t_end!r}: must be a whole multiple of simulation.output_dt = "
                          f"{s.output_dt!r} (and so of h), so that every solver ends exactly at t_end; e.g. "
                          f"t_end = {round(runs) * s.output_dt:.6g}")
    if s.solver not in SOLVERS:
        raise ConfigError(f"simulation.solver = {s.solver!r}: unknown solver; allowed: {', '.join(SOLVERS)}")
    if p.initial.state not in INITIAL_STATES:
        raise ConfigError(f"initial.state = {p.initial.state!r}: allowed: {', '.join(map(repr, INITIAL_STATES))}")
    if p.initial.state == "operating-point" and p.initial.currents != "zero":
        raise ConfigError(f"initial.currents = {p.initial.currents!r} with initial.state = 'operating-point': the "
                          f"operating point sets the currents; leave initial.currents at 'zero'")
    if p.initial.currents not in INITIAL_CURRENTS:
        raise ConfigError(f"initial.currents = {p.initial.currents!r}: allowed: {', '.join(map(repr, INITIAL_CURRENTS))}")
    if not math.isfinite(p.initial.twist0):
        raise ConfigError(f"initial.twist0 = {p.initial.twist0!r}: must be a finite number [rad]")
    if p.foc:
        _validate_foc(p)


def _validate_foc(p):
    """The inverter's limits against the run (``electric.check_foc``): T_s a whole multiple of h, a
    current limit above the magnetising current, a flux the DC link reaches at the run's speed with the
    torque demand, enough steps per PWM carrier period."""
    from electric import check_foc
    chi = p.drivetrain.chi
    # the highest rotor speed the run starts at: synchronous (the default start), or rolling with the
    # vehicle; the traction demand's torque on top
    omega = max(p.motor.omega_sync if p.initial.state == "synchronous" else 0.0,
                abs(p.V) / (p.mean_wheel_radius * chi))
    try:
        check_foc(p.supply, p.motor, p.simulation.h, omega, p.control.T_demand)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None



_EQ4_KEYS = ("a", "b_c", "d", "e", "f")
_POLACH_KEYS = ("mu0", "A", "B", "kA", "kS")
_POLACH_OPTIONAL = ("a", "b", "G", "c11")


def _validate_patches(patches):
    for i, pt in enumerate(patches):
        where = f"track.patches[{i}]"
        if not isinstance(pt, dict):
            raise ConfigError(f"{where} = {pt!r}: must be a table {{start, length, adhesion[, wheels]}}")
        unknown = [k for k in pt if k not in PATCH_KEYS]
        if unknown:
            raise ConfigError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(PATCH_KEYS)}")
        for key in ("start", "length", "adhesion"):
            if key not in pt:
                raise ConfigError(f"{where}: {key!r} is missing; a patch needs start [m], length [m] and adhesion")
        for key in ("start", "length"):
            v = pt[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or (key == "length" and v <= 0):
                raise ConfigError(f"{where}.{key} = {v!r}: must be a finite number" + (" > 0" if key == "length" else "")
                                  + " [m]")
        if pt.get("wheels", "both") not in PATCH_WHEELS:
            raise ConfigError(f"{where}.wheels = {pt['wheels']!r}: allowed: {', '.join(PATCH_WHEELS)}")
        make_adhesion_law(pt["adhesion"], 1.0, key=f"{where}.adhesion")


def make_adhesion_law(spec, normal_force, key="track.adhesion"):
    """Adhesion law from a ``track.adhesion`` value (a name or an inline table); ``key`` names it in errors."""
    if isinstance(spec, str):
        if spec in EQ4_SETS:
            return EQ4_SETS[spec]
        if spec in POLACH_SETS:
            return PolachLaw(**POLACH_SETS[spec], Q=normal_force, name=spec)
        raise ConfigError(_unknown(key, spec, ADHESION_NAMES)
                          + ", or an inline table {a, b_c, d, e, f} or {mu0, A, B, kA, kS}")
    if isinstance(spec, dict):
        keys = set(spec)
        if keys == set(_EQ4_KEYS):
            values = _numbers(spec, _EQ4_KEYS, key)
            return Eq4Law(**values)
        if set(_POLACH_KEYS) <= keys <= set(_POLACH_KEYS) | set(_POLACH_OPTIONAL):
            values = _numbers(spec, tuple(keys), key)
            for k in ("mu0", "B", "a", "b", "G", "c11"):
                if k in values and not values[k] > 0:
                    raise ConfigError(f"{key}.{k} = {values[k]!r}: must be > 0")
            if not 0.0 <= values["A"] <= 1.0:
                raise ConfigError(f"{key}.A = {values['A']!r}: must be in [0, 1] (A = mu_inf/mu0)")
            if not 0.0 < values["kS"] <= values["kA"] <= 1.0:
                raise ConfigError(f"{key} kA = {values['kA']!r}, kS = {values['kS']!r}: Polach's "
                                  f"law needs 0 < kS <= kA <= 1")
            return PolachLaw(**values, Q=normal_force, name="polach-custom")
        raise ConfigError(f"{key} = {spec!r}: an inline table needs exactly the keys "
                          f"{{{', '.join(_EQ4_KEYS)}}} (Eq. 4) or {{{', '.join(_POLACH_KEYS)}}} plus optional "
                          f"{{{', '.join(_POLACH_OPTIONAL)}}} (Polach)")
    raise ConfigError(f"{key} = {spec!r}: must be one of {', '.join(ADHESION_NAMES)} or an inline table")


def _numbers(spec, keys, where="track.adhesion"):
    out = {}
    for key in keys:
        value = spec[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f"{where}.{key} = {value!r}: must be a finite number")
        out[key] = float(value)
    return out
