"""The wheelset drive as Exudyn multibody items (the solvers that use them: ``models.exudyn_solver``).

:func:`add_drive` adds the drive to a user's ``exu.MainSystem`` and returns :class:`DriveItems`, the
indices a user needs to connect it to a larger model. It does not assemble and does not solve:
add, then ``mbs.Assemble()``, then solve, as in any Exudyn script::

    SC = exu.SystemContainer(); mbs = SC.AddSystem()
    drive = add_drive(mbs, params, gear="reduced")       # "reduced" for RK44, "constraint" for implicit
    mbs.Assemble()
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)

The drive reads like the diagram of Fig. 1:

- five inertias, ``Node1D`` + ``ObjectRotationalMass1D``: rotor (I_s), pinion (I_z), gear (I_g), left wheel
  (I_kl), right wheel (I_kr);
- the disc clutch (k1, c1) between rotor and pinion, an ``ObjectConnectorCoordinateSpringDamper``;
- the gear mesh, gear angle = χ·pinion angle, in one of two forms:

  * ``gear="constraint"``: the gear has its own node, tied to the pinion by an
    ``ObjectConnectorCoordinate`` with ``factor1 = χ``; the axle halves are coordinate spring-dampers
    from the gear to each wheel. Exudyn's implicit solvers handle this; its explicit ones refuse a
    two-node coordinate constraint.
  * ``gear="reduced"``: the gear's inertia χ²·I_g sits on the pinion node (a second
    ``ObjectRotationalMass1D`` named ``gear``), and each axle half is an
    ``ObjectConnectorCoordinateSpringDamperExt`` acting on ``q_wheel − χ·q_pinion``. This is the form for
    explicit solvers (RK44).

- the motor, Eqs. (5)–(7), in one of two forms (same equations, same results):

  * ``motor="charges"`` (default): a ``NodeGenericODE2`` of electric charges whose velocities are the
    four currents (and a fifth coordinate whose velocity is ∫p_el dt), and an ``ObjectGenericODE2`` on
    the rotor and charge nodes with the inductance matrix as mass matrix; its force function reads only
    its own nodes, so it is an Exudyn symbolic user function, evaluated in C++;
  * ``motor="ode1"``: the currents (and ∫p_el dt) as a ``NodeGenericODE1`` with an ``ObjectGenericODE1``
    whose Python right-hand side reads the rotor speed, and the torque (Eq. 6) as a ``LoadCoordinate``
    Python user function on the rotor — the form to start from when the motor needs Python logic;

- the creep torques r·μ(s)·N (Eqs. 2–4) as coordinate spring-dampers from the rail to each wheel whose
  force function is the adhesion law (symbolic by default, or Python);
- Exudyn sensors for the states; ``timeseries_from_sensors`` gives the project's time series.

**Where the vehicle speed enters.** By default V is the constant of the parameters (an infinitely heavy
vehicle). Pass ``vehicle_node=`` a ``Node1D``, a ``(node, coordinate)`` pair of any node with a
longitudinal coordinate (e.g. a rigid body's x) or a ``MarkerNodeCoordinate``, and the creep reads V from
it and pushes it with μ·N per wheel (``runs/example_vehicle_mass.py``, ``runs/example_rigid_body.py``).

**Several drives.** Each drive's items are named ``<name>.<part>`` (``add_drive(..., name="axle1")``);
``models.vehicle.add_vehicle`` builds a whole vehicle of them (docs/vehicle.md).

Speed notes (``ode1`` form): Exudyn's explicit RK44 evaluates, per stage, the ODE1 right-hand sides
before the ODE2 loads. The motor's ODE1 function therefore computes the torque from the stage's currents
and leaves it for the rotor load, which saves one ``GetNodeOutput`` per stage; the rotor load checks the
stage time and falls back to reading the currents if that order ever changes. The cross-check tests
against the reference model (1e-6) would catch any inconsistency.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
import exudyn.solver  # noqa: F401  (attaches SolveDynamic, ComputeLinearizedSystem, ... to MainSystem)
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (LoadCoordinate, MarkerNodeCoordinate, Node1D, NodeGenericODE1, NodePointGround,
                                  ObjectConnectorCoordinate, ObjectConnectorCoordinateSpringDamper,
                                  ObjectConnectorCoordinateSpringDamperExt, ObjectGenericODE1, ObjectGenericODE2,
                                  NodeGenericODE2,
                                  ObjectMass1D, ObjectRotationalMass1D, SensorNode, SensorObject)

from electric.inverter import phase_references, pwm_voltage, symbolic_pwm_voltage
from electric.motor import park_torque

from .adhesion import KIND_EQ4
from .contact import WheelLaws, contact_tables, creep_speed, regularized_mu
from .initial import initial_state
from .results import CURRENT_LIMIT, OMEGA_LIMIT
from .timeseries import TimeSeries, derived_columns

OVT = exu.OutputVariableType
esym = exu.symbolic
CREEP_FUNCTIONS = ("symbolic", "python")
MOTOR_FORMS = ("charges", "ode1")
GEAR_FORMS = ("reduced", "constraint")
#: The ODE1 node's coordinates.
MOTOR_COORDINATES = ("i_s_alpha", "i_s_beta", "i_r_d", "i_r_q", "E_el")


class _Diverged(Exception):
    def __init__(self, name, t, value):
        super().__init__(f"{name} = {value!r} at t = {t:.6g} s")
        self.name, self.t, self.value = name, t, value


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
    over each step (docs/vehicle.md).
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

    def wheel_loads(self, t):
        """(n, 2) wheel loads [N] held over the step that ends at each time of ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        log = np.array(self.N_log, dtype=float).reshape(-1, 3)
        log_t = np.concatenate([[-np.inf], log[:, 0]])
        vals = np.vstack([np.asarray(self.N_static, dtype=float).reshape(1, 2), log[:, 1:]])
        j = np.searchsorted(log_t, t - 1e-9 * self.params.simulation.h, side="left") - 1
        return vals[np.clip(j, 0, len(vals) - 1)]


