"""The machine's torque envelope under rotor-flux-oriented control: the voltage-limited maximum-torque law.

At mechanical rotor speed ω the most torque the induction machine gives in steady state, with the stator
current within ``i_max``, the voltage within ``u_lim`` and the rotor flux within ``psi_max`` (the nominal flux
reference), Rs and the slip included. Below base speed it is the current-limited torque at nominal flux;
above it the flux falls with the voltage limit. Used at set-up (tables, pre-run checks, the tractive-effort
curve), not per step: plain Python scalar code.

Steady state in the rotor-flux frame (power-invariant αβ scaling, ``electric.motor``; the machine quantities
of ``electric.current_control``: M = 3/2·Lm, Lss = Ls + Lm/2, Lrr = Lr + Lm/2, L_σ = Lss − M²/Lrr,
α_r = Rr/Lrr)::

    ψ_r = M·i_d                         (0 < ψ_r ≤ psi_max)
    ω_s = p·ω + ω_r,  ω_r = α_r·i_q/i_d  (stator frequency = electrical rotor speed + slip frequency)
    u_d = Rs·i_d − ω_s·L_σ·i_q
    u_q = Rs·i_q + ω_s·Lss·i_d
    T   = p·(M²/Lrr)·i_d·i_q

maximise sign·T subject to i_d² + i_q² ≤ i_max², |u| ≤ u_lim, ψ_r ≤ psi_max.

The method (exact, no iteration on a grid). At a fixed slip frequency ω_r everything is linear in i_d:
i_q = (ω_r/α_r)·i_d, |i| = i_d·√(1 + (ω_r/α_r)²), |u| = i_d·√P(ω_r) with
P = (Rs − ω_s·L_σ·ω_r/α_r)² + (Rs·ω_r/α_r + ω_s·Lss)², a quartic in ω_r; and T = p·M²/(Lrr·α_r)·ω_r·i_d².
So for each slip the largest i_d is the least of three bounds, psi_max/M, i_max/√(1 + (ω_r/α_r)²) and
u_lim/√P, and the torque is a function of the slip alone, T(ω_r) = K·ω_r·min(bounds)². It vanishes at
ω_r → 0 and ω_r → ∞, so its maximum is either a stationary point of one bound's piece (the current piece at
ω_r = α_r, i_d = i_q; the voltage piece where P = ω_r·dP/dω_r, the breakdown slip) or a kink where two
bounds cross (flux = current, flux = voltage, current = voltage). Each of these is the root of a polynomial
of degree ≤ 4 in ω_r; all real roots are found (isolated between the roots of the derivative, recursively,
then bisected to machine precision), T is evaluated at every candidate and the largest is taken.

The regions (Kim & Sul 1997, below) are named by the active limits at the optimum:

- ``"current"``: the current limit only (below base speed: nominal flux, or i_d = i_q if the current
  limit is below √2 × the magnetising current); T flat in ω.
- ``"power"``: current and voltage limits both (the flux falls ≈ 1/ω): T·ω ≈ constant.
- ``"voltage"``: the voltage limit only (the breakdown-torque limit; with Rs neglected i_q/i_d = Lss/L_σ and
  T ∝ u_lim²/ω²).

With Rs = 0 and the slip's share of ω_s neglected, the closed forms of S.-H. Kim and S.-K. Sul, "Voltage
control strategy for maximum torque operation of an induction machine in the field-weakening region",
IEEE Trans. Ind. Electron. 44(4), 1997, pp. 512–518: region II (both limits)
``i_d² = (u_lim²/ω_s² − L_σ²·i_max²)/(Lss² − L_σ²)``, ``i_q² = i_max² − i_d²``; region III
``i_d = u_lim/(√2·ω_s·Lss)``, ``i_q = u_lim/(√2·ω_s·L_σ)``, ``T = p·(M²/Lrr)·u_lim²/(2·ω_s²·Lss·L_σ)``.
``tests/test_field_weakening.py`` compares with them and with a brute-force search over (i_d, i_q).
"""
from __future__ import annotations

