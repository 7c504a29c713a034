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

Onset, growth rate, frequency (:func:`_onset_frame`, :func:`_growth_fit`, :func:`_onset_time`)
    Onset frame: the first frame of the first run of ``2·window_s`` worth of consecutive above-threshold frames
    (or of a run reaching the end of the record). Growth segment: from where the line first rises
    ``fit_threshold_dB`` (6 dB) above the floor (going back from the onset frame) to the first frame whose A
    reaches half the maximum (saturation excluded). ``growth_rate_1_per_s``: the slope of ln A against the
    frame-centre time over the growth segment, least squares weighted by (A/floor)² (the inverse variance of
    ln A); if that segment holds fewer than one window's worth of frames (a line already saturated, or
    decaying), over all above-threshold frames from the onset. ``onset_s``: the time at which the fitted
    envelope e^(b + σt)/G(σ) equals the threshold amplitude A_thr = 10^(threshold_dB/20)·floor (floor: median
    over frames); G(σ) = Σw e^(στ)/Σw is the window's weighting of an exponential (1.016 for σ = 4 1/s).
    Without a growth fit (σ ≤ 0, or a crossing more than one window away from the onset frame) the onset is
    the onset frame's centre, or the record's start when the line is there from the first frame.
    ``frequency_Hz``: the mean of the tracked frequencies over above-threshold frames, weighted by A².

