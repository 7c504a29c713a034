"""The builder: :func:`add_drive` adds the drive of Fig. 1 to a user's ``exu.MainSystem`` and returns
:class:`~models.exudyn_drive.items.DriveItems`: its five inertias, the clutch, the axle halves and the gear
mesh here, the motor (``motor.py``), the wheel–rail contact (``contact.py``), the controller
(``controller.py``) and the sensors (``sensors.py``) from their rooms. No assembly, no solve."""
from __future__ import annotations

import exudyn.solver  # noqa: F401  (attaches SolveDynamic, ComputeLinearizedSystem, ... to MainSystem)
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, ObjectConnectorCoordinate,
                                  ObjectConnectorCoordinateSpringDamper, ObjectConnectorCoordinateSpringDamperExt,
                                  ObjectRotationalMass1D)

from ..gear_mesh import has_mesh
from ..initial import initial_gear, initial_state
from .contact import CREEP_FUNCTIONS, _add_contact
from .controller import DriveController
from .coordinates import _check_initial_speeds, _coordinate_spec, _normal_force_spec, _wheel_specs
from ..parameters.errors import check_flag
from .items import DRIVES_KEY, DriveItems, _drive_name, _item_names, check_system
from .mesh import add_gear_sensors, add_gear_wheel, add_mesh_couplings
from .motor import MOTOR_FORMS, add_motor
from .mount import _mount_spec, add_mount_reactions
from .sensors import _add_sensors

GEAR_FORMS = ("reduced", "constraint")


