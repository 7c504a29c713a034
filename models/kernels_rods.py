"""The vehicle kernel's right-hand side with the bogie frames on traction rods (``locomotive.rod_stiffness``,
docs/vehicle.md "Bogies on traction rods"), compiled into ``models.kernels.vehicle_kernel(rods=True)``.

State: drive k's block ``y[15k:15k+15]`` (``DRIVE_BLOCK``), the car body's x_c, V_c, then each bogie j's x_j, V_j.
Each drive reads the speed and position of its bogie b(k) (creep and track patches) and pushes it:

    m_j·V̇_j = Σ_{k on j} (T_l,k/r_l,k + T_r,k/r_r,k) − F_rod,j,   F_rod,j = k·(x_j − x_c) + c·(V_j − V_c)
    m_c·V̇_c = Σ_j F_rod,j − F_res(V_c)

(m_c the car body with the trailing load, m_j the bogie frame with its wheelsets; F_res the whole train's running
resistance, on the body.)
"""
from __future__ import annotations

from numba import njit

from .compiled import power as _power, resistance as _resistance
from .drive_rhs import DRIVE_BLOCK, _drive_rhs, _relaxation_kind


@njit  # not inlined, as the rigid vehicle's right-hand side
def rhs_vehicle_rods(volt, stage_time, y, dy, drive, km, ct, cs, N_scale, m_c, res_a, res_b, res_c, v_min, which,
                     m_bogie, k_rod, c_rod, f_bogie):
    """dy/dt of the drives, the car body and the bogies (module docstring) into ``dy``; ``volt[stage_time, k]``
    drive k's stator voltage; ``drive`` … ``v_min`` as ``models.kernels._rhs_vehicle`` takes them (``m_c`` the car
    body's mass), ``which`` each drive's bogie, ``m_bogie`` each bogie's mass, ``k_rod``, ``c_rod`` the rods';
    ``f_bogie`` (n_bogie,) scratch for each bogie's tractive force."""
    n = len(drive)
    nb = m_bogie.shape[0]
    c = DRIVE_BLOCK * n
    x_c = y[c]
    V_c = y[c + 1]
    for j in range(nb):
        f_bogie[j] = 0.0
    for k in range(n):
        o = DRIVE_BLOCK * k
        b = c + 2 + 2 * which[k]
        csk = cs[k]
        ua = volt[stage_time, k, 0]
        ub = volt[stage_time, k, 1]
        T_l, T_r = _drive_rhs(ua, ub, y, dy, o, y[b], y[b + 1], drive[k], km[k], ct[k], csk, (), (), N_scale[k, 0],
                              N_scale[k, 1], -1, -1, True, _relaxation_kind(csk), True)
        dy[o + 14] = _power(ua, ub, y[o + 8], y[o + 9])
        f_bogie[which[k]] += T_l / csk.r_l + T_r / csk.r_r
    F_rods = 0.0
    for j in range(nb):
        b = c + 2 + 2 * j
        F_rod = k_rod * (y[b] - x_c) + c_rod * (y[b + 1] - V_c)
        dy[b] = y[b + 1]
        dy[b + 1] = (f_bogie[j] - F_rod) / m_bogie[j]
        F_rods += F_rod
    dy[c] = V_c
    dy[c + 1] = (F_rods - _resistance(V_c, res_a, res_b, res_c, v_min)) / m_c
