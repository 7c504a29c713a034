"""Detection: each channel's line, its onset, growth and confidence, the edge candidates, and the verdict.

:func:`detect` runs, per demodulated channel (``signals``): the supply-line test and subtraction, the STFT, the
floor and the line track (``spectral``); then here the line's figures, the edge-candidate resolution, and the
choice of the channel with the highest ``confidence`` (ties: the higher SNR). The record types are in ``report``.

Edge candidates (:func:`_resolve`)
    A line whose A²-weighted frequency lies within one bin df = 1/(zero_pad·window_s) of an exclusion's bound or
    of the band's bound, or inside an exclusion, or whose peak is pinned there (in half or more of its A²-weighted
    frames the tracked bin borders an excluded bin or the band's end and the spectrum still rises across the
    border, so its maximum lies outside the searched bins), is not reported at that frequency:
      - at an exclusion: the search is repeated with that exclusion lifted (its stationary line is already
        subtracted). If the new line lies off every edge and more than 2/T_rec from k·f_e (outside the main lobe
        of the coherent estimate, so it is not the subtraction's residual), it is the result and
        ``resolution`` says so;
      - otherwise, and at a band edge: ``frequency_Hz`` is null (``frequency_resolved`` false), ``present`` is
        kept, the confidence is multiplied by C_freq = 0.5 (``UNRESOLVED_FACTOR``), and ``resolution`` in
        detection-details.json explains where the peak sat and why.

Supply tracking (issue 22)
    Θ(t) and f_e(t) from the current's phase (``signals.supply_phase``); the supply lines are demodulated by
    k·Θ(t), subtracted, and excluded per frame at k·f_e(frame) ± guard (``spectral``). A line that is no
    growing finding is masked and the search repeated, up to :data:`MAX_CANDIDATES` lines per channel
    (:func:`_analyse_channel`); a line sitting on k·f_e(frame) is a supply harmonic (:func:`_follows_supply`).

Onset, growth rate, frequency (``growth``: :func:`_onset_frame`, :func:`_growth_fit`, :func:`_onset_time`)
    The onset frame, the growth segment and its two-pass fit, the interval and the onset time: ``growth``'s
    docstring. ``frequency_Hz``: the mean of the tracked frequencies over above-threshold frames, weighted by A².

Confidence and verdict (:func:`_confidence`, :func:`_verdict`, :func:`_label`)
    confidence = C_snr · C_persist · C_sustain · C_growth, each in [0, 1]:
        C_snr     = clip((SNR_dB − threshold_dB)/10 dB, 0, 1), SNR_dB = 20 log10(max A / floor);
        C_persist = the fraction of frames from the onset frame to the end that are above threshold;
        C_sustain = clip((12 dB − drop_dB)/6 dB, 0, 1), drop_dB = 20 log10(max A / A_end), A_end the median
                    A over the last window: a line that has decayed by more than 12 dB is a stable mode ringing
                    out, not a self-excited vibration;
        C_growth  = 1 if the growth was fitted on a growth segment and its interval lies above 0, and the line
                    is no supply harmonic; else 0 (issue 22: ``present`` requires growth).
    present = confidence ≥ ``present_threshold`` (0.5), verdict "growing"; otherwise "steady" (line confidence
    C_snr·C_persist·C_sustain ≥ 0.5), "supply_harmonic", "decaying" or "none". For an unresolved edge candidate
    (above) ``present`` is decided on this product and the reported confidence is 0.5 times it
    (``confidence_parts["frequency"]``).
"""
from __future__ import annotations

import math

import numpy as np

from ...parameters import ConfigError, ConfigTypeError
from .growth import (CONFIDENCE_LEVEL, CURVATURE_Z, GrowthFit, _correlation, _envelope_fit, _gls, _growth_fit,
                     _onset_frame, _onset_time, _straight_part, _t_quantile)
from .report import ChannelResult, Confidence, Detection, Spectrogram, json_clean
from .settings import MIN_PERIODS_PER_WINDOW, Settings, _band_pair, band_from_config, check_settings, parse_band
from .signals import CHANNELS, as_signals, check_time, demodulate, supply_phase
from .spectral import allowed_cells, detrended_frames, edge, noise_floor, stft, subtract_lines, supply_frequency, supply_lines, \
    track_line

# Its parts: the settings and the band (``settings``), a line's growth (``growth``); every name this module
# defined stays importable from here.

