"""The detector's settings (:class:`Settings`, resolved on one record's sample rate, refusing what the record
cannot resolve), the band given as a pair or as ``"LO:HI"`` text, and the band from a config's modes."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...parameters import ConfigError, ConfigTypeError


#: periods of the band's lowest frequency one analysis window must hold (the Hann main lobe is 2/window wide;
#: the frames' mean and linear trend are removed, so a slower line cannot be told from them)
MIN_PERIODS_PER_WINDOW = 2.0


@dataclass(frozen=True)
class Settings:
    """The detector's settings (:func:`detect`'s table) resolved on one record's sample rate."""

    fs: float                 # sample rate [Hz]
    t0: float                 # the record's start [s]
    band: tuple               # (lo, hi) [Hz]
    window_s: float           # STFT window [s]
    zero_pad: int             # FFT length / window length
    n_win: int                # STFT window [samples]
    hop: int                  # STFT hop [samples]
    nfft: int                 # FFT length [samples]
    resolution_Hz: float      # fs/n_win, the window's resolution width
    df: float                 # the zero-padded bin [Hz]
    guard_Hz: float           # half-width of an exclusion around a stationary supply line
    record_lobe_Hz: float     # 2/T_rec, the whole record's Hann main lobe half-width
    frames_per_window: int    # frames in one window's time
    onset_frames: int         # frames in 2·window_s: the above-threshold run that marks the onset
    threshold_dB: float
    fit_threshold_dB: float
    present_threshold: float
    min_floor: float
    exclude_supply_harmonics: bool
    frame_correlation: tuple = ()  # r(k): the correlation of a frame's noise with the frame k hops later

    @classmethod
    def for_record(cls, t, fs, band, *, window_s, hop_fraction, zero_pad, threshold_dB, fit_threshold_dB,
                   present_threshold, exclude_supply_harmonics, guard_Hz, min_floor, source):
        """The settings on the record ``t`` [s] of sample rate ``fs`` [Hz]; refuses a band the record cannot
        resolve and a record shorter than 4 windows (:class:`models.ConfigError`)."""
        duration = t[-1] - t[0]
        lo, hi = _band_pair(band)
        if not (math.isfinite(window_s) and window_s > 0):
            raise ConfigError(f"window {window_s!r} s: the analysis window must be a positive number of seconds")
        if not (0.0 <= lo < hi):
            raise ConfigError(f"band {lo:g}:{hi:g} Hz: needs 0 <= LO < HI")
        if hi > 0.5 * fs:
            raise ConfigError(f"band {lo:g}:{hi:g} Hz: HI above the Nyquist frequency {0.5 * fs:g} Hz of {source} "
                              f"(sample rate {fs:g} Hz from its time column)")
        if hi - lo < 4.0 / window_s:
            raise ConfigError(f"band {lo:g}:{hi:g} Hz: narrower than 4 resolution widths ({4.0 / window_s:g} Hz) "
                              f"of the {window_s:g} s window; the noise floor needs bins around the line")
        if lo * window_s < MIN_PERIODS_PER_WINDOW:
            raise ConfigError(f"band {lo:g}:{hi:g} Hz: a {window_s:g} s analysis window holds "
                              f"{lo * window_s:.3g} periods of its lowest frequency {lo:g} Hz; it needs at least "
                              f"{MIN_PERIODS_PER_WINDOW:g} (LO >= {MIN_PERIODS_PER_WINDOW / window_s:g} Hz at this "
                              f"window), or a window of at least {MIN_PERIODS_PER_WINDOW / max(lo, 1e-300):.3g} s")
        n_win = int(round(window_s * fs))
        if duration < 4 * window_s or n_win < 16:
            raise ConfigError(f"{source}: the record is {duration:.4g} s at {fs:g} Hz, {duration * lo:.3g} periods "
                              f"of the band's lowest frequency {lo:g} Hz; the detector needs at least 4 analysis "
                              f"windows of {window_s:g} s ({4 * window_s:g} s, "
                              f"{4 * window_s * lo:.3g} periods) and 16 samples per window")
        hop = max(1, int(round(hop_fraction * n_win)))
        w = np.hanning(n_win)
        corr = tuple(float(np.dot(w[:n_win - k * hop], w[k * hop:]) / np.dot(w, w))
                     for k in range(0, (n_win - 1) // hop + 1))
        resolution = fs / n_win
        return cls(fs=fs, t0=float(t[0]), band=(lo, hi), window_s=window_s,
                   zero_pad=int(zero_pad), n_win=n_win, hop=hop, nfft=int(zero_pad) * n_win,
                   resolution_Hz=resolution, df=fs / (int(zero_pad) * n_win),
                   guard_Hz=2.0 * resolution if guard_Hz is None else float(guard_Hz),
                   record_lobe_Hz=2.0 / (t.size / fs), frames_per_window=max(2, int(round(n_win / hop))),
                   onset_frames=max(2, int(round(2 * n_win / hop))), threshold_dB=float(threshold_dB),
                   fit_threshold_dB=float(fit_threshold_dB), present_threshold=float(present_threshold),
                   min_floor=float(min_floor), exclude_supply_harmonics=bool(exclude_supply_harmonics),
                   frame_correlation=corr)


def band_from_config(params, margin=0.2):
    """A band around the drivetrain's oscillatory mechanical modes (``models.analysis.stability.modes``): from
    (1 − margin)·lowest to (1 + margin)·highest of the axle, drivetrain-symmetric and clutch modes.
    Returns ``((lo, hi), modes)`` with ``modes`` a list of (name, frequency_Hz, growth_rate_1_per_s)."""
    from .. import stability as st
    mode_list = st.modes(params)
    mech = [(m.name, m.frequency_Hz, m.growth_rate) for m in mode_list
            if m.name.startswith(("axle", "drivetrain", "clutch")) and m.frequency_Hz > 0]
    if not mech:
        raise ConfigError("the config's drivetrain has no oscillatory mechanical mode to set the band from")
    fs_ = [m[1] for m in mech]
    return ((1.0 - margin) * min(fs_), (1.0 + margin) * max(fs_)), mech


def _band_pair(band):
    """``band`` given to :func:`detect` as a pair of numbers [Hz] → (lo, hi); a string or anything else refused."""
    if (isinstance(band, (str, bytes)) or not hasattr(band, "__len__") or len(band) != 2
            or not all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) for v in band)):
        hint = " (for \"LO:HI\" text use parse_band)" if isinstance(band, str) else ""
        raise ConfigTypeError(f"detect(band={band!r:.60}): a {type(band).__name__}; must be a pair of numbers "
                              f"(lo, hi) in Hz, e.g. (20.0, 400.0){hint}")
    return float(band[0]), float(band[1])


