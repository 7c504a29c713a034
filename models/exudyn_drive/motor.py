"""The motor, Eqs. (5)–(7), as Exudyn items, in one of two forms (same equations, same results; the
package docstring says why each has its form): ``charges`` (a symbolic ``ObjectGenericODE2`` of electric
charges, evaluated in C++) and ``ode1`` (a Python ``ObjectGenericODE1`` of the currents and a
``LoadCoordinate`` torque on the rotor). The supply is the line (Eq. 5) or, with ``supply.kind = "foc"``,
the voltage the drive's :class:`~models.exudyn_drive.controller.DriveController` holds."""
from __future__ import annotations

import math

import numpy as np

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import LoadCoordinate, NodeGenericODE1, NodeGenericODE2, ObjectGenericODE1, ObjectGenericODE2

from electric.motor import park_torque
from electric.saturation import saturated_didt

from ..results import CURRENT_LIMIT, OMEGA_LIMIT

OVT = exu.OutputVariableType
esym = exu.symbolic
MOTOR_FORMS = ("charges", "ode1")
#: The ODE1 node's coordinates.
MOTOR_COORDINATES = ("i_s_alpha", "i_s_beta", "i_r_d", "i_r_q", "E_el")


class MotorStateDiverged(Exception):
    """A state left the physical range inside the Python motor function (``motor="ode1"``): Exudyn
    stops the solve, and ``models.exudyn_solver`` names the variable, the time and the value."""

    def __init__(self, name, t, value):
        super().__init__(f"{name} = {value!r} at t = {t:.6g} s")
        self.name, self.t, self.value = name, t, value


def add_motor(mbs, params, items, currents0):
    """Add the motor of the form ``items.motor`` on the rotor node, its currents starting at ``currents0``
    (i_s_alpha, i_s_beta, i_r_d, i_r_q) [A]."""
    if items.motor == "charges":
        _add_motor_charges(mbs, params, items, items.nodes["rotor"], currents0)
    else:
        _add_motor(mbs, params, items, items.nodes["rotor"], currents0)


def _add_motor_charges(mbs, params, items, n_rotor, currents0):
    """The motor as electrical charges: Eq. (5) is L·q̈ + R(φ̇₁)·q̇ = u(t) for charge coordinates q with
    q̇ = (i_s_alpha, i_s_beta, i_r_d, i_r_q) — second-order equations with the constant inductance
    matrix as mass matrix (the Lagrange form of the circuit equations). One ``ObjectGenericODE2`` on the
    rotor node and a ``NodeGenericODE2`` of charges carries Eqs. (5)–(7); its force function reads only
    its own nodes (rotor speed, currents), so it can be an Exudyn symbolic user function, evaluated in
    C++. A fifth unit-mass coordinate with force p_el integrates Eq. (7): its velocity is ∫p_el dt.
    With main-flux saturation the inductance depends on the currents: the mass matrix of the charges is
    then the identity and the force is di/dt itself (:func:`_symbolic_saturated_didt`)."""
    km = params.motor.k
    Rs, Rr, p, M, Lrr, u_amp, omega_e = km.Rs, km.Rr, km.p, km.M, km.Lrr, km.u_amp, km.omega_e
    saturated = km.sat_n > 0
    L = np.eye(4) if saturated else params.motor.inductance_matrix()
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
        if saturated:
            L_m, d_i = _symbolic_saturated_didt(ua, ub, ia, ib, ird, irq, omega, km)
            return [p * L_m * (ib * ird - ia * irq), *d_i, ua * ia + ub * ib]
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


