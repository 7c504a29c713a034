"""The gear mesh with backlash (``drivetrain.mesh_stiffness``, ``backlash``, ``mesh_damping``): the gear wheel
gets its own rotational DOF φ_g, joined to the pinion by a dead-zone spring instead of the rigid φ_g = χ·φ2
of the paper (docs/drivetrain.md, "Gear backlash").

    δ = χ·φ2 − φ_g                        the mesh's relative angle at the gear wheel [rad]
    T_mesh = k_c·dead(δ, j/2) + c_c·δ̇·[|δ| ≥ j/2]   torque of the pinion on the gear wheel [Nm]
    dead(δ, a) = δ − a (δ > a),  δ + a (δ < −a),  0 otherwise

j the total backlash (an angle of the gear wheel), k_c the contact stiffness, c_c a contact damping that acts
only while the teeth touch (the impact pair of Dubowsky & Freudenstein, "Dynamic analysis of mechanical systems
with clearances", J. Eng. Industry 93 (1971); cited from knowledge). The gear wheel carries +T_mesh, the pinion
−χ·T_mesh (the power −T_mesh·δ̇ goes into the spring and the damper). The axle halves join the gear wheel, not
χ·φ2, to the wheels. With ``mesh_stiffness`` None (the default) none of this exists: the rigid gear, today's
code path. Inside the contact the mesh is a linear spring k_c (and damper c_c) in series with the rest:
:func:`mesh_matrices` gives the five-DOF linear system there, for the RK4 step limit (:func:`rk4_mesh_check`)
and the modal checks.

This module is below the parameters (it reads a ``Drivetrain`` section by its fields) and imports no part of
the package.
"""
from __future__ import annotations

import math

import numpy as np

#: The names of the two gear-wheel states a run with a compliant mesh carries beyond the 16 of
#: ``models.timeseries.STATES`` (the kernel's y[17], y[18]; the Exudyn gear node's angle and speed).
GEAR_STATES = ("phi_gear", "omega_gear")

#: Classical RK4's stability limit on the real axis, |h·λ| ≤ 2.785 (its region reaches 2√2 ≈ 2.83 on the
#: imaginary axis; Hairer & Wanner, Solving ODEs II, Sec. IV.2, cited from knowledge). The check below uses
#: RK4's amplification factor itself; this number is the bound it reports.
RK4_LIMIT = 2.785


def dead_zone(delta, half_gap):
    """dead(δ, a): δ − a above a, δ + a below −a, 0 in the gap [rad]."""
    if delta > half_gap:
        return delta - half_gap
    if delta < -half_gap:
        return delta + half_gap
    return 0.0


def mesh_torque(delta, delta_rate, k_mesh, c_mesh, half_gap):
    """T_mesh [Nm] of the pinion on the gear wheel at relative angle ``delta`` = χ·φ2 − φ_g and its rate: the
    dead-zone spring, and the damping while in contact (|δ| ≥ a; with no gap always). Plain arithmetic:
    compiled into the reference kernel as it stands (``models.kernels``), the Exudyn builder's Python
    function calls it too."""
    if delta >= half_gap:
        return k_mesh * (delta - half_gap) + c_mesh * delta_rate
    if delta <= -half_gap:
        return k_mesh * (delta + half_gap) + c_mesh * delta_rate
    return 0.0


def has_mesh(d) -> bool:
    """The drivetrain ``d`` has a compliant mesh (``mesh_stiffness`` given): the gear wheel is a DOF."""
    return d.mesh_stiffness is not None


def effective_inertia(d) -> float:
    """I_eff [kg m²] of the pinion/gear pair referred to the gear wheel: 1/I_eff = 1/I_g + χ²/I_z (the
    relative angle δ = χφ2 − φ_g of the two free bodies obeys I_eff·δ̈ = −k_c·δ)."""
    return 1.0 / (1.0 / d.I_g + d.chi * d.chi / d.I_z)


def mesh_matrices(d):
    """Hand-built I, K, C (5×5) of the drivetrain with the mesh in contact (a linear spring k_c and damper c_c),
    DOFs (φ1 rotor, φ2 pinion, φ_g gear wheel, φ3, φ4 wheels): the clutch k1 φ1–φ2, the mesh on χφ2 − φ_g,
    the axle halves k2, k3 φ_g–φ3, φ_g–φ4. At k_c → ∞ it tends to ``models.drivetrain.matrices``."""
    chi, k_c, c_c = d.chi, d.mesh_stiffness, d.mesh_damping
    I = np.diag([d.I_s, d.I_z, d.I_g, d.I_kl, d.I_kr])

    def assemble(k1, k_m, k2, k3):
        return np.array([[k1, -k1, 0.0, 0.0, 0.0],
                         [-k1, k1 + chi * chi * k_m, -chi * k_m, 0.0, 0.0],
                         [0.0, -chi * k_m, k_m + k2 + k3, -k2, -k3],
                         [0.0, 0.0, -k2, k2, 0.0],
                         [0.0, 0.0, -k3, 0.0, k3]])
    return I, assemble(d.k1, k_c, d.k2, d.k3), assemble(d.c1, c_c, d.c2, d.c3)


def rk4_amplification(z):
    """|R(z)| of classical RK4, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24: a mode λ is stable at step h if
    |R(h·λ)| ≤ 1."""
    return abs(1.0 + z + z * z / 2.0 + z ** 3 / 6.0 + z ** 4 / 24.0)


def rk4_mesh_check(d, h):
    """None if RK4 at step ``h`` is stable on every mode of the drivetrain with the mesh in contact
    (:func:`mesh_matrices`; without the motor and the contact, whose stiff parts the rigid gear has too),
    else the refusal's text: the fastest mode, h·|λ|, and the largest contact stiffness that steps."""
    I, K, C = mesh_matrices(d)
    n = I.shape[0]
    Iinv = np.diag(1.0 / np.diag(I))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Iinv @ K, -Iinv @ C]])
    lam = np.linalg.eigvals(A)
    lam = lam[np.abs(lam) > 1e-6 * np.max(np.abs(lam))]  # not the rigid-body modes λ ≈ 0 (neutral, |R| = 1)
    worst = lam[int(np.argmax([rk4_amplification(h * x) for x in lam]))]
    if rk4_amplification(h * worst) <= 1.0 + 1e-12:
        return None
    omega_c = math.sqrt(d.mesh_stiffness / effective_inertia(d))
    k_max = d.mesh_stiffness * (RK4_LIMIT / (h * abs(worst))) ** 2  # |λ| of the mesh mode grows as √k_c
    return (f"drivetrain.mesh_stiffness = {d.mesh_stiffness!r} Nm/rad: RK4 cannot step the mesh at simulation.h = "
            f"{h!r} s: its fastest mode has |λ| = {abs(worst):.6g} 1/s ({abs(worst) / (2 * math.pi):.4g} Hz; the "
            f"contact alone sqrt(k_c/I_eff) = {omega_c:.6g} rad/s, I_eff = {effective_inertia(d):.4g} kg m²), "
            f"h·|λ| = {h * abs(worst):.4g}, and RK4's amplification there is {rk4_amplification(h * worst):.6g} > 1 "
            f"(stable for h·|λ| up to about {RK4_LIMIT}). Allowed at this h: mesh_stiffness <= about {k_max:.4g} "
            f"Nm/rad; or a smaller simulation.h")