def add_drive(mbs, params, gear="reduced", vehicle_node=None, motor="charges", creep_function="symbolic",
              sensors=True, name=None, wheel_nodes=None, normal_force=None) -> DriveItems:
    """Add the drive of ``params`` to ``mbs``; return the item indices. No assembly, no solve.

    ``gear``: ``"reduced"`` (explicit solvers) or ``"constraint"`` (implicit solvers), see module doc.
    ``vehicle_node``: where the vehicle speed V [m/s] comes from (the creep uses it and the traction force
    acts on it): a node with one coordinate (``Node1D``, ``NodeGenericODE2`` with one coordinate), a
    ``(node, coordinate)`` pair (e.g. ``(body_node, 0)``, the x translation of a rigid-body node), or a
    ``MarkerNodeCoordinate``; ``None``: the constant V of the parameters. ``creep_function``:
    ``"symbolic"`` (an Exudyn symbolic user function, evaluated in C++) or ``"python"``. ``motor``:
    ``"charges"`` (symbolic, fast) or ``"ode1"`` (Python right-hand side), see the module doc. ``sensors``:
    add the time-series sensors (stored in memory).

    ``name``: prefix of every item's name (``"axle1"`` gives ``axle1.rotor``, ``axle1.phi_motor``, ...);
    ``None``: the first free ``axle1``, ``axle2``, ... A name already used in ``mbs`` is refused.
    ``wheel_nodes``: the user's own wheels instead of the drive's: ``(node_l, node_r)`` (one-coordinate
    nodes), ``(node_l, node_r, coordinate)``, ``((node_l, coord_l), (node_r, coord_r))`` or two
    ``MarkerNodeCoordinate`` markers; the coordinate is the wheel's rotation angle [rad], positive when
    rolling forward. The drive then adds no wheel inertia (the user's bodies carry it) and the user's
    wheels should start at ``items.initial["wheel_l"]`` / ``["wheel_r"]`` (angle, speed).
    ``normal_force``: the wheel loads N [N]: ``None`` (constant, from the parameters), a number or an
    ``(N_l, N_r)`` pair (constant), or a function ``f(mbs, t) -> (N_l, N_r)`` evaluated at the start of
    every step (a pre-step function; N then enters the C++ contact as named symbolic reals).
    """
    if gear not in GEAR_FORMS:
        raise ValueError(f"gear = {gear!r}: allowed: {', '.join(GEAR_FORMS)}")
    if creep_function not in CREEP_FUNCTIONS:
        raise ValueError(f"creep_function = {creep_function!r}: allowed: {', '.join(CREEP_FUNCTIONS)}")
    if motor not in MOTOR_FORMS:
        raise ValueError(f"motor = {motor!r}: allowed: {', '.join(MOTOR_FORMS)}")
    name = _drive_name(mbs, name)
    vehicle = _coordinate_spec(mbs, vehicle_node, "vehicle_node", "translation") if vehicle_node is not None else None
    wheels = _wheel_specs(mbs, wheel_nodes) if wheel_nodes is not None else None
    N_spec = _normal_force_spec(normal_force)
    d = params.drivetrain
    chi = d.chi
    y0 = initial_state(params)  # φ1..φ4, φ̇1..φ̇4, currents
    items = DriveItems(gear=gear, vehicle_node=vehicle[0] if vehicle else None, motor=motor, params=params,
                       name=name, vehicle=vehicle, own_wheels=wheels is None)
    items.initial = {"rotor": (y0[0], y0[4]), "pinion": (y0[1], y0[5]), "wheel_l": (y0[2], y0[6]),
                     "wheel_r": (y0[3], y0[7])}
    pre = name + "."
    _check_initial_speeds(mbs, params, vehicle, wheels, y0)

    def inertia(part, J, phi0, omega0, node=None):
        if node is None:
            node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[phi0],
                                      initialVelocities=[omega0], name=pre + part))
            items.nodes[part] = node
            items.markers[part] = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0,
                                                                     name=pre + part))
        items.objects[part] = mbs.AddObject(ObjectRotationalMass1D(nodeNumber=node, inertia=J, name=pre + part))
        return node

    n_rotor = inertia("rotor", d.I_s, y0[0], y0[4])
    n_pinion = inertia("pinion", d.I_z, y0[1], y0[5])
    if gear == "constraint":
        inertia("gear", d.I_g, chi * y0[1], chi * y0[5])
    else:
        inertia("gear", chi * chi * d.I_g, 0.0, 0.0, node=n_pinion)  # gear inertia reflected to the pinion
        items.nodes["gear"] = None
        items.markers["gear"] = None
    if wheels is None:
        inertia("wheel_l", d.I_kl, y0[2], y0[6])
        inertia("wheel_r", d.I_kr, y0[3], y0[7])
        items.wheel_coordinates = {"wheel_l": 0, "wheel_r": 0}
    else:
        items.wheel_coordinates = {}
        for part, (node, coord, _) in zip(("wheel_l", "wheel_r"), wheels):
            items.nodes[part] = node
            items.wheel_coordinates[part] = coord
            items.markers[part] = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=coord,
                                                                     name=pre + part))
            items.objects[part] = None
    m = items.markers

    items.objects["clutch"] = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[m["rotor"], m["pinion"]], stiffness=d.k1, damping=d.c1, name=pre + "clutch"))
    for side, k, c in (("l", d.k2, d.c2), ("r", d.k3, d.c3)):
        wheel = m["wheel_" + side]
        if gear == "constraint":
            obj = ObjectConnectorCoordinateSpringDamper(markerNumbers=[m["gear"], wheel], stiffness=k,
                                                        damping=c, name=pre + "axle_" + side)
        else:  # force on q_wheel − χ·q_pinion; generalized forces scale with the same factors
            obj = ObjectConnectorCoordinateSpringDamperExt(markerNumbers=[m["pinion"], wheel], stiffness=k,
                                                           damping=c, factor0=chi, factor1=1.0,
                                                           name=pre + "axle_" + side)
        items.objects["axle_" + side] = mbs.AddObject(obj)
    if gear == "constraint":  # q_gear = χ·q_pinion
        items.objects["gear_mesh"] = mbs.AddObject(ObjectConnectorCoordinate(
            markerNumbers=[m["gear"], m["pinion"]], factor1=chi, name=pre + "gear_mesh"))
    else:
        items.objects["gear_mesh"] = None

    if params.foc:
        items.controller = DriveController(params, items, y0)
    if motor == "charges":
        _add_motor_charges(mbs, params, items, n_rotor, y0[8:12])
    else:
        _add_motor(mbs, params, items, n_rotor, y0[8:12])
    _add_contact(mbs, params, items, vehicle, creep_function, y0, N_spec)
    if items.controller is not None:
        items.controller.attach(mbs)
    if sensors:
        _add_sensors(mbs, params, items)
    mbs.variables.setdefault(DRIVES_KEY, []).append(name)
    items.item_names = sorted(n for n in _item_names(mbs) if n.startswith(pre))
    return items


