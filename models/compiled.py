"""The shared hot-path functions of ``electric.motor``, ``models.contact`` and the adhesion laws, compiled
once with numba for the reference RK4 and the time-series assembly.

The laws' section is built from the registry (``models.adhesion.laws``): :func:`mu` is a chain
``if kind == K0: law0 ... elif kind == K1: law1 ...`` of inlined functions, one link per law, so that a
kernel with a compile-time ``kind`` compiles only that law, and one with a run-time ``kind`` (from the
``ContactTables``) every law, each with the same floating-point operations as its Python form. The chain is
rebuilt when a law is registered; a kernel compiled after that inlines the new one.

None of these is cached on disk by itself: numba would stamp the cache with the file that defines each one
only (``models.numba_cache``). They are compiled into the kernel that calls them, and the kernel is cached
under the package's source stamp. The array functions called from Python (:func:`creep_torque_vector` on
every run, :func:`mu_vector`) are made the kernels' way: cached, their factory closing over the stamp."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from electric.jitable import foc_step, motor_didt, motor_torque, pwm_voltage, traction_step
from electric.motor import park_power, supply_voltage

from . import adhesion, numba_cache
from .adhesion import N_COEFFS
from .contact import creep_speed, running_resistance, slope_relaxation_length, wheel_law

didt = motor_didt  # the linear or the saturated motor, by the type of its constants (electric.jitable)
torque = motor_torque
power = njit(park_power)
supply = njit(supply_voltage)
law_at = njit(wheel_law)
speed_reg = njit(creep_speed)
resistance = njit(running_resistance)
relax_length = njit(slope_relaxation_length)
foc = njit(foc_step)
traction = njit(traction_step)
pwm = njit(pwm_voltage)


# -- the adhesion laws ---------------------------------------------------------------------------
@njit(inline="always")
def _unknown_mu(kind, s, w, c):
    return math.nan


@njit(inline="always")
def _unknown_dmu(kind, s, w, c):
    return math.nan, math.nan


def _chain(links, unknown=_unknown_mu):
    """f(kind, s, w, c) dispatching over ``links`` ((kind, compiled f(s, w, c)), ...): one inlined function
    per link, ``unknown`` (NaN) for a kind none of them has (a law registered after the calling kernel was
    compiled)."""
    if not links:
        return unknown
    (link_kind, law_f), rest = links[0], _chain(links[1:], unknown)

    @njit(inline="always")
    def link(kind, s, w, c):
        if kind == link_kind:
            return law_f(s, w, c)
        return rest(kind, s, w, c)
    return link


def _row(n):
    """``row(k, i)``: the first ``n`` entries of row ``i`` of the 2-d table ``k`` as a tuple of floats,
    read entry by entry (no array view, and so no reference counting, per call)."""
    if n == 0:
        @njit(inline="always")
        def empty(k, i):
            return ()
        return empty
    head, last = _row(n - 1), n - 1

    @njit(inline="always")
    def row(k, i):
        return head(k, i) + (k[i, last],)
    return row


def _build_dispatch():
    """(Re)build the compiled dispatch over the registry's laws (called again on every change)."""
    global _law_mu, _law_dmu
    _law_mu = _chain(tuple((law.kind, njit(inline="always")(law.scalar_mu)) for law in adhesion.laws()))
    _law_dmu = _chain(tuple((law.kind, njit(inline="always")(law.scalar_dmu)) for law in adhesion.laws()),
                      _unknown_dmu)


_law_mu = None
_law_dmu = None
_build_dispatch()
adhesion.on_change(_build_dispatch)
coefficient_row = _row(N_COEFFS)


@njit(inline="always")  # inlined: a compile-time ``kind`` leaves one law in the code
def mu(kind, s, w, c):
    """μ(s, w) of the law ``kind`` with coefficients ``c`` (``models.adhesion.law_mu``, compiled; from
    Python, call that one: this one's own compiled form knows the laws registered when it was compiled)."""
    return _law_mu(kind, s, w, c)


@njit(inline="always")
def mu_reg(kind, s, w, c, s_reg, V_reg):
    """``models.contact.regularized_mu``, compiled (the law's dispatch inlined)."""
    if s_reg > 0.0 and -s_reg < s < s_reg:
        return mu(kind, s_reg, s_reg * V_reg, c) * (s / s_reg)
    return mu(kind, s, w, c)


@njit(inline="always")
def dmu(kind, s, w, c):
    """(∂μ/∂s, ∂μ/∂w) of the law ``kind`` (``models.adhesion.law_dmu``, compiled)."""
    return _law_dmu(kind, s, w, c)


