"""The two Exudyn solvers of the drive: ``exudyn-rk4`` (RK44 on the reduced gear form) and
``exudyn-implicit`` (trapezoidal rule on the true gear constraint). Each builds a system with
``models.exudyn_drive.add_drive``, assembles it and solves it in pieces, with the same result type as the
reference model."""
from __future__ import annotations

import time

import numpy as np

import exudyn as exu

from .exudyn_drive import add_drive, add_vehicle_mass, sensor_data, settings_for, timeseries_from_sensors
from .exudyn_drive.motor import _Diverged
from .exudyn_drive.sensors import _states
from .results import STATE_LIMITS, Progress, SimulationDiverged, SimulationResult, run_steps
from .timeseries import STATES, TimeSeries

# ----------------------------------------------------------------------------------------------
# Solvers
# ----------------------------------------------------------------------------------------------
SOLVER_FORMS = {"exudyn-rk4": ("reduced", exu.DynamicSolverType.RK44),
                "exudyn-implicit": ("constraint", exu.DynamicSolverType.TrapezoidalIndex2)}


CHUNK_SECONDS = 0.5  # simulated time per SolveDynamic call: progress and divergence checks in between


def _first_bad_row(states, relaxed):
    """(row, state name, value) of the first non-finite or unphysical state, or None; the bounds are
    the reference model's. Without relaxation the creep torques are not states and are not checked."""
    cols = [j for j in range(len(STATES)) if relaxed or STATES[j] not in ("T_creep_l", "T_creep_r")]
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(states[:, cols]) <= STATE_LIMITS[cols])  # NaN compares False: bad
    rows = np.nonzero(bad.any(axis=1))[0]
    if not rows.size:
        return None
    i = int(rows[0])
    j = cols[int(np.argmax(bad[i]))]
    return i, STATES[j], float(states[i, j])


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
    None, or why the solver stopped."""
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
        return (f"{cause.name} = {cause.value!r} left the physical range at t = {cause.t:.6g} s"
                if isinstance(cause, _Diverged) else f"{type(exc).__name__}: {exc}")
    return None


def simulate(params, solver="exudyn-rk4", progress=True, creep_function="symbolic", motor="charges"):
    """Run the drive of ``params`` alone with an Exudyn solver; same result type as the reference.

    The run is solved in pieces of ``CHUNK_SECONDS`` (``updateInitialValues`` carries the state over;
    RK4 is a one-step method, so the result is the same), which gives progress and a divergence check
    without any per-step Python call. ``motor``: ``"charges"`` (symbolic, fast) or ``"ode1"`` (Python)."""
    gear, solver_type = SOLVER_FORMS[solver]
    sim = params.simulation
    relaxed = params.track.relaxation_length > 0
    n_steps, stride = run_steps(params)
    bar = Progress(solver, n_steps, enabled=progress)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    vehicle = add_vehicle_mass(mbs, params)[0] if params.vehicle.mass > 0 else None
    items = add_drive(mbs, params, gear=gear, creep_function=creep_function, motor=motor, vehicle_node=vehicle)
    mbs.Assemble()

    ss = solver_settings(items, solver, stride * sim.h)

    chunk = max(stride, (int(round(CHUNK_SECONDS / sim.h)) // stride) * stride)
    pieces = []
    failure = None
    done = 0
    t0 = time.perf_counter()
    while done < n_steps and failure is None:
        n = min(chunk, n_steps - done)
        failure = solve_piece(mbs, ss, solver_type, done, n, sim.h)
        data = sensor_data(mbs, items)
        if pieces:  # each piece starts with the previous one's last row
            data = {k: v[1:] for k, v in data.items()}
        pieces.append(data)
        done += n
        bar.update(done)
        if failure is None:
            _, t_piece, states = _states(data, params)
            bad = _first_bad_row(states, relaxed)
            if bad is not None:
                failure = f"{bad[1]} = {bad[2]!r} left the physical range at t = {t_piece[bad[0]]:.6g} s"
    wall = time.perf_counter() - t0
    bar.close()
    merged = {k: np.concatenate([p[k] for p in pieces if len(p[k])], axis=0) for k in pieces[0]}
    ts, E_el = timeseries_from_sensors(mbs, items, params, merged)
    steps = n_steps
    if failure is not None:
        bad = _first_bad_row(ts.states(), relaxed)
        if bad is not None:  # keep what is finite and physical
            ts = TimeSeries(ts.data[:bad[0]])
            E_el = float(merged["motor"][bad[0] - 1, 5]) if bad[0] else 0.0
        steps = int(round(ts.t[-1] / sim.h)) if len(ts) else 0
    result = SimulationResult(params, ts, solver, steps, wall, E_el)
    if failure:
        result.status = "diverged"
        last = ts.t[-1] if len(ts) else 0.0
        law = params.adhesion_law()
        if solver == "exudyn-implicit" and len(ts) and law.mu(1e-12, 0.0) > 1e-3 \
                and params.track.creep_regularization == 0 \
                and min(abs(ts["slip_l"][-1]), abs(ts["slip_r"][-1])) < 0.02:
            failure += (f" (the creep was near zero, {ts['slip_l'][-1]:.3g} / {ts['slip_r'][-1]:.3g}: the "
                        f"{law.name!r} law jumps from -{law.mu(1e-12, 0.0):.3g} to +{law.mu(1e-12, 0.0):.3g} at "
                        f"zero creep, which Newton cannot pass; use exudyn-rk4 or reference, a Polach law, or "
                        f"track.creep_regularization > 0 (a law linear through zero creep)"
                        + (", or initial.currents = \"steady-state\" to avoid the direct-on-line transient)"
                           if params.initial.currents == "zero" and params.initial.state == "synchronous" else ")"))
        result.message = (f"{solver} run diverged: {failure}; {len(ts)} rows up to t = {last:.6g} s are kept")
        raise SimulationDiverged(result.message, result)
    return result
