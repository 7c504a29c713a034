"""The current loop of the traction motor: rotor-flux-oriented control (FOC), a sampled-data controller.

Everything here uses the motor's power-invariant αβ scaling (``electric.motor``): a space vector is
``x = √(2/3)·(x_a + a·x_b + a²·x_c)``, so the line supply of Eq. (5) is ``|u| = √(3/2)·U``. The
controller knows nothing of Exudyn or of the integrator that drives it. Its parameters are
:class:`~electric.supply.SupplyFOC`; the torque reference comes from ``electric.traction_control``; the
command goes to the inverter (``electric.inverter``: the voltage limit, PWM).

Machine quantities used by the controller (derived from :class:`~electric.motor.InductionMotor`):
``Lss = Ls + Lm/2``, ``Lrr = Lr + Lm/2``, ``M = 3/2·Lm``, ``k_r = M/Lrr``, rotor time constant
``τ_r = Lrr/Rr``, transient (leakage) inductance ``L_σ = Lss − M²/Lrr = σ·Lss`` and the
"total" resistance ``R_σ = Rs + k_r²·Rr``. These are the inverse-Γ parameters (Slemon, IEEE TIA
1989, https://doi.org/10.1109/28.44251): ``L_sgm = L_σ``, ``L_M = M²/Lrr``, ``R_R = k_r²·Rr``.

Field-oriented control, indirect rotor-flux orientation (Blaschke, Siemens Review 34, 1972;
Hasse's indirect method as in Novotny & Lipo, "Vector control and dynamics of AC drives", 1996,
Ch. 5; Holtz, "Sensorless control of induction motor drives", Proc. IEEE 90(8), 2002). In the
frame of the rotor flux ψ_r (d axis along ψ_r, angle θ_s, frequency ω_s)::

    τ_r·dψ_r/dt + ψ_r = M·i_d                            rotor flux (current model)
    ω_s = p·ω + ω_slip,  ω_slip = Rr·M·i_q / (Lrr·ψ_r)    slip frequency from the machine model
    T   = p·(M/Lrr)·ψ_r·i_q                               torque (Eq. 6 in flux coordinates)

The current model is integrated in the controller from the *measured* currents (a current-model
flux estimator; with exact parameters it equals the true flux), so the references are
``i_d_ref = ψ_r_ref/M`` and ``i_q_ref = T_ref·Lrr/(p·M·ψ̂_r)``, limited to ``|i| ≤ i_max`` with
priority to ``i_d``. The stator equation in the same frame (inverse-Γ form) is::

    L_σ·di/dt = u − R_σ·i − j·ω_s·L_σ·i + (Rr/Lrr − j·p·ω)·k_r·ψ_r

Current controller, in complex form (e = i_ref − i, x the integrator, u_real the realized voltage)::

    u = k_t·i_ref − k_fb·i + x + c_ff·u_ff
    u_ff = j·ω_s·L_σ·i − (Rr/Lrr − j·p·ω)·k_r·ψ̂_r           (cross terms and back-EMF)
    x_{k+1} = x_k + T_s·[k_i·e + g_aw·(u_real − u) + c_int·j·ω_s·(k_t·e + u_real − u)]

``current_controller = "imc"`` (default): internal-model control with active resistance
(Harnefors & Nee, "Model-based current control of AC machines using the internal model control
method", IEEE TIA 34(1), 1998): R_a = α_c·L_σ − R_σ, k_t = α_c·L_σ, k_fb = k_t + R_a,
k_i = α_c²·L_σ, g_aw = k_i/k_t = α_c, explicit decoupling c_ff = 1, c_int = 0. With exact
parameters and no delay the closed loop is ``i = α_c/(s + α_c)·i_ref`` in both axes.
``"complex_2dof"``: the 2DOF synchronous-frame complex-vector PI (Briz, Degner & Lorenz, IEEE TIA
36(3), 2000, https://doi.org/10.1109/28.845057): k_t = α_c·L_σ, k_fb = 2·k_t, k_i = α_c·k_t,
g_aw = α_c, no feedforward, the j·ω_s term in the integrator instead (c_int = 1), and u_real the
mean of the last two held commands — the structure motulator 0.5.0 uses; kept for the cross-check.

Anti-windup is back-calculation (Åström & Hägglund, "Advanced PID control", ISA 2006, Sec. 3.5)
with tracking time ``1/g_aw = 1/α_c``, driven by the *realized* voltage: for "imc" the limited
command the inverter holds over the current period. Using the held (delayed) command rather than
the current limited one keeps the integrator from integrating over the computation delay: without
it the q-current overshoots ≈ 10 % at α_c·T_s = 0.31; with it ≈ 1.5 %. The voltage is limited to
the circle inscribed in the inverter's hexagon (the linear range of space-vector PWM), scaled by
``modulation_limit``.

Sampling correction (``sampling_correction``, derived in docs/foc.md): the voltage is held
constant in the stationary frame over a period while the frame turns by ω_s·T_s, so the period
mean of the current differs from its sample at t_k by ``j·ω_s·T_s²/(12·L_σ)·u``. Uncorrected,
the current model regulates the samples and the flux settles low by ≈ (ω_s·T_s)²/(12·σ)
(2.4 % at 94 rad/s no load, 250 µs); the controller therefore feeds the corrected current to the
current loop and to the flux model.

Digital delays: the currents are sampled at ``t_k``; the command computed there is applied from
``t_k + T_s`` to ``t_k + 2·T_s`` (one-sample computation delay, zero-order hold). Its angle is
advanced by ``k_comp·T_s·ω_s`` with ``k_comp = 1.5`` (the mid-point of the period it is applied
in; Bae & Sul, IEEE TIA 39(3) 2003, https://doi.org/10.1109/TIA.2003.810660).

Field weakening (``supply.field_weakening``, default on; docs/foc.md, "Field weakening in the controller"). The
law is the voltage-limited maximum torque of ``electric.field_weakening`` (Kim & Sul, IEEE TIE 44(4) 1997, with
Rs and the slip), for the *sampled* steady state: the held voltage's fundamental in the turning frame is the
command times sinc(ω_s·T_s/2), and ``fw_voltage_margin`` of the circle is kept free
(:func:`sampled_max_torque_point`). :func:`foc_constants` tabulates the maximum torque and its flux against ln ω
(:func:`envelope_table`, the array ``FocConstants.env``); per sample :func:`weakened_references` limits the
torque to the table's |T_cap| (:func:`envelope_branch`), takes the largest flux at which that torque fits the
voltage and the current limit (:func:`flux_reference`: ψ_r_ref wherever it fits, so below base speed the
controller is the one without field weakening, bit for bit), drives the flux there at ``alpha_psi``
(:func:`flux_current`) and, while the flux still lags, limits the torque to what the present flux allows
(:func:`torque_at_flux`). :func:`torque_capability` gives traction control the same limits. Overmodulation is not
in: the voltage stays within the linear-SVPWM circle.

One sample, :func:`foc_step`, in signal order: the currents into the flux frame, their period mean and
ω_s (:func:`period_mean_currents`), the references (:func:`current_references`, with field weakening
:func:`weakened_references`), the PI with its
feedforward (:func:`controller_voltage`), the inverter's voltage limit, the realized voltage
(:func:`realized_voltage`), the integrators (:func:`integrate`), the command for the next period
(:func:`hold_next_command`) and the flux model (:func:`advance_flux_model`).

Array layouts (all float64): the controller state ``FOC_STATE_NAMES`` and its outputs ``FOC_OUT_NAMES``,
each with named index constants. Constant parameters are the NamedTuple :class:`FocConstants` (floats and the
envelope table's array), which numba accepts as it is.
"""
from __future__ import annotations

