"""Calibration of what the paper leaves out, against its Table 3 (``wheelset-drive calibrate``).

The paper gives no wheel radius r, vehicle speed V (or nominal creep s0), duration t_k, adhesion
condition or initial state. This search looks for the set that brings Table 3's eight energies closest
to the paper's while the phenomenon stays: the base case (k2 = k3 = 6.9e7, c2 = c3 = 50) must
self-excite at the antisymmetric axle mode.

The search is a full grid over

    r          0.43, 0.46, 0.50, 0.55 m
    s0         0.05, 0.10, 0.15, 0.20, 0.25, 0.30
    adhesion   dry, wet (Eq. 4, Table 1)
    currents   zero (direct-on-line start), steady-state (magnetised start)
    twist0     1e-4, 1e-3 rad

and, for each point, t_k on [0.05, T_MAX] s in steps of 0.01 s: each variant runs once to T_MAX
(reference RK4, h = 1e-4) and E_el(t_k) is read off its cumulative energy. The objective is the RMS of
the relative differences of Table 3's eight entries (the base case counted in both rows, as in the
paper). "Keeps the phenomenon" means, at that t_k: the base case's twist amplitude over the last 20 %
of [0, t_k] is more than 3× its initial value, and its dominant frequency is within 3 % of
√(k2/I_kl)/2π. Points that never satisfy it are reported but not chosen.
"""
from __future__ import annotations

import itertools
import math
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .paper import PAPER_DAMPING_ENERGY, PAPER_STIFFNESS_ENERGY, paper_variants, row_names

GRID = {
    "r": (0.43, 0.46, 0.50, 0.55),
    "s0": (0.05, 0.10, 0.15, 0.20, 0.25, 0.30),
    "adhesion": ("dry", "wet"),
    "currents": ("zero", "steady-state"),
    "twist0": (1e-4, 1e-3),
}
T_MAX = 3.0
T_K = np.round(np.arange(0.05, T_MAX + 1e-9, 0.01), 10)
PAPER = np.array(PAPER_STIFFNESS_ENERGY + PAPER_DAMPING_ENERGY)


@dataclass
class Candidate:
    name: str
    values: dict
    residual: float = math.nan
    t_k: float = math.nan
    phenomenon: bool = False
    energies: list = field(default_factory=list)
    error: str = ""

    @property
    def ok(self):
        return not self.error


def candidate_overrides(values, t_end=T_MAX):
    return {"wheelset": {"r": values["r"]}, "track": {"s0": values["s0"], "adhesion": values["adhesion"]},
            "initial": {"currents": values["currents"], "twist0": values["twist0"]},
            "simulation": {"t_end": t_end, "output_dt": 1e-3, "h": 1e-4, "solver": "reference"}}


def _evaluate(args):
    base, name, values = args
    from ..simulate import simulate
    from ..timeseries import dominant_frequency
    cand = Candidate(name, values)
    try:
        p = base.replace(**candidate_overrides(values))
        series = {}
        for vname, overrides in paper_variants():
            series[vname] = simulate(p.replace(**overrides), "reference", progress=False).timeseries
        order = row_names("stiffness") + row_names("damping")
        # cumulative energy of every variant on the common output grid [kWs]
        t = series[order[0]].t
        cumulative = {}
        for vname, ts in series.items():
            p_el = ts["p_el"]
            cumulative[vname] = np.concatenate([[0.0], np.cumsum(0.5 * (p_el[1:] + p_el[:-1]) * np.diff(ts.t))]) / 1e3
        idx = np.searchsorted(t, T_K - 1e-9)
        E = np.array([cumulative[v][idx] for v in order])  # (8, n_tk)
        rel = (E - PAPER[:, None]) / PAPER[:, None]
        residual = np.sqrt(np.mean(rel * rel, axis=0))
        base_ts = series[row_names("damping")[0]]
        f_axle = math.sqrt(p.drivetrain.k2 / p.drivetrain.I_kl) / (2 * math.pi)
        seed = 0.5 * abs(values["twist0"])
        twist = np.abs(base_ts["twist"])
        ok_tk = np.zeros(T_K.size, dtype=bool)
        for j, tk in enumerate(T_K):
            n = idx[j]
            tail = twist[int(0.8 * n): n + 1]
            if tail.size < 4 or tail.max() <= 3 * seed:
                continue
            sub = _Window(base_ts, n + 1)
            f = dominant_frequency(sub, "twist")
            ok_tk[j] = abs(f - f_axle) < 0.03 * f_axle
        if ok_tk.any():
            j = int(np.argmin(np.where(ok_tk, residual, np.inf)))
            cand.phenomenon = True
        else:
            j = int(np.argmin(residual))
        cand.residual, cand.t_k = float(residual[j]), float(T_K[j])
        cand.energies = [float(e) for e in E[:, j]]
    except Exception as exc:  # recorded, the search goes on
        cand.error = f"{type(exc).__name__}: {exc}"
    return cand


