"""The current loop as a Python object for users' own scripts: :class:`FieldOrientedController` on
:func:`~electric.current_control.foc_step`, with its inputs, outputs and state as dataclasses."""
from __future__ import annotations

from dataclasses import dataclass

from .current_loop_constants import foc_constants
from .current_loop_step import FO_UA, FO_UB, FOC_OUT_NAMES, FOC_STATE_NAMES, foc_magnetized_state, foc_step
from .sampled import SampledController, check_layout
from .supply import SupplyFOC


@dataclass(frozen=True)
class FocInputs:
    """Inputs of the FOC at a sample instant: the sampled stator currents (power-invariant αβ)
    [A], the rotor's mechanical speed [rad/s] and the torque reference [Nm]."""

    i_s_alpha: float
    i_s_beta: float
    omega_motor: float
    T_ref: float


@dataclass(frozen=True)
class FocOutputs:
    """Outputs of one FOC sample (:data:`FOC_OUT_NAMES`): the voltage to hold over the coming
    period [V], the limited torque reference [Nm], flux-frame currents and references [A], the new
    command in dq [V], the saturation flag, ω_s [rad/s] and the flux estimate [Vs]."""

    u_alpha: float
    u_beta: float
    T_ref: float
    i_d: float
    i_q: float
    i_d_ref: float
    i_q_ref: float
    u_d: float
    u_q: float
    saturated: float
    omega_s: float
    psi_hat: float


@dataclass(frozen=True)
class FocState:
    """The FOC's states (:data:`FOC_STATE_NAMES`): flux estimate [Vs], flux angle [rad], PI
    integrators [V], held commands [V]."""

    psi_hat: float
    theta_s: float
    x_d: float
    x_q: float
    u_alpha_next: float
    u_beta_next: float
    u_d_next: float
    u_q_next: float
    u_alpha_prev: float
    u_beta_prev: float


check_layout(FocOutputs, FOC_OUT_NAMES)
check_layout(FocState, FOC_STATE_NAMES)


class FieldOrientedController(SampledController):
    """Sampled-data rotor-flux-oriented controller for scripts: ``reset()``, then at each sample
    instant ``sample(i_s_alpha, i_s_beta, omega_motor, T_ref)`` → voltage to hold for ``T_s``.

    Built on :func:`foc_step`; ``state`` and ``out`` are the arrays it works on (see
    :data:`FOC_STATE_NAMES`, :data:`FOC_OUT_NAMES`), ``cp`` the :class:`FocConstants`.
    """

    State = FocState
    Outputs = FocOutputs

    def __init__(self, supply: SupplyFOC, motor):
        super().__init__()
        self.supply = supply
        self.cp = foc_constants(supply, motor)

    @property
    def T_s(self):
        return self.cp.T_s

    def reset(self, magnetized=False, omega_motor=0.0):
        """Zero state (no flux), or the magnetised zero-torque steady state at ``omega_motor``."""
        self.state[:] = 0.0
        self.out[:] = 0.0
        if magnetized:
            foc_magnetized_state(self.state, self.cp, omega_motor)

    def sample(self, i_s_alpha, i_s_beta, omega_motor, T_ref):
        """Run one sample; returns (u_alpha, u_beta) [V] to hold until the next sample."""
        foc_step(self.state, self.cp, i_s_alpha, i_s_beta, omega_motor, T_ref, self.out)
        return float(self.out[FO_UA]), float(self.out[FO_UB])

    def step(self, inputs: FocInputs) -> FocOutputs:
        """Run one sample from a :class:`FocInputs`; returns all outputs."""
        self.sample(inputs.i_s_alpha, inputs.i_s_beta, inputs.omega_motor, inputs.T_ref)
        return self.outputs()
