"""Three-phase asynchronous (induction) traction motor in Park's αβ–dq equations, Eqs. (5)–(7).

Convention (MODEL-NOTES, "The inductance convention"): the transform is power invariant, so the
stator voltage vector is ``u = √(3/2)·U·(cos ω_e t, sin ω_e t)`` with ``U`` the *peak phase* voltage,
``Ls`` and ``Lr`` are per-phase self-inductances and ``Lm`` the peak stator–rotor mutual inductance.
The αβ–dq inductance matrix of Eq. (5) is then

    L = [[Ls + Lm/2, 0,         3/2·Lm,    0        ],
         [0,         Ls + Lm/2, 0,         3/2·Lm   ],
         [3/2·Lm,    0,         Lr + Lm/2, 0        ],
         [0,         3/2·Lm,    0,         Lr + Lm/2]]

and Eq. (5), read as ``L di/dt + R(φ̇₁) i = u(t)`` (MODEL-NOTES, Equations 2), has rotor rows that are
the stationary-frame rotor equation ``0 = dψ_r/dt + Rr·i_r − j·p·φ̇₁·ψ_r``.

The hot-path functions :func:`supply_voltage`, :func:`park_didt`, :func:`park_torque` and :func:`park_power` are plain scalar
code over the named constants :class:`MotorConstants`, so that the same code serves the Exudyn user
functions and the numba-compiled reference RK4 (numba compiles a NamedTuple's fields to plain values).
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field
from typing import NamedTuple

from . import saturation as _sat
from .fieldspec import PLAIN_TYPES, check_fields, documented, param


class MotorConstants(NamedTuple):
    """The motor's constants as the hot path uses them, derived once by :class:`InductionMotor`."""

    Rs: float       # stator resistance [Ω]
    Rr: float       # rotor resistance [Ω]
    p: float        # pole pairs [–]
    M: float        # αβ main inductance 3/2·Lm [H]
    Lss: float      # αβ stator inductance Ls + Lm/2 [H]
    Lrr: float      # αβ rotor inductance Lr + Lm/2 [H]
    u_amp: float    # supply voltage vector magnitude √(3/2)·U [V]
    omega_e: float  # supply circular frequency [rad/s]
    g_s: float      # entries of L⁻¹: Lrr/det, M/det, Lss/det [1/H]
    g_m: float
    g_r: float
    sat_n: int = 0  # nodes of the magnetising curve: 0, linear (SaturatedMotorConstants has a curve)


class SaturatedMotorConstants(NamedTuple):
    """:class:`MotorConstants` with a magnetising curve (``saturation = "curve"``, ``electric.saturation``): a
    type of its own, so that compiled code chooses the linear or the saturated equations by the constants'
    type (``electric.jitable.motor_didt``) and a linear kernel holds no saturated code."""

    Rs: float
    Rr: float
    p: float
    M: float
    Lss: float
    Lrr: float
    u_amp: float
    omega_e: float
    g_s: float
    g_m: float
    g_r: float
    sat_n: int          # nodes of the magnetising curve, the origin included
    sat_i: tuple        # the nodes' |i_m| [A], padded to N_CURVE + 1
    sat_psi: tuple      # the nodes' |ψ_m| [Vs]
    sat_d: tuple        # the nodes' slopes dψ_m/di_m [H]
    L_sigma_s: float    # αβ stator leakage Lss − M = Ls − Lm [H]
    L_sigma_r: float    # αβ rotor leakage Lrr − M = Lr − Lm [H]
    g_sigma: float      # 1/L_sigma_s + 1/L_sigma_r [1/H]


def supply_voltage(t, k):
    """Direct-on-line stator voltage (u_α, u_β) = √(3/2)·U·(cos ω_e t, sin ω_e t) [V], Eq. (5)."""
    we_t = k.omega_e * t
    return k.u_amp * math.cos(we_t), k.u_amp * math.sin(we_t)


def park_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k):
    """di/dt of the four currents, Eq. (5) solved for di/dt: ``L⁻¹·(u − R(φ̇₁)·i)``.

    ``(u_alpha, u_beta)`` is the stator voltage [V] (:func:`supply_voltage` for the direct-on-line
    supply), ``omega`` the rotor's mechanical speed φ̇₁ [rad/s]. Returns a 4-tuple [A/s]. ``L⁻¹``
    enters through its three distinct entries ``g_s, g_m, g_r``; nothing else is allocated. With main-flux
    saturation (``k.sat_n > 0``) it is :func:`electric.saturation.saturated_didt`. Compiled code calls
    ``electric.jitable.motor_didt``, which picks one of the two by the type of ``k``.
    """
    if k.sat_n > 0:
        return _sat.saturated_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k)
    return linear_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k)


