"""One drive's right-hand side, written once for every kernel (``models.kernels``, the vehicle's with rods in
``models.kernels_rods``): :func:`_drive_rhs`, Eq. (1) in the named constants of
``models.drivetrain.DrivetrainConstants``, Eq. (5) and the contact, and :func:`_mesh_rhs`, the compliant gear
mesh's share. Moved here from ``models.kernels`` unchanged, so that both kernel modules take it without an import
cycle."""
from __future__ import annotations

from numba import njit

from .compiled import (coefficient_row as _coefficient_row, creep_lag_rate as _creep_lag_rate, didt as _didt,
                       law_at as _law_at, law_creep_torque as _law_creep_torque, speed_reg as _speed_reg,
                       torque as _torque, wheel_creep_torque as _wheel_creep_torque)
from .gear_mesh import GEAR_STATES, mesh_torque
from .timeseries import STATES

_mesh_torque = njit(inline="always")(mesh_torque)
N_Y = len(STATES) + 1  # the one-drive state: the 16 states and the energy; the gear wheel's after it
N_GEAR = len(GEAR_STATES)

#: Entries per drive in the vehicle kernel's state: φ1..φ4, φ̇1..φ̇4, four currents, T_l, T_r, ∫p_el dt.
DRIVE_BLOCK = 15


def relaxation_kind(cs):
    """The creep lag of a contact (``ContactTables`` or ``ContactScalars``): 0 none, 1 the constant L, 2 L following
    the law's slope (``track.relaxation = "slope"``). A kernel's compile-time ``RELAX``, or read at run time."""
    if cs.relaxation_length > 0.0:
        return 2 if cs.relax_slope > 0.0 else 1
    return 0


_relaxation_kind = njit(inline="always")(relaxation_kind)


