"""The steady state of the drive under field-oriented control (``supply.kind = "foc"``): the wheel speed
where the creep torques balance the limited torque demand, its notes, and an operating point against the
motor's rating."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .contact import creep_speed
from .steady_state_line import NoOperatingPoint, bisect
from .sync_frame import SyncFrameModel


@dataclass
class FocOperatingPoint:
    """The steady state of the inverter-fed drive at the torque demand (``supply.kind = "foc"``): the
    motor torque is the demand (after the current limit), the wheels turn at the speed where the creep
    torques balance it."""

    omega_motor: float
    creep_l: float
    creep_r: float
    T_motor: float
    T_creep_l: float
    T_creep_r: float
    theta_clutch: float
    theta_axle_l: float
    theta_axle_r: float
    currents: tuple  # (i_s_alpha, i_s_beta, i_r_d, i_r_q) at t = 0, the flux along α
    other_creeps: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    R_s: float = 0.0  # the motor's resistances, for the copper losses in P_el [Ω]
    R_r: float = 0.0
    motor_slip: float = math.nan  # not a line-fed motor: no slip against a supply frequency

    @property
    def P_el(self):
        """Mechanical output T·ω plus the stator and rotor copper losses [W] (the inverter is lossless)."""
        i_sa, i_sb, i_rd, i_rq = self.currents
        return self.T_motor * self.omega_motor + self.R_s * (i_sa ** 2 + i_sb ** 2) + self.R_r * (i_rd ** 2 + i_rq ** 2)

    def to_dict(self):
        return {"supply": "foc", "omega_motor_rad_per_s": self.omega_motor, "creep_l": self.creep_l,
                "creep_r": self.creep_r, "T_motor_Nm": self.T_motor, "T_creep_l_Nm": self.T_creep_l,
                "T_creep_r_Nm": self.T_creep_r, "P_el_kW": self.P_el / 1e3, "clutch_twist_rad": self.theta_clutch,
                "axle_twist_l_rad": self.theta_axle_l, "axle_twist_r_rad": self.theta_axle_r,
                "currents_at_t0_A": list(self.currents), "other_balancing_creeps": self.other_creeps,
                "notes": self.notes}


def foc_operating_point(params, omega_wheel=None) -> FocOperatingPoint:
    """The FOC drive's steady state at ``control.T_demand`` (see :class:`FocOperatingPoint`), the demand limited as
    the controller limits it (the current limit at ψ_r_ref, and T_max, P_max/|ω| and with field weakening the
    machine's envelope at the wheel speed of the balance, ``electric.traction_control.torque_limits``). Of several
    wheel speeds that balance the torque, the one of lowest non-negative creep is taken, or with ``omega_wheel``
    [rad/s] the one nearest that wheel speed (a speed loop that holds it: the torque is then the balance's there,
    and on Eq. (4)'s law above ≈ 2.09 kNm a second balance lies on the rising branch). Raises
    :class:`NoOperatingPoint` if none balances it, e.g. a demand beyond the adhesion limit."""
    from electric import foc_constants, foc_steady_currents
    model = SyncFrameModel(params)
    cp = foc_constants(params.supply, params.motor)
    i_q_max = math.sqrt(max(cp.i_max ** 2 - cp.i_d_ref ** 2, 0.0))
    T = max(-cp.p * cp.k_r * cp.psi_ref * i_q_max, min(cp.p * cp.k_r * cp.psi_ref * i_q_max, params.control.T_demand))
    chi, V = model.chi, model.V
    r_bar = params.mean_wheel_radius
    V_reg = creep_speed(V, model.v_min)

    from electric.current_control import torque_capability
    from electric.traction_control import torque_limits, traction_constants
    tp = traction_constants(params.control, params.supply.T_s)

    def limited(w):  # the torque at wheel speed w: the demand within T_max, P_max and the envelope (FW)
        T_hi, T_lo = torque_limits(tp, w / chi, *torque_capability(cp, w / chi))
        return min(max(T, -T_lo), T_hi)

    def g(s):  # torque balance at the mean-radius creep s
        w = (V + s * V_reg) / r_bar
        return chi * (model.creep_torque(w, "l") + model.creep_torque(w, "r")) - limited(w)

    grid = np.linspace(-0.5, 1.0, 6001)
    f = np.array([g(s) for s in grid])
    roots = []
    for i in range(grid.size - 1):
        if f[i] == 0.0:
            roots.append(float(grid[i]))
        elif f[i] * f[i + 1] < 0.0:
            root = bisect(g, grid[i], grid[i + 1], 1e-14)
            if abs(g(root)) < 1e-6 * max(abs(T), 1.0):  # not a jump of the law
                roots.append(float(root))
    if not roots:
        raise NoOperatingPoint(f"no wheel speed balances the torque demand {T:.5g} Nm with the creep torques "
                               f"(creep -0.5 to 1): the demand exceeds the adhesion limit, or meets it only at a "
                               f"jump of the adhesion law")
    good = [s for s in roots if s >= 0.0]
    s = min(good) if good else max(roots)
    if omega_wheel is not None:
        s = min(roots, key=lambda q: abs((V + q * V_reg) / r_bar - omega_wheel))
    w = (V + s * V_reg) / r_bar
    T = limited(w)
    T_l, T_r = model.creep_torque(w, "l"), model.creep_torque(w, "r")
    r_l, r_r = model.wheels["l"][0], model.wheels["r"][0]
    return FocOperatingPoint(
        omega_motor=w / chi, creep_l=(r_l * w - V) / V_reg, creep_r=(r_r * w - V) / V_reg, T_motor=T,
        T_creep_l=T_l, T_creep_r=T_r, theta_clutch=T / model.k[0], theta_axle_l=T_l / model.k[1],
        theta_axle_r=T_r / model.k[2], currents=tuple(float(c) for c in foc_steady_currents(cp, T, w / chi)),
        other_creeps=[x for x in roots if x != s], R_s=params.motor.Rs, R_r=params.motor.Rr)


def foc_operating_point_with_notes(params):
    """The FOC drive's operating point with notes on its speed loop, anti-slip and voltage limit. With the
    speed PI on wheel speed and unsaturated, the operating point is at the wheel speed v_ref/r̄ (the torque
    from the creep balance there); otherwise at the torque demand."""
    from electric import steady_state_voltage
    c = params.control
    note = []
    op = None
    if c.speed_control:
        model = SyncFrameModel(params)
        if c.speed_feedback == "wheel":
            w = c.v_ref / params.mean_wheel_radius
            T = model.chi * (model.creep_torque(w, "l") + model.creep_torque(w, "r"))
            if 0.0 <= T <= c.T_demand:
                op = foc_operating_point(params.replace(control={"T_demand": float(T)}), omega_wheel=w)
                note.append(f"the speed PI holds the wheels at v_ref = {c.v_ref:g} m/s (torque {T:.5g} Nm, "
                            f"below the demand {c.T_demand:g} Nm)")
            else:
                note.append(f"the speed PI is saturated at the torque demand {c.T_demand:g} Nm (holding v_ref = "
                            f"{c.v_ref:g} m/s would need {T:.5g} Nm): no speed feedback at this point")
        else:
            note.append("the speed PI acts on the vehicle speed, taken at its current value (quasi-static)")
    if op is None:
        op = foc_operating_point(params)
    if c.antislip:
        worst = max(op.creep_l, op.creep_r)
        note.append(f"anti-slip {'is active' if worst > c.creep_threshold else 'is inactive'} at this point "
                    f"(creep {worst:.4g} against the threshold {c.creep_threshold:g})"
                    + ("; it reduces the torque until the creep falls below the threshold, so the drive does not "
                       "stay here" if worst > c.creep_threshold else "") + "; the linearization leaves it out")
    u = steady_state_voltage(params.supply, params.motor, op.omega_motor, op.T_motor)
    if u > params.supply.u_max and params.supply.field_weakening:
        note.append(f"field weakening: at {op.omega_motor:.4g} rad/s and {op.T_motor:.5g} Nm (the demand within the "
                    f"machine's envelope) the flux is below psi_r_ref")
    elif u > params.supply.u_max:
        note.append(f"the inverter cannot hold this point: at {op.omega_motor:.4g} rad/s and {op.T_motor:.5g} Nm the "
                    f"motor needs |u| = {u:.5g} V, more than u_max = {params.supply.u_max:.5g} V (no field weakening "
                    f"is modelled); the current loop saturates")
    op.notes = note
    return op


def operating_point_rating(params, op):
    """The steady operating point ``op`` (line-fed :class:`OperatingPoint` or :class:`FocOperatingPoint`)
    against the motor's rating: ``electric.nameplate.rating_check`` of its stator current, stator voltage and
    mechanical power T·ω."""
    from electric.nameplate import rating_check
    if isinstance(op, FocOperatingPoint):
        from electric import steady_state_voltage
        i_s = math.hypot(op.currents[0], op.currents[1])
        u_s = steady_state_voltage(params.supply, params.motor, op.omega_motor, op.T_motor)
    else:  # the synchronous frame keeps the magnitudes; the line voltage is the supply's
        i_s = math.hypot(op.x[7], op.x[8])
        u_s = params.motor.k.u_amp
    return rating_check(params.motor, i_s, u_s, op.T_motor * op.omega_motor)


__all__ = ["FocOperatingPoint", "foc_operating_point", "foc_operating_point_with_notes", "operating_point_rating"]
