"""The reference model of several drives on one vehicle: the hand-built block matrices and a compiled RK4
(``models.kernels.vehicle_kernel``), the cross-check of ``models.vehicle`` (docs/vehicle.md).

Drive k has the 4 mechanical coordinates of Eq. (1) with its own hand-built I_k, K_k, C_k
(``models.drivetrain``); the vehicle adds one coordinate, its position x. The whole system's matrices
are block-diagonal in the drives plus the vehicle's mass m_v; the creep couples them:

    I_k·φ̈_k + C_k·φ̇_k + K_k·φ_k = (M_s,k, 0, −T_l,k, −T_r,k)
    m_v·ẍ = Σ_k (T_l,k/r_l,k + T_r,k/r_r,k) − F_res(ẋ)

(m_v and F_res the whole train's: the locomotive and its trailing load.) The load transfer is the same
quasi-static form as the Exudyn model's (``VehicleParameters.axle_load_changes``), evaluated every step by the
kernel from its four columns (``VehicleParameters.transfer_coefficients``: ΔQ per unit total force, per unit
force of the axle's bogie, per unit resistance of the locomotive and of the trailing load).

Linearized about a state of rolling, each wheel's creep torque T = r·μ(s)·N with s = (r·φ̇ − V)/V gives
damping terms ∂T/∂φ̇ = r²·N·μ'/V on the wheel, −r·N·μ'/V coupling to ẋ, and on the vehicle row their
transposes divided by r: :func:`block_matrices` writes them out.

With the bogies on traction rods (``locomotive.rod_stiffness``, ``models.vehicle_rods``) the state has each
bogie's x_j, V_j after the car body's x, V, each drive reads and pushes its bogie, and the kernel is
``vehicle_kernel(rods=True)`` (``models.kernels_rods``); :func:`block_matrices` is then the rod vehicle's
(``models.bogie_reference``).
"""
from __future__ import annotations

import time

import numpy as np

from .compiling import compile_notice
from .contact import contact_tables
from .drivetrain import matrices
from .initial import initial_state
from .kernels import DRIVE_BLOCK, VehicleControl, VehiclePlant, drive_plant, vehicle_kernel
from .results import SimulationResult, run_steps
from .timeseries import INDEX, TimeSeries, derived_columns
from .vehicle_rods import masses


def block_matrices(vehicle, include_creep=False, state=None):
    """Hand-built (M, K, D) of the whole vehicle on (φ_1 … φ_4 of axle 1, …, axle n, x): the drives'
    I, K, C on the diagonal blocks, m_v at (x, x). With ``include_creep`` the creep's damping at
    ``state`` = (wheel speeds (n, 2), V): for each wheel with T(φ̇, V) its creep torque, D[φ, φ] += ∂T/∂φ̇,
    D[φ, x] += ∂T/∂V, D[x, φ] −= (∂T/∂φ̇)/r, D[x, x] −= (∂T/∂V)/r, and the running
    resistance's slope F_res'(V) at D[x, x] (always, at ``state``'s V or the initial speed). (The exact slopes ∂T/∂φ̇ and ∂T/∂V of T(φ̇, V) = r·N·μ(s, w)
    are taken by central differences of the law, ``models.contact.regularized_mu``.) With rods: the matrices on
    (φ…, x of each bogie, x_c) of ``models.vehicle_rods.block_matrices``, ``state`` = (wheel speeds, bogie
    speeds[, body speed])."""
    if vehicle.rods:
        from .vehicle_rods import block_matrices as rod_matrices
        return rod_matrices(vehicle, include_creep, state)
    n = vehicle.n_axles
    size = 4 * n + 1
    M = np.zeros((size, size))
    K = np.zeros((size, size))
    D = np.zeros((size, size))
    for k, p in enumerate(vehicle.axles):
        I, Kk, Ck = matrices(p)
        sl = slice(4 * k, 4 * k + 4)
        M[sl, sl], K[sl, sl], D[sl, sl] = I, Kk, Ck
    M[-1, -1] = vehicle.mass
    if include_creep:
        from .contact import regularized_mu, running_resistance
        omegas, V = state
        for k, p in enumerate(vehicle.axles):
            ct = contact_tables(p)
            for j, side in enumerate(("l", "r")):
                r, N = p.wheel_radius(side), p.wheel_normal_force(side)
                law = p.adhesion_law(side)
                v_min = p.track.creep_speed_min

                def T(omega, V, r=r, N=N, law=law, v_min=v_min):
                    Vb = max(abs(V), v_min)
                    w = r * omega - V
                    return r * N * regularized_mu(law.kind, w / Vb, w, law.coefficients, ct.s_reg, Vb)
                w0 = omegas[k][j]
                e_w, e_v = 1e-6 * max(1.0, abs(w0)), 1e-6 * max(1.0, abs(V))
                a_w = (T(w0 + e_w, V) - T(w0 - e_w, V)) / (2 * e_w)   # ∂T/∂φ̇
                a_v = (T(w0, V + e_v) - T(w0, V - e_v)) / (2 * e_v)   # ∂T/∂V
                i = 4 * k + 2 + j
                D[i, i] += a_w          # the wheel row: −T(φ̇, V) on the right-hand side
                D[i, -1] += a_v
                D[-1, i] -= a_w / r     # the vehicle row: +T/r
                D[-1, -1] -= a_v / r
    V = state[1] if state is not None else vehicle.V0
    if any(vehicle.resistance):  # the whole train's running resistance's slope
        e = 1e-6 * max(1.0, abs(V))
        D[-1, -1] += (sum(vehicle.running_resistances(V + e)) - sum(vehicle.running_resistances(V - e))) / (2 * e)
    return M, K, D


