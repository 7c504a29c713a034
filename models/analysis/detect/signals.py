"""Signals: reading a signal CSV, the Clarke transforms, the time-grid check, the demodulated channels.

Input CSV layouts (:func:`read_signals`): a header row, then one row per sample, comma-separated.
    (a) ``t, i_a, i_b, i_c`` [s, A]: phase currents, Clarke transform (power-invariant)
        i_α = √(2/3)(i_a − i_b/2 − i_c/2), i_β = √(2/3)(√3/2)(i_b − i_c); a zero-sequence part drops out;
    (b) ``t, i_s_alpha, i_s_beta`` [s, A]: the package's own ``timeseries.csv`` (extra columns ignored);
    either with an optional ``omega_motor`` [rad/s]. Sample rate: from the time column, which must increase and
    lie on a uniform grid to 1 % of the step.

Demodulated channels (:func:`demodulate`), each made dimensionless so that sensor scaling does not matter
    =======================  ===========================================  =================================
    channel                  definition                                   what it sees
    =======================  ===========================================  =================================
    stator_current_magnitude ‖i_s‖/mean‖i_s‖ − 1, ‖i_s‖ = hypot(i_α, i_β)  the in-phase (AM) part of the
                                                                          sideband pair f_e ± f_v
    stator_current_angle     θ − fitted linear phase, θ = unwrap(atan2)   the quadrature (PM) part [rad]
    rotor_speed (optional)   ω/mean ω − 1                                 the speed ripple (FOC: the main
                                                                          signature, see docs/detect.md)
    =======================  ===========================================  =================================

    A sideband pair at f_e ± f_v of the phase current becomes a line at f_v in both current channels: the
    modulus and the angle of the current vector remove the supply carrier (no supply-frequency estimate is
    needed for that).

The supply's phase over time (:func:`supply_phase`)
    The space vector i_α + j·i_β of a balanced current is its own analytic signal, so its unwrapped angle θ(t) is
    the fundamental's instantaneous phase and dθ/dt/2π its instantaneous frequency (the phase-derivative
    estimate; B. Boashash, "Estimating and interpreting the instantaneous frequency of a signal, Part 1:
    Fundamentals", Proc. IEEE 80(4), 1992). θ also carries the vibration's phase modulation (f_v in the band),
    the supply harmonics (k·f_e) and an offset's ripple (f_e), all at 20 Hz or more. The smoothed phase Θ(t) is
    θ low-passed by a normalized Hann kernel of one analysis window (0.25 s: first null 8 Hz, the response
    below −40 dB from 20 Hz on), θ extended at each end by its least-squares line over one window so the
    kernel sees no edge; f_e(t) = dΘ/dt/2π (central differences). A symmetric kernel follows a drift that is
    polynomial over the window with a constant phase lag only (bias ½θ''·Σwτ²/Σw ≈ 3 mrad for a 0.5 Hz/s
    drift), which the frames' detrend removes. The angle channel is θ − Θ, a high-pass of θ whose in-band
    content is θ's, so a drifting supply leaves no quadratic phase in it.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ...parameters import ConfigError, ConfigTypeError
from ...parameters.errors import check_flag

PHASE_COLUMNS = ("i_a", "i_b", "i_c")
ALPHA_BETA_COLUMNS = ("i_s_alpha", "i_s_beta")
SPEED_COLUMN = "omega_motor"
#: the time column must lie on a uniform grid to this fraction of the step
GRID_TOLERANCE = 0.01
MIN_SAMPLES = 64
#: the largest signal CSV read without ``allow_large`` [bytes]: a 60-s simulated record at the default output
#: step is about 60 MB; the reader holds ~10× the file in memory
MAX_SIGNAL_BYTES = 200_000_000
CHANNELS = ("stator_current_magnitude", "stator_current_angle", "rotor_speed")


def clarke(i_a, i_b, i_c):
    """Power-invariant Clarke transform of phase currents → (i_α, i_β); the zero sequence drops out."""
    i_a, i_b, i_c = (np.asarray(x, dtype=float) for x in (i_a, i_b, i_c))
    k = math.sqrt(2.0 / 3.0)
    return k * (i_a - 0.5 * i_b - 0.5 * i_c), k * (math.sqrt(3.0) / 2.0) * (i_b - i_c)


def inverse_clarke(i_alpha, i_beta):
    """Phase currents (i_a, i_b, i_c) of αβ currents, the inverse of :func:`clarke` (zero sequence 0)."""
    k = math.sqrt(2.0 / 3.0)
    i_alpha, i_beta = np.asarray(i_alpha, dtype=float), np.asarray(i_beta, dtype=float)
    s = math.sqrt(3.0) / 2.0
    return k * i_alpha, k * (-0.5 * i_alpha + s * i_beta), k * (-0.5 * i_alpha - s * i_beta)


_LAYOUTS = ("(a) t, i_a, i_b, i_c [s, A] or (b) t, i_s_alpha, i_s_beta [s, A] (the package's timeseries.csv), "
            "either optionally with omega_motor [rad/s]; further columns are ignored")


def _check_size(path, name, allow_large):
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise ConfigError(f"signal file {name!r} cannot be read: {exc.strerror}") from None
    if size > MAX_SIGNAL_BYTES and not allow_large:
        raise ConfigError(f"{name}: {size / 1e6:.0f} MB; above the limit of {MAX_SIGNAL_BYTES / 1e6:.0f} MB for a "
                          f"signal file (it is read whole, about 10× its size in memory: ~{10 * size / 1e9:.1f} GB "
                          f"here, and a 400 MB file took 2.5 min); cut the record to the time of interest, or pass "
                          f"--allow-large (allow_large=True)")


def read_signals(path, allow_large=False):
    """Read a signal CSV (layouts in the module docstring) → ``(t, i_alpha, i_beta, omega or None)``.
    Raises :class:`models.ConfigError` naming the file, the column or row, and what is allowed. A file above
    :data:`MAX_SIGNAL_BYTES` is refused unless ``allow_large`` (it is read whole into memory, ~10× its size)."""
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigTypeError(f"read_signals(path={path!r:.60}): a {type(path).__name__}; must be a str or "
                              f"pathlib.Path of a CSV file")
    check_flag("read_signals", "allow_large", allow_large)
    path = Path(path)
    name = str(path)
    _check_size(path, name, allow_large)
    header, index, currents = _read_header(path, name)
    wanted = ("t",) + currents + ((SPEED_COLUMN,) if SPEED_COLUMN in index else ())
    cols = [index[c] for c in wanted]
    rows = []
    with open(path, "rb") as fh:
        fh.readline()
        for lineno, line in enumerate(_text_lines(fh, name), start=2):
            if not line.strip():
                continue
            fields = line.split(",")
            if len(fields) < len(header):
                raise ConfigError(f"{name}, line {lineno}: {len(fields)} fields, the header has {len(header)}")
            try:
                rows.append([float(fields[j]) for j in cols])
            except ValueError:
                bad = next(c for c, j in zip(wanted, cols) if not _is_float(fields[j]))
                raise ConfigError(f"{name}, line {lineno}, column {bad!r}: {fields[index[bad]].strip()[:30]!r} is "
                                  f"not a number") from None
    if len(rows) < MIN_SAMPLES:
        raise ConfigError(f"{name}: {len(rows)} data rows; the detector needs at least {MIN_SAMPLES} samples "
                          f"(and at least 4 analysis windows, 1 s at the defaults)")
    data = np.array(rows)
    bad_rows, bad_cols = np.nonzero(~np.isfinite(data))
    if bad_rows.size:
        r, c = int(bad_rows[0]), int(bad_cols[0])
        raise ConfigError(f"{name}, line {r + 2}, column {wanted[c]!r}: {float(data[r, c])!r} (NaN or infinite; "
                          f"{bad_rows.size} such values); every value must be a finite number")
    t = data[:, 0]
    check_time(t, name)
    if currents == PHASE_COLUMNS:
        i_alpha, i_beta = clarke(data[:, 1], data[:, 2], data[:, 3])
    else:
        i_alpha, i_beta = data[:, 1].copy(), data[:, 2].copy()
    omega = data[:, 4].copy() if len(wanted) == 5 else None
    return t.copy(), i_alpha, i_beta, omega


def _text_lines(fh, name):
    """The lines, decoded, of the binary file ``fh`` after its header; a byte that is not UTF-8 is named with
    its line, not raised as a ``UnicodeDecodeError`` from the middle of the reading."""
    for lineno, raw in enumerate(fh, start=2):
        try:
            yield raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ConfigError(f"{name}, line {lineno}: byte {raw[exc.start:exc.start + 1]!r} is not UTF-8 text; a "
                              f"signal file is a CSV of UTF-8 (or ASCII) text: save or export it so") from None


def _read_header(path, name):
    """The CSV's header → ``(columns, {column: position}, the current columns found)``."""
    try:
        with open(path, encoding="utf-8") as fh:
            header_line = fh.readline()
    except UnicodeDecodeError:
        raise ConfigError(f"{name}: not a CSV text file (not UTF-8 text); expected a header row {_LAYOUTS}") from None
    except OSError as exc:
        raise ConfigError(f"signal file {name!r} cannot be read: {exc.strerror}") from None
    if "\x00" in header_line or not header_line.strip():
        raise ConfigError(f"{name}: not a CSV file (empty or binary first line); expected a header row {_LAYOUTS}")
    header = [h.strip().strip('"').lstrip("#").strip() for h in header_line.strip().split(",")]
    if len(header) < 2:
        raise ConfigError(f"{name}: header {header_line.strip()[:60]!r} is not a comma-separated list of columns; "
                          f"expected {_LAYOUTS}")
    index = {h: j for j, h in enumerate(header)}
    if "t" not in index:
        raise ConfigError(f"{name}: no time column 't' in the header {header[:6]}; expected {_LAYOUTS}")
    if all(c in index for c in ALPHA_BETA_COLUMNS):
        return header, index, ALPHA_BETA_COLUMNS
    if all(c in index for c in PHASE_COLUMNS):
        return header, index, PHASE_COLUMNS
    have = [c for c in PHASE_COLUMNS + ALPHA_BETA_COLUMNS if c in index]
    missing = ([c for c in ALPHA_BETA_COLUMNS if c not in index] if any(c in index for c in ALPHA_BETA_COLUMNS)
               else [c for c in PHASE_COLUMNS if c not in index])
    raise ConfigError(f"{name}: missing current column(s) {', '.join(missing)} (found {have or 'none'}); "
                      f"expected {_LAYOUTS}")