Confidence and verdict (:func:`_confidence`, :func:`_verdict`)
    confidence = C_snr · C_persist · C_sustain, each in [0, 1]:
        C_snr     = clip((SNR_dB − threshold_dB)/10 dB, 0, 1), SNR_dB = 20 log10(max A / floor);
        C_persist = the fraction of frames from the onset frame to the end that are above threshold;
        C_sustain = clip((12 dB − drop_dB)/6 dB, 0, 1), drop_dB = 20 log10(max A / A_end), A_end the median
                    A over the last window: a line that has decayed by more than 12 dB is a stable mode ringing
                    out, not a self-excited vibration.
    present = confidence ≥ ``present_threshold`` (0.5). For an unresolved edge candidate (above) ``present`` is
    decided on this product and the reported confidence is 0.5 times it (``confidence_parts["frequency"]``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...parameters import ConfigError
from .report import ChannelResult, Confidence, Detection, Spectrogram, json_clean
from .signals import CHANNELS, as_signals, check_time, demodulate
from .spectral import allowed_bins, edge, noise_floor, stft, subtract_lines, supply_frequency, supply_lines, \
    track_line

#: confidence factor of a line whose frequency is unresolved (pinned at an exclusion or band edge)
UNRESOLVED_FACTOR = 0.5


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

    @classmethod
    def for_record(cls, t, fs, band, *, window_s, hop_fraction, zero_pad, threshold_dB, fit_threshold_dB,
                   present_threshold, exclude_supply_harmonics, guard_Hz, min_floor, source):
        """The settings on the record ``t`` [s] of sample rate ``fs`` [Hz]; refuses a band the record cannot
        resolve and a record shorter than 4 windows (:class:`models.ConfigError`)."""
        duration = t[-1] - t[0]
        lo, hi = (float(band[0]), float(band[1]))
        if not (0.0 <= lo < hi):
            raise ConfigError(f"band {lo:g}:{hi:g} Hz: needs 0 <= LO < HI")
        if hi > 0.5 * fs:
            raise ConfigError(f"band {lo:g}:{hi:g} Hz: HI above the Nyquist frequency {0.5 * fs:g} Hz of {source} "
                              f"(sample rate {fs:g} Hz from its time column)")
        if hi - lo < 4.0 / window_s:
            raise ConfigError(f"band {lo:g}:{hi:g} Hz: narrower than 4 resolution widths ({4.0 / window_s:g} Hz) "
                              f"of the {window_s:g} s window; the noise floor needs bins around the line")
        n_win = int(round(window_s * fs))
        if duration < 4 * window_s or n_win < 16:
            raise ConfigError(f"{source}: the record is {duration:.4g} s at {fs:g} Hz; the detector needs at least "
                              f"4 analysis windows of {window_s:g} s ({4 * window_s:g} s) and 16 samples per window")
        hop = max(1, int(round(hop_fraction * n_win)))
        resolution = fs / n_win
        return cls(fs=fs, t0=float(t[0]), band=(lo, hi), window_s=window_s,
                   zero_pad=int(zero_pad), n_win=n_win, hop=hop, nfft=int(zero_pad) * n_win,
                   resolution_Hz=resolution, df=fs / (int(zero_pad) * n_win),
                   guard_Hz=2.0 * resolution if guard_Hz is None else float(guard_Hz),
                   record_lobe_Hz=2.0 / (t.size / fs), frames_per_window=max(2, int(round(n_win / hop))),
                   onset_frames=max(2, int(round(2 * n_win / hop))), threshold_dB=float(threshold_dB),
                   fit_threshold_dB=float(fit_threshold_dB), present_threshold=float(present_threshold),
                   min_floor=float(min_floor), exclude_supply_harmonics=bool(exclude_supply_harmonics))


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
    t, i_alpha, i_beta, omega = as_signals(t, i_alpha, i_beta, omega, source)
    fs = 1.0 / check_time(t, source)
    s = Settings.for_record(t, fs, band, window_s=window_s, hop_fraction=hop_fraction, zero_pad=zero_pad,
                            threshold_dB=threshold_dB, fit_threshold_dB=fit_threshold_dB,
                            present_threshold=present_threshold, exclude_supply_harmonics=exclude_supply_harmonics,
                            guard_Hz=guard_Hz, min_floor=min_floor, source=source)
    fe = supply_frequency(t, i_alpha, i_beta)
    signals = _select(demodulate(t, i_alpha, i_beta, omega), channels, source)
    with_harmonics = s.exclude_supply_harmonics and math.isfinite(fe) and fe > 0
    results, specs = {}, {}
    for name, x in signals.items():
        results[name], specs[name] = _channel(name, x, s, fe if with_harmonics else None)
    return _decide(results, specs, s, fe, with_harmonics)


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


def _channel(name, x, s, fe):
    """One channel's result: its stationary supply lines at k·``fe`` subtracted and excluded (``fe`` None: no
    test), its line analysed and, at an edge, resolved → (ChannelResult, Spectrogram)."""
    lines, excluded = [], []
    if fe is not None:
        lines = supply_lines(x, s.fs, fe, s.band, s.guard_Hz, n_win=s.n_win, threshold_dB=s.threshold_dB,
                             min_floor=s.min_floor)
        excluded = [tuple(ln.excluded_Hz) for ln in lines if ln.stationary]
        x = subtract_lines(x, s.fs, lines)
    r, sp = _analyse_channel(name, x, s, excluded)
    r, sp = _resolve(name, x, s, excluded, lines, r, sp)
    r.excluded_Hz = list(sp.excluded)
    r.supply_lines = [ln for ln in lines if ln.stationary or ln.snr_dB >= s.threshold_dB]
    return r, sp


def _analyse_channel(name, x, s, excluded):
    """One channel's line with the bins in ``excluded`` [(lo, hi) Hz] left out → (ChannelResult, Spectrogram)."""
    window = np.hanning(s.n_win)
    f, a = stft(x, s.fs, window, s.hop, s.nfft, s.band)
    t_frames = s.t0 + (np.arange(a.shape[0]) * s.hop + 0.5 * (s.n_win - 1)) / s.fs
    allowed = allowed_bins(f, excluded)
    floor = noise_floor(a, allowed, s.min_floor)
    res = ChannelResult(signal=name, noise_floor=float(np.median(floor)))
    spec = Spectrogram(name, t_frames, f, a, floor, excluded, np.full(a.shape[0], math.nan),
                       10.0 ** (s.threshold_dB / 20.0) * float(np.median(floor)), None)
    track = track_line(a, f, floor, allowed, s.threshold_dB, s.resolution_Hz)
    if track is None:
        return res, spec
    A, above = track.amplitude, track.above
    spec.track_amplitude = np.where(above, A, math.nan)
    j_on = _onset_frame(above, s.onset_frames)
    if j_on is None:
        return res, spec
    after = np.arange(above.size) >= j_on
    sel = above & after
    A_max = float(A[sel].max())
    fit = _growth_fit(A, A_max, floor, sel, j_on, t_frames, window, s)
    onset = _onset_time(fit, j_on, t_frames, spec.threshold_amplitude, x.size, s)
    w2 = np.where(sel, A ** 2, 0.0)
    snr_dB = 20.0 * math.log10(max(A_max, 1e-300) / float(np.median(floor)))
    parts = _confidence(A, sel, after, A_max, snr_dB, s)
    confidence = parts.snr * parts.persistence * parts.sustain
    spec.fit = (fit.b, fit.sigma, fit.G, float(fit.t.min()), float(fit.t.max())) if fit.t.size >= 2 else None
    res.frequency_Hz = float(np.sum(w2 * track.f_track) / np.sum(w2))
    res.onset_s = float(onset)
    res.growth_rate_1_per_s = fit.sigma
    res.confidence = float(confidence)
    res.present = _verdict(confidence, s)
    res.snr_dB = snr_dB
    res.line_amplitude = A_max
    res.pinned_fraction = float(np.sum(w2 * track.pinned) / np.sum(w2))
    res.confidence_parts = parts
    res.growth_fit_s = (float(fit.t.min()), float(fit.t.max())) if fit.t.size else (math.nan, math.nan)
    return res, spec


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


def _growth_fit(A, A_max, floor, sel, j_on, t_frames, window, s):
    """The growth rate of the tracked amplitude ``A`` (maximum ``A_max`` over the frames ``sel``, from the onset
    frame ``j_on``) on its growth segment (module docstring)."""
    j_max = int(np.argmax(np.where(sel, A, -1.0)))
    # growth segment: onset up to the first frame reaching half the maximum
    reach = np.nonzero(sel & (A >= 0.5 * A_max))[0]
    j_half = int(reach[0]) if reach.size else j_max
    # the growth fit reaches below the detection threshold, down to fit_threshold_dB (the weights keep the
    # noisy low frames from dominating), back to the start of the onset run's rise
    fit_ok = (A / floor) ** 2 >= 10.0 ** (s.fit_threshold_dB / 10.0)
    j_fit = j_on
    while j_fit > 0 and fit_ok[j_fit - 1]:
        j_fit -= 1
    idx = np.arange(A.size)
    grow = fit_ok & (idx >= j_fit) & (idx < j_half) & (A > 0)
    on_growth_segment = np.count_nonzero(grow) >= s.frames_per_window
    fit_mask = grow if on_growth_segment else sel & (A > 0)
    tt, lA = t_frames[fit_mask], np.log(A[fit_mask])
    if tt.size >= 2 and np.ptp(tt) > 0:
        # weighted least squares: the variance of ln A is about floor²/(2A²), so weight by (A/floor)²
        sigma, b = np.polyfit(tt, lA, 1, w=A[fit_mask] / floor[fit_mask])
    else:
        sigma, b = 0.0, float(lA.mean()) if lA.size else math.nan
    sigma, b = float(sigma), float(b)
    tau = (np.arange(s.n_win) - 0.5 * (s.n_win - 1)) / s.fs
    G = float(np.sum(window * np.exp(sigma * tau)) / np.sum(window))
    return GrowthFit(sigma=sigma, b=b, G=G, t=tt, on_growth_segment=bool(on_growth_segment))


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


def _confidence(A, sel, after, A_max, snr_dB, s):
    """The confidence's factors of a line (module docstring, "Confidence and verdict")."""
    c_snr = min(max((snr_dB - s.threshold_dB) / 10.0, 0.0), 1.0)
    c_persist = float(np.count_nonzero(sel)) / float(np.count_nonzero(after))
    tail = A[-s.frames_per_window:]
    A_end = float(np.median(tail))
    drop_dB = 20.0 * math.log10(A_max / A_end) if A_end > 0 else math.inf
    c_sustain = min(max((12.0 - drop_dB) / 6.0, 0.0), 1.0)
    return Confidence(snr=c_snr, persistence=c_persist, sustain=c_sustain, drop_dB=drop_dB)


def _verdict(confidence, s):
    """Whether a line of this confidence is a finding (``present``)."""
    return bool(confidence >= s.present_threshold)


def _resolve(name, x, s, excluded, lines, res, spec):
    """A candidate pinned at an exclusion or band edge is no finding at that frequency (module docstring,
    "Edge candidates"): lift the exclusion (its stationary line is already subtracted) and search again; accept
    the new line if it lies off every edge and more than 2/T_record from the lifted harmonic. Otherwise the
    frequency is unresolved: ``present`` stays, the confidence is halved and ``frequency_Hz`` is withheld."""
    f0 = res.frequency_Hz
    res.frequency_resolved = True
    res.resolution = ""
    if not math.isfinite(f0):
        return res, spec
    hit = edge(f0, res.pinned_fraction, excluded, s.band, s.df)
    if hit is None:
        return res, spec
    kind, where = hit
    lobe = s.record_lobe_Hz
    if kind == "exclusion":
        lifted = [e for e in excluded if e != where]
        harmonic = next(ln for ln in lines if ln.excluded_Hz is not None and tuple(ln.excluded_Hz) == where)
        r2, s2 = _analyse_channel(name, x, s, lifted)
        f2 = r2.frequency_Hz
        if (math.isfinite(f2) and edge(f2, r2.pinned_fraction, lifted, s.band, s.df) is None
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


def _decide(results, specs, s, fe, with_harmonics):
    """The verdict: the channel of the highest confidence (ties: the higher SNR), its figures withheld unless
    ``present`` (and the frequency unless resolved) → :class:`Detection`."""
    best = max(results, key=lambda k: (results[k].confidence, np.nan_to_num(results[k].snr_dB, nan=-1e9)))
    r = results[best]
    # without a verdict the line's figures stay in ``candidate``: a noise frame or a decaying mode is no finding;
    # an unresolved frequency (a peak pinned at an edge) is withheld, the onset and growth of the line are kept
    figures = ("frequency_Hz", "onset_s", "growth_rate_1_per_s")
    shown = {k: getattr(r, k) for k in figures} if r.present else {k: math.nan for k in figures}
    if not r.frequency_resolved:
        shown["frequency_Hz"] = math.nan
    candidate = {k: getattr(r, k) for k in figures + ("snr_dB",)}
    supply = [ln.to_dict() for ln in r.supply_lines]
    return Detection(present=r.present, frequency_Hz=shown["frequency_Hz"], onset_s=shown["onset_s"],
                     growth_rate_1_per_s=shown["growth_rate_1_per_s"], confidence=r.confidence, snr_dB=r.snr_dB,
                     band_Hz=s.band, signal=best, method=_method(best, r, s, fe, with_harmonics),
                     supply_frequency_Hz=fe, excluded_Hz=r.excluded_Hz, line_amplitude=r.line_amplitude,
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
        method += (f"; supply lines k*{fe:.3f} Hz tested for stationarity over the record; "
                   + (f"stationary ones (k = {', '.join(str(ln.k) for ln in stationary)}) subtracted and "
                      f"+-{s.guard_Hz:g} Hz excluded" if stationary else "none stationary, nothing excluded"))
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


def parse_band(text):
    """``"LO:HI"`` [Hz] → (lo, hi)."""
    try:
        lo, hi = (float(v) for v in text.split(":"))
    except ValueError:
        raise ConfigError(f"--band {text!r}: expected LO:HI in Hz, e.g. 20:400") from None
    if not (0 <= lo < hi and math.isfinite(hi)):
        raise ConfigError(f"--band {text!r}: needs 0 <= LO < HI")
    return lo, hi