def _plant_and_control(vehicle):
    """The vehicle kernel's :class:`~models.kernels.VehiclePlant` and :class:`~models.kernels.VehicleControl`
    at the run's start (every drive gets the controller arrays; only the FOC drives use them)."""
    from electric import N_FOC_OUT, N_FOC_STATE, N_TRACTION_OUT, N_TRACTION_STATE, foc_constants, traction_constants
    from .initial import controller_initial_state
    n = vehicle.n_axles
    axles = vehicle.axles
    drives = tuple(drive_plant(p) for p in axles)
    if vehicle.load_transfer:
        transfer, which = vehicle.transfer_coefficients()
    else:
        transfer, which = np.zeros((0, 4)), np.zeros(n, dtype=np.int64)
    res_a, res_b, res_c = vehicle.resistance
    c = DRIVE_BLOCK * n
    if vehicle.rods:  # each drive on its bogie's x, V after the body's
        m_v, m_bogie = masses(vehicle)
        bogie_of = vehicle._geometry()[2]
        v_index = np.array([c + 3 + 2 * int(b) for b in bogie_of], dtype=np.int64)
        k_rod, c_rod = float(vehicle.rod_stiffness), float(vehicle.rod_damping)
    else:
        m_v, m_bogie, v_index = float(vehicle.mass), np.zeros(0), np.full(n, c + 1, dtype=np.int64)
        k_rod = c_rod = 0.0
    plant = VehiclePlant(drive=tuple(d.drive for d in drives), km=tuple(d.km for d in drives),
                         ct=tuple(d.ct for d in drives), cs=tuple(d.cs for d in drives), m_v=float(m_v),
                         res_a=float(res_a), res_b=float(res_b), res_c=float(res_c),
                         res_trailing=np.array([vehicle.trailing_resistance_a, vehicle.trailing_resistance_b,
                                                vehicle.trailing_resistance_c], dtype=float),
                         v_min=float(axles[0].track.creep_speed_min),
                         N0=np.array([[d.cs.N_l, d.cs.N_r] for d in drives]), transfer=transfer,
                         which=np.asarray(vehicle._geometry()[2] if vehicle.rods else which, dtype=np.int64),
                         n_bogie=len(vehicle.bogies), N_scale=np.ones((n, 2)), v_index=v_index,
                         m_bogie=np.asarray(m_bogie, dtype=float), k_rod=k_rod, c_rod=c_rod)
    states = [controller_initial_state(p, initial_state(p)) if p.foc else
              (np.zeros(N_FOC_STATE), np.zeros(N_TRACTION_STATE), np.zeros(3)) for p in axles]
    ctl = VehicleControl(
        foc=np.array([p.foc for p in axles]),
        n_sub=np.array([max(1, int(round(p.supply.T_s / p.simulation.h))) for p in axles], dtype=np.int64),
        chi=np.array([p.drivetrain.chi for p in axles]),
        cps=tuple(foc_constants(p.supply, p.motor) for p in axles), fstates=np.array([st[0] for st in states]),
        fouts=np.zeros((n, N_FOC_OUT)), tps=tuple(traction_constants(p.control, p.supply.T_s) for p in axles),
        tstates=np.array([st[1] for st in states]), touts=np.zeros((n, N_TRACTION_OUT)),
        hold=np.array([st[2] for st in states]), use_pwm=np.array([bool(p.supply.pwm) for p in axles]),
        u_dc=np.array([float(p.supply.u_dc) for p in axles]), f_sw=np.array([float(p.supply.f_sw) for p in axles]))
    return plant, ctl


def _copy(nt):
    """A NamedTuple with its arrays copied (a throw-away run that only loads the kernel)."""
    return type(nt)(*(a.copy() if isinstance(a, np.ndarray) else a for a in nt))


def initial(vehicle):
    """The kernel's initial state: each drive's block, the vehicle's x, V (with rods then each bogie's, the same)."""
    n = vehicle.n_axles
    nb = len(vehicle.bogies) if vehicle.rods else 0
    y = np.zeros(DRIVE_BLOCK * n + 2 + 2 * nb)
    for k, p in enumerate(vehicle.axles):
        y0 = np.asarray(initial_state(p), dtype=float)
        y[DRIVE_BLOCK * k:DRIVE_BLOCK * k + 14] = y0[:14]
    y0 = np.asarray(initial_state(vehicle.axles[0]), dtype=float)
    for j in range(1 + nb):
        y[DRIVE_BLOCK * n + 2 * j], y[DRIVE_BLOCK * n + 2 * j + 1] = y0[14], y0[15]
    return y