#: confidence factor of a line whose frequency is unresolved (pinned at an exclusion or band edge)
UNRESOLVED_FACTOR = 0.5
#: lines searched per channel: a steady line that wins the frame vote is masked and the search repeated, so a
#: later, growing line is not hidden behind it
MAX_CANDIDATES = 3


def detect(t, i_alpha, i_beta, omega=None, band=(20.0, 400.0), *, window_s=0.25, hop_fraction=0.125,
           zero_pad=4, threshold_dB=12.0, fit_threshold_dB=6.0, present_threshold=0.5,
           exclude_supply_harmonics=True, guard_Hz=None, min_floor=1e-7, channels=None, source="signals") -> Detection:
    """Detect a self-excited vibration line in the band ``band`` [Hz] (method: the rooms' docstrings, docs/detect.md).

    ``t`` [s] uniform, ``i_alpha``, ``i_beta`` [A] (any scale), ``omega`` [rad/s] optional rotor speed.
    Returns the channel with the highest confidence; ``Detection.channels`` holds each channel's result.

    ========================  ====  ========  ==============================================================
    name                      unit  default   description and source
    ========================  ====  ========  ==============================================================
    band                      Hz    20, 400   search band: the drivetrain's modes are 150-220 Hz (MODEL-NOTES)
    window_s                  s     0.25      STFT window: 4 Hz separates the axle (148) and the
                                              drivetrain-symmetric (160) modes; e^1 of growth at 4 1/s
    hop_fraction              –     1/8       hop as a fraction of the window
    zero_pad                  –     4         FFT length / window length (finer bins for the peak search)
    threshold_dB              dB    12        line over the floor; noise alone: P ≈ 1e-7 per cell
    fit_threshold_dB          dB    6         lowest frames the growth fit uses (weighted by (A/floor)²)
    present_threshold         –     0.5       confidence needed for ``present``
    exclude_supply_harmonics  –     True      test k·f_e for a stationary line; subtract and exclude it
                                              ± guard where present (False: no test, nothing excluded)
    guard_Hz                  Hz    2/window  half-width of the exclusions: the Hann main lobe
    min_floor                 –     1e-7      lowest floor [channel unit, relative to the carrier] (noise-free input)
    channels                  –     all       restrict to some of :data:`CHANNELS`
    source                    –     –         name used in error messages (the file)
    ========================  ====  ========  ==============================================================
    """
    _band_pair(band)  # the arguments' types before any work on the record
    check_settings(window_s=window_s, hop_fraction=hop_fraction, zero_pad=zero_pad, threshold_dB=threshold_dB,
                   fit_threshold_dB=fit_threshold_dB, present_threshold=present_threshold,
                   exclude_supply_harmonics=exclude_supply_harmonics, guard_Hz=guard_Hz, min_floor=min_floor)
    if channels is not None and (isinstance(channels, (str, bytes)) or not hasattr(channels, "__iter__")):
        raise ConfigTypeError(f"detect(channels={channels!r:.60}): a {type(channels).__name__}; must be a list of "
                              f"channel names from {', '.join(CHANNELS)}, or None (all)")
    t, i_alpha, i_beta, omega = as_signals(t, i_alpha, i_beta, omega, source)
    fs = 1.0 / check_time(t, source)
    s = Settings.for_record(t, fs, band, window_s=window_s, hop_fraction=hop_fraction, zero_pad=zero_pad,
                            threshold_dB=threshold_dB, fit_threshold_dB=fit_threshold_dB,
                            present_threshold=present_threshold, exclude_supply_harmonics=exclude_supply_harmonics,
                            guard_Hz=guard_Hz, min_floor=min_floor, source=source)
    fe = supply_frequency(t, i_alpha, i_beta)
    phase, fe_t = supply_phase(t, i_alpha, i_beta, s.window_s)
    signals = _select(demodulate(t, i_alpha, i_beta, omega, phase), channels, source)
    with_harmonics = s.exclude_supply_harmonics and phase is not None and math.isfinite(fe) and fe > 0
    n_frames = (t.size - s.n_win) // s.hop + 1
    centres = np.arange(n_frames) * s.hop + (s.n_win - 1) // 2
    supply = (phase, np.abs(fe_t), np.abs(fe_t[centres])) if with_harmonics else None
    results, specs = {}, {}
    for name, x in signals.items():
        results[name], specs[name] = _channel(name, x, s, supply)
    fe_range = (float(np.min(supply[2])), float(np.max(supply[2]))) if supply else (math.nan, math.nan)
    return _decide(results, specs, s, fe, with_harmonics, fe_range)


