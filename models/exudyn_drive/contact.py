"""The wheel–rail contact of a drive, Eqs. (2)–(4), as Exudyn items, and the vehicle it pushes.

:func:`_add_contact` builds the creep torques r·μ(s)·N of both wheels as one ``ObjectGenericODE2`` over
the wheel nodes, the creep node (with relaxation) and the vehicle node (if any), in steps: the object's
coordinates (:func:`_contact_coordinates`), the force function's form, the wheel loads (constant, or
named symbolic reals set before each step), then the force function itself, symbolic
(:func:`_symbolic_contact_force`, evaluated in C++) or Python (:func:`_python_contact_force`).
:func:`symbolic_mu` is a law's μ(s, w) as an Exudyn symbolic expression. :func:`add_vehicle_mass` adds a
vehicle of translational mass with its running resistance, for ``add_drive(vehicle_node=)``."""
from __future__ import annotations

import numpy as np

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, NodeGenericODE2, ObjectConnectorCoordinateSpringDamper,
                                  ObjectGenericODE2, ObjectMass1D)

from ..contact import (WheelLaws, contact_tables, creep_speed, regularized_mu, regularized_slope,
                       slope_relaxation_length)
from .contact_split import SYMBOLIC_MAX_COORDINATES, _ContactRows, split_contact
from .controller import add_prestep
from .items import _item_names, rail_ground

esym = exu.symbolic
CREEP_FUNCTIONS = ("symbolic", "python")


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
    rows = _contact_coordinates(mbs, items, vehicle, relax, y0)
    N = (ct.N_l, ct.N_r) if N_spec is None or callable(N_spec) else N_spec
    items.N_static = (float(N[0]), float(N[1]))
    laws = WheelLaws(params)
    layouts = _creep_function_form(mbs, items, creep_function, rows, vehicle, relax, y0)
    creep_function = items.creep_function
    on = esym.Real(items.name + ".contact_on", 1.0) if creep_function == "symbolic" else [1.0]
    items.contact_switch = on
    if callable(N_spec):
        N = _wheel_loads_per_step(mbs, items, N_spec, N, creep_function)
    for rows in layouts:
        n = rows.size
        mass = np.zeros((n, n))
        if relax:
            mass[rows.creep, rows.creep] = mass[rows.creep + 1, rows.creep + 1] = 1.0
        if rows.force_state is not None:
            mass[rows.force_state, rows.force_state] = 1.0
        if creep_function == "symbolic":
            uf = _symbolic_contact_force(mbs, items, rows, ct, laws, N, on, params.V)
        else:
            uf = _python_contact_force(rows, ct, laws, N, on, params.V)
        items.objects[rows.part] = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=rows.nodes, massMatrix=mass, forceUserFunction=uf, name=items.name + "." + rows.part))


def _contact_coordinates(mbs, items, vehicle, relax, y0) -> _ContactRows:
    """The contact object's nodes and coordinate rows; adds the creep node (with relaxation), its
    velocities the creep torques starting at y0[12:14]."""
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
            numberOfODE2Coordinates=2, name=items.name + ".creep"))
        i_creep = add(items.nodes["creep"], 0, 2)
    i_veh = add(*vehicle) if vehicle is not None else None
    return _ContactRows(nodes=nodes, wheel=i_wheel, creep=i_creep, vehicle=i_veh, size=size)


def _creep_function_form(mbs, items, creep_function, rows, vehicle, relax, y0):
    """The contact's objects' rows and the force function's form (``items.creep_function``): the one asked
    for; a symbolic contact over more coordinates than a symbolic vector can hold is split into objects of
    at most that many (``contact_split``), or, where no split fits, takes the Python function (said in
    ``items.notes``)."""
    layouts = [rows]
    if creep_function == "symbolic" and rows.size > SYMBOLIC_MAX_COORDINATES:
        # Exudyn 1.13.6 crashes (free(): invalid pointer) on reading a symbolic vector of 8 or more entries
        # (docs/exudyn.md): the contact over a rigid-body node is split into objects of at most 7
        layouts = split_contact(mbs, items, rows, vehicle, relax, y0)
        if layouts is not None:
            items.notes.append(f"the contact spans {rows.size} coordinates (multi-coordinate nodes): split into "
                               f"symbolic objects of at most {SYMBOLIC_MAX_COORDINATES} "
                               f"({', '.join(r.part for r in layouts)}; models.exudyn_drive.contact_split)")
        else:
            layouts = [rows]
            creep_function = "python"
            items.notes.append(f"the contact spans {rows.size} coordinates (multi-coordinate nodes) and no split "
                               f"into objects of at most {SYMBOLIC_MAX_COORDINATES} fits: its force function is "
                               f"Python, as Exudyn's symbolic vectors hold at most {SYMBOLIC_MAX_COORDINATES} entries")
    items.creep_function = creep_function
    return layouts


