"""Main-flux saturation of the induction motor (``[motor] saturation = "curve"``), from a magnetising curve.

The form is the one of Levi's "unified approach" (E. Levi, "A unified approach to main flux saturation
modelling in d-q induction machine models", IEEE Trans. Energy Conversion 10(3), 1995; and P. Vas,
"Simulation and Analysis of Electric Machines", Oxford 1992, ch. on saturated machines; both cited from
knowledge, not checked): only the main (magnetising) flux saturates, the leakage inductances stay
constant, and the main flux is aligned with the magnetising current,

    i_m = i_s + i_r,   ψ_m = f(|i_m|)·i_m/|i_m|,   ψ_s = L_σs·i_s + ψ_m,   ψ_r = L_σr·i_r + ψ_m,

in the power-invariant αβ frame of ``electric.motor`` (the rotor quantities are in that stationary frame
too), with L_σs = Ls − Lm and L_σr = Lr − Lm (the αβ leakages: Lss − 3/2·Lm, Lrr − 3/2·Lm) and f the
magnetising curve through the linear main inductance M = 3/2·Lm at low current. Along i_m the main flux
changes with the dynamic (incremental) inductance L_d = df/d|i_m|, across it with the secant one
L_m = f/|i_m|: dψ_m/dt = [L_m·I + (L_d − L_m)·e·eᵀ]·di_m/dt, e = i_m/|i_m| (the cross-saturation of
Levi's current-state model). The states stay the four currents; Eq. (5) becomes

    L_σs·di_s/dt + dψ_m/dt = u − Rs·i_s,   L_σr·di_r/dt + dψ_m/dt = −Rr·i_r + j·p·ω·ψ_r,

solved in closed form (no matrix inverse): with w = (u − Rs·i_s)/L_σs + (−Rr·i_r + j·p·ω·ψ_r)/L_σr and
g = 1/L_σs + 1/L_σr, dψ_m/dt = K_m·w + (K_d − K_m)·e·(e·w), K = L/(1 + g·L) for L_m and L_d; then
di_s/dt and di_r/dt follow from their own rows. The torque is p·L_m·(i_β^s·i_d^r − i_α^s·i_q^r)
(ψ_s × i_s with the leakage flux parallel to i_s). With f = M·|i_m| every line is today's Eq. (5).

The curve is a table of (|i_m|, |ψ_m|) points from (0, 0), interpolated by the monotone piecewise-cubic
Hermite interpolant of Fritsch and Carlson (SIAM J. Numer. Anal. 17, 1980), node slopes by the weighted
harmonic mean of Fritsch and Butland, written here: C¹, so L_d is continuous; monotone data give a
monotone curve. The slope at zero is M (the linear inductance), the slope at the last point that of the
last segment, and beyond the last point the curve goes on straight with it. The tables are padded to
:data:`N_CURVE` entries so that every motor's constants have one numba type.

:func:`saturated_didt`, :func:`main_flux` and :func:`secant_inductance` are plain scalar code: numba
compiles them into the kernels (``electric.jitable`` registers :data:`HOT_PATH`), the Exudyn ``ode1`` form
calls them from Python, and ``models.exudyn_drive.motor`` writes the same operations as a symbolic function.
"""
from __future__ import annotations

import math

from .bisection import bisection

#: the most points a magnetising curve may have (beside the origin); the tables are padded to N_CURVE + 1
N_CURVE = 11
#: the first point's secant inductance may differ from the linear one by this fraction
LINEAR_TOLERANCE = 1e-3


def curve_nodes(M, currents, fluxes):
    """(n, x, y, d) of the magnetising curve ``currents`` [A], ``fluxes`` [Vs] (the points after the origin)
    through the linear inductance ``M`` [H]: the node count n (the origin included), the nodes' currents,
    fluxes and slopes as tuples of N_CURVE + 1 floats (zero-padded). Raises ValueError naming the bad
    value and what is allowed."""
    where = "motor.i_m_curve / motor.psi_m_curve"
    if len(currents) != len(fluxes):
        raise ValueError(f"{where}: {len(currents)} currents but {len(fluxes)} fluxes: give one flux per current")
    if not 1 <= len(currents) <= N_CURVE:
        raise ValueError(f"{where}: {len(currents)} points: allowed 1 to {N_CURVE} points (|i_m| [A], |ψ_m| [Vs]) "
                         f"after the origin")
    x = [0.0] + [float(v) for v in currents]
    y = [0.0] + [float(v) for v in fluxes]
    for k in range(1, len(x)):
        if not (math.isfinite(x[k]) and math.isfinite(y[k])):
            raise ValueError(f"{where}: point {k} ({x[k]!r} A, {y[k]!r} Vs) is not finite")
        if not x[k] > x[k - 1]:
            raise ValueError(f"motor.i_m_curve[{k - 1}] = {x[k]!r} A after {x[k - 1]!r} A: the currents "
                             f"must rise strictly from 0 (a magnetising curve is monotonic)")
        if not y[k] > y[k - 1]:
            raise ValueError(f"motor.psi_m_curve[{k - 1}] = {y[k]!r} Vs after {y[k - 1]!r} Vs: the flux must "
                             f"rise strictly with the current from 0 (a magnetising curve is monotonic)")
    L_first = y[1] / x[1]
    if abs(L_first / M - 1.0) > LINEAR_TOLERANCE:
        raise ValueError(f"motor.psi_m_curve[0]/i_m_curve[0] = {y[1]!r}/{x[1]!r} = {L_first:.6g} H: "
                         f"the curve must pass through the linear main inductance 3/2·Lm = {M:.6g} H at low current "
                         f"(its first point on ψ = 3/2·Lm·i within {LINEAR_TOLERANCE:.0e}); move the first point "
                         f"into the linear part or set motor.Lm to the curve's initial slope")
    s = [(y[k + 1] - y[k]) / (x[k + 1] - x[k]) for k in range(len(x) - 1)]
    d = [M]
    for k in range(1, len(x) - 1):  # Fritsch–Butland: the weighted harmonic mean of the two secants
        h0, h1 = x[k] - x[k - 1], x[k + 1] - x[k]
        w1, w2 = 2.0 * h1 + h0, h1 + 2.0 * h0
        d.append((w1 + w2) / (w1 / s[k - 1] + w2 / s[k]))
    d.append(s[-1])
    pad = [0.0] * (N_CURVE + 1 - len(x))
    return len(x), tuple(x + pad), tuple(y + pad), tuple(d + pad)


