"""The synchronous-frame model of the drive (``models.steady_state``'s docstring gives its 11 states and
equations): its right-hand side and analytic Jacobian, of which the operating point is an equilibrium
(``models.steady_state_line``) and which ``models.analysis.stability`` linearizes."""
from __future__ import annotations

import math

import numpy as np

from electric.motor import park_torque
from electric.saturation import sync_frame_didt

from .adhesion import law_dmu
from . import gear_mesh
from .contact import (WheelLaws, creep_speed, law_value, origin_slope, regularized_slope, running_resistance,
                      slope_relaxation_length)


STATE_NAMES = ("theta_clutch", "theta_axle_l", "theta_axle_r", "omega_motor", "omega_pinion", "omega_wheel_l",
               "omega_wheel_r", "I_sd", "I_sq", "I_rd", "I_rq")


class SyncFrameModel:
    """The synchronous-frame model of one parameter set: the 11 states of the module docstring, then
    the creep torques T_l, T_r with creep relaxation (``track.relaxation_length > 0``), then the vehicle
    speed V with a vehicle mass. With a vehicle mass the model is taken at the current V: the vehicle's
    acceleration (Σ T_i/r_i − F_res)/m_v is not zero there, but its time scale (seconds and longer) is
    far from the drivetrain's modes, so the linearization at that V is quasi-static (docs/contact.md)."""

    def __init__(self, params):
        d, m, t, veh = params.drivetrain, params.motor, params.track, params.vehicle
        self.params = params
        self.chi = d.chi
        self.J = np.array([d.I_s, d.I_z + d.chi ** 2 * d.I_g, d.I_kl, d.I_kr])
        self.k = (d.k1, d.k2, d.k3)
        self.c = (d.c1, d.c2, d.c3)
        self.V = params.V
        self.wheels = {}
        laws = WheelLaws(params)
        for side in ("l", "r"):
            law = laws.at(side, 0.0)  # the law under the wheel where the run starts
            self.wheels[side] = (params.wheel_radius(side), params.wheel_normal_force(side), law)
        self.r = params.mean_wheel_radius
        self.relax_L = float(t.relaxation_length)
        # relaxation = "slope": L follows the law's slope (models.contact.slope_relaxation_length)
        self.relax_slope = t.relaxation == "slope" and self.relax_L > 0
        self.relax_floor = float(t.relaxation_floor)
        self.s_reg = float(t.creep_regularization)
        self.v_min = float(t.creep_speed_min)
        self.mass = float(veh.mass)
        self.res = (float(veh.resistance_a), float(veh.resistance_b), float(veh.resistance_c))
        self.n = 11 + (2 if self.relax_L > 0 else 0) + (1 if self.mass > 0 else 0)
        self.i_T = 11 if self.relax_L > 0 else None        # index of T_l (T_r follows)
        self.i_V = self.n - 1 if self.mass > 0 else None    # index of V
        # a compliant gear mesh: δ = χφ2 − φ_g and ω_g last, the pinion I_z alone (models.gear_mesh.sync_rhs)
        self.mesh = d if gear_mesh.has_mesh(d) else None
        self.i_mesh = self.n if self.mesh is not None else None
        if self.mesh is not None:
            self.n += 2
            self.J[1] = d.I_z
        self.p = m.pole_pairs
        self.M = 1.5 * m.Lm
        self.Rs, self.Rr = m.Rs, m.Rr
        self.we = m.omega_e
        self.L = np.array(m.inductance_matrix())
        self.Linv = np.linalg.inv(self.L)
        self.v = np.array([math.sqrt(1.5) * m.U, 0.0, 0.0, 0.0])
        self.R = np.diag([m.Rs, m.Rs, m.Rr, m.Rr])
        self.km = m.k  # with main-flux saturation (k.sat_n > 0) the motor rows are electric.saturation's

    def omega_matrix(self, omega1):
        Jr = np.array([[0.0, -1.0], [1.0, 0.0]])
        W = np.zeros((4, 4))
        W[0:2, 0:2] = self.we * Jr
        W[2:4, 2:4] = (self.we - self.p * omega1) * Jr
        return W

    def torque(self, I):
        if self.km.sat_n > 0:
            return park_torque(I[0], I[1], I[2], I[3], self.km)
        return self.p * self.M * (I[1] * I[2] - I[0] * I[3])

    def speed(self, x):
        """The vehicle speed of state ``x``: its state with a vehicle mass, else the constant V."""
        return x[self.i_V] if self.i_V is not None else self.V

    def lag_length(self, omega, side="l", V=None):
        """The creep-force lag's relaxation length [m] of wheel ``side`` at wheel speed ``omega``: L, or with
        ``track.relaxation = "slope"`` L0·max(μ'/μ'_0, φ) (``models.contact``). The Jacobian holds it at
        its value (exact where T = T*, at the operating point: its derivative multiplies T* − T)."""
        if not self.relax_slope:
            return self.relax_L
        r, N, law = self.wheels[side]
        V = self.V if V is None else V
        V_reg = creep_speed(V, self.v_min)
        w = r * omega - V
        mu_s = regularized_slope(law.kind, w / V_reg, w, law.coefficients, self.s_reg, V_reg)
        return slope_relaxation_length(mu_s, self.relax_L, origin_slope(law, self.s_reg), self.relax_floor)

    def creep_torque(self, omega_wheel, side="l", V=None):
        """T* = r_i·μ_i(s_i, w_i)·N_i [Nm] (``models.contact``) at wheel speed ``omega_wheel``."""
        return self.creep_partials(omega_wheel, side, V)[0]

    def creep_partials(self, omega, side="l", V=None):
        """(T*, ∂T*/∂ω_wheel, ∂T*/∂V) of wheel ``side``, analytic (``models.contact``; the slopes from
        ``models.adhesion.law_dmu``)."""
        r, N, law = self.wheels[side]
        V = self.V if V is None else V
        V_reg = creep_speed(V, self.v_min)
        dVreg = (1.0 if V > 0 else -1.0) if abs(V) > self.v_min else 0.0
        w = r * omega - V
        s = w / V_reg
        ds_dw = 1.0 / V_reg                        # ∂s/∂ω = r/V̄, ∂s/∂V = −1/V̄ − s·V̄'/V̄
        ds_dV = -1.0 / V_reg - s * dVreg / V_reg
        c = law.coefficients
        if self.s_reg > 0.0 and -self.s_reg < s < self.s_reg:
            w_r = self.s_reg * V_reg
            mu_r = law_value(law.kind, self.s_reg, w_r, c)
            _, mu_r_w = law_dmu(law.kind, self.s_reg, w_r, c)
            mu = mu_r * s / self.s_reg
            dmu_domega = mu_r / self.s_reg * ds_dw * r
            dmu_dV = mu_r / self.s_reg * ds_dV + s / self.s_reg * mu_r_w * self.s_reg * dVreg
        else:
            mu = law_value(law.kind, s, w, c)
            mu_s, mu_w = law_dmu(law.kind, s, w, c)
            dmu_domega = (mu_s * ds_dw + mu_w) * r
            dmu_dV = mu_s * ds_dV - mu_w
        return r * N * mu, r * N * dmu_domega, r * N * dmu_dV

    def resistance(self, V):
        a, b, c = self.res
        return running_resistance(V, a, b, c, self.v_min)

    def rhs(self, x):
        th_c, th_l, th_r, w1, w2, w3, w4 = x[:7]
        I = x[7:11]
        k1, k2, k3 = self.k
        c1, c2, c3 = self.c
        chi = self.chi
        V = self.speed(x)
        clutch = k1 * th_c + c1 * (w1 - w2)
        axle_l = k2 * th_l + c2 * (chi * w2 - w3)
        axle_r = k3 * th_r + c3 * (chi * w2 - w4)
        Ts_l = self.creep_torque(w3, "l", V)
        Ts_r = self.creep_torque(w4, "r", V)
        f = np.empty(self.n)
        if self.i_T is not None:
            T_l, T_r = x[self.i_T], x[self.i_T + 1]
            V_reg = creep_speed(V, self.v_min)
            f[self.i_T] = V_reg / self.lag_length(w3, "l", V) * (Ts_l - T_l)
            f[self.i_T + 1] = V_reg / self.lag_length(w4, "r", V) * (Ts_r - T_r)
        else:
            T_l, T_r = Ts_l, Ts_r
        f[0] = w1 - w2
        f[1] = chi * w2 - w3
        f[2] = chi * w2 - w4
        f[3] = (self.torque(I) - clutch) / self.J[0]
        f[4] = (clutch - chi * axle_l - chi * axle_r) / self.J[1]
        f[5] = (axle_l - T_l) / self.J[2]
        f[6] = (axle_r - T_r) / self.J[3]
        if self.km.sat_n > 0:
            f[7:11] = sync_frame_didt(self.km, self.v, I, w1, self.we)
        else:
            f[7:11] = self.Linv @ (self.v - (self.R + self.omega_matrix(w1) @ self.L) @ I)
        if self.i_V is not None:
            r_l, r_r = self.wheels["l"][0], self.wheels["r"][0]
            f[self.i_V] = (T_l / r_l + T_r / r_r - self.resistance(V)) / self.mass
        if self.mesh is not None:
            gear_mesh.sync_rhs(self, self.mesh, x, f)
        return f

    def jacobian(self, x, creep_slope=True):
        """Analytic ∂f/∂x. ``creep_slope=False`` drops the creep's dμ terms (to isolate their share)."""
        k1, k2, k3 = self.k
        c1, c2, c3 = self.c
        chi = self.chi
        n = self.n
        Jm = np.zeros((n, n))
        Jm[0, 3], Jm[0, 4] = 1.0, -1.0
        Jm[1, 4], Jm[1, 5] = chi, -1.0
        Jm[2, 4], Jm[2, 6] = chi, -1.0
        # rotor
        I = x[7:11]
        pM = self.p * self.M
        dT = pM * np.array([-I[3], I[2], I[1], -I[0]])
        Jm[3, 0] = -k1 / self.J[0]
        Jm[3, 3] = -c1 / self.J[0]
        Jm[3, 4] = c1 / self.J[0]
        Jm[3, 7:11] = dT / self.J[0]
        # pinion with gear
        Jm[4, 0] = k1 / self.J[1]
        Jm[4, 1] = -chi * k2 / self.J[1]
        Jm[4, 2] = -chi * k3 / self.J[1]
        Jm[4, 3] = c1 / self.J[1]
        Jm[4, 4] = (-c1 - chi * chi * (c2 + c3)) / self.J[1]
        Jm[4, 5] = chi * c2 / self.J[1]
        Jm[4, 6] = chi * c3 / self.J[1]
        V = self.speed(x)
        # wheels: the creep torque T* = r·N·μ(s, w), s = w/V̄, w = r·ω − V, or its lag T
        for j, (row, th, kk, cc, side) in enumerate(((5, 1, k2, c2, "l"), (6, 2, k3, c3, "r"))):
            Jw = self.J[row - 3]
            Jm[row, th] = kk / Jw
            Jm[row, 4] = chi * cc / Jw
            Jm[row, row] = -cc / Jw
            T_star, dT_dw, dT_dV = self.creep_partials(x[row], side, V)
            if not creep_slope:
                dT_dw = dT_dV = 0.0
            r_i = self.wheels[side][0]
            if self.i_T is not None:
                iT = self.i_T + j
                L_j = self.lag_length(x[row], side, V)
                rate = creep_speed(V, self.v_min) / L_j
                Jm[row, iT] = -1.0 / Jw
                Jm[iT, row] = rate * dT_dw
                Jm[iT, iT] = -rate
                if self.i_V is not None:
                    dVreg = (1.0 if V > 0 else -1.0) if abs(V) > self.v_min else 0.0
                    Jm[iT, self.i_V] = rate * dT_dV + dVreg / L_j * (T_star - x[iT])
                    Jm[self.i_V, iT] = 1.0 / (r_i * self.mass)
            else:
                Jm[row, row] -= dT_dw / Jw
                if self.i_V is not None:
                    Jm[row, self.i_V] = -dT_dV / Jw
                    Jm[self.i_V, row] = dT_dw / (r_i * self.mass)
                    Jm[self.i_V, self.i_V] += dT_dV / (r_i * self.mass)
        if self.i_V is not None:
            a, b, c = self.res
            dres = (a / self.v_min if abs(V) < self.v_min else 0.0) + b + 2.0 * c * abs(V)
            Jm[self.i_V, self.i_V] -= dres / self.mass
        # electrical: İ = L⁻¹(v − (R + Ω(ω1)L)I)
        Jm[7:11, 7:11] = -self.Linv @ (self.R + self.omega_matrix(x[3]) @ self.L)
        dW = np.zeros((4, 4))
        dW[2:4, 2:4] = -self.p * np.array([[0.0, -1.0], [1.0, 0.0]])
        Jm[7:11, 3] = -self.Linv @ (dW @ self.L @ I)
        if self.km.sat_n > 0:
            self._saturated_motor_rows(x, Jm)
        if self.mesh is not None:
            gear_mesh.sync_jacobian(self, self.mesh, x, Jm)
        return Jm

    def _saturated_motor_rows(self, x, Jm):
        """With main-flux saturation: the motor's rows (di/dt by the currents and ω1) and the torque's
        derivatives by the currents, by central differences of :meth:`rhs` (the saturated equations,
        electric.saturation); they hold the dynamic inductance along i_m and the secant one across it."""
        for j in (3, 7, 8, 9, 10):
            step = 1e-6 * max(1.0, abs(x[j]))
            up, down = x.copy(), x.copy()
            up[j] += step
            down[j] -= step
            df = (self.rhs(up) - self.rhs(down)) / (2.0 * step)
            Jm[7:11, j] = df[7:11]
            if j != 3:
                Jm[3, j] = df[3]

    def creep_damping(self, omega_wheel, side="l"):
        """d(r·N·μ)/dω_wheel = r²·N·(∂μ/∂s / V̄ + ∂μ/∂w) [Nms/rad]; negative on the falling branch."""
        return self.creep_partials(omega_wheel, side)[1]


__all__ = ["STATE_NAMES", "SyncFrameModel"]
