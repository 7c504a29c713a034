"""The reference model's compiled kernels: the right-hand side of the 16 states and the fixed-step RK4,
line-fed (:func:`rk4_run`) and inverter-fed under field-oriented control (:func:`rk4_run_foc`). The
equations are in ``models.reference``'s docstring; the matrices are the hand-built ones of
``models.drivetrain``. Nothing here knows how a run is prepared: the callers pass the initial state."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from electric.motor import MotorConstants

from . import numba_cache
from .compiled import (didt as _didt, foc as _foc, law_at as _law_at, law_creep_torque as _law_creep_torque,
                       power as _power, pwm as _pwm, resistance as _resistance, speed_reg as _speed_reg,
                       supply as _supply, torque as _torque, traction as _traction,
                       wheel_creep_torque as _wheel_creep_torque)
from .contact import ContactScalars, contact_scalars, contact_tables, law_coefficients
from .drivetrain import matrices
from .results import ANGLE_LIMIT, CURRENT_LIMIT, OMEGA_LIMIT, SPEED_LIMIT, TORQUE_LIMIT
from .timeseries import STATES

numba_cache.install()  # before the first @njit(cache=True): the cache follows every source file a kernel uses

N_STATES = len(STATES)  # 16; y[N_STATES] is the energy accumulator
N_Y = N_STATES + 1  # the length of the kernels' state vector, a compile-time constant in the specialised kernels


# -- compiled kernel ----------------------------------------------------------------------------
@njit(cache=True, inline="always")  # inlined into the RK4 loop: no per-call reference counting of the tables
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


@njit(cache=True)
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


@njit(cache=True)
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


#: Columns of the reference kernel's output beyond the 16 states: the applied (commanded) stator voltage
#: and the torque reference after anti-slip and the current limit.
N_OUT = N_STATES + 3


@njit(cache=True)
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


def kernel_args(params):
    """The constant arguments of :func:`rk4_run` / :func:`_rhs` for ``params``."""
    I, K, C = matrices(params)
    return (1.0 / np.diag(I), K, C, params.motor.k, contact_tables(params))


# -- several drives on one vehicle ----------------------------------------------------------------
#: Entries per drive in the vehicle kernel's state: φ1..φ4, φ̇1..φ̇4, four currents, T_l, T_r, ∫p_el dt.
DRIVE_BLOCK = 15


@njit(cache=True)
def _rhs_vehicle(volt, y, dy, Iinv, K, C, kms, cts, N_scale, m_v, res):
    """dy/dt of ``n`` drives on one vehicle: drive k's block ``y[15k:15k+15]`` (``DRIVE_BLOCK``), then the
    vehicle's x, V; ``volt[k]`` drive k's stator voltage (u_alpha, u_beta) at the stage's time. Each drive
    is Eq. (1) with its own hand-built I, K, C; the creep torques of drive k are scaled by its wheel loads
    ``N_scale[k] = (N_l/N_l0, N_r/N_r0)``; the vehicle is m_v·dV/dt = Σ_k (T_l/r_l + T_r/r_r) − F_res(V)."""
    n = Iinv.shape[0]
    x = y[DRIVE_BLOCK * n]
    V = y[DRIVE_BLOCK * n + 1]
    F = 0.0
    for d in range(n):
        o = DRIVE_BLOCK * d
        km = kms[d]
        ct = cts[d]
        ua = volt[d, 0]
        ub = volt[d, 1]
        T_motor = _torque(y[o + 8], y[o + 9], y[o + 10], y[o + 11], km)
        law_l = _law_at(x, ct.law_l, ct.seg_start, ct.seg_end, ct.seg_law_l)
        law_r = _law_at(x, ct.law_r, ct.seg_start, ct.seg_end, ct.seg_law_r)
        Ts_l = N_scale[d, 0] * _wheel_creep_torque(law_l, ct.r_l, ct.N_l, y[o + 6], V, ct)
        Ts_r = N_scale[d, 1] * _wheel_creep_torque(law_r, ct.r_r, ct.N_r, y[o + 7], V, ct)
        if ct.relaxation_length > 0.0:
            rate = _speed_reg(V, ct.v_min) / ct.relaxation_length
            T_l = y[o + 12]
            T_r = y[o + 13]
            dy[o + 12] = rate * (Ts_l - T_l)
            dy[o + 13] = rate * (Ts_r - T_r)
        else:
            T_l = Ts_l
            T_r = Ts_r
            dy[o + 12] = 0.0
            dy[o + 13] = 0.0
        for i in range(4):
            f = 0.0
            for j in range(4):
                f -= K[d, i, j] * y[o + j] + C[d, i, j] * y[o + 4 + j]
            if i == 0:
                f += T_motor
            elif i == 2:
                f -= T_l
            elif i == 3:
                f -= T_r
            dy[o + i] = y[o + 4 + i]
            dy[o + 4 + i] = Iinv[d, i] * f
        d0, d1, d2, d3 = _didt(ua, ub, y[o + 8], y[o + 9], y[o + 10], y[o + 11], y[o + 4], km)
        dy[o + 8] = d0
        dy[o + 9] = d1
        dy[o + 10] = d2
        dy[o + 11] = d3
        dy[o + 14] = _power(ua, ub, y[o + 8], y[o + 9])
        F += T_l / ct.r_l + T_r / ct.r_r
    dy[DRIVE_BLOCK * n] = V
    dy[DRIVE_BLOCK * n + 1] = (F - _resistance(V, res[0], res[1], res[2], res[3])) / m_v


@njit(cache=True)
def vehicle_forces(y, kms, cts, N_scale, out):
    """Each drive's tractive force Σ T_i/r_i [N] at the state ``y`` into ``out``."""
    n = out.shape[0]
    x = y[DRIVE_BLOCK * n]
    V = y[DRIVE_BLOCK * n + 1]
    for d in range(n):
        o = DRIVE_BLOCK * d
        ct = cts[d]
        if ct.relaxation_length > 0.0:
            out[d] = y[o + 12] / ct.r_l + y[o + 13] / ct.r_r
        else:
            law_l = _law_at(x, ct.law_l, ct.seg_start, ct.seg_end, ct.seg_law_l)
            law_r = _law_at(x, ct.law_r, ct.seg_start, ct.seg_end, ct.seg_law_r)
            out[d] = (N_scale[d, 0] * _wheel_creep_torque(law_l, ct.r_l, ct.N_l, y[o + 6], V, ct) / ct.r_l
                      + N_scale[d, 1] * _wheel_creep_torque(law_r, ct.r_r, ct.N_r, y[o + 7], V, ct) / ct.r_r)


