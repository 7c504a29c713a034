"""The reference of a Bo'Bo' with bogies on rods, linearized (beyond the paper): hand-built block matrices
assembled from the parameters, independent of Exudyn, the cross-check of
``models.exudyn_drive.system_modes.linearize`` (docs/vehicle.md).

The vehicle: a car body of mass m_c on its longitudinal coordinate x_c, bogie frames j of mass m_j on x_j,
each tied to the body by a traction rod (a spring k_j and damper c_j on x_j − x_c), and drives k, each on
its bogie b(k): its four mechanical coordinates φ_k of Eq. (1) (``models.drivetrain.matrices``) and its wheels'
creep torques T = r·N·μ(s), s = (r·φ̇ − ẋ_b)/ẋ_b, pushing its bogie with T/r. Coordinates, in this order:

    q = (φ_1 … φ_4 of drive 1, …, drive n, x_1 … x_nb of the bogies, x_c)

    M = blockdiag(I_1 … I_n, m_1 … m_nb, m_c)
    K = blockdiag(K_1 … K_n, 0) + Σ_j k_j·(e_j − e_c)(e_j − e_c)ᵀ
    D = blockdiag(C_1 … C_n, 0) + Σ_j c_j·(e_j − e_c)(e_j − e_c)ᵀ + c_body·e_c·e_cᵀ + the creep's slopes

With the creep, each wheel i of drive k with a = ∂T/∂φ̇ and b = ∂T/∂V (central differences of the law,
``models.contact.regularized_mu``, as in ``models.vehicle_reference.block_matrices``) adds D[i, i] += a,
D[i, b(k)] += b, D[b(k), i] −= a/r, D[b(k), b(k)] −= b/r.

The line-fed motors, synchronous frame (the module docstring of ``models.steady_state`` gives the model): per
drive the four currents I = (I_sd, I_sq, I_rd, I_rq) about their equilibrium at the rotor speed ω, where
(R + Ω(ω)·L)·I = v; linearized,

    L·Δİ = −(R + Ω(ω)·L)·ΔI − (∂Ω/∂ω·L·I)·Δω_1,     ∂Ω/∂ω = blockdiag(0, −p·J)
    ΔM_s = p·(3/2)·Lm·(I_rd·ΔI_sq + I_sq·ΔI_rd − I_rq·ΔI_sd − I_sd·ΔI_rq)   on the rotor row

:func:`electromechanical_matrix` writes the first-order matrix of (q, q̇, ΔI_1 … ΔI_n) from these pieces.
"""
from __future__ import annotations

import math

import numpy as np

from .contact import contact_tables, regularized_mu
from .drivetrain import matrices


def _creep_slopes(p, side, omega, V):
    """(∂T/∂φ̇, ∂T/∂V) of wheel ``side`` of drive ``p`` at wheel speed ``omega`` and vehicle speed ``V``:
    central differences of T = r·N·μ(s, w) with s = w/V̄, w = r·φ̇ − V."""
    ct = contact_tables(p)
    r, N = p.wheel_radius(side), p.wheel_normal_force(side)
    law = p.adhesion_law(side)
    v_min = p.track.creep_speed_min

    def T(om, v):
        Vb = max(abs(v), v_min)
        w = r * om - v
        return r * N * regularized_mu(law.kind, w / Vb, w, law.coefficients, ct.s_reg, Vb)
    e_w, e_v = 1e-6 * max(1.0, abs(omega)), 1e-6 * max(1.0, abs(V))
    return (T(omega + e_w, V) - T(omega - e_w, V)) / (2 * e_w), (T(omega, V + e_v) - T(omega, V - e_v)) / (2 * e_v)


