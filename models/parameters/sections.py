"""The sections of the drive's parameters, one class per TOML table. Each field declares its default,
unit, source and allowed values where it is defined (:func:`electric.fieldspec.param`); the class
docstring's table is made from the same declarations, and a section checks itself when it is built
(``validation.check_section``). "paper" means ``shared/paper/self-excited-torsional-vibrations.md``;
"MODEL-NOTES" the project's reading of it, repeated in ``docs/parameters.md``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, dataclass_transform

from electric import InductionMotor, SupplyFOC, TractionControl
from electric.fieldspec import documented, param

from .validation import S0_MAX, V_MAX, check_section

G_ACCEL = 9.81  # m/s², gravitational acceleration used in Eq. (2)
SOLVERS = ("reference", "exudyn-rk4", "exudyn-implicit")
INITIAL_CURRENTS = ("zero", "steady-state")
INITIAL_STATES = ("synchronous", "operating-point", "rolling")
SUPPLY_KINDS = ("line", "foc")


@dataclass_transform(frozen_default=True, field_specifiers=(param,))
def section(cls):
    """A parameter section: a frozen dataclass whose docstring ends with its fields' table."""
    return documented(dataclass(frozen=True)(cls))


class _Section:
    """Mixin of the parameter sections: a section checks its fields and rules when it is built, then
    the rules of an electric class it extends (whose fields it has just checked, with ``ConfigError``)."""

    def __post_init__(self):
        check_section(_NAMES.get(type(self)) or type(self).__name__.lower(), self)
        parent_rules = getattr(super(), "check_rules", None)
        if parent_rules is not None:
            parent_rules()


@section
class Drivetrain(_Section):
    """Mechanical drivetrain, Eq. (1) and Fig. 1."""

    I_s: float = param(2.1, "kg·m²", "motor rotor inertia, paper Table 2", gt=0)
    I_z: float = param(20.2, "kg·m²", "pinion (driven clutch half and pinion) inertia, paper Table 2", gt=0)
    I_g: float = param(43.0, "kg·m²", "gear wheel on the axle, paper Table 2", gt=0)
    I_kl: float = param(78.0, "kg·m²", "left wheel, paper Table 2", gt=0)
    I_kr: float = param(78.0, "kg·m²", "right wheel, paper Table 2", gt=0)
    k1: float = param(3.0e6, "Nm/rad", "disc clutch stiffness, paper Sec. 3 (\"3000 kNm\")", gt=0)
    c1: float = param(100.0, "Nms/rad", "disc clutch damping, paper Sec. 3 (\"Ns/m\" is a unit typo, MODEL-NOTES)",
                      ge=0)
    k2: float = param(6.9e7, "Nm/rad", "left axle half stiffness, paper Sec. 3 (G·J/L would give ≈ 6.9e6)", gt=0)
    c2: float = param(50.0, "Nms/rad", "left axle half damping, paper Table 2", ge=0)
    k3: float = param(6.9e7, "Nm/rad", "right axle half stiffness, paper Sec. 3", gt=0)
    c3: float = param(50.0, "Nms/rad", "right axle half damping, paper Table 2", ge=0)
    chi: float = param(0.16, "–", "gear ratio, gear angle = chi · pinion angle, paper Table 2 (text: 1:6)", gt=0)
    mesh_stiffness: float | None = param(
        None, "Nm/rad", "gear-mesh contact stiffness k_c at the gear wheel (c·r_b², c the mesh stiffness along the "
        "line of action, r_b the gear wheel's base radius; ISO 6336-1's c_γ ≈ 20 N/(mm·µm) per face width, "
        "docs/drivetrain.md); None: the rigid gear of the paper (no gear-wheel DOF, no backlash). Given: the gear "
        "wheel has its own DOF, joined to the pinion by the dead-zone spring of models.gear_mesh", gt=0)
    backlash: float = param(
        0.0, "rad", "total circumferential backlash of the mesh as an angle of the gear wheel (j_t / r_2, j_t the "
        "backlash at the pitch circle, r_2 its radius; 0.1-0.5 mm is typical of traction gears, docs/drivetrain.md); "
        "the mesh carries no torque while |chi·phi_pinion − phi_gear| < backlash/2. Needs mesh_stiffness; 0: no gap",
        ge=(0.0, "the backlash is a gap: allowed 0 <= backlash [rad] (0: no gap)"))
    mesh_damping: float = param(
        0.0, "Nms/rad", "gear-mesh contact damping c_c at the gear wheel, acting only while the teeth are in contact "
        "(the impact-pair model of Dubowsky & Freudenstein 1971); 0: none, only the paper's dampings act. Needs "
        "mesh_stiffness", ge=0)


