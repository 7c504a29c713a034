"""The reference model's compiled RK4: one kernel factory for every kind of run.

A kernel advances the state of Eq. (1) (``models.reference``'s docstring), Eq. (5) and the contact
(``models.contact``) by classical fixed-step RK4, in place, and writes every ``stride``-th state to an output
array. :func:`kernel` makes one for a :class:`Combination`, the run's compile-time constants:

- the adhesion law kind under each wheel (only that law is compiled in), or with patches the law table;
- creep-force relaxation and the vehicle mass (the features' code is left out when off);
- the supply: the line (Eq. 5) or the inverter under field-oriented control (``electric.foc``);
- one drive (the 16 ``models.timeseries.STATES`` + ∫p_el dt) or several on one vehicle
  (:func:`vehicle_kernel`, ``models.vehicle_reference``: each drive's block of :data:`DRIVE_BLOCK`, then x, V;
  with the bogies on traction rods, ``vehicle_kernel(rods=True)``, then each bogie's x, V: ``models.kernels_rods``).

The stage loop and the step are written once, in :func:`_make_kernel`; the right-hand side of one drive
once, in ``models.drive_rhs._drive_rhs``, Eq. (1) in the named constants of ``models.drivetrain.DrivetrainConstants``
(the structural zeros of K and C never appear). A batch of variants is this kernel called once per variant
(``models.reference.simulate_batch``). Every kernel is cached on disk under the package's source stamp
(``models.numba_cache``); the functions it calls are compiled into it.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from electric.motor import MotorConstants

from . import numba_cache
from .compiled import (foc as _foc, law_at as _law_at, power as _power, pwm as _pwm, resistance as _resistance,
                       supply as _supply, traction as _traction, wheel_creep_torque as _wheel_creep_torque)
from .drive_rhs import (DRIVE_BLOCK, N_GEAR, N_Y, _drive_rhs, _mesh_rhs, _relaxation_kind,  # noqa: F401  (API)
                        relaxation_kind)
from .kernels_rods import rhs_vehicle_rods
from electric.jitable import torque_capability

from .contact import ContactScalars, ContactTables, contact_scalars, contact_tables, law_coefficients
from .drivetrain import DrivetrainConstants, drivetrain_constants
from .results import ANGLE_LIMIT, CURRENT_LIMIT, OMEGA_LIMIT, SPEED_LIMIT, TORQUE_LIMIT
from .timeseries import STATES

_capability = njit(torque_capability)  # compiled into the kernels that call it, like models.compiled's
N_STATES = len(STATES)  # 16; y[N_STATES] is the energy accumulator

#: Columns of a one-drive FOC kernel's output beyond the 16 states: the applied (commanded) stator voltage
#: and the torque reference after anti-slip and the current limit.
N_OUT = N_STATES + 3

#: With a compliant gear mesh (``Combination.mesh``) the one-drive state has the gear wheel's angle and speed
#: (``models.gear_mesh.GEAR_STATES``) at y[N_Y], y[N_Y + 1], after the energy; its output rows have them last
#: (``N_GEAR``, ``N_Y``: ``models.drive_rhs``).



# -- what a kernel takes ---------------------------------------------------------------------------------
class Combination(NamedTuple):
    """A one-drive run's compile-time constants: the law kind under each wheel (−1 with patches: the
    table decides), whether it has patches, its relaxation (:func:`relaxation_kind`), and whether it has a
    vehicle mass, FOC and a compliant gear mesh (``models.gear_mesh``; off: the rigid gear's code alone)."""

    kind_l: int
    kind_r: int
    patches: bool
    relaxation: int
    vehicle_mass: bool
    foc: bool
    mesh: bool = False


class DrivePlant(NamedTuple):
    """One drive's constants as its right-hand side takes them."""

    drive: DrivetrainConstants   # Eq. (1)
    km: MotorConstants           # Eq. (5)
    ct: ContactTables            # the law table (patches)
    cs: ContactScalars           # radii, loads, relaxation, vehicle
    cl: tuple                    # the left wheel's law coefficients (its own law; with patches unused)
    cr: tuple


class FocControl(NamedTuple):
    """A one-drive FOC run's controller (``models.reference.foc_control``): its constants, its states and
    outputs (arrays, updated in place), and the held command ``hold`` = (u_alpha, u_beta, T_ref)."""

    n_sub: int           # steps per sample period T_s
    chi: float           # gear ratio: the wheel speed the traction control sees is χ·ω_motor
    cp: tuple            # electric.FocConstants
    fstate: np.ndarray
    fout: np.ndarray
    tp: tuple            # electric.TractionConstants
    tstate: np.ndarray
    tout: np.ndarray
    hold: np.ndarray
    use_pwm: bool
    u_dc: float
    f_sw: float


class VehiclePlant(NamedTuple):
    """Several drives on one vehicle (``models.vehicle_reference``): per drive, front first, a
    :class:`DrivePlant`'s fields without the laws' coefficients (each drive's laws come from its table). Tuples
    of each field, not of plants: indexing a tuple by the drive copies the element (of a plant, its arrays
    reference-counted)."""

    drive: tuple           # DrivetrainConstants per drive
    km: tuple              # MotorConstants per drive
    ct: tuple              # ContactTables per drive
    cs: tuple              # ContactScalars per drive
    m_v: float             # vehicle mass [kg]
    res_a: float           # running resistance (``models.contact.running_resistance``)
    res_b: float
    res_c: float
    res_trailing: np.ndarray  # (3,) the trailing load's Davis a, b, c (part of res_a..c), for the load transfer
    v_min: float
    N0: np.ndarray         # (n, 2) static wheel loads [N]
    transfer: np.ndarray   # (n, 4) per axle ΔQ per unit total force, force of its bogie, resistance of the
    #                        locomotive and of the trailing load (VehicleParameters.transfer_coefficients); (0, 4): none
    which: np.ndarray      # (n,) the axle's bogie
    n_bogie: int
    N_scale: np.ndarray    # (n, 2) the wheel loads over the static ones, updated in place every step
    v_index: np.ndarray    # (n,) the state index of the speed of the body drive k pushes (its position one before):
    #                        the vehicle's V, or with rods its bogie's
    m_bogie: np.ndarray    # (n_bogie,) with rods each bogie's mass [kg] (m_v is then the car body's); else unused
    k_rod: float           # with rods the traction rod's stiffness [N/m] and damping [N s/m]; else unused
    c_rod: float


class VehicleControl(NamedTuple):
    """The controllers of a vehicle's drives: the fields of :class:`FocControl`, one row or entry per
    drive; ``foc[k]`` False: drive k is line-fed and its entries are unused."""

    foc: np.ndarray
    n_sub: np.ndarray
    chi: np.ndarray
    cps: tuple
    fstates: np.ndarray
    fouts: np.ndarray
    tps: tuple
    tstates: np.ndarray
    touts: np.ndarray
    hold: np.ndarray
    use_pwm: np.ndarray
    u_dc: np.ndarray
    f_sw: np.ndarray


def drive_plant(params) -> DrivePlant:
    """The :class:`DrivePlant` of ``params``."""
    ct = contact_tables(params)
    patch = ct.seg_start.shape[0] > 0
    return DrivePlant(drivetrain_constants(params), params.motor.k, ct, contact_scalars(ct),
                      law_coefficients(ct, 0 if patch else ct.law_l), law_coefficients(ct, 0 if patch else ct.law_r))


def combination(params, ct=None) -> Combination:
    """The kernel :class:`Combination` of ``params`` (``ct`` its ``contact_tables`` if at hand)."""
    ct = ct if ct is not None else contact_tables(params)
    patch = ct.seg_start.shape[0] > 0
    return Combination(-1 if patch else int(ct.kinds[ct.law_l]), -1 if patch else int(ct.kinds[ct.law_r]), patch,
                       relaxation_kind(ct), ct.vehicle_mass > 0.0, bool(params.foc),
                       params.drivetrain.mesh_stiffness is not None)




# -- the right-hand side -------------------------------------------------------------------------------
@njit(inline="always")
def _rhs(u_alpha, u_beta, y, dy, d, km, ct, cs, cl, cr, KL, KR, PATCH, RELAX, VEH, MESH=False):
    """dy/dt of one drive's 16 states plus the energy accumulator (``y[16]``) into ``dy``; ``VEH``: the
    vehicle's mass moves V (m_v·dV/dt = T_l/r_l + T_r/r_r − F_res(V)), else V is constant; ``MESH``: the
    compliant gear mesh and the gear wheel's states y[17], y[18] (:func:`_mesh_rhs`)."""
    V = y[15]
    T_l, T_r = _drive_rhs(u_alpha, u_beta, y, dy, 0, y[14], V, d, km, ct, cs, cl, cr, 1.0, 1.0, KL, KR, PATCH, RELAX,
                          False)
    if MESH:
        _mesh_rhs(y, dy, d)
    dy[14] = V
    if VEH:
        dy[15] = (T_l / cs.r_l + T_r / cs.r_r - _resistance(V, cs.res_a, cs.res_b, cs.res_c, cs.v_min)) / cs.vehicle_mass
    else:
        dy[15] = 0.0
    dy[16] = _power(u_alpha, u_beta, y[8], y[9])


@njit  # not inlined: one call per stage costs nothing beside the drives' work
def _rhs_vehicle(volt, stage_time, y, dy, drive, km, ct, cs, N_scale, m_v, res_a, res_b, res_c, v_min):
    """dy/dt of the drives on one vehicle: drive k's block ``y[15k:15k+15]`` (:data:`DRIVE_BLOCK`, its energy
    last), then the vehicle's x, V; ``volt[stage_time, k]`` drive k's stator voltage; ``drive`` … ``v_min`` a
    :class:`VehiclePlant`'s fields (the tuples passed apart: indexing a tuple inside a tuple by the drive cost
    1.5x the run time, measured). The laws come from each drive's table, relaxation per drive;
    m_v·dV/dt = Σ_k (T_l/r_l + T_r/r_r) − F_res(V)."""
    n = len(drive)
    x = y[DRIVE_BLOCK * n]
    V = y[DRIVE_BLOCK * n + 1]
    F = 0.0
    for k in range(n):
        o = DRIVE_BLOCK * k
        csk = cs[k]
        ua = volt[stage_time, k, 0]
        ub = volt[stage_time, k, 1]
        T_l, T_r = _drive_rhs(ua, ub, y, dy, o, x, V, drive[k], km[k], ct[k], csk, (), (), N_scale[k, 0],
                              N_scale[k, 1], -1, -1, True, _relaxation_kind(csk), True)
        dy[o + 14] = _power(ua, ub, y[o + 8], y[o + 9])
        F += T_l / csk.r_l + T_r / csk.r_r
    dy[DRIVE_BLOCK * n] = V
    dy[DRIVE_BLOCK * n + 1] = (F - _resistance(V, res_a, res_b, res_c, v_min)) / m_v


@njit
def rhs_at(u_alpha, u_beta, y, dy, plant):
    """:func:`_rhs` with the laws from the table and the features read from ``plant`` at run time (one
    compiled function for every parameter set: ``models.reference.rhs``, the scipy peers)."""
    cs = plant.cs
    _rhs(u_alpha, u_beta, y, dy, plant.drive, plant.km, plant.ct, cs, plant.cl, plant.cr, -1, -1, True,
         _relaxation_kind(cs), cs.vehicle_mass > 0.0, False)


# -- the checks, the controllers and the output rows ---------------------------------------------------
@njit(inline="always")
def _bound(i):
    """The physical bound of one-drive state ``i`` (``models.results``); the position x has none."""
    if i < 4:
        return ANGLE_LIMIT
    if i < 8:
        return OMEGA_LIMIT
    if i < 12:
        return CURRENT_LIMIT
    if i < 14:
        return TORQUE_LIMIT
    return SPEED_LIMIT if i == 15 else math.inf


@njit
def _check(y):
    """0 if the one-drive state ``y`` is finite and within the physical bounds, else 1 + the index of the
    first bad state."""
    for i in range(16):
        if not math.isfinite(y[i]) or abs(y[i]) > _bound(i):
            return i + 1
    return 0


@njit
def _check_finite(y):
    """0 if ``y`` is finite, else 1 + the index of the first entry that is not."""
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return i + 1
    return 0


@njit
def vehicle_forces(y, ct, cs, N_scale, v_index, out):
    """Each drive's tractive force Σ T_i/r_i [N] at the vehicle state ``y`` into ``out`` (``ct``, ``cs``,
    ``N_scale``, ``v_index``: the :class:`VehiclePlant`'s; drive k at the position y[v_index[k] − 1] and speed
    y[v_index[k]] of the body it pushes)."""
    n = out.shape[0]
    for k in range(n):
        x = y[v_index[k] - 1]
        V = y[v_index[k]]
        o = DRIVE_BLOCK * k
        csk = cs[k]
        if csk.relaxation_length > 0.0:
            out[k] = y[o + 12] / csk.r_l + y[o + 13] / csk.r_r
        else:
            ctk = ct[k]
            law_l = _law_at(x, ctk.law_l, ctk.seg_start, ctk.seg_end, ctk.seg_law_l)
            law_r = _law_at(x, ctk.law_r, ctk.seg_start, ctk.seg_end, ctk.seg_law_r)
            out[k] = (N_scale[k, 0] * _wheel_creep_torque(law_l, csk.r_l, csk.N_l, y[o + 6], V, ctk) / csk.r_l
                      + N_scale[k, 1] * _wheel_creep_torque(law_r, csk.r_r, csk.N_r, y[o + 7], V, ctk) / csk.r_r)


@njit
def _transfer_loads(y, ct, cs, N_scale, v_index, N0, transfer, which, forces, fb, res_a, res_b, res_c, res_trailing,
                    v_min):
    """The wheel loads (``N_scale``, over the static ``N0``) from the tractive forces and the running resistances
    (at the car body's speed y[DRIVE_BLOCK·n + 1]) at the step's start, at the loads of the step before, held over
    the step (as the Exudyn model's transfer function)."""
    n = forces.shape[0]
    vehicle_forces(y, ct, cs, N_scale, v_index, forces)
    V = y[DRIVE_BLOCK * n + 1]
    R_trailing = _resistance(V, res_trailing[0], res_trailing[1], res_trailing[2], v_min)
    R_locomotive = _resistance(V, res_a, res_b, res_c, v_min) - R_trailing
    F = 0.0
    for b in range(fb.shape[0]):
        fb[b] = 0.0
    for k in range(n):
        F += forces[k]
        fb[which[k]] += forces[k]
    for k in range(n):
        dQ = (transfer[k, 0] * F + transfer[k, 1] * fb[which[k]] + transfer[k, 2] * R_locomotive
              + transfer[k, 3] * R_trailing)
        N_scale[k, 0] = (N0[k, 0] + 0.5 * dQ) / N0[k, 0]
        N_scale[k, 1] = (N0[k, 1] + 0.5 * dQ) / N0[k, 1]


@njit
def _vehicle_control(step, t, h, y, km, v_index, foc, n_sub, chi, cps, fstates, fouts, tps, tstates, touts, hold,
                     use_pwm, u_dc, f_sw, volt):
    """Each FOC drive's sample at the step's start (its traction control seeing the speed y[v_index[k]] of the
    body it pushes), then each drive's stator voltage at the three stage times into ``volt`` (3, n, 2): the line
    (Eq. 5), or the held command (with PWM the inverter's switched voltage). The arguments after ``v_index`` are a
    :class:`VehicleControl`'s fields."""
    n = foc.shape[0]
    for k in range(n):
        if foc[k] and step % n_sub[k] == 0:
            o = DRIVE_BLOCK * k
            T_pos, T_neg = _capability(cps[k], y[o + 4])
            _traction(tstates[k], tps[k], chi[k] * y[o + 4], y[v_index[k]], touts[k], y[o + 4], T_pos, T_neg)
            _foc(fstates[k], cps[k], y[o + 8], y[o + 9], y[o + 4], touts[k, 0], fouts[k])
            hold[k, 0] = fouts[k, 0]
            hold[k, 1] = fouts[k, 1]
            hold[k, 2] = fouts[k, 2]
    for j in range(3):
        tj = t if j == 0 else (t + 0.5 * h if j == 1 else t + h)  # the stage times
        for k in range(n):
            if foc[k]:
                if use_pwm[k]:
                    ua, ub = _pwm(tj, hold[k, 0], hold[k, 1], u_dc[k], f_sw[k])
                else:
                    ua = hold[k, 0]
                    ub = hold[k, 1]
            else:
                ua, ub = _supply(tj, km[k])
            volt[j, k, 0] = ua
            volt[j, k, 1] = ub


@njit
def _vehicle_row(out, row, y, plant, ctl):
    """Output row ``row`` of the vehicle kernel: the state, each drive's wheel-load scales, each drive's held
    command."""
    m = y.shape[0]
    n = plant.N_scale.shape[0]
    for i in range(m):
        out[row, i] = y[i]
    for k in range(n):
        out[row, m + 2 * k] = plant.N_scale[k, 0]
        out[row, m + 2 * k + 1] = plant.N_scale[k, 1]
        out[row, m + 2 * n + 3 * k] = ctl.hold[k, 0]
        out[row, m + 2 * n + 3 * k + 1] = ctl.hold[k, 1]
        out[row, m + 2 * n + 3 * k + 2] = ctl.hold[k, 2]


# -- the kernel factory ----------------------------------------------------------------------------------
def _make_kernel(KL, KR, PATCH, RELAX, VEH, FOC, VEHICLE, stamp, MESH=False, RODS=False):
    """The RK4 kernel (:func:`kernel`) of these compile-time constants: :class:`Combination`'s fields (``MESH``
    its ``mesh``), and ``VEHICLE``, several drives on one vehicle, whose laws, features and supplies are read per drive at run
    time; ``RODS``: that vehicle's bogie frames on traction rods, each its own x, V after the car body's
    (``models.kernels_rods``). ``stamp``, the package's source stamp, is in the kernel's closure: numba keys its cache index by the
    closure's contents, so an edit to any source file compiles the kernel anew (``models.numba_cache``)."""

    @njit(cache=True)
    def rk4(y, t0, h, step0, n_steps, stride, out, row0, plant, ctl):
        stamp  # a closure cell: part of numba's cache key
        if VEHICLE:
            n_drives = len(plant.drive)
            if y.shape[0] != DRIVE_BLOCK * n_drives + 2 + (2 * plant.n_bogie if RODS else 0):
                raise ValueError("the vehicle kernel's state has DRIVE_BLOCK entries per drive, then x, V (with rods "
                                 "then x, V of each bogie)")
            f_bogie = np.empty(plant.n_bogie)
            volt = np.empty((3, n_drives, 2))
            forces = np.empty(n_drives)
            fb = np.empty(plant.n_bogie)
        else:
            if y.shape[0] != N_Y + (N_GEAR if MESH else 0):
                raise ValueError("the kernel's state vector has N_STATES + 1 = 17 entries (19 with the gear mesh)")
            drive, km, ct, cs, cl, cr = plant
            if FOC:  # the controller's fields bound once: read from the tuple in the step loop, and a helper
                # taking the tuple, they cost 8 % of the run (0.0278 s against 0.0257 s, measured)
                n_sub, chi, cp, tp = ctl.n_sub, ctl.chi, ctl.cp, ctl.tp
                fstate, fout, tstate, tout, hold = ctl.fstate, ctl.fout, ctl.tstate, ctl.tout, ctl.hold
                use_pwm, u_dc, f_sw = ctl.use_pwm, ctl.u_dc, ctl.f_sw
        n = y.shape[0]
        dk = np.empty(n)
        acc = np.empty(n)
        tmp = np.empty(n)
        row = row0
        half = 0.5 * h
        ua0 = ub0 = ua1 = ub1 = ua2 = ub2 = 0.0
        for s in range(n_steps):
            step = step0 + s
            t = t0 + step * h
            # the stator voltage at the three distinct stage times, computed once each
            if VEHICLE:
                if plant.transfer.shape[0] > 0:
                    _transfer_loads(y, plant.ct, plant.cs, plant.N_scale, plant.v_index, plant.N0, plant.transfer,
                                    plant.which, forces, fb, plant.res_a, plant.res_b, plant.res_c, plant.res_trailing,
                                    plant.v_min)
                _vehicle_control(step, t, h, y, plant.km, plant.v_index, ctl.foc, ctl.n_sub, ctl.chi, ctl.cps,
                                 ctl.fstates, ctl.fouts, ctl.tps, ctl.tstates, ctl.touts, ctl.hold, ctl.use_pwm,
                                 ctl.u_dc, ctl.f_sw, volt)
            elif FOC:
                if step % n_sub == 0:
                    # the controller samples the step's start: traction control (wheel speed χ·ω_motor, V), then
                    # the current loop, whose voltage is held until the next sample (the one-sample computation
                    # delay); written here, not in a helper: a call taking the arrays increfs each (measured)
                    T_pos, T_neg = _capability(cp, y[4])  # the machine's envelope (infinite without FW)
                    _traction(tstate, tp, chi * y[4], y[15], tout, y[4], T_pos, T_neg)
                    _foc(fstate, cp, y[8], y[9], y[4], tout[0], fout)
                    hold[0] = fout[0]
                    hold[1] = fout[1]
                    hold[2] = fout[2]
                if use_pwm:  # the inverter's switched voltage, else the averaged inverter's
                    ua0, ub0 = _pwm(t, hold[0], hold[1], u_dc, f_sw)
                    ua1, ub1 = _pwm(t + half, hold[0], hold[1], u_dc, f_sw)
                    ua2, ub2 = _pwm(t + h, hold[0], hold[1], u_dc, f_sw)
                else:
                    ua0 = ua1 = ua2 = hold[0]
                    ub0 = ub1 = ub2 = hold[1]
            else:
                ua0, ub0 = _supply(t, km)
                ua1, ub1 = _supply(t + half, km)
                ua2, ub2 = _supply(t + h, km)
            # the four stages in a loop around one right-hand side: numba copies an inlined function once per
            # call site (four written-out calls compiled 2.6-3.9x longer, measured). acc sums k1 + 2·k2 + 2·k3 +
            # k4 in the order of that expression
            for i in range(n):
                tmp[i] = y[i]
            for stage in range(4):
                if VEHICLE:
                    if RODS:
                        rhs_vehicle_rods(volt, 0 if stage == 0 else (2 if stage == 3 else 1), tmp, dk, plant.drive,
                                         plant.km, plant.ct, plant.cs, plant.N_scale, plant.m_v, plant.res_a,
                                         plant.res_b, plant.res_c, plant.v_min, plant.which, plant.m_bogie,
                                         plant.k_rod, plant.c_rod, f_bogie)
                    else:
                        _rhs_vehicle(volt, 0 if stage == 0 else (2 if stage == 3 else 1), tmp, dk, plant.drive,
                                     plant.km, plant.ct, plant.cs, plant.N_scale, plant.m_v, plant.res_a, plant.res_b,
                                     plant.res_c, plant.v_min)
                else:
                    if stage == 0:
                        ua, ub = ua0, ub0
                    elif stage == 3:
                        ua, ub = ua2, ub2
                    else:
                        ua, ub = ua1, ub1
                    _rhs(ua, ub, tmp, dk, drive, km, ct, cs, cl, cr, KL, KR, PATCH, RELAX, VEH, MESH)
                if stage == 0:
                    for i in range(n):
                        acc[i] = dk[i]
                        tmp[i] = y[i] + half * dk[i]
                elif stage == 1:
                    for i in range(n):
                        acc[i] += 2.0 * dk[i]
                        tmp[i] = y[i] + half * dk[i]
                elif stage == 2:
                    for i in range(n):
                        acc[i] += 2.0 * dk[i]
                        tmp[i] = y[i] + h * dk[i]
                else:
                    for i in range(n):
                        acc[i] += dk[i]
            for i in range(n):
                y[i] += h / 6.0 * acc[i]
            status = _check_finite(y) if VEHICLE else _check(y)
            if MESH and status == 0:  # the gear wheel's angle and speed: 1 + their index past the energy
                for i in range(N_GEAR):
                    if not math.isfinite(y[N_Y + i]) or abs(y[N_Y + i]) > (ANGLE_LIMIT if i == 0 else OMEGA_LIMIT):
                        status = N_Y + i + 1
                        break
            if status != 0:
                return status, s + 1, row - row0
            if (step + 1) % stride == 0:
                if VEHICLE:
                    _vehicle_row(out, row, y, plant, ctl)
                else:
                    for i in range(16):
                        out[row, i] = y[i]
                    if FOC:
                        out[row, 16] = hold[0]
                        out[row, 17] = hold[1]
                        out[row, 18] = hold[2]
                    if MESH:
                        out[row, out.shape[1] - 2] = y[N_Y]
                        out[row, out.shape[1] - 1] = y[N_Y + 1]
                row += 1
        return 0, n_steps, row - row0
    return rk4


_KERNELS = {}


def kernel(combo: Combination):
    """The one-drive RK4 kernel for ``combo`` (:func:`combination`), made once per process (:func:`_make_kernel`):

        status, steps_done, rows_written = rk4(y, t0, h, step0, n_steps, stride, out, row0, plant, ctl)

    advances ``y`` in place by ``n_steps`` steps of size ``h``, the step numbers from ``step0`` (t = t0 + step·h,
    no accumulated round-off); after every ``stride``-th step writes a row to ``out[row]`` from ``row0``: the 16
    states, under FOC then the held command, with the gear mesh then φ_g, φ̇_g. ``plant`` is the :class:`DrivePlant`, ``ctl`` the
    :class:`FocControl` or None. status 0 is success, else 1 + the index of the state that left the physical
    range. Nothing is allocated per step."""
    stamp = numba_cache.source_stamp()  # a law registered since makes another kernel
    made = _KERNELS.get((combo, stamp))
    if made is None:
        made = _KERNELS[combo, stamp] = _make_kernel(*combo[:6], False, stamp, combo.mesh)
    return made


def vehicle_kernel(rods=False):
    """The RK4 kernel of several drives on one vehicle: :func:`kernel`'s signature with a :class:`VehiclePlant`
    and a :class:`VehicleControl`; its output rows are :func:`_vehicle_row`'s, its status 1 + the index of the
    first state that is not finite. ``rods``: the bogie frames on traction rods (``models.kernels_rods``), a
    kernel of its own; without, the rigid vehicle's code alone."""
    stamp = numba_cache.source_stamp()
    key = ("vehicle", stamp) if not rods else ("vehicle-rods", stamp)
    made = _KERNELS.get(key)
    if made is None:
        made = _KERNELS[key] = _make_kernel(-1, -1, True, 0, True, False, True, stamp, RODS=bool(rods))
    return made
