"""The one validator of the parameters: every field against its declaration next to it in
``sections`` (type, bounds, allowed values; ``electric.fieldspec``), then the rules that join fields,
each written once here: per section (``SECTION_RULES``) when a section is built, and across sections
(``DRIVE_RULES``) when the :class:`~models.parameters.DriveParameters` are.
"""
from __future__ import annotations

import math

from electric import check_foc
from electric.fieldspec import check_fields

from ..contact import running_resistance
from ..gear_mesh import rk4_mesh_check

from .errors import ConfigError, ConfigTypeError
from .law_config import make_adhesion_law

#: Plausibility bounds (docs/hardening.md): a nominal creep above S0_MAX is a spinning wheel, not a rolling
#: one; a speed above V_MAX [m/s] is faster than any railway vehicle.
S0_MAX = 10.0
V_MAX = 200.0
PATCH_KEYS = ("start", "length", "adhesion", "wheels")
PATCH_WHEELS = ("both", "left", "right")


def check_section(section: str, obj) -> None:
    """Refuse the section object ``obj`` (``[section]``) if a field or a rule of the section fails."""
    check_fields(section, obj, ConfigError, ConfigTypeError)
    for rule in SECTION_RULES.get(section, ()):
        rule(obj)


def check_drive(p) -> None:
    """Refuse the drive parameters ``p`` (their sections already checked) if a rule across sections fails."""
    for rule in DRIVE_RULES:
        rule(p)


# ----------------------------------------------------------------------------------------------
# [track]
# ----------------------------------------------------------------------------------------------
def _speed_given_once(t):
    # V and s0 are one quantity, V = r̄·χ·ω_e/p / (1 + s0): exactly one is given (how a layer of config
    # replaces one by the other: tables.layered)
    if t.V is None and t.s0 is None:
        raise ConfigError("track: give the vehicle speed V [m/s] or the nominal creep s0; neither is set")
    if t.V is not None and t.s0 is not None:
        raise ConfigError(f"track.V = {t.V!r} and track.s0 = {t.s0!r} given together: give the vehicle speed V "
                          f"[m/s] or the nominal creep s0, not both")


def _patches(t):
    patches = t.patches
    if not isinstance(patches, (list, tuple)):
        raise ConfigError(f"track.patches = {patches!r}: must be a list of tables [{{start = 100.0, length = 20.0, "
                          f"adhesion = \"wet\", wheels = \"both\"}}, ...]")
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


def _adhesion(t):
    make_adhesion_law(t.adhesion, 1.0)
    for side in ("l", "r"):
        own = t.adhesion_l if side == "l" else t.adhesion_r
        if own is not None:
            make_adhesion_law(own, 1.0, key=f"track.adhesion_{side}")


# ----------------------------------------------------------------------------------------------
# [simulation], [initial]
# ----------------------------------------------------------------------------------------------
def _steps_fit(s):
    # h < t_end, output_dt a whole multiple of h, t_end one of output_dt: every solver ends exactly at t_end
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


def _operating_point_sets_the_currents(ini):
    if ini.state == "operating-point" and ini.currents != "zero":
        raise ConfigError(f"initial.currents = {ini.currents!r} with initial.state = 'operating-point': the "
                          f"operating point sets the currents; leave initial.currents at 'zero'")


# ----------------------------------------------------------------------------------------------
# [drivetrain]: the gear mesh (models.gear_mesh)
# ----------------------------------------------------------------------------------------------
def _mesh_needs_stiffness(d):
    # a gap or a contact damping belongs to a compliant mesh: the rigid gear (mesh_stiffness None) has neither
    if d.mesh_stiffness is None:
        for key in ("backlash", "mesh_damping"):
            value = getattr(d, key)
            if value != 0.0:
                raise ConfigError(f"drivetrain.{key} = {value!r} without drivetrain.mesh_stiffness: the rigid gear "
                                  f"(mesh_stiffness unset) has no {key.replace('_', ' ')}; give the contact stiffness "
                                  f"mesh_stiffness > 0 [Nm/rad at the gear wheel], or {key} = 0")


SECTION_RULES = {
    "drivetrain": (_mesh_needs_stiffness,),
    "track": (_speed_given_once, _patches, _adhesion),
    "simulation": (_steps_fit,),
    "initial": (_operating_point_sets_the_currents,),
}


# ----------------------------------------------------------------------------------------------
# Across sections
# ----------------------------------------------------------------------------------------------
def _vehicle_speed(p):
    # the speed's bounds that depend on the vehicle mass (the others are track.V's and track.s0's own)
    t = p.track
    moving = p.vehicle.mass > 0 or p.vehicle.external
    if t.V is not None and not (math.isfinite(t.V) and (t.V >= 0 if moving else t.V > 0)):
        raise ConfigError(f"track.V = {t.V!r}: the vehicle speed must be a finite number > 0 m/s"
                          + (" (>= 0 with a vehicle mass: a start from standstill)" if moving else
                             "; a start from standstill needs a vehicle mass (vehicle.mass > 0), or, in your own "
                             "Exudyn system whose vehicle node carries the mass, vehicle.external = true"))
    if t.V is None or moving:
        return
    if t.V < t.creep_speed_min:
        raise ConfigError(f"track.V = {t.V!r} m/s: below track.creep_speed_min = {t.creep_speed_min!r} m/s the creep "
                          f"is regularized and a constant speed means nothing; allowed without a vehicle mass: "
                          f"track.creep_speed_min <= V <= {V_MAX:g} m/s (a start from standstill: vehicle.mass > 0)")
    if p.s0 > S0_MAX:
        raise ConfigError(f"track.V = {t.V!r} m/s gives the nominal creep s0 = {p.s0:.4g} at synchronous speed: above "
                          f"{S0_MAX:g} the wheels would spin, not roll; allowed: V >= "
                          f"{p.mean_wheel_radius * p.omega_wheel_nominal / (1 + S0_MAX):.4g} m/s here (s0 <= {S0_MAX:g})")