def _is_float(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


def check_time(t, source="signals"):
    """Refuse a time column that does not increase or does not lie on a uniform grid (to 1 % of the step).
    Returns the grid's step [s]."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < MIN_SAMPLES:
        raise ConfigError(f"{source}: {t.size} samples; the detector needs at least {MIN_SAMPLES}")
    if not np.all(np.isfinite(t)):
        j = int(np.argmax(~np.isfinite(t)))
        raise ConfigError(f"{source}, line {j + 2}, column 't': {float(t[j])!r}; every time must be a finite number")
    dt = np.diff(t)
    if np.any(dt <= 0):
        j = int(np.argmax(dt <= 0))
        raise ConfigError(f"{source}, line {j + 3}, column 't': t = {float(t[j + 1])!r} after t = {float(t[j])!r}; "
                          f"the time column must increase strictly")
    k = np.arange(t.size, dtype=float)
    step, start = np.polyfit(k, t - t[0], 1)  # the least-squares grid: a logger clock's drift is no error
    dev = np.abs(t - t[0] - (start + step * k))
    j = int(np.argmax(dev))
    if dev[j] > GRID_TOLERANCE * step:
        raise ConfigError(f"{source}, line {j + 2}, column 't': t = {float(t[j])!r} is {dev[j] / step:.3g} steps off "
                          f"the uniform grid of step {step:.6g} s; the samples must be uniform (allowed: "
                          f"{100 * GRID_TOLERANCE:g} % of the step); resample the record first")
    return float(step)


def _samples(name, x, source):
    """``x`` as a 1-D float array; a str, None, a table or a matrix refused by name (``np.asarray`` read a str
    as a ValueError and None as one NaN)."""
    if x is None or isinstance(x, (str, bytes, dict)):
        raise ConfigTypeError(f"{source}: {name} = {x!r:.40} (a {type(x).__name__}): must be a 1-D array of numbers "
                              f"(one per sample)")
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ConfigTypeError(f"{source}: {name} = {x!r:.40}: must be a 1-D array of numbers (one per sample)") from None
    if a.ndim != 1:
        raise ConfigError(f"{source}: {name} has shape {a.shape}: must be a 1-D array, one value per sample")
    return a


def as_signals(t, i_alpha, i_beta, omega=None, source="signals"):
    """The signals as float arrays, refused (:class:`models.ConfigError`) unless each has ``t``'s shape and holds
    only finite values. Returns ``(t, i_alpha, i_beta, omega or None)``; the time grid is :func:`check_time`'s."""
    t, i_alpha, i_beta = _samples("t", t, source), _samples("i_alpha", i_alpha, source), _samples("i_beta", i_beta, source)
    omega = None if omega is None else _samples("omega", omega, source)
    for nm, arr in (("i_alpha", i_alpha), ("i_beta", i_beta)) + ((("omega", omega),) if omega is not None else ()):
        if arr.shape != t.shape:
            raise ConfigError(f"{source}: {nm} has {arr.size} samples, t has {t.size}")
        if not np.all(np.isfinite(arr)):
            j = int(np.argmax(~np.isfinite(arr)))
            raise ConfigError(f"{source}: {nm} holds NaN or infinite values, first at sample {j}")
    return t, i_alpha, i_beta, omega


def supply_phase(t, i_alpha, i_beta, smooth_s):
    """The fundamental's smoothed phase Θ [rad] and instantaneous frequency f_e(t) [Hz] per sample (module
    docstring, "The supply's phase over time"), with the kernel ``smooth_s`` [s] long; ``(None, None)`` where
    the current vector comes near 0 (its angle is undefined there). f_e is signed: negative for a negative
    rotation."""
    t = np.asarray(t, dtype=float)
    mag = np.hypot(i_alpha, i_beta)
    if not np.all(mag > 0.1 * max(float(np.mean(mag)), 1e-300)):
        return None, None
    theta = np.unwrap(np.arctan2(i_beta, i_alpha))
    fs = (t.size - 1) / (t[-1] - t[0])
    n = max(3, int(round(smooth_s * fs)) | 1)  # odd, so the kernel is centred on a sample
    kernel = np.hanning(n + 2)[1:-1]
    kernel /= kernel.sum()
    m = min(n, t.size)
    k = np.arange(m, dtype=float)
    head = np.polyval(np.polyfit(k, theta[:m], 1), np.arange(-(n // 2), 0, dtype=float))
    tail = np.polyval(np.polyfit(k, theta[-m:], 1), m + np.arange(n // 2, dtype=float))
    smooth = np.convolve(np.concatenate((head, theta, tail)), kernel, mode="valid")
    return smooth, np.gradient(smooth, t) / (2.0 * math.pi)


def demodulate(t, i_alpha, i_beta, omega=None, phase=None):
    """The dimensionless demodulated channels (module docstring) → ``{channel: samples}``; a channel is left
    out where it is undefined (no current, the current vector through 0, no or zero speed). ``phase``: the
    smoothed phase Θ of :func:`supply_phase` (the angle channel is θ − Θ); None: θ less its least-squares line."""
    out = {}
    mag = np.hypot(i_alpha, i_beta)
    mean = float(np.mean(mag))
    if mean > 0:
        out["stator_current_magnitude"] = mag / mean - 1.0
        if np.all(mag > 0.1 * mean):  # the angle is only defined while the current vector stays away from 0
            theta = np.unwrap(np.arctan2(i_beta, i_alpha))
            ref = np.polyval(np.polyfit(t - t[0], theta, 1), t - t[0]) if phase is None else phase
            out["stator_current_angle"] = theta - ref
    if omega is not None:
        w = float(np.mean(omega))
        if w != 0 and np.all(np.isfinite(omega)):
            out["rotor_speed"] = omega / w - 1.0
    return out
