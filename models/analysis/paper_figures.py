"""The figures of the paper's study (``models.analysis.paper``): Fig. 3 (the adhesion laws), Figs. 4 and 5
(the damping and stiffness rows), Fig. 6 (the base case's spectrogram) and Fig. 7 (the axle load)."""
from __future__ import annotations

import math

import numpy as np

from ..adhesion import EQ4_DRY, EQ4_WET, POLACH_SETS, PolachLaw
from .merit import envelope, hann_spectrum, limit_cycle_axle_torque
from .paper_study import BASE_C, PAPER_DAMPING, PAPER_STIFFNESS, current_magnitude, row_names, spectrum


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 8,
                         "figure.dpi": 150, "savefig.dpi": 150})
    return plt


def readable_log_axis(axis):
    """Ticks at 1, 2 and 5 of every decade, labelled as plain numbers (a log axis spanning less than a
    decade otherwise shows a single label)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


def _decades():
    """Major ticks at every second decade of a log axis (a few labels per small panel)."""
    from matplotlib.ticker import LogLocator
    return LogLocator(base=100.0)


#: Math-typeset labels of the figures' quantities.
TWIST = r"$\varphi_3 - \varphi_4$"
CURRENT = r"$\Vert i_s \Vert$"
PHASE_CURRENT = r"$i_\alpha^s$"


def figure_adhesion(params, path):
    """Fig. 3: μ(s) of Eq. (4), dry and wet (Table 1), with Polach's law beside them: (a) s from 0 to 1,
    (b) zoomed on 0–0.05, where the dry laws peak (Eq. (4) near 0.02, Polach's dry near 0.04)."""
    plt = _plt()
    V = params.V
    fig, axes = plt.subplots(1, 2, figsize=(8.4, 3.6), constrained_layout=True)
    laws = [(EQ4_DRY.mu, "k-", "Eq. (4), dry (Table 1)"), (EQ4_WET.mu, "k--", "Eq. (4), wet (Table 1)")]
    for name, style in (("polach-dry", "C3-"), ("polach-wet", "C3--")):
        law = PolachLaw(**POLACH_SETS[name], Q=params.normal_force, name=name)
        laws.append((lambda x, law=law: law.mu(x, x * V), style, f"Polach (2005), {name[7:]}, V = {V:.2f} m/s"))
    for ax, s_max in zip(axes, (1.0, 0.05)):
        s = np.linspace(0.0, s_max, 1001)
        for mu, style, label in laws:
            ax.plot(s, [mu(x) for x in s], style, label=label)
        if params.s0 <= s_max:
            ax.axvline(params.s0, color="C0", lw=0.8, ls=":", label=rf"nominal creep $s_0$ = {params.s0:.3g}")
        ax.set(xlabel=r"longitudinal creep $s$ [–]", ylabel=r"traction coefficient $\mu$ [–]", xlim=(0, s_max))
        ax.set_ylim(0, None)
    axes[0].set_title(r"(a) $s$ from 0 to 1")
    axes[1].set_title(r"(b) zoom: $s$ from 0 to 0.05")
    axes[0].legend(loc="upper right", ncol=1)
    fig.suptitle("Fig. 3: adhesion curves")
    fig.savefig(path)
    plt.close(fig)
    return fig


def _small_multiples(fig, cell, n):
    """``n`` stacked axes sharing x in the grid cell ``cell``: one variant each, so none hides another."""
    inner = cell.subgridspec(n, 1, hspace=0.0)
    axes = [fig.add_subplot(inner[0])]
    axes += [fig.add_subplot(inner[i], sharex=axes[0]) for i in range(1, n)]
    for a in axes[:-1]:
        a.tick_params(labelbottom=False)
    return axes


def figure_variants(outcomes, kind, path, csv_path, saturation_runs=None):
    """Figs. 4 and 5: (a) the twist, one small panel per variant, (b) the stator current magnitude ‖i_s‖
    after the start, (c) the twist's and (d) ‖i_s‖'s Hann-windowed spectra over the second half (the spectra
    the claims read; (d) one small panel per variant), (e) the α phase current on the last 30 ms, where the
    variants can be told apart, (f) the twist's envelope from the operating point to its limit cycle (the
    saturation runs). Returns the figure."""
    plt = _plt()
    fig = plt.figure(figsize=(8.0, 9.6), constrained_layout=True)
    grid = fig.add_gridspec(3, 2)
    label = {"stiffness": r"$k_2 = k_3$ = {:g} Nm/rad", "damping": r"$c_2 = c_3$ = {:g} Nms/rad"}[kind]
    values = PAPER_STIFFNESS if kind == "stiffness" else PAPER_DAMPING
    by = {o.name: o for o in outcomes}
    shown = [(i, v, n) for i, (v, n) in enumerate(zip(values, row_names(kind)))
             if by.get(n) is not None and by[n].result is not None]
    ax_a = _small_multiples(fig, grid[0, 0], max(1, len(shown)))
    ax_b = _small_multiples(fig, grid[0, 1], max(1, len(shown)))
    ax_d = _small_multiples(fig, grid[1, 1], max(1, len(shown)))
    ax_c, ax_e, ax_f = (fig.add_subplot(grid[r, c]) for r, c in ((1, 0), (2, 0), (2, 1)))
    columns, names = [], []
    for j, (i, value, name) in enumerate(shown):
        o = by[name]
        ts = o.result.timeseries
        lab = label.format(value)
        color = f"C{i}"
        mag = current_magnitude(ts)
        after = ts.t > min(0.15, 0.5 * ts.t[-1])
        ax_a[j].plot(ts.t, 1e3 * ts["twist"], color=color, lw=0.5, label=lab)
        ax_a[j].legend(loc="upper left", fontsize=6, handlelength=0, handletextpad=0, frameon=False)
        ax_b[j].plot(ts.t[after], mag[after], color=color, lw=0.5, label=lab)
        f, m = spectrum(ts, "twist")
        ax_c.plot(f, 1e3 * m, color=color, lw=0.8, alpha=0.8, label=lab)
        fi, mi = hann_spectrum(ts.t, mag, 0.5)
        ax_d[j].semilogy(fi[1:], np.maximum(mi[1:], 1e-6), color=color, lw=0.6, label=lab)
        top = float(np.max(mi[1:][fi[1:] <= 400])) if np.any(fi[1:] <= 400) else 1.0
        ax_d[j].set_ylim(max(top * 1e-4, 1e-6), top * 5)  # four decades below the largest line
        ax_d[j].yaxis.set_major_locator(_decades())
        ax_d[j].legend(loc="upper right", fontsize=6, handlelength=0, handletextpad=0, frameon=False)
        zoom = ts.t > ts.t[-1] - 0.03
        ax_e.plot(1e3 * ts.t[zoom], ts["i_s_alpha"][zoom], color=color, lw=0.8, label=lab)
        if saturation_runs and name in saturation_runs:
            st_ts = saturation_runs[name]
            d = o.result.params.drivetrain
            te, env = envelope(st_ts.t, st_ts["twist"], 1.0 / (math.sqrt(d.k2 / d.I_kl) / (2 * math.pi)))
            ax_f.semilogy(te, 1e3 * np.maximum(env, 1e-9), color=color, lw=0.8, label=lab)
        columns += [ts.t, ts["twist"], ts["i_s_alpha"], mag]
        names += [f"t_{name}", f"twist_{name}", f"i_s_alpha_{name}", f"i_s_magnitude_{name}"]
    _label_variant_axes(ax_a, ax_b, ax_c, ax_d, ax_e, ax_f)
    title = {"stiffness": "Fig. 5: stiffness variants", "damping": "Fig. 4: damping variants"}[kind]
    fig.suptitle(title)
    fig.savefig(path)
    plt.close(fig)
    if columns:
        n = min(len(c) for c in columns)
        np.savetxt(csv_path, np.column_stack([c[:n] for c in columns]), delimiter=",", header=",".join(names),
                   comments="", fmt="%.10g")
    return fig


def _label_variant_axes(ax_a, ax_b, ax_c, ax_d, ax_e, ax_f):
    """Titles, labels, limits and legends of Figs. 4 and 5's panels ((a), (b), (d): lists of small panels)."""
    ax_a[0].set_title("(a) wheel-to-wheel twist, one panel per variant")
    ax_a[-1].set_xlabel(r"time $t$ [s]")
    ax_a[len(ax_a) // 2].set_ylabel(f"twist {TWIST} [mrad]")
    ax_b[0].set_title(f"(b) {CURRENT} after the start, one panel per variant")
    ax_b[-1].set_xlabel(r"time $t$ [s]")
    ax_b[len(ax_b) // 2].set_ylabel(f"{CURRENT} [A]")
    for a in ax_b:
        a.legend(loc="upper right", fontsize=6, handlelength=0, handletextpad=0, frameon=False)
    ax_c.set(xlabel="frequency [Hz]", ylabel="amplitude [mrad]", title="(c) twist spectrum (Hann, 2nd half)",
             xlim=(0, 400))
    ax_d[0].set_title(f"(d) {CURRENT} spectra (Hann, 2nd half)")
    ax_d[0].set_xlim(0, 400)
    ax_d[-1].set_xlabel("frequency [Hz]")
    ax_d[len(ax_d) // 2].set_ylabel("amplitude [A]")
    ax_e.set(xlabel=r"time $t$ [ms]", ylabel=f"{PHASE_CURRENT} [A]", title="(e) α phase current, last 30 ms")
    ax_f.set(xlabel=r"time $t$ [s]", ylabel="twist envelope [mrad]",
             title="(f) envelope from the operating point")
    readable_log_axis(ax_f.yaxis)
    ax_c.legend(loc="upper right")
    if ax_f.lines:
        ax_f.legend(loc="lower right")


def figure_axle_torque(rows, saturation_runs, params, path):
    """Fig. 7: the axle load against the press fit. (a) the base case's axle-half torques in its limit cycle
    (the last 50 ms of its saturation run) with ± the press fit's slip torque; (b) the limit cycle's torque
    amplitude and peak over the stiffness row beside the closed form s0·V/(r·ω)·√(k2² + (c2·ω)²) and the
    press fit. Returns the figure, or None without saturation runs."""
    base = row_names("damping")[0]
    stiff = [r for r in rows if r["name"] in row_names("stiffness") and "T_axle_l_amplitude_kNm" in r]
    if base not in saturation_runs or not stiff:
        return None
    plt = _plt()
    pf = params.wheelset.press_fit_slip_torque / 1e3
    fig, (ax_t, ax_k) = plt.subplots(1, 2, figsize=(8.4, 3.6), constrained_layout=True)
    ts = saturation_runs[base]
    tail = ts.t > ts.t[-1] - 0.05
    for side, style in (("l", "C0-"), ("r", "C1--")):
        ax_t.plot(1e3 * (ts.t[tail] - ts.t[-1]), 1e-3 * ts[f"T_axle_{side}"][tail], style, lw=0.9,
                  label=rf"$T_{{axle,{side}}}$")
    for sign in (1, -1):
        ax_t.axhline(sign * pf, color="k", ls="--", lw=1.0, label="press-fit slip torque (lower bound)" if sign > 0 else None)
    ax_t.set(xlabel=r"time before the end $t - t_{end}$ [ms]", ylabel="axle-half torque [kNm]",
             title=f"(a) base case ({base}) in its limit cycle")
    ax_t.legend(loc="lower right", fontsize=7)
    d = params.drivetrain
    k = np.array([r["k2"] for r in stiff])
    k_line = np.geomspace(k.min() / 1.3, k.max() * 1.3, 100)
    closed = [limit_cycle_axle_torque(params.s0, params.V, params.wheel_radius("l"), x, d.I_kl, BASE_C) / 1e3
              for x in k_line]
    ax_k.loglog(k_line, closed, "k-", lw=0.9, label=r"closed form $\approx s_0 V/r\,\sqrt{k_2 I_{kl}}$")
    ax_k.loglog(k, [r["T_axle_l_amplitude_kNm"] for r in stiff], "o", color="C0", mfc="none", label="amplitude")
    ax_k.loglog(k, [r["T_axle_l_max_kNm"] for r in stiff], "s", color="C3", mfc="none", label="peak (mean + amplitude)")
    ax_k.axhline(pf, color="k", ls="--", lw=1.0, label="press-fit slip torque (lower bound)")
    ax_k.set(xlabel=r"axle stiffness $k_2 = k_3$ [Nm/rad]", ylabel="axle-half torque [kNm]",
             title=rf"(b) limit cycle over $k_2$, $s_0$ = {params.s0:.3g}")
    readable_log_axis(ax_k.yaxis)
    ax_k.legend(loc="lower right", fontsize=7)
    fig.suptitle("Fig. 7: the axle load against the press fit")
    fig.savefig(path)
    plt.close(fig)
    return fig


def figure_spectrogram(ts, path, title, window_s=0.25, hop_s=0.025):
    """Short-time Fourier transforms (Hann, ``window_s``, hop ``hop_s``) of the twist and of ‖i_s‖: the
    vibration's onset and growth in time and frequency."""
    plt = _plt()
    dt = ts.t[1] - ts.t[0]
    n, hop = int(round(window_s / dt)), max(1, int(round(hop_s / dt)))
    w = np.hanning(n)
    fig, ax = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True, constrained_layout=True)
    for a, (y, unit, scale, name) in zip(ax, ((ts["twist"], "mrad", 1e3, f"twist {TWIST}"),
                                              (current_magnitude(ts), "A", 1.0, f"stator current {CURRENT}"))):
        frames = np.lib.stride_tricks.sliding_window_view(y, n)[::hop]
        frames = frames - frames.mean(axis=1, keepdims=True)
        amp = np.abs(np.fft.rfft(frames * w, axis=1)) * 2.0 / w.sum() * scale
        f = np.fft.rfftfreq(n, dt)
        tc = ts.t[0] + (np.arange(frames.shape[0]) * hop + n / 2) * dt
        keep = f <= 400
        floor = max(amp[:, keep].max() * 1e-5, 1e-12)
        pcm = a.pcolormesh(tc, f[keep], 20 * np.log10(np.maximum(amp[:, keep].T, floor)), shading="auto", cmap="magma")
        fig.colorbar(pcm, ax=a, label=f"amplitude [dB re 1 {unit}]")
        a.set(ylabel="frequency [Hz]", title=f"{name}, Hann {window_s:g} s windows")
    ax[1].set_xlabel(r"time $t$ [s]")
    fig.suptitle(title)
    fig.savefig(path)
    plt.close(fig)
    return fig
