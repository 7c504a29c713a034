"""The shared hot-path functions of ``electric.motor`` and ``models.adhesion``, compiled once with numba
for the reference RK4 and the time-series assembly."""
from __future__ import annotations

import numpy as np
from numba import njit

from electric.jitable import foc_step, pwm_voltage, traction_step
from electric.motor import park_didt, park_power, park_torque, supply_voltage

from . import numba_cache
from .adhesion import KIND_EQ4, eq4_mu, polach_mu
from .contact import creep_speed, running_resistance, wheel_law

numba_cache.install()  # before the first @njit(cache=True): the cache follows every source file a kernel uses

didt = njit(cache=True)(park_didt)
torque = njit(cache=True)(park_torque)
power = njit(cache=True)(park_power)
supply = njit(cache=True)(supply_voltage)
eq4 = njit(cache=True, inline="always")(eq4_mu)
polach = njit(cache=True, inline="always")(polach_mu)
law_at = njit(cache=True)(wheel_law)
speed_reg = njit(cache=True)(creep_speed)
resistance = njit(cache=True)(running_resistance)
foc = njit(cache=True)(foc_step)
traction = njit(cache=True)(traction_step)
pwm = njit(cache=True)(pwm_voltage)


@njit(cache=True, inline="always")  # inlined: a compile-time ``kind`` leaves one law in the code
def mu(kind, s, w, c):
    """μ(s, w) of the law ``kind`` (``models.adhesion.law_mu``, compiled)."""
    if kind == KIND_EQ4:
        return eq4(s, c)
    return polach(s, w, c)


@njit(cache=True)
def mu_vector(kind, s, w, c):
    """μ of the law ``kind`` over arrays of creep ``s`` and slip velocity ``w`` (compiled)."""
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = mu(kind, s[i], w[i], c)
    return out


@njit(cache=True, inline="always")
def mu_reg(kind, s, w, c, s_reg, V_reg):
    """``models.contact.regularized_mu``, compiled (the law's dispatch inlined)."""
    if s_reg > 0.0 and -s_reg < s < s_reg:
        return mu(kind, s_reg, s_reg * V_reg, c) * (s / s_reg)
    return mu(kind, s, w, c)


@njit(cache=True, inline="always")
def wheel_creep_torque(law, r, N, omega_wheel, V, ct):
    """r·μ(s, w)·N of one wheel with law index ``law`` at wheel speed ``omega_wheel`` and vehicle speed
    ``V`` (``models.contact``; ``ct`` a ``ContactTables``)."""
    V_reg = speed_reg(V, ct.v_min)
    w = r * omega_wheel - V
    k = ct.coeffs
    # the law's coefficients as a tuple: no array view (and its reference counting) per call
    c = (k[law, 0], k[law, 1], k[law, 2], k[law, 3], k[law, 4], k[law, 5])
    return r * N * mu_reg(ct.kinds[law], w / V_reg, w, c, ct.s_reg, V_reg)


@njit(cache=True, inline="always")
def law_creep_torque(kind, c, r, N, omega_wheel, V, s_reg, v_min):
    """:func:`wheel_creep_torque` for a law given by its ``kind`` and coefficient tuple ``c`` (no table): the
    specialised kernels pass ``kind`` as a compile-time constant, so only that law is compiled in. The
    same operations in the same order as :func:`wheel_creep_torque` (bit-identical)."""
    V_reg = speed_reg(V, v_min)
    w = r * omega_wheel - V
    return r * N * mu_reg(kind, w / V_reg, w, c, s_reg, V_reg)


@njit(cache=True)
def creep_torque_vector(side, omega_wheel, V, x, ct):
    """The instantaneous creep torque r·μ·N [Nm] of wheel ``side`` (0 left, 1 right) over arrays of its
    speed, the vehicle speed and position."""
    out = np.empty(omega_wheel.shape[0])
    for i in range(omega_wheel.shape[0]):
        if side == 0:
            law = law_at(x[i], ct.law_l, ct.seg_start, ct.seg_end, ct.seg_law_l)
            out[i] = wheel_creep_torque(law, ct.r_l, ct.N_l, omega_wheel[i], V[i], ct)
        else:
            law = law_at(x[i], ct.law_r, ct.seg_start, ct.seg_end, ct.seg_law_r)
            out[i] = wheel_creep_torque(law, ct.r_r, ct.N_r, omega_wheel[i], V[i], ct)
    return out