def main_flux(i_m, n, x, y, d):
    """(f, L_m, L_d): the main flux |ψ_m| [Vs], the secant and the dynamic inductance [H] at |i_m| = ``i_m``
    [A] of the curve ``(n, x, y, d)`` (:func:`curve_nodes`). In the first segment L_m is the Hermite
    cubic divided through by i_m in closed form, so L_m(0) = M exactly."""
    last = n - 1
    if i_m >= x[last]:  # beyond the last point: straight on with its slope
        f = y[last] + d[last] * (i_m - x[last])
        return f, f / i_m, d[last]
    k = 0
    while i_m >= x[k + 1]:
        k += 1
    h = x[k + 1] - x[k]
    t = (i_m - x[k]) / h
    t2 = t * t
    dy = y[k + 1] - y[k]
    f_t = (6.0 * t2 - 6.0 * t) * (-dy) / h + (3.0 * t2 - 4.0 * t + 1.0) * d[k] + (3.0 * t2 - 2.0 * t) * d[k + 1]
    if k == 0:  # x0 = y0 = 0: f = t·(…), and f/i_m = (…)/h
        c = (t2 - 2.0 * t + 1.0) * h * d[0] + t * (3.0 - 2.0 * t) * y[1] + t * (t - 1.0) * h * d[1]
        return t * c, c / h, f_t
    t3 = t2 * t
    f = ((2.0 * t3 - 3.0 * t2 + 1.0) * y[k] + (t3 - 2.0 * t2 + t) * h * d[k] + (3.0 * t2 - 2.0 * t3) * y[k + 1]
         + (t3 - t2) * h * d[k + 1])
    return f, f / i_m, f_t


def secant_inductance(i_m_alpha, i_m_beta, k):
    """L_m = |ψ_m|/|i_m| [H] of the motor constants ``k`` at the magnetising current (i_m_alpha, i_m_beta)."""
    return main_flux(math.sqrt(i_m_alpha * i_m_alpha + i_m_beta * i_m_beta), k.sat_n, k.sat_i, k.sat_psi,
                     k.sat_d)[1]


def saturated_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k):
    """di/dt of the four currents with main-flux saturation (the module docstring) [A/s]; the arguments are
    ``electric.motor.park_didt``'s. Scalars only, nothing allocated."""
    ima = i_s_alpha + i_r_d
    imb = i_s_beta + i_r_q
    im2 = ima * ima + imb * imb
    _, L_m, L_d = main_flux(math.sqrt(im2), k.sat_n, k.sat_i, k.sat_psi, k.sat_d)
    Ls_s = k.L_sigma_s
    Ls_r = k.L_sigma_r
    p_omega = k.p * omega
    # stator and rotor rows' right-hand sides: u − Rs·i_s and −Rr·i_r + j·p·ω·ψ_r
    vs_a = u_alpha - k.Rs * i_s_alpha
    vs_b = u_beta - k.Rs * i_s_beta
    vr_a = -k.Rr * i_r_d - p_omega * (Ls_r * i_r_q + L_m * imb)
    vr_b = -k.Rr * i_r_q + p_omega * (Ls_r * i_r_d + L_m * ima)
    w_a = vs_a / Ls_s + vr_a / Ls_r
    w_b = vs_b / Ls_s + vr_b / Ls_r
    g = k.g_sigma
    K_m = L_m / (1.0 + g * L_m)
    K_d = L_d / (1.0 + g * L_d)
    dpsi_a = K_m * w_a
    dpsi_b = K_m * w_b
    if im2 > 0.0:  # the part along e = i_m/|i_m|: (K_d − K_m)·e·(e·w)
        c = (K_d - K_m) * (ima * w_a + imb * w_b) / im2
        dpsi_a += c * ima
        dpsi_b += c * imb
    return ((vs_a - dpsi_a) / Ls_s, (vs_b - dpsi_b) / Ls_s, (vr_a - dpsi_a) / Ls_r, (vr_b - dpsi_b) / Ls_r)


