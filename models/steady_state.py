"""The drive's steady operating point, and the synchronous-frame model it is an equilibrium of (beyond
the paper). ``models.analysis.stability`` linearizes this model for the eigenvalues; a run that starts at
the operating point (``initial.state = "operating-point"``) takes its states from here.

Under the direct-on-line supply the stator quantities rotate at ω_e, so in the stationary frame the
steady state is periodic. Written in the synchronous frame, i = e^{jω_e t}·I (an exact transform of
Eq. 5 for stator and rotor currents alike), and with relative angles for the elastic coordinates, the
steady state is an equilibrium of an autonomous system with 11 states:

    x = (θ_c, θ_l, θ_r, ω1, ω2, ω3, ω4, I_sd, I_sq, I_rd, I_rq)
    θ_c = φ1 − φ2 (clutch),  θ_l = χ·φ2 − φ3,  θ_r = χ·φ2 − φ4 (axle halves)

    θ̇_c = ω1 − ω2,  θ̇_l = χω2 − ω3,  θ̇_r = χω2 − ω4
    I_s·ω̇1 = M_s − k1θ_c − c1(ω1 − ω2)                                   (Eq. 1, 6)
    (I_z + χ²I_g)·ω̇2 = k1θ_c + c1(ω1 − ω2) − χ[k2θ_l + c2(χω2 − ω3)] − χ[k3θ_r + c3(χω2 − ω4)]
    I_kl·ω̇3 = k2θ_l + c2(χω2 − ω3) − r·N·μ(s_l),  likewise the right wheel     (Eqs. 2–4)
    L·İ = v − [R + Ω(ω1)·L]·I,  v = (√(3/2)·U, 0, 0, 0),                    (Eq. 5, rotated)
    Ω = blockdiag(ω_e·J, (ω_e − p·ω1)·J),  J = [[0, −1], [1, 0]]
    M_s = p·(3/2)Lm·(I_sq·I_rd − I_sd·I_rq)                                  (Eq. 6, unchanged)

The equilibrium has ω1 = ω2 = ω, ω3 = ω4 = χω and reduces to one equation in ω, the motor's
equivalent-circuit torque against the creep's: T_m(ω) = χ·r·N·(μ(s_l) + μ(s_r)). It is bracketed on a
fine grid, refined by bisection, and then polished by Newton on all 11 equations. The Jacobian is
analytic, with dμ/ds and dμ/dw from ``models.adhesion``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from electric.bisection import NoSignChange, bisection
from electric.motor import park_torque
from electric.saturation import sync_frame_didt

from .adhesion import law_dmu
from . import gear_mesh
from .contact import (WheelLaws, creep_speed, law_value, origin_slope, regularized_slope, running_resistance,
                      slope_relaxation_length)

STATE_NAMES = ("theta_clutch", "theta_axle_l", "theta_axle_r", "omega_motor", "omega_pinion", "omega_wheel_l",
               "omega_wheel_r", "I_sd", "I_sq", "I_rd", "I_rq")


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


class SyncFrameModel:
    """The synchronous-frame model of one parameter set: the 11 states of the module docstring, then
    the creep torques T_l, T_r with creep relaxation (``track.relaxation_length > 0``), then the vehicle
    speed V with a vehicle mass. With a vehicle mass the model is taken at the current V: the vehicle's
    acceleration (Σ T_i/r_i − F_res)/m_v is not zero there, but its time scale (seconds and longer) is
    far from the drivetrain's modes, so the linearization at that V is quasi-static (docs/contact.md)."""

    def __init__(self, params):
        d, m, t, veh = params.drivetrain, params.motor, params.track, params.vehicle
        self.params = params
        self.chi = d.chi
        self.J = np.array([d.I_s, d.I_z + d.chi ** 2 * d.I_g, d.I_kl, d.I_kr])
        self.k = (d.k1, d.k2, d.k3)
        self.c = (d.c1, d.c2, d.c3)
        self.V = params.V
        self.wheels = {}
        laws = WheelLaws(params)
        for side in ("l", "r"):
            law = laws.at(side, 0.0)  # the law under the wheel where the run starts
            self.wheels[side] = (params.wheel_radius(side), params.wheel_normal_force(side), law)
        self.r = params.mean_wheel_radius
        self.relax_L = float(t.relaxation_length)
        # relaxation = "slope": L follows the law's slope (models.contact.slope_relaxation_length)
        self.relax_slope = t.relaxation == "slope" and self.relax_L > 0
        self.relax_floor = float(t.relaxation_floor)
        self.s_reg = float(t.creep_regularization)
        self.v_min = float(t.creep_speed_min)
        self.mass = float(veh.mass)
        self.res = (float(veh.resistance_a), float(veh.resistance_b), float(veh.resistance_c))
        self.n = 11 + (2 if self.relax_L > 0 else 0) + (1 if self.mass > 0 else 0)
        self.i_T = 11 if self.relax_L > 0 else None        # index of T_l (T_r follows)
        self.i_V = self.n - 1 if self.mass > 0 else None    # index of V
        # a compliant gear mesh: δ = χφ2 − φ_g and ω_g last, the pinion I_z alone (models.gear_mesh.sync_rhs)
        self.mesh = d if gear_mesh.has_mesh(d) else None
        self.i_mesh = self.n if self.mesh is not None else None
        if self.mesh is not None:
            self.n += 2
            self.J[1] = d.I_z
        self.p = m.pole_pairs
        self.M = 1.5 * m.Lm
        self.Rs, self.Rr = m.Rs, m.Rr
        self.we = m.omega_e
        self.L = np.array(m.inductance_matrix())
        self.Linv = np.linalg.inv(self.L)
        self.v = np.array([math.sqrt(1.5) * m.U, 0.0, 0.0, 0.0])
        self.R = np.diag([m.Rs, m.Rs, m.Rr, m.Rr])
        self.km = m.k  # with main-flux saturation (k.sat_n > 0) the motor rows are electric.saturation's

    def omega_matrix(self, omega1):
        Jr = np.array([[0.0, -1.0], [1.0, 0.0]])
        W = np.zeros((4, 4))
        W[0:2, 0:2] = self.we * Jr
        W[2:4, 2:4] = (self.we - self.p * omega1) * Jr
        return W

    def torque(self, I):
        if self.km.sat_n > 0:
            return park_torque(I[0], I[1], I[2], I[3], self.km)
        return self.p * self.M * (I[1] * I[2] - I[0] * I[3])

    def speed(self, x):
        """The vehicle speed of state ``x``: its state with a vehicle mass, else the constant V."""
        return x[self.i_V] if self.i_V is not None else self.V

    def lag_length(self, omega, side="l", V=None):
        """The creep-force lag's relaxation length [m] of wheel ``side`` at wheel speed ``omega``: L, or with
        ``track.relaxation = "slope"`` L0·max(μ'/μ'_0, φ) (``models.contact``). The Jacobian holds it at
        its value (exact where T = T*, at the operating point: its derivative multiplies T* − T)."""
        if not self.relax_slope:
            return self.relax_L
        r, N, law = self.wheels[side]
        V = self.V if V is None else V
        V_reg = creep_speed(V, self.v_min)
        w = r * omega - V
        mu_s = regularized_slope(law.kind, w / V_reg, w, law.coefficients, self.s_reg, V_reg)
        return slope_relaxation_length(mu_s, self.relax_L, origin_slope(law, self.s_reg), self.relax_floor)

    def creep_torque(self, omega_wheel, side="l", V=None):
        """T* = r_i·μ_i(s_i, w_i)·N_i [Nm] (``models.contact``) at wheel speed ``omega_wheel``."""
        return self.creep_partials(omega_wheel, side, V)[0]

    def creep_partials(self, omega, side="l", V=None):
        """(T*, ∂T*/∂ω_wheel, ∂T*/∂V) of wheel ``side``, analytic (``models.contact``; the slopes from
        ``models.adhesion.law_dmu``)."""
        r, N, law = self.wheels[side]
        V = self.V if V is None else V
        V_reg = creep_speed(V, self.v_min)
        dVreg = (1.0 if V > 0 else -1.0) if abs(V) > self.v_min else 0.0
        w = r * omega - V
        s = w / V_reg
        ds_dw = 1.0 / V_reg                        # ∂s/∂ω = r/V̄, ∂s/∂V = −1/V̄ − s·V̄'/V̄
        ds_dV = -1.0 / V_reg - s * dVreg / V_reg
        c = law.coefficients
        if self.s_reg > 0.0 and -self.s_reg < s < self.s_reg:
            w_r = self.s_reg * V_reg
            mu_r = law_value(law.kind, self.s_reg, w_r, c)
            _, mu_r_w = law_dmu(law.kind, self.s_reg, w_r, c)
            mu = mu_r * s / self.s_reg
            dmu_domega = mu_r / self.s_reg * ds_dw * r
            dmu_dV = mu_r / self.s_reg * ds_dV + s / self.s_reg * mu_r_w * self.s_reg * dVreg
        else:
            mu = law_value(law.kind, s, w, c)
            mu_s, mu_w = law_dmu(law.kind, s, w, c)
            dmu_domega = (mu_s * ds_dw + mu_w) * r
            dmu_dV = mu_s * ds_dV - mu_w
        return r * N * mu, r * N * dmu_domega, r * N * dmu_dV

    def resistance(self, V):
        a, b, c = self.res
        return running_resistance(V, a, b, c, self.v_min)

    def rhs(self, x):
        th_c, th_l, th_r, w1, w2, w3, w4 = x[:7]
        I = x[7:11]
        k1, k2, k3 = self.k
        c1, c2, c3 = self.c
        chi = self.chi
        V = self.speed(x)
        clutch = k1 * th_c + c1 * (w1 - w2)
        axle_l = k2 * th_l + c2 * (chi * w2 - w3)
        axle_r = k3 * th_r + c3 * (chi * w2 - w4)
        Ts_l = self.creep_torque(w3, "l", V)
        Ts_r = self.creep_torque(w4, "r", V)
        f = np.empty(self.n)
        if self.i_T is not None:
            T_l, T_r = x[self.i_T], x[self.i_T + 1]
            V_reg = creep_speed(V, self.v_min)
            f[self.i_T] = V_reg / self.lag_length(w3, "l", V) * (Ts_l - T_l)
            f[self.i_T + 1] = V_reg / self.lag_length(w4, "r", V) * (Ts_r - T_r)
        else:
            T_l, T_r = Ts_l, Ts_r
        f[0] = w1 - w2
        f[1] = chi * w2 - w3
        f[2] = chi * w2 - w4
        f[3] = (self.torque(I) - clutch) / self.J[0]
        f[4] = (clutch - chi * axle_l - chi * axle_r) / self.J[1]
        f[5] = (axle_l - T_l) / self.J[2]
        f[6] = (axle_r - T_r) / self.J[3]
        if self.km.sat_n > 0:
            f[7:11] = sync_frame_didt(self.km, self.v, I, w1, self.we)
        else:
            f[7:11] = self.Linv @ (self.v - (self.R + self.omega_matrix(w1) @ self.L) @ I)
        if self.i_V is not None:
            r_l, r_r = self.wheels["l"][0], self.wheels["r"][0]
            f[self.i_V] = (T_l / r_l + T_r / r_r - self.resistance(V)) / self.mass
        if self.mesh is not None:
            gear_mesh.sync_rhs(self, self.mesh, x, f)
        return f

    def jacobian(self, x, creep_slope=True):
        """Analytic ∂f/∂x. ``creep_slope=False`` drops the creep's dμ terms (to isolate their share)."""
        k1, k2, k3 = self.k
        c1, c2, c3 = self.c
        chi = self.chi
        n = self.n
        Jm = np.zeros((n, n))
        Jm[0, 3], Jm[0, 4] = 1.0, -1.0
        Jm[1, 4], Jm[1, 5] = chi, -1.0
        Jm[2, 4], Jm[2, 6] = chi, -1.0
        # rotor
        I = x[7:11]
        pM = self.p * self.M
        dT = pM * np.array([-I[3], I[2], I[1], -I[0]])
        Jm[3, 0] = -k1 / self.J[0]
        Jm[3, 3] = -c1 / self.J[0]
        Jm[3, 4] = c1 / self.J[0]
        Jm[3, 7:11] = dT / self.J[0]
        # pinion with gear
        Jm[4, 0] = k1 / self.J[1]
        Jm[4, 1] = -chi * k2 / self.J[1]
        Jm[4, 2] = -chi * k3 / self.J[1]
        Jm[4, 3] = c1 / self.J[1]
        Jm[4, 4] = (-c1 - chi * chi * (c2 + c3)) / self.J[1]
        Jm[4, 5] = chi * c2 / self.J[1]
        Jm[4, 6] = chi * c3 / self.J[1]
        V = self.speed(x)
        # wheels: the creep torque T* = r·N·μ(s, w), s = w/V̄, w = r·ω − V, or its lag T
        for j, (row, th, kk, cc, side) in enumerate(((5, 1, k2, c2, "l"), (6, 2, k3, c3, "r"))):
            Jw = self.J[row - 3]
            Jm[row, th] = kk / Jw
            Jm[row, 4] = chi * cc / Jw
            Jm[row, row] = -cc / Jw
            T_star, dT_dw, dT_dV = self.creep_partials(x[row], side, V)
            if not creep_slope:
                dT_dw = dT_dV = 0.0
            r_i = self.wheels[side][0]
            if self.i_T is not None:
                iT = self.i_T + j
                L_j = self.lag_length(x[row], side, V)
                rate = creep_speed(V, self.v_min) / L_j
                Jm[row, iT] = -1.0 / Jw
                Jm[iT, row] = rate * dT_dw
                Jm[iT, iT] = -rate
                if self.i_V is not None:
                    dVreg = (1.0 if V > 0 else -1.0) if abs(V) > self.v_min else 0.0
                    Jm[iT, self.i_V] = rate * dT_dV + dVreg / L_j * (T_star - x[iT])
                    Jm[self.i_V, iT] = 1.0 / (r_i * self.mass)
            else:
                Jm[row, row] -= dT_dw / Jw
                if self.i_V is not None:
                    Jm[row, self.i_V] = -dT_dV / Jw
                    Jm[self.i_V, row] = dT_dw / (r_i * self.mass)
                    Jm[self.i_V, self.i_V] += dT_dV / (r_i * self.mass)
        if self.i_V is not None:
            a, b, c = self.res
            dres = (a / self.v_min if abs(V) < self.v_min else 0.0) + b + 2.0 * c * abs(V)
            Jm[self.i_V, self.i_V] -= dres / self.mass
        # electrical: İ = L⁻¹(v − (R + Ω(ω1)L)I)
        Jm[7:11, 7:11] = -self.Linv @ (self.R + self.omega_matrix(x[3]) @ self.L)
        dW = np.zeros((4, 4))
        dW[2:4, 2:4] = -self.p * np.array([[0.0, -1.0], [1.0, 0.0]])
        Jm[7:11, 3] = -self.Linv @ (dW @ self.L @ I)
        if self.km.sat_n > 0:
            self._saturated_motor_rows(x, Jm)
        if self.mesh is not None:
            gear_mesh.sync_jacobian(self, self.mesh, x, Jm)
        return Jm

    def _saturated_motor_rows(self, x, Jm):
        """With main-flux saturation: the motor's rows (di/dt by the currents and ω1) and the torque's
        derivatives by the currents, by central differences of :meth:`rhs` (the saturated equations,
        electric.saturation); they hold the dynamic inductance along i_m and the secant one across it."""
        for j in (3, 7, 8, 9, 10):
            step = 1e-6 * max(1.0, abs(x[j]))
            up, down = x.copy(), x.copy()
            up[j] += step
            down[j] -= step
            df = (self.rhs(up) - self.rhs(down)) / (2.0 * step)
            Jm[7:11, j] = df[7:11]
            if j != 3:
                Jm[3, j] = df[3]

    def creep_damping(self, omega_wheel, side="l"):
        """d(r·N·μ)/dω_wheel = r²·N·(∂μ/∂s / V̄ + ∂μ/∂w) [Nms/rad]; negative on the falling branch."""
        return self.creep_partials(omega_wheel, side)[1]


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