def simulate(vehicle, progress=False):
    """Run the vehicle with the reference RK4: a ``SimulationResult`` with the same columns as
    ``models.vehicle.vehicle_timeseries``; ``SimulationDiverged`` with the rows before a state left the
    physical range. (``progress`` is accepted for the one signature; the kernel runs in one call.)"""
    base = vehicle.axles[0]
    sim = base.simulation
    n = vehicle.n_axles
    n_steps, stride = run_steps(base)
    plant, ctl = _plant_and_control(vehicle)
    y = initial(vehicle)
    m = y.shape[0]
    out = np.empty((n_steps // stride + 1, m + 5 * n))
    out[0, :m] = y
    out[0, m:m + 2 * n] = 1.0
    out[0, m + 2 * n:] = ctl.hold.ravel()  # the commands held before the first sample
    run = vehicle_kernel(rods=vehicle.rods)
    with compile_notice(run, lambda: "vehicle", "reference vehicle", enabled=progress):
        run(y.copy(), 0.0, sim.h, 0, 0, stride, out, 1, _copy(plant), _copy(ctl))  # compile or load first
    t0 = time.perf_counter()
    status, done, rows = run(y, 0.0, sim.h, 0, n_steps, stride, out, 1, plant, ctl)
    wall = time.perf_counter() - t0
    out = out[:rows + 1]
    energies = tuple(float(out[-1, DRIVE_BLOCK * k + 14]) for k in range(n))  # ∫p_el dt of each drive [J]
    result = SimulationResult(vehicle, _series(vehicle, out), "reference", done, wall, sum(energies),
                              E_el_drives=energies)
    trip = _overcurrent(vehicle, result.timeseries)
    if status or trip:
        result.keep_physical_rows(lambda k, row: float(out[row, DRIVE_BLOCK * k + 14]))
        if trip and (not status or trip[0] < done * sim.h):
            raise result.diverged(f"reference vehicle run stopped: {trip[1]}")
        raise result.diverged(f"reference vehicle run diverged: state {status - 1} not finite after {done} steps")
    return result


def _overcurrent(vehicle, ts):
    """(t, why) of the first row where a FOC drive's |i_s| passes the overcurrent trip
    (``models.results.OVERCURRENT_FACTOR``), or None. The kernel runs in one call, so the run is cut there."""
    from .results import overcurrent_message, overcurrent_row
    first = None
    for name, p in zip(vehicle.axle_names, vehicle.axles):
        d = ts.drive(name)
        row = overcurrent_row(d["i_s_alpha"], d["i_s_beta"], p.supply.i_max) if p.foc else None
        if row is not None and (first is None or d.t[row] < first[0]):
            i_s = float(np.hypot(d["i_s_alpha"][row], d["i_s_beta"][row]))
            first = (float(d.t[row]), f"{name}: {overcurrent_message(float(d.t[row]), i_s, p.supply.i_max)}")
    return first


def _series(vehicle, out):
    """The vehicle's time series from the kernel's rows ``out``: each drive's states (with the held wheel-load
    scales and, under FOC, the held commands) through ``derived_columns``."""
    n = vehicle.n_axles
    c = DRIVE_BLOCK * n  # the vehicle's (with rods the car body's) x; with rods each bogie's x, V after its V
    nb = len(vehicle.bogies) if vehicle.rods else 0
    m = c + 2 + 2 * nb
    bogie_of = vehicle._geometry()[2]
    stride = run_steps(vehicle)[1]
    t = np.arange(len(out)) * stride * vehicle.simulation.h
    drives = []
    for k, p in enumerate(vehicle.axles):
        o = DRIVE_BLOCK * k
        b = c + 2 + 2 * int(bogie_of[k]) if nb else c  # the body this drive pushes
        states = np.column_stack([out[:, o:o + 14], out[:, b], out[:, b + 1]])
        if p.foc:
            held = out[:, m + 2 * n + 3 * k:m + 2 * n + 3 * k + 3]
            ts = derived_columns(p, t, states, voltages=(held[:, 0], held[:, 1]), T_ref=held[:, 2])
        else:
            ts = derived_columns(p, t, states)
        scale = out[:, m + 2 * k:m + 2 * k + 2]
        if p.track.relaxation_length == 0:  # the law's torque at the held wheel loads
            ts.data[:, INDEX["T_creep_l"]] *= scale[:, 0]
            ts.data[:, INDEX["T_creep_r"]] *= scale[:, 1]
        ct = contact_tables(p)
        drives.append((vehicle.axle_names[k], ts, np.column_stack([ct.N_l * scale[:, 0], ct.N_r * scale[:, 1]])))
    if not nb:
        return TimeSeries.of_vehicle(drives)
    return TimeSeries.of_vehicle(drives, (out[:, c], out[:, c + 1]),
                                 [(out[:, c + 2 + 2 * j], out[:, c + 3 + 2 * j]) for j in range(nb)])