@njit(cache=True)
def _vehicle_voltages(t, kms, foc, hold, use_pwm, u_dc, f_sw, volt):
    """Each drive's stator voltage at time ``t``: the line (Eq. 5), or under FOC the held command (with PWM
    the inverter's switched voltage)."""
    for d in range(volt.shape[0]):
        if foc[d]:
            if use_pwm[d]:
                ua, ub = _pwm(t, hold[d, 0], hold[d, 1], u_dc[d], f_sw[d])
            else:
                ua = hold[d, 0]
                ub = hold[d, 1]
        else:
            ua, ub = _supply(t, kms[d])
        volt[d, 0] = ua
        volt[d, 1] = ub


@njit(cache=True)
def rk4_run_vehicle(y, t0, h, step0, n_steps, stride, out, row0, Iinv, K, C, kms, cts, m_v, res,
                    N0, transfer, which, n_bogie, N_scale, foc, n_sub, chi, cps, fstates, fouts, tps, tstates,
                    touts, hold, use_pwm, u_dc, f_sw):
    """Classical RK4 of several drives on one vehicle (:func:`_rhs_vehicle`), in place on ``y``.

    With the load transfer (``transfer`` (n, 2): per axle the coefficient of the total force and of its
    bogie's force, ``which`` the axle's bogie), the wheel loads are set at the start of every step from the
    tractive forces there (at the loads of the step before) and held over the step, as the Exudyn model's
    pre-step function does: ΔQ_k = transfer[k,0]·F + transfer[k,1]·F_bogie, each wheel ΔQ_k/2. ``N0``
    (n, 2) the static wheel loads. Drives with ``foc[k]`` are inverter-fed: every ``n_sub[k]`` steps their
    controller samples the step's start as in :func:`rk4_run_foc` (traction control, then the current
    controller), ``hold[k]`` = (u_alpha, u_beta, T_ref). Output rows: ``y``, then the held N_scale (2n),
    then ``hold`` (3n)."""
    m = y.shape[0]
    n = Iinv.shape[0]
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    tmp = np.empty(m)
    volt0 = np.empty((n, 2))
    volt1 = np.empty((n, 2))
    volt2 = np.empty((n, 2))
    forces = np.empty(n)
    fb = np.empty(n_bogie)
    row = row0
    half = 0.5 * h
    use_transfer = transfer.shape[0] > 0
    V_index = DRIVE_BLOCK * n + 1
    for s in range(n_steps):
        step = step0 + s
        t = t0 + step * h
        if use_transfer:
            vehicle_forces(y, kms, cts, N_scale, forces)
            F = 0.0
            for b in range(n_bogie):
                fb[b] = 0.0
            for d in range(n):
                F += forces[d]
                fb[which[d]] += forces[d]
            for d in range(n):
                dQ = transfer[d, 0] * F + transfer[d, 1] * fb[which[d]]
                N_scale[d, 0] = (N0[d, 0] + 0.5 * dQ) / N0[d, 0]
                N_scale[d, 1] = (N0[d, 1] + 0.5 * dQ) / N0[d, 1]
        for d in range(n):
            if foc[d] and step % n_sub[d] == 0:
                o = DRIVE_BLOCK * d
                _traction(tstates[d], tps[d], chi[d] * y[o + 4], y[V_index], touts[d])
                _foc(fstates[d], cps[d], y[o + 8], y[o + 9], y[o + 4], touts[d, 0], fouts[d])
                hold[d, 0] = fouts[d, 0]
                hold[d, 1] = fouts[d, 1]
                hold[d, 2] = fouts[d, 2]
        _vehicle_voltages(t, kms, foc, hold, use_pwm, u_dc, f_sw, volt0)
        _vehicle_voltages(t + half, kms, foc, hold, use_pwm, u_dc, f_sw, volt1)
        _vehicle_voltages(t + h, kms, foc, hold, use_pwm, u_dc, f_sw, volt2)
        _rhs_vehicle(volt0, y, k1, Iinv, K, C, kms, cts, N_scale, m_v, res)
        for i in range(m):
            tmp[i] = y[i] + half * k1[i]
        _rhs_vehicle(volt1, tmp, k2, Iinv, K, C, kms, cts, N_scale, m_v, res)
        for i in range(m):
            tmp[i] = y[i] + half * k2[i]
        _rhs_vehicle(volt1, tmp, k3, Iinv, K, C, kms, cts, N_scale, m_v, res)
        for i in range(m):
            tmp[i] = y[i] + h * k3[i]
        _rhs_vehicle(volt2, tmp, k4, Iinv, K, C, kms, cts, N_scale, m_v, res)
        for i in range(m):
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        for i in range(m):
            if not math.isfinite(y[i]):
                return i + 1, s + 1, row - row0
        if (step + 1) % stride == 0:
            for i in range(m):
                out[row, i] = y[i]
            for d in range(n):
                out[row, m + 2 * d] = N_scale[d, 0]
                out[row, m + 2 * d + 1] = N_scale[d, 1]
                out[row, m + 2 * n + 3 * d] = hold[d, 0]
                out[row, m + 2 * n + 3 * d + 1] = hold[d, 1]
                out[row, m + 2 * n + 3 * d + 2] = hold[d, 2]
            row += 1
    return 0, n_steps, row - row0


