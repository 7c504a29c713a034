"""The inverter-fed drive's control and inverter in one name, for scripts written against ``electric.foc``.

The code lives in rooms of one purpose each (issue 19; motulator's split into the model and the control):

- ``electric.supply``: the supply's parameters ``[supply] kind = "foc"`` (:class:`SupplyFOC`);
- ``electric.traction_control``: torque demand with a ramp, speed PI, the traction state; its parameters
  ``[control]`` (:class:`TractionControl`, :func:`traction_step`);
- ``electric.antislip``: the threshold anti-slip (creep and rim acceleration -> torque factor);
- ``electric.current_control``: the rotor-flux-oriented current loop (:func:`foc_step`), its steady state,
  the check before a run (:func:`check_foc`);
- ``electric.inverter``: the voltage limit and carrier-based PWM (:func:`pwm_voltage`, float and symbolic);
- ``electric.jitable``: registers the steps of the above with numba for the compiled kernels.

In signal order::

    traction_control / traction_step   torque demand with a ramp, speed PI, anti-slip  -> T_ref
    current_control  / foc_step        rotor-flux-oriented current control              -> u_αβ command
    inverter         / limit_voltage,  averaged (the command is the stator voltage) or
                       pwm_voltage     carrier-based PWM (switched stator voltage at time t)

This module only re-exports their public names (and the index constants of the state and output arrays),
so that ``from electric.foc import foc_step, FO_UA`` keeps working; the package's own modules import from
the rooms. New code can import from ``electric`` or from the room itself.
"""
from __future__ import annotations

from .current_control import (FO_ID, FO_ID_REF, FO_IQ, FO_IQ_REF, FO_PSI, FO_SAT, FO_TREF, FO_UA, FO_UB, FO_UD,
                              FO_UQ, FO_WS, FOC_OUT_NAMES, FOC_STATE_NAMES, FS_PSI, FS_THETA, FS_UA_NEXT,
                              FS_UA_PREV, FS_UB_NEXT, FS_UB_PREV, FS_UD_NEXT, FS_UQ_NEXT, FS_XD, FS_XQ, N_FOC_OUT,
                              N_FOC_STATE, FieldOrientedController, FocConstants, FocInputs, FocOutputs, FocState,
                              check_foc, foc_constants, foc_magnetized_state, foc_steady_currents, foc_step,
                              machine_constants, steady_state_voltage)
from .inverter import SQRT2, SQRT3, SQRT_2_3, limit_voltage, pwm_voltage
from .supply import SupplyFOC
from .traction_control import (N_TRACTION_OUT, N_TRACTION_STATE, TO_ACCEL, TO_CREEP, TO_SLIP, TO_TCMD, TO_TREF,
                               TRACTION_OUT_NAMES, TRACTION_STATE_NAMES, TS_KAS, TS_STARTED, TS_TRAMP, TS_WPREV,
                               TS_XSPEED, TractionConstants, TractionControl, TractionController, TractionInputs,
                               TractionOutputs, TractionState, traction_constants, traction_initial_state,
                               traction_step)

__all__ = [name for name in dir() if not name.startswith("_") and name != "annotations"]
