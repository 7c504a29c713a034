"""Independent reference model: hand-built matrices of Eq. (1) and a compiled fixed-step RK4.

This is the cross-check for the Exudyn model, so it shares no mechanical assembly with it: the
matrices below are written out by hand from MODEL-NOTES ("Mechanical layout"). It shares the motor
equations (``electric.motor``) and the adhesion laws (``models.adhesion``), compiled with numba.

Degrees of freedom: φ1 rotor, φ2 pinion (gear angle = χ·φ2), φ3 left wheel, φ4 right wheel.
State ``y`` (16, ``models.timeseries.STATES``): φ1..φ4, φ̇1..φ̇4, i_s_alpha, i_s_beta, i_r_d, i_r_q,
the creep torques T_l, T_r (states with relaxation, else unused), the vehicle position x and speed V;
internally a 17th entry accumulates the electric energy ∫p_el dt of Eq. (7) with the same RK4 weights.

    I·φ̈ + C·φ̇ + K·φ = M_drive − M_creep                         (Eq. 1, MODEL-NOTES 1)
    M_drive = (M_s, 0, 0, 0),  M_s from Eq. (6)
    M_creep = (0, 0, T_l, T_r),  T_i = r_i·μ_i(s_i)·N_i or its lag  (Eqs. 2–4, models.contact)
    L·di/dt + R(φ̇1)·i = u(t)                                     (Eq. 5)
    m_v·dV/dt = T_l/r_l + T_r/r_r − F_res(V),  dx/dt = V          (models.contact; m_v = 0: V constant)

The hand-built linearization of all of it, for the stability cross-checks, is
``models.steady_state.SyncFrameModel.jacobian``. The matrices are in ``models.drivetrain``, the compiled
kernels in ``models.kernels``; this module prepares and runs them.
"""
from __future__ import annotations

import time

import numpy as np

from electric.motor import supply_voltage

from .drivetrain import matrices  # noqa: F401  (re-exported: models.energy, models.checks, the tests)
from .compiling import compile_notice
from .gear_mesh import GEAR_STATES
from .kernels import N_GEAR, N_OUT, N_STATES, FocControl, combination, drive_plant, kernel, rhs_at
from .parameters import DriveParameters
from .initial import controller_initial_state, initial_gear, initial_state as _initial_state
from .results import (CtrlC, Progress, SimulationDiverged, SimulationResult, overcurrent_message, overcurrent_row,
                      run_steps)
from .timeseries import STATES, derived_columns



def initial_state(params):
    """The 16 initial states as an array (``models.initial.initial_state``)."""
    return np.array(_initial_state(params), dtype=float)


def rhs(params, t, y):
    """The coupled right-hand side dy/dt of the 16 states at time ``t`` (a convenience wrapper; the rigid gear:
    a compliant mesh has two more states, which this form does not take)."""
    if params.drivetrain.mesh_stiffness is not None:
        raise ValueError("reference.rhs: drivetrain.mesh_stiffness is set, a compliant gear mesh with the gear "
                         "wheel's two states beyond the 16; this wrapper is of the rigid gear only (run it with "
                         "simulate)")
    y17 = np.zeros(N_STATES + 1)
    y17[:N_STATES] = y
    dy = np.zeros(N_STATES + 1)
    ua, ub = supply_voltage(float(t), params.motor.k)
    rhs_at(ua, ub, y17, dy, drive_plant(params))
    return dy[:N_STATES]


def foc_control(params) -> FocControl:
    """The controller of a FOC run (``models.kernels.FocControl``), its states at the run's start
    (``models.initial.controller_initial_state``)."""
    from electric import N_FOC_OUT, N_TRACTION_OUT, foc_constants, traction_constants
    s = params.supply
    n_sub = int(round(s.T_s / params.simulation.h))
    fstate, tstate, hold = controller_initial_state(params, initial_state(params))
    return FocControl(n_sub=n_sub, chi=float(params.drivetrain.chi), cp=foc_constants(s, params.motor),
                      fstate=fstate, fout=np.zeros(N_FOC_OUT), tp=traction_constants(params.control, s.T_s),
                      tstate=tstate, tout=np.zeros(N_TRACTION_OUT), hold=hold, use_pwm=bool(s.pwm),
                      u_dc=float(s.u_dc), f_sw=float(s.f_sw))