# The room's parts, each in its module; every name is importable from here as before:
# ``current_loop_constants`` (FocConstants, the envelope table), ``current_loop_step`` (the array layouts and
# the hot path), ``current_loop_checks`` (the checks before a run), ``current_loop_controller`` (the wrapper).
from .current_loop_checks import check_foc, steady_state_voltage
from .current_loop_constants import (ENV_KNOTS, ENV_LNPSI, ENV_LNT, ENV_NODES, ENV_SAMPLING_LIMIT, ENV_SEGMENT,
                                     ENV_SIZE, ENV_TOP, ENV_W0, FocConstants, envelope_table, foc_constants,
                                     sampled_max_torque_point, sampled_voltage_factor)
from .current_loop_controller import FieldOrientedController, FocInputs, FocOutputs, FocState
from .current_loop_step import (FO_ID, FO_ID_REF, FO_IQ, FO_IQ_REF, FO_PSI, FO_SAT, FO_TREF, FO_UA, FO_UB, FO_UD,
                                FO_UQ, FO_WS, FOC_OUT_NAMES, FOC_STATE_NAMES, FS_PSI, FS_THETA, FS_UA_NEXT,
                                FS_UA_PREV, FS_UB_NEXT, FS_UB_PREV, FS_UD_NEXT, FS_UQ_NEXT, FS_XD, FS_XQ, HOT_PATH,
                                N_FOC_OUT, N_FOC_STATE, advance_flux_model, controller_voltage, current_references,
                                envelope_branch, feedforward, flux_current, flux_reference, foc_magnetized_state,
                                foc_steady_currents, foc_step, from_frame, hold_next_command, integrate,
                                period_mean_currents, realized_voltage, stator_frequency, steady_flux_current,
                                steady_voltage_excess, to_frame, torque_at_flux, torque_capability,
                                weakened_references)
from .machine import machine_constants  # importable from here before the split (electric.foc takes it)

__all__ = [
    "FocConstants", "ENV_KNOTS", "ENV_LNPSI", "ENV_LNT", "ENV_NODES", "ENV_SAMPLING_LIMIT", "ENV_SEGMENT",
    "ENV_SIZE", "ENV_TOP", "ENV_W0", "envelope_table", "foc_constants", "sampled_max_torque_point",
    "sampled_voltage_factor",
    "FOC_STATE_NAMES", "FOC_OUT_NAMES", "N_FOC_STATE", "N_FOC_OUT", "FS_PSI", "FS_THETA", "FS_XD", "FS_XQ",
    "FS_UA_NEXT", "FS_UB_NEXT", "FS_UD_NEXT", "FS_UQ_NEXT", "FS_UA_PREV", "FS_UB_PREV", "FO_UA", "FO_UB",
    "FO_TREF", "FO_ID", "FO_IQ", "FO_ID_REF", "FO_IQ_REF", "FO_UD", "FO_UQ", "FO_SAT", "FO_WS", "FO_PSI",
    "HOT_PATH", "to_frame", "from_frame", "stator_frequency", "period_mean_currents", "current_references",
    "feedforward", "controller_voltage", "realized_voltage", "integrate", "hold_next_command",
    "advance_flux_model", "envelope_branch", "torque_capability", "steady_voltage_excess", "torque_at_flux",
    "flux_reference", "flux_current", "weakened_references", "foc_step", "foc_magnetized_state",
    "steady_flux_current", "foc_steady_currents",
    "steady_state_voltage", "check_foc",
    "FocInputs", "FocOutputs", "FocState", "FieldOrientedController", "machine_constants",
]