def _wheel_loads_per_step(mbs, items, N_spec, N, creep_function):
    """The wheel loads of a normal-force function ``N_spec(mbs, t)``, evaluated at the start of every step
    (a pre-step function) and held over it: named symbolic reals for the symbolic force function, a list
    for the Python one, both starting at the static loads ``N``. Returns them."""
    if creep_function == "symbolic":
        reals = [esym.Real(items.name + ".N_l", N[0]), esym.Real(items.name + ".N_r", N[1])]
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
    return reals


def _symbolic_contact_force(mbs, items, rows, ct, laws, N, on, V0):
    """The contact's force function as an Exudyn symbolic user function (evaluated in C++; kept alive in
    ``items.symbolic``): the wheels' creep torques T_i (the laws' T* or, with relaxation, the creep node's
    velocities, driven towards T*), −T_i on each wheel and Σ T_i/r_i on the vehicle."""
    n, iw, ic, i_veh = rows.size, rows.wheel, rows.creep, rows.vehicle
    relax = ct.relaxation_length > 0.0
    r = (ct.r_l, ct.r_r)
    L, s_r, v_min = ct.relaxation_length, ct.s_reg, ct.v_min
    slope = ct.relax_slope > 0.0

    def contact_force(mbs, t, itemNumber, q, q_t):
        q.SetVector([0.0] * n)  # the recorder creates the argument vectors empty: give them their size
        q_t.SetVector([0.0] * n)
        if i_veh is not None:
            x, V = q[i_veh], q_t[i_veh]
            V_reg = esym.max(esym.abs(V), v_min)
        else:
            x, V, V_reg = V0 * t, V0, max(abs(V0), v_min)
        f = [0.0] * n
        T, lag = [], []
        for k, side in enumerate(rows.sides):
            j = 0 if side == "l" else 1
            w = r[j] * q_t[iw[k]] - V
            s = w / V_reg
            T_star = (r[j] * N[j]) * _symbolic_wheel_mu(laws, side, x, s, w, s_r, V_reg)
            if relax:
                T.append(q_t[ic + k])
                rate = V_reg / _symbolic_lag_length(laws, side, x, s, w, ct, V_reg) if slope else V_reg / L
                lag.append(on * (rate * (T_star - q_t[ic + k])))
                f[ic + k] = lag[k]
            else:
                T.append(T_star)
            f[iw[k]] = on * (-T[k])
        # T[k] (T* without, its lag with relaxation) is the law's whole expression tree, needed on two rows;
        # Exudyn's symbolic trees share no subexpressions, so written twice it is evaluated twice. As the
        # product of a constant matrix and the vector of them it is evaluated once per call.
        if i_veh is not None and not relax and rows.vehicle_force:
            B = np.zeros((n, len(T)))
            for k, side in enumerate(rows.sides):
                B[iw[k], k] = -1.0
                B[i_veh, k] = 1.0 / r[0 if side == "l" else 1]
            return esym.Matrix(B.tolist()) * esym.Vector([on * T_k for T_k in T])
        if relax and rows.force_state is not None:  # the force state's rate: Σ (dT_i/dt)/r_i
            B = np.zeros((n, len(T)))
            for k, side in enumerate(rows.sides):
                B[ic + k, k] = 1.0
                B[rows.force_state, k] = 1.0 / r[0 if side == "l" else 1]
                f[ic + k] = 0.0
            return esym.Matrix(B.tolist()) * esym.Vector(lag) + esym.Vector(f)
        if i_veh is not None and rows.vehicle_force:
            f[i_veh] = on * (T[0] / r[0] + T[1] / r[1])
        return f
    uf = CreateSymbolicUserFunction(mbs, contact_force, "forceUserFunction", itemTypeName="ObjectGenericODE2")
    items.symbolic.append(uf)
    return uf


