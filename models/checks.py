"""Checks before a run: the step and the output step against the system's modes, and the size of the
work (docs/hardening.md). ``simulate`` calls :func:`check_run` before any long work.

The modes come from two independent places:

- the eigenvalues of the coupled system, ``SyncFrameModel(params).jacobian`` at the operating point (at
  the initial state if there is none). The solvers integrate in the stationary frame, where the
  electrical states turn at ±ω_e relative to the synchronous frame, so each eigenvalue is also checked
  shifted by ±j·ω_e;
- the undamped mechanical modes of Eq. (1), from the hand-built ``reference.matrices``: the axle mode
  (the wheels twisting against each other) is the one that carries the twist the summary reports.

RK4 maps a mode e^{λt} to R(λh)^n with R(z) = 1 + z + z²/2 + z³/6 + z⁴/24; it is stable where |R| ≤ 1
(on the real axis up to |λh| = 2.785, on the imaginary axis up to 2.83).
"""
from __future__ import annotations

import math
import os
import shutil
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from electric.bisection import bisection

from .parameters import SOLVERS, ConfigError, DriveParameters
from .parameters.errors import check_flag
from .results import DriveWarning, run_steps  # DriveWarning is declared with the results, imported from here too
from .timeseries import COLUMNS, STATES

RK4_REAL_LIMIT = 2.785   # |λh| on the negative real axis
RK4_IMAG_LIMIT = 2.83    # |λh| on the imaginary axis (2√2)
MIN_STEPS_PER_PERIOD = 20     # fewer steps per period of a mechanical mode: a warning
MIN_SAMPLES_PER_PERIOD = 6    # fewer output rows per period of the axle mode: the amplitude is flagged (up to 13 % low)
EXPLICIT_SOLVERS = ("reference", "exudyn-rk4")

#: Documented limits (docs/hardening.md); beyond them a run needs ``allow_large`` (``--allow-large``).
MAX_RUN_SECONDS = 3600.0            # estimated wall time of one run [s]
MAX_TIMESERIES_BYTES = 2 * 1024 ** 3  # rows × 24 columns × 8 bytes
#: The reference solver streams its time series to disk beyond this size (when given a file).
STREAM_BYTES = 256 * 1024 ** 2
#: Measured cost per step [s] (docs/hardening.md: 2-core machine, 0.9 µs reference, 6.6 µs exudyn-rk4);
#: 14 µs exudyn-implicit. Per output row written as CSV: 20 µs.
SECONDS_PER_STEP = {"reference": 1.0e-6, "exudyn-rk4": 7.0e-6, "exudyn-implicit": 1.5e-5}
SECONDS_PER_CSV_ROW = 2.0e-5
CSV_BYTES_PER_ROW = 24 * len(COLUMNS)  # per value: 17 significant digits, sign, exponent, comma
BYTES_PER_ROW_IN_MEMORY = (len(STATES) + len(COLUMNS)) * 8  # the states and the full time series


#: Plausible ranges of a railway wheelset drive (docs/hardening.md): outside them a run warns, naming the
#: key, its value and the range. Wide on purpose: a warning, not a refusal.
PLAUSIBLE = {
    ("drivetrain", "I_s"): (0.01, 1e3), ("drivetrain", "I_z"): (0.01, 1e3), ("drivetrain", "I_g"): (0.1, 1e4),
    ("drivetrain", "I_kl"): (1.0, 1e4), ("drivetrain", "I_kr"): (1.0, 1e4),
    ("drivetrain", "k1"): (1e4, 1e10), ("drivetrain", "k2"): (1e5, 1e10), ("drivetrain", "k3"): (1e5, 1e10),
    ("drivetrain", "c1"): (0.0, 1e6), ("drivetrain", "c2"): (0.0, 1e6), ("drivetrain", "c3"): (0.0, 1e6),
    ("drivetrain", "chi"): (0.02, 1.0),
    ("wheelset", "r"): (0.2, 0.8), ("wheelset", "r_l"): (0.2, 0.8), ("wheelset", "r_r"): (0.2, 0.8),
    ("wheelset", "Q"): (1e3, 5e5), ("wheelset", "Q_l"): (1e3, 5e5), ("wheelset", "Q_r"): (1e3, 5e5),
    ("wheelset", "m"): (0.0, 1e4), ("vehicle", "mass"): (0.0, 5e5), ("track", "relaxation_length"): (0.0, 1.0),
    ("motor", "U"): (10.0, 3e4), ("motor", "f_supply"): (0.5, 400.0),
}


