"""The drive on the user's body: the stator and the gearbox housing mounted on a bogie frame or car body
that pitches about an axis parallel to the wheelset's (``add_drive(mount=(node, coordinate))``).

**Kinematics** (docs/exudyn.md derives them). θ is the mount's angle about the wheelset axis, counted as the
wheels are (positive when rolling forward). The wheels and the gear wheel turn the way the wheels do; the
motor side (rotor, pinion) of a single external mesh turns the other way, so the model counts its angles in
the opposite sense (``MOTOR_SIDE_SENSE`` σ = −1) and χ > 0. Mounted, the drive's rotor and pinion
coordinates ψ1, ψ2 are their angles *relative to the mount* (in the model's sense), and the gear wheel's
(constraint form) is γ = φ_g − θ:

- absolute angles: φ1 = ψ1 + σθ, φ2 = ψ2 + σθ (model sense), φ_g = θ + χ·ψ2 (the mesh is a relation in the
  housing: φ_g − θ = χ·ψ2; in absolute model angles φ_g = χ·φ2 + (1 − σχ)·θ);
- the motor (Park's equations in the stator frame) sees the rotor relative to the stator, ψ̇1, and its
  torque T does virtual work T·δψ1 = T·δφ1 − σT·δθ: the stator's reaction −σT acts on the mount;
- the gear's reaction follows from the mesh relation g = φ_g − χ·φ2 − (1 − σχ)·θ = 0 with multiplier
  λ (the mesh torque on the gear wheel, T_gear): λ on the gear, −χλ on the pinion, −(1 − σχ)·λ on the
  housing, the negative of the sum of the mesh's torques on gear and pinion (for an internal mesh, σ = +1,
  it is T_gear·(1 − χ));
- the clutch acts on ψ1 − ψ2 = φ1 − φ2, unchanged; each axle half on φ_w − φ_g = φ_w − θ − χ·ψ2.

**Items.** Nothing of the drive changes but one added ``ObjectGenericODE2`` (``<name>.mount``) over
rotor, pinion (gear in the constraint form), both wheels and the mount node, with constant matrices: the
difference between the mounted kinetic and potential energies above and the drive's own (rotor, pinion and
gear inertias; axle halves' stiffness and damping). The motor's object, the clutch and the gear mesh stay
as they are; the stator and gearbox reactions come out of these terms. The matrices are symmetric, so
Exudyn's Jacobian and eigenvalue tools take them as they are. A mount held at rest (θ ≡ 0) adds zero to
every drive row: today's results.

The whole system is invariant under turning the wheels and the mount by the same angle (ψ, γ unchanged),
so its angular momentum about the wheelset axis, Σ ∂T/∂q̇ over θ and the wheel angles, is conserved
without the rail: tests/test_mount.py checks it.
"""
from __future__ import annotations

import numpy as np

from exudyn.itemInterface import ObjectGenericODE2

from .coordinates import _coordinate_spec

#: σ: the motor side's sense of rotation against the wheels' (one external mesh: −1).
MOTOR_SIDE_SENSE = -1.0
#: The rotation coordinate of each rigid-body node type and the axis it turns about.
_AXES = {"RigidBodyRxyz": {3: "x", 4: "y", 5: "z"}, "RigidBody2D": {2: "z"}}
#: The wheelset axis where the wheels are the drive's own one-coordinate nodes: lateral, z (the package's
#: frame: x along the track, y down, z to the left; runs/example_rigid_body.py).
WHEELSET_AXIS = "z"


def _axis(mbs, node, coord):
    """The axis ('x', 'y', 'z') a rigid-body node's rotation coordinate turns about; None for a node of
    rotation coordinates without an axis (Node1D, NodeGenericODE2)."""
    kind = str(mbs.GetNode(node).get("nodeType", ""))
    return _AXES.get(kind, {}).get(coord)


