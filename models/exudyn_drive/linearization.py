"""The assembled system at its current state: Exudyn's linearization of the drive reduced to its four
mechanical coordinates (φ1, φ2, φ3, φ4), the settings that make that linearization exact, and the drive's
tractive force (for the vehicle's load transfer). Nothing here adds an item."""
from __future__ import annotations

import numpy as np

import exudyn as exu
import exudyn.solver  # noqa: F401  (attaches ComputeLinearizedSystem, ... to MainSystem)

from ..contact import contact_tables
from .sensors import creep_torques_now

OVT = exu.OutputVariableType


def reduction_matrix(mbs, items, chi, size):
    """T with q_ODE2 = T·(φ1, φ2, φ3, φ4) on the drive's mechanical coordinates (rows of other ODE2
    coordinates, such as the motor's charges, are zero). ``size`` is the system's number of ODE2
    coordinates; the system must be assembled."""
    T = np.zeros((size, 4))
    for node, col, factor in ((items.nodes["rotor"], 0, 1.0), (items.nodes["pinion"], 1, 1.0),
                              (items.nodes["gear"], 1, chi), (items.nodes["wheel_l"], 2, 1.0),
                              (items.nodes["wheel_r"], 3, 1.0)):
        if node is not None:
            part = {2: "wheel_l", 3: "wheel_r"}.get(col) if node in (items.nodes["wheel_l"], items.nodes["wheel_r"]) else None
            T[mbs.GetNodeODE2Index(node) + (items.wheel_coordinates.get(part, 0) if part else 0), col] = factor
    return T


def settings_for(items):
    """Simulation settings for Exudyn's own linearization of these drives: Exudyn's defaults. Both gear forms
    are linearized right with them (the reduced form's axle halves have a symbolic force function, so Exudyn
    differentiates them numerically, to about 1e-9, instead of with its analytic Jacobian of the Ext
    connector, which ignores the factors; docs/exudyn.md), so a plain ``ComputeLinearizedSystem()`` or
    ``ComputeODE2Eigenvalues()`` is right too. ``items``: a ``DriveItems``, a list of them, or ``VehicleItems``
    (kept so that existing callers go on working)."""
    return exu.SimulationSettings()


def drive_tractive_force(mbs, items):
    """The drive's tractive force Σ T_i/r_i [N] at the system's current state: the creep torques of
    ``creep_torques_now`` (the creep node with relaxation, else the laws at the current wheel loads) over
    the wheel radii."""
    ct = items.tables
    if ct is None:
        ct = items.tables = contact_tables(items.params)
    T_l, T_r = creep_torques_now(mbs, items)
    return T_l / ct.r_l + T_r / ct.r_r


def linearized_mechanics(mbs, items, params, include_creep=False):
    """Exudyn's mass, stiffness and damping matrices of the drive (``ComputeLinearizedSystem``),
    reduced to (φ1, φ2, φ3, φ4), at the system's initial state (Exudyn's static solver starts from the
    initial state and sets the current one to it; ``linearize(..., at="current")`` in ``system_modes``
    linearizes at the current state).

    With ``include_creep=False`` the contact's forces are switched off for the linearization (and back on),
    so the result is the drivetrain of Eq. (1) alone. With ``include_creep=True`` the damping matrix also
    holds the creep's slope, r²·N/V·dμ/ds on each wheel's diagonal. The linearization is of the whole
    system; the reduction keeps this drive's four mechanical coordinates. Of the rigid gear only: a compliant
    mesh (``drivetrain.mesh_stiffness``) has a fifth, the gear wheel, which the four do not hold."""
    if params.drivetrain.mesh_stiffness is not None:
        raise ValueError("linearized_mechanics: drivetrain.mesh_stiffness is set (a compliant gear mesh, the gear "
                         "wheel its own DOF); the reduction to (φ1, φ2, φ3, φ4) is of the rigid gear. The mesh in "
                         "contact as a linear system: models.gear_mesh.mesh_matrices")
    switch = items.contact_switch
    if not include_creep:
        switch.SetValue(0.0) if hasattr(switch, "SetValue") else switch.__setitem__(0, 0.0)
    try:
        M, K, D = mbs.ComputeLinearizedSystem(settings_for(items))
    finally:
        if not include_creep:
            switch.SetValue(1.0) if hasattr(switch, "SetValue") else switch.__setitem__(0, 1.0)
    T = reduction_matrix(mbs, items, params.drivetrain.chi, M.shape[0])
    return T.T @ M @ T, T.T @ K @ T, T.T @ D @ T
