"""The user's coordinates a drive attaches to (``add_drive``'s ``vehicle_node``, ``wheel_nodes`` and
``normal_force``): which coordinate of which node is the vehicle's position or a wheel's angle, refused with
what is allowed if it is neither; the wheel loads' form; and the warning where the user's vehicle or wheels
start at another speed than the drive's initial state."""
from __future__ import annotations

import math

import numpy as np

import exudyn as exu


#: ODE2 coordinates of the node types a drive can read, and which of them are translations / angles.
_NODE_COORDINATES = {"1D": (1, (0,), (0,)), "RigidBodyRxyz": (6, (0, 1, 2), (3, 4, 5)),
                     "RigidBodyEP": (7, (0, 1, 2), ()), "RigidBodyRotVecLG": (6, (0, 1, 2), ()),
                     "RigidBodyRotVecDataLG": (6, (0, 1, 2), ()),
                     "Point": (3, (0, 1, 2), ()), "Point2D": (2, (0, 1), ()), "RigidBody2D": (3, (0, 1), (2,))}


def _node_info(mbs, node, what):
    try:
        data = mbs.GetNode(node)
    except Exception:
        raise ValueError(f"{what} = {node!r}: not a node of this system") from None
    return data, str(data.get("nodeType", ""))


def _coordinate_spec(mbs, spec, what, kind):
    """(node, coordinate, number of the node's ODE2 coordinates) of a node, ``(node, coordinate)`` or
    ``MarkerNodeCoordinate``; ``kind``: ``"translation"`` (the vehicle's position [m]) or ``"rotation"``
    (a wheel's angle [rad]). Refuses anything else with what is allowed."""
    allowed = ("a Node1D, a NodeGenericODE2 with one coordinate, a (node, coordinate) pair (Node1D, "
               "NodeGenericODE2, NodeRigidBodyRxyz / EP / RotVecLG, NodePoint, NodePoint2D, NodeRigidBody2D: "
               + ("a translation coordinate, e.g. (node, 0) for x" if kind == "translation" else
                  "a rotation-angle coordinate, e.g. (node, 5) for the z angle of a NodeRigidBodyRxyz")
               + ") or a MarkerNodeCoordinate")
    if isinstance(spec, exu.MarkerIndex):
        try:
            marker = mbs.GetMarker(spec)
        except Exception:
            raise ValueError(f"{what} = {spec!r}: not a marker of this system; allowed: {allowed}") from None
        if str(marker.get("markerType")) != "NodeCoordinate":
            raise ValueError(f"{what} = marker {int(spec)} is a {marker.get('markerType')} marker; allowed: {allowed}")
        node, coord = marker["nodeNumber"], int(marker["coordinate"])
    elif isinstance(spec, (tuple, list)):
        if len(spec) != 2 or not isinstance(spec[1], (int, np.integer)) or isinstance(spec[1], bool):
            raise ValueError(f"{what} = {spec!r}: a pair (node, coordinate index) with an int index; allowed: {allowed}")
        node, coord = spec[0], int(spec[1])
    elif isinstance(spec, (int, np.integer, exu.NodeIndex)) and not isinstance(spec, bool):
        node, coord = spec, None
    else:
        raise ValueError(f"{what} = {spec!r}: a {type(spec).__name__}; allowed: {allowed}")
    data, kind_name = _node_info(mbs, node, what)
    if kind_name == "GenericODE2":
        n = int(data.get("numberOfODE2Coordinates", 0))
        valid = tuple(range(n))
    elif kind_name in _NODE_COORDINATES:
        n, trans, rot = _NODE_COORDINATES[kind_name]
        valid = trans if kind == "translation" else rot
    else:
        raise ValueError(f"{what} = {spec!r}: node {int(node)} is a {kind_name or 'unknown'} node, which has no "
                         f"usable ODE2 coordinate; allowed: {allowed}")
    if coord is None:
        if n != 1:
            raise ValueError(f"{what} = {spec!r}: node {int(node)} is a {kind_name} node with {n} coordinates: say "
                             f"which one, as ({int(node)}, coordinate); valid coordinates here: {list(valid)}")
        coord = 0
    if coord not in valid:
        word = "translation" if kind == "translation" else "rotation-angle"
        raise ValueError(f"{what} = {spec!r}: coordinate {coord} of a {kind_name} node is not a {word} coordinate; "
                         f"valid: {list(valid) or 'none (this node type has no ' + word + ' coordinate usable here)'}")
    return exu.NodeIndex(int(node)), coord, n


