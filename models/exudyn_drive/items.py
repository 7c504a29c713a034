"""What a drive is in the user's system: :class:`DriveItems`, the indices of its Exudyn items keyed by the
physical part; the drives' names (``<name>.<part>``, checked against the system's items); the one rail
ground every drive and vehicle of a system shares; and a node's coordinate read back from Exudyn's output."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
from exudyn.itemInterface import NodePointGround

DRIVES_KEY = "wheelset_drive_names"  # in mbs.variables: the names of the drives added to that system
GROUND_NAME = "rail"


@dataclass
class DriveItems:
    """Indices of the drive's Exudyn items, keyed by the physical part.

    ``nodes``: rotor, pinion, gear (``None`` in the reduced form), wheel_l, wheel_r, motor (the ODE1
    node: i_s_alpha, i_s_beta, i_r_d, i_r_q, E_el). ``markers``: coordinate markers of the five inertias
    (gear is ``None`` in the reduced form) — attach further items to these. ``objects``: rotor, pinion,
    gear, wheel_l, wheel_r, clutch, axle_l, axle_r, gear_mesh (``None`` in the reduced form), motor.
    ``objects`` also holds contact (the wheel–rail contact object). ``loads``: motor_torque (``ode1``
    motor form only). ``sensors``: Exudyn sensors of the states, creep torques and, with a vehicle node,
    its speed; :func:`timeseries_from_sensors` turns them into the time series.

    The keys are the unprefixed parts; the Exudyn names are ``<name>.<part>`` and ``item_names`` lists them
    all. With the user's own wheels (``own_wheels`` False) ``nodes["wheel_l"]`` / ``["wheel_r"]`` are the
    user's nodes, ``wheel_coordinates`` the coordinates used, ``objects["wheel_l"]`` None. ``vehicle`` is
    the (node, coordinate, node size) the vehicle speed comes from; ``wheel_loads(t)`` the wheel loads held
    over each step (docs/vehicle.md). Over a rigid-body vehicle node the contact may be split
    (``contact_l``, ``contact_r``, or ``contact`` with ``vehicle_views`` on the nodes ``vehicle_mirror`` and
    ``traction``:
    ``contact_split``); with ``mount`` the rotor and pinion coordinates are relative to the mount and
    ``objects["mount"]`` carries its reactions (``mount``).
    """

    gear: str
    nodes: dict = field(default_factory=dict)
    markers: dict = field(default_factory=dict)
    objects: dict = field(default_factory=dict)
    loads: dict = field(default_factory=dict)
    sensors: dict = field(default_factory=dict)
    vehicle_node: object = None
    symbolic: list = field(default_factory=list)  # keeps symbolic user functions alive
    motor: str = "charges"
    params: object = None  # the DriveParameters the drive was built with
    contact_switch: object = None  # the symbolic real (or list) that switches the contact forces on
    controller: object = None  # with supply.kind = "foc": the sampled-data controller (DriveController)
    name: str = ""  # the prefix of the drive's item names
    vehicle: object = None  # (node, coordinate, number of node coordinates) of the vehicle speed, or None
    own_wheels: bool = True  # the drive added its own wheel inertias (else: the user's wheel coordinates)
    wheel_coordinates: dict = field(default_factory=dict)  # wheel_l, wheel_r: the coordinate index in its node
    initial: dict = field(default_factory=dict)  # part: (angle, speed) at t = 0 (for the user's own wheels)
    normal_force: object = None  # with a normal-force function: the named symbolic reals (N_l, N_r)
    N_now: object = None  # with a normal-force function: its last value (N_l, N_r) [N]
    N_log: list = field(default_factory=list)  # with a normal-force function: (t_step_start, N_l, N_r)
    N_static: tuple = ()  # the wheel loads (N_l, N_r) [N] at the start (constant without a function)
    item_names: list = field(default_factory=list)  # every node/object/marker/load/sensor name it added
    sensor_columns: dict = field(default_factory=dict)  # sensor key: coordinate of a multi-coordinate node
    tables: object = None  # the contact's ContactTables, once needed
    creep_function: str = "symbolic"  # the contact's force function as built ("python" over rigid bodies)
    notes: list = field(default_factory=list)  # what the builder chose on its own, in words
    mount: object = None  # (node, coordinate, node size) of the body the motor and gearbox sit on, or None

    def wheel_loads(self, t):
        """(n, 2) wheel loads [N] held over the step that ends at each time of ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        log = np.array(self.N_log, dtype=float).reshape(-1, 3)
        log_t = np.concatenate([[-np.inf], log[:, 0]])
        vals = np.vstack([np.asarray(self.N_static, dtype=float).reshape(1, 2), log[:, 1:]])
        j = np.searchsorted(log_t, t - 1e-9 * self.params.simulation.h, side="left") - 1
        return vals[np.clip(j, 0, len(vals) - 1)]


