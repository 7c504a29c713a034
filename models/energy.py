"""Energy balance of a run, from its time series alone.

The electric input ∫p_el dt (Eq. 7) equals the resistive losses, the change in magnetic energy
½iᵀLi (with main-flux saturation the field energy of the magnetising curve), the creep work Σ∫T_creep·ω dt, the damper losses ∫φ̇ᵀCφ̇ dt and the change in kinetic and
elastic energy ½φ̇ᵀIφ̇ + ½φᵀKφ. A wrong sign or factor anywhere in Eqs. (1)–(6) breaks it. With creep
relaxation T_creep is the lagged torque that acts on the wheel, so the balance holds as it stands.

The creep work splits into the contact's dissipation Σ∫T_i·(ω_i − V/r_i) dt and the traction work
∫(Σ T_i/r_i)·V dt done on the vehicle; with a vehicle mass :func:`vehicle_balance` checks that the
traction work equals the vehicle's kinetic energy change plus the running resistance's work, and that
the momentum balance m_v·ΔV = ∫(Σ T_i/r_i − F_res) dt closes.
The integrals use the trapezoidal rule over the samples, so sample at ``output_dt = h`` for a tight
check.
"""
from __future__ import annotations

import numpy as np

from .reference import matrices
from .timeseries import TimeSeries, trapezoid


def energy_balance(ts: TimeSeries, params) -> dict:
    """Terms of the energy balance [J] and the relative residual (input − sum of terms)/input."""
    t = ts.t
    m = params.motor
    phi = np.column_stack([ts["phi_motor"], ts["phi_pinion"], ts["phi_wheel_l"], ts["phi_wheel_r"]])
    omega = np.column_stack([ts["omega_motor"], ts["omega_pinion"], ts["omega_wheel_l"], ts["omega_wheel_r"]])
    currents = np.column_stack([ts["i_s_alpha"], ts["i_s_beta"], ts["i_r_d"], ts["i_r_q"]])
    I, K, C = matrices(params)
    L = np.array(m.inductance_matrix())

    def quad(M, x):  # row-wise xᵀ M x
        return np.einsum("ni,ij,nj->n", x, M, x)

    if params.foc:
        # the inverter's voltage is held over each sample period; a row's u_s is the voltage applied over the
        # interval that ends there, so each interval's energy is u_k·(i_(k−1) + i_k)/2·Δt
        dt = np.diff(t)
        ia, ib = ts["i_s_alpha"], ts["i_s_beta"]
        e_in = float(np.sum(0.5 * dt * (ts["u_s_alpha"][1:] * (ia[1:] + ia[:-1]) + ts["u_s_beta"][1:] * (ib[1:] + ib[:-1]))))
    else:
        e_in = trapezoid(ts["p_el"], t)
    p_res = m.Rs * (currents[:, 0] ** 2 + currents[:, 1] ** 2) + m.Rr * (currents[:, 2] ** 2 + currents[:, 3] ** 2)
    e_res = trapezoid(p_res, t)
    if m.k.sat_n > 0:  # main-flux saturation: the field energy of the magnetising curve (electric.saturation)
        e_mag = np.array([m.magnetic_energy(tuple(row)) for row in currents[[0, -1]].tolist()])
    else:
        e_mag = 0.5 * quad(L, currents)
    e_creep = trapezoid(ts["T_creep_l"] * ts["omega_wheel_l"] + ts["T_creep_r"] * ts["omega_wheel_r"], t)
    e_damp = trapezoid(quad(C, omega), t)
    e_mech = 0.5 * quad(I, omega) + 0.5 * quad(K, phi)
    terms = {
        "electric_input": e_in,
        "resistive_losses": e_res,
        "magnetic_energy_change": float(e_mag[-1] - e_mag[0]),
        "creep_work": e_creep,
        "damper_losses": e_damp,
        "mechanical_energy_change": float(e_mech[-1] - e_mech[0]),
    }
    out_sum = sum(v for k, v in terms.items() if k != "electric_input")
    terms["residual"] = e_in - out_sum
    terms["relative_residual"] = (e_in - out_sum) / e_in
    r_l, r_r = params.wheel_radius("l"), params.wheel_radius("r")
    traction = ts["T_creep_l"] / r_l + ts["T_creep_r"] / r_r
    terms["traction_work"] = trapezoid(traction * ts["V"], t)
    terms["contact_dissipation"] = e_creep - terms["traction_work"]
    return terms


def vehicle_balance(ts: TimeSeries, params) -> dict:
    """Momentum and energy of the vehicle: m_v·ΔV against ∫(Σ T_i/r_i − F_res) dt [N·s], and ΔKE_v + ∫F_res·V
    dt against the traction work [J], each with its relative residual (trapezoidal rule over the samples)."""
    from .contact import running_resistance
    v, t = params.vehicle, ts.t
    r_l, r_r = params.wheel_radius("l"), params.wheel_radius("r")
    V = ts["V"]
    F_res = np.array([running_resistance(x, v.resistance_a, v.resistance_b, v.resistance_c,
                                         params.track.creep_speed_min) for x in V])
    traction = ts["T_creep_l"] / r_l + ts["T_creep_r"] / r_r
    impulse = trapezoid(traction - F_res, t)
    dp = v.mass * (V[-1] - V[0])
    work = trapezoid(traction * V, t)
    de = 0.5 * v.mass * (V[-1] ** 2 - V[0] ** 2) + trapezoid(F_res * V, t)
    return {"momentum_change": dp, "impulse": impulse, "momentum_relative_residual": (dp - impulse) / abs(impulse),
            "traction_work": work, "kinetic_energy_change_plus_resistance_work": de,
            "energy_relative_residual": (work - de) / abs(work)}