@section
class Wheelset(_Section):
    """Wheelset, Eq. (2)–(3), per wheel (the paper writes μ_i(s_i) and m_i: each wheel has its own).

    The wheel normal force is N_i = Q_i + (m/2)·g (MODEL-NOTES 5).
    """

    r: float = param(0.46, "m", "wheel rolling radius of both wheels: assumed (not in the paper), a 920 mm new "
                     "wheel", gt=0)
    Q: float = param(40.0e3, "N", "normal load imposed on each wheel, paper Sec. 3", gt=0)
    m: float = param(1500.0, "kg", "wheelset mass, paper Sec. 3; each wheel carries m/2 (MODEL-NOTES 5)", ge=0)
    r_l: float | None = param(None, "m", "left wheel's radius, overrides r (worn wheels differ by a few mm)",
                              gt=0, fallback="r")
    r_r: float | None = param(None, "m", "right wheel's radius, overrides r", gt=0, fallback="r")
    Q_l: float | None = param(None, "N", "load on the left wheel, overrides Q", gt=0, fallback="Q")
    Q_r: float | None = param(None, "N", "load on the right wheel, overrides Q", gt=0, fallback="Q")
    press_fit_slip_torque: float = param(
        1.0e5, "Nm", "the torque at which a wheel turns on its press fit, for the report's axle-torque ratio. "
        "Assumed, an order of magnitude: the holding torque of a press fit is about its final press-in force times "
        "half the seat diameter (friction and contact pressure are the same; e.g. Appl. Sci. 11 (2021) 8862), "
        "~1000 kN × 0.1 m for a 0.2 m seat. Set it from the wheelset's press-fit record", gt=0)


