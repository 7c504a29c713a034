"""The operating point of the line-fed drive: the torque balance's root on the motor's stable branch
(bracketed, bisected, then polished by Newton on all the equations of ``models.sync_frame``), and the other
equilibria (``models.steady_state``'s docstring gives the method)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from electric.bisection import NoSignChange, bisection

from . import gear_mesh
from .contact import creep_speed
from .sync_frame import SyncFrameModel


class NoOperatingPoint(ValueError):
    """The drive has no steady operating point for these parameters; the message says why."""


@dataclass
class OperatingPoint:
    x: np.ndarray  # the 11 equilibrium states (STATE_NAMES)
    omega_motor: float
    motor_slip: float
    creep_l: float
    creep_r: float
    T_motor: float
    T_creep_l: float
    T_creep_r: float
    P_el: float
    residual: float
    other_equilibria: list = field(default_factory=list)
    vehicle_acceleration: float = 0.0  # dV/dt there [m/s²]; 0 without a vehicle mass

    def to_dict(self):
        I_s = complex(self.x[7], self.x[8])
        I_r = complex(self.x[9], self.x[10])
        return {
            "omega_motor_rad_per_s": self.omega_motor, "motor_slip": self.motor_slip,
            "omega_wheel_rad_per_s": float(self.x[5]),
            "creep_l": self.creep_l, "creep_r": self.creep_r,
            "T_motor_Nm": self.T_motor, "T_creep_l_Nm": self.T_creep_l, "T_creep_r_Nm": self.T_creep_r,
            "P_el_kW": self.P_el / 1e3,
            "stator_current_amplitude_A": abs(I_s), "rotor_current_amplitude_A": abs(I_r),
            "currents_synchronous_frame_A": {"I_sd": float(self.x[7]), "I_sq": float(self.x[8]),
                                             "I_rd": float(self.x[9]), "I_rq": float(self.x[10])},
            "clutch_twist_rad": float(self.x[0]), "axle_twist_l_rad": float(self.x[1]),
            "axle_twist_r_rad": float(self.x[2]),
            "equation_residual": self.residual,
            "vehicle_acceleration_m_per_s2": self.vehicle_acceleration,
            "other_equilibria_omega_motor_rad_per_s": self.other_equilibria,
        }


def _steady_currents(model, omega):
    I_s, I_r = model.params.motor.steady_state_phasors(omega)
    return np.array([I_s.real, I_s.imag, I_r.real, I_r.imag])


def _equilibrium_from_speed(model, omega):
    chi = model.chi
    # both wheels turn at χω in steady state (the axle is then rigid); their creeps differ with r_i
    T_l = model.creep_torque(chi * omega, "l")
    T_r = model.creep_torque(chi * omega, "r")
    T = chi * (T_l + T_r)
    x = np.zeros(model.n)
    x[0] = T / model.k[0]
    x[1] = T_l / model.k[1]
    x[2] = T_r / model.k[2]
    x[3] = x[4] = omega
    x[5] = x[6] = chi * omega
    x[7:11] = _steady_currents(model, omega)
    if model.i_T is not None:
        x[model.i_T], x[model.i_T + 1] = T_l, T_r
    if model.i_V is not None:
        x[model.i_V] = model.V
    if model.mesh is not None:  # the mesh carries the axle halves' steady torques
        x[model.i_mesh] = gear_mesh.static_deflection(model.mesh, T_l + T_r)
        x[model.i_mesh + 1] = chi * omega
    return x


def _balance(model, omega):
    """Motor torque minus the creep torques reflected to the motor, at rotor speed ω."""
    w = model.chi * omega
    return model.params.motor.steady_state_torque(omega) - model.chi * (model.creep_torque(w, "l")
                                                                         + model.creep_torque(w, "r"))


@lru_cache(maxsize=64)
def _breakdown(motor):
    """(slip, torque) of the motor's breakdown point, motoring, from the equivalent circuit."""
    slips = np.linspace(1e-4, 0.999, 2000)
    T = np.array([motor.steady_state_torque(motor.omega_sync * (1 - s)) for s in slips])
    j = int(np.argmax(T))
    lo, hi = slips[max(j - 1, 0)], slips[min(j + 1, slips.size - 1)]
    for _ in range(60):  # golden-section refinement of the maximum
        a = hi - 0.618 * (hi - lo)
        b = lo + 0.618 * (hi - lo)
        if motor.steady_state_torque(motor.omega_sync * (1 - a)) > motor.steady_state_torque(motor.omega_sync * (1 - b)):
            hi = b
        else:
            lo = a
    s = 0.5 * (lo + hi)
    return s, motor.steady_state_torque(motor.omega_sync * (1 - s))