DRIVES_KEY = "wheelset_drive_names"  # in mbs.variables: the names of the drives added to that system
PRESTEP_KEY = "wheelset_drive_prestep"  # in mbs.variables: functions f(mbs, t_start) run before each step
GROUND_NAME = "rail"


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


def _wheel_specs(mbs, wheel_nodes):
    """((node_l, coord_l, n_l), (node_r, coord_r, n_r)) of ``add_drive(wheel_nodes=)``."""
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
    return specs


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

    from .checks import DriveWarning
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


def _add_motor_charges(mbs, params, items, n_rotor, currents0):
    """The motor as electrical charges: Eq. (5) is L·q̈ + R(φ̇₁)·q̇ = u(t) for charge coordinates q with
    q̇ = (i_s_alpha, i_s_beta, i_r_d, i_r_q) — second-order equations with the constant inductance
    matrix as mass matrix (the Lagrange form of the circuit equations). One ``ObjectGenericODE2`` on the
    rotor node and a ``NodeGenericODE2`` of charges carries Eqs. (5)–(7); its force function reads only
    its own nodes (rotor speed, currents), so it can be an Exudyn symbolic user function, evaluated in
    C++. A fifth unit-mass coordinate with force p_el integrates Eq. (7): its velocity is ∫p_el dt."""
    km = params.motor.k
    Rs, Rr, p, M, Lrr, u_amp, omega_e = km.Rs, km.Rr, km.p, km.M, km.Lrr, km.u_amp, km.omega_e
    L = params.motor.inductance_matrix()
    n_motor = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * 5, initialCoordinates=[0.0] * 5,
                                          initialCoordinates_t=list(currents0) + [0.0],
                                          numberOfODE2Coordinates=5, name=items.name + ".motor"))
    items.nodes["motor"] = n_motor
    mass = np.zeros((6, 6))
    mass[1:5, 1:5] = L
    mass[5, 5] = 1.0

    def motor_force(mbs, t, itemNumber, q, q_t):
        q_t.SetVector([0.0] * 6)  # the recorder creates the argument vectors empty: give them their size
        omega = q_t[0]
        ia, ib, ird, irq = q_t[1], q_t[2], q_t[3], q_t[4]
        if items.controller is None:
            ua = u_amp * esym.cos(omega_e * t)   # Eq. (5): the line
            ub = u_amp * esym.sin(omega_e * t)
        else:
            ua, ub = items.controller.symbolic_voltage(t)
        p_omega = p * omega
        return [p * M * (ib * ird - ia * irq),                                  # Eq. (6) on the rotor
                ua - Rs * ia, ub - Rs * ib,                                     # Eq. (5), u − R(φ̇₁)·i
                -(M * p_omega * ib + Rr * ird + p_omega * Lrr * irq),
                M * p_omega * ia + p_omega * Lrr * ird - Rr * irq,
                ua * ia + ub * ib]                                              # Eq. (7) integrand
    uf = CreateSymbolicUserFunction(mbs, motor_force, "forceUserFunction", itemTypeName="ObjectGenericODE2")
    items.symbolic.append(uf)
    items.objects["motor"] = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n_rotor, n_motor], massMatrix=mass,
                                                             forceUserFunction=uf, name=items.name + ".motor"))