# -- specialised kernels ------------------------------------------------------------------------
# The kernels above choose the law from the table at run time, on every call, and test every feature flag.
# The ones below are made by :func:`specialised` for one combination (law kind left, law kind right, patches,
# relaxation, vehicle, FOC): the combination enters as closure constants, so numba compiles only that law and
# those features into the loop (``mu``, ``mu_reg`` and the right-hand side are inlined, the constant branches
# fold away). The equations are the same scalar functions (``electric.motor``, ``models.adhesion``,
# ``models.contact``), called in the same order: the results are bit-identical to :func:`rk4_run` /
# :func:`rk4_run_foc` (tests/test_kernels_specialised.py). Each combination is compiled once and cached on disk
# (numba keys the cache by the closure's constants).

@njit(cache=True, inline="always")
def _rhs_spec(u_alpha, u_beta, y, dy, Iinv, K, C, km, ct, cs, cl, cr, KL, KR, PATCH, RELAX, VEH):
    """:func:`_rhs` for the law kinds ``KL``, ``KR`` (coefficient tuples ``cl``, ``cr``; with ``PATCH`` the
    law under each wheel from the table ``ct`` instead) and the features ``RELAX``, ``VEH``; ``cs`` the
    ``ContactScalars``. ``Iinv``, ``K`` and ``C`` are tuples (:func:`_constants`), K and C row by row: arrays
    passed to an inlined function are reference-counted at every call, and where LLVM does not unroll the
    stage loop (the larger combinations) that cost 1.3x the run time (measured, Polach with the vehicle)."""
    T_motor = _torque(y[8], y[9], y[10], y[11], km)
    V = y[15]
    if PATCH:
        x = y[14]
        law_l = _law_at(x, ct.law_l, ct.seg_start, ct.seg_end, ct.seg_law_l)
        law_r = _law_at(x, ct.law_r, ct.seg_start, ct.seg_end, ct.seg_law_r)
        Ts_l = _wheel_creep_torque(law_l, cs.r_l, cs.N_l, y[6], V, ct)
        Ts_r = _wheel_creep_torque(law_r, cs.r_r, cs.N_r, y[7], V, ct)
    else:
        Ts_l = _law_creep_torque(KL, cl, cs.r_l, cs.N_l, y[6], V, cs.s_reg, cs.v_min)
        Ts_r = _law_creep_torque(KR, cr, cs.r_r, cs.N_r, y[7], V, cs.s_reg, cs.v_min)
    if RELAX:
        rate = _speed_reg(V, cs.v_min) / cs.relaxation_length
        T_l = y[12]
        T_r = y[13]
        dy[12] = rate * (Ts_l - T_l)
        dy[13] = rate * (Ts_r - T_r)
    else:
        T_l = Ts_l
        T_r = Ts_r
        dy[12] = 0.0
        dy[13] = 0.0
    # Eq. (1) row by row as in _rhs, the terms of K's and C's structural zeros (SPARSITY) left out: adding
    # 0·y changes no sum, so the result is the same
    f = 0.0
    f -= K[0] * y[0] + C[0] * y[4]
    f -= K[1] * y[1] + C[1] * y[5]
    f += T_motor
    dy[4] = Iinv[0] * f
    f = 0.0
    f -= K[4] * y[0] + C[4] * y[4]
    f -= K[5] * y[1] + C[5] * y[5]
    f -= K[6] * y[2] + C[6] * y[6]
    f -= K[7] * y[3] + C[7] * y[7]
    dy[5] = Iinv[1] * f
    f = 0.0
    f -= K[9] * y[1] + C[9] * y[5]
    f -= K[10] * y[2] + C[10] * y[6]
    f -= T_l
    dy[6] = Iinv[2] * f
    f = 0.0
    f -= K[13] * y[1] + C[13] * y[5]
    f -= K[15] * y[3] + C[15] * y[7]
    f -= T_r
    dy[7] = Iinv[3] * f
    dy[0] = y[4]
    dy[1] = y[5]
    dy[2] = y[6]
    dy[3] = y[7]
    d0, d1, d2, d3 = _didt(u_alpha, u_beta, y[8], y[9], y[10], y[11], y[4], km)
    dy[8] = d0
    dy[9] = d1
    dy[10] = d2
    dy[11] = d3
    dy[14] = V
    if VEH:
        dy[15] = (T_l / cs.r_l + T_r / cs.r_r - _resistance(V, cs.res_a, cs.res_b, cs.res_c, cs.v_min)) / cs.vehicle_mass
    else:
        dy[15] = 0.0
    dy[16] = _power(u_alpha, u_beta, y[8], y[9])


