"""The test oracle of the compiled kernels: the plain table-dispatch RK4 the package ran before its kernel
factory (``models.kernels``), kept here only to be compared against, bit for bit
(tests/test_kernels_specialised.py).

It reads the drivetrain as the full matrices of ``models.drivetrain.matrices`` (all 16 products of K·φ and
C·φ̇ per row, zeros included), chooses every wheel's law from the contact table at run time and tests every
feature flag on every call: nothing specialised, nothing named, obviously the equations of
``models.reference``'s docstring. Not cached on disk (compiled per test session).
"""
import math

import numpy as np
from numba import njit

from models.compiled import (didt as _didt, foc as _foc, law_at as _law_at, power as _power, pwm as _pwm,
                             resistance as _resistance, speed_reg as _speed_reg, supply as _supply,
                             torque as _torque, traction as _traction, wheel_creep_torque as _wheel_creep_torque)
from models.contact import contact_tables
from models.drivetrain import matrices
from models.results import ANGLE_LIMIT, CURRENT_LIMIT, OMEGA_LIMIT, SPEED_LIMIT, TORQUE_LIMIT


def oracle_args(params):
    """The constant arguments of :func:`rk4_run` for ``params``: (1/diag(I), K, C, motor constants, tables)."""
    I, K, C = matrices(params)
    return (1.0 / np.diag(I), K, C, params.motor.k, contact_tables(params))


def foc_oracle_args(ctl):
    """The controller arguments of :func:`rk4_run_foc` from a ``models.kernels.FocControl``."""
    return (ctl.n_sub, ctl.chi, ctl.cp, ctl.fstate, ctl.fout, ctl.tp, ctl.tstate, ctl.tout, ctl.hold, ctl.use_pwm,
            ctl.u_dc, ctl.f_sw)


@njit(inline="always")
def _rhs(u_alpha, u_beta, y, dy, Iinv, K, C, km, ct):
    """dy/dt of the 16 states plus the energy accumulator, written into ``dy``, for the stator
    voltage (u_alpha, u_beta) at the stage's time; ``ct`` the ``ContactTables``."""
    T_motor = _torque(y[8], y[9], y[10], y[11], km)
    x = y[14]
    V = y[15]
    law_l = _law_at(x, ct.law_l, ct.seg_start, ct.seg_end, ct.seg_law_l)
    law_r = _law_at(x, ct.law_r, ct.seg_start, ct.seg_end, ct.seg_law_r)
    Ts_l = _wheel_creep_torque(law_l, ct.r_l, ct.N_l, y[6], V, ct)
    Ts_r = _wheel_creep_torque(law_r, ct.r_r, ct.N_r, y[7], V, ct)
    if ct.relaxation_length > 0.0:
        # (L/V̄)·dT/dt + T = r·μ·N: the creep torque lags the creep
        rate = _speed_reg(V, ct.v_min) / ct.relaxation_length
        T_l = y[12]
        T_r = y[13]
        dy[12] = rate * (Ts_l - T_l)
        dy[13] = rate * (Ts_r - T_r)
    else:
        T_l = Ts_l
        T_r = Ts_r
        dy[12] = 0.0
        dy[13] = 0.0
    for i in range(4):
        f = 0.0
        for j in range(4):
            f -= K[i, j] * y[j] + C[i, j] * y[4 + j]
        if i == 0:
            f += T_motor
        elif i == 2:
            f -= T_l
        elif i == 3:
            f -= T_r
        dy[i] = y[4 + i]
        dy[4 + i] = Iinv[i] * f
    d0, d1, d2, d3 = _didt(u_alpha, u_beta, y[8], y[9], y[10], y[11], y[4], km)
    dy[8] = d0
    dy[9] = d1
    dy[10] = d2
    dy[11] = d3
    dy[14] = V
    if ct.vehicle_mass > 0.0:
        dy[15] = (T_l / ct.r_l + T_r / ct.r_r - _resistance(V, ct.res_a, ct.res_b, ct.res_c, ct.v_min)) / ct.vehicle_mass
    else:
        dy[15] = 0.0
    dy[16] = _power(u_alpha, u_beta, y[8], y[9])


@njit
def _check(y):
    """0 if ``y`` is finite and within the physical bounds, else 1 + the index of the first bad state."""
    for i in range(16):
        v = y[i]
        if not math.isfinite(v):
            return i + 1
        a = abs(v)
        if i < 4:
            if a > ANGLE_LIMIT:
                return i + 1
        elif i < 8:
            if a > OMEGA_LIMIT:
                return i + 1
        elif i < 12:
            if a > CURRENT_LIMIT:
                return i + 1
        elif i < 14:
            if a > TORQUE_LIMIT:
                return i + 1
        elif i == 15:
            if a > SPEED_LIMIT:
                return i + 1
    return 0