def bogie_block_matrices(axles, bogie_of, m_body, m_bogies, k_rods, c_rods, include_creep=False, state=None,
                         c_body=0.0):
    """Hand-built (M, K, D) of the Bo'Bo' with bogies on rods on (φ of each drive, x of each bogie, x_c).

    ``axles``: the drives' ``DriveParameters``; ``bogie_of[k]``: the bogie (0, 1, …) drive k sits on;
    ``m_body`` [kg]; ``m_bogies``, ``k_rods`` [N/m], ``c_rods`` [N s/m]: one per bogie. With
    ``include_creep``, ``state`` = (wheel speeds (n, 2) [rad/s], bogie speeds (nb,) [m/s]) is where the
    creep's slopes are taken; ``c_body`` [N s/m]: a damping of the body against the ground (a running
    resistance's slope F_res'(V)). Relaxation of the creep force is not in this reference (refused)."""
    n, nb = len(axles), len(m_bogies)
    if len(bogie_of) != n or not all(0 <= b < nb for b in bogie_of) or not len(k_rods) == len(c_rods) == nb:
        raise ValueError(f"bogie_block_matrices: {n} drives need {n} bogie indices in 0..{nb - 1} (got {bogie_of!r}) "
                         f"and one rod stiffness and damping per bogie (got {len(k_rods)}, {len(c_rods)})")
    size = 4 * n + nb + 1
    M, K, D = (np.zeros((size, size)) for _ in range(3))
    for k, p in enumerate(axles):
        sl = slice(4 * k, 4 * k + 4)
        M[sl, sl], K[sl, sl], D[sl, sl] = matrices(p)
    c = size - 1
    M[c, c] = m_body
    D[c, c] = c_body
    for j in range(nb):
        b = 4 * n + j
        M[b, b] = m_bogies[j]
        for A, value in ((K, k_rods[j]), (D, c_rods[j])):  # the rod on x_j − x_c
            A[b, b] += value
            A[c, c] += value
            A[b, c] -= value
            A[c, b] -= value
    if include_creep:
        omegas, V_bogies = state
        for k, p in enumerate(axles):
            if p.track.relaxation_length > 0:
                raise ValueError(f"bogie_block_matrices: drive {k + 1} has track.relaxation_length = "
                                 f"{p.track.relaxation_length}: the creep's lag is not in this reference (allowed: 0)")
            b = 4 * n + bogie_of[k]
            for j, side in enumerate(("l", "r")):
                a_w, a_v = _creep_slopes(p, side, omegas[k][j], V_bogies[bogie_of[k]])
                i, r = 4 * k + 2 + j, p.wheel_radius(side)
                D[i, i] += a_w          # the wheel row: −T(φ̇, V) on the right-hand side
                D[i, b] += a_v
                D[b, i] -= a_w / r      # the bogie row: +T/r
                D[b, b] -= a_v / r
    return M, K, D


def motor_dq_blocks(p, omega):
    """The line-fed motor of drive ``p`` linearized in the synchronous frame at rotor speed ``omega``
    [rad/s], from its parameters: (L, A_ii, a_iw, t_i) with L·ΔİI = A_ii·ΔI + a_iw·Δω_1 and
    ΔM_s = t_i·ΔI; the equilibrium currents solve (R + Ω(ω)·L)·I = v."""
    m = p.motor
    Lss, Lrr, Mm = m.Ls + 0.5 * m.Lm, m.Lr + 0.5 * m.Lm, 1.5 * m.Lm
    L = np.array([[Lss, 0, Mm, 0], [0, Lss, 0, Mm], [Mm, 0, Lrr, 0], [0, Mm, 0, Lrr]], dtype=float)
    we, pp = 2 * math.pi * m.f_supply, m.pole_pairs
    Jr = np.array([[0.0, -1.0], [1.0, 0.0]])
    W = np.zeros((4, 4))
    W[:2, :2], W[2:, 2:] = we * Jr, (we - pp * omega) * Jr
    R = np.diag([m.Rs, m.Rs, m.Rr, m.Rr])
    I = np.linalg.solve(R + W @ L, np.array([math.sqrt(1.5) * m.U, 0.0, 0.0, 0.0]))
    dW = np.zeros((4, 4))
    dW[2:, 2:] = -pp * Jr
    t_i = pp * Mm * np.array([-I[3], I[2], I[1], -I[0]])
    return L, -(R + W @ L), -(dW @ L @ I), t_i


def electromechanical_matrix(M, K, D, axles, omegas_rotor):
    """The first-order matrix of (q, q̇, ΔI of drive 1, …, drive n) of the vehicle (M, K, D) of
    :func:`bogie_block_matrices` with each drive's line-fed motor (:func:`motor_dq_blocks`) at its rotor
    speed: the rotor of drive k is coordinate 4·k."""
    m, n = M.shape[0], len(axles)
    A = np.zeros((2 * m + 4 * n, 2 * m + 4 * n))
    Minv = np.linalg.inv(M)
    A[:m, m:2 * m] = np.eye(m)
    A[m:2 * m, :m] = -Minv @ K
    A[m:2 * m, m:2 * m] = -Minv @ D
    for k, (p, omega) in enumerate(zip(axles, omegas_rotor)):
        L, A_ii, a_iw, t_i = motor_dq_blocks(p, omega)
        e = slice(2 * m + 4 * k, 2 * m + 4 * k + 4)
        Linv = np.linalg.inv(L)
        A[m:2 * m, e] = np.outer(Minv[:, 4 * k], t_i)   # the torque acts on the rotor row
        A[e, e] = Linv @ A_ii
        A[e, m + 4 * k] = Linv @ a_iw                    # the rotor speed drives the currents
    return A


def frequencies(A_or_MKD):
    """Sorted (frequency [Hz], growth rate [1/s]) of the eigenvalues with Im λ ≥ 0 of a first-order matrix
    or of an (M, K, D) triple."""
    if isinstance(A_or_MKD, tuple):
        M, K, D = A_or_MKD
        m = M.shape[0]
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((m, m)), np.eye(m)], [-Minv @ K, -Minv @ D]])
    else:
        A = A_or_MKD
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag >= -1e-9 * np.maximum(1.0, np.abs(lam))]
    out = sorted((float(abs(x.imag) / (2 * math.pi)), float(x.real)) for x in lam)
    return np.array(out)