def bisect(f, a, b, tol, fa=None, quantity="the root"):
    """A root of ``f`` between ``a`` and ``b`` by :func:`electric.bisection.bisection` (stopping where the
    bracket is narrower than ``tol``, at most 200 halvings); NaN if ``f`` has no sign change there or is not
    finite at an end."""
    fa = f(a) if fa is None else fa
    fb = f(b)
    if not (np.isfinite(fa) and np.isfinite(fb)):
        return math.nan
    try:  # width < tol is width <= the float below tol
        return bisection(f, a, b, quantity, f_lo=fa, f_hi=fb, abs_tol=math.nextafter(tol, -math.inf))
    except NoSignChange:
        return math.nan


def operating_point(params, scan=True) -> OperatingPoint:
    """The steady operating point: the equilibrium on the motor's stable branch (motor slip between
    generating and motoring breakdown), nearest synchronous speed. ``scan`` also lists every other
    equilibrium between −5 % and 100 % motor slip. Raises :class:`NoOperatingPoint` with the reason if
    there is none, also when the search fails numerically (an overflow for absurd creep or laws)."""
    try:
        return _operating_point(params, scan)
    except (OverflowError, ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError) as exc:
        raise NoOperatingPoint(f"the operating-point search failed numerically ({type(exc).__name__}: {exc}) at "
                               f"V = {params.V:.4g} m/s: the parameters (creep, adhesion law) are far outside "
                               f"the physical range") from None


#: The motor speed of the torque balance's root (or the reason there is none) by :func:`_speed_key`: the
#: root depends on the motor, the contact and χ only, so a stability map over the drivetrain's stiffness,
#: damping or inertia finds it once per contact (the same bisection, the same number).
_SPEED_CACHE = {}
_SPEED_CACHE_MAX = 4096


def _speed_key(params):
    """What the torque balance ``_balance`` depends on: every section but the drivetrain, and χ."""
    return repr(tuple(getattr(params, name) for name in type(params).__dataclass_fields__ if name != "drivetrain")
                + (params.drivetrain.chi,))


def _operating_point(params, scan):
    model = SyncFrameModel(params)
    key = _speed_key(params)
    hit = _SPEED_CACHE.get(key)
    if hit is None:
        try:
            hit = (_balance_speed(model, params), None)
        except NoOperatingPoint as exc:
            hit = (None, str(exc))
        if len(_SPEED_CACHE) >= _SPEED_CACHE_MAX:
            _SPEED_CACHE.clear()
        _SPEED_CACHE[key] = hit
    omega, reason = hit
    if reason is not None:
        raise NoOperatingPoint(reason)
    return _operating_point_at(model, params, omega, scan)


