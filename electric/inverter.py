"""The two-level inverter between the DC link and the motor: its voltage limit and its carrier-based PWM.

Power-invariant αβ scaling (``electric.motor``): a space vector is ``x = √(2/3)·(x_a + a·x_b + a²·x_c)``.
A two-level inverter with DC link ``u_dc`` and min–max zero-sequence injection (equivalent to space-vector
PWM) reaches a sinusoidal phase voltage of peak ``u_dc/√3`` in its linear range; the space vector's
magnitude is then ``√(3/2)·u_dc/√3 = u_dc/√2``. The hexagon's vertices are at ``√(2/3)·u_dc``. (With
motulator's peak-value scaling the same circle is ``u_dc/√3``.) The controller limits its command to that
circle, scaled by ``modulation_limit`` (:func:`limit_voltage`); ``tests/test_foc.py`` checks the circle
with :func:`pwm_voltage`.

PWM, in the order a modulator works (Holmes & Lipo, "Pulse width modulation for power converters", 2003,
Ch. 6)::

    phase_references     command (u_α, u_β) -> the legs' normalised references m_a, m_b, m_c with the
                         min–max zero sequence                                      (float)
    triangle_carrier     symmetric triangle c(t) ∈ [−1, 1] at f_sw                   (float)
    leg_voltage          a leg at +u_dc/2 where m > c, else −u_dc/2                  (float)
    legs_to_alpha_beta   the three leg voltages -> power-invariant (u_α, u_β); the common mode drops out
                         (arithmetic only: floats or Exudyn symbolic expressions alike)
    pwm_voltage          the four above at time t: the switched stator voltage       (float)
    symbolic_pwm_voltage the same as an Exudyn symbolic expression of t and of the held references

Every function but :func:`symbolic_pwm_voltage` is plain scalar code: numba compiles it into the RK4
kernels (``electric.jitable``), the Exudyn controller calls it from Python. The Exudyn motor function
evaluates the carrier at its own stage times, so the carrier comparison has a symbolic form here too;
its references are :func:`phase_references` of the held command, set at each sample.
"""
from __future__ import annotations

import math

SQRT2 = math.sqrt(2.0)
SQRT3 = math.sqrt(3.0)
SQRT_2_3 = math.sqrt(2.0 / 3.0)


def limit_voltage_flagged(u_x, u_y, u_max):
    """Limit a voltage vector (any frame) to the circle |u| ≤ u_max [V]; returns (u_x, u_y, saturated),
    ``saturated`` 1.0 where the circle cut the vector, else 0.0."""
    mag = math.sqrt(u_x * u_x + u_y * u_y)
    if mag > u_max:
        k = u_max / mag
        return k * u_x, k * u_y, 1.0
    return u_x, u_y, 0.0


def limit_voltage(u_alpha, u_beta, u_max):
    """Limit a voltage vector to the circle |u| ≤ u_max [V]; returns (u_alpha, u_beta)."""
    u_a, u_b, _sat = limit_voltage_flagged(u_alpha, u_beta, u_max)
    return u_a, u_b


def phase_references(u_alpha, u_beta, u_dc):
    """The legs' normalised references (m_a, m_b, m_c) of the command (u_α, u_β) [V, power-invariant]:
    the phase voltages v_a = √(2/3)·u_α, … plus the min–max zero sequence −(max + min)/2, over u_dc/2.
    |m| ≤ 1 while |u| ≤ u_dc/√2 (the linear range)."""
    va = SQRT_2_3 * u_alpha
    vb = SQRT_2_3 * (-0.5 * u_alpha + 0.5 * SQRT3 * u_beta)
    vc = SQRT_2_3 * (-0.5 * u_alpha - 0.5 * SQRT3 * u_beta)
    vmax = max(va, max(vb, vc))
    vmin = min(va, min(vb, vc))
    v0 = -0.5 * (vmax + vmin)
    half = 0.5 * u_dc
    return (va + v0) / half, (vb + v0) / half, (vc + v0) / half


def triangle_carrier(t, f_sw):
    """The symmetric triangle carrier c(t) ∈ [−1, 1] at ``f_sw`` [Hz]: −1 at t = 0 and at every carrier
    period, +1 at the half periods (``t`` ≥ 0 [s])."""
    ph = t * f_sw
    ph -= math.floor(ph)
    return 4.0 * ph - 1.0 if ph < 0.5 else 3.0 - 4.0 * ph


def leg_voltage(m, carrier, u_dc):
    """A leg's voltage against the DC link's mid-point [V]: +u_dc/2 where its reference ``m`` exceeds the
    carrier, else −u_dc/2."""
    half = 0.5 * u_dc
    return half if m > carrier else -half


def legs_to_alpha_beta(s_a, s_b, s_c):
    """Power-invariant (u_α, u_β) [V] of the leg voltages ``s_a, s_b, s_c`` (the common mode drops out).
    Arithmetic only: the legs may be floats or Exudyn symbolic expressions."""
    return SQRT_2_3 * (s_a - 0.5 * (s_b + s_c)), SQRT_2_3 * 0.5 * SQRT3 * (s_b - s_c)


def pwm_voltage(t, u_alpha_cmd, u_beta_cmd, u_dc, f_sw):
    """Switched stator voltage (u_α, u_β) [V] of a two-level inverter at time ``t`` [s].

    Carrier-based space-vector PWM: the command (power-invariant αβ) gives the legs' references with the
    min–max zero sequence (:func:`phase_references`), each leg compares its reference with the triangle
    carrier at ``f_sw`` (:func:`triangle_carrier`, :func:`leg_voltage`), and the legs give the vector
    (:func:`legs_to_alpha_beta`). Averaged over a carrier period with a constant command the result equals
    the command while |u_cmd| ≤ u_dc/√2 (beyond, the legs clip). Plain scalar code; an RK4 integrator may
    call it at its stage times.
    """
    m_a, m_b, m_c = phase_references(u_alpha_cmd, u_beta_cmd, u_dc)
    carrier = triangle_carrier(t, f_sw)
    return legs_to_alpha_beta(leg_voltage(m_a, carrier, u_dc), leg_voltage(m_b, carrier, u_dc),
                              leg_voltage(m_c, carrier, u_dc))


def symbolic_pwm_voltage(t, m_a, m_b, m_c, u_dc, f_sw, sym):
    """:func:`pwm_voltage` as symbolic expressions (u_α, u_β) of the symbolic time ``t`` and the legs'
    references ``m_a, m_b, m_c`` (symbolic reals holding :func:`phase_references` of the held command).
    ``sym`` is ``exudyn.symbolic`` (its ``mod``, ``IfThenElse`` and ``Real``); this module imports no
    Exudyn. The carrier and the comparison are :func:`triangle_carrier` and :func:`leg_voltage` in
    symbolic form (for t ≥ 0, mod(x, 1) = x − floor(x) exactly), the transform is the same function."""
    ph = sym.mod(f_sw * t, 1.0)
    carrier = sym.IfThenElse(ph < 0.5, 4.0 * ph - 1.0, 3.0 - 4.0 * ph)
    high, low = sym.Real(0.5 * u_dc), sym.Real(-0.5 * u_dc)
    return legs_to_alpha_beta(sym.IfThenElse(m_a > carrier, high, low), sym.IfThenElse(m_b > carrier, high, low),
                              sym.IfThenElse(m_c > carrier, high, low))


#: the functions above that numba-compiled code calls (``electric.jitable`` registers them)
HOT_PATH = (limit_voltage_flagged, phase_references, triangle_carrier, leg_voltage, legs_to_alpha_beta)