def _python_contact_force(rows, ct, laws, N, on, V0):
    """The contact's force function in Python (the same torques as :func:`_symbolic_contact_force`, with
    ``models.contact.regularized_mu``); ``on`` and ``N`` are lists, so that they can change between calls."""
    n, iw, ic, i_veh = rows.size, rows.wheel, rows.creep, rows.vehicle
    relax = ct.relaxation_length > 0.0
    r = (ct.r_l, ct.r_r)
    L, s_r, v_min = ct.relaxation_length, ct.s_reg, ct.v_min
    slope = ct.relax_slope > 0.0
    slope0 = {id(law): ct.slope0[i] for i, law in enumerate(laws.laws)}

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
                if slope:
                    mu_s = regularized_slope(law.kind, w / V_reg, w, law.coefficients, s_r, V_reg)
                    rate = V_reg / slope_relaxation_length(mu_s, L, slope0[id(law)], ct.relax_floor)
                else:
                    rate = V_reg / L
                f[ic + j] = on[0] * rate * (T_star - T[j])
            else:
                T[j] = T_star
            f[iw[j]] += -on[0] * T[j]
        if i_veh is not None:
            f[i_veh] += on[0] * (T[0] / r[0] + T[1] / r[1])
        return f
    return uf


def symbolic_mu(law, s, w):
    """μ(s, w) of ``law`` as an Exudyn symbolic expression of the symbolic reals ``s`` and ``w``: the law's
    own symbolic form (``models.laws``; tests/test_exudyn.py checks it against the law's scalar code)."""
    return law.symbolic_mu(s, w)


def _symbolic_on_track(laws, side, x, of_law):
    """``of_law(index, law)`` of wheel ``side``'s law, or of a patch's where the wheel is on it
    (``models.contact.wheel_law``), as a symbolic expression of the position ``x``."""
    i = laws.law_l if side == "l" else laws.law_r
    expr = of_law(i, laws.laws[i])
    for start, end, l_idx, r_idx in laws.patches:
        j = l_idx if side == "l" else r_idx
        if j >= 0:
            expr = esym.IfThenElse(x < start, expr, esym.IfThenElse(x < end, of_law(j, laws.laws[j]), expr))
    return expr


def _symbolic_mu_r(law, s, s_r, V_reg):
    """μ(s_r, s_r·V̄) of ``law``, the regularized law's value at s_r (a number for a law of s alone)."""
    if law.USES_SLIP_VELOCITY:
        return symbolic_mu(law, s_r + 0.0 * s, s_r * V_reg + 0.0 * s)
    return law.mu(s_r, 0.0)


def _symbolic_wheel_mu(laws, side, x, s, w, s_r, V_reg):
    """μ of wheel ``side`` as a symbolic expression: its law, or a patch's where the wheel is on it, each
    made linear through zero below ``s_r`` (``models.contact.regularized_mu``, ``wheel_law``)."""
    def reg(i, law):
        mu = symbolic_mu(law, s, w)
        if s_r > 0.0:
            mu = esym.IfThenElse(esym.abs(s) < s_r, _symbolic_mu_r(law, s, s_r, V_reg) * (s / s_r), mu)
        return mu
    return _symbolic_on_track(laws, side, x, reg)


def _symbolic_lag_length(laws, side, x, s, w, ct, V_reg):
    """The slope-following relaxation length L0·max(μ'/μ'_0, φ) of wheel ``side`` as a symbolic expression
    (``models.contact.regularized_slope``, ``slope_relaxation_length``; ``track.relaxation = "slope"``)."""
    s_r = ct.s_reg

    def length(i, law):
        slope = law.symbolic_slope(s, w, V_reg)
        if s_r > 0.0:
            slope = esym.IfThenElse(esym.abs(s) < s_r, _symbolic_mu_r(law, s, s_r, V_reg) * (1.0 / s_r) + 0.0 * s,
                                   slope)
        q = slope * (1.0 / float(ct.slope0[i]))
        return ct.relaxation_length * esym.max(q, float(ct.relax_floor))
    return _symbolic_on_track(laws, side, x, length)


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