#: The entries of K and C that ``models.drivetrain.matrices`` always leaves zero (the wheels couple only
#: through the pinion); the specialised kernels skip them, :func:`sparsity_holds` checks it per run.
SPARSITY = ((0, 2), (0, 3), (2, 0), (2, 3), (3, 0), (3, 2))


def sparsity_holds(K, C):
    """K and C are zero where the specialised kernels assume it (else the table kernels are used)."""
    return all(K[i, j] == 0.0 and C[i, j] == 0.0 for i, j in SPARSITY)


@njit(cache=True, inline="always")
def _constants(Iinv, K, C):
    """``Iinv`` (4,) and ``K``, ``C`` (4, 4) as tuples of floats, K and C row by row (for :func:`_rhs_spec`)."""
    return ((Iinv[0], Iinv[1], Iinv[2], Iinv[3]),
            (K[0, 0], K[0, 1], K[0, 2], K[0, 3], K[1, 0], K[1, 1], K[1, 2], K[1, 3],
             K[2, 0], K[2, 1], K[2, 2], K[2, 3], K[3, 0], K[3, 1], K[3, 2], K[3, 3]),
            (C[0, 0], C[0, 1], C[0, 2], C[0, 3], C[1, 0], C[1, 1], C[1, 2], C[1, 3],
             C[2, 0], C[2, 1], C[2, 2], C[2, 3], C[3, 0], C[3, 1], C[3, 2], C[3, 3]))


