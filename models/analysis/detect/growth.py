"""The growth of a detected line (``detection``): its onset frame, the growth fit on its growth segment with
its interval, and the onset time.

Onset, growth rate (:func:`_onset_frame`, :func:`_growth_fit`, :func:`_onset_time`)
    Onset frame: the first frame of the first run of ``2·window_s`` worth of consecutive above-threshold frames
    (or of a run reaching the end of the record). Growth segment: from where the line first rises
    ``fit_threshold_dB`` (6 dB) above the floor (going back from the onset frame) to the first frame whose A
    reaches half the maximum, shortened from its top while ln A bends down significantly
    (:func:`_straight_part`). First pass: ln A against the frame-centre time, generalized least squares with
    var ln A = floor²/(2A²) and the frames' noise correlation r(k) (:func:`_gls`). Second pass
    (:func:`_envelope_fit`): the power a² read at the line's smoothed frequency (``detection._read_at_track``) fitted
    by e^{2(b+σt)} + F², one floor F, by Gauss-Newton GLS from where the fitted envelope reaches the floor;
    free of the first pass's selection bias. ``growth_rate_1_per_s`` is σ with its standard error (scaled by
    max(1, χ²/ν)) and the :data:`CONFIDENCE_LEVEL` interval σ ± t·SE. If the segment holds fewer than one
    window's worth of frames (a line already saturated, or decaying), the first pass over all above-threshold
    frames from the onset. ``onset_s``: the time at which the fitted envelope e^(b + σt)/G(σ) equals the
    threshold amplitude A_thr = 10^(threshold_dB/20)·floor (floor: median over frames); G(σ) = Σw e^(στ)/Σw
    is the window's weighting of an exponential (1.016 for σ = 4 1/s). Without a growth fit (σ ≤ 0, or a
    crossing more than one window away from the onset frame) the onset is the onset frame's centre, or the
    record's start when the line is there from the first frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


#: the two-sided level of the growth rate's interval
CONFIDENCE_LEVEL = 0.95
#: the standard normal quantile of a one-sided 2.3 % test: the saturation's bend of the log-envelope is
#: significant when its curvature is below −2 standard errors
CURVATURE_Z = 2.0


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
    at the smoothed frequency (``detection._read_at_track``), which the second pass fits."""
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
