"""The current loop's checks before a run: the steady-state stator voltage, and the set-ups a run cannot
honour refused (``electric.current_control``)."""
from __future__ import annotations

import math
import warnings

from .machine import machine_constants
from .supply import SupplyFOC, check_positive


def steady_state_voltage(supply: SupplyFOC, motor, omega_motor, torque=0.0):
    """Closed-form steady-state stator voltage magnitude [V] under rotor-flux orientation at rotor
    speed ``omega_motor`` [rad/s] and torque ``torque`` [Nm] at ψ_r = psi_r_ref:
    u = R_s·i + j·ω_s·ψ_s with ψ_s = L_σ·i + k_r·ψ_r (flux coordinates)."""
    p, M, _Lss, Lrr, L_sigma, _R, k_r, alpha_r = machine_constants(motor)
    psi = supply.psi_r_ref
    i_d = psi / M
    i_q = torque * Lrr / (p * M * psi)
    omega_s = p * omega_motor + alpha_r * M * i_q / psi
    u_d = motor.Rs * i_d - omega_s * L_sigma * i_q
    u_q = motor.Rs * i_q + omega_s * (L_sigma * i_d + k_r * psi)
    return math.hypot(u_d, u_q)


def check_foc(supply: SupplyFOC, motor, h, omega_operating, torque_operating=0.0):
    """Refuse (ValueError) a FOC set-up the run cannot honour; call it when preparing a run.

    - ``T_s`` must be a whole multiple of the integration step ``h``;
    - ``i_max`` must exceed the magnetising current ψ_r_ref/M (power-invariant magnitude);
    - without field weakening, the DC link must reach the flux at ``omega_operating`` [rad/s, mechanical]
      with ``torque_operating`` [Nm]: the steady-state |u| (:func:`steady_state_voltage`) ≤ u_max (with field
      weakening the flux falls instead, and a torque above the envelope is limited, not refused; what the
      machine cannot hold at all is the caller's to refuse, ``models.parameters.validation``);
    - with PWM, a carrier period must hold at least 20 integration steps.

    Returns the number of integration steps per sample, ``T_s/h``.
    """
    check_positive("run", "h", h)
    ratio = supply.T_s / h
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9 * max(ratio, 1.0):
        raise ValueError(f"supply.T_s = {supply.T_s!r} s: must be a whole multiple of the integration "
                         f"step h = {h!r} s (T_s/h = {ratio:.6g}); e.g. T_s = {max(n, 1) * h:.6g} s, or "
                         f"h = {supply.T_s / math.ceil(ratio):.6g} s")
    _p, M, *_ = machine_constants(motor)
    i_mag = supply.psi_r_ref / M
    if supply.i_max <= i_mag:
        raise ValueError(f"supply.i_max = {supply.i_max!r} A: must exceed the magnetising current "
                         f"psi_r_ref/M = {i_mag:.4g} A (power-invariant magnitude, M = 3/2*Lm), or no "
                         f"current is left for torque")
    u_need = steady_state_voltage(supply, motor, omega_operating, torque_operating)
    if u_need > supply.u_max and not supply.field_weakening:
        raise ValueError(
            f"supply.psi_r_ref = {supply.psi_r_ref!r} Vs: at {omega_operating:.4g} rad/s and "
            f"{torque_operating:.4g} Nm the motor needs |u| = {u_need:.5g} V, more than the DC link gives "
            f"(modulation_limit*u_dc/sqrt(2) = {supply.u_max:.5g} V); lower psi_r_ref below "
            f"{supply.psi_r_ref * supply.u_max / u_need:.4g} Vs or raise u_dc above "
            f"{supply.u_dc * u_need / supply.u_max:.5g} V, or switch field weakening on "
            f"(supply.field_weakening = true)")
    if supply.pwm:
        steps = 1.0 / (supply.f_sw * h)
        if steps < 20.0:
            raise ValueError(f"supply.f_sw = {supply.f_sw!r} Hz: a carrier period holds only {steps:.3g} "
                             f"integration steps of h = {h!r} s; at least 20 are needed, so h <= "
                             f"{1.0 / (20.0 * supply.f_sw):.3g} s or f_sw <= {1.0 / (20.0 * h):.4g} Hz")
        half = 0.5 / supply.f_sw
        r = supply.T_s / half
        if abs(r - round(r)) > 1e-9 * max(r, 1.0):
            warnings.warn(f"supply.T_s = {supply.T_s!r} s is not a whole multiple of the half carrier "
                          f"period {half:.4g} s: samples are not synchronous with the carrier and the "
                          f"sampled current carries ripple", stacklevel=2)
    return n
