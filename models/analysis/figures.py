"""Figures of one run or of runs side by side: speeds and creep, torques, the stator current, the twist.
Every axis carries its quantity and unit; every figure a legend and a title."""
from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 8,
                         "figure.dpi": 120, "savefig.dpi": 120})
    return plt


def _patches(ax, ts, params):
    """Shade the time a wheel spends on an adhesion patch (``track.patches``)."""
    if params is None:
        return
    for i, pt in enumerate(params.track.patches):
        on = (ts["x_vehicle"] >= pt["start"]) & (ts["x_vehicle"] < pt["start"] + pt["length"])
        if on.any():
            label = f"patch: {pt['adhesion'] if isinstance(pt['adhesion'], str) else 'custom'} ({pt.get('wheels', 'both')})"
            ax.axvspan(ts.t[on][0], ts.t[on][-1], color="C7", alpha=0.15, lw=0, label=label if i == 0 else None)


def _finish(plt, fig, ax, ts, params, title, path):
    """The patches of ``ts`` and a legend on every panel, the title; the figure saved to ``path`` and closed."""
    for a in ax:
        _patches(a, ts, params)
        a.legend(loc="upper right")
    fig.suptitle(title)
    fig.savefig(path)
    plt.close(fig)


#: Rows above which an overview draws each signal as its envelope (min and max per bin, ``ENVELOPE_BINS`` bins)
#: and adds a column zoomed on the last ``ZOOM_PERIODS`` periods of the axle mode at full resolution: more
#: points than a page has pixels across are a solid block.
ENVELOPE_ROWS = 3_000
ENVELOPE_BINS = 600
ZOOM_PERIODS = 2


def _envelope(t, y, bins):
    """(bin start times, min, max) of ``y`` over ``bins`` bins of equal rows."""
    edges = np.linspace(0, len(t), bins + 1).astype(int)[:-1]
    return t[edges], np.minimum.reduceat(y, edges), np.maximum.reduceat(y, edges)


def _draw(a, t, y, long, label, **kw):
    """``y`` over ``t`` on ``a``: a line, or on a long run (``long``) its min/max envelope per bin."""
    if not long:
        a.plot(t, y, label=label, **kw)
        return
    tb, lo, hi = _envelope(t, y, ENVELOPE_BINS)
    color = kw.get("color")
    line = a.plot(tb, hi, lw=0.4, color=color, ls=kw.get("ls", "-"), label=f"{label} (min/max per bin)")[0]
    a.fill_between(tb, lo, hi, step="post", color=line.get_color(), alpha=0.35, lw=0)
    a.plot(tb, lo, lw=0.4, color=line.get_color(), ls=kw.get("ls", "-"))


def _panels(ax, ts, params, long):
    """The overview's five panels of ``ts`` on ``ax``: speeds, creep, torques, ‖i_s‖, twist."""
    t = ts.t
    r_l = params.wheel_radius("l") if params is not None else 1.0
    r_r = params.wheel_radius("r") if params is not None else 1.0
    _draw(ax[0], t, r_l * ts["omega_wheel_l"], long, r"left rim $r_l\dot\varphi_3$", color="C0")
    _draw(ax[0], t, r_r * ts["omega_wheel_r"], long, r"right rim $r_r\dot\varphi_4$", color="C1")
    _draw(ax[0], t, ts["V"], long, r"vehicle $V$", color="k", ls="--")
    ax[0].set_ylabel("speed [m/s]")
    _draw(ax[1], t, ts["slip_l"], long, "left wheel", color="C0")
    _draw(ax[1], t, ts["slip_r"], long, "right wheel", color="C1")
    ax[1].set_ylabel(r"creep $s$ [–]")
    _draw(ax[2], t, 1e-3 * ts["T_motor"], long, r"motor $T_{motor}$ (Eq. 6)", color="C0")
    if np.any(np.isfinite(ts["T_ref"])):
        _draw(ax[2], t, 1e-3 * ts["T_ref"], long, r"reference $T_{ref}$ (FOC)", color="k", ls="--")
    _draw(ax[2], t, 1e-3 * ts["T_axle_l"], long, "left axle half", color="C1")
    _draw(ax[2], t, 1e-3 * ts["T_axle_r"], long, "right axle half", color="C2")
    ax[2].set_ylabel("torque [kNm]")
    _draw(ax[3], t, np.hypot(ts["i_s_alpha"], ts["i_s_beta"]), long, r"$\Vert i_s \Vert$", color="C0", lw=0.6)
    ax[3].set_ylabel(r"stator current $\Vert i_s \Vert$ [A]")
    _draw(ax[4], t, 1e3 * ts["twist"], long, r"$\varphi_3 - \varphi_4$", color="C0", lw=0.5)
    ax[4].set_ylabel("twist [mrad]")
    ax[4].set_xlabel(r"time $t$ [s]")