@njit(inline="always")  # inlined: the compile-time flags fold away, the constants stay in registers
def _drive_rhs(u_alpha, u_beta, y, dy, o, x, V, d, km, ct, cs, cl, cr, N_scale_l, N_scale_r, KL, KR, PATCH, RELAX,
               SCALED):
    """dy/dt of one drive's 14 states ``y[o:o + 14]`` (φ1..φ4, φ̇1..φ̇4, the currents, T_l, T_r) at the vehicle's
    position ``x`` and speed ``V``, for the stator voltage (u_alpha, u_beta). With ``SCALED`` the creep torques
    are scaled by the wheel loads over the static ones (the vehicle's load transfer). Returns the creep torques
    (T_l, T_r) on the wheels. ``d, km, ct, cs, cl, cr`` are a :class:`DrivePlant`'s fields, passed one by one:
    a tuple that holds arrays (the tables), passed whole to an inlined function, is reference-counted at every
    stage (3.7x the run time, measured)."""
    # the law's creep torques r·μ(s, w)·N: the law kinds KL, KR, or with PATCH the law under each wheel at x from
    # the table (written here, not in a helper: each level of inlined functions cost compile time, measured)
    # with relaxation = "slope" the lag's rate V̄/L(s) of each wheel, from its law's slope (models.contact)
    slope_lag = RELAX == 2
    rate_l = rate_r = 0.0
    if PATCH:
        law_l = _law_at(x, ct.law_l, ct.seg_start, ct.seg_end, ct.seg_law_l)
        law_r = _law_at(x, ct.law_r, ct.seg_start, ct.seg_end, ct.seg_law_r)
        Ts_l = _wheel_creep_torque(law_l, cs.r_l, cs.N_l, y[o + 6], V, ct)
        Ts_r = _wheel_creep_torque(law_r, cs.r_r, cs.N_r, y[o + 7], V, ct)
        if slope_lag:
            rate_l = _creep_lag_rate(ct.kinds[law_l], _coefficient_row(ct.coeffs, law_l), cs.r_l, y[o + 6], V,
                                     cs.relaxation_length, ct.slope0[law_l], cs.relax_floor, cs.s_reg, cs.v_min)
            rate_r = _creep_lag_rate(ct.kinds[law_r], _coefficient_row(ct.coeffs, law_r), cs.r_r, y[o + 7], V,
                                     cs.relaxation_length, ct.slope0[law_r], cs.relax_floor, cs.s_reg, cs.v_min)
    else:
        Ts_l = _law_creep_torque(KL, cl, cs.r_l, cs.N_l, y[o + 6], V, cs.s_reg, cs.v_min)
        Ts_r = _law_creep_torque(KR, cr, cs.r_r, cs.N_r, y[o + 7], V, cs.s_reg, cs.v_min)
        if slope_lag:
            rate_l = _creep_lag_rate(KL, cl, cs.r_l, y[o + 6], V, cs.relaxation_length, cs.slope0_l, cs.relax_floor,
                                     cs.s_reg, cs.v_min)
            rate_r = _creep_lag_rate(KR, cr, cs.r_r, y[o + 7], V, cs.relaxation_length, cs.slope0_r, cs.relax_floor,
                                     cs.s_reg, cs.v_min)
    if SCALED:
        Ts_l = N_scale_l * Ts_l
        Ts_r = N_scale_r * Ts_r
    if RELAX:
        # (L/V̄)·dT/dt + T = r·μ·N: the creep torque lags the creep
        if not slope_lag:
            rate_l = rate_r = _speed_reg(V, cs.v_min) / cs.relaxation_length
        T_l = y[o + 12]
        T_r = y[o + 13]
        dy[o + 12] = rate_l * (Ts_l - T_l)
        dy[o + 13] = rate_r * (Ts_r - T_r)
    else:
        T_l = Ts_l
        T_r = Ts_r
        dy[o + 12] = 0.0
        dy[o + 13] = 0.0
    phi_rotor, phi_pinion, phi_wheel_l, phi_wheel_r = y[o], y[o + 1], y[o + 2], y[o + 3]  # φ1..φ4
    om_rotor, om_pinion, om_wheel_l, om_wheel_r = y[o + 4], y[o + 5], y[o + 6], y[o + 7]  # φ̇1..φ̇4
    # Eq. (1): I·φ̈ = M_drive − M_creep − K·φ − C·φ̇, each row's K·φ + C·φ̇ summed term by term in the order of
    # the matrix product (the oracle's, tests/oracle_kernels.py), the negative entries of K and C added as
    # positive ones subtracted: the same numbers bit for bit
    M = 0.0 - (d.k1 * phi_rotor + d.c1 * om_rotor)  # rotor: the clutch
    M += d.k1 * phi_pinion + d.c1 * om_pinion
    M += _torque(y[o + 8], y[o + 9], y[o + 10], y[o + 11], km)  # M_s, Eq. (6)
    dy[o + 4] = d.inv_I_rotor * M
    M = 0.0 + (d.k1 * phi_rotor + d.c1 * om_rotor)  # pinion: the clutch and both axle halves through the gear
    M -= d.k_pinion * phi_pinion + d.c_pinion * om_pinion
    M += d.chi_k2 * phi_wheel_l + d.chi_c2 * om_wheel_l
    M += d.chi_k3 * phi_wheel_r + d.chi_c3 * om_wheel_r
    dy[o + 5] = d.inv_I_pinion * M
    M = 0.0 + (d.chi_k2 * phi_pinion + d.chi_c2 * om_pinion)  # left wheel: its axle half and the creep
    M -= d.k2 * phi_wheel_l + d.c2 * om_wheel_l
    M -= T_l
    dy[o + 6] = d.inv_I_wheel_l * M
    M = 0.0 + (d.chi_k3 * phi_pinion + d.chi_c3 * om_pinion)  # right wheel
    M -= d.k3 * phi_wheel_r + d.c3 * om_wheel_r
    M -= T_r
    dy[o + 7] = d.inv_I_wheel_r * M
    dy[o] = om_rotor
    dy[o + 1] = om_pinion
    dy[o + 2] = om_wheel_l
    dy[o + 3] = om_wheel_r
    d0, d1, d2, d3 = _didt(u_alpha, u_beta, y[o + 8], y[o + 9], y[o + 10], y[o + 11], om_rotor, km)  # Eq. (5)
    dy[o + 8] = d0
    dy[o + 9] = d1
    dy[o + 10] = d2
    dy[o + 11] = d3
    return T_l, T_r


@njit(inline="always")
def _mesh_rhs(y, dy, d):
    """The compliant gear mesh's share (``models.gear_mesh``), added to what :func:`_drive_rhs` gave with the
    pinion alone (``d`` the mesh's ``DrivetrainConstants``: no axle half on the pinion): −χ·T_mesh on the pinion,
    the axle halves' pull of the gear wheel on the wheels, and the gear wheel's own equation
    I_g·φ̈_g = T_mesh − k2·(φ_g − φ3) − c2·(φ̇_g − φ̇3) − k3·(φ_g − φ4) − c3·(φ̇_g − φ̇4), its states y[17], y[18]."""
    phi_gear = y[N_Y]
    om_gear = y[N_Y + 1]
    T_mesh = _mesh_torque(d.chi * y[1] - phi_gear, d.chi * y[5] - om_gear, d.k_mesh, d.c_mesh, d.half_backlash)
    axle_l = d.k2 * (phi_gear - y[2]) + d.c2 * (om_gear - y[6])
    axle_r = d.k3 * (phi_gear - y[3]) + d.c3 * (om_gear - y[7])
    dy[5] -= d.inv_I_pinion * (d.chi * T_mesh)
    dy[6] += d.inv_I_wheel_l * (d.k2 * phi_gear + d.c2 * om_gear)
    dy[7] += d.inv_I_wheel_r * (d.k3 * phi_gear + d.c3 * om_gear)
    dy[N_Y] = om_gear
    dy[N_Y + 1] = d.inv_I_gear * (T_mesh - axle_l - axle_r)