_SPECIALISED = {}


def combination(params, ct=None):
    """The kernel combination of ``params``: (law kind left, right, patches, relaxation, vehicle, FOC). With
    patches the law kinds are not fixed (−1: the table decides)."""
    ct = ct if ct is not None else contact_tables(params)
    patch = ct.seg_start.shape[0] > 0
    kl = -1 if patch else int(ct.kinds[ct.law_l])
    kr = -1 if patch else int(ct.kinds[ct.law_r])
    return (kl, kr, patch, ct.relaxation_length > 0.0, ct.vehicle_mass > 0.0, bool(params.foc))


def specialised(combo):
    """The RK4 kernel compiled for ``combo`` (:func:`combination`): line-fed with the signature of
    :func:`rk4_run` plus ``(cs, cl, cr)``, or under FOC that of :func:`rk4_run_foc` plus ``(cs, cl, cr)``."""
    kernel = _SPECIALISED.get(combo)
    if kernel is None:
        kernel = _SPECIALISED[combo] = (_make_foc if combo[5] else _make_line)(*combo[:5])
    return kernel


def _make_line(KL, KR, PATCH, RELAX, VEH):
    @njit(cache=True)
    def rk4_run_spec(y, t0, h, step0, n_steps, stride, out, row0, Iinv_a, K_a, C_a, km, ct, cs, cl, cr):
        if y.shape[0] != N_Y:
            raise ValueError("the kernel's state vector has N_STATES + 1 = 17 entries")
        Iinv, K, C = _constants(Iinv_a, K_a, C_a)
        n = N_Y
        dk = np.empty(n)
        acc = np.empty(n)
        tmp = np.empty(n)
        row = row0
        half = 0.5 * h
        for s in range(n_steps):
            step = step0 + s
            t = t0 + step * h
            ua0, ub0 = _supply(t, km)
            ua1, ub1 = _supply(t + half, km)
            ua2, ub2 = _supply(t + h, km)
            # the four stages in a loop around one right-hand side: numba copies an inlined function once per
            # call site, so four written-out calls compiled four right-hand sides with their laws (2.6-3.9x the
            # compile time, measured; an inlined step function instead ran 1.35x slower). acc sums
            # k1 + 2·k2 + 2·k3 + k4 in the order of that expression in rk4_run: the step is the same, bit for bit
            # (tests/test_kernels_specialised.py)
            for i in range(n):
                tmp[i] = y[i]
            for stage in range(4):
                if stage == 0:
                    ua, ub = ua0, ub0
                elif stage == 3:
                    ua, ub = ua2, ub2
                else:
                    ua, ub = ua1, ub1
                _rhs_spec(ua, ub, tmp, dk, Iinv, K, C, km, ct, cs, cl, cr, KL, KR, PATCH, RELAX, VEH)
                if stage == 0:
                    for i in range(n):
                        acc[i] = dk[i]
                        tmp[i] = y[i] + half * dk[i]
                elif stage == 1:
                    for i in range(n):
                        acc[i] += 2.0 * dk[i]
                        tmp[i] = y[i] + half * dk[i]
                elif stage == 2:
                    for i in range(n):
                        acc[i] += 2.0 * dk[i]
                        tmp[i] = y[i] + h * dk[i]
                else:
                    for i in range(n):
                        acc[i] += dk[i]
            for i in range(n):
                y[i] += h / 6.0 * acc[i]
            status = _check(y)
            if status != 0:
                return status, s + 1, row - row0
            if (step + 1) % stride == 0:
                for i in range(16):
                    out[row, i] = y[i]
                row += 1
        return 0, n_steps, row - row0
    return rk4_run_spec