def add_drive(mbs, params, gear="reduced", vehicle_node=None, motor="charges", creep_function="symbolic",
              sensors=True, name=None, wheel_nodes=None, normal_force=None, mount=None) -> DriveItems:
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
    ``mount``: the body the motor's stator and the gearbox housing sit on (bogie frame, car body), as the
    ``(node, coordinate)`` of its rotation about the wheelset axis (a ``Node1D``, a ``NodeGenericODE2``
    coordinate, the z angle 5 of a ``NodeRigidBodyRxyz`` or 2 of a ``NodeRigidBody2D``): the stator's and the
    gear's reactions act on it, and the rotor and pinion coordinates are relative to it
    (``models.exudyn_drive.mount``). ``None``: both sit on the ground.
    """
    _check_forms(gear, creep_function, motor)
    _check_system_and_params(mbs, params)
    check_flag("add_drive", "sensors", sensors)
    if params.vehicle.external and vehicle_node is None:
        raise ValueError("vehicle.external = true without add_drive(vehicle_node=): the drive's vehicle speed is to "
                         "come from your vehicle node; pass it, or set vehicle.external = false (V the constant "
                         "track.V)")
    name = _drive_name(mbs, name)
    vehicle = _coordinate_spec(mbs, vehicle_node, "vehicle_node", "translation") if vehicle_node is not None else None
    wheels = _wheel_specs(mbs, wheel_nodes, vehicle) if wheel_nodes is not None else None
    N_spec = _normal_force_spec(normal_force)
    mount_spec = _mount_spec(mbs, mount, wheels) if mount is not None else None
    y0 = initial_state(params)  # φ1..φ4, φ̇1..φ̇4, currents
    items = DriveItems(gear=gear, vehicle_node=vehicle[0] if vehicle else None, motor=motor, params=params,
                       name=name, vehicle=vehicle, own_wheels=wheels is None)
    items.initial = {"rotor": (y0[0], y0[4]), "pinion": (y0[1], y0[5]), "wheel_l": (y0[2], y0[6]),
                     "wheel_r": (y0[3], y0[7])}
    if has_mesh(params.drivetrain):  # the gear wheel's own DOF (models.exudyn_drive.mesh)
        items.initial["gear"] = initial_gear(params, y0)
    _check_initial_speeds(mbs, params, vehicle, wheels, y0)
    _add_inertias(mbs, params.drivetrain, items, y0, wheels)
    _add_couplings(mbs, params.drivetrain, items)
    if mount_spec is not None:
        add_mount_reactions(mbs, items, mount_spec)
    if params.foc:
        items.controller = DriveController(params, items, y0)
    add_motor(mbs, params, items, y0[8:12])
    _add_contact(mbs, params, items, vehicle, creep_function, y0, N_spec)
    if items.controller is not None:
        items.controller.attach(mbs)
    if sensors:
        _add_sensors(mbs, params, items)
        if has_mesh(params.drivetrain):
            add_gear_sensors(mbs, items)
    _note_state_dependent_mass(mbs, items, (vehicle, mount_spec))
    mbs.variables.setdefault(DRIVES_KEY, []).append(name)
    items.item_names = sorted(n for n in _item_names(mbs) if n.startswith(name + "."))
    return items


#: Rigid-body node types whose mass matrix depends on the node's angles (docs/exudyn.md, issue 23)
STATE_DEPENDENT_MASS_NODES = ("RigidBodyRxyz", "RigidBodyEP")


def _note_state_dependent_mass(mbs, items, specs):
    """Say in ``items.notes`` when the vehicle node or the mount is an Euler-angle / Euler-parameter body: its
    mass matrix depends on its angles, so Exudyn's explicit solvers build and factorise the whole system's
    mass matrix at every stage (a drive then costs ≈ 3× one on a ``NodeRigidBodyRotVecLG`` under RK44,
    docs/exudyn.md); the results do not change."""
    for spec in specs:  # (node, coordinate, size) of the vehicle node and of the mount, or None
        if spec is None:
            continue
        node = spec[0]
        kind = str(mbs.GetNode(node).get("nodeType", ""))
        if kind in STATE_DEPENDENT_MASS_NODES:
            items.notes.append(f"node {int(node)} is a Node{kind} (its mass matrix depends on its angles): Exudyn's "
                               f"explicit solvers factorise the whole system's mass matrix at every stage, about 3x "
                               f"the cost per drive of a NodeRigidBodyRotVecLG under RK44 (docs/exudyn.md); "
                               f"implicit solvers and the results are not affected")
            break


def _check_system_and_params(mbs, params):
    """Refuse, by name, a system that is not an ``exu.MainSystem`` or parameters that are not a
    ``DriveParameters`` (a path, a dict, a vehicle's parameters)."""
    from ..parameters import ConfigTypeError, DriveParameters
    check_system("add_drive", mbs)
    if not isinstance(params, DriveParameters):
        hint = ("a vehicle's parameters: use models.vehicle.add_vehicle" if hasattr(params, "axles") else
                "load them with load_config(path) or build DriveParameters(...)")
        raise ConfigTypeError(f"add_drive(params={params!r:.60}): a {type(params).__name__}; must be a "
                              f"DriveParameters ({hint})")


def _check_forms(gear, creep_function, motor):
    """Refuse a form that is not one of the allowed, naming them."""
    if gear not in GEAR_FORMS:
        raise ValueError(f"gear = {gear!r}: allowed: {', '.join(GEAR_FORMS)}")
    if creep_function not in CREEP_FUNCTIONS:
        raise ValueError(f"creep_function = {creep_function!r}: allowed: {', '.join(CREEP_FUNCTIONS)}")
    if motor not in MOTOR_FORMS:
        raise ValueError(f"motor = {motor!r}: allowed: {', '.join(MOTOR_FORMS)}")


def _add_inertias(mbs, d, items, y0, wheels):
    """The five inertias, each a ``Node1D`` with a coordinate marker and an ``ObjectRotationalMass1D``:
    rotor (I_s), pinion (I_z), gear (I_g: its own node in the constraint form, χ²·I_g on the pinion node
    in the reduced form; with a compliant mesh always its own node, ``mesh.add_gear_wheel``), left and right
    wheel (I_kl, I_kr). With the user's ``wheels`` only a marker on each wheel's coordinate: the user's bodies
    carry the wheels' inertia."""
    pre = items.name + "."
    chi = d.chi

    def inertia(part, J, phi0, omega0, node=None):
        if node is None:
            node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[phi0],
                                      initialVelocities=[omega0], name=pre + part))
            items.nodes[part] = node
            items.markers[part] = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0,
                                                                     name=pre + part))
        items.objects[part] = mbs.AddObject(ObjectRotationalMass1D(nodeNumber=node, inertia=J, name=pre + part))
        return node

    inertia("rotor", d.I_s, y0[0], y0[4])
    n_pinion = inertia("pinion", d.I_z, y0[1], y0[5])
    if has_mesh(d):
        add_gear_wheel(mbs, d, items, items.initial["gear"])
    elif items.gear == "constraint":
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


