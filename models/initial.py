"""The initial state of a run, from ``[initial]``: the one place every solver takes it from.

This is the layer that prepares a run, above the parameters: ``initial.state = "operating-point"`` needs
the steady operating point of ``models.steady_state``.
"""
from __future__ import annotations

from .contact import WheelLaws, creep_speed, regularized_mu
from .gear_mesh import static_deflection
from .parameters import ConfigError
from .steady_state import NoOperatingPoint, operating_point
from .steady_state_sampled import foc_fixed_point



def initial_state(params) -> tuple:
    """The 16 initial states (``models.timeseries.STATES``) of ``params.initial``.

    All angles are 0 except φ3 = +twist0/2, φ4 = −twist0/2. ``state = "synchronous"``: rotor and pinion at
    synchronous speed ω_e/p, the wheels at χ·ω_e/p. ``state = "rolling"``: every part turning with the
    vehicle, the wheels at V/r_i (zero creep; at standstill, all at rest). The currents are zero (the
    motor switched on at t = 0) or at the equivalent-circuit steady state of the rotor's speed. With
    ``state = "operating-point"`` every state starts at the drive's steady operating point, the twist
    seed added on top. The creep torques start in equilibrium with the initial creep, the vehicle at
    x = 0 with the speed of ``track.V`` or ``s0``.
    """
    ini = params.initial
    tw = ini.twist0
    chi = params.drivetrain.chi
    V = params.V
    if ini.state == "operating-point" and params.foc:
        # the exact steady state of the sampled, controlled drive (models.steady_state_sampled)
        y = foc_fixed_point(params)[0]
        mech = (y[0], y[1], y[2] + 0.5 * tw, y[3] - 0.5 * tw, y[4], y[5], y[6], y[7])
        currents = tuple(y[8:12])
    elif ini.state == "operating-point":
        try:
            x = operating_point(params, scan=False).x
        except NoOperatingPoint as exc:
            raise ConfigError(f"initial.state = 'operating-point': the drive has no operating point to start "
                              f"from ({exc}); allowed then: 'synchronous' or 'rolling'") from None
        # relative angles θ_c = φ1 − φ2, θ_l = χφ2 − φ3, θ_r = χφ2 − φ4 with φ2 = 0; the stationary-frame
        # currents at t = 0 equal the synchronous-frame ones. With a compliant mesh the gear wheel lags χφ2
        # by its static deflection δ0 and the wheels with it (θ_l, θ_r are then φ_g − φ3, φ_g − φ4)
        d0 = mesh_deflection(params, params.drivetrain.k2 * x[1] + params.drivetrain.k3 * x[2])
        mech = (x[0], 0.0, -x[1] - d0 + 0.5 * tw, -x[2] - d0 - 0.5 * tw, x[3], x[4], x[5], x[6])
        currents = tuple(x[7:11])
    else:
        if ini.state == "rolling":
            w_l, w_r = V / params.wheel_radius("l"), V / params.wheel_radius("r")
            w = V / (params.mean_wheel_radius * chi)
        else:
            w = params.motor.omega_sync
            w_l = w_r = chi * w
        mech = (0.0, 0.0, 0.5 * tw, -0.5 * tw, w, w, w_l, w_r)
        if ini.currents == "steady-state" and params.foc:
            currents = _foc_currents(params, 0.0, w)  # magnetised, no load (the weakened flux above base speed)
        elif ini.currents == "steady-state":
            currents = tuple(params.motor.steady_state_currents(w, 0.0))
        else:
            currents = (0.0, 0.0, 0.0, 0.0)
    T_l, T_r = (creep_torque(params, side, omega, V, 0.0) for side, omega in (("l", mech[6]), ("r", mech[7])))
    return mech + currents + (T_l, T_r, 0.0, V)


def mesh_deflection(params, T_mesh):
    """The static relative angle δ0 = χφ2 − φ_g [rad] of a compliant mesh carrying the steady torque ``T_mesh``
    [Nm at the gear wheel] (``models.gear_mesh.static_deflection``); 0 for the rigid gear."""
    d = params.drivetrain
    return 0.0 if d.mesh_stiffness is None else static_deflection(d, T_mesh)


def initial_gear(params, y0=None) -> tuple:
    """(φ_g, φ̇_g) of the gear wheel at t = 0 with a compliant mesh, for the 16 initial states ``y0``
    (:func:`initial_state` if None): χ·φ2 less the static deflection at the operating point
    (:func:`mesh_deflection`; elsewhere the torque is zero and the pinion starts in the middle of the gap), and
    χ·φ̇2."""
    y0 = initial_state(params) if y0 is None else y0
    d = params.drivetrain
    d0 = 0.0
    if params.initial.state == "operating-point":  # as initial_state: the steady axle torques k2·θ_l + k3·θ_r
        x = operating_point(params, scan=False).x
        d0 = mesh_deflection(params, d.k2 * x[1] + d.k3 * x[2])
    return d.chi * y0[1] - d0, d.chi * y0[5]


def creep_torque(params, side, omega_wheel, V, x):
    """The instantaneous creep torque r_i·μ_i(s_i)·N_i [Nm] of wheel ``side`` at wheel speed
    ``omega_wheel`` [rad/s], vehicle speed ``V`` [m/s] and position ``x`` [m] (``models.contact``)."""
    t = params.track
    r = params.wheel_radius(side)
    V_reg = creep_speed(V, t.creep_speed_min)
    w = r * omega_wheel - V
    law = WheelLaws(params).at(side, x)
    return r * params.wheel_normal_force(side) * regularized_mu(law.kind, w / V_reg, w, law.coefficients,
                                                                  t.creep_regularization, V_reg)


def _foc_currents(params, torque, omega_motor=0.0):
    from electric import foc_constants, foc_steady_currents
    return tuple(float(c) for c in foc_steady_currents(foc_constants(params.supply, params.motor), torque,
                                                       omega_motor))


def controller_initial_state(params, y0):
    """The FOC and traction controllers' initial states for the run's initial state ``y0``: arrays
    ``(foc_state, traction_state, hold)``, ``hold`` = (u_alpha, u_beta, T_ref) held before the first sample.
    Zero currents: the controller starts cold (no flux); "steady-state" currents: magnetised at no load,
    the torque demand ramped from 0; "operating-point": the fixed point of the sampled drive
    (``models.steady_state_sampled``), in equilibrium with ``y0``."""
    import numpy as np
    from electric import (FOC_STATE_NAMES, N_FOC_STATE, N_TRACTION_STATE, foc_constants, foc_magnetized_state,
                          traction_initial_state)
    ini = params.initial
    ua, ub = FOC_STATE_NAMES.index("u_alpha_next"), FOC_STATE_NAMES.index("u_beta_next")
    if ini.state == "operating-point":
        y, fstate, tstate, _, _, _ = foc_fixed_point(params)
        if params.control.antislip:
            from electric import TRACTION_STATE_NAMES
            tstate[TRACTION_STATE_NAMES.index("k_antislip")] = 1.0
        from electric import park_torque
        return fstate, tstate, np.array([fstate[ua], fstate[ub], park_torque(*y[8:12], params.motor.k)])
    cp = foc_constants(params.supply, params.motor)
    fstate = np.zeros(N_FOC_STATE)
    tstate = np.zeros(N_TRACTION_STATE)
    if ini.currents == "steady-state":
        foc_magnetized_state(fstate, cp, y0[4], 0.0)
    traction_initial_state(tstate, 0.0)
    return fstate, tstate, np.array([fstate[ua], fstate[ub], 0.0])