# -- the batched kernel: many variants of one combination in one call ---------------------------
_BATCHED = {}


def batched(combo):
    """The batched RK4 kernel for a line-fed ``combo`` without patches (:func:`combination`):

        rk4_batch(Y, h, n_steps, stride, out, Iinv, K, C, KM, CS, CL, CR, ct, status, done, rows)

    advances every variant v (``Y[v]``, 17 entries, in place) by ``n_steps`` steps from t = 0 with that
    variant's constants (``Iinv[v]``, ``K[v]``, ``C[v]``, ``KM[v]`` the ``MotorConstants``' fields, ``CS[v]``
    the ``ContactScalars``', ``CL[v]``/``CR[v]`` the laws' coefficients; ``ct`` any variant's tables, unused
    without patches) and writes the rows to ``out[v, 1:]`` (``out[v, 0]`` is the caller's), ``status[v]``, ``done[v]`` and ``rows[v]`` as
    :func:`rk4_run` returns them. The same step as the one-at-a-time kernel, the same operations: the
    results are identical to running each variant alone."""
    if combo[2] or combo[5]:
        raise ValueError(f"no batched kernel for {combo}: patches and FOC run one at a time")
    kernel = _BATCHED.get(combo)
    if kernel is None:
        kernel = _BATCHED[combo] = _make_batch(combo[0], combo[1], combo[3], combo[4])
    return kernel