class _Window:
    """The first ``n`` rows of a time series, as the analysis functions expect."""

    def __init__(self, ts, n):
        self._ts, self._n = ts, n

    def __getitem__(self, name):
        return self._ts[name][: self._n]

    def __len__(self):
        return self._n

    @property
    def t(self):
        return self._ts.t[: self._n]


def grid_points():
    keys = list(GRID)
    for combo in itertools.product(*(GRID[k] for k in keys)):
        values = dict(zip(keys, combo))
        name = "r={r:g},s0={s0:g},{adhesion},{currents},twist0={twist0:g}".format(**values)
        yield name, values


class CalibrationInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`calibrate`: ``candidates`` holds the grid points evaluated so far, sorted as a
    whole grid's (a ``KeyboardInterrupt``: a caller that does not know it still stops)."""

    def __init__(self, candidates, total):
        super().__init__(f"interrupted after {len(candidates)} of {total} grid points")
        self.candidates = candidates


def _ranked(candidates):
    return sorted(candidates, key=lambda c: (not c.ok, not c.phenomenon,
                                             c.residual if math.isfinite(c.residual) else math.inf))


def calibrate(base, jobs=None, progress=True):
    """Evaluate the whole grid; returns candidates sorted best first (phenomenon kept, lowest residual).
    Ctrl-C raises :class:`CalibrationInterrupted` with the points evaluated so far."""
    try:
        return _calibrate(base, jobs, progress)
    except _Stopped as stop:
        raise CalibrationInterrupted(_ranked(stop.out), stop.total) from None


class _Stopped(Exception):
    def __init__(self, out, total):
        super().__init__()
        self.out, self.total = out, total


def _calibrate(base, jobs, progress):
    from .study import StudyProgress, default_jobs, end_pool, worker_init
    points = list(grid_points())
    bar = StudyProgress("calibrate", len(points), enabled=progress)
    out = []
    tasks = [(base, name, values) for name, values in points]
    jobs = jobs or default_jobs()
    if jobs == 1:
        try:
            for task in tasks:
                c = _evaluate(task)
                out.append(c)
                bar.step(c)
        except KeyboardInterrupt:
            raise _Stopped(out, len(points)) from None
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=worker_init,
                                 initargs=(os.getpid(),)) as pool:  # workers leave Ctrl-C to this process
            try:
                for fut in as_completed([pool.submit(_evaluate, t) for t in tasks]):
                    c = fut.result()
                    out.append(c)
                    bar.step(c)
            except KeyboardInterrupt:
                end_pool(pool)
                raise _Stopped(out, len(points)) from None
    return _ranked(out)


def calibrated_config(base, best: Candidate):
    """The calibrated parameter set: ``base`` with the best point and its t_k."""
    over = candidate_overrides(best.values, t_end=best.t_k)
    over["simulation"] = {"t_end": best.t_k}
    return base.replace(**over)


def write_calibrated(base, best: Candidate, paths):
    """Write the calibrated config (``base`` with the best point) to each of ``paths``."""
    header = (f"# Calibrated by `wheelset-drive calibrate` (models/analysis/calibrate.py): the grid point closest to\n"
              f"# the paper's Table 3 that keeps the self-excited axle mode. RMS relative difference "
              f"{100 * best.residual:.1f} %.\n# Point: {best.name}, t_k = {best.t_k:g} s.\n")
    text = header + calibrated_config(base, best).to_toml()
    for path in paths:
        Path(path).parent.mkdir(parents=True, exist_ok=True)  # --write into a new folder (checked writable before)
        Path(path).write_text(text, encoding="utf-8")


def write_results(path, candidates):
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("rank,r,s0,adhesion,currents,twist0,t_k,residual,phenomenon,"
                 + ",".join(f"E_{n}" for n in row_names("stiffness") + row_names("damping")) + ",error\n")
        for i, c in enumerate(candidates, 1):
            v = c.values
            energies = c.energies or [math.nan] * 8
            fh.write(f"{i},{v['r']},{v['s0']},{v['adhesion']},{v['currents']},{v['twist0']},{c.t_k},{c.residual},"
                     f"{c.phenomenon}," + ",".join(repr(e) for e in energies) + f",\"{c.error}\"\n")
