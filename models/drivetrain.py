"""The drivetrain of Eq. (1), written out by hand from MODEL-NOTES ("Mechanical layout"): the reference
model's mechanics, which share no assembly with the Exudyn model.

Four inertias on a line: the rotor φ1, the pinion φ2 (the gear turns at χ·φ2), the left and right wheels φ3,
φ4. The clutch (k1, c1) joins rotor and pinion; each axle half (k2, c2 left, k3, c3 right) joins the gear to
its wheel. :func:`matrices` gives I, K, C for the linear analyses; :func:`drivetrain_constants` the same
numbers by name for the compiled right-hand side, each computed as :func:`matrices` computes its entry.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


def matrices(params):
    """Hand-built inertia, stiffness and damping matrices ``I, K, C`` (4×4) of Eq. (1)."""
    d = params.drivetrain
    chi = d.chi
    I = np.diag([d.I_s, d.I_z + chi * chi * d.I_g, d.I_kl, d.I_kr])
    K = np.array([[d.k1, -d.k1, 0.0, 0.0],
                  [-d.k1, d.k1 + chi * chi * (d.k2 + d.k3), -chi * d.k2, -chi * d.k3],
                  [0.0, -chi * d.k2, d.k2, 0.0],
                  [0.0, -chi * d.k3, 0.0, d.k3]])
    C = np.array([[d.c1, -d.c1, 0.0, 0.0],
                  [-d.c1, d.c1 + chi * chi * (d.c2 + d.c3), -chi * d.c2, -chi * d.c3],
                  [0.0, -chi * d.c2, d.c2, 0.0],
                  [0.0, -chi * d.c3, 0.0, d.c3]])
    return I, K, C


class DrivetrainConstants(NamedTuple):
    """Eq. (1)'s constants by name, as the compiled right-hand side takes them (``models.kernels``).

    ================  ==================================  ==========  ==========================
    field             meaning                             unit        entry of :func:`matrices`
    ================  ==================================  ==========  ==========================
    inv_I_rotor       1/I_s                               1/(kg m²)   1/I[0, 0]
    inv_I_pinion      1/(I_z + χ²·I_g)                    1/(kg m²)   1/I[1, 1]
    inv_I_wheel_l     1/I_kl                              1/(kg m²)   1/I[2, 2]
    inv_I_wheel_r     1/I_kr                              1/(kg m²)   1/I[3, 3]
    k1, c1            clutch                              Nm/rad,     K[0, 0] = −K[0, 1], C …
                                                          Nm s/rad
    k_pinion          k1 + χ²·(k2 + k3)                   Nm/rad      K[1, 1]
    c_pinion          c1 + χ²·(c2 + c3)                   Nm s/rad    C[1, 1]
    k2, c2            left axle half, at the wheel        as k1, c1   K[2, 2], C[2, 2]
    k3, c3            right axle half, at the wheel       as k1, c1   K[3, 3], C[3, 3]
    chi_k2, chi_c2    χ·k2, χ·c2: left half at the gear   as k1, c1   −K[1, 2] = −K[2, 1], C …
    chi_k3, chi_c3    χ·k3, χ·c3: right half at the gear  as k1, c1   −K[1, 3] = −K[3, 1], C …
    ================  ==================================  ==========  ==========================

    The entries are the parameters of ``DriveParameters.drivetrain`` (paper, Table 2). With a compliant gear
    mesh (``drivetrain.mesh_stiffness``, ``models.gear_mesh``) the gear wheel is its own DOF: the pinion is
    I_z alone (inv_I_pinion = 1/I_z, k_pinion = k1, c_pinion = c1), the axle halves do not reach it (chi_k2 …
    chi_c3 = 0), and the fields below, zero for the rigid gear, carry the mesh and the gear wheel:

    ================  ==================================  ==========
    chi               gear ratio χ                        –
    inv_I_gear        1/I_g                               1/(kg m²)
    k_mesh, c_mesh    the mesh's contact stiffness and    Nm/rad,
                      damping at the gear wheel           Nm s/rad
    half_backlash     half the backlash angle             rad
    ================  ==================================  ==========
    """

    inv_I_rotor: float
    inv_I_pinion: float
    inv_I_wheel_l: float
    inv_I_wheel_r: float
    k1: float
    c1: float
    k_pinion: float
    c_pinion: float
    k2: float
    c2: float
    k3: float
    c3: float
    chi_k2: float
    chi_c2: float
    chi_k3: float
    chi_c3: float
    chi: float = 0.0
    inv_I_gear: float = 0.0
    k_mesh: float = 0.0
    c_mesh: float = 0.0
    half_backlash: float = 0.0


def drivetrain_constants(params) -> DrivetrainConstants:
    """The :class:`DrivetrainConstants` of ``params``, each computed with the operations of its entry in
    :func:`matrices` (−χ·k2 there is (−χ)·k2, the negative of χ·k2 exactly), so that the compiled
    right-hand side gives the matrix product's numbers bit for bit."""
    d = params.drivetrain
    chi = d.chi
    if d.mesh_stiffness is not None:  # the gear wheel is its own DOF (models.gear_mesh)
        return DrivetrainConstants(
            inv_I_rotor=1.0 / d.I_s, inv_I_pinion=1.0 / d.I_z, inv_I_wheel_l=1.0 / d.I_kl, inv_I_wheel_r=1.0 / d.I_kr,
            k1=float(d.k1), c1=float(d.c1), k_pinion=float(d.k1), c_pinion=float(d.c1),
            k2=float(d.k2), c2=float(d.c2), k3=float(d.k3), c3=float(d.c3),
            chi_k2=0.0, chi_c2=0.0, chi_k3=0.0, chi_c3=0.0, chi=float(chi), inv_I_gear=1.0 / d.I_g,
            k_mesh=float(d.mesh_stiffness), c_mesh=float(d.mesh_damping), half_backlash=0.5 * d.backlash)
    return DrivetrainConstants(
        inv_I_rotor=1.0 / d.I_s, inv_I_pinion=1.0 / (d.I_z + chi * chi * d.I_g),
        inv_I_wheel_l=1.0 / d.I_kl, inv_I_wheel_r=1.0 / d.I_kr,
        k1=float(d.k1), c1=float(d.c1),
        k_pinion=d.k1 + chi * chi * (d.k2 + d.k3), c_pinion=d.c1 + chi * chi * (d.c2 + d.c3),
        k2=float(d.k2), c2=float(d.c2), k3=float(d.k3), c3=float(d.c3),
        chi_k2=chi * d.k2, chi_c2=chi * d.c2, chi_k3=chi * d.k3, chi_c3=chi * d.c3)