def _add_motor(mbs, params, items, n_rotor, currents0):
    km = params.motor.k
    u_amp, omega_e = km.u_amp, km.omega_e
    get = mbs.GetNodeOutput
    velocity = OVT.Coordinates_t
    cos, sin = math.cos, math.sin
    # the torque of the last ODE1 evaluation, for the rotor load of the same stage: [t, T]
    cache = [math.nan, 0.0]
    last = [math.nan, None, None, -1]  # the last evaluation: t, q, result, controller sample number
    CURRENT_LIMIT2 = CURRENT_LIMIT * CURRENT_LIMIT

    n_motor = mbs.AddNode(NodeGenericODE1(referenceCoordinates=[0.0] * 5,
                                          initialCoordinates=list(currents0) + [0.0],
                                          numberOfODE1Coordinates=5, name=items.name + ".motor"))
    items.nodes["motor"] = n_motor

    Rs, Rr, p, M, Lrr, g_s, g_m, g_r = km.Rs, km.Rr, km.p, km.M, km.Lrr, km.g_s, km.g_m, km.g_r
    pM = p * M

    def motor_rhs(mbs, t, itemNumber, q):
        """Eq. (5) for di/dt, and dE/dt = p_el (Eq. 7); leaves Eq. (6)'s torque for the rotor load.
        The body is ``electric.motor.park_didt`` / ``park_torque`` / ``park_power`` written inline (three
        Python calls fewer per evaluation); tests/test_exudyn.py checks it against them."""
        ctrl = items.controller
        if t == last[0] and q == last[1] and (ctrl is None or ctrl.version == last[3]):
            return last[2]  # RK44 evaluates the end state of a step twice: once more as the next stage 1
        omega = get(n_rotor, velocity)
        ia, ib, ird, irq, _ = q
        if not -OMEGA_LIMIT < omega < OMEGA_LIMIT:  # also catches NaN
            raise _Diverged("omega_motor", t, omega)
        if not ia * ia + ib * ib + ird * ird + irq * irq < CURRENT_LIMIT2:
            raise _Diverged("motor currents (i_s_alpha, i_s_beta, i_r_d, i_r_q)", t, (ia, ib, ird, irq))
        if ctrl is None:
            we_t = omega_e * t
            ua = u_amp * cos(we_t)
            ub = u_amp * sin(we_t)
        else:
            ua, ub = ctrl.voltage(t)
        p_omega = p * omega
        r1 = ua - Rs * ia
        r2 = ub - Rs * ib
        r3 = -(M * p_omega * ib + Rr * ird + p_omega * Lrr * irq)
        r4 = M * p_omega * ia + p_omega * Lrr * ird - Rr * irq
        cache[0] = t
        cache[1] = pM * (ib * ird - ia * irq)
        result = [g_s * r1 - g_m * r3, g_s * r2 - g_m * r4, g_r * r3 - g_m * r1, g_r * r4 - g_m * r2,
                  ua * ia + ub * ib]
        last[0] = t
        last[1] = q
        last[2] = result
        last[3] = ctrl.version if ctrl is not None else -1
        return result

    items.objects["motor"] = mbs.AddObject(ObjectGenericODE1(nodeNumbers=[n_motor], rhsUserFunction=motor_rhs,
                                                             name=items.name + ".motor"))

    def motor_torque(mbs, t, load):
        if t == cache[0]:
            return cache[1]
        ia, ib, ird, irq = get(n_motor, OVT.Coordinates).tolist()[:4]
        return park_torque(ia, ib, ird, irq, km)

    items.loads["motor_torque"] = mbs.AddLoad(LoadCoordinate(markerNumber=items.markers["rotor"], load=0.0,
                                                             loadUserFunction=motor_torque,
                                                             name=items.name + ".motor_torque"))


