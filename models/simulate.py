"""One entry that runs a drive or a vehicle with any solver: ``simulate(params, solver)``."""
from __future__ import annotations

import os
import warnings

from .parameters import SOLVERS, ConfigError, ConfigTypeError, DriveParameters
from .results import Progress, SimulationDiverged, SimulationInterrupted, SimulationResult
from .vehicle import VehicleParameters, simulate_vehicle

__all__ = ["simulate", "check_sampled_drive", "SimulationResult", "SimulationDiverged", "SimulationInterrupted",
           "Progress"]


def check_sampled_drive(params):
    """An unstable sampled current loop, and an active damper that destabilises the sampled drive, are refused
    (``models.steady_state_sampled``); a damper still to be commissioned (``control.damping_commissioning``)
    too: the studies and the command line commission it first
    (``models.analysis.damper_commissioning.commissioned``)."""
    from .steady_state_sampled import check_active_damping, check_current_loop
    c = params.control
    if params.foc and c.active_damping and c.damping_commissioning:
        raise ConfigError("control.damping_commissioning = true: the damper is commissioned before the run by "
                          "models.analysis.damper_commissioning.commissioned(params) (wheelset-drive simulate and "
                          "the studies do it); simulate() runs a damper as given")
    try:
        check_current_loop(params)
        check_active_damping(params)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def _check_current_loops(vehicle):
    """Each FOC drive of a vehicle with an unstable sampled current loop is refused, named (alike drives once)."""
    from .steady_state_sampled import check_current_loop
    seen = set()
    for name, p in zip(vehicle.axle_names, vehicle.axles):
        key = p.to_toml()
        if key in seen:
            continue
        seen.add(key)
        try:
            check_current_loop(p)
        except ValueError as exc:
            raise ConfigError(f"{name}: {exc}") from None


def check_rod_step(vehicle, solver):
    """Refuse a rod vehicle (``locomotive.rod_stiffness``) whose rods' modes (the bogies and the car body on their
    rods alone, ``models.vehicle_rods.rod_matrices``) lie outside RK4's stability region at ``simulation.h``: an
    explicit run would blow up numerically. Named, with the largest h the rods allow."""
    import numpy as np
    from .checks import EXPLICIT_SOLVERS, _rk4_h_max, rk4_amplification
    from .vehicle_rods import rod_matrices
    if not vehicle.rods or solver not in EXPLICIT_SOLVERS:
        return
    M, K, D = rod_matrices(vehicle)
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam = np.linalg.eigvals(A)
    lam = lam[(np.abs(lam) > 0.0) & (lam.real <= 1e-9 * np.abs(lam))]
    h = vehicle.simulation.h
    amp = rk4_amplification(lam * h)
    if lam.size and np.any(amp > 1.0 + 1e-9):
        worst = lam[int(np.argmax(amp))]
        raise ConfigError(
            f"locomotive.rod_stiffness = {vehicle.rod_stiffness!r} N/m (rod_damping = {vehicle.rod_damping!r} N s/m) "
            f"with simulation.h = {h!r} s: the traction rods' mode λ = {worst.real:.4g} "
            f"{'+' if worst.imag >= 0 else '-'} {abs(worst.imag):.4g}j 1/s ({abs(worst.imag) / (2 * np.pi):.4g} Hz) "
            f"lies outside RK4's stability region (|R(λh)| = {float(np.max(amp)):.4g} > 1); the {solver} run would "
            f"blow up numerically. Allowed here: simulation.h <= {_rk4_h_max(lam):.3g} s, or a softer rod")


