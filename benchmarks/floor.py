"""A hand-written numba RK4 of the reference model's equations: the floor the package's kernel is measured
against (``bench_reference.py``). Not part of the package and not used by it.

Everything is written out here, once more, by hand: the four-mass drivetrain through its twists (the sparse
K and C, no matrix), Park's motor equations with the inverse inductance's three entries, Eq. (4) or
Polach's law for both wheels inline, and only the states the case needs (12 + the energy, plus 2 creep
torques with relaxation, plus x and V with the vehicle). The law and the features are closure constants.
Under FOC the controller is the package's compiled one (``models.compiled.foc``/``traction``, which is not
the right-hand side), the averaged inverter's held voltage is the stator voltage.
"""
import math

import numpy as np
from numba import njit

from models.compiled import foc as _foc, traction as _traction


def make_floor(law_kind, relax, vehicle, reg, foc):
    """A floor kernel ``run(n_steps, h, stride, out, y, P, c_l, c_r, ...)`` for one law kind (0: Eq. 4,
    1: Polach, both wheels), the features as booleans."""
    EQ4 = law_kind == 0
    RELAX, VEH, REG, FOC = bool(relax), bool(vehicle), bool(reg), bool(foc)

    @njit(inline="always")
    def mu(s, w, c):
        x = abs(s)
        if EQ4:
            m = 0.3 * (c[0] + math.exp(-x) + 0.5 * math.tanh(c[1] * x) + c[2] * math.atan(c[3] * x)
                       + math.exp(c[4] * x))
        else:
            mu_w = c[0] * ((1.0 - c[1]) * math.exp(-c[2] * abs(w)) + c[1])
            eps = c[5] * x / mu_w
            ka = c[3] * eps
            m = (2.0 * mu_w / math.pi) * (ka / (1.0 + ka * ka) + math.atan(c[4] * eps))
        return m if s >= 0.0 else -m

    @njit(inline="always")
    def creep(r, N, om, V, c, s_reg, v_min):
        Vr = max(abs(V), v_min)
        w = r * om - V
        s = w / Vr
        if REG and abs(s) < s_reg:
            return r * N * mu(s_reg, s_reg * Vr, c) * (s / s_reg)
        return r * N * mu(s, w, c)

    @njit(inline="always")
    def rhs(ua, ub, y, dy, P, cl, cr):
        # P: k1 k2 k3 c1 c2 c3 chi 1/I0..1/I3 | Rs Rr p M Lrr g_s g_m g_r | r_l r_r N_l N_r V0 L s_reg v_min m_v a b c
        k1, k2, k3, c1, c2, c3, chi = P[0], P[1], P[2], P[3], P[4], P[5], P[6]
        ia, ib, ird, irq = y[8], y[9], y[10], y[11]
        om0 = y[4]
        V = y[15] if VEH else P[22]
        Tl = creep(P[18], P[20], y[6], V, cl, P[24], P[25])
        Tr = creep(P[19], P[21], y[7], V, cr, P[24], P[25])
        if RELAX:
            rate = max(abs(V), P[25]) / P[23]
            dy[12] = rate * (Tl - y[12])
            dy[13] = rate * (Tr - y[13])
            Tl = y[12]
            Tr = y[13]
        Tm = P[13] * P[14] * (ib * ird - ia * irq)
        f1 = k1 * (y[0] - y[1]) + c1 * (om0 - y[5])
        f2 = k2 * (y[2] - chi * y[1]) + c2 * (y[6] - chi * y[5])
        f3 = k3 * (y[3] - chi * y[1]) + c3 * (y[7] - chi * y[5])
        dy[0] = om0
        dy[1] = y[5]
        dy[2] = y[6]
        dy[3] = y[7]
        dy[4] = P[7] * (Tm - f1)
        dy[5] = P[8] * (f1 + chi * (f2 + f3))
        dy[6] = P[9] * (-f2 - Tl)
        dy[7] = P[10] * (-f3 - Tr)
        pw = P[13] * om0
        M, Lrr = P[14], P[15]
        r1 = ua - P[11] * ia
        r2 = ub - P[11] * ib
        r3 = -(M * pw * ib + P[12] * ird + pw * Lrr * irq)
        r4 = M * pw * ia + pw * Lrr * ird - P[12] * irq
        gs, gm, gr = P[16], P[17], P[26]
        dy[8] = gs * r1 - gm * r3
        dy[9] = gs * r2 - gm * r4
        dy[10] = gr * r3 - gm * r1
        dy[11] = gr * r4 - gm * r2
        if VEH:
            sat = min(1.0, max(-1.0, V / P[25]))
            dy[14] = V
            dy[15] = (Tl / P[18] + Tr / P[19] - (P[28] * sat + P[29] * V + P[30] * V * abs(V))) / P[27]
        dy[16] = ua * ia + ub * ib

    @njit
    def run(n_steps, h, stride, out, y, P, cl, cr, u_amp, w_e, n_sub, cp, fstate, fout, tp, tstate, tout, hold):
        n = 17
        k1 = np.zeros(n)
        k2 = np.zeros(n)
        k3 = np.zeros(n)
        k4 = np.zeros(n)
        tmp = np.zeros(n)
        half = 0.5 * h
        row = 0
        for s in range(n_steps):
            t = s * h
            if FOC:
                if s % n_sub == 0:
                    _traction(tstate, tp, P[6] * y[4], y[15] if VEH else P[22], tout)
                    _foc(fstate, cp, y[8], y[9], y[4], tout[0], fout)
                    hold[0] = fout[0]
                    hold[1] = fout[1]
                ua0 = ua1 = ua2 = hold[0]
                ub0 = ub1 = ub2 = hold[1]
            else:
                ua0 = u_amp * math.cos(w_e * t)
                ub0 = u_amp * math.sin(w_e * t)
                ua1 = u_amp * math.cos(w_e * (t + half))
                ub1 = u_amp * math.sin(w_e * (t + half))
                ua2 = u_amp * math.cos(w_e * (t + h))
                ub2 = u_amp * math.sin(w_e * (t + h))
            rhs(ua0, ub0, y, k1, P, cl, cr)
            for i in range(n):
                tmp[i] = y[i] + half * k1[i]
            rhs(ua1, ub1, tmp, k2, P, cl, cr)
            for i in range(n):
                tmp[i] = y[i] + half * k2[i]
            rhs(ua1, ub1, tmp, k3, P, cl, cr)
            for i in range(n):
                tmp[i] = y[i] + h * k3[i]
            rhs(ua2, ub2, tmp, k4, P, cl, cr)
            for i in range(n):
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if (s + 1) % stride == 0:
                for i in range(16):
                    out[row, i] = y[i]
                row += 1
        return row

    return run


