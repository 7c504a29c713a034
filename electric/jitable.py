"""The controller's and the inverter's hot-path functions, made callable from numba-compiled code.

:func:`~electric.current_control.foc_step`, :func:`~electric.traction_control.traction_step` and
:func:`~electric.inverter.pwm_voltage` (and :func:`~electric.current_control.torque_capability`, the machine's
envelope that the caller passes from the current loop's constants to traction control) are plain Python built from steps of one purpose each, in the rooms
``current_control``, ``traction_control``, ``antislip``, ``readhesion`` and ``inverter`` (and the motor's
main-flux saturation, ``saturation``, that ``electric.motor.park_didt`` calls). A function that numba compiles may
call only functions numba knows, so importing this module registers every such step with numba's public
``numba.extending.register_jitable`` (each room lists its steps in ``HOT_PATH``); the steps stay ordinary
functions for the Python callers (the Exudyn controller, the scripts' wrappers). The registering lives here,
not in the rooms, so that importing ``electric`` does not import numba.

Import the three top-level functions from here to compile them (``models.compiled``,
``electric.drive_sim``). A new controller adds its module's ``HOT_PATH`` to :data:`STEPS`.
"""
from __future__ import annotations

from numba.extending import overload, register_jitable

from . import active_damping, antislip, current_control, inverter, readhesion, saturation, traction_control
from .motor import (SaturatedMotorConstants, linear_didt, linear_torque, park_didt, park_torque,
                    saturated_torque)
from .current_control import foc_step, torque_capability
from .inverter import pwm_voltage
from .traction_control import traction_step

#: every step the three functions call, registered once (on this module's first import)
STEPS = (current_control.HOT_PATH + traction_control.HOT_PATH + antislip.HOT_PATH + active_damping.HOT_PATH
         + inverter.HOT_PATH + readhesion.HOT_PATH + saturation.HOT_PATH)
for _step in STEPS + (linear_didt, linear_torque, saturated_torque):
    register_jitable(_step)


def _saturated(k):
    """Whether the numba type ``k`` is that of :class:`~electric.motor.SaturatedMotorConstants`."""
    return getattr(k, "instance_class", None) is SaturatedMotorConstants


def motor_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k):
    """``electric.motor.park_didt``; compiled, the linear or the saturated equations chosen by the type of ``k``
    when the caller compiles (a linear kernel holds no saturated code: the run-time branch cost the linear
    reference run 10-20 %, measured)."""
    return park_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k)


def motor_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k):
    """``electric.motor.park_torque``; compiled, chosen by the type of ``k`` as :func:`motor_didt`."""
    return park_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k)


@overload(motor_didt, inline="always")
def _motor_didt(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k):
    f = saturation.saturated_didt if _saturated(k) else linear_didt

    def impl(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k):
        return f(u_alpha, u_beta, i_s_alpha, i_s_beta, i_r_d, i_r_q, omega, k)
    return impl


@overload(motor_torque, inline="always")
def _motor_torque(i_s_alpha, i_s_beta, i_r_d, i_r_q, k):
    f = saturated_torque if _saturated(k) else linear_torque

    def impl(i_s_alpha, i_s_beta, i_r_d, i_r_q, k):
        return f(i_s_alpha, i_s_beta, i_r_d, i_r_q, k)
    return impl

__all__ = ["foc_step", "traction_step", "pwm_voltage", "torque_capability", "motor_didt", "motor_torque", "STEPS"]
