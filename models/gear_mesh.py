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


def static_deflection(d, T_mesh) -> float:
    """The relative angle δ0 = χφ2 − φ_g [rad] of the mesh of ``d`` carrying the steady torque ``T_mesh``
    [Nm at the gear wheel]: T/k_c beyond half the backlash, on the side T pushes; 0 with no torque."""
    if T_mesh == 0.0:
        return 0.0
    return T_mesh / d.mesh_stiffness + (0.5 * d.backlash if T_mesh > 0.0 else -0.5 * d.backlash)


# -- the mesh in the synchronous-frame model (models.steady_state.SyncFrameModel) ------------------------------
# With a compliant mesh that model has two more states at its end, δ = χφ2 − φ_g at model.i_mesh and the gear
# wheel's speed ω_g after it; θ_l, θ_r are then φ_g − φ3, φ_g − φ4 and the pinion's inertia is I_z alone
# (model.J[1]). The functions below replace the rows of the rigid gear that change and add the two new ones.
def sync_rhs(model, d, x, f):
    """The mesh's rows of the synchronous-frame right-hand side ``f`` at ``x`` (in place)."""
    chi = d.chi
    w1, w2, w3, w4 = x[3], x[4], x[5], x[6]
    delta, w_g = x[model.i_mesh], x[model.i_mesh + 1]
    T_mesh = mesh_torque(delta, chi * w2 - w_g, d.mesh_stiffness, d.mesh_damping, 0.5 * d.backlash)
    clutch = d.k1 * x[0] + d.c1 * (w1 - w2)
    axle_l = d.k2 * x[1] + d.c2 * (w_g - w3)
    axle_r = d.k3 * x[2] + d.c3 * (w_g - w4)
    T_l, T_r = (x[model.i_T], x[model.i_T + 1]) if model.i_T is not None else \
        (model.creep_torque(w3, "l", model.speed(x)), model.creep_torque(w4, "r", model.speed(x)))
    f[1] = w_g - w3
    f[2] = w_g - w4
    f[4] = (clutch - chi * T_mesh) / d.I_z
    f[5] = (axle_l - T_l) / d.I_kl
    f[6] = (axle_r - T_r) / d.I_kr
    f[model.i_mesh] = chi * w2 - w_g
    f[model.i_mesh + 1] = (T_mesh - axle_l - axle_r) / d.I_g


def sync_jacobian(model, d, x, Jm):
    """The mesh's rows and columns of the synchronous-frame Jacobian ``Jm`` at ``x`` (in place): the dead zone's
    slope k_c (and c_c) in contact, |δ| ≥ backlash/2, else 0 (free in the gap)."""
    chi, i, g = d.chi, model.i_mesh, model.i_mesh + 1
    contact = abs(x[i]) >= 0.5 * d.backlash
    k_m, c_m = (d.mesh_stiffness, d.mesh_damping) if contact else (0.0, 0.0)
    for row in (1, 2):  # θ̇_l = ω_g − ω3, θ̇_r = ω_g − ω4
        Jm[row, 4], Jm[row, g] = 0.0, 1.0
    Jm[4, :] = 0.0  # the pinion: I_z·ω̇2 = k1θ_c + c1(ω1 − ω2) − χ·T_mesh
    Jm[4, 0], Jm[4, 3] = d.k1 / d.I_z, d.c1 / d.I_z
    Jm[4, 4] = (-d.c1 - chi * chi * c_m) / d.I_z
    Jm[4, i], Jm[4, g] = -chi * k_m / d.I_z, chi * c_m / d.I_z
    for row, c, I_w in ((5, d.c2, d.I_kl), (6, d.c3, d.I_kr)):  # the axle halves from the gear wheel
        Jm[row, 4], Jm[row, g] = 0.0, c / I_w
    Jm[i, 4], Jm[i, g] = chi, -1.0  # δ̇ = χω2 − ω_g
    Jm[g, i], Jm[g, 4] = k_m / d.I_g, chi * c_m / d.I_g  # I_g·ω̇_g = T_mesh − axle_l − axle_r
    Jm[g, g] = (-c_m - d.c2 - d.c3) / d.I_g
    Jm[g, 1], Jm[g, 2] = -d.k2 / d.I_g, -d.k3 / d.I_g
    Jm[g, 5], Jm[g, 6] = d.c2 / d.I_g, d.c3 / d.I_g