def linear_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k):
    """:func:`park_didt` of the linear motor (Eq. 5 as printed)."""
    p_omega = k.p * omega
    M = k.M
    Lrr = k.Lrr
    # u − R(φ̇₁)·i, rows of Eq. (5)
    r1 = u_alpha - k.Rs * i_s_alpha
    r2 = u_beta - k.Rs * i_s_beta
    r3 = -(M * p_omega * i_s_beta + k.Rr * i_r_d + p_omega * Lrr * i_r_q)
    r4 = M * p_omega * i_s_alpha + p_omega * Lrr * i_r_d - k.Rr * i_r_q
    g_s = k.g_s
    g_m = k.g_m
    g_r = k.g_r
    return (g_s * r1 - g_m * r3,
            g_s * r2 - g_m * r4,
            g_r * r3 - g_m * r1,
            g_r * r4 - g_m * r2)


def park_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k):
    """Electromagnetic torque M_s of Eq. (6) [Nm]: 3/2·p·Lm·(i_β^s·i_d^r − i_α^s·i_q^r); with saturation the
    secant main inductance L_m(|i_s + i_r|) in place of 3/2·Lm (``electric.saturation``; compiled code:
    ``electric.jitable.motor_torque``)."""
    if k.sat_n > 0:
        return saturated_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k)
    return linear_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k)


def linear_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k):
    """:func:`park_torque` of the linear motor."""
    return k.p * k.M * (i_s_beta * i_r_d - i_s_alpha * i_r_q)


def saturated_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k):
    """:func:`park_torque` with the secant main inductance."""
    return k.p * _sat.secant_inductance(i_s_alpha + i_r_d, i_s_beta + i_r_q, k) * (i_s_beta * i_r_d
                                                                                   - i_s_alpha * i_r_q)


def park_power(u_alpha, u_beta, i_s_alpha, i_s_beta):
    """Electric input power, the integrand of Eq. (7) [W]: u_α·i_α + u_β·i_β."""
    return u_alpha * i_s_alpha + u_beta * i_s_beta