# ----------------------------------------------------------------------------------------------
# Under field-oriented control
# ----------------------------------------------------------------------------------------------
@dataclass
class FocOperatingPoint:
    """The steady state of the inverter-fed drive at the torque demand (``supply.kind = "foc"``): the
    motor torque is the demand (after the current limit), the wheels turn at the speed where the creep
    torques balance it."""

    omega_motor: float
    creep_l: float
    creep_r: float
    T_motor: float
    T_creep_l: float
    T_creep_r: float
    theta_clutch: float
    theta_axle_l: float
    theta_axle_r: float
    currents: tuple  # (i_s_alpha, i_s_beta, i_r_d, i_r_q) at t = 0, the flux along α
    other_creeps: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    R_s: float = 0.0  # the motor's resistances, for the copper losses in P_el [Ω]
    R_r: float = 0.0
    motor_slip: float = math.nan  # not a line-fed motor: no slip against a supply frequency

    @property
    def P_el(self):
        """Mechanical output T·ω plus the stator and rotor copper losses [W] (the inverter is lossless)."""
        i_sa, i_sb, i_rd, i_rq = self.currents
        return self.T_motor * self.omega_motor + self.R_s * (i_sa ** 2 + i_sb ** 2) + self.R_r * (i_rd ** 2 + i_rq ** 2)

    def to_dict(self):
        return {"supply": "foc", "omega_motor_rad_per_s": self.omega_motor, "creep_l": self.creep_l,
                "creep_r": self.creep_r, "T_motor_Nm": self.T_motor, "T_creep_l_Nm": self.T_creep_l,
                "T_creep_r_Nm": self.T_creep_r, "P_el_kW": self.P_el / 1e3, "clutch_twist_rad": self.theta_clutch,
                "axle_twist_l_rad": self.theta_axle_l, "axle_twist_r_rad": self.theta_axle_r,
                "currents_at_t0_A": list(self.currents), "other_balancing_creeps": self.other_creeps,
                "notes": self.notes}


