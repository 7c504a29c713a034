"""The package's vehicle with its bogie frames on traction rods (``locomotive.rod_stiffness``,
``rod_damping``; docs/vehicle.md "Bogies on traction rods"): the checks of the keys, the masses on each
coordinate, the Exudyn items (a ``Node1D`` + ``ObjectMass1D`` per bogie, an
``ObjectConnectorCoordinateSpringDamper`` per rod) and the hand-built matrices of this vehicle
(``models.bogie_reference``).

The default ``rod_stiffness = "rigid"`` is today's vehicle: one coordinate x for the whole train, each bogie
rigidly part of the car body. With a rod, bogie j has its own longitudinal coordinate x_j carrying the bogie
frame and its wheelsets (``bogie_mass`` + Σ ``wheelset.m`` of its axles, as the load transfer's m_b' lumps
them), the car body x_c carries the car body and the trailing load; the rod's force
k·(x_j − x_c) + c·(ẋ_j − ẋ_c) ties them; each axle's creep forces push its bogie; the running resistance acts
on the body. The masses add up to ``VehicleParameters.mass``.
"""
from __future__ import annotations

import math

import numpy as np

from .parameters import ConfigError

#: ``locomotive.rod_stiffness`` of today's vehicle: the bogies rigidly part of the car body, no bogie coordinates.
RIGID = "rigid"


def check_rods(v):
    """Refuse bad ``rod_stiffness`` / ``rod_damping`` of the ``VehicleParameters`` ``v`` by name."""
    k, c = v.rod_stiffness, v.rod_damping
    number = isinstance(k, (int, float)) and not isinstance(k, bool)
    if not (k == RIGID or (number and math.isfinite(k) and k > 0)):
        zero = (" (0 would be no rod at all, a bogie free of the body; the rigid vehicle is spelled "
                f"\"{RIGID}\")") if number and k == 0 else ""
        raise ConfigError(f"locomotive.rod_stiffness = {k!r}: must be \"{RIGID}\" (default: the bogies rigidly part "
                          f"of the car body) or a finite number > 0 [N/m], the traction rod between each bogie frame "
                          f"and the car body{zero}")
    if not (isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) and c >= 0):
        raise ConfigError(f"locomotive.rod_damping = {c!r}: must be a finite number >= 0 [N s/m]")
    if k == RIGID and c != 0:
        raise ConfigError(f"locomotive.rod_damping = {c!r} with rod_stiffness = \"{RIGID}\": a rigid rod has no "
                          f"damping; give rod_stiffness > 0 [N/m] too, or leave rod_damping out")
    if k != RIGID and not v.bogie_mass > 0:
        raise ConfigError(f"locomotive.rod_stiffness = {k!r} with bogie_mass = {v.bogie_mass!r}: bogies on rods need "
                          f"their frames' mass, bogie_mass > 0 [kg] (0 lumps the bogies into the car body)")


def has_rods(v) -> bool:
    return v.rod_stiffness != RIGID


def masses(v):
    """(m_c, m_b): the car body's coordinate's mass (car body + trailing load) [kg] and each bogie's (frame +
    its wheelsets), front first; m_c + Σ m_b = ``v.mass``."""
    which = v._geometry()[2]
    m_b = np.array([v.bogie_mass + sum(p.wheelset.m for p, b in zip(v.axles, which) if b == j)
                    for j in range(len(v.bogies))], dtype=float)
    return float(v.car_body_mass + v.trailing_mass), m_b


def rod_matrices(v):
    """(M, K, D) of the bogies and the car body on their rods alone, on (x of each bogie, x_c): the rods' share of
    :func:`block_matrices` (no drives, no creep, no resistance); each rod k·(x_j − x_c) + c·(ẋ_j − ẋ_c)."""
    m_c, m_b = masses(v)
    nb = len(m_b)
    stretch = np.hstack([np.eye(nb), -np.ones((nb, 1))])  # x_j − x_c of each rod
    return (np.diag(np.append(m_b, m_c)), float(v.rod_stiffness) * stretch.T @ stretch,
            float(v.rod_damping) * stretch.T @ stretch)


