"""Threshold anti-slip (re-adhesion control): the torque factor k ∈ [k_min, 1] that traction control applies.

The scheme used in locomotives and EMUs (Pichlík & Zděnek, "Overview of slip control methods used in
locomotives", Trans. Electr. Eng. 3(2) 2014, 38–43; Zhao & Liang, Vehicle Syst. Dyn. 51(8) 2013, 1173–1185,
https://doi.org/10.1080/00423114.2013.788194): the wheel's circumferential speed is compared with the
vehicle speed (the creep) and the rim acceleration with thresholds; while either is exceeded k falls at
``reduce_rate``, otherwise it rises at ``recover_rate``. Only traction (T > 0) is cut.

Its parameters are fields of :class:`~electric.traction_control.TractionControl` (``antislip``,
``creep_threshold``, ``accel_threshold``, ``reduce_rate``, ``recover_rate``, ``k_min``, ``V_min``) and reach
these functions as a :class:`~electric.traction_control.TractionConstants` ``tp``; its states (k, the last
wheel speed, a started flag) are slots of the traction state. Plain scalar code (numba-compilable,
``electric.jitable``), nothing allocated. Another re-adhesion scheme is another module beside this one with
the same three questions answered: what it measures, how k moves, how k acts on the command.
"""
from __future__ import annotations


def wheel_creep(tp, omega_wheel, V):
    """The creep (r·ω_wheel − V)/max(V, V_min) the anti-slip watches."""
    Vd = V if V > tp.V_min else tp.V_min
    return (tp.r * omega_wheel - V) / Vd


def rim_acceleration(tp, omega_wheel, omega_wheel_prev, started):
    """The rim acceleration r·Δω_wheel/T_s [m/s²] since the last sample; 0 at the first one (``started`` 0)."""
    if started > 0.5:
        return tp.r * (omega_wheel - omega_wheel_prev) / tp.T_s
    return 0.0


def antislip_factor(tp, k, creep, accel):
    """(k, slipping): the torque factor after one sample, from ``k`` before it, and 1.0 while the creep or the
    rim acceleration exceeds its threshold (else 0.0). With ``antislip`` off, k = 1."""
    slipping = 0.0
    if tp.antislip > 0.5:
        if creep > tp.creep_threshold or accel > tp.accel_threshold:
            slipping = 1.0
            k -= tp.reduce_rate * tp.T_s
        else:
            k += tp.recover_rate * tp.T_s
        if k < tp.k_min:
            k = tp.k_min
        elif k > 1.0:
            k = 1.0
    else:
        k = 1.0
    return k, slipping


def antislip_torque(T_cmd, k):
    """The torque reference [Nm] of the command ``T_cmd`` under the factor ``k``: only traction is cut."""
    return T_cmd * k if T_cmd > 0.0 else T_cmd


#: the functions above, for ``electric.jitable``
HOT_PATH = (wheel_creep, rim_acceleration, antislip_factor, antislip_torque)
