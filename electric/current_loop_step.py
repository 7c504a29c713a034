"""One sample of the current loop, :func:`foc_step`, and its steady state: the state and output arrays'
layouts and the hot path's steps (plain scalar code, numba-compilable; ``electric.current_control``'s
docstring gives the controller)."""
from __future__ import annotations

import math

from .current_loop_constants import (ENV_KNOTS, ENV_LNT, ENV_NODES, ENV_SEGMENT, ENV_W0,
                                     sampled_voltage_factor)
from .inverter import limit_voltage, limit_voltage_flagged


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