TRIPPED = -1  # the status of a run stopped by its overcurrent trip (``models.results.OVERCURRENT_FACTOR``)


def _advance(kernel, y, h, done, n, stride, out, row0, args):
    """``kernel`` over ``n`` steps from step ``done``, writing rows from ``row0`` of ``out``: (status, steps,
    rows). Under FOC a current beyond the trip (``overcurrent_row``) stops it at the first such row: the
    piece is run again from its start to that row, so that the state, the energy and the rows end there
    (status ``TRIPPED``)."""
    ctl = args[1]
    if ctl is None:
        return kernel(y, 0.0, h, done, n, stride, out, row0, *args)
    saved = [a.copy() for a in (y, ctl.fstate, ctl.fout, ctl.tstate, ctl.tout, ctl.hold)]
    status, did, wrote = kernel(y, 0.0, h, done, n, stride, out, row0, *args)
    trip = overcurrent_row(out[row0:row0 + wrote, 8], out[row0:row0 + wrote, 9], ctl.cp.i_max)
    if trip is None:
        return status, did, wrote
    for a, b in zip((y, ctl.fstate, ctl.fout, ctl.tstate, ctl.tout, ctl.hold), saved):
        a[:] = b
    _, did, wrote = kernel(y, 0.0, h, done, (trip + 1) * stride - done % stride, stride, out, row0, *args)
    return TRIPPED, did, wrote


#: Rows of the time series a streamed run keeps in memory for its summary (the run's tail).
STREAM_TAIL_ROWS = 1 << 20