import math
from typing import NamedTuple

from .bisection import bisection
from .machine import machine_constants

#: relative margin within which a limit counts as active at the optimum (region naming)
ACTIVE_TOL = 1e-12

REGIONS = ("current", "power", "voltage")


class EnvelopePoint(NamedTuple):
    """The maximum-torque steady state at one speed (rotor-flux frame, power-invariant scaling)."""

    T: float        # torque [Nm], signed (negative for sign = -1)
    i_d: float      # flux-producing current [A]
    i_q: float      # torque-producing current [A]
    psi_r: float    # rotor flux M·i_d [Vs]
    omega_s: float  # stator (electrical) frequency p·ω + slip [rad/s]
    u: float        # stator voltage magnitude |u| [V]
    region: str     # "current", "power" or "voltage": the active limits (module docstring)


# ------------------------------------------------------------------------------------------------
# Real polynomials, coefficients lowest power first
# ------------------------------------------------------------------------------------------------
def _poly_mul(a, b):
    out = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def _poly_add(a, b):
    n = max(len(a), len(b))
    return [(a[i] if i < len(a) else 0.0) + (b[i] if i < len(b) else 0.0) for i in range(n)]


def _poly_eval(c, x):
    y = 0.0
    for coef in reversed(c):
        y = y * x + coef
    return y


def _poly_trim(c):
    c = list(c)
    while len(c) > 1 and c[-1] == 0.0:
        c.pop()
    return c


def poly_real_roots(c, lo, hi):
    """The real roots of the polynomial ``c`` (lowest power first) in [lo, hi], sorted, and the roots of
    its derivative there (``(roots, critical_points)``). Between consecutive critical points the polynomial
    is monotone, so each sign change holds exactly one root, found by bisection."""
    c = _poly_trim(c)
    n = len(c) - 1
    if n <= 0:
        return [], []
    if n == 1:
        r = -c[0] / c[1]
        return ([r] if lo <= r <= hi else []), []
    dc = [k * c[k] for k in range(1, n + 1)]
    crit, _ = poly_real_roots(dc, lo, hi)
    points = [lo] + crit + [hi]
    roots = []
    f = lambda x: _poly_eval(c, x)  # noqa: E731
    for x0, x1 in zip(points[:-1], points[1:]):
        f0, f1 = f(x0), f(x1)
        if f0 == 0.0:
            roots.append(x0)
        elif f0 * f1 < 0.0:
            roots.append(bisection(f, x0, x1, "a root of the polynomial", f_lo=f0, f_hi=f1))  # to rounding
    if f(hi) == 0.0:
        roots.append(hi)
    return sorted(set(roots)), crit


