"""The current loop of the traction motor: rotor-flux-oriented control (FOC), a sampled-data controller.

Everything here uses the motor's power-invariant αβ scaling (``electric.motor``): a space vector is
``x = √(2/3)·(x_a + a·x_b + a²·x_c)``, so the line supply of Eq. (5) is ``|u| = √(3/2)·U``. The
controller knows nothing of Exudyn or of the integrator that drives it. Its parameters are
:class:`~electric.supply.SupplyFOC`; the torque reference comes from ``electric.traction_control``; the
command goes to the inverter (``electric.inverter``: the voltage limit, PWM).

Machine quantities used by the controller (derived from :class:`~electric.motor.InductionMotor`):
``Lss = Ls + Lm/2``, ``Lrr = Lr + Lm/2``, ``M = 3/2·Lm``, ``k_r = M/Lrr``, rotor time constant
``τ_r = Lrr/Rr``, transient (leakage) inductance ``L_σ = Lss − M²/Lrr = σ·Lss`` and the
"total" resistance ``R_σ = Rs + k_r²·Rr``. These are the inverse-Γ parameters (Slemon, IEEE TIA
1989, https://doi.org/10.1109/28.44251): ``L_sgm = L_σ``, ``L_M = M²/Lrr``, ``R_R = k_r²·Rr``.

Field-oriented control, indirect rotor-flux orientation (Blaschke, Siemens Review 34, 1972;
Hasse's indirect method as in Novotny & Lipo, "Vector control and dynamics of AC drives", 1996,
Ch. 5; Holtz, "Sensorless control of induction motor drives", Proc. IEEE 90(8), 2002). In the
frame of the rotor flux ψ_r (d axis along ψ_r, angle θ_s, frequency ω_s)::

    τ_r·dψ_r/dt + ψ_r = M·i_d                            rotor flux (current model)
    ω_s = p·ω + ω_slip,  ω_slip = Rr·M·i_q / (Lrr·ψ_r)    slip frequency from the machine model
    T   = p·(M/Lrr)·ψ_r·i_q                               torque (Eq. 6 in flux coordinates)

The current model is integrated in the controller from the *measured* currents (a current-model
flux estimator; with exact parameters it equals the true flux), so the references are
``i_d_ref = ψ_r_ref/M`` and ``i_q_ref = T_ref·Lrr/(p·M·ψ̂_r)``, limited to ``|i| ≤ i_max`` with
priority to ``i_d``. The stator equation in the same frame (inverse-Γ form) is::

    L_σ·di/dt = u − R_σ·i − j·ω_s·L_σ·i + (Rr/Lrr − j·p·ω)·k_r·ψ_r

Current controller, in complex form (e = i_ref − i, x the integrator, u_real the realized voltage)::

    u = k_t·i_ref − k_fb·i + x + c_ff·u_ff
    u_ff = j·ω_s·L_σ·i − (Rr/Lrr − j·p·ω)·k_r·ψ̂_r           (cross terms and back-EMF)
    x_{k+1} = x_k + T_s·[k_i·e + g_aw·(u_real − u) + c_int·j·ω_s·(k_t·e + u_real − u)]

``current_controller = "imc"`` (default): internal-model control with active resistance
(Harnefors & Nee, "Model-based current control of AC machines using the internal model control
method", IEEE TIA 34(1), 1998): R_a = α_c·L_σ − R_σ, k_t = α_c·L_σ, k_fb = k_t + R_a,
k_i = α_c²·L_σ, g_aw = k_i/k_t = α_c, explicit decoupling c_ff = 1, c_int = 0. With exact
parameters and no delay the closed loop is ``i = α_c/(s + α_c)·i_ref`` in both axes.
``"complex_2dof"``: the 2DOF synchronous-frame complex-vector PI (Briz, Degner & Lorenz, IEEE TIA
36(3), 2000, https://doi.org/10.1109/28.845057): k_t = α_c·L_σ, k_fb = 2·k_t, k_i = α_c·k_t,
g_aw = α_c, no feedforward, the j·ω_s term in the integrator instead (c_int = 1), and u_real the
mean of the last two held commands — the structure motulator 0.5.0 uses; kept for the cross-check.

Anti-windup is back-calculation (Åström & Hägglund, "Advanced PID control", ISA 2006, Sec. 3.5)
with tracking time ``1/g_aw = 1/α_c``, driven by the *realized* voltage: for "imc" the limited
command the inverter holds over the current period. Using the held (delayed) command rather than
the current limited one keeps the integrator from integrating over the computation delay: without
it the q-current overshoots ≈ 10 % at α_c·T_s = 0.31; with it ≈ 1.5 %. The voltage is limited to
the circle inscribed in the inverter's hexagon (the linear range of space-vector PWM), scaled by
``modulation_limit``.

Sampling correction (``sampling_correction``, derived in docs/foc.md): the voltage is held
constant in the stationary frame over a period while the frame turns by ω_s·T_s, so the period
mean of the current differs from its sample at t_k by ``j·ω_s·T_s²/(12·L_σ)·u``. Uncorrected,
the current model regulates the samples and the flux settles low by ≈ (ω_s·T_s)²/(12·σ)
(2.4 % at 94 rad/s no load, 250 µs); the controller therefore feeds the corrected current to the
current loop and to the flux model.

Digital delays: the currents are sampled at ``t_k``; the command computed there is applied from
``t_k + T_s`` to ``t_k + 2·T_s`` (one-sample computation delay, zero-order hold). Its angle is
advanced by ``k_comp·T_s·ω_s`` with ``k_comp = 1.5`` (the mid-point of the period it is applied
in; Bae & Sul, IEEE TIA 39(3) 2003, https://doi.org/10.1109/TIA.2003.810660).

Field weakening (``supply.field_weakening``, default on; docs/foc.md, "Field weakening in the controller"). The
law is the voltage-limited maximum torque of ``electric.field_weakening`` (Kim & Sul, IEEE TIE 44(4) 1997, with
Rs and the slip), for the *sampled* steady state: the held voltage's fundamental in the turning frame is the
command times sinc(ω_s·T_s/2), and ``fw_voltage_margin`` of the circle is kept free
(:func:`sampled_max_torque_point`). :func:`foc_constants` tabulates the maximum torque and its flux against ln ω
(:func:`envelope_table`, the array ``FocConstants.env``); per sample :func:`weakened_references` limits the
torque to the table's |T_cap| (:func:`envelope_branch`), takes the largest flux at which that torque fits the
voltage and the current limit (:func:`flux_reference`: ψ_r_ref wherever it fits, so below base speed the
controller is the one without field weakening, bit for bit), drives the flux there at ``alpha_psi``
(:func:`flux_current`) and, while the flux still lags, limits the torque to what the present flux allows
(:func:`torque_at_flux`). :func:`torque_capability` gives traction control the same limits. Overmodulation is not
in: the voltage stays within the linear-SVPWM circle.

One sample, :func:`foc_step`, in signal order: the currents into the flux frame, their period mean and
ω_s (:func:`period_mean_currents`), the references (:func:`current_references`, with field weakening
:func:`weakened_references`), the PI with its
feedforward (:func:`controller_voltage`), the inverter's voltage limit, the realized voltage
(:func:`realized_voltage`), the integrators (:func:`integrate`), the command for the next period
(:func:`hold_next_command`) and the flux model (:func:`advance_flux_model`).

Array layouts (all float64): the controller state ``FOC_STATE_NAMES`` and its outputs ``FOC_OUT_NAMES``,
each with named index constants. Constant parameters are the NamedTuple :class:`FocConstants` (floats and the
envelope table's array), which numba accepts as it is.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from .bisection import bisection
from .inverter import limit_voltage, limit_voltage_flagged
from .machine import machine_constants
from .sampled import SampledController, check_layout
from .supply import SupplyFOC, check_positive


# ================================================================================================
# Constants for the hot path
# ================================================================================================
class FocConstants(NamedTuple):
    """Constant parameters of :func:`foc_step` (floats, and the envelope table as an array; numba accepts this
    NamedTuple).

    The current controller is ``u = k_t·i_ref − k_fb·i + x + c_ff·u_ff`` with
    ``dx/dt = k_i·e + g_aw·(u_real − u) + c_int·j·ω_s·(k_t·e + u_real − u)``, e = i_ref − i.
    """

    T_s: float        # sample time [s]
    p: float          # pole pairs
    M: float          # main inductance 3/2·Lm [H]
    k_r: float        # M/Lrr
    alpha_r: float    # Rr/Lrr = 1/τ_r [1/s]
    L_sigma: float    # transient inductance σ·Lss [H]
    R_sigma: float    # Rs + k_r²·Rr [Ω]
    psi_ref: float    # rotor-flux reference [Vs]
    i_d_ref: float    # ψ_r_ref/M, limited to i_max [A]
    i_max: float      # current limit [A]
    u_max: float      # voltage limit [V]
    k_t: float        # reference gain [Ω]
    k_fb: float       # feedback gain [Ω]
    k_i: float        # integral gain [Ω/s]
    g_aw: float       # back-calculation gain 1/T_t [1/s]
    c_int: float      # 1: complex-vector integrator (j·ω_s term), 0: none
    c_ff: float       # 1: cross-term and back-EMF feedforward, 0: none
    c_real_avg: float  # realized voltage: 0 the held command, 1 the mean of the last two
    c_samp: float     # sampling correction T_s²/(12·L_σ) [s²/H], 0 = off
    k_comp: float     # angle delay compensation factor
    psi_min: float    # below this flux estimate no torque current is commanded [Vs]
    # field weakening (``envelope_table``; all zero with it off)
    fw: float         # 1: the flux reference falls above base speed, 0: psi_ref at every speed
    Rs: float         # stator resistance [Ω] (the steady-state voltage)
    Lss: float        # stator inductance L_σ + k_r·M [H]
    u_fw: float       # the steady command's bound (1 − fw_voltage_margin)·u_max [V]
    k_psi: float      # flux-loop gain alpha_psi·τ_r (1: i_d_ref = ψ_ref/M)
    w_base: float     # the lower of the two branches' base speeds [rad/s]: below it no field weakening
    env: np.ndarray   # the envelope table (:func:`envelope_table`, layout ENV_*): an array, not a tuple, so that
    # passing the constants to each step stays cheap (a tuple is passed by value, field by field)



#: nodes of the envelope table per segment (constant-power, breakdown) and branch (motoring, braking)
ENV_SEGMENT = 32
ENV_NODES = 2 * ENV_SEGMENT
#: the table's layout (``FocConstants.env``): per branch (0 motoring, 1 braking) its base speed ω_b at
#: ENV_W0 + branch, its knots (ln ω_b, ln ω_v, the two segments' log steps) from ENV_KNOTS + 4·branch, ln|T_cap| at
#: its ENV_NODES nodes from ENV_LNT + ENV_NODES·branch, ln ψ_r from ENV_LNPSI + ENV_NODES·branch
ENV_W0 = 0
ENV_KNOTS = 2
ENV_LNT = 10
ENV_LNPSI = ENV_LNT + 2 * ENV_NODES
ENV_SIZE = ENV_LNPSI + 2 * ENV_NODES
#: the table's last node, in multiples of the base speed (log-log extrapolation beyond)
ENV_TOP = 16.0
#: the table's highest speed, as p·ω·T_s (the frame's turn over one sample period, rad)
ENV_SAMPLING_LIMIT = 2.0


def sampled_voltage_factor(omega_s, T_s):
    """sinc(ω_s·T_s/2): the fundamental of a voltage held constant in the stationary frame over T_s, relative
    to the held command, in a frame turning at ω_s (the command's angle centred on its period)."""
    x = 0.5 * T_s * abs(omega_s)
    if x < 1e-4:
        return 1.0 - x * x / 6.0
    return math.sin(x) / x


def sampled_max_torque_point(motor, supply: SupplyFOC, omega_motor, sign=1.0):
    """The maximum-torque point (``electric.field_weakening.max_torque_point``) of the *sampled* steady state at
    ``omega_motor`` [rad/s]: the command within u_fw = (1 − fw_voltage_margin)·u_max, so the machine's fundamental
    within u_fw·sinc(ω_s·T_s/2) (:func:`sampled_voltage_factor`)."""
    return _sampled_point(motor, _limits(supply), float(omega_motor), float(sign))


def _limits(supply):
    """What the envelope table depends on besides the motor: (u_fw, i_max, psi_max, T_s)."""
    return ((1.0 - supply.fw_voltage_margin) * supply.u_max, float(supply.i_max), float(supply.psi_r_ref),
            float(supply.T_s))


def _sampled_point(motor, limits, omega_motor, sign):
    """:func:`sampled_max_torque_point` of ``limits`` (:func:`_limits`): three fixed-point passes on ω_s (the
    factor's sensitivity to ω_s is (ω_s·T_s)²/12, so each pass gains that factor)."""
    from .field_weakening import max_torque_point
    u_fw, i_max, psi_max, T_s = limits
    u = u_fw
    for _ in range(3):
        pt = max_torque_point(motor, u, i_max, psi_max, omega_motor, sign)
        u = u_fw * sampled_voltage_factor(pt.omega_s, T_s)
    return pt


def _region_edge(point, lo, hi, inside):
    """The speed between ``lo`` and ``hi`` [rad/s] where ``inside(point(ω).region)`` stops holding (bisection
    to 1e-10 relative); ``hi`` if it holds there."""
    if inside(point(hi).region):
        return hi
    return bisection(lambda w: -1.0 if inside(point(w).region) else 1.0, lo, hi, "the envelope's region edge",
                     f_lo=-1.0, f_hi=1.0, rel_tol=1e-10, max_halvings=None, keep_lo=True)


@lru_cache(maxsize=64)
def _envelope_branch(motor, limits, sign):
    """(ω_b, knots, ln|T|, ln ψ) of one branch: ω_b the end of the current-limited region, ω_v that of the
    constant-power one; ENV_SEGMENT log-spaced nodes on [ω_b, ω_v] and as many on [ω_v, ω_top]."""
    point = lambda w: _sampled_point(motor, limits, w, sign)  # noqa: E731
    p, M, Lss, *_ = machine_constants(motor)
    w_guess = limits[0] * M / (p * Lss * limits[2])  # the no-load base speed, Rs and slip left out
    # the table ends where a period turns the frame by 2 rad (p·ω·T_s = 2, ≈ 3 samples per electrical period)
    w_cap = min(1e3 * w_guess, ENV_SAMPLING_LIMIT / (p * limits[3]))
    w_b = _region_edge(point, min(1e-3 * w_guess, 0.5 * w_cap), w_cap, lambda r: r == "current")
    w_v = _region_edge(point, w_b, w_cap, lambda r: r != "voltage")
    w_top = min(max(ENV_TOP * w_b, 4.0 * w_v), w_cap)
    if w_top <= w_v:  # the breakdown region begins beyond the sampled law's range: a token last segment
        w_top = w_v * 1.01
    ln_b, ln_v, ln_top = math.log(w_b), math.log(w_v), math.log(w_top)
    d_a = (ln_v - ln_b) / (ENV_SEGMENT - 1)
    d_b = (ln_top - ln_v) / (ENV_SEGMENT - 1)
    lnT, lnpsi = [], []
    for x in [ln_b + k * d_a for k in range(ENV_SEGMENT)] + [ln_v + k * d_b for k in range(ENV_SEGMENT)]:
        pt = point(math.exp(x))
        lnT.append(math.log(abs(pt.T)))
        lnpsi.append(math.log(pt.psi_r))
    return w_b, (ln_b, ln_v, d_a, d_b), lnT, lnpsi


def envelope_table(supply: SupplyFOC, motor):
    """The field-weakening law for the hot path, built from the maximum-torque points of the sampled steady state
    (:func:`sampled_max_torque_point`): a float64 array of layout ENV_* (the :class:`FocConstants` field ``env``).
    Between nodes ln|T_cap| and ln ψ_r are linear in ln ω: exact for the power laws T ∝ 1/ω and 1/ω² of the
    constant-power and breakdown regions, and the regions' edges are nodes. All zeros with ``field_weakening``
    off."""
    env = np.zeros(ENV_SIZE)
    if not supply.field_weakening:
        return env
    limits = _limits(supply)
    for branch, sign in ((0, 1.0), (1, -1.0)):
        w_b, knots, lnT, lnpsi = _envelope_branch(motor, limits, sign)
        env[ENV_W0 + branch] = w_b
        env[ENV_KNOTS + 4 * branch:ENV_KNOTS + 4 * branch + 4] = knots
        env[ENV_LNT + ENV_NODES * branch:ENV_LNT + ENV_NODES * (branch + 1)] = lnT
        env[ENV_LNPSI + ENV_NODES * branch:ENV_LNPSI + ENV_NODES * (branch + 1)] = lnpsi
    return env


def foc_constants(supply: SupplyFOC, motor) -> FocConstants:
    """Pack the controller's constants from the supply parameters and the motor's attributes."""
    p, M, Lss, _Lrr, L_sigma, R_sigma, k_r, alpha_r = machine_constants(motor)
    a = supply.alpha_c
    if supply.current_controller == "imc":
        # Harnefors & Nee 1998: active resistance R_a = α_c·L_σ − R_σ, k_p = α_c·L_σ, k_i = α_c²·L_σ
        R_a = max(a * L_sigma - R_sigma, 0.0)
        k_t = a * L_sigma
        k_fb = k_t + R_a
        k_i = a * (R_sigma + R_a)
        g_aw = k_i / k_t
        c_int, c_ff, c_real_avg = 0.0, 1.0, 0.0
    else:
        # "complex_2dof": Briz, Degner & Lorenz 2000 complex-vector PI in 2DOF form
        k_t = a * L_sigma
        k_fb = 2.0 * k_t
        k_i = a * k_t
        g_aw = a
        c_int, c_ff, c_real_avg = 1.0, 0.0, 1.0
    return FocConstants(
        T_s=supply.T_s, p=p, M=M, k_r=k_r, alpha_r=alpha_r, L_sigma=L_sigma, R_sigma=R_sigma,
        psi_ref=supply.psi_r_ref, i_d_ref=min(supply.psi_r_ref / M, supply.i_max), i_max=supply.i_max,
        u_max=supply.u_max, k_t=k_t, k_fb=k_fb, k_i=k_i, g_aw=g_aw, c_int=c_int, c_ff=c_ff,
        c_real_avg=c_real_avg,
        c_samp=supply.T_s ** 2 / (12.0 * L_sigma) if supply.sampling_correction else 0.0,
        k_comp=supply.k_comp, psi_min=1e-3 * supply.psi_r_ref, **_fw_constants(supply, motor, Lss, alpha_r))


def _fw_constants(supply, motor, Lss, alpha_r):
    """The field-weakening fields of :class:`FocConstants`."""
    env = envelope_table(supply, motor)
    on = bool(supply.field_weakening)
    return dict(fw=1.0 if on else 0.0, Rs=float(motor.Rs), Lss=Lss,
                u_fw=(1.0 - supply.fw_voltage_margin) * supply.u_max if on else 0.0,
                k_psi=supply.alpha_psi / alpha_r if on else 1.0,
                w_base=min(env[ENV_W0], env[ENV_W0 + 1]), env=env)


# ================================================================================================
# Array layouts
# ================================================================================================
#: FOC controller state (float64 array, updated in place by :func:`foc_step`).
#: ``u_*_next``: the command held over the coming period (αβ, and dq in the frame it was computed
#: for); ``u_*_prev``: the one held over the period that just ended.
FOC_STATE_NAMES = ("psi_hat", "theta_s", "x_d", "x_q", "u_alpha_next", "u_beta_next", "u_d_next",
                   "u_q_next", "u_alpha_prev", "u_beta_prev")
(FS_PSI, FS_THETA, FS_XD, FS_XQ, FS_UA_NEXT, FS_UB_NEXT, FS_UD_NEXT, FS_UQ_NEXT,
 FS_UA_PREV, FS_UB_PREV) = range(len(FOC_STATE_NAMES))
N_FOC_STATE = len(FOC_STATE_NAMES)

#: FOC outputs (float64 array written by :func:`foc_step`).
FOC_OUT_NAMES = ("u_alpha", "u_beta", "T_ref", "i_d", "i_q", "i_d_ref", "i_q_ref",
                 "u_d", "u_q", "saturated", "omega_s", "psi_hat")
(FO_UA, FO_UB, FO_TREF, FO_ID, FO_IQ, FO_ID_REF, FO_IQ_REF,
 FO_UD, FO_UQ, FO_SAT, FO_WS, FO_PSI) = range(len(FOC_OUT_NAMES))
N_FOC_OUT = len(FOC_OUT_NAMES)


# ================================================================================================
# Hot path: plain scalar code (numba-compilable, ``electric.jitable``; also callable from Python)
# ================================================================================================
def to_frame(c, s, x_alpha, x_beta):
    """(x_d, x_q) of the αβ vector in the frame at angle θ, c = cos θ, s = sin θ."""
    return c * x_alpha + s * x_beta, -s * x_alpha + c * x_beta


def from_frame(c, s, x_d, x_q):
    """(x_α, x_β) of the vector given in the frame at angle θ, c = cos θ, s = sin θ."""
    return c * x_d - s * x_q, s * x_d + c * x_q


def stator_frequency(cp, psi, omega_m, i_q):
    """ω_s = p·ω + ω_slip [rad/s], the slip frequency Rr·M·i_q/(Lrr·ψ̂_r) from the current model (indirect
    orientation); p·ω alone while the flux estimate is below ``psi_min``."""
    if psi > cp.psi_min:
        return omega_m + cp.alpha_r * cp.M * i_q / psi
    return omega_m


def period_mean_currents(state, cp, psi, omega_m, i_d, i_q):
    """(i_d, i_q, ω_s) with the sampling correction: the period-mean current differs from the sample by
    j·ω_s·T_s²/(12·L_σ)·u, u the command held over the period (see docs/foc.md); ω_s from the corrected
    i_q. Without the correction (``c_samp = 0``) the sampled currents as they are."""
    omega_s = stator_frequency(cp, psi, omega_m, i_q)
    if cp.c_samp > 0.0:
        w_c = cp.c_samp * omega_s
        i_d = i_d - w_c * state[FS_UQ_NEXT]
        i_q = i_q + w_c * state[FS_UD_NEXT]
        omega_s = stator_frequency(cp, psi, omega_m, i_q)
    return i_d, i_q, omega_s


def current_references(cp, psi, T_ref, i_d_ref):
    """(i_d_ref, i_q_ref) [A]: the flux current ``i_d_ref`` (ψ_r_ref/M, or :func:`flux_current` in field
    weakening), then the torque current for ``T_ref`` [Nm] within |i| ≤ i_max (priority to i_d); no torque
    current before the flux has built up."""
    i_q_max = math.sqrt(max(cp.i_max * cp.i_max - i_d_ref * i_d_ref, 0.0))
    if psi > cp.psi_min:
        i_q_ref = T_ref / (cp.p * cp.k_r * psi)
    else:
        i_q_ref = 0.0
    if i_q_ref > i_q_max:
        i_q_ref = i_q_max
    elif i_q_ref < -i_q_max:
        i_q_ref = -i_q_max
    return i_d_ref, i_q_ref


def feedforward(cp, psi, omega_m, omega_s, i_d, i_q):
    """(u_ff_d, u_ff_q) [V]: the cross terms j·ω_s·L_σ·i and the back-EMF −(Rr/Lrr − j·p·ω)·k_r·ψ̂_r."""
    return (-omega_s * cp.L_sigma * i_q - cp.alpha_r * cp.k_r * psi,
            omega_s * cp.L_sigma * i_d + omega_m * cp.k_r * psi)


def controller_voltage(state, cp, psi, omega_m, omega_s, i_d, i_q, i_d_ref, i_q_ref):
    """The PI's command (u_d, u_q) [V] before the limit: u = k_t·i_ref − k_fb·i + x + c_ff·u_ff."""
    u_d = cp.k_t * i_d_ref - cp.k_fb * i_d + state[FS_XD]
    u_q = cp.k_t * i_q_ref - cp.k_fb * i_q + state[FS_XQ]
    if cp.c_ff > 0.0:
        ff_d, ff_q = feedforward(cp, psi, omega_m, omega_s, i_d, i_q)
        u_d += ff_d
        u_q += ff_q
    return u_d, u_q


def realized_voltage(state, cp, c, s):
    """The voltage realized over this period, in the flux frame (c = cos θ, s = sin θ): the limited command
    the inverter holds (``c_real_avg = 0``), or the mean of the last two held commands (``c_real_avg = 1``)."""
    if cp.c_real_avg > 0.0:
        ra = 0.5 * (state[FS_UA_NEXT] + state[FS_UA_PREV])
        rb = 0.5 * (state[FS_UB_NEXT] + state[FS_UB_PREV])
        return to_frame(c, s, ra, rb)
    return state[FS_UD_NEXT], state[FS_UQ_NEXT]


def integrate(state, cp, omega_s, e_d, e_q, a_d, a_q):
    """Advance the PI integrators over T_s: x += T_s·[k_i·e + g_aw·a + c_int·j·ω_s·(k_t·e + a)], e the current
    error, a = u_real − u the back-calculation anti-windup term (neither the DC-link limit nor the computation
    delay winds the integrators up); c_int adds the complex-vector term j·ω_s."""
    T_s = cp.T_s
    w_i = cp.c_int * omega_s
    state[FS_XD] += T_s * (cp.k_i * e_d + cp.g_aw * a_d - w_i * (cp.k_t * e_q + a_q))
    state[FS_XQ] += T_s * (cp.k_i * e_q + cp.g_aw * a_q + w_i * (cp.k_t * e_d + a_d))


def hold_next_command(state, cp, theta, omega_s, u_d, u_q):
    """Keep the limited command (u_d, u_q) for the next period, rotated to αβ at the angle advanced by
    k_comp·T_s·ω_s (the middle of the period it is applied in); the command held now becomes the previous."""
    th_u = theta + cp.k_comp * cp.T_s * omega_s
    u_alpha, u_beta = from_frame(math.cos(th_u), math.sin(th_u), u_d, u_q)
    state[FS_UA_PREV] = state[FS_UA_NEXT]
    state[FS_UB_PREV] = state[FS_UB_NEXT]
    state[FS_UA_NEXT] = u_alpha
    state[FS_UB_NEXT] = u_beta
    state[FS_UD_NEXT] = u_d
    state[FS_UQ_NEXT] = u_q


def advance_flux_model(state, cp, psi, theta, omega_s, i_d):
    """The current-model flux estimate τ_r·dψ̂_r/dt + ψ̂_r = M·i_d and the flux angle dθ_s/dt = ω_s, forward
    Euler over T_s ≪ τ_r; θ_s kept in (−π, π]."""
    state[FS_PSI] = psi + cp.T_s * cp.alpha_r * (cp.M * i_d - psi)
    theta = theta + cp.T_s * omega_s
    if theta > math.pi:
        theta -= 2.0 * math.pi
    elif theta < -math.pi:
        theta += 2.0 * math.pi
    state[FS_THETA] = theta


def envelope_branch(cp, w_abs, branch):
    """(|T_cap|, ψ_r) [Nm, Vs] of the maximum-torque point at speed ``w_abs`` = |ω| [rad/s], ``branch`` 0 motoring
    (T·ω > 0), 1 braking: above base speed the table of :func:`envelope_table`, ln|T| and ln ψ interpolated
    linearly in ln ω (extrapolated beyond the last node); below it (inf, ψ_r_ref): the current limit of
    :func:`current_references` acts there as without field weakening."""
    env = cp.env
    if w_abs <= env[ENV_W0 + branch]:
        return math.inf, cp.psi_ref
    o = ENV_KNOTS + 4 * branch
    x = math.log(w_abs)
    ln_v = env[o + 1]
    if x < ln_v:
        u = (x - env[o]) / env[o + 2]
        j = 0
    else:
        u = (x - ln_v) / env[o + 3]
        j = ENV_SEGMENT
    i = int(u)
    if i > ENV_SEGMENT - 2:
        i = ENV_SEGMENT - 2
    f = u - i
    k = ENV_LNT + branch * ENV_NODES + j + i
    lnT = env[k] + f * (env[k + 1] - env[k])
    k += 2 * ENV_NODES
    lnpsi = env[k] + f * (env[k + 1] - env[k])
    return math.exp(lnT), math.exp(lnpsi)


def torque_capability(cp, omega_motor):
    """(T_pos, T_neg) [Nm]: the most positive and the most negative torque (magnitudes) the machine gives in the
    sampled steady state at ``omega_motor`` [rad/s] (:func:`envelope_branch`); infinite without field
    weakening and below base speed (the current limit of :func:`current_references` then acts alone, as
    without field weakening)."""
    w_abs = abs(omega_motor)
    if cp.fw == 0.0 or w_abs <= cp.w_base:
        return math.inf, math.inf
    T_mot, _psi = envelope_branch(cp, w_abs, 0)
    T_brk, _psi = envelope_branch(cp, w_abs, 1)
    if omega_motor >= 0.0:
        return T_mot, T_brk
    return T_brk, T_mot


def steady_voltage_excess(cp, psi, omega_m, c):
    """(g, ∂g/∂ψ, ∂g/∂c) with g = |u|² − (u_fw·sinc(ω_s·T_s/2))², u the steady-state stator voltage at rotor flux
    ψ [Vs] and torque p·k_r·c [Nm] (i_d = ψ/M, i_q = c/ψ, ω_s = p·ω + α_r·i_q/i_d; u = Rs·i + j·ω_s·ψ_s in flux
    coordinates, ``electric.field_weakening``); ``omega_m`` = p·ω. The sinc factor's own slope is left out of
    the derivatives (it is (ω_s·T_s)²/12 of the rest)."""
    i_d = psi / cp.M
    i_q = c / psi
    a = cp.alpha_r * cp.M / (psi * psi)  # ∂ω_s/∂c
    omega_s = omega_m + a * c
    u_d = cp.Rs * i_d - omega_s * cp.L_sigma * i_q
    u_q = cp.Rs * i_q + omega_s * cp.Lss * i_d
    dws = -2.0 * a * c / psi
    du_d = cp.Rs / cp.M - cp.L_sigma * (dws * i_q - omega_s * i_q / psi)
    du_q = -cp.Rs * i_q / psi + cp.Lss * (dws * i_d + omega_s / cp.M)
    cu_d = -cp.L_sigma * (a * i_q + omega_s / psi)
    cu_q = cp.Rs / psi + cp.Lss * a * i_d
    u_lim = cp.u_fw * sampled_voltage_factor(omega_s, cp.T_s)
    return (u_d * u_d + u_q * u_q - u_lim * u_lim, 2.0 * (u_d * du_d + u_q * du_q),
            2.0 * (u_d * cu_d + u_q * cu_q))


def torque_at_flux(cp, psi, omega_m, T):
    """``T`` [Nm], or less in magnitude (same sign, down to 0) where its steady state at the flux ``psi`` [Vs] does
    not fit the voltage bound: the largest torque the present flux allows (Newton on the torque current c in
    :func:`steady_voltage_excess`). While the flux lags a falling reference (a torque step, a run-up) the torque
    waits for it instead of saturating the current loop, which would lose the d axis."""
    c = T / (cp.p * cp.k_r)
    g, _dpsi, dc = steady_voltage_excess(cp, psi, omega_m, c)
    if g <= 0.0:
        return T
    g0, _dpsi, _dc = steady_voltage_excess(cp, psi, omega_m, 0.0)
    if g0 >= 0.0:
        return 0.0
    for _ in range(40):
        if not dc * c > 0.0:  # the excess does not grow with |c| here: go to no torque
            return 0.0
        step = g / dc
        c -= step
        if c * T <= 0.0:
            return 0.0
        if abs(step) < 1e-12 * abs(c):
            break
        g, _dpsi, dc = steady_voltage_excess(cp, psi, omega_m, c)
    return cp.p * cp.k_r * c


def flux_reference(cp, omega_m, T, psi_floor):
    """The rotor-flux reference [Vs] for torque ``T`` [Nm] at p·ω = ``omega_m``: ψ_r_ref wherever its steady
    state fits the voltage bound (below base speed: the controller without field weakening); above, the largest
    flux at which ``T`` fits both the voltage (Newton on :func:`steady_voltage_excess` from ψ_r_ref down) and the
    current limit (|i|² = ψ²/M² + c²/ψ² ≤ i_max², in closed form), never below ``psi_floor``, the
    maximum-torque point's flux (where ``T`` = T_cap both meet)."""
    c = T / (cp.p * cp.k_r)
    psi = cp.psi_ref
    g, dg, _dc = steady_voltage_excess(cp, psi, omega_m, c)
    if g <= 0.0:
        return psi
    for _ in range(40):
        if not dg > 0.0:  # left of the voltage's minimum: no larger flux fits
            return psi_floor
        step = g / dg
        psi -= step
        if psi <= psi_floor:
            return psi_floor
        if abs(step) < 1e-12 * psi:
            break
        g, dg, _dc = steady_voltage_excess(cp, psi, omega_m, c)
    i2 = cp.i_max * cp.i_max
    disc = i2 * i2 - 4.0 * c * c / (cp.M * cp.M)
    if disc > 0.0:
        psi_i = cp.M * math.sqrt(0.5 * (i2 + math.sqrt(disc)))
        if psi_i < psi:
            psi = psi_i
    if psi < psi_floor:
        return psi_floor
    return psi


def flux_current(cp, psi, psi_ref):
    """i_d_ref [A] in field weakening: the current that moves the flux estimate ψ̂ toward ``psi_ref`` at the
    rate alpha_psi (τ_r·dψ/dt = M·i_d − ψ, so M·i_d = ψ̂ + alpha_psi·τ_r·(ψ_ref − ψ̂)), within [0, i_max]; ψ_ref/M
    while there is no flux yet."""
    if psi > cp.psi_min:
        i_d = (psi + cp.k_psi * (psi_ref - psi)) / cp.M
    else:
        i_d = psi_ref / cp.M
    if i_d < 0.0:
        return 0.0
    if i_d > cp.i_max:
        return cp.i_max
    return i_d


def weakened_references(cp, psi, omega_motor, T_ref):
    """(i_d_ref, i_q_ref) with field weakening: below base speed those of :func:`current_references` as without
    it; above, the torque ``T_ref`` limited to the envelope (:func:`envelope_branch`), the flux reference for it
    (:func:`flux_reference`), the torque the present flux allows while it lags (:func:`torque_at_flux`), and the
    currents from i_d_ref = ψ_r_ref/M where the flux need not fall, else from :func:`flux_current`."""
    w_abs = abs(omega_motor)
    if w_abs <= cp.w_base:
        return current_references(cp, psi, T_ref, cp.i_d_ref)
    branch = 0 if (T_ref >= 0.0) == (omega_motor >= 0.0) else 1  # motoring: T·ω >= 0
    T_cap, psi_floor = envelope_branch(cp, w_abs, branch)
    T = T_ref
    if T > T_cap:
        T = T_cap
    elif T < -T_cap:
        T = -T_cap
    omega_m = cp.p * omega_motor
    psi_ref = flux_reference(cp, omega_m, T, psi_floor)
    if psi_ref < cp.psi_ref:
        if psi > psi_ref:  # the flux lags its falling reference: the torque it allows now
            T = torque_at_flux(cp, psi, omega_m, T)
        return current_references(cp, psi, T, flux_current(cp, psi, psi_ref))
    return current_references(cp, psi, T, cp.i_d_ref)


def foc_step(state, cp, i_s_alpha, i_s_beta, omega_motor, T_ref_in, out):
    """One sample of the rotor-flux-oriented current controller, at the sample instant ``t_k``.

    ``state`` (float64, :data:`FOC_STATE_NAMES`) is updated in place; ``cp`` is a
    :class:`FocConstants`; ``i_s_alpha, i_s_beta`` [A] are the stator currents sampled at ``t_k``
    (power-invariant), ``omega_motor`` [rad/s] the rotor's mechanical speed, ``T_ref_in`` [Nm] the
    torque reference. Writes into ``out`` (:data:`FOC_OUT_NAMES`):

    - ``out[FO_UA], out[FO_UB]``: the stator voltage to hold over ``[t_k, t_k + T_s)`` — the command
      computed at the previous sample (one-sample computation delay, zero-order hold);
    - ``out[FO_TREF]``: the torque reference after the current limit, p·k_r·ψ̂_r·i_q_ref;
    - the rest: flux-frame currents (after the sampling correction), references, the new
      (limited) command in dq, a saturation flag, ω_s and the flux estimate.

    Nothing is allocated.
    """
    psi = state[FS_PSI]
    theta = state[FS_THETA]
    # the voltage applied during this period was computed one sample ago
    out[FO_UA] = state[FS_UA_NEXT]
    out[FO_UB] = state[FS_UB_NEXT]

    c = math.cos(theta)
    s = math.sin(theta)
    i_d, i_q = to_frame(c, s, i_s_alpha, i_s_beta)
    omega_m = cp.p * omega_motor                       # electrical rotor speed p·φ̇₁
    i_d, i_q, omega_s = period_mean_currents(state, cp, psi, omega_m, i_d, i_q)
    if cp.fw > 0.0:
        i_d_ref, i_q_ref = weakened_references(cp, psi, omega_motor, T_ref_in)
    else:
        i_d_ref, i_q_ref = current_references(cp, psi, T_ref_in, cp.i_d_ref)

    u_d, u_q = controller_voltage(state, cp, psi, omega_m, omega_s, i_d, i_q, i_d_ref, i_q_ref)
    u_d_lim, u_q_lim, sat = limit_voltage_flagged(u_d, u_q, cp.u_max)   # DC-link circle (linear SVPWM)
    ur_d, ur_q = realized_voltage(state, cp, c, s)
    integrate(state, cp, omega_s, i_d_ref - i_d, i_q_ref - i_q, ur_d - u_d, ur_q - u_q)
    hold_next_command(state, cp, theta, omega_s, u_d_lim, u_q_lim)
    advance_flux_model(state, cp, psi, theta, omega_s, i_d)

    out[FO_TREF] = cp.p * cp.k_r * psi * i_q_ref
    out[FO_ID] = i_d
    out[FO_IQ] = i_q
    out[FO_ID_REF] = i_d_ref
    out[FO_IQ_REF] = i_q_ref
    out[FO_UD] = u_d_lim
    out[FO_UQ] = u_q_lim
    out[FO_SAT] = sat
    out[FO_WS] = omega_s
    out[FO_PSI] = psi


#: the steps :func:`foc_step` calls (``electric.jitable`` makes them callable from numba-compiled code)
HOT_PATH = (to_frame, from_frame, stator_frequency, period_mean_currents, current_references, feedforward,
            controller_voltage, realized_voltage, integrate, hold_next_command, advance_flux_model,
            sampled_voltage_factor, envelope_branch, torque_capability, steady_voltage_excess, torque_at_flux,
            flux_reference,
            flux_current, weakened_references)


def foc_magnetized_state(state, cp, omega_motor, torque=0.0):
    """Fill ``state`` with the controller's steady state at torque ``torque`` [Nm] (0: no load), rotor
    speed ``omega_motor`` [rad/s], rotor flux at its reference along the α axis at t = 0.

    The matching motor currents are ``foc_steady_currents(cp, torque)``: i_s = (i_d, i_q) with
    i_d = ψ_r/M, i_q = T/(p·k_r·ψ_r), and i_r = (0, −M·i_q/Lrr), so that ψ_r = M·i_s + Lrr·i_r lies on
    α. In steady state e = 0 and u = R_σ·i + j·ω_s·L_σ·i − (α_r − j·p·ω)·k_r·ψ_r, so the integrator holds
    u − k_t·i_ref + k_fb·i − c_ff·u_ff; the held commands are the steady-state voltage at the angles they
    are applied at.
    """
    i_d, i_q, _i_r_d, _i_r_q = foc_steady_currents(cp, torque, omega_motor)
    psi = cp.M * i_d
    omega_m = cp.p * omega_motor
    omega_s = omega_m + cp.alpha_r * cp.M * i_q / psi
    ff_d, ff_q = feedforward(cp, psi, omega_m, omega_s, i_d, i_q)
    u_d, u_q = limit_voltage(cp.R_sigma * i_d + ff_d, cp.R_sigma * i_q + ff_q, cp.u_max)
    state[FS_PSI] = psi
    state[FS_THETA] = 0.0
    state[FS_XD] = u_d - (cp.k_t - cp.k_fb) * i_d - cp.c_ff * ff_d
    state[FS_XQ] = u_q - (cp.k_t - cp.k_fb) * i_q - cp.c_ff * ff_q
    # held over [0, T_s): computed at −T_s, angle −T_s·ω_s + k_comp·T_s·ω_s; the one before at −2·T_s
    th = (cp.k_comp - 1.0) * cp.T_s * omega_s
    state[FS_UA_NEXT], state[FS_UB_NEXT] = from_frame(math.cos(th), math.sin(th), u_d, u_q)
    th -= cp.T_s * omega_s
    state[FS_UA_PREV], state[FS_UB_PREV] = from_frame(math.cos(th), math.sin(th), u_d, u_q)
    state[FS_UD_NEXT] = u_d
    state[FS_UQ_NEXT] = u_q


def steady_flux_current(cp, omega_motor, torque):
    """(i_d, T) of the controller's steady state at rotor speed ``omega_motor`` [rad/s] and torque demand
    ``torque`` [Nm]: ψ_r_ref/M and the demand without field weakening or where the flux need not fall; with
    field weakening, the demand limited to the envelope and the current of its flux reference
    (:func:`flux_reference`, :func:`envelope_branch`)."""
    if cp.fw == 0.0:
        return cp.i_d_ref, torque
    T_pos, T_neg = torque_capability(cp, omega_motor)
    T = min(max(torque, -T_neg), T_pos)
    forward = omega_motor >= 0.0
    _T, psi_floor = envelope_branch(cp, abs(omega_motor), 0 if (T >= 0.0) == forward else 1)
    psi = flux_reference(cp, cp.p * omega_motor, T, psi_floor)
    return (cp.i_d_ref if psi >= cp.psi_ref else psi / cp.M), T


def foc_steady_currents(cp, torque=0.0, omega_motor=0.0):
    """(i_s_alpha, i_s_beta, i_r_d, i_r_q) [A] of the rotor-flux-oriented steady state at ``torque`` [Nm] and
    rotor speed ``omega_motor`` [rad/s] with the flux at its reference along α (t = 0): i_d = ψ_r/M,
    i_q = T/(p·k_r·ψ_r), i_r = (0, −M·i_q/Lrr); with field weakening the torque limited to the envelope and
    ψ_r its flux reference (:func:`steady_flux_current`)."""
    i_d, torque = steady_flux_current(cp, omega_motor, torque)
    psi = cp.M * i_d
    i_q = torque / (cp.p * cp.k_r * psi)
    return i_d, i_q, 0.0, -cp.k_r * i_q


# ================================================================================================
# Checks before a run
# ================================================================================================
def steady_state_voltage(supply: SupplyFOC, motor, omega_motor, torque=0.0):
    """Closed-form steady-state stator voltage magnitude [V] under rotor-flux orientation at rotor
    speed ``omega_motor`` [rad/s] and torque ``torque`` [Nm] at ψ_r = psi_r_ref:
    u = R_s·i + j·ω_s·ψ_s with ψ_s = L_σ·i + k_r·ψ_r (flux coordinates)."""
    p, M, _Lss, Lrr, L_sigma, _R, k_r, alpha_r = machine_constants(motor)
    psi = supply.psi_r_ref
    i_d = psi / M
    i_q = torque * Lrr / (p * M * psi)
    omega_s = p * omega_motor + alpha_r * M * i_q / psi
    u_d = motor.Rs * i_d - omega_s * L_sigma * i_q
    u_q = motor.Rs * i_q + omega_s * (L_sigma * i_d + k_r * psi)
    return math.hypot(u_d, u_q)


def check_foc(supply: SupplyFOC, motor, h, omega_operating, torque_operating=0.0):
    """Refuse (ValueError) a FOC set-up the run cannot honour; call it when preparing a run.

    - ``T_s`` must be a whole multiple of the integration step ``h``;
    - ``i_max`` must exceed the magnetising current ψ_r_ref/M (power-invariant magnitude);
    - without field weakening, the DC link must reach the flux at ``omega_operating`` [rad/s, mechanical]
      with ``torque_operating`` [Nm]: the steady-state |u| (:func:`steady_state_voltage`) ≤ u_max (with field
      weakening the flux falls instead, and a torque above the envelope is limited, not refused; what the
      machine cannot hold at all is the caller's to refuse, ``models.parameters.validation``);
    - with PWM, a carrier period must hold at least 20 integration steps.

    Returns the number of integration steps per sample, ``T_s/h``.
    """
    check_positive("run", "h", h)
    ratio = supply.T_s / h
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9 * max(ratio, 1.0):
        raise ValueError(f"supply.T_s = {supply.T_s!r} s: must be a whole multiple of the integration "
                         f"step h = {h!r} s (T_s/h = {ratio:.6g}); e.g. T_s = {max(n, 1) * h:.6g} s, or "
                         f"h = {supply.T_s / math.ceil(ratio):.6g} s")
    _p, M, *_ = machine_constants(motor)
    i_mag = supply.psi_r_ref / M
    if supply.i_max <= i_mag:
        raise ValueError(f"supply.i_max = {supply.i_max!r} A: must exceed the magnetising current "
                         f"psi_r_ref/M = {i_mag:.4g} A (power-invariant magnitude, M = 3/2*Lm), or no "
                         f"current is left for torque")
    u_need = steady_state_voltage(supply, motor, omega_operating, torque_operating)
    if u_need > supply.u_max and not supply.field_weakening:
        raise ValueError(
            f"supply.psi_r_ref = {supply.psi_r_ref!r} Vs: at {omega_operating:.4g} rad/s and "
            f"{torque_operating:.4g} Nm the motor needs |u| = {u_need:.5g} V, more than the DC link gives "
            f"(modulation_limit*u_dc/sqrt(2) = {supply.u_max:.5g} V); lower psi_r_ref below "
            f"{supply.psi_r_ref * supply.u_max / u_need:.4g} Vs or raise u_dc above "
            f"{supply.u_dc * u_need / supply.u_max:.5g} V, or switch field weakening on "
            f"(supply.field_weakening = true)")
    if supply.pwm:
        steps = 1.0 / (supply.f_sw * h)
        if steps < 20.0:
            raise ValueError(f"supply.f_sw = {supply.f_sw!r} Hz: a carrier period holds only {steps:.3g} "
                             f"integration steps of h = {h!r} s; at least 20 are needed, so h <= "
                             f"{1.0 / (20.0 * supply.f_sw):.3g} s or f_sw <= {1.0 / (20.0 * h):.4g} Hz")
        half = 0.5 / supply.f_sw
        r = supply.T_s / half
        if abs(r - round(r)) > 1e-9 * max(r, 1.0):
            warnings.warn(f"supply.T_s = {supply.T_s!r} s is not a whole multiple of the half carrier "
                          f"period {half:.4g} s: samples are not synchronous with the carrier and the "
                          f"sampled current carries ripple", stacklevel=2)
    return n


# ================================================================================================
# Python-level wrapper for users' own scripts
# ================================================================================================
@dataclass(frozen=True)
class FocInputs:
    """Inputs of the FOC at a sample instant: the sampled stator currents (power-invariant αβ)
    [A], the rotor's mechanical speed [rad/s] and the torque reference [Nm]."""

    i_s_alpha: float
    i_s_beta: float
    omega_motor: float
    T_ref: float


@dataclass(frozen=True)
class FocOutputs:
    """Outputs of one FOC sample (:data:`FOC_OUT_NAMES`): the voltage to hold over the coming
    period [V], the limited torque reference [Nm], flux-frame currents and references [A], the new
    command in dq [V], the saturation flag, ω_s [rad/s] and the flux estimate [Vs]."""

    u_alpha: float
    u_beta: float
    T_ref: float
    i_d: float
    i_q: float
    i_d_ref: float
    i_q_ref: float
    u_d: float
    u_q: float
    saturated: float
    omega_s: float
    psi_hat: float


@dataclass(frozen=True)
class FocState:
    """The FOC's states (:data:`FOC_STATE_NAMES`): flux estimate [Vs], flux angle [rad], PI
    integrators [V], held commands [V]."""

    psi_hat: float
    theta_s: float
    x_d: float
    x_q: float
    u_alpha_next: float
    u_beta_next: float
    u_d_next: float
    u_q_next: float
    u_alpha_prev: float
    u_beta_prev: float


check_layout(FocOutputs, FOC_OUT_NAMES)
check_layout(FocState, FOC_STATE_NAMES)


class FieldOrientedController(SampledController):
    """Sampled-data rotor-flux-oriented controller for scripts: ``reset()``, then at each sample
    instant ``sample(i_s_alpha, i_s_beta, omega_motor, T_ref)`` → voltage to hold for ``T_s``.

    Built on :func:`foc_step`; ``state`` and ``out`` are the arrays it works on (see
    :data:`FOC_STATE_NAMES`, :data:`FOC_OUT_NAMES`), ``cp`` the :class:`FocConstants`.
    """

    State = FocState
    Outputs = FocOutputs

    def __init__(self, supply: SupplyFOC, motor):
        super().__init__()
        self.supply = supply
        self.cp = foc_constants(supply, motor)

    @property
    def T_s(self):
        return self.cp.T_s

    def reset(self, magnetized=False, omega_motor=0.0):
        """Zero state (no flux), or the magnetised zero-torque steady state at ``omega_motor``."""
        self.state[:] = 0.0
        self.out[:] = 0.0
        if magnetized:
            foc_magnetized_state(self.state, self.cp, omega_motor)

    def sample(self, i_s_alpha, i_s_beta, omega_motor, T_ref):
        """Run one sample; returns (u_alpha, u_beta) [V] to hold until the next sample."""
        foc_step(self.state, self.cp, i_s_alpha, i_s_beta, omega_motor, T_ref, self.out)
        return float(self.out[FO_UA]), float(self.out[FO_UB])

    def step(self, inputs: FocInputs) -> FocOutputs:
        """Run one sample from a :class:`FocInputs`; returns all outputs."""
        self.sample(inputs.i_s_alpha, inputs.i_s_beta, inputs.omega_motor, inputs.T_ref)
        return self.outputs()
