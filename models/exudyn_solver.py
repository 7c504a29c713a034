"""The two Exudyn solvers of the drive: ``exudyn-rk4`` (RK44 on the reduced gear form) and
``exudyn-implicit`` (trapezoidal rule on the true gear constraint). Each builds a system with
``models.exudyn_drive.add_drive``, assembles it and solves it in pieces, with the same result type as the
reference model. The piecewise solve with its divergence check (:func:`solve_in_pieces`) is the vehicle's
too (``models.vehicle.simulate_vehicle``). Exudyn's console output during these runs (its warnings, such as
the per-step allocations of docs/exudyn.md, and its failure messages) goes to the result's ``solver_log``, which
``models.output.write_run`` writes as ``exudyn.log`` next to the results (:func:`exudyn_console`)."""
from __future__ import annotations

import os
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

import exudyn as exu

from .exudyn_drive import (add_drive, add_vehicle_mass, sensor_data, sensor_states, settings_for,
                           timeseries_from_sensors)
from .exudyn_drive.motor import MotorStateDiverged
from .results import CtrlC, Progress, SimulationResult, first_bad_row, overcurrent_message, overcurrent_row, run_steps

# ----------------------------------------------------------------------------------------------
# Solvers
# ----------------------------------------------------------------------------------------------
SOLVER_FORMS = {"exudyn-rk4": ("reduced", exu.DynamicSolverType.RK44),
                "exudyn-implicit": ("constraint", exu.DynamicSolverType.TrapezoidalIndex2)}


CHUNK_SECONDS = 0.5  # simulated time per SolveDynamic call: progress and divergence checks in between


def solver_settings(items, solver, write_period):
    """The simulation settings every drive run uses: fixed steps, no files, sensors every ``write_period``
    [s], Newton tolerances for the implicit solver; ``items`` one drive, a list or a vehicle
    (``settings_for``)."""
    ss = settings_for(items)
    ti = ss.timeIntegration
    ti.automaticStepSize = False
    ti.verboseMode = 0
    ti.explicit.computeEndOfStepAccelerations = False
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = write_period
    ss.show.computationTime = False
    if solver == "exudyn-implicit":
        ti.newton.relativeTolerance = 1e-10
        ti.newton.absoluteTolerance = 1e-10
    return ss


def solve_piece(mbs, ss, solver_type, step0, n, h):
    """Solve steps ``step0 … step0 + n`` of size ``h``, carrying the state over (``updateInitialValues``);
    None, or why the solver stopped, in the package's words (Exudyn's own are in the run's ``exudyn.log``)."""
    ti = ss.timeIntegration
    ti.startTime = step0 * h
    ti.endTime = (step0 + n) * h
    ti.numberOfSteps = n
    ti.initialStepSize = h
    try:
        if not mbs.SolveDynamic(ss, solverType=solver_type, updateInitialValues=True):
            return "the solver reported failure (Newton did not converge)"
    except exu.ExudynError as exc:
        cause = exc.__cause__
        if isinstance(cause, MotorStateDiverged):
            return f"{cause.name} = {cause.value!r} left the physical range at t = {cause.t:.6g} s"
        first = (str(cause) if cause is not None else str(exc)).strip().splitlines()
        why = first[0] if first else type(exc).__name__
        implicit = solver_type != exu.DynamicSolverType.RK44
        if isinstance(exc, exu.SolverError) and cause is None:
            why = "Newton did not converge" if implicit else "the step could not be completed"
        return (f"Exudyn's {'implicit' if implicit else 'RK44'} solver stopped near t = {mbs.systemData.GetTime():.6g} "
                f"s: {why} (Exudyn's own messages: the run's solver_log, exudyn.log beside the results)")
    return None


@contextmanager
def exudyn_console(log):
    """During the block, Exudyn's console output (``exudyn.Print``: the solver's warnings and failure messages,
    errors in user functions) goes to a temporary file instead of the terminal; at the end its text is
    appended to the list ``log``. Exudyn's own switches (``exudyn.config.printToConsole``,
    ``exudyn.SetWriteToFile``, ``exudyn.config.outputDirectory``) are restored after."""
    fd, path = tempfile.mkstemp(prefix="exudyn-", suffix=".log")
    os.close(fd)
    cfg = exu.config
    console, out_dir = cfg.printToConsole, cfg.outputDirectory
    cfg.outputDirectory = ""  # Exudyn refuses an absolute log path under an output directory
    cfg.printToConsole = False
    exu.SetWriteToFile(path, True, flagAppend=False, flagFlushAlways=True)
    try:
        yield log
    finally:
        exu.SetWriteToFile("", False)
        cfg.printToConsole, cfg.outputDirectory = console, out_dir
        with open(path, encoding="utf-8", errors="replace") as f:
            log.append(f.read())
        os.unlink(path)


@dataclass
class PiecewiseRun:
    """What :func:`solve_in_pieces` gives: each drive's sensor data over the whole run (``sensor_data``
    format, front first), why the run stopped early (None if it did not) and the wall time of the solve [s]."""

    data: list
    failure: str | None
    wall_time: float
    console: str = ""  # Exudyn's console output during the solve (exudyn_console)
    interrupted: bool = False  # Ctrl-C: stopped after the last piece (``models.results.CtrlC``)