def floor_args(params):
    """(P, c_l, c_r, u_amp, ω_e) of ``params`` for a floor kernel."""
    from models.contact import contact_tables
    d, k, ct = params.drivetrain, params.motor.k, contact_tables(params)
    I = [d.I_s, d.I_z + d.chi ** 2 * d.I_g, d.I_kl, d.I_kr]
    P = np.array([d.k1, d.k2, d.k3, d.c1, d.c2, d.c3, d.chi] + [1.0 / v for v in I]
                 + [k.Rs, k.Rr, k.p, k.M, k.Lrr, k.g_s, k.g_m]
                 + [ct.r_l, ct.r_r, ct.N_l, ct.N_r, params.V, ct.relaxation_length, ct.s_reg, ct.v_min, k.g_r,
                    ct.vehicle_mass, ct.res_a, ct.res_b, ct.res_c], dtype=float)
    # P[18] is r_l and P[26] g_r (the layout of rhs above). A tuple, not an array: an array passed to the
    # inlined right-hand side is reference-counted at every call (the same reason the package's kernels take
    # their constants as tuples)
    P = tuple(float(v) for v in P)
    cl = tuple(float(v) for v in ct.coeffs[ct.law_l])
    cr = tuple(float(v) for v in ct.coeffs[ct.law_r])
    return P, cl, cr, k.u_amp, k.omega_e
