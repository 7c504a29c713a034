"""The figure of a sweep's figures of merit against its varied parameters (``DIR/sweep.png``), drawn from
``sweep.csv`` when the sweep ends. One varied parameter: a line per figure of merit; two: a heat map per
figure of merit; more: small multiples, each figure of merit against each parameter (every variant a dot,
the mean over the others a line). A parameter given as words (``adhesion=dry,wet``) is an axis of its words."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..parameters import SECTIONS
from .figures import _plt

#: The figures of merit drawn: (column of sweep.csv, label, scale to the unit shown).
MERITS = (("P_el_kW", r"mean power $P_{el}$ (Eq. 7) [kW]", 1.0),
          ("twist_amplitude_rad", "twist amplitude, last 20 % [mrad]", 1e3),
          ("twist_frequency_Hz", "twist frequency [Hz]", 1.0),
          ("slip_l_mean", r"mean creep $s_l$, last half [–]", 1.0))


def param_label(columns):
    """``["drivetrain.k2", "drivetrain.k3"]`` (the keys one ``--param`` sets) → ``drivetrain.k2 = drivetrain.k3
    [Nm/rad]``: the names with the unit the first one's field declares."""
    from electric.fieldspec import spec_of
    section, _, key = columns[0].partition(".")
    cls = SECTIONS.get(section)
    unit = "–"
    for f in dataclasses.fields(cls) if cls is not None else ():
        spec = spec_of(f)
        if f.name == key and spec is not None and spec.unit:
            unit = spec.unit
    return f"{' = '.join(columns)} [{unit}]"


def _number(text):
    try:
        value = float(text)
    except (TypeError, ValueError):
        return math.nan
    return value


def _axis(rows, column):
    """(the column's values per row as positions, the tick positions and labels or None): numbers as they
    are, words as their order of first appearance."""
    raw = [r[column] for r in rows]
    nums = [_number(v) for v in raw]
    if all(math.isfinite(v) for v in nums):
        return np.array(nums), None
    words = list(dict.fromkeys(raw))
    return np.array([words.index(v) for v in raw], float), (list(range(len(words))), words)


def _merit(rows, column, scale):
    return np.array([_number(r.get(column)) * scale if r.get("status") in ("ok", "diverged") else math.nan
                     for r in rows])


def sweep_figure(rows, varied, path, title):
    """Draw ``rows`` (dicts of ``sweep.csv``) against the ``varied`` parameters into ``path``: a list with, per
    ``--param``, the list of the columns it sets (the first is drawn). Returns True if drawn (False: no
    finished variant)."""
    if not varied or not any(r.get("status") in ("ok", "diverged") for r in rows):
        return False
    plt = _plt()
    axes = {c[0]: _axis(rows, c[0]) for c in varied}
    if len(varied) == 2:
        fig = _heat_maps(plt, rows, varied, axes)
    else:
        fig = _multiples(plt, rows, varied, axes)
    fig.suptitle(title)
    fig.savefig(path)
    plt.close(fig)
    return True


def _heat_maps(plt, rows, varied, axes):
    (cx, (x, tx)), (cy, (y, ty)) = [(c, axes[c[0]]) for c in varied]
    xs, ys = np.unique(x), np.unique(y)
    fig, ax = plt.subplots(2, 2, figsize=(9.5, 7.5), constrained_layout=True)
    for a, (column, label, scale) in zip(ax.flat, MERITS):
        grid = np.full((len(ys), len(xs)), np.nan)
        for xv, yv, m in zip(x, y, _merit(rows, column, scale)):
            grid[np.searchsorted(ys, yv), np.searchsorted(xs, xv)] = m
        mesh = a.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, np.ma.masked_invalid(grid),
                            shading="flat")
        fig.colorbar(mesh, ax=a, label=label)
        a.set_xticks(range(len(xs)), tx[1] if tx else [f"{v:.4g}" for v in xs], rotation=45, fontsize=7)
        a.set_yticks(range(len(ys)), ty[1] if ty else [f"{v:.4g}" for v in ys], fontsize=7)
        a.set_xlabel(param_label(cx))
        a.set_ylabel(param_label(cy))
        a.grid(False)
        a.set_title(label.split(" [")[0], fontsize=8)
    return fig


def _multiples(plt, rows, varied, axes):
    n = len(varied)
    fig, ax = plt.subplots(len(MERITS), n, figsize=(3.2 * n + 1.5, 9), squeeze=False, constrained_layout=True)
    for j, column_p in enumerate(varied):
        x, ticks = axes[column_p[0]]
        xs = np.unique(x)
        for i, (column, label, scale) in enumerate(MERITS):
            a = ax[i, j]
            m = _merit(rows, column, scale)
            if n > 1:
                a.plot(x, m, ".", color="C7", ms=3, label="each variant")
            with np.errstate(invalid="ignore"):
                mean = [np.nanmean(m[x == v]) if np.isfinite(m[x == v]).any() else np.nan for v in xs]
            a.plot(xs, mean, "o-", color="C0", ms=4, label="mean over the other parameters" if n > 1 else "variant")
            if ticks:
                a.set_xticks(*ticks)
            a.set_xlabel(param_label(column_p))
            a.set_ylabel(label)
            a.legend(loc="best")
    return fig

