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

Onset, growth rate, frequency (:func:`_onset_frame`, :func:`_growth_fit`, :func:`_onset_time`)
    Onset frame: the first frame of the first run of ``2·window_s`` worth of consecutive above-threshold frames
    (or of a run reaching the end of the record). Growth segment: from where the line first rises
    ``fit_threshold_dB`` (6 dB) above the floor (going back from the onset frame) to the first frame whose A
    reaches half the maximum, shortened from its top while ln A bends down significantly
    (:func:`_straight_part`). First pass: ln A against the frame-centre time, generalized least squares with
    var ln A = floor²/(2A²) and the frames' noise correlation r(k) (:func:`_gls`). Second pass
    (:func:`_envelope_fit`): the power a² read at the line's smoothed frequency (:func:`_read_at_track`) fitted
    by e^{2(b+σt)} + F², one floor F, by Gauss-Newton GLS from where the fitted envelope reaches the floor;
    free of the first pass's selection bias. ``growth_rate_1_per_s`` is σ with its standard error (scaled by
    max(1, χ²/ν)) and the :data:`CONFIDENCE_LEVEL` interval σ ± t·SE. If the segment holds fewer than one
    window's worth of frames (a line already saturated, or decaying), the first pass over all above-threshold
    frames from the onset. ``onset_s``: the time at which the fitted envelope e^(b + σt)/G(σ) equals the
    threshold amplitude A_thr = 10^(threshold_dB/20)·floor (floor: median over frames); G(σ) = Σw e^(στ)/Σw
    is the window's weighting of an exponential (1.016 for σ = 4 1/s). Without a growth fit (σ ≤ 0, or a
    crossing more than one window away from the onset frame) the onset is the onset frame's centre, or the
    record's start when the line is there from the first frame. ``frequency_Hz``: the mean of the tracked
    frequencies over above-threshold frames, weighted by A².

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
from dataclasses import dataclass

import numpy as np

from ...parameters import ConfigError, ConfigTypeError
from .report import ChannelResult, Confidence, Detection, Spectrogram, json_clean
from .signals import CHANNELS, as_signals, check_time, demodulate, supply_phase
from .spectral import allowed_cells, detrended_frames, edge, noise_floor, stft, subtract_lines, supply_frequency, supply_lines, \
    track_line

#: confidence factor of a line whose frequency is unresolved (pinned at an exclusion or band edge)
UNRESOLVED_FACTOR = 0.5
#: the two-sided level of the growth rate's interval
CONFIDENCE_LEVEL = 0.95
#: the standard normal quantile of a one-sided 2.3 % test: the saturation's bend of the log-envelope is
#: significant when its curvature is below −2 standard errors
CURVATURE_Z = 2.0
#: periods of the band's lowest frequency one analysis window must hold (the Hann main lobe is 2/window wide;
#: the frames' mean and linear trend are removed, so a slower line cannot be told from them)
MIN_PERIODS_PER_WINDOW = 2.0
#: lines searched per channel: a steady line that wins the frame vote is masked and the search repeated, so a
#: later, growing line is not hidden behind it
MAX_CANDIDATES = 3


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


def _onset_frame(above, need):
    """The onset frame: the start of the first run of ``need`` above-threshold frames (or of a run reaching the
    record's end), else of the longest run; None without any above-threshold frame."""
    m = np.concatenate(([False], above, [False])).astype(int)
    d = np.diff(m)
    starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]
    runs = list(zip(starts.tolist(), (ends - starts).tolist()))
    if not runs:
        return None
    qualifying = [start for start, length in runs if length >= need or start + length == above.size]
    return qualifying[0] if qualifying else max(runs, key=lambda r: r[1])[0]


@dataclass
class GrowthFit:
    """The fit ln A = b + σ·t over the frames ``t`` (module docstring, "Onset, growth rate, frequency")."""

    sigma: float              # growth rate σ [1/s]
    b: float                  # intercept of ln A
    G: float                  # the window's weighting of e^(στ)
    t: np.ndarray             # frame-centre times of the fitted frames [s]
    on_growth_segment: bool   # fitted on the growth segment (else: on all above-threshold frames from the onset)
    stderr: float = math.nan  # standard error of σ [1/s] (correlated frames, scaled by the misfit)
    interval: tuple = (math.nan, math.nan)  # the CONFIDENCE_LEVEL interval of σ [1/s]
    n_eff: float = math.nan   # the fitted frames' number of independent noise draws


def _t_quantile(p, nu):
    """Student's t quantile of probability ``p`` (0.95, 0.975 or 0.995) at ``nu`` degrees of freedom: the normal
    quantile z with the Cornish-Fisher terms in 1/ν (Abramowitz & Stegun 26.7.5), to 1 % for ν ≥ 3 and
    conservative (too wide) below."""
    z = {0.975: 1.959963984540054, 0.95: 1.6448536269514722, 0.995: 2.5758293035489004}[p]
    nu = max(float(nu), 1.0)
    return (z + (z ** 3 + z) / (4 * nu) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * nu ** 2)
            + (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / (384 * nu ** 3))