def solve_in_pieces(mbs, drives, solver, n_steps, stride, h, progress=None, named=False) -> PiecewiseRun:
    """Solve the assembled ``mbs`` for ``n_steps`` of ``h`` in pieces of ``CHUNK_SECONDS`` (the state
    carried over by ``updateInitialValues``; RK4 is a one-step method, so the result is the same), with
    sensors every ``stride`` steps. Between the pieces: ``progress.update`` and the divergence check of
    every drive in ``drives`` (the explicit solver does not stop on NaN). ``named``: a failure names its
    drive (``axle2: ...``). Exudyn's console output goes to ``PiecewiseRun.console`` (:func:`exudyn_console`)."""
    ss = solver_settings(drives, solver, stride * h)
    solver_type = SOLVER_FORMS[solver][1]
    chunk = max(stride, (int(round(CHUNK_SECONDS / h)) // stride) * stride)
    pieces = []
    failure = None
    done = 0
    console = []
    t0 = time.perf_counter()
    with CtrlC() as stop:
        while done < n_steps and failure is None and not stop.hit:
            with exudyn_console(console):
                done, failure = _piece(mbs, ss, solver_type, drives, pieces, done, min(chunk, n_steps - done), h,
                                       progress, named)
    wall = time.perf_counter() - t0
    merged = [{key: np.concatenate([pc[k][key] for pc in pieces if len(pc[k][key])], axis=0) for key in pieces[0][k]}
              for k in range(len(drives))]
    return PiecewiseRun(merged, failure, wall, "".join(console), stop.hit and failure is None and done < n_steps)


def _piece(mbs, ss, solver_type, drives, pieces, done, n, h, progress, named):
    """One piece of :func:`solve_in_pieces`: solved, its sensor rows appended to ``pieces``, checked; returns
    (steps done, the failure or None)."""
    failure = solve_piece(mbs, ss, solver_type, done, n, h)
    data = [sensor_data(mbs, d) for d in drives]
    if pieces:  # each piece starts with the previous one's last row
        data = [{k: v[1:] for k, v in d.items()} for d in data]
    pieces.append(data)
    done += n
    if progress is not None:
        progress.update(done)
    for d, piece in zip(drives, data):
        if failure is not None:
            break
        _, t_piece, states = sensor_states(piece, d.params)
        bad = first_bad_row(states, d.params.track.relaxation_length > 0)
        if bad is not None:
            failure = ((f"{d.name}: " if named else "")
                       + f"{bad[1]} = {bad[2]!r} left the physical range at t = {t_piece[bad[0]]:.6g} s")
        trip = overcurrent_row(states[:, 8], states[:, 9], d.params.supply.i_max) if d.params.foc else None
        if trip is not None and (bad is None or trip < bad[0]):  # the inverter's overcurrent trip
            i_s = float(np.hypot(states[trip, 8], states[trip, 9]))
            failure = ((f"{d.name}: " if named else "")
                       + overcurrent_message(t_piece[trip], i_s, d.params.supply.i_max))
    return done, failure


def implicit_jump_hint(params, ts):
    """Why ``exudyn-implicit`` stopped near zero creep on a law with a jump there, and what to use instead;
    "" where that is not the case."""
    law = params.adhesion_law()
    mu0 = law.mu(1e-12, 0.0)
    if not len(ts) or mu0 <= 1e-3 or params.track.creep_regularization != 0 \
            or min(abs(ts["slip_l"][-1]), abs(ts["slip_r"][-1])) >= 0.02:
        return ""
    return (f" (the creep was near zero, {ts['slip_l'][-1]:.3g} / {ts['slip_r'][-1]:.3g}: the {law.name!r} law "
            f"jumps from -{mu0:.3g} to +{mu0:.3g} at zero creep, which Newton cannot pass; use exudyn-rk4 or "
            f"reference, a Polach law, or track.creep_regularization > 0 (a law linear through zero creep)"
            + (", or initial.currents = \"steady-state\" to avoid the direct-on-line transient)"
               if params.initial.currents == "zero" and params.initial.state == "synchronous" else ")"))


def simulate(params, solver="exudyn-rk4", progress=True, creep_function="symbolic", motor="charges"):
    """Run the drive of ``params`` alone with an Exudyn solver; same result type as the reference.

    Solved by :func:`solve_in_pieces`, which gives progress and a divergence check without any per-step
    Python call. ``motor``: ``"charges"`` (symbolic, fast) or ``"ode1"`` (Python)."""
    gear = SOLVER_FORMS[solver][0]
    n_steps, stride = run_steps(params)
    bar = Progress(solver, n_steps, enabled=progress)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    vehicle = add_vehicle_mass(mbs, params)[0] if params.vehicle.mass > 0 else None
    items = add_drive(mbs, params, gear=gear, creep_function=creep_function, motor=motor, vehicle_node=vehicle)
    mbs.Assemble()
    run = solve_in_pieces(mbs, [items], solver, n_steps, stride, params.simulation.h, progress=bar)
    bar.close()
    ts, E_el = timeseries_from_sensors(mbs, items, params, run.data[0])
    result = SimulationResult(params, ts, solver, n_steps, run.wall_time, E_el, solver_log=run.console)
    if run.interrupted:
        result.steps = int(round(ts.t[-1] / params.simulation.h)) if len(ts) else 0
        raise result.interrupted(solver)
    if run.failure is None:
        return result
    result.keep_physical_rows(lambda k, row: float(run.data[k]["motor"][row, 5]))
    hint = implicit_jump_hint(params, result.timeseries) if solver == "exudyn-implicit" else ""
    raise result.diverged(f"{solver} run diverged: {run.failure}{hint}")