def _wheel_specs(mbs, wheel_nodes, vehicle=None):
    """((node_l, coord_l, n_l), (node_r, coord_r, n_r)) of ``add_drive(wheel_nodes=)``; refuses a wheel that
    is the vehicle's coordinate (``vehicle``, from ``vehicle_node``) or a translation (:func:`_refuse_translation`)."""
    w = tuple(wheel_nodes) if isinstance(wheel_nodes, (tuple, list)) else None
    if w is None or len(w) not in (2, 3):
        raise ValueError(f"wheel_nodes = {wheel_nodes!r}: allowed: (node_l, node_r), (node_l, node_r, coordinate), "
                         f"((node_l, coord_l), (node_r, coord_r)) or two MarkerNodeCoordinate markers")
    if len(w) == 3:
        w = ((w[0], w[2]), (w[1], w[2]))
    specs = tuple(_coordinate_spec(mbs, s, f"wheel_nodes[{j}]", "rotation") for j, s in enumerate(w))
    if (int(specs[0][0]), specs[0][1]) == (int(specs[1][0]), specs[1][1]):
        raise ValueError(f"wheel_nodes = {wheel_nodes!r}: both wheels are the same coordinate; the axle halves need "
                         f"two wheel coordinates")
    for j, (node, coord, _) in enumerate(specs):
        if vehicle is not None and (int(node), coord) == (int(vehicle[0]), vehicle[1]):
            raise ValueError(f"wheel_nodes[{j}] = {w[j]!r}: coordinate {coord} of node {int(node)} is the vehicle's "
                             f"position (vehicle_node), a translation [m]; a wheel coordinate is the wheel's rotation "
                             f"angle [rad]: give the wheel's own node")
        _refuse_translation(mbs, node, coord, f"wheel_nodes[{j}] = {w[j]!r}")
    return specs


def _refuse_translation(mbs, node, coord, what):
    """Refuse a one-coordinate node that carries a translational mass (``ObjectMass1D``, e.g. a vehicle of
    ``add_vehicle_mass``) as a wheel: its coordinate is a position [m], not an angle [rad]."""
    if str(mbs.GetNode(node).get("nodeType", "")) != "1D":
        return  # the other node types' rotation coordinates are checked by _coordinate_spec
    for i in range(mbs.systemData.NumberOfObjects()):
        obj = mbs.GetObject(i)
        if str(obj.get("objectType")) == "Mass1D" and int(obj.get("nodeNumber", -1)) == int(node):
            raise ValueError(f"{what}: node {int(node)} carries the translational mass {obj.get('name') or i!r} "
                             f"(ObjectMass1D of {obj.get('mass', 0.0):g} kg): its coordinate is a position "
                             f"[m], not a wheel's rotation angle [rad]; give a node with an ObjectRotationalMass1D "
                             f"(or a rigid body's rotation coordinate)")


def _initial_velocity(mbs, node, coord):
    data = mbs.GetNode(node)
    v = data.get("initialVelocities", data.get("initialCoordinates_t", None))
    if v is None:
        return 0.0
    v = np.atleast_1d(np.asarray(v, dtype=float))
    return float(v[coord]) if coord < v.size else 0.0


def _check_initial_speeds(mbs, params, vehicle, wheels, y0):
    """Warn where the user's vehicle or wheels start at another speed than the drive's initial state (the
    creep would start far from its value: e.g. a vehicle at 1 m/s under a drive at synchronous speed)."""
    import warnings

    from ..checks import DriveWarning
    checks = []
    if vehicle is not None:
        checks.append(("vehicle_node", vehicle[0], vehicle[1], y0[15], "track.V (and initial.state = \"rolling\" "
                                                                    "for a start without creep)"))
    if wheels is not None:
        for j, (node, coord, _) in enumerate(wheels):
            checks.append((f"wheel_nodes[{j}]", node, coord, y0[6 + j], "the speed items.initial['wheel_l'/'wheel_r'] "
                                                                       "(models.initial.initial_state)"))
    for what, node, coord, want, fix in checks:
        have = _initial_velocity(mbs, node, coord)
        if abs(have - want) > 1e-9 * max(1.0, abs(want)):
            warnings.warn(f"{what}: initial speed {have:.6g} (node {int(node)}, coordinate {coord}) differs from the "
                          f"drive's initial state {want:.6g}; the drive starts from its parameters, so the creep "
                          f"starts off its value. Give the node {fix}", DriveWarning, stacklevel=3)


def _normal_force_spec(normal_force):
    """None, (N_l, N_r) constants, or a callable f(mbs, t) -> (N_l, N_r)."""
    if normal_force is None or callable(normal_force):
        return normal_force
    try:
        vals = (float(normal_force),) * 2 if np.ndim(normal_force) == 0 else tuple(float(v) for v in normal_force)
    except (TypeError, ValueError):
        vals = ()
    if len(vals) != 2 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"normal_force = {normal_force!r}: allowed: None (from the parameters), a positive number "
                         f"or a pair (N_l, N_r) [N], or a function f(mbs, t) -> (N_l, N_r)")
    return vals