def _add_contact(mbs, params, items, vehicle, creep_function, y0, N_spec=None):
    """The wheel–rail contact of both wheels (``models.contact``) as one ``ObjectGenericODE2`` over the
    wheel nodes, a ``NodeGenericODE2`` of two creep coordinates whose velocities are the creep torques
    (with relaxation: (L/V̄)·dT/dt + T = T*, the lag as a first-order equation on those velocities, mass
    1), and the vehicle node (if any). Its force function is the adhesion law of each wheel at the
    vehicle's position — a symbolic user function evaluated in C++, or Python. It applies −T_i to each
    wheel and Σ T_i/r_i to the vehicle. With a constant V the position is V·t. A named symbolic real
    ``<name>.contact_on`` multiplies every force, so that a linearization can leave the contact out.

    The wheel and vehicle nodes may have several coordinates (a rigid body): the object's coordinate
    vector is the concatenation of its nodes' coordinates, and the force function reads and drives only
    the chosen coordinate of each (its offset in that vector)."""
    ct = contact_tables(params)
    relax = ct.relaxation_length > 0.0
    pre = items.name + "."
    nodes, offsets = [], []
    size = 0

    def add(node, coord, n):
        nonlocal size
        for j, nd in enumerate(nodes):  # a node already in the list (both wheels or the vehicle on one body)
            if int(nd) == int(node):
                return offsets[j] + coord
        nodes.append(node)
        offsets.append(size)
        size += n
        return offsets[-1] + coord

    i_wheel = []
    for part in ("wheel_l", "wheel_r"):
        node = items.nodes[part]
        n_coord = len(mbs.GetNode(node)["referenceCoordinates"])
        i_wheel.append(add(node, items.wheel_coordinates[part], n_coord))
    i_creep = None
    if relax:
        items.nodes["creep"] = mbs.AddNode(NodeGenericODE2(
            referenceCoordinates=[0.0, 0.0], initialCoordinates=[0.0, 0.0], initialCoordinates_t=[y0[12], y0[13]],
            numberOfODE2Coordinates=2, name=pre + "creep"))
        i_creep = add(items.nodes["creep"], 0, 2)
    i_veh = add(*vehicle) if vehicle is not None else None
    n = size
    mass = np.zeros((n, n))
    if relax:
        mass[i_creep, i_creep] = mass[i_creep + 1, i_creep + 1] = 1.0
    V0 = params.V
    r = (ct.r_l, ct.r_r)
    N = (ct.N_l, ct.N_r) if N_spec is None or callable(N_spec) else N_spec
    items.N_static = (float(N[0]), float(N[1]))
    laws = WheelLaws(params)
    L, s_r, v_min = ct.relaxation_length, ct.s_reg, ct.v_min
    if creep_function == "symbolic" and n > SYMBOLIC_MAX_COORDINATES:
        # Exudyn 1.13.6 crashes (free(): invalid pointer) on indexing a symbolic vector of 8 or more entries:
        # the contact over rigid-body nodes (6 coordinates each) takes the Python force function
        creep_function = "python"
        items.notes.append(f"the contact spans {n} coordinates (multi-coordinate nodes): its force function is "
                           f"Python, as Exudyn's symbolic vectors hold at most {SYMBOLIC_MAX_COORDINATES} entries")
    items.creep_function = creep_function
    on = esym.Real(pre + "contact_on", 1.0) if creep_function == "symbolic" else [1.0]
    items.contact_switch = on
    if callable(N_spec):
        if creep_function == "symbolic":
            reals = [esym.Real(pre + "N_l", N[0]), esym.Real(pre + "N_r", N[1])]
            setter = reals
        else:
            reals = [N[0], N[1]]
            setter = None
        items.normal_force = reals

        def update_load(mbs, t):
            N_l, N_r = N_spec(mbs, t)
            items.N_now = (float(N_l), float(N_r))
            items.N_log.append((t, items.N_now[0], items.N_now[1]))
            if setter is not None:
                setter[0].SetValue(float(N_l))
                setter[1].SetValue(float(N_r))
            else:
                reals[0], reals[1] = float(N_l), float(N_r)
        add_prestep(mbs, update_load)
        items.N_now = (float(N[0]), float(N[1]))  # the static loads until the first step
        N = reals
    iw = i_wheel
    ic = i_creep

    if creep_function == "symbolic":
        def contact_force(mbs, t, itemNumber, q, q_t):
            q.SetVector([0.0] * n)  # the recorder creates the argument vectors empty: give them their size
            q_t.SetVector([0.0] * n)
            if i_veh is not None:
                x, V = q[i_veh], q_t[i_veh]
                V_reg = esym.max(esym.abs(V), v_min)
            else:
                x, V, V_reg = V0 * t, V0, max(abs(V0), v_min)
            f = [0.0] * n
            T = []
            for j, side in enumerate(("l", "r")):
                w = r[j] * q_t[iw[j]] - V
                s = w / V_reg
                T_star = (r[j] * N[j]) * _symbolic_wheel_mu(laws, side, x, s, w, s_r, V_reg)
                if relax:
                    T.append(q_t[ic + j])
                    f[ic + j] = on * ((V_reg / L) * (T_star - q_t[ic + j]))
                else:
                    T.append(T_star)
                f[iw[j]] = on * (-T[j])
            if i_veh is not None and not relax:
                # T[j] is the law's whole expression tree, needed on the wheel and on the vehicle rows; Exudyn's
                # symbolic trees share no subexpressions, so written twice it is evaluated twice. As the
                # product of a constant matrix and the vector (T_l, T_r) it is evaluated once per call.
                B = np.zeros((n, 2))
                for j in range(2):
                    B[iw[j], j] = -1.0
                    B[i_veh, j] = 1.0 / r[j]
                return esym.Matrix(B.tolist()) * esym.Vector([on * T[0], on * T[1]])
            if i_veh is not None:
                f[i_veh] = on * (T[0] / r[0] + T[1] / r[1])
            return f
        uf = CreateSymbolicUserFunction(mbs, contact_force, "forceUserFunction", itemTypeName="ObjectGenericODE2")
        items.symbolic.append(uf)
    else:
        def uf(mbs, t, itemNumber, q, q_t):
            if i_veh is not None:
                x, V = q[i_veh], q_t[i_veh]
            else:
                x, V = V0 * t, V0
            V_reg = creep_speed(V, v_min)
            f = [0.0] * n
            T = [0.0, 0.0]
            for j, side in enumerate(("l", "r")):
                law = laws.at(side, x)
                w = r[j] * q_t[iw[j]] - V
                T_star = r[j] * N[j] * regularized_mu(law.kind, w / V_reg, w, law.coefficients, s_r, V_reg)
                if relax:
                    T[j] = q_t[ic + j]
                    f[ic + j] = on[0] * (V_reg / L) * (T_star - T[j])
                else:
                    T[j] = T_star
                f[iw[j]] += -on[0] * T[j]
            if i_veh is not None:
                f[i_veh] += on[0] * (T[0] / r[0] + T[1] / r[1])
            return f
    items.objects["contact"] = mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=mass,
                                                               forceUserFunction=uf, name=pre + "contact"))


#: The largest coordinate vector a symbolic ObjectGenericODE2 function can index in Exudyn 1.13.6 (8 or more
#: entries crash the process on the first index).
SYMBOLIC_MAX_COORDINATES = 7


def add_prestep(mbs, function):
    """Run ``function(mbs, t_start)`` at the start of every step (with the drive controllers), ``t_start``
    the start of the coming step. Installs the system's pre-step function :func:`run_controllers`."""
    mbs.variables.setdefault(PRESTEP_KEY, []).append(function)
    mbs.SetPreStepUserFunction(run_controllers)