def zoom_window(ts):
    """(start, end, what) of the overview's zoom: the last ``ZOOM_PERIODS`` periods of the axle mode (the
    twist's dominant frequency over the last half), or the last 1 % of the run where that is not known."""
    from ..timeseries import dominant_frequency
    t_end = float(ts.t[-1])
    f = dominant_frequency(ts, "twist")
    if f is not None and np.isfinite(f) and f > 0 and ZOOM_PERIODS / f < 0.5 * t_end:
        return t_end - ZOOM_PERIODS / f, t_end, f"last {ZOOM_PERIODS} periods of the axle mode ({f:.1f} Hz)"
    return 0.99 * t_end, t_end, "last 1 % of the run (the axle mode's frequency not found)"


def overview(ts, path, title, params=None):
    """Five panels over time: rim and vehicle speeds, creep, torques (motor, reference, axle halves, creep),
    the stator current magnitude ‖i_s‖, the wheel-to-wheel twist. A run of more than ``ENVELOPE_ROWS`` rows:
    each signal as its min/max envelope per bin, and a second column, the same panels at full resolution
    over the last periods of the axle mode (:func:`zoom_window`)."""
    plt = _plt()
    long = len(ts) > ENVELOPE_ROWS
    if not long:
        fig, ax = plt.subplots(5, 1, figsize=(7.5, 10), sharex=True, constrained_layout=True)
        _panels(ax, ts, params, False)
        _finish(plt, fig, ax, ts, params, title, path)
        return
    fig, ax = plt.subplots(5, 2, figsize=(11, 10), sharex="col", constrained_layout=True,
                           gridspec_kw={"width_ratios": [2.2, 1]})
    _panels(ax[:, 0], ts, params, True)
    start, end, what = zoom_window(ts)
    keep = ts.t >= start
    _panels(ax[:, 1], type(ts)(ts.data[keep], ts.columns), params, False)
    ax[0, 1].set_title(f"zoom: {what}", fontsize=8)
    for a in ax[:, 0]:
        a.axvspan(start, end, color="C3", alpha=0.15, lw=0)
    _finish(plt, fig, ax.ravel(), ts, params, title, path)


def run_title(config_name, solver, overrides=(), width=110):
    """An overview's title: the config file, the solver and every ``--set`` override, wrapped to ``width``."""
    import textwrap
    text = f"{config_name}: {solver}" + "".join(f", --set {o}" for o in overrides)
    return "\n".join(textwrap.wrap(text, width)) or text


def draw_run(result, out_dir, title):
    """The overviews of a run into ``out_dir``: ``overview.png`` of one drive (:func:`overview`), and of a
    vehicle one per driven axle, ``overview_<axle>.png``. Returns the names written."""
    from pathlib import Path
    ts = result.timeseries
    if not ts.drive_names:
        overview(ts, Path(out_dir) / "overview.png", title, result.params)
        return ["overview.png"]
    names = []
    for name, axle in zip(ts.drive_names, result.params.axles):
        overview(ts.drive(name), Path(out_dir) / f"overview_{name}.png", f"{title}\n{name}", axle)
        names.append(f"overview_{name}.png")
    return names


def compare(runs, path, title, params=None):
    """Runs side by side (``runs``: {label: time series}): wheel creep, the left axle half's torque, the
    torque reference and the motor's torque, the stator current magnitude."""
    plt = _plt()
    fig, ax = plt.subplots(4, 1, figsize=(7.5, 8.5), sharex=True, constrained_layout=True)
    for k, (label, ts) in enumerate(runs.items()):
        c = f"C{k}"
        ax[0].plot(ts.t, ts["slip_l"], color=c, label=f"{label}: left wheel")
        ax[1].plot(ts.t, 1e-3 * ts["T_axle_l"], color=c, lw=0.7, label=f"{label}: left axle half")
        ax[2].plot(ts.t, 1e-3 * ts["T_ref"], color=c, ls="--", label=f"{label}: " + r"$T_{ref}$")
        ax[2].plot(ts.t, 1e-3 * ts["T_motor"], color=c, lw=0.7, label=f"{label}: " + r"$T_{motor}$")
        ax[3].plot(ts.t, np.hypot(ts["i_s_alpha"], ts["i_s_beta"]), color=c, lw=0.6, label=label)
    ax[0].set_ylabel(r"creep $s$ [–]")
    ax[1].set_ylabel("axle torque [kNm]")
    ax[2].set_ylabel("motor torque [kNm]")
    ax[3].set_ylabel(r"stator current $\Vert i_s \Vert$ [A]")
    ax[3].set_xlabel(r"time $t$ [s]")
    _finish(plt, fig, ax, next(iter(runs.values())), params, title, path)