def _select(signals, channels, source):
    """The demodulated ``signals`` restricted to ``channels`` (None: all); refuses an unknown or empty choice."""
    if channels is not None:
        unknown = set(channels) - set(CHANNELS)
        if unknown:
            raise ConfigError(f"channels {sorted(unknown)}: allowed {', '.join(CHANNELS)}")
        signals = {k: v for k, v in signals.items() if k in channels}
    if not signals:
        raise ConfigError(f"{source}: no usable channel (the stator current is zero and no rotor speed given)")
    return signals


def _channel(name, x, s, supply):
    """One channel's result: its stationary supply lines at k·f_e(t) subtracted and excluded frame by frame
    (``supply``: (Θ per sample, |f_e| per sample, |f_e| per frame), None: no test), its line analysed and, at an
    edge, resolved → (ChannelResult, Spectrogram)."""
    lines = []
    if supply is not None:
        phase, fe_t, _ = supply
        lines = supply_lines(x, s.fs, phase, fe_t, s.band, s.guard_Hz, n_win=s.n_win, threshold_dB=s.threshold_dB,
                             min_floor=s.min_floor)
        x = subtract_lines(x, phase, lines)
    fe_frames = supply[2] if supply is not None else None
    r, sp = _analyse_channel(name, x, s, lines, fe_frames)
    r, sp = _resolve(name, x, s, lines, fe_frames, r, sp)
    r.excluded_Hz = list(sp.excluded)
    r.supply_lines = [ln for ln in lines if ln.stationary or ln.snr_dB >= s.threshold_dB]
    return r, sp


def _analyse_channel(name, x, s, lines, fe_frames):
    """One channel's line with the cells of the stationary ``lines`` left out → (ChannelResult, Spectrogram).
    A line that is no growing finding is masked and the search repeated, up to :data:`MAX_CANDIDATES` lines:
    a supply harmonic at k·f_e(frame) ± guard frame by frame (as a stationary one), any other line over its
    tracked frequency span ± guard (the Hann main lobe: a narrower mask leaves its skirt as the next line). A
    later line whose peak is pinned at a mask (its A²-weighted frames mostly at a masked bin's border) is that
    skirt, not a finding. The growing one is reported if there is one, else the first; the others are listed
    in ``other_lines``."""
    window = np.hanning(s.n_win)
    f, a = stft(x, s.fs, window, s.hop, s.nfft, s.band)
    t_frames = s.t0 + (np.arange(a.shape[0]) * s.hop + 0.5 * (s.n_win - 1)) / s.fs
    if fe_frames is None:
        fe_frames = np.zeros(a.shape[0])
    excluded = [tuple(ln.excluded_Hz) for ln in lines if ln.stationary]
    masked, orders, found = [], [], []
    for j in range(MAX_CANDIDATES):
        allowed = allowed_cells(f, fe_frames, lines, masked, orders, s.guard_Hz)
        res, spec, span = _line(name, x, s, f, a, t_frames, window, allowed, excluded, fe_frames)
        if j > 0 and res.present and res.pinned_fraction >= 0.5:
            res.present, res.verdict, res.confidence = False, "none", 0.0
        found.append((res, spec))
        if res.present or span is None:
            break
        if res.supply_harmonic:
            orders.append(res.supply_harmonic)
        else:
            masked.append((span[0] - s.guard_Hz, span[1] + s.guard_Hz))
    pick = next((k for k, (r, _) in enumerate(found) if r.present), 0)
    res, spec = found[pick]
    res.other_lines = [_summary(r) for k, (r, _) in enumerate(found) if k != pick and math.isfinite(r.frequency_Hz)]
    return res, spec


def _summary(r):
    """A line's figures as listed under ``other_lines``."""
    return {"frequency_Hz": r.frequency_Hz, "verdict": r.verdict, "growth_rate_1_per_s": r.growth_rate_1_per_s,
            "growth_rate_interval_1_per_s": r.growth_rate_interval_1_per_s, "snr_dB": r.snr_dB,
            "onset_s": r.onset_s}


