"""What every solver returns: the result and divergence types, the progress line and the step count.
Below both solvers, so that neither reaches up for them."""
from __future__ import annotations

import bisect
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from .timeseries import STATES, TimeSeries, dominant_frequency, twist_amplitude

#: A state beyond these bounds is a divergence, not physics: |φ̇| in rad/s, |i| in A, |φ| in rad.
OMEGA_LIMIT = 1.0e4
CURRENT_LIMIT = 1.0e6
ANGLE_LIMIT = 1.0e9
TORQUE_LIMIT = 1.0e8   # |T_creep| [Nm]
SPEED_LIMIT = 1.0e3    # |V| [m/s]
#: Under FOC a stator current |i_s| beyond this multiple of ``supply.i_max`` stops the run: the controller
#: limits its reference to i_max, a working loop overshoots it by a few per cent, and an inverter's
#: overcurrent (desaturation) protection trips its switches at about 2-3x their rated current (cited from
#: knowledge of IGBT gate-driver practice, not checked), so no real drive would still run there.
OVERCURRENT_FACTOR = 3.0


class DriveWarning(UserWarning):
    """A run that will give a result, but one the user should know is doubtful: the message says why and
    what to change. The command line prints them. (Declared here, beside the results, so that every room can
    warn without importing ``models.checks``; ``models.checks.DriveWarning`` is the same class.)"""
#: The bounds of the 16 states of ``models.timeseries.STATES``, in that order.
STATE_LIMITS = np.array([ANGLE_LIMIT] * 4 + [OMEGA_LIMIT] * 4 + [CURRENT_LIMIT] * 4 + [TORQUE_LIMIT] * 2
                        + [np.inf, SPEED_LIMIT])


def first_bad_row(states, relaxed):
    """(row, state name, value) of the first non-finite or unphysical state of ``states`` (n, 16), or None.
    Without creep relaxation (``relaxed`` False) the creep torques are not states and are not checked."""
    cols = [j for j in range(len(STATES)) if relaxed or STATES[j] not in ("T_creep_l", "T_creep_r")]
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(states[:, cols]) <= STATE_LIMITS[cols])  # NaN compares False: bad
    rows = np.nonzero(bad.any(axis=1))[0]
    if not rows.size:
        return None
    i = int(rows[0])
    j = cols[int(np.argmax(bad[i]))]
    return i, STATES[j], float(states[i, j])


def overcurrent_row(i_s_alpha, i_s_beta, i_max):
    """The first row where |i_s| exceeds ``OVERCURRENT_FACTOR`` × ``i_max`` [A], or None."""
    bad = np.nonzero(np.hypot(i_s_alpha, i_s_beta) > OVERCURRENT_FACTOR * i_max)[0]
    return int(bad[0]) if bad.size else None


def overcurrent_message(t, i_s, i_max):
    """Why a run stopped at its overcurrent trip (``OVERCURRENT_FACTOR``)."""
    return (f"|i_s| = {i_s:.4g} A at t = {t:.6g} s exceeds {OVERCURRENT_FACTOR:g} x supply.i_max = "
            f"{OVERCURRENT_FACTOR * i_max:.4g} A (the inverter's overcurrent trip): the current loop or the drive is "
            f"unstable (see the sampled map: wheelset-drive stability)")


class SimulationDiverged(RuntimeError):
    """A run left the physical range. ``result`` holds everything computed up to then."""

    def __init__(self, message, result):
        super().__init__(message)
        self.result = result


class SimulationInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C between two of its pieces. ``result`` holds everything computed up to then,
    marked ``status = "interrupted"``. A KeyboardInterrupt: a caller that does not know it still stops."""

    def __init__(self, message, result):
        super().__init__(message)
        self.result = result


class CtrlC:
    """Within ``with CtrlC() as stop:`` a Ctrl-C (SIGINT) only sets ``stop.hit``, for the solver to stop at its
    next piece, keeping its state consistent (an exception in a compiled kernel or in a callback from
    Exudyn's C++ could not be caught there). Outside the main thread, or under another handler, it does
    nothing and ``hit`` stays False."""

    def __enter__(self):
        import signal
        import threading
        self.hit, self._old = False, None
        if threading.current_thread() is threading.main_thread() \
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        self.hit = True

    def __exit__(self, *exc):
        import signal
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


@dataclass
class SimulationResult:
    """A run's time series plus the figures no column holds: of one drive (``params`` a ``DriveParameters``)
    or of a vehicle (a ``models.vehicle.VehicleParameters``, the series :func:`~models.timeseries.vehicle_columns`,
    ``E_el`` the sum over its drives and ``E_el_drives`` each drive's, front first)."""

    params: object  # a DriveParameters, or a models.vehicle.VehicleParameters (vehicle imports this module)
    timeseries: TimeSeries
    solver: str
    steps: int
    wall_time: float
    E_el: float  # ∫ p_el dt over the run, integrated by the solver [J]
    status: str = "ok"
    message: str = ""
    extra: dict = field(default_factory=dict)
    E_el_drives: tuple = ()  # a vehicle's: each drive's ∫ p_el dt [J], in timeseries.drive_names order
    solver_log: str | None = None  # an Exudyn run's console output (exudyn.log next to the results); None: not one

    def summary(self) -> dict:
        """Summary figures; ``P_el_kW`` is Eq. (7)'s mean power, ``E_el_kWs`` its integral. A vehicle's has
        each drive's figures under its name (``summary()["axle1"]``)."""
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
        }
        if not ts.drive_names:
            out.update({"V_m_per_s": self.params.V, "s0": self.params.s0, **drive_figures(ts),
                        **rating_figures(ts, self.params.motor)})
        else:
            v = self.params
            out.update({"arrangement": v.arrangement or list(v.bogies), "axles": len(ts.drive_names),
                        "mass_kg": v.mass, "V_start_m_s": float(ts["V"][0]) if len(ts) else math.nan,
                        "V_end_m_s": float(ts["V"][-1]) if len(ts) else math.nan})
            for name, E, axle in zip(ts.drive_names, self.E_el_drives, v.axles):
                out[name] = {"E_el_kWs": E / 1e3, **drive_figures(ts.drive(name)), **rating_figures(ts.drive(name),
                                                                                                   axle.motor)}
        for key, value in self.extra.items():  # a vehicle's flags per drive go into that drive's figures
            if isinstance(value, dict) and isinstance(out.get(key), dict):
                out[key].update(value)
            else:
                out[key] = value
        return out

    def keep_physical_rows(self, energy_at):
        """Cut the series to the rows before the first non-finite or unphysical state of any drive (a
        diverged run keeps what is physical), or under FOC after its first row beyond the overcurrent trip,
        with the energies and the step count of the last row kept; ``energy_at(k, row)``: drive k's ∫p_el dt
        [J] at ``row`` of the series as it was."""
        ts = self.timeseries
        names = ts.drive_names
        drives = [(ts.drive(n), p) for n, p in zip(names, self.params.axles)] if names else [(ts, self.params)]
        keep = min(_rows_to_keep(d, p) for d, p in drives)
        if keep < len(ts):
            self.timeseries = ts = ts.rows(keep)
            energies = tuple(energy_at(k, keep - 1) if keep else 0.0 for k in range(len(drives)))
            self.E_el = sum(energies)
            self.E_el_drives = energies if names else ()
        self.steps = int(round(ts.t[-1] / self.params.simulation.h)) if len(ts) else 0

    def interrupted(self, solver) -> SimulationInterrupted:
        """This result marked interrupted (Ctrl-C), with the rows kept, in the exception to raise."""
        ts = self.timeseries
        self.status = "interrupted"
        self.message = (f"{solver} run interrupted (Ctrl-C) at t = {ts.t[-1] if len(ts) else 0.0:.6g} s; "
                        f"{len(ts)} rows are kept")
        return SimulationInterrupted(self.message, self)

    def diverged(self, why) -> SimulationDiverged:
        """This result marked diverged with the message ``why`` and the rows kept, in the exception to raise."""
        ts = self.timeseries
        self.status = "diverged"
        self.message = f"{why}; {len(ts)} rows up to t = {ts.t[-1] if len(ts) else 0.0:.6g} s are kept"
        return SimulationDiverged(self.message, self)


def _rows_to_keep(ts, params):
    """The rows of one drive's series ``ts`` before its first unphysical state, or up to its first row beyond
    the overcurrent trip under FOC (:func:`overcurrent_row`)."""
    bad = first_bad_row(ts.states(), params.track.relaxation_length > 0)
    keep = len(ts) if bad is None else bad[0]
    trip = overcurrent_row(ts["i_s_alpha"][:keep], ts["i_s_beta"][:keep], params.supply.i_max) if params.foc else None
    return keep if trip is None else trip + 1


def drive_figures(ts: TimeSeries) -> dict:
    """One drive's summary figures from its series: the twist's amplitude over the last 20 % and its dominant
    frequency over the last half, and over the last half the mean motor speed, motor torque and creep."""
    if len(ts) < 8:
        return {}
    half = len(ts) // 2
    return {
        "twist_amplitude_rad": twist_amplitude(ts),
        "twist_frequency_Hz": dominant_frequency(ts, "twist"),
        "omega_motor_mean_rad_per_s": float(np.mean(ts["omega_motor"][half:])),
        "T_motor_mean_Nm": float(np.mean(ts["T_motor"][half:])),
        "slip_l_mean": float(np.mean(ts["slip_l"][half:])),
    }


def rating_figures(ts: TimeSeries, motor) -> dict:
    """``{"rating": ...}``: the run against the motor's rating (``electric.nameplate.rating_check``): the
    operating point as the means over the last half (|i_s|, |u|, T·ω), the largest |i_s| and the RMS of |i_s|
    over the whole run."""
    if len(ts) < 2:
        return {}
    from electric.nameplate import rating_check
    half = len(ts) // 2
    i_s = np.hypot(ts["i_s_alpha"], ts["i_s_beta"])
    u_s = np.hypot(ts["u_s_alpha"], ts["u_s_beta"])
    power = ts["T_motor"] * ts["omega_motor"]
    check = rating_check(motor, float(np.mean(i_s[half:])), float(np.mean(u_s[half:])), float(np.mean(power[half:])),
                         i_s_peak=float(np.max(i_s)), i_s_rms=float(np.sqrt(np.mean(i_s ** 2))))
    return {"rating": check.to_dict()}


class TimeLeft:
    """The time left of a piece of work from how fast it went lately: the rate over the more recent half of
    the work done so far (from the first record of at least half of it to now), so that a slow start, a
    compilation before the first step or the workers' start-up, drops out of the estimate once the work done
    since is as large as the work done during it. ``clock``: the time in seconds (``time.perf_counter``)."""

    def __init__(self, total, clock=time.perf_counter):
        self.total, self.clock = total, clock
        self.done = [0.0]  # the work done at each record, non-decreasing
        self.times = [clock()]

    def record(self, done, now=None):
        """Note ``done`` units of work done at ``now`` (the clock's time if None)."""
        self.done.append(float(done))
        self.times.append(self.clock() if now is None else now)

    def seconds_left(self):
        """The estimate after the last record (NaN before any work is done, 0 when all is done)."""
        done, now = self.done[-1], self.times[-1]
        if done <= 0:
            return math.nan
        if done >= self.total:
            return 0.0
        i = min(bisect.bisect_left(self.done, 0.5 * done), len(self.done) - 2)
        while i > 0 and self.times[i] >= now:  # no time since that record: take an earlier one
            i -= 1
        span, work = now - self.times[i], done - self.done[i]
        if span <= 0 or work <= 0:
            return math.nan
        return (self.total - done) * span / work


class Progress:
    """A progress line on stderr, shown only once a run has taken longer than ``delay`` seconds; the time left
    is :class:`TimeLeft`'s. ``clock``: the time in seconds (``time.perf_counter``; a test passes its own)."""

    def __init__(self, label, total, stream=None, delay=2.0, enabled=True, clock=time.perf_counter):
        self.label, self.total, self.delay, self.enabled = label, total, delay, enabled
        self.stream = stream or sys.stderr
        self.clock = clock
        self.start = clock()
        self.left = TimeLeft(total, clock)
        self.left.times[0] = self.start
        self.shown = False
        self._last = -1.0

    def update(self, done):
        if not self.enabled:
            return
        now = self.clock()
        self.left.record(done, now)
        elapsed = now - self.start
        if elapsed < self.delay:
            return
        frac = min(1.0, done / self.total) if self.total else 1.0
        tty = getattr(self.stream, "isatty", lambda: False)()
        if not tty and frac - self._last < 0.1 and frac < 1.0:
            return
        self._last = frac
        eta = self.left.seconds_left()
        bar = "#" * int(30 * frac)
        msg = f"{self.label} [{bar:<30}] {100 * frac:5.1f}%  {elapsed:6.1f} s, ~{eta:5.1f} s left"
        self.stream.write(("\r" + msg) if tty else (msg + "\n"))
        self.stream.flush()
        self.shown = True

    def close(self):
        if self.shown and getattr(self.stream, "isatty", lambda: False)():
            self.stream.write("\n")
            self.stream.flush()


def run_steps(params):
    """(number of steps of h to t_end, steps per output row) of ``params.simulation``."""
    sim = params.simulation
    n_steps = int(round(sim.t_end / sim.h))
    stride = int(round(sim.output_dt / sim.h))
    return n_steps, stride