@njit(inline="always")
def slope_reg(kind, s, w, c, s_reg, V_reg):
    """``models.contact.regularized_slope``, compiled."""
    if s_reg > 0.0 and -s_reg < s < s_reg:
        return mu(kind, s_reg, s_reg * V_reg, c) / s_reg
    d_s, d_w = dmu(kind, s, w, c)
    return d_s + V_reg * d_w


@njit  # not inlined: compiled once per process and argument types, whatever kernel and call site uses it
# (inlined at its four call sites it made every kernel combination's compilation 3-4x longer, measured)
def creep_lag_rate(kind, c, r, omega_wheel, V, L0, slope0, floor, s_reg, v_min):
    """The slope-following lag's rate V̄/L(s) [1/s] of one wheel (``track.relaxation = "slope"``:
    ``models.contact.slope_relaxation_length``)."""
    V_reg = speed_reg(V, v_min)
    w = r * omega_wheel - V
    return V_reg / relax_length(slope_reg(kind, w / V_reg, w, c, s_reg, V_reg), L0, slope0, floor)


@njit(inline="always")
def wheel_creep_torque(law, r, N, omega_wheel, V, ct):
    """r·μ(s, w)·N of one wheel with law index ``law`` at wheel speed ``omega_wheel`` and vehicle speed
    ``V`` (``models.contact``; ``ct`` a ``ContactTables``)."""
    V_reg = speed_reg(V, ct.v_min)
    w = r * omega_wheel - V
    # the law's coefficients as a tuple: no array view (and its reference counting) per call
    c = coefficient_row(ct.coeffs, law)
    return r * N * mu_reg(ct.kinds[law], w / V_reg, w, c, ct.s_reg, V_reg)


@njit(inline="always")
def law_creep_torque(kind, c, r, N, omega_wheel, V, s_reg, v_min):
    """:func:`wheel_creep_torque` for a law given by its ``kind`` and coefficient tuple ``c`` (no table): the
    specialised kernels pass ``kind`` as a compile-time constant, so only that law is compiled in. The
    same operations in the same order as :func:`wheel_creep_torque` (bit-identical)."""
    V_reg = speed_reg(V, v_min)
    w = r * omega_wheel - V
    return r * N * mu_reg(kind, w / V_reg, w, c, s_reg, V_reg)


def _make_vectors(stamp, cache):
    """The compiled (mu_vector, creep_torque_vector) under ``stamp`` (in their closures: numba's cache key)."""

    @njit(cache=cache)
    def mu_vector_(kind, s, w, c):
        stamp  # a closure cell: part of numba's cache key (models.numba_cache)
        out = np.empty(s.shape[0])
        for i in range(s.shape[0]):
            out[i] = mu(kind, s[i], w[i], c)
        return out

    @njit(cache=cache)
    def creep_torque_vector_(side, omega_wheel, V, x, ct):
        stamp  # a closure cell: part of numba's cache key
        out = np.empty(omega_wheel.shape[0])
        for i in range(omega_wheel.shape[0]):
            if side == 0:
                law = law_at(x[i], ct.law_l, ct.seg_start, ct.seg_end, ct.seg_law_l)
                out[i] = wheel_creep_torque(law, ct.r_l, ct.N_l, omega_wheel[i], V[i], ct)
            else:
                law = law_at(x[i], ct.law_r, ct.seg_start, ct.seg_end, ct.seg_law_r)
                out[i] = wheel_creep_torque(law, ct.r_r, ct.N_r, omega_wheel[i], V[i], ct)
        return out
    return mu_vector_, creep_torque_vector_


_VECTORS = {}  # source stamp (the files' and the registry's) -> the compiled (mu_vector, creep_torque_vector)


def _vectors():
    """The compiled array functions for the sources and the registry as they are now: with the package's laws
    alone they use numba's disk cache (keyed by the source stamp); with a law registered at run time they
    compile without it."""
    stamp = numba_cache.source_stamp()
    kernels = _VECTORS.get(stamp)
    if kernels is None:
        kernels = _VECTORS[stamp] = _make_vectors(stamp, not adhesion.registered_laws())
    return kernels


def mu_vector(kind, s, w, c):
    """μ of the law ``kind`` with coefficients ``c`` over arrays of creep ``s`` and slip velocity ``w``
    (compiled; ``c`` zero-padded to the tables' width, as every law's code is typed with it)."""
    c = tuple(float(v) for v in c) + (0.0,) * (N_COEFFS - len(c))
    return _vectors()[0](kind, s, w, c)


def creep_torque_vector(side, omega_wheel, V, x, ct):
    """The instantaneous creep torque r·μ·N [Nm] of wheel ``side`` (0 left, 1 right) over arrays of its
    speed, the vehicle speed and position (compiled)."""
    return _vectors()[1](side, omega_wheel, V, x, ct)