@section
class Track(_Section):
    """Track, contact and vehicle speed (the contact model: ``models.contact``, ``docs/contact.md``).

    Give V or s0, not both. The laws (``adhesion``, ``adhesion_l``, ``adhesion_r``, a patch's
    ``adhesion``) are read and checked by ``make_adhesion_law``.
    """

    adhesion: object = param(
        "dry", "–", "law of both wheels: \"dry\" | \"wet\" (paper Eq. 4, Table 1) | \"polach-dry\" | \"polach-wet\" "
        "(Polach 2005) | an inline table {a, b_c, d, e, f} for Eq. (4) or {mu0, A, B, kA, kS[, a, b, G, c11]} for "
        "Polach's law", allowed="a law")
    adhesion_l: object = param(None, "–", "left wheel's law, overrides adhesion (same forms)", allowed="a law")
    adhesion_r: object = param(None, "–", "right wheel's law, overrides adhesion", allowed="a law")
    V: float | None = param(
        None, "m/s", "vehicle speed: constant, or the initial speed with a vehicle mass (MODEL-NOTES 6)",
        le=(V_MAX, f"above {V_MAX:g} m/s ({3.6 * V_MAX:g} km/h), faster than any railway vehicle; allowed: "
                   f"0 < V <= {V_MAX:g} m/s"),
        finite=False, allowed=f"(0, {V_MAX:g}]; >= 0 with vehicle.mass")
    s0: float | None = param(
        0.2, "–", "nominal creep instead of V: V = r̄·χ·ω_e/p / (1 + s0), r̄ the mean wheel radius. Assumed: on "
        "the falling branch of the dry curve, where self-excitation occurs",
        gt=(-1.0, "the nominal creep must be a finite number > -1"),
        le=(S0_MAX, f"a nominal creep above {S0_MAX:g} is not a rolling wheel (the wheel would turn "
                    f"{1 + S0_MAX:g} times faster than it rolls); allowed: -1 < s0 <= {S0_MAX:g}, plausible 0.001 "
                    f"to 0.5 (the paper: 0.2)"))
    relaxation_length: float = param(
        0.0, "m", "L of the creep-force lag (L/V)·dT/dt + T = r·μ·N; 0: the instantaneous law (the paper). "
        "Measured: a few mm (docs/contact.md). With relaxation = \"slope\": L at zero creep", ge=0)
    relaxation: str = param(
        "constant", "–", "the creep-force lag's length: \"constant\": L = relaxation_length at every creep (the "
        "first-order lag as before); \"slope\": L(s) = relaxation_length·max(μ'(s), floor·μ'(0))/μ'(0), μ' the "
        "law's slope dμ/ds at the vehicle speed, so that the lag follows the contact's elasticity and vanishes "
        "where the law saturates (Kalker's linear theory: L = creep coefficient / contact stiffness; "
        "docs/contact.md)", choices=("constant", "slope"))
    relaxation_floor: float = param(
        0.05, "–", "with relaxation = \"slope\": the smallest L as a fraction of relaxation_length, on the falling "
        "branch (slope ≤ 0, where the lag's ODE would run backwards) and where the law saturates; keeps the lag's "
        "rate V/L steppable by RK4 at h (docs/contact.md: results change by < 1e-3 between 0.025 and 0.1). "
        "Assumed", gt=0, le=(1.0, "the floor is a fraction of relaxation_length: allowed 0 < floor <= 1"))
    creep_regularization: float = param(
        0.0, "–", "s_r: for |s| < s_r every law is μ(s_r)·s/s_r, linear through zero; 0: the law as printed "
        "(the paper)", ge=0,
        lt=(1.0, "s_r must be in [0, 1); the linear part should span only the creep near zero (Kalker's slope: "
                 "s_r ~ 1e-3 to 1e-2)"))
    creep_speed_min: float = param(
        0.1, "m/s", "the creep's denominator is max(|V|, creep_speed_min), so that a start from standstill is "
        "defined; it does not act above that speed. Assumed", gt=0)
    patches: tuple = param(
        (), "–", "adhesion along the track: a list of {start [m], length [m], adhesion, wheels = \"both\" | "
        "\"left\" | \"right\"}; on a patch the given wheels run on its law. The vehicle position is 0 at t = 0",
        allowed="tables")


@section
class Vehicle(_Section):
    """The vehicle the drive pulls: m_v·dV/dt = Σ T_i/r_i − (a + b·V + c·V²) (Davis form).

    The constant term acts against the motion and is regularized below ``track.creep_speed_min``
    (a·V/creep_speed_min there) so that a vehicle at rest stays at rest (docs/contact.md).
    """

    mass: float = param(0.0, "kg", "vehicle mass per driven wheelset; 0: V constant, an infinitely heavy vehicle "
                        "(the paper)", ge=0)
    resistance_a: float = param(0.0, "N", "running resistance, constant term (Davis; bearings, rolling)", ge=0)
    resistance_b: float = param(0.0, "N·s/m", "term proportional to V (flange and track losses)", ge=0)
    resistance_c: float = param(0.0, "N·s²/m²", "term proportional to V² (aerodynamic drag)", ge=0)
    external: bool = param(False, "–", "true: the vehicle is the user's own Exudyn node (add_drive(vehicle_node=), "
                           "docs/exudyn.md), which carries its mass: V is that node's speed, track.V its initial speed, "
                           ">= 0 (a start from standstill) without vehicle.mass; the package's own runs refuse it (they "
                           "have no such node)")