def parse_band(text):
    """``"LO:HI"`` [Hz] → (lo, hi)."""
    try:
        lo, hi = (float(v) for v in text.split(":"))
    except ValueError:
        raise ConfigError(f"--band {text!r}: expected LO:HI in Hz, e.g. 20:400") from None
    if not (0 <= lo < hi and math.isfinite(hi)):
        raise ConfigError(f"--band {text!r}: needs 0 <= LO < HI")
    return lo, hi


#: ``detect``'s numeric settings: (the test, what is allowed) of each, checked before any work on the record.
_SETTING_RULES = {
    "window_s": (lambda v: v > 0, "a number > 0 [s]"),
    "hop_fraction": (lambda v: 0 < v <= 1, "a number in (0, 1]"),
    "zero_pad": (lambda v: v >= 1 and float(v).is_integer(), "a whole number >= 1"),
    "threshold_dB": (lambda v: True, "a finite number [dB]"),
    "fit_threshold_dB": (lambda v: True, "a finite number [dB]"),
    "present_threshold": (lambda v: 0 <= v <= 1, "a number in [0, 1]"),
    "min_floor": (lambda v: v > 0, "a number > 0"),
    "guard_Hz": (lambda v: v >= 0, "a number >= 0 [Hz], or None (2/window)"),
}


def check_settings(**settings) -> None:
    """Refuse, by name, a ``detect`` setting that is not a finite number within what is allowed (a str, a bool, NaN,
    a zero window or hop), and an ``exclude_supply_harmonics`` that is not a bool, before any work on the record."""
    from ...parameters.errors import check_flag
    check_flag("detect", "exclude_supply_harmonics", settings.pop("exclude_supply_harmonics"))
    for name, value in settings.items():
        if name == "guard_Hz" and value is None:
            continue
        test, allowed = _SETTING_RULES[name]
        number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
        if not number or not math.isfinite(float(value)) or not test(float(value)):
            raise ConfigTypeError(f"detect({name}={value!r:.40}): must be {allowed}")