def check_names(mbs, v, name):
    """Refuse a vehicle ``name`` whose bogie or rod names (``<name>_bogie1``, ``<name>_rod1``, …) ``mbs`` holds."""
    from .exudyn_drive.items import _item_names
    names = [f"{name}_{part}{j + 1}" for j in range(len(v.bogies)) for part in ("bogie", "rod")]
    clash = sorted(set(names) & _item_names(mbs))
    if clash:
        raise ValueError(f"add_vehicle(name={name!r}): the system already has items named {', '.join(clash)}; give "
                         f"the vehicle another name")


def add_bogies(mbs, v, body, name):
    """Each bogie of ``v`` as a ``Node1D`` + ``ObjectMass1D`` (``<name>_bogie1`` …, at x = 0 with the speed
    ``v.V0``) on a rod to the car body's node ``body`` (``<name>_rod1`` …: ``ObjectConnectorCoordinateSpringDamper``,
    force k·(x_j − x_c) + c·(ẋ_j − ẋ_c)). Returns (bogie nodes, rod objects)."""
    from exudyn.itemInterface import MarkerNodeCoordinate, Node1D, ObjectConnectorCoordinateSpringDamper, ObjectMass1D
    check_names(mbs, v, name)
    m_body = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=body, coordinate=0))
    nodes, rods = [], []
    for j, m in enumerate(masses(v)[1]):
        node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialVelocities=[v.V0],
                                  name=f"{name}_bogie{j + 1}"))
        mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=float(m), name=f"{name}_bogie{j + 1}"))
        m_bogie = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        rods.append(mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[m_body, m_bogie], stiffness=float(v.rod_stiffness), damping=float(v.rod_damping),
            name=f"{name}_rod{j + 1}")))
        nodes.append(node)
    return nodes, rods


def add_motion_sensors(mbs, drive, body, bogies, name):
    """Sensors of the car body's and each bogie's x and V (named ``<name>_body_x``, ``<name>_bogie1_V``, …),
    stored with the first drive's (so that ``sensor_data`` collects them with its own, piece by piece): keys
    ``body.x``, ``body.V``, ``bogieJ.x``, …"""
    import exudyn as exu
    from exudyn.itemInterface import SensorNode
    OVT = exu.OutputVariableType
    for key, node in (("body", body), *((f"bogie{j + 1}", n) for j, n in enumerate(bogies))):
        for part, ovt in (("x", OVT.Coordinates), ("V", OVT.Coordinates_t)):
            drive.sensors[f"{key}.{part}"] = mbs.AddSensor(SensorNode(
                nodeNumber=node, outputVariableType=ovt, storeInternal=True, writeToFile=False,
                name=f"{name}_{key}_{part}"))


def motion_columns(data, nb):
    """(body (x, V), [(x, V)] of each bogie) from the first drive's sensor data (:func:`add_motion_sensors`)."""
    def pair(key):
        return data[f"{key}.x"][:, 1], data[f"{key}.V"][:, 1]
    return pair("body"), [pair(f"bogie{j + 1}") for j in range(nb)]


def block_matrices(v, include_creep=False, state=None):
    """Hand-built (M, K, D) of the rod vehicle ``v`` on (φ_1 … φ_4 of each axle, x of each bogie, x_c)
    (``models.bogie_reference.bogie_block_matrices``), with the running resistance's slope F_res'(V) on the body;
    ``state`` = (wheel speeds (n, 2), bogie speeds (nb,)[, the body's speed]) where the creep's slopes and the
    resistance's slope are taken (default: the initial speed)."""
    from .bogie_reference import bogie_block_matrices
    m_c, m_b = masses(v)
    nb = len(v.bogies)
    V_body = state[2] if state is not None and len(state) > 2 else (
        float(np.mean(state[1])) if state is not None else v.V0)
    e = 1e-6 * max(1.0, abs(V_body))
    c_body = (sum(v.running_resistances(V_body + e)) - sum(v.running_resistances(V_body - e))) / (2 * e) \
        if any(v.resistance) else 0.0
    which = v._geometry()[2]
    return bogie_block_matrices(v.axles, [int(b) for b in which], m_c, m_b, [float(v.rod_stiffness)] * nb,
                                [float(v.rod_damping)] * nb, include_creep=include_creep,
                                state=None if state is None else state[:2], c_body=c_body)
