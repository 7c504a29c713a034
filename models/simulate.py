"""Running a drive simulation with any solver, and the summary every solver reports the same way."""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from . import reference
from .parameters import SOLVERS, ConfigError, DriveParameters
from .timeseries import STATES, TimeSeries, derived_columns, dominant_frequency, twist_amplitude


class SimulationDiverged(RuntimeError):
    """A run left the physical range. ``result`` holds everything computed up to then."""

    def __init__(self, message, result):
        super().__init__(message)
        self.result = result


@dataclass
class SimulationResult:
    """A run's time series plus the figures no column holds."""

    params: DriveParameters
    timeseries: TimeSeries
    solver: str
    steps: int
    wall_time: float
    E_el: float  # ∫ p_el dt over the run, integrated by the solver [J]
    status: str = "ok"
    message: str = ""
    extra: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """Summary figures; ``P_el_kW`` is Eq. (7)'s mean power, ``E_el_kWs`` its integral."""
        ts = self.timeseries
        t_run = float(ts.t[-1]) if len(ts) else 0.0
        out = {
            "solver": self.solver,
            "status": self.status,
            "message": self.message,
            "t_end_s": t_run,
            "h_s": self.params.simulation.h,
            "steps": int(self.steps),
            "wall_time_s": self.wall_time,
            "E_el_kWs": self.E_el / 1e3,
            "P_el_kW": self.E_el / t_run / 1e3 if t_run > 0 else math.nan,
            "V_m_per_s": self.params.V,
            "s0": self.params.s0,
        }
        if len(ts) >= 8:
            out.update({
                "twist_amplitude_rad": twist_amplitude(ts),
                "twist_frequency_Hz": dominant_frequency(ts, "twist"),
                "omega_motor_mean_rad_per_s": float(np.mean(ts["omega_motor"][len(ts) // 2:])),
                "T_motor_mean_Nm": float(np.mean(ts["T_motor"][len(ts) // 2:])),
                "slip_l_mean": float(np.mean(ts["slip_l"][len(ts) // 2:])),
            })
        out.update(self.extra)
        return out


class Progress:
    """A progress line on stderr, shown only once a run has taken longer than ``delay`` seconds."""

    def __init__(self, label, total, stream=None, delay=2.0, enabled=True):
        self.label, self.total, self.delay, self.enabled = label, total, delay, enabled
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.shown = False
        self._last = -1.0

    def update(self, done):
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        if elapsed < self.delay:
            return
        frac = min(1.0, done / self.total) if self.total else 1.0
        tty = getattr(self.stream, "isatty", lambda: False)()
        if not tty and frac - self._last < 0.1 and frac < 1.0:
            return
        self._last = frac
        eta = elapsed / frac - elapsed if frac > 0 else math.nan
        bar = "#" * int(30 * frac)
        msg = f"{self.label} [{bar:<30}] {100 * frac:5.1f}%  {elapsed:6.1f} s, ~{eta:5.1f} s left"
        self.stream.write(("\r" + msg) if tty else (msg + "\n"))
        self.stream.flush()
        self.shown = True

    def close(self):
        if self.shown and getattr(self.stream, "isatty", lambda: False)():
            self.stream.write("\n")
            self.stream.flush()


def simulate(params: DriveParameters, solver: str | None = None, progress: bool = True) -> SimulationResult:
    """Run ``params`` with ``solver`` (default ``params.simulation.solver``).

    Raises :class:`SimulationDiverged` (with the partial result) if the run leaves the physical range.
    """
    solver = solver or params.simulation.solver
    if solver not in SOLVERS:
        raise ConfigError(f"solver {solver!r}: unknown; allowed: {', '.join(SOLVERS)}")
    if solver == "reference":
        return _simulate_reference(params, progress)
    from . import exudyn_drive  # imported late: Exudyn is only needed for its solvers
    return exudyn_drive.simulate(params, solver, progress=progress)


def _steps(params):
    sim = params.simulation
    n_steps = int(round(sim.t_end / sim.h))
    stride = int(round(sim.output_dt / sim.h))
    return n_steps, stride


def _simulate_reference(params, progress):
    sim = params.simulation
    n_steps, stride = _steps(params)
    n_rows = n_steps // stride
    out = np.empty((n_rows + 1, 12))
    y = np.zeros(13)
    y[:12] = reference.initial_state(params)
    out[0] = y[:12]
    args = reference.kernel_args(params)
    chunk = max(stride, (int(0.25 / sim.h) // stride) * stride)  # progress every 0.25 s simulated
    bar = Progress("reference", n_steps, enabled=progress)
    reference.rk4_run(y.copy(), 0.0, sim.h, 0, 0, stride, out, 0, *args)  # load the compiled kernel first
    t0 = time.perf_counter()
    done, rows, status = 0, 1, 0
    while done < n_steps:
        n = min(chunk, n_steps - done)
        status, did, wrote = reference.rk4_run(y, 0.0, sim.h, done, n, stride, out, rows, *args)
        done += did
        rows += wrote
        bar.update(done)
        if status:
            break
    wall = time.perf_counter() - t0
    bar.close()
    t = np.arange(rows) * (stride * sim.h)
    result = SimulationResult(params, derived_columns(params, t, out[:rows]), "reference", done, wall,
                              float(y[12]))
    if status:
        name = STATES[status - 1]
        t_fail = done * sim.h
        result.status = "diverged"
        result.message = (f"reference run diverged at t = {t_fail:.6g} s: {name} = {y[status - 1]!r} left the "
                          f"physical range; {rows} rows up to t = {t[-1]:.6g} s are kept")
        raise SimulationDiverged(result.message, result)
    return result