def rk4_amplification(z):
    """|R(z)| of the classical RK4, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24."""
    z = np.asarray(z, dtype=complex)
    return np.abs(1.0 + z + z * z / 2.0 + z ** 3 / 6.0 + z ** 4 / 24.0)


def memory_available() -> int:
    """Bytes of memory available to a new allocation (MemAvailable), or the physical memory."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 1024 ** 3


# ----------------------------------------------------------------------------------------------
# Modes
# ----------------------------------------------------------------------------------------------
@dataclass
class MechanicalMode:
    """An undamped elastic mode of Eq. (1) (motor and creep left out)."""

    name: str
    frequency_Hz: float
    twist_share: float   # (φ3 − φ4)² over Σ φ_i² of the mode shape in angles
    pinion_share: float  # |φ2| over the largest |φ_i| of that shape: how much the gear, and so the motor, moves


def mechanical_modes(params):
    """The undamped elastic modes of Eq. (1) (``reference.matrices``), fastest last; the axle mode is the
    one with the largest wheel-to-wheel twist.

    The rigid-body rotation has the eigenvalue 0, which eigh returns as a rounding error of about
    1e-16·ω²_max; an eigenvalue up to 1e-9·ω²_max (a mode below 3e-5 of the fastest frequency) counts as it.
    Every mode above that is physical and is kept: ``check_run`` must see even a very soft one. With a compliant
    gear mesh (``drivetrain.mesh_stiffness``) the five-DOF drivetrain with the mesh in contact
    (``models.gear_mesh.mesh_matrices``; its fifth mode the mesh's own), the gear wheel's angle left out of the
    shares below."""
    from .reference import matrices
    if params.drivetrain.mesh_stiffness is not None:
        from .gear_mesh import mesh_matrices
        I, K, _ = mesh_matrices(params.drivetrain)
        keep = [0, 1, 3, 4]  # φ1, φ2, φ3, φ4 of the mode shape
    else:
        I, K, _ = matrices(params)
        keep = [0, 1, 2, 3]
    s = 1.0 / np.sqrt(np.diag(I))
    w2, vec = np.linalg.eigh(K * s[:, None] * s[None, :])
    modes = []
    for j in np.argsort(w2):
        if w2[j] <= 1e-9 * max(1.0, float(np.max(w2))):
            continue  # the rigid-body mode
        v = (vec[:, j] * s)[keep]  # back to angles
        share = float((v[2] - v[3]) ** 2 / np.sum(v ** 2))
        pinion = float(abs(v[1]) / np.max(np.abs(v)))
        modes.append(MechanicalMode("", float(math.sqrt(w2[j]) / (2 * math.pi)), share, pinion))
    if modes:
        axle = max(modes, key=lambda m: m.twist_share)
        for m in modes:
            m.name = "axle (wheel-to-wheel twist)" if m is axle else ""
        others = [m for m in modes if m is not axle]
        for i, m in enumerate(others):
            m.name = f"drivetrain mode {i + 1}"
    return modes


def axle_frequency(params) -> float:
    """Frequency of the undamped axle mode [Hz] (the twist mode of the summary)."""
    return next(m.frequency_Hz for m in mechanical_modes(params) if m.name.startswith("axle"))


def _sync_state_from_initial(params, model):
    from .initial import initial_state
    y = initial_state(params)
    chi = params.drivetrain.chi
    x = [y[0] - y[1], chi * y[1] - y[2], chi * y[1] - y[3], *y[4:12]]
    if model.i_T is not None:
        x += [y[12], y[13]]
    if model.i_V is not None:
        x += [y[15]]
    return np.array(x, dtype=float)


def system_eigenvalues(params):
    """(eigenvalues, where) of the coupled system's Jacobian at the operating point, or at the initial
    state if there is none, with the stationary-frame shifts ±jω_e of the modes that hold magnetic
    energy; (empty, reason) if neither gives finite values."""
    from .steady_state import NoOperatingPoint, SyncFrameModel, operating_point
    model = SyncFrameModel(params)
    with np.errstate(all="ignore"):
        try:
            x, where = operating_point(params, scan=False).x, "the operating point"
        except (NoOperatingPoint, OverflowError, FloatingPointError, ZeroDivisionError, np.linalg.LinAlgError):
            try:
                x, where = _sync_state_from_initial(params, model), "the initial state (no operating point)"
            except (NoOperatingPoint, ConfigError, OverflowError, FloatingPointError, ZeroDivisionError, ValueError):
                return np.array([], dtype=complex), "no operating point and no initial state to linearize at"
        try:
            A = model.jacobian(x)
            if not np.all(np.isfinite(A)):
                return np.array([], dtype=complex), f"the Jacobian at {where} is not finite"
            lam, vec = np.linalg.eig(A)
        except (OverflowError, FloatingPointError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
            return np.array([], dtype=complex), f"the Jacobian at {where} failed: {exc}"
    # in the stationary frame the electrical part of a mode turns at λ ± jω_e: add those where a mode
    # holds mostly magnetic energy (an electrical mode)
    k1, k2, k3 = model.k
    out = [lam]
    we = params.motor.omega_e
    for j in range(lam.size):
        v = vec[:, j]
        mech = 0.5 * float(np.sum(model.J * np.abs(v[3:7]) ** 2) + np.sum(np.array([k1, k2, k3]) * np.abs(v[0:3]) ** 2))
        mag = 0.5 * float(np.real(np.conj(v[7:11]) @ model.L @ v[7:11]))
        if mag > 0.5 * (mag + mech):
            out.append(np.array([lam[j] + 1j * we, lam[j] - 1j * we]))
    return np.concatenate(out), where


def _rk4_h_max(lams):
    """The largest h for which every λ of ``lams`` stays in RK4's stability region (bisection along
    the ray λh, h from 0)."""
    lams = np.asarray(lams, dtype=complex)
    if lams.size == 0:
        return math.inf
    hi = 4.0 / float(np.max(np.abs(lams)))   # |z| = 4 lies outside the region in every direction
    return bisection(lambda h: -1.0 if np.all(rk4_amplification(lams * h) <= 1.0 + 1e-12) else 1.0, 0.0, hi,
                     "RK4's step limit", f_lo=-1.0, f_hi=1.0, max_halvings=60, keep_lo=True)


# ----------------------------------------------------------------------------------------------
# The check before a run
# ----------------------------------------------------------------------------------------------
@dataclass
class RunCheck:
    """What :func:`check_run` found: the estimates, the modes, and the flags for the summary."""

    rows: int
    steps: int
    timeseries_bytes: int
    seconds: float
    axle_Hz: float
    nyquist_Hz: float
    eigenvalues_at: str
    h_max: float  # the largest stable h, where h is refused (else nan)
    warnings: list = field(default_factory=list)
    summary_flags: dict = field(default_factory=dict)
    stream: bool = False


def estimate(params, solver=None):
    """(steps, output rows, bytes of the in-memory time series, estimated wall seconds) of a run."""
    solver = solver or params.simulation.solver
    n_steps, stride = run_steps(params)
    rows = n_steps // stride + 1
    nbytes = rows * len(COLUMNS) * 8
    seconds = n_steps * SECONDS_PER_STEP.get(solver, 3e-5) + rows * SECONDS_PER_CSV_ROW
    return n_steps, rows, nbytes, seconds


def _fmt_bytes(n):
    for unit, size in (("TB", 1024 ** 4), ("GB", 1024 ** 3), ("MB", 1024 ** 2), ("kB", 1024)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} B"


def _fmt_seconds(s):
    if s >= 86400 * 365:
        return f"{s / (86400 * 365):.3g} years"
    if s >= 86400:
        return f"{s / 86400:.3g} days"
    if s >= 3600:
        return f"{s / 3600:.3g} h"
    if s >= 60:
        return f"{s / 60:.3g} min"
    return f"{s:.3g} s"


def check_size(params, solver=None, allow_large=False, stream_dir=None):
    """Refuse a run whose estimated time or time-series size exceeds the documented limits (unless
    ``allow_large``) or the machine's memory (always, unless the reference solver can stream it to
    ``stream_dir``). Returns (steps, rows, bytes, seconds, stream)."""
    check_flag("check_size", "allow_large", allow_large)
    solver = solver or params.simulation.solver
    sim = params.simulation
    n_steps, rows, nbytes, seconds = estimate(params, solver)
    what = (f"simulation.t_end = {sim.t_end!r} s at h = {sim.h!r} s and output_dt = {sim.output_dt!r} s with "
            f"{solver}: {n_steps:.3g} steps, {rows:.3g} rows × {len(COLUMNS)} columns = {_fmt_bytes(nbytes)}, "
            f"estimated {_fmt_seconds(seconds)}")
    if seconds > MAX_RUN_SECONDS and not allow_large:
        raise ConfigError(f"{what}: longer than the limit of {_fmt_seconds(MAX_RUN_SECONDS)} for one run; shorten "
                          f"t_end, or pass --allow-large (allow_large=True) to run it anyway")
    stream = solver == "reference" and stream_dir is not None and nbytes > STREAM_BYTES
    in_memory = rows * BYTES_PER_ROW_IN_MEMORY if not stream else 0
    available = memory_available()
    if in_memory > 0.8 * available:
        raise ConfigError(f"{what}: needs about {_fmt_bytes(in_memory)} of memory, more than the "
                          f"{_fmt_bytes(available)} available; raise simulation.output_dt or shorten t_end"
                          + ("" if solver == "reference" else ", or use the reference solver, which streams "
                             "long time series to disk"))
    if nbytes > MAX_TIMESERIES_BYTES and not allow_large:
        raise ConfigError(f"{what}: above the limit of {_fmt_bytes(MAX_TIMESERIES_BYTES)} for one time series; raise "
                          f"simulation.output_dt, or pass --allow-large (allow_large=True)")
    if stream_dir is not None:
        probe = Path(stream_dir)
        while not probe.exists() and probe.parent != probe:
            probe = probe.parent
        try:
            free = shutil.disk_usage(probe).free
        except OSError:
            free = None
        need = rows * CSV_BYTES_PER_ROW
        if free is not None and need > free:
            raise ConfigError(f"{what}: timeseries.csv needs about {_fmt_bytes(need)} on disk, more than the "
                              f"{_fmt_bytes(free)} free under {str(probe)!r}; raise simulation.output_dt")
    return n_steps, rows, nbytes, seconds, stream


def _twist_flags(params, solver, lam, where, axle_Hz, found) -> dict:
    """The summary's flags on the twist amplitude and frequency: RK4 turning the axle mode's growth rate
    around, the axle mode above the output's Nyquist frequency or sampled too coarsely; each with a warning
    text appended to ``found``."""
    sim = params.simulation
    h = sim.h
    nyquist = 0.5 / sim.output_dt
    flags = {}
    if lam.size and solver in EXPLICIT_SOLVERS and math.isfinite(axle_Hz):
        # the coupled axle mode: the eigenvalue nearest the undamped axle frequency
        lam_axle = lam[int(np.argmin(np.abs(np.abs(lam.imag) - 2 * math.pi * axle_Hz)))]
        numeric = math.log(max(float(rk4_amplification(lam_axle * h)), 1e-300)) / h
        if lam_axle.real > 0 > numeric or (lam_axle.real < 0 and numeric < 2 * lam_axle.real - 1.0):
            flags["twist_amplitude_note"] = (
                f"the integrator, not the physics: at h = {h!r} s RK4 turns the axle mode's growth rate "
                f"{lam_axle.real:.4g} 1/s (eigenvalue at {where}) into {numeric:.4g} 1/s")
            found.append(f"simulation.h = {h!r} s: RK4 changes the axle mode's growth rate from {lam_axle.real:.4g} "
                         f"to {numeric:.4g} 1/s, so the twist amplitude is the integrator's; the summary flags it. "
                         f"Use h <= {1.0 / (MIN_STEPS_PER_PERIOD * axle_Hz):.2g} s")
    if math.isfinite(axle_Hz):
        samples = 1.0 / (axle_Hz * sim.output_dt)
        if axle_Hz >= nyquist:
            flags["twist_frequency_Hz"] = None
            flags["twist_frequency_note"] = (f"not reported: the axle mode ({axle_Hz:.4g} Hz) lies above the output's "
                                             f"Nyquist frequency {nyquist:.4g} Hz (output_dt = {sim.output_dt!r} s), "
                                             f"so the sampled twist is aliased")
            found.append(f"simulation.output_dt = {sim.output_dt!r} s: the output's Nyquist frequency {nyquist:.4g} Hz "
                         f"is below the axle mode at {axle_Hz:.4g} Hz; the sampled twist would show an aliased "
                         f"frequency, so the summary does not report one. Use output_dt <= "
                         f"{1.0 / (MIN_SAMPLES_PER_PERIOD * axle_Hz):.2g} s")
        if samples < MIN_SAMPLES_PER_PERIOD and "twist_amplitude_note" not in flags:
            flags["twist_amplitude_note"] = (f"the axle mode ({axle_Hz:.4g} Hz) is sampled at {samples:.3g} rows per "
                                             f"period (output_dt = {sim.output_dt!r} s): the amplitude from the "
                                             f"sampled peaks may be low by up to "
                                             f"{min(100.0, 100 * (1 - math.cos(math.pi / max(samples, 1.0)))):.0f} %")
            if axle_Hz < nyquist:
                found.append(f"simulation.output_dt = {sim.output_dt!r} s gives only {samples:.3g} rows per period "
                             f"of the axle mode ({axle_Hz:.4g} Hz): the summary's twist amplitude is flagged. Use "
                             f"output_dt <= {1.0 / (MIN_SAMPLES_PER_PERIOD * axle_Hz):.2g} s")
        flags["output_nyquist_Hz"] = nyquist if flags else None
        if flags["output_nyquist_Hz"] is None:
            del flags["output_nyquist_Hz"]
    return flags


def _same(a, b) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))


def _ignored_control(params) -> list:
    """A warning where ``[control]`` differs from its defaults but the line supply ignores it."""
    if params.foc:
        return []
    from .parameters import section_keys
    default = type(params.control)()
    changed = [k for k in section_keys(type(params.control))  # the TOML keys (the wheel radius is derived)
               if not _same(getattr(params.control, k), getattr(default, k))]
    if not changed:
        return []
    return [f"[control] {', '.join('control.' + k for k in changed[:6])}{', ...' if len(changed) > 6 else ''} "
            f"set, but supply.kind = \"line\": the traction control acts only under the inverter (supply.kind = "
            f"\"foc\"), so these are ignored in this run"]


def check_run(params, solver=None, allow_large=False, stream_dir=None, emit=True) -> RunCheck:
    """Check a run before it starts. Refuses (``ConfigError``) an h outside RK4's stability region for a
    stable mode, and a run beyond the size limits; warns (:class:`DriveWarning`) where a mechanical mode
    gets fewer than ~20 steps per period, or the axle mode lies above the output's Nyquist frequency
    (the summary then flags its twist frequency and amplitude). ``emit``: issue the warnings."""
    if not isinstance(params, DriveParameters):
        raise TypeError(f"params = {params!r:.80}: must be a DriveParameters (load_config, loads_config)")
    if solver is not None and solver not in SOLVERS:
        raise ConfigError(f"check_run(solver={solver!r:.60}): unknown; allowed: {', '.join(SOLVERS)}, or None "
                          f"(simulation.solver)")
    solver = solver or params.simulation.solver
    if params.vehicle.external:
        raise ConfigError("vehicle.external = true: the vehicle is a node of your own Exudyn system "
                          "(add_drive(vehicle_node=)); the package's own runs have none. To run the drive here, "
                          "give vehicle.mass > 0 [kg] and vehicle.external = false")
    sim = params.simulation
    h = sim.h
    n_steps, rows, nbytes, seconds, stream = check_size(params, solver, allow_large, stream_dir)
    if params.drivetrain.mesh_stiffness is not None and solver in EXPLICIT_SOLVERS:
        from .gear_mesh import rk4_mesh_check  # the run's solver may not be the config's (wheelset-drive paper)
        refusal = rk4_mesh_check(params.drivetrain, h)
        if refusal is not None:
            raise ConfigError(refusal)
    lam, where = system_eigenvalues(params)
    found = []
    h_max = math.inf
    if lam.size and solver in EXPLICIT_SOLVERS:
        stable = lam[lam.real <= 1e-9 * np.abs(lam)]
        amp = rk4_amplification(stable * h)
        h_max = math.nan  # found by bisection only where it is reported (~0.7 ms)
        if np.any(amp > 1.0 + 1e-9):
            h_max = _rk4_h_max(stable)
            worst = stable[int(np.argmax(amp))]
            z = worst * h
            raise ConfigError(
                f"simulation.h = {h!r} s: outside RK4's stability region for the mode λ = {worst.real:.4g} "
                f"{'+' if worst.imag >= 0 else '-'} {abs(worst.imag):.4g}j 1/s (at {where}): λh = {z.real:.3g} "
                f"{'+' if z.imag >= 0 else '-'} {abs(z.imag):.3g}j, |R(λh)| = {float(np.max(amp)):.4g} > 1 "
                f"(RK4 is stable up to |λh| = {RK4_REAL_LIMIT} on the real axis, {RK4_IMAG_LIMIT} on the imaginary "
                f"axis); the run would blow up numerically. Allowed here: h <= {h_max:.3g} s")
    modes = mechanical_modes(params)
    axle_Hz = next((m.frequency_Hz for m in modes if m.name.startswith("axle")), math.nan)
    for m in modes:
        steps = 1.0 / (m.frequency_Hz * h)
        if steps < MIN_STEPS_PER_PERIOD:
            damping = ""
            if solver in EXPLICIT_SOLVERS:
                per_period = float(rk4_amplification(2j * math.pi * m.frequency_Hz * h)) ** steps
                damping = (f"; RK4 alone scales its amplitude by {per_period:.3g} per period (numerical "
                           f"damping of {-math.log(max(per_period, 1e-300)) * m.frequency_Hz:.3g} 1/s)")
            found.append(f"simulation.h = {h!r} s gives only {steps:.3g} steps per period of the {m.name} at "
                         f"{m.frequency_Hz:.4g} Hz (fewer than about {MIN_STEPS_PER_PERIOD}){damping}; the vibration "
                         f"may be damped or shifted by the integrator, not the physics. Use h <= "
                         f"{1.0 / (MIN_STEPS_PER_PERIOD * m.frequency_Hz):.2g} s")
    nyquist = 0.5 / sim.output_dt
    flags = _twist_flags(params, solver, lam, where, axle_Hz, found)
    s0 = params.s0 if params.vehicle.mass == 0 else 0.0
    if params.vehicle.mass == 0 and not (-0.5 <= s0 <= 1.0):
        found.append(f"the nominal creep s0 = {s0:.4g} (track.s0, or from track.V = {params.V:.4g} m/s) is outside the "
                     f"plausible range -0.5 to 1 (the paper: 0.2; adhesion laws are measured below ~0.5)")
    for (section, key), (lo, hi) in PLAUSIBLE.items():
        value = getattr(getattr(params, section), key)
        if value is not None and not lo <= value <= hi:
            found.append(f"{section}.{key} = {value!r} is outside the plausible range {lo:g} to {hi:g} of a railway "
                         f"wheelset drive (docs/parameters.md); the run goes on")
    found += _ignored_control(params)
    if emit:
        for text in found:
            warnings.warn(text, DriveWarning, stacklevel=3)
    return RunCheck(rows=rows, steps=n_steps, timeseries_bytes=nbytes, seconds=seconds, axle_Hz=axle_Hz,
                    nyquist_Hz=nyquist, eigenvalues_at=where, h_max=h_max, warnings=found, summary_flags=flags,
                    stream=stream)