def simulate(params, progress=True, stream_to=None):
    """Run ``params`` with the reference RK4; raises :class:`SimulationDiverged` with the partial result.

    ``stream_to``: a CSV path; the time series is then written there in chunks as it is computed (for runs
    too long to hold in memory) and the result keeps only the last ``STREAM_TAIL_ROWS`` rows, from which
    the summary is taken (``result.extra["timeseries_file"]`` names the file)."""
    if stream_to is not None:
        return _simulate_streamed(params, progress, stream_to)
    sim = params.simulation
    n_steps, stride = run_steps(params)
    n_rows = n_steps // stride
    kernel, args, width, first = _kernel(params)
    out = np.empty((n_rows + 1, width))
    y = _state_vector(params, first)
    out[0] = first
    chunk = max(stride, (int(0.25 / sim.h) // stride) * stride)  # progress every 0.25 s simulated
    with compile_notice(kernel, lambda: repr(combination(params)), "reference", enabled=progress):
        kernel(y.copy(), 0.0, sim.h, 0, 0, stride, out, 0, *args)  # load the compiled kernel first
    bar = Progress("reference", n_steps, enabled=progress)  # after the load: its time is not the run's
    t0 = time.perf_counter()
    done, rows, status = 0, 1, 0
    with CtrlC() as stop:
        while done < n_steps and not stop.hit:
            n = min(chunk, n_steps - done)
            status, did, wrote = _advance(kernel, y, sim.h, done, n, stride, out, rows, args)
            done += did
            rows += wrote
            bar.update(done)
            if status:
                break
    wall = time.perf_counter() - t0
    bar.close()
    t = np.arange(rows) * (stride * sim.h)
    result = SimulationResult(params, _series(params, t, out[:rows]), "reference", done, wall, float(y[N_STATES]))
    if status:
        _diverged(result, status, done, rows, t[-1], y, sim)
    if stop.hit:
        raise result.interrupted("reference")
    return result


def _kernel(params):
    """(kernel, its constant arguments, output width, the first output row) for ``params``: the kernel of its
    laws, features and supply (``models.kernels.kernel``), under FOC with the controller's states, with a
    compliant gear mesh the gear wheel's two states last."""
    plant = drive_plant(params)
    run = kernel(combination(params, plant.ct))
    y0 = initial_state(params)
    gear = np.array(initial_gear(params, y0)) if _has_mesh(params) else np.zeros(0)
    if not params.foc:
        return run, (plant, None), N_STATES + gear.size, np.concatenate([y0, gear])
    ctl = foc_control(params)
    # the held command before the first sample
    return run, (plant, ctl), N_OUT + gear.size, np.concatenate([y0, ctl.hold, gear])


def _has_mesh(params):
    return params.drivetrain.mesh_stiffness is not None


def _state_vector(params, first):
    """The kernel's state vector at the start from the first output row: the 16 states, the energy (0), with a
    compliant mesh the gear wheel's angle and speed (the row's last two entries)."""
    y = np.zeros(N_STATES + 1 + (N_GEAR if _has_mesh(params) else 0))
    y[:N_STATES] = first[:N_STATES]
    if _has_mesh(params):
        y[N_STATES + 1:] = first[-N_GEAR:]
    return y


def batch_key(params):
    """What variants must share to be advanced together by :func:`simulate_batch`: (combination, h, steps,
    stride); None for a run that goes alone (FOC, patches, a compliant gear mesh)."""
    if params.foc or _has_mesh(params):
        return None
    combo = combination(params)
    if combo.patches:
        return None
    n_steps, stride = run_steps(params)
    return combo, float(params.simulation.h), n_steps, stride


def load_batched(key, progress=False):
    """Compile or load the kernel of ``key`` (:func:`batch_key`) now (before worker processes fork); with
    ``progress`` a line on stderr says so when it compiles (``models.compiling``)."""
    run = kernel(key[0])
    with compile_notice(run, lambda: repr(key[0]), "reference", enabled=progress):
        run(np.zeros(N_STATES + 1), 0.0, key[1], 0, 0, key[3], np.empty((1, N_STATES)), 0,
            drive_plant(DriveParameters()), None)  # no steps: the types are those of every line-fed run
    return run


def _run_batch(run, params_list, key):
    """Each variant of ``params_list`` through the kernel ``run``, one call each: (final states, output rows,
    status, steps done, rows, wall time of all calls)."""
    _, h, n_steps, stride = key
    nv = len(params_list)
    n_rows = n_steps // stride
    Y = np.zeros((nv, N_STATES + 1))
    out = np.empty((nv, n_rows + 1, N_STATES))
    plants = [drive_plant(p) for p in params_list]
    for v, p in enumerate(params_list):
        Y[v, :N_STATES] = initial_state(p)
        out[v, 0] = Y[v, :N_STATES]
    status, done, rows = np.zeros(nv, np.int64), np.zeros(nv, np.int64), np.ones(nv, np.int64)
    t0 = time.perf_counter()
    for v in range(nv):
        status[v], done[v], wrote = run(Y[v], 0.0, h, 0, n_steps, stride, out[v], 1, plants[v], None)
        rows[v] += wrote
    return Y, out, status, done, rows, time.perf_counter() - t0


def simulate_batch(params_list):
    """Run variants that share one :func:`batch_key` together: the kernel loaded once, then called for each.
    Returns, per variant, its ``SimulationResult`` or the ``SimulationDiverged`` it would raise alone: the
    same numbers as :func:`simulate` of each (``wall_time`` is the batch's share per variant)."""
    key = batch_key(params_list[0])
    if key is None or any(batch_key(p) != key for p in params_list[1:]):
        raise ValueError("simulate_batch: the variants do not share one batch key")
    Y, out, status, done, rows, wall = _run_batch(kernel(key[0]), params_list, key)
    sim_h, stride = key[1], key[3]
    results = []
    for v, p in enumerate(params_list):
        n = int(rows[v])
        t = np.arange(n) * (stride * sim_h)
        result = SimulationResult(p, _series(p, t, out[v, :n]), "reference", int(done[v]), wall / len(params_list),
                                  float(Y[v, N_STATES]))
        if status[v]:
            try:
                _diverged(result, int(status[v]), int(done[v]), n, t[-1], Y[v], p.simulation)
            except SimulationDiverged as exc:
                results.append(exc)
                continue
        results.append(result)
    return results


def _series(params, t, rows):
    """The time series of kernel output rows (16 states, then under FOC the held voltage and T_ref, with a
    compliant gear mesh then the gear wheel's angle and speed)."""
    gear = (rows[:, -2], rows[:, -1]) if _has_mesh(params) else None
    if params.foc:
        return derived_columns(params, t, rows[:, :N_STATES], voltages=(rows[:, 16], rows[:, 17]), T_ref=rows[:, 18],
                               gear=gear)
    return derived_columns(params, t, rows[:, :N_STATES], gear=gear)


def _diverged(result, status, done, rows, t_last, y, sim):
    t_fail = done * sim.h
    result.status = "diverged"
    if status == TRIPPED:
        why = overcurrent_message(t_fail, float(np.hypot(y[8], y[9])), result.params.supply.i_max)
        result.message = f"reference run stopped: {why}; {rows} rows up to t = {t_last:.6g} s are kept"
        raise SimulationDiverged(result.message, result)
    name = (STATES + ("E_el",) + GEAR_STATES)[status - 1]
    result.message = (f"reference run diverged at t = {t_fail:.6g} s: {name} = {y[status - 1]!r} left the "
                      f"physical range; {rows} rows up to t = {t_last:.6g} s are kept")
    raise SimulationDiverged(result.message, result)


def _simulate_streamed(params, progress, path):
    """:func:`simulate` writing the rows to ``path`` in chunks (the same RK4 steps, the same rows)."""
    from pathlib import Path

    from .timeseries import COLUMNS, TimeSeries
    sim = params.simulation
    path = Path(path)
    n_steps, stride = run_steps(params)
    chunk_rows = 65536
    chunk = chunk_rows * stride
    kernel, args, width, first = _kernel(params)
    buf = np.empty((chunk_rows + 1, width))
    y = _state_vector(params, first)
    buf[0] = first
    with compile_notice(kernel, lambda: repr(combination(params)), "reference", enabled=progress):
        kernel(y.copy(), 0.0, sim.h, 0, 0, stride, buf, 0, *args)
    bar = Progress("reference", n_steps, enabled=progress)
    t0 = time.perf_counter()
    done, rows, status = 0, 0, 0
    tail = []
    pending = 1  # rows in buf not yet written (row 0: the initial state)
    dt_row = stride * sim.h
    with open(path, "w", encoding="utf-8", newline="") as fh, CtrlC() as stop:
        fh.write(",".join(COLUMNS) + "\n")
        while True:
            if pending:
                t = (rows + np.arange(pending)) * dt_row
                part = _series(params, t, buf[:pending]).data
                np.savetxt(fh, part, delimiter=",", fmt="%.17g")
                tail.append(part.copy())
                kept = sum(len(a) for a in tail)
                while tail and kept - len(tail[0]) >= STREAM_TAIL_ROWS:
                    kept -= len(tail.pop(0))
                rows += pending
                pending = 0
            if done >= n_steps or status or stop.hit:
                break
            n = min(chunk, n_steps - done)
            status, did, wrote = _advance(kernel, y, sim.h, done, n, stride, buf, 0, args)
            done += did
            pending = wrote
            bar.update(done)
    wall = time.perf_counter() - t0
    bar.close()
    data = np.concatenate(tail, axis=0)[-STREAM_TAIL_ROWS:]
    result = SimulationResult(params, TimeSeries(data), "reference", done, wall, float(y[N_STATES]))
    result.extra.update({"timeseries_file": str(path), "timeseries_rows": rows,
                         "summary_window_s": float(data[-1, 0] - data[0, 0])})
    if status:
        _diverged(result, status, done, rows, float(data[-1, 0]), y, sim)
    if stop.hit:
        raise result.interrupted("reference")
    return result