def _symbolic_main_flux(i_m, k):
    """(L_m, L_d) of ``electric.saturation.main_flux`` as symbolic expressions of ``i_m``: its segments
    chosen by nested ``IfThenElse`` (the first segment outermost, beyond the last point innermost)."""
    n, x, y, d = k.sat_n, k.sat_i, k.sat_psi, k.sat_d
    last = n - 1
    L_m = (y[last] + d[last] * (i_m - x[last])) / i_m
    L_d = esym.Real(d[last])
    for j in reversed(range(last)):
        h = x[j + 1] - x[j]
        t = (i_m - x[j]) / h
        t2 = t * t
        dy = y[j + 1] - y[j]
        L_d_j = (6.0 * t2 - 6.0 * t) * (-dy / h) + (3.0 * t2 - 4.0 * t + 1.0) * d[j] + (3.0 * t2 - 2.0 * t) * d[j + 1]
        if j == 0:
            L_m_j = ((t2 - 2.0 * t + 1.0) * (h * d[0]) + t * (3.0 - 2.0 * t) * y[1] + t * (t - 1.0) * (h * d[1])) / h
        else:
            t3 = t2 * t
            L_m_j = ((2.0 * t3 - 3.0 * t2 + 1.0) * y[j] + (t3 - 2.0 * t2 + t) * (h * d[j])
                     + (3.0 * t2 - 2.0 * t3) * y[j + 1] + (t3 - t2) * (h * d[j + 1])) / i_m
        inside = i_m < x[j + 1]
        L_m = esym.IfThenElse(inside, L_m_j, L_m)
        L_d = esym.IfThenElse(inside, L_d_j, L_d)
    return L_m, L_d


def _symbolic_saturated_didt(ua, ub, ia, ib, ird, irq, omega, k):
    """(L_m, di/dt) of ``electric.saturation.saturated_didt``, the same operations as symbolic expressions."""
    ima = ia + ird
    imb = ib + irq
    im2 = ima * ima + imb * imb
    L_m, L_d = _symbolic_main_flux(esym.sqrt(im2), k)
    Ls_s, Ls_r, g = k.L_sigma_s, k.L_sigma_r, k.g_sigma
    p_omega = k.p * omega
    vs_a = ua - k.Rs * ia
    vs_b = ub - k.Rs * ib
    vr_a = -k.Rr * ird - p_omega * (Ls_r * irq + L_m * imb)
    vr_b = -k.Rr * irq + p_omega * (Ls_r * ird + L_m * ima)
    w_a = vs_a / Ls_s + vr_a / Ls_r
    w_b = vs_b / Ls_s + vr_b / Ls_r
    K_m = L_m / (1.0 + g * L_m)
    K_d = L_d / (1.0 + g * L_d)
    c = esym.IfThenElse(im2 > 0.0, (K_d - K_m) * (ima * w_a + imb * w_b) / im2, esym.Real(0.0))
    dpsi_a = K_m * w_a + c * ima
    dpsi_b = K_m * w_b + c * imb
    return L_m, [(vs_a - dpsi_a) / Ls_s, (vs_b - dpsi_b) / Ls_s, (vr_a - dpsi_a) / Ls_r, (vr_b - dpsi_b) / Ls_r]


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
    saturated = km.sat_n > 0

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
            raise MotorStateDiverged("omega_motor", t, omega)
        if not ia * ia + ib * ib + ird * ird + irq * irq < CURRENT_LIMIT2:
            raise MotorStateDiverged("motor currents (i_s_alpha, i_s_beta, i_r_d, i_r_q)", t, (ia, ib, ird, irq))
        if ctrl is None:
            we_t = omega_e * t
            ua = u_amp * cos(we_t)
            ub = u_amp * sin(we_t)
        else:
            ua, ub = ctrl.voltage(t)
        if saturated:  # electric.saturation: di/dt and the torque with the secant main inductance
            d0, d1, d2, d3 = saturated_didt(ua, ub, ia, ib, ird, irq, omega, km)
            cache[0] = t
            cache[1] = park_torque(ia, ib, ird, irq, km)
            result = [d0, d1, d2, d3, ua * ia + ub * ib]
            last[0], last[1], last[2], last[3] = t, q, result, (ctrl.version if ctrl is not None else -1)
            return result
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