def simulate(params: DriveParameters | VehicleParameters, solver: str | None = None, progress: bool = True, *,
             allow_large: bool = False, timeseries_path=None) -> SimulationResult:
    """Run ``params`` with ``solver`` (default ``params.simulation.solver``): one drive (a ``DriveParameters``)
    or a vehicle of several (a ``models.vehicle.VehicleParameters``; its time series has the vehicle's
    columns, docs/vehicle.md).

    Before any long work, ``models.checks.check_run`` refuses an h outside RK4's stability region and a
    run beyond the size limits (``allow_large`` lifts the documented limits, not the machine's memory),
    and warns (``DriveWarning``) of a step or output step too coarse for the modes; the summary then
    flags what it cannot report (a vehicle's: each drive checked alike, without the warnings, its flags under
    its name). ``timeseries_path``: where the time series will be written; a reference run of one drive too
    large for memory streams its rows there as it goes (``result.extra["timeseries_file"]``).

    Raises :class:`SimulationDiverged` (with the partial result) if the run leaves the physical range or, under
    FOC, its current passes the overcurrent trip (``models.results.OVERCURRENT_FACTOR`` × i_max), and
    :class:`SimulationInterrupted` (a ``KeyboardInterrupt``, with the partial result) on Ctrl-C.
    """
    from pathlib import Path

    from .checks import check_run
    is_drive = isinstance(params, DriveParameters)
    if not is_drive and not isinstance(params, VehicleParameters):
        raise ConfigTypeError(f"simulate(params={params!r:.80}): params is a {type(params).__name__}; must be a "
                              f"DriveParameters, e.g. load_config('runs/base.toml') or DriveParameters(), or a "
                              f"VehicleParameters, e.g. models.vehicle.load_vehicle_config("
                              f"'runs/locomotive_bobo.toml')")
    if solver is not None and not isinstance(solver, str):
        raise ConfigTypeError(f"simulate(solver={solver!r}): must be a str, one of {', '.join(SOLVERS)}, or None "
                              f"(simulation.solver)")
    for flag, value in (("progress", progress), ("allow_large", allow_large)):
        if not isinstance(value, bool):
            raise ConfigTypeError(f"simulate({flag}={value!r:.60}): must be True or False (not a {type(value).__name__})")
    if timeseries_path is not None and not isinstance(timeseries_path, (str, os.PathLike)):
        raise ConfigTypeError(f"simulate(timeseries_path={timeseries_path!r}): must be a str or pathlib.Path, or None")
    solver = solver or params.simulation.solver
    if solver not in SOLVERS:
        raise ConfigError(f"solver {solver!r}: unknown; allowed: {', '.join(SOLVERS)}")
    if is_drive:
        path = Path(timeseries_path) if timeseries_path is not None else None
        check = check_run(params, solver, allow_large=allow_large, stream_dir=path.parent if path else None)
        check_sampled_drive(params)
        flags, stream_to = check.summary_flags, path if check.stream else None
    else:
        flags = {name: check_run(p, solver, allow_large=allow_large, emit=False).summary_flags
                 for name, p in zip(params.axle_names, params.axles)}
        _check_current_loops(params)
        check_rod_step(params, solver)
    try:
        result = (_simulate_drive(params, solver, progress, stream_to) if is_drive else
                  simulate_vehicle(params, solver, progress))
    except (SimulationDiverged, SimulationInterrupted) as exc:
        exc.result.extra.update(flags)
        raise
    result.extra.update(flags)
    if is_drive:
        _warn_lag_unsteppable(params, result)
    return result


def _warn_lag_unsteppable(params, result):
    """Warn (and record in the summary) where the vehicle ran faster than the slope lag can be stepped at."""
    from .checks import DriveWarning
    from .contact import lag_unsteppable_from
    ts = result.timeseries
    if ts is None or "V" not in ts.columns:
        return
    found = lag_unsteppable_from(params, ts["t"], ts["V"])
    if found is None:
        return
    t_from, V_limit = found
    result.extra["lag_unsteppable_from_s"] = t_from
    warnings.warn(f"from t = {t_from:.4g} s the vehicle ran faster than V = {V_limit:.4g} m/s, where the "
                  f"slope-following creep lag's fastest rate V/(relaxation_floor·relaxation_length) is more than RK4 "
                  f"can step at simulation.h = {params.simulation.h:g} s: the creep forces after that time are "
                  f"numerically unstable, not physical. Use a smaller h, a larger track.relaxation_floor, the "
                  f"implicit solver, or a speed controller (control.v_ref bounds the speed before the run)",
                  DriveWarning, stacklevel=3)


def _simulate_drive(params, solver, progress, stream_to):
    if solver == "reference":
        from . import reference
        return reference.simulate(params, progress, stream_to=stream_to)
    from . import exudyn_solver  # imported late: Exudyn is only needed for its solvers
    return exudyn_solver.simulate(params, solver, progress=progress)
