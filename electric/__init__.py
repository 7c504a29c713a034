"""Electrical part of the drive: the three-phase asynchronous motor of the paper's Eqs. (5)–(7)
(``electric.motor``), and the inverter-fed supply (issue 11), in rooms of one purpose: its parameters
(``electric.supply``), the traction control and its anti-slip (``electric.traction_control``,
``electric.antislip``), the current loop (``electric.current_control``) and the inverter
(``electric.inverter``). ``electric.foc`` re-exports the last four under their old name."""
from .current_control import (FOC_OUT_NAMES, FOC_STATE_NAMES, N_FOC_OUT, N_FOC_STATE, FieldOrientedController,
                              FocConstants, FocInputs, FocOutputs, FocState, check_foc, foc_constants,
                              foc_magnetized_state, foc_steady_currents, foc_step, steady_state_voltage)
from .inverter import limit_voltage, pwm_voltage
from .motor import InductionMotor, MotorConstants, park_didt, park_power, park_torque, supply_voltage
from .supply import SupplyFOC
from .traction_control import (N_TRACTION_OUT, N_TRACTION_STATE, TRACTION_OUT_NAMES, TRACTION_STATE_NAMES,
                               TractionConstants, TractionControl, TractionController, TractionInputs,
                               TractionOutputs, TractionState, traction_constants, traction_initial_state,
                               traction_step)

__all__ = [
    "InductionMotor", "MotorConstants", "park_didt", "park_power", "park_torque", "supply_voltage",
    "SupplyFOC", "TractionControl", "FocConstants", "TractionConstants",
    "foc_constants", "traction_constants", "foc_step", "foc_magnetized_state", "foc_steady_currents", "traction_step",
    "traction_initial_state", "pwm_voltage", "limit_voltage", "check_foc", "steady_state_voltage",
    "FieldOrientedController", "TractionController", "FocInputs", "FocOutputs", "FocState",
    "TractionInputs", "TractionOutputs", "TractionState",
    "FOC_STATE_NAMES", "FOC_OUT_NAMES", "TRACTION_STATE_NAMES", "TRACTION_OUT_NAMES",
    "N_FOC_STATE", "N_FOC_OUT", "N_TRACTION_STATE", "N_TRACTION_OUT",
    "simulate_held_speed", "HeldSpeedResult",
]


def __getattr__(name):
    # the held-speed simulation is compiled with numba: imported on first use, so that importing the package
    # (and every command that does not compile, e.g. ``wheelset-drive --help``) does not load numba
    if name in ("simulate_held_speed", "HeldSpeedResult"):
        from . import drive_sim
        return getattr(drive_sim, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