def _line(name, x, s, f, a, t_frames, window, allowed, excluded, fe_frames):
    """The strongest line of the spectrum ``a`` over its ``allowed`` cells, with its figures → (ChannelResult,
    Spectrogram, the tracked frequency span or None). ``fe_frames``: the tracked |f_e| per frame (0: none)."""
    floor = noise_floor(a, allowed, s.min_floor)
    res = ChannelResult(signal=name, noise_floor=float(np.median(floor)))
    spec = Spectrogram(name, t_frames, f, a, floor, excluded, np.full(a.shape[0], math.nan),
                       10.0 ** (s.threshold_dB / 20.0) * float(np.median(floor)), None)
    track = track_line(a, f, floor, allowed, s.threshold_dB, s.resolution_Hz)
    if track is None:
        return res, spec, None
    A, above = track.amplitude, track.above
    spec.track_amplitude = np.where(above, A, math.nan)
    j_on = _onset_frame(above, s.onset_frames)
    if j_on is None:
        return res, spec, None
    after = np.arange(above.size) >= j_on
    sel = above & after
    A_max = float(A[sel].max())
    fit = _growth_fit(A, A_max, floor, sel, j_on, t_frames, window, s, _read_at_track(x, window, track, sel, s))
    onset = _onset_time(fit, j_on, t_frames, spec.threshold_amplitude, x.size, s)
    w2 = np.where(sel, A ** 2, 0.0)
    snr_dB = 20.0 * math.log10(max(A_max, 1e-300) / float(np.median(floor)))
    parts = _confidence(A, sel, after, A_max, snr_dB, fit, s)
    spec.fit = (fit.b, fit.sigma, fit.G, float(fit.t.min()), float(fit.t.max())) if fit.t.size >= 2 else None
    res.frequency_Hz = float(np.sum(w2 * track.f_track) / np.sum(w2))
    res.onset_s = float(onset)
    res.growth_rate_1_per_s = fit.sigma
    res.growth_rate_stderr_1_per_s = fit.stderr
    res.growth_rate_interval_1_per_s = fit.interval
    res.growth_fit_frames = int(fit.t.size)
    res.growth_fit_effective_frames = fit.n_eff
    res.supply_harmonic = _follows_supply(track.f_track, w2, fe_frames, s)
    if res.supply_harmonic:
        parts.growth = 0.0
    res.line_confidence = parts.snr * parts.persistence * parts.sustain
    res.confidence = res.line_confidence * parts.growth
    res.present = _verdict(res.confidence, s)
    res.confidence_parts = parts
    res.verdict = _label(res, fit, s)
    res.snr_dB = snr_dB
    res.line_amplitude = A_max
    res.pinned_fraction = float(np.sum(w2 * track.pinned) / np.sum(w2))
    res.growth_fit_s = (float(fit.t.min()), float(fit.t.max())) if fit.t.size else (math.nan, math.nan)
    f_sel = track.f_track[sel]
    return res, spec, (float(f_sel.min()), float(f_sel.max()))


def _read_at_track(x, window, track, sel, s):
    """The spectrum's amplitude a per frame read at the line's smoothed frequency, not at each frame's own
    peak: a straight line through the tracked frequencies of the frames ``sel`` (least squares, weighted by
    the amplitude), the frame's Fourier sum evaluated at exactly that frequency (a bin's quantization, up to
    0.07 dB on the Hann main lobe, is larger than the noise of a strong frame); no noise correction
    (E a² = A² + floor², which the envelope fit models). Maximising over bins biases a low-SNR frame upwards
    (the largest of several noisy bins), and that bias flattens a growth fit."""
    t = np.arange(track.amplitude.size, dtype=float)
    w = np.where(sel, track.amplitude, 0.0)
    if np.count_nonzero(w) >= 2 and np.ptp(t[w > 0]) > 0:
        f_hat = np.polyval(np.polyfit(t[w > 0], track.f_track[w > 0], 1, w=w[w > 0]), t)
    else:
        f_hat = np.full(t.size, float(np.sum(w * track.f_track) / max(np.sum(w), 1e-300)))
    frames = detrended_frames(x, s.n_win, s.hop)[:t.size]
    n = np.arange(s.n_win) / s.fs
    X = np.einsum("jn,jn->j", frames * window, np.exp(-2j * math.pi * f_hat[:, None] * n[None, :]))
    return 2.0 * np.abs(X) / window.sum()