def _balance_speed(model, params):
    """The rotor speed of the torque balance on the motor's stable branch (bisection)."""
    motor = params.motor
    w_sync = motor.omega_sync
    s_break, T_break = _breakdown(motor)

    def g(w):
        return _balance(model, w)

    g_sync = g(w_sync)
    if not math.isfinite(g_sync):
        raise NoOperatingPoint(f"the torque balance is not finite at synchronous speed (V = {model.V!r} m/s)")
    tol = 1e-14 * w_sync
    if g_sync == 0.0:
        omega = w_sync
    else:
        # motoring (load > 0, g_sync < 0) lies below synchronous speed, braking above it
        edge = w_sync * (1.0 - s_break) if g_sync < 0 else w_sync * (1.0 + s_break)
        g_edge = g(edge)
        if (g_edge < 0) == (g_sync < 0):
            demand = -g_sync
            raise NoOperatingPoint(
                f"no operating point on the motor's stable branch: the creep torque reflected to the motor is "
                f"{demand / 1e3:.4g} kNm at synchronous speed and {(abs(T_break) - abs(g_edge)) / 1e3:.4g} kNm at the "
                f"breakdown slip {100 * s_break:.1f} %, where the motor gives at most {T_break / 1e3:.4g} kNm: "
                f"the demanded torque exceeds the breakdown torque")
        omega = bisect(g, w_sync, edge, tol, fa=g_sync)
        if abs(g(omega)) > 1e-6 * abs(T_break):
            s_jump = (model.r * model.chi * omega - model.V) / model.V
            why = (f"the creep torque reflected to the motor, {-g_sync / 1e3:.4g} kNm at synchronous speed, exceeds "
                   f"the motor's breakdown torque {T_break / 1e3:.4g} kNm (slip {100 * s_break:.1f} %)"
                   if abs(g_sync) > abs(T_break) else
                   "the adhesion law jumps there, so the motor torque meets no creep torque on the smooth branches")
            raise NoOperatingPoint(
                f"no operating point on the motor's stable branch: the torque balance changes sign only across the "
                f"jump of the adhesion law at creep {s_jump:.3g} (the wheels would stick there): {why}")
    return omega


def _operating_point_at(model, params, omega, scan):
    """The operating point at the balance's rotor speed ``omega``: the other equilibria (``scan``), the
    equilibrium polished by Newton on all the equations."""
    motor = params.motor
    w_sync = motor.omega_sync
    s_break, T_break = _breakdown(motor)
    tol = 1e-14 * w_sync

    def g(w):
        return _balance(model, w)

    others = []
    if scan:
        grid = w_sync * (1.0 - np.linspace(-0.05, 0.999, 3000))
        f = np.array([g(w) for w in grid])
        for i in range(grid.size - 1):
            if f[i] * f[i + 1] < 0.0:
                root = bisect(g, grid[i], grid[i + 1], tol, fa=f[i])
                if abs(root - omega) > 1e-9 * w_sync and abs(g(root)) < 1e-6 * abs(T_break):
                    others.append(float(root))
    x = _equilibrium_from_speed(model, omega)
    # with a vehicle mass V stays at its given value (quasi-static, see SyncFrameModel)
    free = np.array([i for i in range(model.n) if i != model.i_V])
    for _ in range(8):  # polish on all the equations
        try:
            dx = np.linalg.solve(model.jacobian(x)[np.ix_(free, free)], model.rhs(x)[free])
        except np.linalg.LinAlgError:
            break
        x[free] = x[free] - dx
        if np.max(np.abs(dx)) < 1e-13 * max(1.0, float(np.max(np.abs(x)))):
            break
    scale = float(np.max(np.abs(model.rhs(x)[free])))
    if not np.all(np.isfinite(x)) or scale > 1e-6:
        raise NoOperatingPoint(f"Newton did not converge on the full equations (largest residual {scale:.3g})")
    I = x[7:11]
    V_reg = creep_speed(model.V, model.v_min)
    r_l, r_r = model.wheels["l"][0], model.wheels["r"][0]
    return OperatingPoint(
        x=x, omega_motor=float(x[3]), motor_slip=float((w_sync - x[3]) / w_sync),
        creep_l=float((r_l * x[5] - model.V) / V_reg), creep_r=float((r_r * x[6] - model.V) / V_reg),
        T_motor=float(model.torque(I)), T_creep_l=float(model.creep_torque(x[5], "l")),
        T_creep_r=float(model.creep_torque(x[6], "r")), P_el=float(model.v[0] * I[0]), residual=scale,
        other_equilibria=others,
        vehicle_acceleration=float(model.rhs(x)[model.i_V]) if model.i_V is not None else 0.0)


def creep_damping(params, omega_wheel, side="l"):
    """d(r·N·μ)/dω_wheel at wheel speed ``omega_wheel`` [Nms/rad]: the damping the creep's slope adds to
    wheel ``side`` (negative on the falling branch of the adhesion law)."""
    return SyncFrameModel(params).creep_damping(omega_wheel, side)


__all__ = ["NoOperatingPoint", "OperatingPoint", "bisect", "operating_point", "creep_damping"]