def _correlation(frames, corr):
    """The correlation matrix of the noise of the ``frames`` (indices): corr[|Δframe|], 0 beyond the window."""
    lag = np.abs(frames[:, None] - frames[None, :])
    r = np.asarray(corr)
    return np.where(lag < r.size, r[np.minimum(lag, r.size - 1)], 0.0)


def _gls(tt, y, sd, frames, corr, degree):
    """Generalized least squares of ``y`` on a polynomial of ``degree`` in ``tt``, the errors of standard
    deviation ``sd`` and correlation corr[|Δframe|] between frames → (coefficients, highest power first; their
    covariance scaled by max(1, χ²/(n − p)); n_eff)."""
    R = _correlation(frames, corr)
    cov = sd[:, None] * sd[None, :] * R + np.diag(1e-12 * sd ** 2)
    L = np.linalg.cholesky(cov)
    tc = tt - tt.mean()
    X = np.vander(tc, degree + 1)
    Xw, yw = np.linalg.solve(L, X), np.linalg.solve(L, y)
    beta, *_ = np.linalg.lstsq(Xw, yw, rcond=None)
    resid = yw - Xw @ beta
    n, p = y.size, degree + 1
    scale = max(1.0, float(resid @ resid) / (n - p)) if n > p else 1.0
    cov_beta = scale * np.linalg.inv(Xw.T @ Xw)
    n_eff = float(n * n / np.sum(R))  # the variance of a mean of n correlated draws is Σ R / n² of one
    if degree == 1:  # back to the intercept at t = 0
        beta = np.array([beta[0], beta[1] - beta[0] * tt.mean()])
    return beta, cov_beta, n_eff


def _growth_fit(A, A_max, floor, sel, j_on, t_frames, window, s, a_read):
    """The growth rate of the tracked amplitude ``A`` (maximum ``A_max`` over the frames ``sel``, from the onset
    frame ``j_on``) on its growth segment, with its interval (module docstring). ``a_read``: the spectrum read
    at the smoothed frequency (:func:`_read_at_track`), which the second pass fits."""
    j_max = int(np.argmax(np.where(sel, A, -1.0)))
    # growth segment: onset up to the first frame reaching half the maximum
    reach = np.nonzero(sel & (A >= 0.5 * A_max))[0]
    j_half = int(reach[0]) if reach.size else j_max
    # the growth fit reaches below the detection threshold, down to fit_threshold_dB, back to the start of the
    # onset run's rise
    fit_ok = (A / floor) ** 2 >= 10.0 ** (s.fit_threshold_dB / 10.0)
    j_fit = j_on
    while j_fit > 0 and fit_ok[j_fit - 1]:
        j_fit -= 1
    idx = np.arange(A.size)
    grow = fit_ok & (idx >= j_fit) & (idx < j_half) & (A > 0)
    on_growth_segment = np.count_nonzero(grow) >= s.frames_per_window
    frames = np.nonzero(grow if on_growth_segment else sel & (A > 0))[0]
    if on_growth_segment:
        frames = _straight_part(frames, A, floor, t_frames, s)
    stderr, interval, n_eff = math.nan, (math.nan, math.nan), math.nan
    if frames.size >= 3 and np.ptp(t_frames[frames]) > 0:
        # first pass: the frames' own peaks, weighted by their own amplitudes
        beta, cov, n_eff = _gls(t_frames[frames], np.log(A[frames]), floor[frames] / (math.sqrt(2.0) * A[frames]),
                                frames, s.frame_correlation, 1)
        if on_growth_segment and beta[0] > 0:
            beta, cov, n_eff, frames = _envelope_fit(a_read, floor, t_frames, (beta, cov, n_eff, frames), s)
        sigma, b = float(beta[0]), float(beta[1])
        stderr = math.sqrt(float(cov[0, 0]))
        half = _t_quantile(0.5 + 0.5 * CONFIDENCE_LEVEL, max(frames.size - 2.0, 1.0)) * stderr
        interval = (sigma - half, sigma + half)
    else:
        lA = np.log(A[frames])
        sigma, b = 0.0, float(lA.mean()) if lA.size else math.nan
    tt = t_frames[frames]
    tau = (np.arange(s.n_win) - 0.5 * (s.n_win - 1)) / s.fs
    G = float(np.sum(window * np.exp(sigma * tau)) / np.sum(window))
    return GrowthFit(sigma=sigma, b=b, G=G, t=tt, on_growth_segment=bool(on_growth_segment), stderr=stderr,
                     interval=interval, n_eff=n_eff)