def _make_batch(KL, KR, RELAX, VEH):
    PATCH = False

    @njit(cache=True)
    def rk4_batch(Y, h, n_steps, stride, out, Iinv, K, C, KM, CS, CL, CR, ct, status, done, rows):
        if Y.shape[1] != N_Y:
            raise ValueError("the kernel's state vector has N_STATES + 1 = 17 entries")
        n = N_Y
        dk = np.empty(n)
        acc = np.empty(n)
        tmp = np.empty(n)
        for v in range(Y.shape[0]):
            m = KM[v]
            km = MotorConstants(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10])
            q = CS[v]
            cs = ContactScalars(q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8], q[9], q[10])
            a = CL[v]
            cl = (a[0], a[1], a[2], a[3], a[4], a[5])
            b = CR[v]
            cr = (b[0], b[1], b[2], b[3], b[4], b[5])
            y = Y[v]
            Iv, Kv, Cv = _constants(Iinv[v], K[v], C[v])
            ov = out[v]
            row = 1  # out[v, 0]: the initial state, written by the caller
            status[v] = 0
            done[v] = n_steps
            half = 0.5 * h
            for step in range(n_steps):
                t = 0.0 + step * h
                # the step of rk4_run_spec, its stages in the same loop
                ua0, ub0 = _supply(t, km)
                ua1, ub1 = _supply(t + half, km)
                ua2, ub2 = _supply(t + h, km)
                for i in range(n):
                    tmp[i] = y[i]
                for stage in range(4):
                    if stage == 0:
                        ua, ub = ua0, ub0
                    elif stage == 3:
                        ua, ub = ua2, ub2
                    else:
                        ua, ub = ua1, ub1
                    _rhs_spec(ua, ub, tmp, dk, Iv, Kv, Cv, km, ct, cs, cl, cr, KL, KR, PATCH, RELAX, VEH)
                    if stage == 0:
                        for i in range(n):
                            acc[i] = dk[i]
                            tmp[i] = y[i] + half * dk[i]
                    elif stage == 1:
                        for i in range(n):
                            acc[i] += 2.0 * dk[i]
                            tmp[i] = y[i] + half * dk[i]
                    elif stage == 2:
                        for i in range(n):
                            acc[i] += 2.0 * dk[i]
                            tmp[i] = y[i] + h * dk[i]
                    else:
                        for i in range(n):
                            acc[i] += dk[i]
                for i in range(n):
                    y[i] += h / 6.0 * acc[i]
                st = _check(y)
                if st != 0:
                    status[v] = st
                    done[v] = step + 1
                    break
                if (step + 1) % stride == 0:
                    for i in range(16):
                        ov[row, i] = y[i]
                    row += 1
            rows[v] = row
    return rk4_batch


def _make_foc(KL, KR, PATCH, RELAX, VEH):
    @njit(cache=True)
    def rk4_run_foc_spec(y, t0, h, step0, n_steps, stride, out, row0, Iinv_a, K_a, C_a, km, ct, n_sub, chi, cp,
                         fstate, fout, tp, tstate, tout, hold, use_pwm, u_dc, f_sw, cs, cl, cr):
        if y.shape[0] != N_Y:
            raise ValueError("the kernel's state vector has N_STATES + 1 = 17 entries")
        Iinv, K, C = _constants(Iinv_a, K_a, C_a)
        n = N_Y
        dk = np.empty(n)
        acc = np.empty(n)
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
            # the stages of rk4_run_spec
            for i in range(n):
                tmp[i] = y[i]
            for stage in range(4):
                if stage == 0:
                    ua, ub = ua0, ub0
                elif stage == 3:
                    ua, ub = ua2, ub2
                else:
                    ua, ub = ua1, ub1
                _rhs_spec(ua, ub, tmp, dk, Iinv, K, C, km, ct, cs, cl, cr, KL, KR, PATCH, RELAX, VEH)
                if stage == 0:
                    for i in range(n):
                        acc[i] = dk[i]
                        tmp[i] = y[i] + half * dk[i]
                elif stage == 1:
                    for i in range(n):
                        acc[i] += 2.0 * dk[i]
                        tmp[i] = y[i] + half * dk[i]
                elif stage == 2:
                    for i in range(n):
                        acc[i] += 2.0 * dk[i]
                        tmp[i] = y[i] + h * dk[i]
                else:
                    for i in range(n):
                        acc[i] += dk[i]
            for i in range(n):
                y[i] += h / 6.0 * acc[i]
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
    return rk4_run_foc_spec


def specialised_args(ct):
    """The arguments the specialised kernels take after the generic ones: ``(cs, cl, cr)``."""
    patch = ct.seg_start.shape[0] > 0
    cl = law_coefficients(ct, 0 if patch else ct.law_l)
    cr = law_coefficients(ct, 0 if patch else ct.law_r)
    return (contact_scalars(ct), cl, cr)
