"""The current loop's constants (``electric.current_control``'s docstring gives the controller): the
:class:`FocConstants` its hot path reads, and the field-weakening envelope table among them, built from the
maximum-torque points of the sampled steady state."""
from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from .bisection import bisection
from .machine import machine_constants
from .supply import SupplyFOC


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