def _mount_spec(mbs, mount, wheels):
    """(node, coordinate, size) of ``add_drive(mount=)``, refused by name where it is not a body of this
    system turning about the wheelset's axis."""
    node, coord, size = _coordinate_spec(mbs, mount, "mount", "rotation")
    carried = [i for i in range(mbs.systemData.NumberOfObjects())
               if int(mbs.GetObject(i).get("nodeNumber", -1)) == int(node)
               or int(node) in [int(n) for n in mbs.GetObject(i).get("nodeNumbers", [])]]
    if not carried:
        raise ValueError(f"mount = {mount!r}: node {int(node)} carries no object, so it is not a body of this "
                         f"system; add its body (e.g. ObjectRotationalMass1D with the pitch inertia, or "
                         f"ObjectRigidBody) before add_drive")
    if wheels is not None and any(int(w[0]) == int(node) for w in wheels):
        raise ValueError(f"mount = {mount!r}: node {int(node)} is a wheel of this drive; the mount is the bogie "
                         f"frame or car body the motor and gearbox sit on")
    axis = _axis(mbs, node, coord)
    wheel_axes = {_axis(mbs, w[0], w[1]) for w in wheels} - {None} if wheels is not None else set()
    want = next(iter(wheel_axes)) if len(wheel_axes) == 1 else WHEELSET_AXIS
    if axis is not None and axis != want:
        source = ("the axis of the wheels' rotation coordinates" if wheel_axes else
                  "the package frame: x along the track, y down, z lateral")
        raise ValueError(f"mount = {mount!r}: coordinate {coord} turns about {axis}, but the wheelset axis is "
                         f"{want} ({source}); the motor and gearbox react about the wheelset axis: give the "
                         f"mount's rotation coordinate about {want}")
    return node, coord, size


def _energy_difference(d, chi, sigma, constraint):
    """(M, K, D) over (rotor, pinion, gear, wheel_l, wheel_r, θ): the mounted drive's inertia, stiffness and
    damping minus the drive's own (module doc). ``gear`` is the gear node's row in the constraint form
    (zero otherwise)."""
    e = np.eye(6)
    rotor, pinion, gear, wl, wr, th = e
    M = d.I_s * (np.outer(rotor + sigma * th, rotor + sigma * th) - np.outer(rotor, rotor))
    M += d.I_z * (np.outer(pinion + sigma * th, pinion + sigma * th) - np.outer(pinion, pinion))
    g0 = gear if constraint else chi * pinion  # the gear wheel's angle relative to the housing
    M += d.I_g * (np.outer(g0 + th, g0 + th) - np.outer(g0, g0))
    K, D = np.zeros((6, 6)), np.zeros((6, 6))
    for wheel, k, c in ((wl, d.k2, d.c2), (wr, d.k3, d.c3)):
        b0 = wheel - g0
        b = b0 - th
        K += k * (np.outer(b, b) - np.outer(b0, b0))
        D += c * (np.outer(b, b) - np.outer(b0, b0))
    return M, K, D


def add_mount_reactions(mbs, items, mount):
    """The ``<name>.mount`` object (module doc) on ``mount`` = (node, coordinate, size); the drive's rotor
    and pinion (and gear) coordinates are then relative to the mount."""
    d = items.params.drivetrain
    node, coord, size = mount
    M6, K6, D6 = _energy_difference(d, d.chi, MOTOR_SIDE_SENSE, items.gear == "constraint")
    parts = [("rotor", 0), ("pinion", 1), ("gear", 2), ("wheel_l", 3), ("wheel_r", 4)]
    nodes, rows = [], [None] * 6
    offsets = {}
    n = 0
    for part, j in parts:
        nd = items.nodes.get(part)
        if nd is None:
            continue
        key = int(nd)
        if key not in offsets:
            offsets[key] = n
            nodes.append(nd)
            n += len(mbs.GetNode(nd)["referenceCoordinates"])
        rows[j] = offsets[key] + items.wheel_coordinates.get(part, 0)
    if int(node) in offsets:
        raise ValueError(f"mount = node {int(node)}: a node of this drive; the mount is the body the motor sits on")
    nodes.append(node)
    rows[5] = n + coord
    n += size
    M, K, D = (np.zeros((n, n)) for _ in range(3))
    used = [j for j in range(6) if rows[j] is not None]
    for A, A6 in ((M, M6), (K, K6), (D, D6)):
        for a in used:
            for b in used:
                A[rows[a], rows[b]] += A6[a, b]
    items.mount = mount
    items.objects["mount"] = mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=nodes, massMatrix=M.tolist(), stiffnessMatrix=K.tolist(), dampingMatrix=D.tolist(),
        name=items.name + ".mount"))
