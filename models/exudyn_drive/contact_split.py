"""The wheel–rail contact over a vehicle node of several coordinates (a rigid body), kept in C++.

Exudyn 1.13.6 crashes on reading any entry of a symbolic vector of 8 or more entries (docs/exudyn.md has
the reproduction), and an ``ObjectGenericODE2``'s force function gets the concatenated coordinates of all
its nodes: a contact over two wheels, the creep node and a rigid body (6 coordinates) has 10. So the
contact is split into objects of at most 7 coordinates, each with a symbolic force function, and every
split is exact (the same equations, no approximation):

- **without creep relaxation**, one object per wheel over (wheel, vehicle node): it reads ω_i, V and x and
  applies −T_i to the wheel and T_i/r_i to the vehicle's coordinate (the law is evaluated once per wheel);
- **with creep relaxation**, the creep torques are states, and two one-coordinate nodes carry what the
  contact needs of the vehicle:

  * a *mirror* x_m of the vehicle coordinate x: the object ``vehicle_views`` over (vehicle node, mirror,
    traction state) has the mass matrix c·(e_x − e_m)(e_x − e_m)ᵀ and no force on the mirror. Its row gives c·(ẍ_m − ẍ) = 0, its x row
    adds c·(ẍ − ẍ_m) = 0 to the vehicle's equation: the mirror moves with x exactly (same start, same
    acceleration) and leaves the vehicle's equation as it was. The matrix is symmetric and positive
    semi-definite; c is the mass found on the vehicle node (1 kg if none yet), so that the solve's
    round-off stays at the vehicle's;
  * a *traction* state u whose velocity is Σ T_i/r_i: the contact (wheels, creep node, mirror, u: at most
    6 coordinates) drives u̇ with Σ (dT_i/dt)/r_i, the creep rows' own rates, and u̇ starts at
    Σ T_i(0)/r_i; the constant damping entry D[x, u] = −1 of ``vehicle_views`` puts +u̇ = Σ T_i/r_i on x.
    No user function there (constant matrices: the 7-entry limit does not apply).

Where no split fits (a vehicle node of 7 coordinates such as ``NodeRigidBodyEP``, or the user's
multi-coordinate wheels), the contact stays one object with the Python force function, said in
``DriveItems.notes``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2

from ..contact import contact_tables

#: The largest coordinate vector a symbolic ObjectGenericODE2 function can read in Exudyn 1.13.6 (8 or more
#: entries crash the process on the first read).
SYMBOLIC_MAX_COORDINATES = 7


@dataclass
class _ContactRows:
    """Where the contact's force function reads and drives: its nodes, and the index in its coordinate
    vector of each wheel's angle, of the first creep coordinate (``None`` without relaxation) and of the
    vehicle's position (``None`` at a constant V); ``size`` the vector's length."""

    nodes: list
    wheel: list
    creep: int | None
    vehicle: int | None
    size: int
    sides: tuple = ("l", "r")  # the wheels whose creep torques it computes, in the order of ``wheel``
    vehicle_force: bool = True  # it applies Σ T_i/r_i on the vehicle row (False on a mirror of it)
    force_state: int | None = None  # the row whose velocity follows Σ T_i/r_i (``contact_split``)
    part: str = "contact"  # its key in ``DriveItems.objects`` and its name's suffix


def _node_size(mbs, node):
    return len(mbs.GetNode(node)["referenceCoordinates"])


def _node_start(mbs, node, coord):
    """(reference, initial displacement, initial velocity) of coordinate ``coord`` of ``node``."""
    data = mbs.GetNode(node)

    def entry(key):
        v = np.atleast_1d(np.asarray(data.get(key, [0.0]), dtype=float))
        return float(v[coord]) if coord < v.size else 0.0
    v_key = "initialVelocities" if "initialVelocities" in data else "initialCoordinates_t"
    return entry("referenceCoordinates"), entry("initialCoordinates"), entry(v_key)


def _node_mass(mbs, node):
    """The mass [kg] of the objects on ``node`` found so far (``mass`` / ``physicsMass``), 1 if none."""
    total = 0.0
    for i in range(mbs.systemData.NumberOfObjects()):
        obj = mbs.GetObject(i)
        if "nodeNumber" in obj and int(obj["nodeNumber"]) == int(node):
            total += float(obj.get("physicsMass", obj.get("mass", 0.0)) or 0.0)
    return total if total > 0.0 else 1.0


def split_contact(mbs, items, rows, vehicle, relax, y0):
    """The contact's objects' rows (a list of ``_ContactRows``), adding the mirror and traction nodes and
    objects where needed (module doc); ``None`` where no split fits."""
    v_node, v_coord, v_size = vehicle
    wheel_nodes = [items.nodes["wheel_l"], items.nodes["wheel_r"]]
    wheel_coords = [items.wheel_coordinates["wheel_l"], items.wheel_coordinates["wheel_r"]]
    if any(int(w) == int(v_node) for w in wheel_nodes):
        return None
    sizes = [_node_size(mbs, w) for w in wheel_nodes]
    cap = SYMBOLIC_MAX_COORDINATES
    if not relax:
        if max(sizes) + v_size > cap:
            return None
        return [_ContactRows(nodes=[w, v_node], wheel=[c], creep=None, vehicle=s + v_coord, size=s + v_size,
                             sides=(side,), part="contact_" + side)
                for w, c, s, side in zip(wheel_nodes, wheel_coords, sizes, ("l", "r"))]
    same = int(wheel_nodes[0]) == int(wheel_nodes[1])
    n_wheels = sizes[0] if same else sizes[0] + sizes[1]
    if n_wheels + 2 + 2 > cap or v_size + 1 > cap:
        return None
    mirror, traction = _add_vehicle_views(mbs, items, vehicle, y0)
    nodes = [wheel_nodes[0]] if same else list(wheel_nodes)
    i_wheel = [wheel_coords[0], wheel_coords[1] + (0 if same else sizes[0])]
    i_creep = n_wheels
    return [_ContactRows(nodes=nodes + [items.nodes["creep"], mirror, traction], wheel=i_wheel, creep=i_creep,
                         vehicle=i_creep + 2, size=i_creep + 4, vehicle_force=False, force_state=i_creep + 3)]


def _add_vehicle_views(mbs, items, vehicle, y0):
    """The mirror of the vehicle coordinate and the traction state (module doc), with their objects on
    the vehicle node; returns their nodes."""
    node, coord, size = vehicle
    pre = items.name + "."
    ref, x0, v0 = _node_start(mbs, node, coord)
    mirror = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[ref], initialCoordinates=[x0],
                                         initialCoordinates_t=[v0], numberOfODE2Coordinates=1,
                                         name=pre + "vehicle_mirror"))
    ct = contact_tables(items.params)
    u0 = y0[12] / ct.r_l + y0[13] / ct.r_r  # Σ T_i(0)/r_i
    traction = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                           initialCoordinates_t=[float(u0)], numberOfODE2Coordinates=1,
                                           name=pre + "traction"))
    e = np.zeros(size + 2)  # rows: the vehicle node's coordinates, the mirror, the traction state
    e[coord], e[size] = 1.0, -1.0
    D = np.zeros((size + 2, size + 2))
    D[coord, size + 1] = -1.0  # M q̈ + D q̇ = f: +u̇ on the vehicle's coordinate
    # constant matrices and no user function: Exudyn's 7-entry limit of symbolic vectors does not apply
    items.objects["vehicle_views"] = mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=[node, mirror, traction], massMatrix=(_node_mass(mbs, node) * np.outer(e, e)).tolist(),
        dampingMatrix=D.tolist(), name=pre + "vehicle_views"))
    items.nodes["vehicle_mirror"], items.nodes["traction"] = mirror, traction
    return mirror, traction