def _envelope_fit(a_read, floor, t_frames, first, s):
    """The growth fit's second pass, free of the selection bias of the first (frames chosen by their own noisy
    amplitude, peaks maximised over bins): the power a² read at the smoothed frequency is fitted by its expectation μ = e^{2(b + σt)} + floor² (a line in complex Gaussian noise of E|N|² = floor²),
    by Gauss-Newton generalized least squares with var a² = 2A²·floor² + floor⁴ and the frames' correlation,
    over the frames from where the fitted envelope reaches the floor (0 dB, chosen by the fit, never by a
    frame's own value; at most two windows before the first pass's start) to the first pass's top.
    ``first``: the first pass's (β, covariance, n_eff, frames), returned where the iteration fails.
    Returns (β = (σ, b), the covariance of (σ, ·), n_eff, the frames)."""
    beta, frames = first[0], first[3]
    top, start0 = int(frames[-1]), int(frames[0])
    y = a_read ** 2
    # one floor for the fit: the per-frame median of ~n_bins/zero_pad independent bins scatters by ~7 %, which
    # moves the low frames' μ by more than their own noise; the floor of white noise does not change over a
    # few windows, so its median over the fitted span (± two windows) is the better estimate
    near = slice(max(start0 - 4 * s.frames_per_window, 0), top + 2 * s.frames_per_window + 1)
    floor = np.full(floor.shape, float(np.median(floor[near])))
    sig, b = float(beta[0]), float(beta[1])
    result, lo_prev = first, None
    for _ in range(4):  # outer: the frames from the current envelope's 0 dB crossing; inner: Gauss-Newton on them
        reach = np.nonzero(np.exp(2.0 * (b + sig * t_frames[:top + 1])) >= floor[:top + 1] ** 2)[0]
        lo = max(int(reach[0]) if reach.size else start0, start0 - 2 * s.frames_per_window, 0)
        if lo == lo_prev:
            break
        lo_prev, fr = lo, np.arange(lo, top + 1)
        if fr.size < s.frames_per_window:
            return first
        tt, f2 = t_frames[fr], floor[fr] ** 2
        tm = float(tt.mean())
        R = _correlation(fr, s.frame_correlation)
        bm = b + sig * tm  # the intercept at the mean time
        for _ in range(50):
            A2 = np.exp(2.0 * (bm + sig * (tt - tm)))
            J = np.column_stack((2.0 * A2 * (tt - tm), 2.0 * A2))  # dμ/dσ, dμ/d(b at the mean time)
            sd = np.sqrt(2.0 * A2 * f2 + f2 ** 2)
            L = np.linalg.cholesky(sd[:, None] * sd[None, :] * R + np.diag(1e-12 * sd ** 2))
            Jw, ew = np.linalg.solve(L, J), np.linalg.solve(L, y[fr] - A2 - f2)
            step = np.linalg.lstsq(Jw, ew, rcond=None)[0]
            step *= min(1.0, 0.5 / max(float(np.max(np.abs(step * [np.ptp(tt), 1.0]))), 1e-300))  # damped
            sig, bm = sig + float(step[0]), bm + float(step[1])
            if np.max(np.abs(step)) < 1e-7:
                break
        else:
            return first  # no convergence: keep the first pass
        b = bm - sig * tm
        resid = ew - Jw @ step
        chi2 = float(resid @ resid) / (fr.size - 2)
        result = (np.array([sig, b]), max(1.0, chi2) * np.linalg.inv(Jw.T @ Jw), float(fr.size ** 2 / np.sum(R)), fr)
    return result if result[0][0] > 0 else first


def _straight_part(frames, A, floor, t_frames, s):
    """The growth segment's frames shortened from its top, half a window at a time, while ln A bends
    significantly downwards there (the quadratic term of a fit below −CURVATURE_Z standard errors: the
    saturation has begun), keeping at least one window's worth: the growth is measured where it is."""
    step = max(1, s.frames_per_window // 2)
    while frames.size - step >= s.frames_per_window:
        tt, lA = t_frames[frames], np.log(A[frames])
        sd = floor[frames] / (math.sqrt(2.0) * A[frames])
        beta, cov, _ = _gls(tt, lA, sd, frames, s.frame_correlation, 2)
        if beta[0] >= -CURVATURE_Z * math.sqrt(float(cov[0, 0])):
            break
        frames = frames[:-step]
    return frames


def _onset_time(fit, j_on, t_frames, A_thr, n_samples, s):
    """When the fitted envelope crosses ``A_thr``, if the fit agrees with the frames; else the onset frame's
    centre, or the record's start if the line is there from the first frame (module docstring)."""
    t_start, t_end = s.t0, s.t0 + (n_samples - 1) / s.fs
    onset = float(t_frames[j_on]) if j_on > 0 else t_start
    if fit.sigma > 0 and fit.on_growth_segment:
        crossing = (math.log(A_thr * fit.G) - fit.b) / fit.sigma
        if abs(crossing - float(t_frames[j_on])) <= s.n_win / s.fs:  # a fit that agrees with the frames
            onset = min(max(crossing, t_start), t_end)
    return onset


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