def _foc(p):
    """The inverter's limits against the run (``electric.check_foc``): T_s a whole multiple of h, a
    current limit above the magnetising current, enough steps per PWM carrier period; without field weakening
    a flux the DC link reaches at the run's speed with the torque demand. With field weakening a torque demand
    above the envelope is limited, not refused; refused is only a speed the machine cannot hold
    (:func:`_envelope_holds`)."""
    if not p.foc:
        if p.control.readhesion == "peak":  # electric.readhesion acts through the inverter's torque reference
            raise ConfigError(f"control.readhesion = 'peak' with supply.kind = {p.supply.kind!r}: the line-fed "
                              f"drive has no torque reference, no creep or vehicle-speed signal reaches it, so "
                              f"there is nothing to seek the adhesion peak with. Allowed: supply.kind = 'foc', or "
                              f"control.readhesion = 'threshold'")
        return
    chi = p.drivetrain.chi
    # the highest rotor speed the run starts at: synchronous (the default start), or rolling with the
    # vehicle; the traction demand's torque on top
    omega = max(p.motor.omega_sync if p.initial.state == "synchronous" else 0.0,
                abs(p.V) / (p.mean_wheel_radius * chi))
    try:
        check_foc(p.supply, p.motor, p.simulation.h, omega, p.control.T_demand)
        p.control.check_damping(p.supply.T_s)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    if p.supply.field_weakening:
        _envelope_holds(p, omega)


def _holding_torque(p, v):
    """The motor torque [Nm] that holds the vehicle at ``v`` [m/s] in steady state: its running resistance
    F_res(v)·r̄·χ with a vehicle mass; without one (V held) None."""
    veh = p.vehicle
    if veh.mass <= 0:
        return None
    F = running_resistance(v, veh.resistance_a, veh.resistance_b, veh.resistance_c, p.track.creep_speed_min)
    return F * p.mean_wheel_radius * p.drivetrain.chi


def _envelope_holds(p, omega_start):
    """Refuse a start speed or a speed target ``control.v_ref`` (speed control on) at which the machine's torque
    envelope (``electric.field_weakening.torque_envelope``) cannot deliver the torque that holds it (the running
    resistance, :func:`_holding_torque`), naming the value, the limit (``max_speed_for_torque``) and what would
    allow it."""
    from electric.field_weakening import max_speed_for_torque, torque_envelope
    r_chi = p.mean_wheel_radius * p.drivetrain.chi
    checks = [("track.V", abs(p.V), omega_start)]
    if p.control.speed_control:
        checks.append(("control.v_ref", p.control.v_ref, p.control.v_ref / r_chi))
    for key, v, omega in checks:
        T_need = _holding_torque(p, v)
        if T_need is None or T_need <= 0.0:
            continue
        T_env = torque_envelope(p.motor, p.supply, omega, 1.0)
        if T_env >= T_need:
            continue
        try:
            v_max = max_speed_for_torque(p.motor, p.supply, T_need) * r_chi
            limit = f"the highest speed it holds is {v_max:.4g} m/s ({v_max / r_chi:.4g} rad/s at the motor)"
        except ValueError:
            limit = "it cannot give that torque at any speed"
        raise ConfigError(
            f"{key} = {v!r} m/s: holding it needs {T_need:.5g} Nm at the motor (the running resistance at "
            f"{omega:.4g} rad/s motor speed), but the machine's envelope there is {T_env:.5g} Nm (field weakening at "
            f"u_max = {p.supply.u_max:.5g} V, i_max = {p.supply.i_max:g} A); {limit}. Lower {key}, or raise "
            f"supply.u_dc or supply.i_max")


def _mesh_steps(p):
    """A compliant gear mesh that RK4 (the reference, exudyn-rk4) cannot step at h is refused with its mode,
    h·|λ| and the stiffness that would step (``models.gear_mesh.rk4_mesh_check``); the implicit solver steps it."""
    d = p.drivetrain
    if d.mesh_stiffness is None or p.simulation.solver == "exudyn-implicit":
        return
    refusal = rk4_mesh_check(d, p.simulation.h)
    if refusal is not None:
        raise ConfigError(refusal)
    if p.foc and p.initial.state == "operating-point":
        raise ConfigError("drivetrain.mesh_stiffness with supply.kind = 'foc' and initial.state = 'operating-point': "
                          "the sampled drive's fixed point (models.steady_state_sampled) is built for the rigid gear "
                          "only; allowed with a compliant mesh: initial.state = 'synchronous' or 'rolling', or the "
                          "line supply")


DRIVE_RULES = (_vehicle_speed, _foc, _mesh_steps)