def _follows_supply(f_track, w2, fe_frames, s):
    """The order k if the tracked line sits on k·f_e(frame) of the tracked supply, else 0: the A²-weighted
    median of its frames' offsets |f_track − k·f_e(frame)| within the record's main lobe 2/T_rec (a line nearer
    than that cannot be told from the harmonic over the record). Such a line is a supply harmonic whose
    amplitude or phase changed (a load step changes a harmonic's ratio to the carrier and its phase to the
    current's), or one drifting through the tracked bins (its amplitude then rises and falls with the drift,
    not with a vibration), whatever its growth."""
    total = float(np.sum(w2))
    if not np.any(fe_frames > 0) or not total > 0:
        return 0
    fe_mean = float(np.sum(w2 * fe_frames) / total)
    k = int(round(float(np.sum(w2 * f_track)) / total / fe_mean))
    if k < 1:
        return 0
    off = np.abs(f_track - k * fe_frames)
    order = np.argsort(off)
    median = float(off[order][np.searchsorted(np.cumsum(w2[order]), 0.5 * total)])
    return k if median <= s.record_lobe_Hz else 0


def _label(res, fit, s):
    """The verdict's label: "growing" (``present``: a self-excited vibration), "steady" (a sustained line, as
    strong as a finding, whose growth from the floor is not established), "decaying" (a line that falls by 6 dB
    or more from its maximum, its growth interval below 0: a stable mode ringing out), or "none"."""
    if res.present:
        return "growing"
    if res.supply_harmonic:
        return "supply_harmonic"
    if res.line_confidence >= s.present_threshold:
        return "steady"
    parts = res.confidence_parts
    if parts is not None and parts.drop_dB >= 6.0 and fit.interval[1] < 0:
        return "decaying"
    return "none"


def _confidence(A, sel, after, A_max, snr_dB, fit, s):
    """The confidence's factors of a line (module docstring, "Confidence and verdict")."""
    c_snr = min(max((snr_dB - s.threshold_dB) / 10.0, 0.0), 1.0)
    c_persist = float(np.count_nonzero(sel)) / float(np.count_nonzero(after))
    tail = A[-s.frames_per_window:]
    A_end = float(np.median(tail))
    drop_dB = 20.0 * math.log10(A_max / A_end) if A_end > 0 else math.inf
    c_sustain = min(max((12.0 - drop_dB) / 6.0, 0.0), 1.0)
    c_growth = 1.0 if fit.on_growth_segment and fit.interval[0] > 0 else 0.0
    return Confidence(snr=c_snr, persistence=c_persist, sustain=c_sustain, drop_dB=drop_dB, growth=c_growth)


def _verdict(confidence, s):
    """Whether a line of this confidence is a finding (``present``)."""
    return bool(confidence >= s.present_threshold)


def _resolve(name, x, s, lines, fe_frames, res, spec):
    """A candidate pinned at an exclusion or band edge is no finding at that frequency (module docstring,
    "Edge candidates"): lift the exclusion (its stationary line is already subtracted) and search again; accept
    the new line if it lies off every edge and more than 2/T_record from the lifted harmonic. Otherwise the
    frequency is unresolved: ``present`` stays, the confidence is halved and ``frequency_Hz`` is withheld."""
    f0 = res.frequency_Hz
    res.frequency_resolved = True
    res.resolution = ""
    if not math.isfinite(f0):
        return res, spec
    excluded = [tuple(ln.excluded_Hz) for ln in lines if ln.stationary]
    hit = edge(f0, res.pinned_fraction, excluded, s.band, s.df)
    if hit is None:
        return res, spec
    kind, where = hit
    lobe = s.record_lobe_Hz
    if kind == "exclusion":
        harmonic = next(ln for ln in lines if ln.excluded_Hz is not None and tuple(ln.excluded_Hz) == where)
        lifted = [ln for ln in lines if ln is not harmonic]
        r2, s2 = _analyse_channel(name, x, s, lifted, fe_frames)
        f2 = r2.frequency_Hz
        if (math.isfinite(f2) and edge(f2, r2.pinned_fraction, list(s2.excluded), s.band, s.df) is None
                and abs(f2 - harmonic.frequency_Hz) > lobe):
            r2.frequency_resolved = True
            r2.resolution = (f"the line's peak ({f0:.2f} Hz) lay at the edge of the exclusion {where[0]:.2f}-"
                             f"{where[1]:.2f} Hz of the stationary supply line {harmonic.k}*f_e; with that line "
                             f"subtracted and the exclusion lifted the line is at {f2:.2f} Hz, "
                             f"{abs(f2 - harmonic.frequency_Hz):.2f} Hz from {harmonic.frequency_Hz:.2f} Hz "
                             f"(more than the record's main lobe {lobe:.2f} Hz)")
            return r2, s2
        why = (f"the line's peak ({f0:.2f} Hz) lies at the edge of the exclusion {where[0]:.2f}-{where[1]:.2f} Hz "
               f"around the stationary supply line {harmonic.k}*f_e = {harmonic.frequency_Hz:.2f} Hz; with that "
               f"line subtracted and the exclusion lifted the search gave "
               + (f"{f2:.2f} Hz, " if math.isfinite(f2) else "no line, ")
               + f"which cannot be told from the supply line (within {lobe:.2f} Hz of it or at an "
               f"edge): the true line is somewhere in or near {where[0]:.2f}-{where[1]:.2f} Hz")
    else:
        why = (f"the line's peak ({f0:.2f} Hz) lies at the band edge {where:g} Hz: the line is probably outside the "
               f"band {s.band[0]:g}-{s.band[1]:g} Hz; widen --band")
    res.frequency_resolved = False
    res.resolution = why
    res.confidence_parts.frequency = UNRESOLVED_FACTOR
    res.confidence = float(res.confidence) * UNRESOLVED_FACTOR
    return res, spec