def foc_operating_point(params, omega_wheel=None) -> FocOperatingPoint:
    """The FOC drive's steady state at ``control.T_demand`` (see :class:`FocOperatingPoint`), the demand limited as
    the controller limits it (the current limit at ψ_r_ref, and T_max, P_max/|ω| and with field weakening the
    machine's envelope at the wheel speed of the balance, ``electric.traction_control.torque_limits``). Of several
    wheel speeds that balance the torque, the one of lowest non-negative creep is taken, or with ``omega_wheel``
    [rad/s] the one nearest that wheel speed (a speed loop that holds it: the torque is then the balance's there,
    and on Eq. (4)'s law above ≈ 2.09 kNm a second balance lies on the rising branch). Raises
    :class:`NoOperatingPoint` if none balances it, e.g. a demand beyond the adhesion limit."""
    from electric import foc_constants, foc_steady_currents
    model = SyncFrameModel(params)
    cp = foc_constants(params.supply, params.motor)
    i_q_max = math.sqrt(max(cp.i_max ** 2 - cp.i_d_ref ** 2, 0.0))
    T = max(-cp.p * cp.k_r * cp.psi_ref * i_q_max, min(cp.p * cp.k_r * cp.psi_ref * i_q_max, params.control.T_demand))
    chi, V = model.chi, model.V
    r_bar = params.mean_wheel_radius
    V_reg = creep_speed(V, model.v_min)

    from electric.current_control import torque_capability
    from electric.traction_control import torque_limits, traction_constants
    tp = traction_constants(params.control, params.supply.T_s)

    def limited(w):  # the torque at wheel speed w: the demand within T_max, P_max and the envelope (FW)
        T_hi, T_lo = torque_limits(tp, w / chi, *torque_capability(cp, w / chi))
        return min(max(T, -T_lo), T_hi)

    def g(s):  # torque balance at the mean-radius creep s
        w = (V + s * V_reg) / r_bar
        return chi * (model.creep_torque(w, "l") + model.creep_torque(w, "r")) - limited(w)

    grid = np.linspace(-0.5, 1.0, 6001)
    f = np.array([g(s) for s in grid])
    roots = []
    for i in range(grid.size - 1):
        if f[i] == 0.0:
            roots.append(float(grid[i]))
        elif f[i] * f[i + 1] < 0.0:
            root = bisect(g, grid[i], grid[i + 1], 1e-14)
            if abs(g(root)) < 1e-6 * max(abs(T), 1.0):  # not a jump of the law
                roots.append(float(root))
    if not roots:
        raise NoOperatingPoint(f"no wheel speed balances the torque demand {T:.5g} Nm with the creep torques "
                               f"(creep -0.5 to 1): the demand exceeds the adhesion limit, or meets it only at a "
                               f"jump of the adhesion law")
    good = [s for s in roots if s >= 0.0]
    s = min(good) if good else max(roots)
    if omega_wheel is not None:
        s = min(roots, key=lambda q: abs((V + q * V_reg) / r_bar - omega_wheel))
    w = (V + s * V_reg) / r_bar
    T = limited(w)
    T_l, T_r = model.creep_torque(w, "l"), model.creep_torque(w, "r")
    r_l, r_r = model.wheels["l"][0], model.wheels["r"][0]
    return FocOperatingPoint(
        omega_motor=w / chi, creep_l=(r_l * w - V) / V_reg, creep_r=(r_r * w - V) / V_reg, T_motor=T,
        T_creep_l=T_l, T_creep_r=T_r, theta_clutch=T / model.k[0], theta_axle_l=T_l / model.k[1],
        theta_axle_r=T_r / model.k[2], currents=tuple(float(c) for c in foc_steady_currents(cp, T, w / chi)),
        other_creeps=[x for x in roots if x != s], R_s=params.motor.Rs, R_r=params.motor.Rr)