@section
class Simulation(_Section):
    """Time integration."""

    t_end: float = param(1.0, "s", "duration t_k of Eq. (7): assumed, long enough for the limit cycle", gt=0)
    h: float = param(1.0e-4, "s", "fixed step of RK4, the paper's method (MODEL-NOTES, time scales)", gt=0)
    output_dt: float = param(5.0e-4, "s", "time-series sampling; a whole multiple of h", gt=0)
    solver: str = param("reference", "–", "\"reference\": the hand-built model, RK4 (``models.reference``); "
                        "\"exudyn-rk4\" | \"exudyn-implicit\": the Exudyn model with Exudyn's RK4 or its implicit "
                        "trapezoidal solver (docs/exudyn.md)", choices=SOLVERS)


@section
class Initial(_Section):
    """Initial state (issue 2): all angles 0 except φ3 = +twist0/2, φ4 = −twist0/2; rotor and pinion
    at synchronous speed ω_e/p; wheels at χ·ω_e/p; all currents 0."""

    twist0: float = param(
        1.0e-4, "rad", "initial wheel-to-wheel twist φ3 − φ4 that seeds the axle mode: assumed. At most 0.1 rad: a "
        "solid steel axle (G = 81 GPa, r = 0.08 m, 1.5 m between the wheels) yields in shear (≈ 300 MPa) at ≈ 0.07 rad",
        ge=(-0.1, "the initial twist must lie within ±0.1 rad (an axle yields in shear near 0.07 rad)"),
        le=(0.1, "the initial twist must lie within ±0.1 rad (an axle yields in shear near 0.07 rad)"))
    currents: str = param(
        "zero", "–", "\"zero\": the motor is switched on to the line at t = 0 (a direct-on-line transient); "
        "\"steady-state\": the currents start at the equivalent-circuit steady state of the initial (synchronous) "
        "rotor speed, i.e. the machine is already magnetised", choices=INITIAL_CURRENTS)
    state: str = param(
        "synchronous", "–", "\"synchronous\": speeds and angles as above; \"operating-point\": every state at the "
        "drive's steady operating point (``models.steady_state``), the twist seed added on top; currents must then "
        "stay \"zero\" (the default); \"rolling\": every part turning with the vehicle, the wheels at V/r_i (no "
        "creep; a start from standstill has everything at rest)", choices=INITIAL_STATES)


@section
class Supply(_Section, SupplyFOC):
    """The motor's supply (``[supply]``): ``kind = "line"`` is Eq. (5) as printed, a fixed-amplitude,
    fixed-frequency sinusoid direct on line (the paper; the default). ``kind = "foc"`` is an inverter
    with rotor-flux-oriented current control, sampled at ``T_s`` with a zero-order hold and a one-sample
    computation delay; its parameters are declared in :class:`electric.SupplyFOC` (``docs/foc.md``) and
    listed, with ``kind``, in the table below; they are ignored with ``kind = "line"``.
    """

    kind: str = param("line", "–", "\"line\" (paper Eq. 5) | \"foc\" (paper Sec. 2 names field-oriented control)",
                      choices=SUPPLY_KINDS)


@section
class Control(_Section, TractionControl):
    """Traction control above the FOC (``[control]``, used with ``supply.kind = "foc"``): a torque
    demand with a ramp, an optional speed controller, anti-slip. The parameters are declared in
    :class:`electric.TractionControl` (``docs/foc.md``) and listed in the table below, except the wheel
    radius, which is the wheelset's mean radius. The measured wheel speed is χ·ω_motor (a motor-mounted speed
    sensor, as in most traction drives); the vehicle speed is the model's V (an ideal reference speed).
    """

    #: Fields a config does not set: derived from other sections (by DriveParameters).
    DERIVED: ClassVar[tuple] = ("wheel_radius",)

    wheel_radius: float = param(0.5, "m", "derived, not a key: the wheelset's mean radius r̄ = (r_l + r_r)/2, set by "
                                "DriveParameters; converts ω_wheel to a rim speed", gt=0)


SECTIONS = {"motor": InductionMotor, "drivetrain": Drivetrain, "wheelset": Wheelset, "track": Track,
            "vehicle": Vehicle, "supply": Supply, "control": Control, "simulation": Simulation,
            "initial": Initial}
_NAMES = {cls: name for name, cls in SECTIONS.items()}