@documented
@dataclass(frozen=True)
class InductionMotor:
    """Squirrel-cage induction motor on a direct-on-line sinusoidal supply (paper, Eqs. 5–7).

    Each parameter's unit, default, allowed values and source are declared with it (``[motor]``; the
    table below is made from them). The inductance matrix is inverted once, here; the hot path uses the
    named constants :attr:`k`.
    """

    FIELD_TYPES = PLAIN_TYPES  # Python's int and float: the values go to numba constants as they are

    Rs: float = param(0.288, "Ω", "stator resistance, paper Sec. 2", gt=0)
    Rr: float = param(0.158, "Ω", "rotor resistance referred to the stator, paper Sec. 2", gt=0)
    Lm: float = param(0.0412, "H", "peak stator–rotor mutual inductance, paper Sec. 2 (MODEL-NOTES 3)", gt=0)
    Ls: float = param(0.0425, "H", "stator per-phase self-inductance, paper Sec. 2", gt=0)
    Lr: float = param(0.0418, "H", "rotor per-phase self-inductance (L_r'), paper Sec. 2", gt=0)
    pole_pairs: int = param(4, "–", "number of pole pairs p, paper Sec. 2", ge=(1, "must be an integer >= 1"))
    U: float = param(3000.0, "V", "peak phase supply voltage, paper Sec. 2 (MODEL-NOTES 3: peak phase)", gt=0)
    f_supply: float = param(60.0, "Hz", "supply frequency, ω_e = 2π·f_supply, paper Sec. 2", gt=0)
    # the rating: what the motor may carry continuously, for the report's rating check
    # (electric.nameplate.rating_check); nothing in the dynamics reads them
    rated_power: float = param(0.0, "W", "rated (shaft) power; 0 = not given (the paper gives no rating). Set by "
                               "electric.nameplate.motor_from_nameplate from nameplate.P_rated", ge=0)
    rated_current: float = param(0.0, "A", "rated stator current, RMS per phase of the equivalent star (= the line "
                                 "current); 0 = not given", ge=0)
    rated_voltage: float = param(0.0, "V", "rated voltage, RMS line to line (|u| of the power-invariant space "
                                 "vector); 0 = not given", ge=0)
    # main-flux saturation (electric.saturation, docs/saturation.md); the default is the paper's linear circuit
    saturation: str = param("linear", "–", "\"linear\": the main inductance is 3/2·Lm at every current (the paper); "
                            "\"curve\": the main flux follows the magnetising curve i_m_curve, "
                            "psi_m_curve (Levi's main-flux saturation, leakages constant)",
                            choices=("linear", "curve"))
    i_m_curve: tuple = param((), "A", "the curve's |i_m| = |i_s + i_r| (power-invariant αβ, as the "
                                       "currents) after the origin, rising; with saturation = \"curve\"",
                                       allowed=f"1 to {_sat.N_CURVE} rising numbers > 0")
    psi_m_curve: tuple = param((), "Vs", "the curve's main flux |ψ_m| at those currents, rising; the first "
                                    "point on ψ = 3/2·Lm·i (within 0.1 %)", allowed="rising numbers > 0")
    k: MotorConstants | SaturatedMotorConstants = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        check_fields("motor", self)
        Lss = self.Ls + 0.5 * self.Lm
        Lrr = self.Lr + 0.5 * self.Lm
        M = 1.5 * self.Lm
        det = Lss * Lrr - M * M
        # L = [[Lss, M], [M, Lrr]] ⊗ I₂ is positive definite iff Lss > 0 and det > 0.
        if det <= 0.0:
            raise ValueError(
                f"motor inductances Ls={self.Ls!r}, Lr={self.Lr!r}, Lm={self.Lm!r}: the inductance matrix of "
                f"Eq. (5) is not positive definite ((Ls+Lm/2)(Lr+Lm/2) - (3/2 Lm)^2 = {det:.4g} <= 0); "
                f"physical machines have Ls > Lm and Lr > Lm (positive leakage)")
        curve = self._saturation_constants(M)
        k = (SaturatedMotorConstants if curve else MotorConstants)(
            Rs=float(self.Rs), Rr=float(self.Rr), p=float(self.pole_pairs), M=M, Lss=Lss, Lrr=Lrr,
            u_amp=math.sqrt(1.5) * self.U, omega_e=2.0 * math.pi * self.f_supply, g_s=Lrr / det, g_m=M / det,
            g_r=Lss / det, **curve)
        object.__setattr__(self, "k", k)

    def _saturation_constants(self, M):
        """The curve's fields of :class:`MotorConstants` (none with ``saturation = "linear"``); refuses a curve
        with the wrong saturation, one that is not monotonic or misses the linear inductance at low current."""
        points = {}
        for name in ("i_m_curve", "psi_m_curve"):
            value = getattr(self, name)
            if not isinstance(value, (list, tuple)) or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
                raise ValueError(f"motor.{name} = {value!r}: must be a list of numbers")
            points[name] = tuple(float(v) for v in value)
            object.__setattr__(self, name, points[name])
        if self.saturation == "linear":
            if points["i_m_curve"] or points["psi_m_curve"]:
                raise ValueError(f"motor.i_m_curve / psi_m_curve given with motor.saturation = "
                                 f"\"linear\": set motor.saturation = \"curve\" to use the curve, or leave them out")
            return {}
        if not (self.Ls > self.Lm and self.Lr > self.Lm):
            raise ValueError(f"motor.saturation = \"curve\" with Ls={self.Ls!r}, Lr={self.Lr!r}, Lm={self.Lm!r}: "
                             f"the saturated model needs positive leakages Ls > Lm and Lr > Lm")
        n, x, y, d = _sat.curve_nodes(M, points["i_m_curve"], points["psi_m_curve"])
        L_s, L_r = self.Ls - self.Lm, self.Lr - self.Lm
        return dict(sat_n=n, sat_i=x, sat_psi=y, sat_d=d, L_sigma_s=L_s, L_sigma_r=L_r,
                    g_sigma=1.0 / L_s + 1.0 / L_r)

    # -- derived quantities --------------------------------------------------------------------
    @property
    def omega_e(self) -> float:
        """Supply circular frequency ω_e [rad/s]."""
        return 2.0 * math.pi * self.f_supply

    @property
    def omega_sync(self) -> float:
        """Synchronous mechanical speed ω_e/p [rad/s]."""
        return self.omega_e / self.pole_pairs

    @property
    def leakage_factor(self) -> float:
        """σ = 1 − (3/2·Lm)² / ((Ls + Lm/2)(Lr + Lm/2)); ≈ 0.030 for the paper's motor."""
        return 1.0 - self.k.M ** 2 / (self.k.Lss * self.k.Lrr)

    def inductance_matrix(self):
        """The 4×4 inductance matrix L of Eq. (5) as nested lists [H]."""
        Lss, Lrr, M = self.k.Lss, self.k.Lrr, self.k.M
        return [[Lss, 0.0, M, 0.0], [0.0, Lss, 0.0, M], [M, 0.0, Lrr, 0.0], [0.0, M, 0.0, Lrr]]

    # -- dynamic model -------------------------------------------------------------------------
    def derivatives(self, t, currents, omega):
        """di/dt of ``currents = (i_s_alpha, i_s_beta, i_r_d, i_r_q)`` [A] at rotor speed ``omega``
        [rad/s] and time ``t`` [s], Eq. (5). Returns a 4-tuple [A/s]."""
        ia, ib, ird, irq = currents
        u_alpha, u_beta = supply_voltage(t, self.k)
        return park_didt(u_alpha, u_beta, ia, ib, ird, irq, omega, self.k)

    def torque(self, currents):
        """Electromagnetic torque, Eq. (6) [Nm]."""
        ia, ib, ird, irq = currents
        return park_torque(ia, ib, ird, irq, self.k)

    def power(self, t, currents):
        """Electric input power p_el(t), the integrand of Eq. (7) [W]."""
        u_alpha, u_beta = supply_voltage(t, self.k)
        return park_power(u_alpha, u_beta, currents[0], currents[1])

    def magnetic_energy(self, currents):
        """½·iᵀ·L·i [J]; with saturation the field energy of ``electric.saturation.magnetic_energy``."""
        if self.k.sat_n > 0:
            return _sat.magnetic_energy(currents, self.k)
        ia, ib, ird, irq = currents
        Lss, Lrr, M = self.k.Lss, self.k.Lrr, self.k.M
        return 0.5 * (Lss * (ia * ia + ib * ib) + Lrr * (ird * ird + irq * irq)) + M * (ia * ird + ib * irq)

    # -- steady state (phasor / equivalent circuit) ----------------------------------------------
    def steady_state_phasors(self, omega):
        """Complex stator and rotor current phasors ``(I_s, I_r)`` [A] at constant rotor speed.

        In steady state every αβ quantity rotates as ``X·e^{jω_e t}``. With ``i_s = i_α + j·i_β`` and
        ``i_r = i_d + j·i_q``, Eq. (5) becomes the equivalent-circuit pair

            √(3/2)·U = (Rs + jω_e·Lss)·I_s + jω_e·M·I_r
            0        = j(ω_e − p·ω)·(M·I_s + Lrr·I_r) + Rr·I_r

        which is solved here in closed form, independently of the time integration. With saturation the
        circuit is the same with the main inductance L_m(|I_s + I_r|), found by bisection
        (``electric.saturation.saturated_phasors``).
        """
        if self.k.sat_n > 0:
            return _sat.saturated_phasors(self.k, self.omega_e, self.omega_e - self.pole_pairs * omega)
        Lss, Lrr, M = self.k.Lss, self.k.Lrr, self.k.M
        we = self.omega_e
        slip_w = we - self.pole_pairs * omega          # rotor-frame (slip) frequency
        z_rr = self.Rr + 1j * slip_w * Lrr
        # I_r = −j·slip_w·M·I_s / z_rr
        ratio = -1j * slip_w * M / z_rr
        I_s = complex(self.k.u_amp) / (self.Rs + 1j * we * Lss + 1j * we * M * ratio)
        return I_s, ratio * I_s

    def steady_state_currents(self, omega, t=0.0):
        """Steady-state ``(i_s_alpha, i_s_beta, i_r_d, i_r_q)`` [A] at time ``t`` for constant ``omega``."""
        I_s, I_r = self.steady_state_phasors(omega)
        rot = cmath.exp(1j * self.omega_e * t)
        i_s, i_r = I_s * rot, I_r * rot
        return (i_s.real, i_s.imag, i_r.real, i_r.imag)

    def steady_state_torque(self, omega):
        """Steady-state electromagnetic torque at constant rotor speed ``omega`` [Nm]."""
        return self.torque(self.steady_state_currents(omega))

    def steady_state_power(self, omega):
        """Steady-state electric input power at constant rotor speed ``omega`` [W] (constant in time)."""
        return self.power(0.0, self.steady_state_currents(omega))