def foc_operating_point_with_notes(params):
    """The FOC drive's operating point with notes on its speed loop, anti-slip and voltage limit. With the
    speed PI on wheel speed and unsaturated, the operating point is at the wheel speed v_ref/r̄ (the torque
    from the creep balance there); otherwise at the torque demand."""
    from electric import steady_state_voltage
    c = params.control
    note = []
    op = None
    if c.speed_control:
        model = SyncFrameModel(params)
        if c.speed_feedback == "wheel":
            w = c.v_ref / params.mean_wheel_radius
            T = model.chi * (model.creep_torque(w, "l") + model.creep_torque(w, "r"))
            if 0.0 <= T <= c.T_demand:
                op = foc_operating_point(params.replace(control={"T_demand": float(T)}), omega_wheel=w)
                note.append(f"the speed PI holds the wheels at v_ref = {c.v_ref:g} m/s (torque {T:.5g} Nm, "
                            f"below the demand {c.T_demand:g} Nm)")
            else:
                note.append(f"the speed PI is saturated at the torque demand {c.T_demand:g} Nm (holding v_ref = "
                            f"{c.v_ref:g} m/s would need {T:.5g} Nm): no speed feedback at this point")
        else:
            note.append("the speed PI acts on the vehicle speed, taken at its current value (quasi-static)")
    if op is None:
        op = foc_operating_point(params)
    if c.antislip:
        worst = max(op.creep_l, op.creep_r)
        note.append(f"anti-slip {'is active' if worst > c.creep_threshold else 'is inactive'} at this point "
                    f"(creep {worst:.4g} against the threshold {c.creep_threshold:g})"
                    + ("; it reduces the torque until the creep falls below the threshold, so the drive does not "
                       "stay here" if worst > c.creep_threshold else "") + "; the linearization leaves it out")
    u = steady_state_voltage(params.supply, params.motor, op.omega_motor, op.T_motor)
    if u > params.supply.u_max and params.supply.field_weakening:
        note.append(f"field weakening: at {op.omega_motor:.4g} rad/s and {op.T_motor:.5g} Nm (the demand within the "
                    f"machine's envelope) the flux is below psi_r_ref")
    elif u > params.supply.u_max:
        note.append(f"the inverter cannot hold this point: at {op.omega_motor:.4g} rad/s and {op.T_motor:.5g} Nm the "
                    f"motor needs |u| = {u:.5g} V, more than u_max = {params.supply.u_max:.5g} V (no field weakening "
                    f"is modelled); the current loop saturates")
    op.notes = note
    return op


def operating_point_rating(params, op):
    """The steady operating point ``op`` (line-fed :class:`OperatingPoint` or :class:`FocOperatingPoint`)
    against the motor's rating: ``electric.nameplate.rating_check`` of its stator current, stator voltage and
    mechanical power T·ω."""
    from electric.nameplate import rating_check
    if isinstance(op, FocOperatingPoint):
        from electric import steady_state_voltage
        i_s = math.hypot(op.currents[0], op.currents[1])
        u_s = steady_state_voltage(params.supply, params.motor, op.omega_motor, op.T_motor)
    else:  # the synchronous frame keeps the magnitudes; the line voltage is the supply's
        i_s = math.hypot(op.x[7], op.x[8])
        u_s = params.motor.k.u_amp
    return rating_check(params.motor, i_s, u_s, op.T_motor * op.omega_motor)