@njit
def rk4_run(y, t0, h, step0, n_steps, stride, out, row0, Iinv, K, C, km, ct):
    """Advance ``y`` (17 entries, in place) by ``n_steps`` classical RK4 steps of size ``h``.

    Step numbers run from ``step0``; t = t0 + step·h (no accumulated round-off). After every
    ``stride``-th step the 16 states are written to ``out[row]``, starting at ``row0``. Returns
    ``(status, steps_done, rows_written)``; status 0 is success, else 1 + index of the state that left
    the physical range. Nothing is allocated per step.
    """
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    row = row0
    half = 0.5 * h
    for s in range(n_steps):
        step = step0 + s
        t = t0 + step * h
        # the supply voltage at the three distinct stage times, computed once each
        ua0, ub0 = _supply(t, km)
        ua1, ub1 = _supply(t + half, km)
        ua2, ub2 = _supply(t + h, km)
        _rhs(ua0, ub0, y, k1, Iinv, K, C, km, ct)
        for i in range(n):
            tmp[i] = y[i] + half * k1[i]
        _rhs(ua1, ub1, tmp, k2, Iinv, K, C, km, ct)
        for i in range(n):
            tmp[i] = y[i] + half * k2[i]
        _rhs(ua1, ub1, tmp, k3, Iinv, K, C, km, ct)
        for i in range(n):
            tmp[i] = y[i] + h * k3[i]
        _rhs(ua2, ub2, tmp, k4, Iinv, K, C, km, ct)
        for i in range(n):
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        status = _check(y)
        if status != 0:
            return status, s + 1, row - row0
        if (step + 1) % stride == 0:
            for i in range(16):
                out[row, i] = y[i]
            row += 1
    return 0, n_steps, row - row0


@njit
def rk4_run_foc(y, t0, h, step0, n_steps, stride, out, row0, Iinv, K, C, km, ct, n_sub, chi, cp, fstate, fout,
                tp, tstate, tout, hold, use_pwm, u_dc, f_sw):
    """:func:`rk4_run` with the motor inverter-fed under field-oriented control (``electric.foc``).

    Every ``n_sub`` steps (the controller's T_s = n_sub·h) the controller samples the states at the start of
    the step: traction control (``traction_step``, wheel speed χ·ω_motor and the vehicle speed V), then the
    current controller (``foc_step``), whose output is the voltage to hold until the next sample (it carries
    the one-sample computation delay). ``hold`` = (u_alpha, u_beta, T_ref) persists between calls. With
    ``use_pwm`` the inverter's switched voltage (``pwm_voltage``) is evaluated at each RK4 stage time, else
    the held command is the stator voltage (an averaged inverter). Output rows hold the 16 states, then
    ``hold``.
    """
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    row = row0
    half = 0.5 * h
    for s in range(n_steps):
        step = step0 + s
        t = t0 + step * h
        if step % n_sub == 0:
            _traction(tstate, tp, chi * y[4], y[15], tout)
            _foc(fstate, cp, y[8], y[9], y[4], tout[0], fout)
            hold[0] = fout[0]
            hold[1] = fout[1]
            hold[2] = fout[2]
        if use_pwm:
            ua0, ub0 = _pwm(t, hold[0], hold[1], u_dc, f_sw)
            ua1, ub1 = _pwm(t + half, hold[0], hold[1], u_dc, f_sw)
            ua2, ub2 = _pwm(t + h, hold[0], hold[1], u_dc, f_sw)
        else:
            ua0 = ua1 = ua2 = hold[0]
            ub0 = ub1 = ub2 = hold[1]
        _rhs(ua0, ub0, y, k1, Iinv, K, C, km, ct)
        for i in range(n):
            tmp[i] = y[i] + half * k1[i]
        _rhs(ua1, ub1, tmp, k2, Iinv, K, C, km, ct)
        for i in range(n):
            tmp[i] = y[i] + half * k2[i]
        _rhs(ua1, ub1, tmp, k3, Iinv, K, C, km, ct)
        for i in range(n):
            tmp[i] = y[i] + h * k3[i]
        _rhs(ua2, ub2, tmp, k4, Iinv, K, C, km, ct)
        for i in range(n):
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        status = _check(y)
        if status != 0:
            return status, s + 1, row - row0
        if (step + 1) % stride == 0:
            for i in range(16):
                out[row, i] = y[i]
            out[row, 16] = hold[0]
            out[row, 17] = hold[1]
            out[row, 18] = hold[2]
            row += 1
    return 0, n_steps, row - row0