def _add_couplings(mbs, d, items):
    """What joins the inertias: the disc clutch (k1, c1) rotor → pinion, the axle halves (k2, c2 / k3, c3)
    and the gear mesh q_gear = χ·q_pinion — a constraint, or in the reduced form folded into the axle
    halves, which then act on q_wheel − χ·q_pinion. With a compliant mesh: ``mesh.add_mesh_couplings``."""
    if has_mesh(d):
        return add_mesh_couplings(mbs, d, items)
    pre = items.name + "."
    chi = d.chi
    gear = items.gear
    m = items.markers

    items.objects["clutch"] = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[m["rotor"], m["pinion"]], stiffness=d.k1, damping=d.c1, name=pre + "clutch"))
    for side, k, c in (("l", d.k2, d.c2), ("r", d.k3, d.c3)):
        wheel = m["wheel_" + side]
        if gear == "constraint":
            obj = ObjectConnectorCoordinateSpringDamper(markerNumbers=[m["gear"], wheel], stiffness=k,
                                                        damping=c, name=pre + "axle_" + side)
        else:
            obj = _reduced_axle_half(mbs, items, side, k, c, chi)
        items.objects["axle_" + side] = mbs.AddObject(obj)
    if gear == "constraint":  # q_gear = χ·q_pinion
        items.objects["gear_mesh"] = mbs.AddObject(ObjectConnectorCoordinate(
            markerNumbers=[m["gear"], m["pinion"]], factor1=chi, name=pre + "gear_mesh"))
    else:
        items.objects["gear_mesh"] = None


def _reduced_axle_half(mbs, items, side, k, c, chi):
    """An axle half of the reduced form: the torque k·Δ + c·Δ̇ on Δ = q_wheel − χ·q_pinion, an
    ``ObjectConnectorCoordinateSpringDamperExt`` with ``factor0 = χ`` whose force is a symbolic user function
    (evaluated in C++) of exactly the connector's own arithmetic, stiffness·Δ + damping·Δ̇. Exudyn 1.13.6's
    analytic Jacobian of this connector ignores its factors (docs/exudyn.md: a plain
    ``ComputeLinearizedSystem()`` was wrong by up to 1.35e8); with a user function Exudyn differentiates it
    numerically instead, with its default settings, to about 1e-9 of the hand-built matrices. The time series
    stay those of the connector without the function bit for bit, and it allocates nothing per step."""
    def axle_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset, velocityOffset,
                    dynamicFrictionForce, staticFrictionOffsetForce, exponentialDecayStatic, viscousFrictionFactor,
                    frictionProportionalZone):
        return stiffness * displacement + damping * velocity
    uf = CreateSymbolicUserFunction(mbs, axle_torque, "springForceUserFunction",
                                    itemTypeName="ObjectConnectorCoordinateSpringDamperExt")
    items.symbolic.append(uf)
    m = items.markers
    return ObjectConnectorCoordinateSpringDamperExt(markerNumbers=[m["pinion"], m["wheel_" + side]], stiffness=k,
                                                    damping=c, factor0=chi, factor1=1.0, springForceUserFunction=uf,
                                                    name=items.name + ".axle_" + side)