def _symbolic_wheel_mu(laws, side, x, s, w, s_r, V_reg):
    """μ of wheel ``side`` as a symbolic expression: its law, or a patch's where the wheel is on it, each
    made linear through zero below ``s_r`` (``models.contact.regularized_mu``, ``wheel_law``)."""
    def reg(law):
        mu = symbolic_mu(law, s, w)
        if s_r > 0.0:
            mu_r = symbolic_mu(law, s_r + 0.0 * s, s_r * V_reg + 0.0 * s) if law.kind != KIND_EQ4 \
                else law.mu(s_r, 0.0)
            mu = esym.IfThenElse(esym.abs(s) < s_r, mu_r * (s / s_r), mu)
        return mu
    expr = reg(laws.laws[laws.law_l if side == "l" else laws.law_r])
    for start, end, l_idx, r_idx in laws.patches:
        j = l_idx if side == "l" else r_idx
        if j >= 0:
            expr = esym.IfThenElse(x < start, expr, esym.IfThenElse(x < end, reg(laws.laws[j]), expr))
    return expr


def add_vehicle_mass(mbs, params, name="vehicle"):
    """A vehicle of ``params.vehicle`` (mass, Davis running resistance, ``models.contact``) as a
    ``Node1D`` + ``ObjectMass1D``; its resistance is a coordinate spring-damper from a ground coordinate
    to that node whose force function F_res(V) is symbolic (evaluated in C++). Starts at x = 0 with the
    speed ``params.V``. Returns (node, resistance object, user function); pass the node as
    ``add_drive(vehicle_node=)``."""
    v, t = params.vehicle, params.track
    clash = sorted({name, name + "_resistance"} & _item_names(mbs))
    if clash:
        raise ValueError(f"add_vehicle_mass(name={name!r}): the system already has items named {', '.join(clash)}; "
                         f"give the vehicle another name")
    node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                              initialVelocities=[params.V], name=name))
    mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=v.mass, name=name))
    a, b, c, v_min = float(v.resistance_a), float(v.resistance_b), float(v.resistance_c), float(t.creep_speed_min)
    ground = rail_ground(mbs)
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    m_vehicle = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))

    def resistance(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        """+F_res(V): the connector applies it as −F_res to the vehicle; velocity = V."""
        sat = esym.min(esym.max(velocity / v_min, -1.0), 1.0)
        return a * sat + b * velocity + c * velocity * esym.abs(velocity)
    uf = CreateSymbolicUserFunction(mbs, resistance, "springForceUserFunction",
                                    itemTypeName="ObjectConnectorCoordinateSpringDamper")
    obj = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[m_ground, m_vehicle], stiffness=0.0, damping=0.0, springForceUserFunction=uf,
        name=name + "_resistance"))
    return node, obj, uf


# ----------------------------------------------------------------------------------------------
# The controlled supply
# ----------------------------------------------------------------------------------------------
CONTROLLERS_KEY = "wheelset_drive_controllers"  # in mbs.variables: the drive controllers of that system


def run_controllers(mbs, t):
    """Sample every drive controller of ``mbs`` that is due at the start of the coming step. Installed by
    :func:`add_drive` as the system's pre-step user function; a script with a pre-step function of its own
    calls this from it. Exudyn calls a pre-step function with ``t`` the *end* of the coming step and the
    state at its start: the step starts at ``t − h``, h the solver's current step size."""
    solver = mbs.sys.get("dynamicSolver")
    h = solver.it.currentStepSize if solver is not None else 0.0
    for function in mbs.variables.get(PRESTEP_KEY, ()):
        function(mbs, t - h)
    for ctrl in mbs.variables.get(CONTROLLERS_KEY, ()):
        ctrl.sample(mbs, t - h)
    return True