def _item_names(mbs):
    """Every name of the nodes, objects, markers, loads and sensors already in ``mbs``."""
    sd = mbs.systemData
    names = set()
    for count, get in ((sd.NumberOfNodes(), mbs.GetNode), (sd.NumberOfObjects(), mbs.GetObject),
                       (sd.NumberOfMarkers(), mbs.GetMarker), (sd.NumberOfLoads(), mbs.GetLoad),
                       (sd.NumberOfSensors(), mbs.GetSensor)):
        for i in range(count):
            names.add(get(i).get("name", ""))
    return names


def check_system(where, mbs):
    """Refuse, by name, a system that is not an ``exu.MainSystem`` (``None``, an ``exu.SystemContainer``)."""
    import exudyn as exu

    from ..parameters import ConfigTypeError
    if not isinstance(mbs, exu.MainSystem):
        raise ConfigTypeError(f"{where}(mbs={mbs!r:.60}): a {type(mbs).__name__}; must be an exudyn MainSystem "
                              f"(SC = exu.SystemContainer(); mbs = SC.AddSystem())")


def _drive_name(mbs, name):
    """The drive's name: given (checked against the system's items) or the first free ``axleK``."""
    names = _item_names(mbs)
    used = set(mbs.variables.get(DRIVES_KEY, ()))
    if name is None:
        k = 1
        while f"axle{k}" in used or any(n.startswith(f"axle{k}.") for n in names):
            k += 1
        return f"axle{k}"
    if not isinstance(name, str) or not name or "." in name or name.strip() != name:
        raise ValueError(f"add_drive(name={name!r}): must be a non-empty str without '.' or surrounding blanks, "
                         f"e.g. 'axle1'")
    if name in used:
        raise ValueError(f"add_drive(name={name!r}): a drive of that name is already in this system (drives: "
                         f"{', '.join(sorted(used))}); give each drive its own name")
    clash = sorted(n for n in names if n.startswith(name + "."))
    if clash:
        raise ValueError(f"add_drive(name={name!r}): the system already has items named {', '.join(clash[:5])}"
                         f"{' ...' if len(clash) > 5 else ''}; the drive's items would be named '{name}.<part>': "
                         f"choose another name")
    return name


def rail_ground(mbs):
    """The system's one rail ground: the ``NodePointGround`` named ``rail``, found or created."""
    for i in range(mbs.systemData.NumberOfNodes()):
        node = mbs.GetNode(i)
        if node.get("name") == GROUND_NAME:
            if str(node.get("nodeType")) != "PointGround":
                raise ValueError(f"the node named {GROUND_NAME!r} (node {i}) is a {node.get('nodeType')} node: the "
                                 f"drives' rail ground must be a NodePointGround; rename your node")
            return exu.NodeIndex(i)
    return mbs.AddNode(NodePointGround(name=GROUND_NAME))


def _scalar(value):
    """A one-coordinate node's output as a float (Exudyn gives a float or a one-entry vector)."""
    return float(value) if np.ndim(value) == 0 else float(value[0])


def _coordinate(value, j):
    """Coordinate ``j`` of a node output (Exudyn gives a float for one-coordinate nodes, else a vector)."""
    return float(value) if np.ndim(value) == 0 else float(value[j])