# ------------------------------------------------------------------------------------------------
# The envelope
# ------------------------------------------------------------------------------------------------
def _check_limits(u_lim, i_max, psi_max, omega_motor, sign):
    for name, value in (("u_lim", u_lim), ("i_max", i_max)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
            raise ValueError(f"max_torque_point: {name} = {value!r} must be a finite number > 0")
    if not (isinstance(psi_max, (int, float)) and psi_max > 0.0 and not math.isnan(psi_max)):
        raise ValueError(f"max_torque_point: psi_max = {psi_max!r} Vs must be > 0 (math.inf: no flux limit)")
    if not (isinstance(omega_motor, (int, float)) and math.isfinite(omega_motor)):
        raise ValueError(f"max_torque_point: omega_motor = {omega_motor!r} rad/s must be a finite number")
    if sign not in (1.0, -1.0):
        raise ValueError(f"max_torque_point: sign = {sign!r} must be 1.0 (motoring torque) or -1.0 (braking)")


class _SlipForm:
    """The steady state as a function of the slip frequency ω_r (module docstring): the three bounds on
    i_d and the torque K·ω_r·i_d²."""

    def __init__(self, motor, u_lim, i_max, psi_max, omega_motor):
        p, M, Lss, Lrr, L_sigma, _R, _k_r, alpha_r = machine_constants(motor)
        self.Rs, self.M, self.Lss, self.L_sigma, self.a = motor.Rs, M, Lss, L_sigma, alpha_r
        self.W = p * omega_motor               # electrical rotor speed p·ω [rad/s]
        self.K = p * M * M / (Lrr * alpha_r)   # T = K·ω_r·i_d²
        self.u_lim, self.i_max = u_lim, i_max
        self.i_d_flux = psi_max / M            # inf without a flux limit

    def voltage_per_amp(self, w):
        """(u_d/i_d, u_q/i_d) [Ω] at slip w."""
        ws = self.W + w
        r = w / self.a  # i_q/i_d
        return self.Rs - ws * self.L_sigma * r, self.Rs * r + ws * self.Lss

    def bounds(self, w):
        """(flux, current, voltage) bounds on i_d [A] at slip w."""
        z = math.hypot(*self.voltage_per_amp(w))
        r = w / self.a
        # z = 0 only with Rs = 0 at ω_s = 0 (braking at slip −p·ω): no voltage needed
        return self.i_d_flux, self.i_max / math.sqrt(1.0 + r * r), self.u_lim / z if z > 0.0 else math.inf

    def P(self):
        """(u/i_d)² as a polynomial in w."""
        A = [self.Rs, -self.L_sigma * self.W / self.a, -self.L_sigma / self.a]
        B = [self.Lss * self.W, self.Rs / self.a + self.Lss]
        return _poly_add(_poly_mul(A, A), _poly_mul(B, B))

    def candidates(self, sign):
        """Slips (signed like the torque) where the maximum may lie: stationary points and kinks."""
        P = self.P()
        a2 = self.a * self.a
        equations = [
            [c * (1 - k) for k, c in enumerate(P)],                       # d(w/P)/dw = 0: breakdown slip
            _poly_add(P, [-(self.u_lim / self.i_max) ** 2, 0.0,          # current bound = voltage bound
                          -(self.u_lim / self.i_max) ** 2 / a2]),
        ]
        found = [sign * self.a]                                           # current piece: i_d = i_q
        if math.isfinite(self.i_d_flux):
            equations.append(_poly_add(P, [-(self.u_lim / self.i_d_flux) ** 2]))  # flux = voltage
            ratio = self.i_max / self.i_d_flux
            if ratio > 1.0:
                found.append(sign * self.a * math.sqrt(ratio * ratio - 1.0))      # flux = current
        for c in equations:
            c = _poly_trim(c)
            # Cauchy's bound on the roots' magnitude
            bound = 1.0 + max(abs(x / c[-1]) for x in c[:-1]) if len(c) > 1 else 1.0
            lo, hi = (0.0, bound) if sign > 0 else (-bound, 0.0)
            roots, crit = poly_real_roots(c, lo, hi)
            found.extend(roots + crit)
        return [w for w in found if sign * w > 0.0 and math.isfinite(w)]


def max_torque_point(motor, u_lim, i_max, psi_max, omega_motor, sign=1.0) -> EnvelopePoint:
    """The most torque [Nm] of ``motor`` (an :class:`~electric.motor.InductionMotor`) in steady state at
    mechanical rotor speed ``omega_motor`` [rad/s], with |i_s| ≤ ``i_max`` [A], |u| ≤ ``u_lim`` [V] (both
    power-invariant magnitudes) and 0 < ψ_r ≤ ``psi_max`` [Vs] (``math.inf``: no flux limit), Rs and the slip
    included; ``sign = -1.0``: the most braking torque (T < 0). The method and the regions: module docstring.
    """
    sign = float(sign)
    _check_limits(u_lim, i_max, psi_max, omega_motor, sign)
    form = _SlipForm(motor, float(u_lim), float(i_max), float(psi_max), float(omega_motor))
    best_w, best_T = 0.0, -1.0
    for w in form.candidates(sign):
        i_d = min(form.bounds(w))
        T_abs = form.K * abs(w) * i_d * i_d
        if T_abs > best_T:
            best_w, best_T = w, T_abs
    b_flux, b_cur, b_volt = form.bounds(best_w)
    i_d = min(b_flux, b_cur, b_volt)
    current = b_cur <= i_d * (1.0 + ACTIVE_TOL)
    voltage = b_volt <= i_d * (1.0 + ACTIVE_TOL)
    region = "power" if current and voltage else ("current" if current else "voltage")
    zd, zq = form.voltage_per_amp(best_w)
    return EnvelopePoint(T=sign * best_T, i_d=i_d, i_q=i_d * best_w / form.a, psi_r=form.M * i_d,
                         omega_s=form.W + best_w, u=i_d * math.hypot(zd, zq), region=region)


def envelope_point(motor, supply, omega_motor, sign=1.0) -> EnvelopePoint:
    """:func:`max_torque_point` with the limits of a :class:`~electric.supply.SupplyFOC`: ``u_max``,
    ``i_max`` and the nominal flux ``psi_r_ref``."""
    return max_torque_point(motor, supply.u_max, supply.i_max, supply.psi_r_ref, omega_motor, sign)


def torque_envelope(motor, supply, omega_motor, sign=1.0) -> float:
    """The machine's torque envelope [Nm, signed like ``sign``] at ``omega_motor`` [rad/s] with the supply's
    limits (:func:`envelope_point`)."""
    return envelope_point(motor, supply, omega_motor, sign).T


def max_speed_for_torque(motor, supply, T) -> float:
    """The highest forward speed ω ≥ 0 [rad/s] at which the machine can still deliver the torque ``T`` [Nm]
    (T > 0 motoring, T < 0 braking) within the supply's limits; ``math.inf`` for T = 0.

    Running in reverse is the mirror image (ω → −ω, T → −T). The envelope is scanned at 0 and on speeds
    doubling from 1 rad/s; the first interval where it drops below |T| after reaching it is bisected to
    1e-12 relative. (Motoring, the envelope does not rise with speed: the voltage the same currents need
    rises with ω, so the feasible set shrinks. Braking, it may rise slightly with speed near standstill,
    where Rs helps, which is why the scan starts wherever |T| is first reached.)
    ValueError when |T| exceeds the envelope at every speed scanned.
    """
    if not (isinstance(T, (int, float)) and math.isfinite(T)):
        raise ValueError(f"max_speed_for_torque: T = {T!r} Nm must be a finite number")
    if T == 0.0:
        return math.inf
    sign = 1.0 if T > 0 else -1.0
    need = abs(T)
    reach = lambda w: abs(torque_envelope(motor, supply, w, sign))  # noqa: E731
    speeds = [0.0] + [2.0 ** k for k in range(0, 40)]
    last_ok = None
    for lo, hi in zip(speeds[:-1], speeds[1:]):
        if reach(lo) >= need:
            last_ok = lo
        if last_ok is not None and reach(hi) < need:
            break
    else:
        raise ValueError(f"max_speed_for_torque: T = {T!r} Nm: the machine gives at most "
                         f"{reach(0.0):.6g} Nm at standstill (supply.i_max = {supply.i_max!r} A, "
                         f"psi_r_ref = {supply.psi_r_ref!r} Vs, u_max = {supply.u_max:.6g} V)")
    return bisection(lambda w: -1.0 if reach(w) >= need else 1.0, last_ok, hi,
                     f"max_speed_for_torque: the highest speed for T = {T!r} Nm", f_lo=-1.0, f_hi=1.0,
                     rel_tol=1e-12, max_halvings=None, keep_lo=True)


def fixed_flux_torque(motor, u_lim, i_max, psi, omega_motor, sign=1.0) -> float:
    """The most torque [Nm, signed like ``sign``] at rotor speed ``omega_motor`` [rad/s] with the flux held at
    ``psi`` [Vs] (no field weakening: i_d = ψ/M), |i_s| ≤ ``i_max``, |u| ≤ ``u_lim``: the largest sign·i_q of
    any steady state within the limits. With i_d fixed, |u|² is a quartic in i_q (the slip α_r·i_q/i_d enters
    ω_s), so the feasible i_q are up to two intervals; braking above the no-load speed limit they need not
    hold i_q = 0 (the slip lowers ω_s). 0.0 where no i_q is feasible (the flux cannot be held)."""
    sign = float(sign)
    _check_limits(u_lim, i_max, psi, omega_motor, sign)
    p, M, Lss, Lrr, L_sigma, _R, _k_r, a = machine_constants(motor)
    i_d = psi / M
    if i_d >= i_max:
        raise ValueError(f"fixed_flux_torque: the magnetising current psi/M = {i_d:.6g} A must be below "
                         f"i_max = {i_max!r} A")
    W, Rs = p * omega_motor, motor.Rs
    # u_d, u_q as polynomials in i_q (module docstring's equations at fixed i_d)
    u_d = [Rs * i_d, -W * L_sigma, -a * L_sigma / i_d]
    u_q = [W * Lss * i_d, Rs + a * Lss]
    excess = _poly_add(_poly_add(_poly_mul(u_d, u_d), _poly_mul(u_q, u_q)), [-u_lim * u_lim])
    q_cur = math.sqrt(i_max * i_max - i_d * i_d)
    lo, hi = (0.0, q_cur) if sign > 0 else (-q_cur, 0.0)
    roots, _ = poly_real_roots(excess, lo, hi)
    feasible = roots + [q for q in (lo, hi) if _poly_eval(excess, q) <= 0.0]  # the roots are on the boundary
    if not feasible:
        return 0.0
    i_q = max(feasible, key=lambda q: sign * q)
    return p * M * M / Lrr * i_d * i_q


def envelope_table(motor, supply, speeds) -> str:
    """A Markdown table of the envelope (motoring and braking) at ``speeds`` [rad/s], as docs/foc.md shows it."""
    lines = ["| ω [rad/s] | region | T [Nm] | T·ω [kW] | ψ_r [Vs] | i_d [A] | i_q [A] | ω_s [rad/s] | \\|u\\| [V] "
             "| braking T [Nm] | braking region |", "|" + "---|" * 11]
    for omega in speeds:
        a = envelope_point(motor, supply, omega)
        b = envelope_point(motor, supply, omega, -1.0)
        lines.append(f"| {omega:.5g} | {a.region} | {a.T:.1f} | {a.T * omega / 1e3:.1f} | {a.psi_r:.4f} | {a.i_d:.2f} "
                     f"| {a.i_q:.2f} | {a.omega_s:.2f} | {a.u:.1f} | {b.T:.1f} | {b.region} |")
    return "\n".join(lines)


def main() -> None:
    """``python -m electric.field_weakening``: the envelope of the paper's motor with the FOC defaults."""
    from .motor import InductionMotor
    from .supply import SupplyFOC
    motor, supply = InductionMotor(), SupplyFOC()
    T_flat = torque_envelope(motor, supply, 0.0)
    base = max_speed_for_torque(motor, supply, T_flat)
    print(f"u_max = {supply.u_max:.2f} V, i_max = {supply.i_max:g} A, psi_r_ref = {supply.psi_r_ref:g} Vs: "
          f"{T_flat:.1f} Nm to the base speed {base:.3f} rad/s")
    print(envelope_table(motor, supply, [0.0, 50.0, base, 94.0, 150.0, 200.0, 300.0, 400.0, 600.0, 1000.0]))


if __name__ == "__main__":
    main()