def _decide(results, specs, s, fe, with_harmonics, fe_range):
    """The verdict: the channel of the highest confidence (ties: the higher line confidence, then the higher
    SNR), its figures withheld unless ``present`` (and the frequency unless resolved) → :class:`Detection`."""
    best = max(results, key=lambda k: (results[k].confidence, results[k].line_confidence,
                                       np.nan_to_num(results[k].snr_dB, nan=-1e9)))
    r = results[best]
    # without a verdict the line's figures stay in ``candidate``: a noise frame or a decaying mode is no finding;
    # an unresolved frequency (a peak pinned at an edge) is withheld, the onset and growth of the line are kept
    figures = ("frequency_Hz", "onset_s", "growth_rate_1_per_s")
    shown = {k: getattr(r, k) for k in figures} if r.present else {k: math.nan for k in figures}
    if not r.frequency_resolved:
        shown["frequency_Hz"] = math.nan
    candidate = {k: getattr(r, k) for k in figures + ("snr_dB", "verdict", "growth_rate_interval_1_per_s")}
    interval = r.growth_rate_interval_1_per_s if r.present else (math.nan, math.nan)
    supply = [ln.to_dict() for ln in r.supply_lines]
    return Detection(present=r.present, frequency_Hz=shown["frequency_Hz"], onset_s=shown["onset_s"],
                     growth_rate_1_per_s=shown["growth_rate_1_per_s"], confidence=r.confidence, snr_dB=r.snr_dB,
                     band_Hz=s.band, signal=best, method=_method(best, r, s, fe, with_harmonics),
                     supply_frequency_Hz=fe, supply_frequency_range_Hz=fe_range, verdict=r.verdict,
                     growth_rate_interval_1_per_s=interval,
                     growth_rate_stderr_1_per_s=r.growth_rate_stderr_1_per_s if r.present else math.nan,
                     line_confidence=r.line_confidence, other_lines=json_clean(r.other_lines),
                     excluded_Hz=r.excluded_Hz, line_amplitude=r.line_amplitude,
                     noise_floor=r.noise_floor,
                     confidence_parts=r.confidence_parts.to_dict() if r.confidence_parts else {},
                     growth_fit_s=r.growth_fit_s, candidate=json_clean(candidate),
                     frequency_resolved=r.frequency_resolved, resolution=r.resolution,
                     supply_lines=json_clean(supply), channels={k: json_clean(v.to_dict()) for k, v in results.items()},
                     spectrogram=specs[best])


def _method(best, r, s, fe, with_harmonics):
    """The one-line account of the method in ``detection-details.json``."""
    lo, hi = s.band
    method = (f"STFT of the demodulated channel {best} (Hann {s.window_s:g} s, hop {s.hop / s.fs:.4g} s, zero-pad "
              f"x{s.zero_pad}), band {lo:g}-{hi:g} Hz, median noise floor, line threshold {s.threshold_dB:g} dB")
    if with_harmonics:
        stationary = [ln for ln in r.supply_lines if ln.stationary]
        method += (f"; supply phase tracked (f_e {fe:.3f} Hz mean), lines k*f_e(t) demodulated by k times that "
                   f"phase and tested for stationarity over the record; "
                   + (f"stationary ones (k = {', '.join(str(ln.k) for ln in stationary)}) subtracted and "
                      f"+-{s.guard_Hz:g} Hz of k*f_e(frame) excluded per frame" if stationary else "none stationary, nothing excluded"))
    if r.resolution:
        method += "; " + ("resolved: " if r.frequency_resolved else "frequency unresolved: ") + r.resolution
    return method