class DriveController:
    """The inverter and its control (``electric``: ``traction_step``, ``foc_step``, ``pwm_voltage``) as
    the sampled-data system it is: at each sample instant t_k = k·T_s (the first step that starts at or
    after it) it samples the stator currents, the rotor speed and the vehicle speed, and sets the voltage
    the inverter holds until the next sample. The voltage reaches the symbolic motor function through named
    symbolic reals, so the motor stays in C++: averaged, the command itself; with PWM, the phase references,
    compared there with the carrier. The controller knows nothing of Exudyn beyond this class."""

    def __init__(self, params, items, y0):
        from electric import N_FOC_OUT, N_TRACTION_OUT, foc_constants, traction_constants
        from .initial import controller_initial_state
        s = params.supply
        self.items = items
        self.cp = foc_constants(s, params.motor)
        self.tp = traction_constants(params.control, s.T_s)
        self.fstate, self.tstate, hold = controller_initial_state(params, y0)
        self.fout = np.zeros(N_FOC_OUT)
        self.tout = np.zeros(N_TRACTION_OUT)
        self.T_s, self.chi, self.V0 = s.T_s, params.drivetrain.chi, params.V
        self.pwm, self.u_dc, self.f_sw = bool(s.pwm), float(s.u_dc), float(s.f_sw)
        self.hold = [float(hold[0]), float(hold[1]), float(hold[2])]
        self.next_k = 0        # the next sample number
        self.version = 0       # counts the samples taken (a change of the held voltage)
        self.log_t = [-math.inf]  # sample instants and the commands held from them, for the time series
        self.log = [list(self.hold)]
        self._reals = None

    def symbolic_voltage(self, t):
        """(u_alpha, u_beta) as symbolic expressions of the held command (and of ``t`` with PWM)."""
        if self._reals is None:
            pre = self.items.name + "."
            self._reals = [esym.Real(pre + "u_alpha", self.hold[0]), esym.Real(pre + "u_beta", self.hold[1]),
                           esym.Real(pre + "m_a", 0.0), esym.Real(pre + "m_b", 0.0), esym.Real(pre + "m_c", 0.0)]
            self._set_reals()
        ua, ub, ma, mb, mc = self._reals
        if not self.pwm:
            return ua, ub
        # carrier-based SVPWM in symbolic form: the carrier at the motor function's own times, the legs'
        # references m_a, m_b, m_c the reals _set_reals keeps at phase_references of the held command
        return symbolic_pwm_voltage(t, ma, mb, mc, self.u_dc, self.f_sw, esym)

    def voltage(self, t):
        """(u_alpha, u_beta) [V] applied at time ``t`` (Python motor form)."""
        if not self.pwm:
            return self.hold[0], self.hold[1]
        return pwm_voltage(t, self.hold[0], self.hold[1], self.u_dc, self.f_sw)

    def _set_reals(self):
        if self._reals is None:
            return
        ua, ub = self.hold[0], self.hold[1]
        self._reals[0].SetValue(ua)
        self._reals[1].SetValue(ub)
        if self.pwm:  # the legs' normalised references with the min–max zero sequence
            for real, m in zip(self._reals[2:], phase_references(ua, ub, self.u_dc)):
                real.SetValue(m)

    def attach(self, mbs):
        mbs.variables.setdefault(CONTROLLERS_KEY, []).append(self)
        mbs.SetPreStepUserFunction(run_controllers)
        self._get = mbs.GetNodeOutput
        items = self.items
        self._n_rotor, self._n_motor = items.nodes["rotor"], items.nodes["motor"]
        self._motor_ovt = OVT.Coordinates_t if items.motor == "charges" else OVT.Coordinates
        self._vehicle = items.vehicle  # (node, coordinate, size) or None

    def sample(self, mbs, t):
        """Take the samples due at the start of the step at ``t``."""
        from electric import foc_step, traction_step
        if t < (self.next_k - 1e-6) * self.T_s:
            return
        self.next_k = int(math.floor(t / self.T_s + 1e-6)) + 1
        get = self._get
        currents = get(self._n_motor, self._motor_ovt)
        omega = _scalar(get(self._n_rotor, OVT.Coordinates_t))
        V = _coordinate(get(self._vehicle[0], OVT.Coordinates_t), self._vehicle[1]) if self._vehicle is not None \
            else self.V0
        traction_step(self.tstate, self.tp, self.chi * omega, V, self.tout)
        foc_step(self.fstate, self.cp, currents[0], currents[1], omega, self.tout[0], self.fout)
        self.hold = [float(self.fout[0]), float(self.fout[1]), float(self.fout[2])]
        self.version += 1
        self._set_reals()
        self.log_t.append(t)
        self.log.append(list(self.hold))

    def held(self, t):
        """(u_alpha, u_beta, T_ref) held over the step that ends at each time of ``t`` (the output rows):
        the command of the last sample taken before it."""
        log_t = np.array(self.log_t)
        log = np.array(self.log)
        j = np.searchsorted(log_t, np.asarray(t, dtype=float) - 1e-9 * self.T_s, side="left") - 1
        return log[np.clip(j, 0, len(log) - 1)]



def _scalar(value):
    """A one-coordinate node's output as a float (Exudyn gives a float or a one-entry vector)."""
    return float(value) if np.ndim(value) == 0 else float(value[0])


def _coordinate(value, j):
    """Coordinate ``j`` of a node output (Exudyn gives a float for one-coordinate nodes, else a vector)."""
    return float(value) if np.ndim(value) == 0 else float(value[j])


def symbolic_mu(law, s, w):
    """μ(s, w) of ``law`` as an Exudyn symbolic expression of the symbolic reals ``s`` and ``w``; the
    same formulas as ``models.adhesion.eq4_mu`` / ``polach_mu`` (tests/test_exudyn.py checks them
    against each other)."""
    x = esym.abs(s)
    c = law.coefficients
    if law.kind == KIND_EQ4:
        a, b_c, d, e, f = c
        mu = 0.3 * (a + esym.exp(-x) + 0.5 * esym.tanh(b_c * x) + d * esym.atan(e * x) + esym.exp(f * x))
    else:
        mu0, A, B, kA, kS, stiffness = c
        mu_w = mu0 * ((1.0 - A) * esym.exp(-B * esym.abs(w)) + A)
        eps = stiffness * x / mu_w
        ka_eps = kA * eps
        mu = (2.0 / math.pi) * mu_w * (ka_eps / (1.0 + ka_eps * ka_eps) + esym.atan(kS * eps))
    return esym.IfThenElse(s < 0.0, -mu, mu)


def _add_sensors(mbs, params, items):
    """Exudyn's own sensors, stored in memory: angle and speed of the rotor, pinion and both wheels, the
    motor coordinates (currents and ∫p_el dt), with relaxation the creep torques, and with a vehicle node
    its position and speed. The remaining columns (twist, T_motor, p_el, creep) follow from these by the
    formulas of ``models.timeseries.derived_columns``; no Python sensor function slows the run."""
    pre = items.name + "."

    def node_sensor(node, ovt, name):
        return mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=ovt, storeInternal=True,
                                        writeToFile=False, name=pre + name))

    s = items.sensors
    cols = items.sensor_columns
    for part, col in (("rotor", "motor"), ("pinion", "pinion"), ("wheel_l", "wheel_l"), ("wheel_r", "wheel_r")):
        s["phi_" + col] = node_sensor(items.nodes[part], OVT.Coordinates, "phi_" + col)
        s["omega_" + col] = node_sensor(items.nodes[part], OVT.Coordinates_t, "omega_" + col)
        if part in items.wheel_coordinates and len(mbs.GetNode(items.nodes[part])["referenceCoordinates"]) > 1:
            cols["phi_" + col] = cols["omega_" + col] = items.wheel_coordinates[part]
    motor_output = OVT.Coordinates_t if items.motor == "charges" else OVT.Coordinates
    s["motor"] = node_sensor(items.nodes["motor"], motor_output, "motor_coordinates")
    if "creep" in items.nodes:  # with relaxation the creep torques are the creep node's velocities
        s["T_creep"] = node_sensor(items.nodes["creep"], OVT.Coordinates_t, "T_creep")
    if items.vehicle is not None:
        node, coord, size = items.vehicle
        s["x_vehicle"] = node_sensor(node, OVT.Coordinates, "vehicle_position")
        s["V"] = node_sensor(node, OVT.Coordinates_t, "vehicle_speed")
        if size > 1:
            cols["x_vehicle"] = cols["V"] = coord