#: the functions the compiled kernels call (registered with numba by ``electric.jitable``)
HOT_PATH = (main_flux, secant_inductance, saturated_didt)


# -- off the hot path --------------------------------------------------------------------------------------
def main_coenergy_complement(i_m, n, x, y, d):
    """∫₀^ψ i dψ = i_m·f(i_m) − ∫₀^i_m f di [J], the magnetic energy stored in the main field at |i_m|."""
    f = main_flux(i_m, n, x, y, d)[0]
    area = 0.0
    k = 0
    while k < n - 1 and x[k + 1] <= i_m:
        h = x[k + 1] - x[k]
        area += h * (0.5 * (y[k] + y[k + 1]) + h * (d[k] - d[k + 1]) / 12.0)
        k += 1
    if k < n - 1:  # part of segment k: the Hermite basis integrated from 0 to t
        h = x[k + 1] - x[k]
        t = (i_m - x[k]) / h
        t2, t3, t4 = t * t, t * t * t, t * t * t * t
        area += h * ((t - t3 + 0.5 * t4) * y[k] + (0.5 * t2 - 2.0 * t3 / 3.0 + 0.25 * t4) * h * d[k]
                     + (t3 - 0.5 * t4) * y[k + 1] + (0.25 * t4 - t3 / 3.0) * h * d[k + 1])
    else:  # beyond the last point
        area += (i_m - x[k]) * (y[k] + 0.5 * d[k] * (i_m - x[k]))
    return i_m * f - area


def magnetic_energy(currents, k):
    """The field energy [J] of the currents ``(i_s_alpha, i_s_beta, i_r_d, i_r_q)``: ½·L_σs·|i_s|² +
    ½·L_σr·|i_r|² + ∫₀^ψm i dψ."""
    ia, ib, ird, irq = currents
    im = math.hypot(ia + ird, ib + irq)
    return (0.5 * k.L_sigma_s * (ia * ia + ib * ib) + 0.5 * k.L_sigma_r * (ird * ird + irq * irq)
            + main_coenergy_complement(im, k.sat_n, k.sat_i, k.sat_psi, k.sat_d))


def _phasors_at(k, omega_e, slip_w, L_m):
    """(I_s, I_r) of the equivalent circuit with the main inductance ``L_m`` (``InductionMotor``'s)."""
    Lss, Lrr = k.L_sigma_s + L_m, k.L_sigma_r + L_m
    ratio = -1j * slip_w * L_m / (k.Rr + 1j * slip_w * Lrr)
    I_s = complex(k.u_amp) / (k.Rs + 1j * omega_e * Lss + 1j * omega_e * L_m * ratio)
    return I_s, ratio * I_s


def saturated_phasors(k, omega_e, slip_w):
    """Steady-state (I_s, I_r) [A] with saturation: in steady state |i_m| is constant, so the circuit is
    linear with L_m(|I_m|); the |I_m| where the circuit's own |I_s + I_r| equals it is found by bisection
    (the residual falls from positive at 0; 200 halvings of the bracket, to round-off)."""
    def residual(i_m):
        L_m = main_flux(i_m, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[1] if i_m > 0.0 else k.sat_d[0]
        I_s, I_r = _phasors_at(k, omega_e, slip_w, L_m)
        return abs(I_s + I_r) - i_m
    lo, hi = 0.0, max(1.0, abs(k.u_amp / k.Rs))
    while residual(hi) > 0.0:
        hi *= 2.0
    i_m = bisection(lambda i: -1.0 if residual(i) > 0.0 else 1.0, lo, hi,
                    "saturated_phasors: the magnetising current |I_m|", f_lo=-1.0, f_hi=1.0, rel_tol=1e-15)
    return _phasors_at(k, omega_e, slip_w, main_flux(i_m, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[1])


def sync_frame_didt(k, v, currents, omega, omega_e):
    """di/dt in the frame turning at ω_e of the saturated motor: the stationary frame's at t = 0 (the frames
    coincide there) less j·ω_e·i for stator and rotor (``models.steady_state`` linearizes it)."""
    ia, ib, ird, irq = currents
    d0, d1, d2, d3 = saturated_didt(v[0], v[1], ia, ib, ird, irq, omega, k)
    return (d0 + omega_e * ib, d1 - omega_e * ia, d2 + omega_e * irq, d3 - omega_e * ird)


__all__ = ["N_CURVE", "curve_nodes", "main_flux", "secant_inductance", "saturated_didt", "saturated_phasors",
           "magnetic_energy", "main_coenergy_complement", "sync_frame_didt", "HOT_PATH"]
