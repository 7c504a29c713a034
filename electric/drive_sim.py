"""Held-speed simulation of motor + inverter + field-oriented control.

The rotor's mechanical speed is prescribed (constant); the four motor currents of Eq. (5) are
integrated with a fixed-step RK4 at step ``h`` (``electric.motor.park_didt``), and the controller
(:func:`electric.current_control.foc_step`) is sampled every ``T_s = n·h`` at the start of a step, its voltage
held over the sample period (zero-order hold; the one-sample computation delay lives in the
controller). With ``supply.pwm`` the switched inverter voltage :func:`electric.inverter.pwm_voltage` is
evaluated at each RK4 stage time instead. The loop is compiled with numba.

This is the simulation the motulator comparison uses (``tests/test_foc.py``), and a tool for
tuning the controller on its own.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .current_control import (FO_TREF, FO_UA, FO_UB, N_FOC_OUT, N_FOC_STATE, check_foc, foc_constants, foc_magnetized_state,
                              foc_steady_currents)
from .jitable import foc_step, motor_didt, motor_torque, pwm_voltage
from .supply import SupplyFOC

_didt = motor_didt  # the linear or the saturated motor, by the type of its constants (electric.jitable)
_torque = motor_torque
_foc_step = njit(cache=False)(foc_step)
_pwm = njit(cache=False)(pwm_voltage)


class HeldSpeedResult(NamedTuple):
    """Time series of :func:`simulate_held_speed`. Step-level arrays have ``N + 1`` entries at
    ``t = 0, h, …, N·h``; ``u_alpha, u_beta`` are the voltages held over the step that starts
    there (the averaged command; with PWM, the switched voltage at the step's start);
    ``samples`` holds the controller outputs at each sample instant, one row per sample, columns
    :data:`electric.current_control.FOC_OUT_NAMES`, taken at ``t_samples``."""

    t: np.ndarray
    i_s_alpha: np.ndarray
    i_s_beta: np.ndarray
    i_r_d: np.ndarray
    i_r_q: np.ndarray
    torque: np.ndarray
    u_alpha: np.ndarray
    u_beta: np.ndarray
    T_ref: np.ndarray
    t_samples: np.ndarray
    samples: np.ndarray


@njit(cache=False)
def _run(y0, fstate, cp, km, omega, h, n_sub, n_steps, ref_t, ref_T, pwm, u_dc, f_sw,
         Y, TQ, U, TR, S):
    y = y0.copy()
    out = np.zeros(S.shape[1])
    ua = 0.0
    ub = 0.0
    T_ref_lim = 0.0
    j = 0
    k_s = 0
    for n in range(n_steps + 1):
        t = n * h
        if n % n_sub == 0 and k_s < S.shape[0]:
            while j + 1 < ref_t.shape[0] and ref_t[j + 1] <= t + 1e-12:
                j += 1
            _foc_step(fstate, cp, y[0], y[1], omega, ref_T[j], out)
            ua = out[FO_UA]
            ub = out[FO_UB]
            T_ref_lim = out[FO_TREF]
            for c in range(out.shape[0]):
                S[k_s, c] = out[c]
            k_s += 1
        for c in range(4):
            Y[n, c] = y[c]
        TQ[n] = _torque(y[0], y[1], y[2], y[3], km)
        TR[n] = T_ref_lim
        if pwm:
            u0a, u0b = _pwm(t, ua, ub, u_dc, f_sw)
            U[n, 0] = u0a
            U[n, 1] = u0b
        else:
            U[n, 0] = ua
            U[n, 1] = ub
        if n == n_steps:
            break
        # RK4 stages; with PWM the switched voltage at each stage time
        if pwm:
            a1, b1 = _pwm(t, ua, ub, u_dc, f_sw)
            a2, b2 = _pwm(t + 0.5 * h, ua, ub, u_dc, f_sw)
            a4, b4 = _pwm(t + h, ua, ub, u_dc, f_sw)
        else:
            a1 = ua
            b1 = ub
            a2 = ua
            b2 = ub
            a4 = ua
            b4 = ub
        k1 = _didt(a1, b1, y[0], y[1], y[2], y[3], omega, km)
        k2 = _didt(a2, b2, y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1],
                   y[2] + 0.5 * h * k1[2], y[3] + 0.5 * h * k1[3], omega, km)
        k3 = _didt(a2, b2, y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1],
                   y[2] + 0.5 * h * k2[2], y[3] + 0.5 * h * k2[3], omega, km)
        k4 = _didt(a4, b4, y[0] + h * k3[0], y[1] + h * k3[1],
                   y[2] + h * k3[2], y[3] + h * k3[3], omega, km)
        for c in range(4):
            y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])


def simulate_held_speed(motor, supply: SupplyFOC, omega, t_end, h=1e-5, torque_steps=((0.0, 0.0),),
                        magnetized=True, currents0=None, constants=None):
    """Simulate motor + inverter + FOC at the prescribed rotor speed ``omega`` [rad/s, mechanical].

    ``torque_steps``: ``((t0, T0), (t1, T1), …)`` a piecewise-constant torque reference [s, Nm]
    read at each sample instant (``t0`` should be 0). ``magnetized``: start from the zero-torque
    steady state (flux at its reference, controller settled; see
    :func:`electric.current_control.foc_magnetized_state`) instead of zero currents. ``currents0`` overrides the
    initial ``(i_s_alpha, i_s_beta, i_r_d, i_r_q)`` [A]. ``constants`` replaces the controller's
    :class:`~electric.current_control.FocConstants` (e.g. ``foc_constants(supply, motor)._replace(g_aw=0.0)``
    to switch anti-windup off in an experiment). The set-up is checked first with
    :func:`electric.current_control.check_foc` at ``omega``. Returns a :class:`HeldSpeedResult`.
    """
    n_sub = check_foc(supply, motor, h, omega)
    n_steps = int(round(t_end / h))
    if n_steps < 1:
        raise ValueError(f"t_end = {t_end!r} s: must be at least one step h = {h!r} s")
    cp = foc_constants(supply, motor) if constants is None else constants
    fstate = np.zeros(N_FOC_STATE)
    y0 = np.zeros(4)
    if magnetized:
        foc_magnetized_state(fstate, cp, omega)
        y0[0] = foc_steady_currents(cp, 0.0, omega)[0]  # ψ_r_ref/M, or the weakened flux's current
    if currents0 is not None:
        y0[:] = currents0
    ref = sorted((float(a), float(b)) for a, b in torque_steps)
    ref_t = np.array([a for a, _ in ref])
    ref_T = np.array([b for _, b in ref])
    n_samples = n_steps // n_sub + 1
    Y = np.empty((n_steps + 1, 4))
    TQ = np.empty(n_steps + 1)
    U = np.empty((n_steps + 1, 2))
    TR = np.empty(n_steps + 1)
    S = np.zeros((n_samples, N_FOC_OUT))
    km = motor.k
    _run(y0, fstate, cp, km, float(omega), float(h), n_sub, n_steps, ref_t, ref_T, bool(supply.pwm),
         float(supply.u_dc), float(supply.f_sw), Y, TQ, U, TR, S)
    t = np.arange(n_steps + 1) * h
    return HeldSpeedResult(t=t, i_s_alpha=Y[:, 0], i_s_beta=Y[:, 1], i_r_d=Y[:, 2], i_r_q=Y[:, 3],
                           torque=TQ, u_alpha=U[:, 0], u_beta=U[:, 1], T_ref=TR,
                           t_samples=np.arange(n_samples) * n_sub * h, samples=S)


def steady_state_errors(motor, supply: SupplyFOC, omega, torque, t_end=2.0, h=None):
    """Relative errors of the settled torque and rotor-flux magnitude against the references
    (mean over the last 20 ms of a ``t_end`` run, torque step at 10 ms)."""
    h = supply.T_s / 25 if h is None else h
    r = simulate_held_speed(motor, supply, omega, t_end, h=h, torque_steps=((0.0, 0.0), (0.01, torque)))
    w = r.t > t_end - 0.02
    M = 1.5 * motor.Lm
    Lrr = motor.Lr + 0.5 * motor.Lm
    psi = np.abs(M * (r.i_s_alpha + 1j * r.i_s_beta) + Lrr * (r.i_r_d + 1j * r.i_r_q))
    return r.torque[w].mean() / torque - 1.0, psi[w].mean() / supply.psi_r_ref - 1.0


def main():
    """Print the settled torque and flux errors for sample times 0.25–1 ms (α_c·T_s = 0.31) and for the
    defaults (α_c·T_s = 0.2), with and without the sampling correction: ``python -m electric.drive_sim``."""
    import math

    from .motor import InductionMotor

    motor = InductionMotor()
    print("| T_s [µs] | α_c/2π [Hz] | ω [rad/s] | T [kNm] | torque error, corrected / uncorrected | "
          "flux error, corrected / uncorrected |")
    print("|---|---|---|---|---|---|")
    default = SupplyFOC()
    for T_s, f_c in ((250e-6, 200.0), (500e-6, 100.0), (1e-3, 50.0), (default.T_s, default.alpha_c / (2 * math.pi))):
        for omega, torque in ((47.0, 10000.0), (94.0, 10000.0)):
            e = [steady_state_errors(motor, SupplyFOC(T_s=T_s, alpha_c=2 * math.pi * f_c,
                                                      sampling_correction=c), omega, torque)
                 for c in (True, False)]
            print(f"| {T_s * 1e6:.0f} | {f_c:.0f} | {omega:.0f} | {torque / 1e3:.0f} | "
                  f"{100 * e[0][0]:+.3f} % / {100 * e[1][0]:+.3f} % | {100 * e[0][1]:+.3f} % / {100 * e[1][1]:+.3f} % |")


if __name__ == "__main__":
    main()