def sensor_data(mbs, items) -> dict:
    """The drive's stored sensor data, ``{name: array of rows [t, values...]}`` (of a multi-coordinate
    node, such as a rigid body, only the coordinate the drive uses: rows [t, value])."""
    out = {}
    for name, sensor in items.sensors.items():
        d = np.atleast_2d(np.asarray(mbs.GetSensorStoredData(sensor), dtype=float))
        j = items.sensor_columns.get(name)
        out[name] = d[:, [0, j + 1]] if j is not None and d.shape[1] > 2 else d
    return out


def _states(data, params):
    """(rows, t, the 16 states in ``models.timeseries.STATES`` order) from :func:`sensor_data`."""
    n = min(len(d) for d in data.values())
    t = data["phi_motor"][:n, 0]
    states = np.empty((n, 16))
    for j, col in enumerate(("phi_motor", "phi_pinion", "phi_wheel_l", "phi_wheel_r",
                             "omega_motor", "omega_pinion", "omega_wheel_l", "omega_wheel_r")):
        states[:, j] = data[col][:n, 1]
    states[:, 8:12] = data["motor"][:n, 1:5]
    if "T_creep" in data:
        states[:, 12:14] = data["T_creep"][:n, 1:3]
    else:
        states[:, 12:14] = np.nan  # not states without relaxation: the time series takes them from the law
    if "V" in data:
        states[:, 14] = data["x_vehicle"][:n, 1]
        states[:, 15] = data["V"][:n, 1]
    else:
        states[:, 14] = params.V * t
        states[:, 15] = params.V
    return n, t, states


def timeseries_from_sensors(mbs, items, params=None, data=None) -> tuple[TimeSeries, float]:
    """The time series (one format for every solver) from the drive's sensors, and ∫p_el dt [J].
    ``params`` defaults to the parameters the drive was built with; ``data`` to :func:`sensor_data`."""
    params = params or items.params
    data = data or sensor_data(mbs, items)
    if not data:
        raise ValueError("the drive has no sensors (add_drive(..., sensors=False)): there is no time series "
                         "to build; add the drive with sensors=True")
    n, t, states = _states(data, params)
    extra = {}
    if items.controller is not None:
        held = items.controller.held(t)
        extra = dict(voltages=(held[:, 0], held[:, 1]), T_ref=held[:, 2])
    ts = derived_columns(params, t, states, **extra)
    E_el = float(data["motor"][n - 1, 5]) if n else 0.0
    return ts, E_el


# ----------------------------------------------------------------------------------------------
# Linearized mechanics
# ----------------------------------------------------------------------------------------------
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
    """Simulation settings that make Exudyn's own linearization of these drives exact: the Ext
    spring-damper's analytic Jacobian ignores its factors, so the reduced form needs numerical
    differentiation of connectors. ``items``: a ``DriveItems``, a list of them, or ``VehicleItems``."""
    drives = getattr(items, "drives", None) or (items if isinstance(items, (list, tuple)) else [items])
    ss = exu.SimulationSettings()
    if any(d.gear == "reduced" for d in drives):
        ss.staticSolver.newton.numericalDifferentiation.forODE2Connectors = True
        ss.timeIntegration.newton.numericalDifferentiation.forODE2Connectors = True
    return ss


def drive_tractive_force(mbs, items):
    """The drive's tractive force Σ T_i/r_i [N] at the system's current state (creep torques from the
    creep node with relaxation, else from the laws at the current wheel loads)."""
    ct = items.tables
    if ct is None:
        ct = items.tables = contact_tables(items.params)
    get = mbs.GetNodeOutput
    if "creep" in items.nodes:
        T = get(items.nodes["creep"], OVT.Coordinates_t)
        return float(T[0]) / ct.r_l + float(T[1]) / ct.r_r
    from .compiled import creep_torque_vector
    if items.vehicle is not None:
        node, coord, _ = items.vehicle
        x = _coordinate(get(node, OVT.Coordinates), coord)
        V = _coordinate(get(node, OVT.Coordinates_t), coord)
    else:
        t = mbs.systemData.GetTime()
        V = items.params.V
        x = V * t
    F = 0.0
    for side, part, r, N0 in ((0, "wheel_l", ct.r_l, ct.N_l), (1, "wheel_r", ct.r_r, ct.N_r)):
        w = _coordinate(get(items.nodes[part], OVT.Coordinates_t), items.wheel_coordinates.get(part, 0))
        T = float(creep_torque_vector(side, np.array([w]), np.array([V]), np.array([x]), ct)[0])
        N = items.N_now[side] if items.N_now is not None else N0
        F += T * (N / N0) / r
    return F


def linearized_mechanics(mbs, items, params, include_creep=False):
    """Exudyn's mass, stiffness and damping matrices of the drive (``ComputeLinearizedSystem``),
    reduced to (φ1, φ2, φ3, φ4), at the system's current state.

    With ``include_creep=False`` the contact's forces are switched off for the linearization (and back on),
    so the result is the drivetrain of Eq. (1) alone. With ``include_creep=True`` the damping matrix also
    holds the creep's slope, r²·N/V·dμ/ds on each wheel's diagonal. The linearization is of the whole
    system; the reduction keeps this drive's four mechanical coordinates."""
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
