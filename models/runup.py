"""A train's run-up: the hand integration of the equation of motion over the steady tractive-effort curve, the
comparison of a simulated run-up with it, and its figure (docs/vehicle.md, "A train's run-up").

The hand integration. With the steady tractive effort F(v) of the drive (``models.effort.tractive_effort_curve``:
the control limits T_max, P_max and the machine's envelope, with the steady creep) and the whole train's
running resistance R(v) (the locomotive's and the trailing load's Davis resistance, regularized at rest as in
the model, ``models.contact.running_resistance``), the train obeys m_eff·dv/dt = F(v) − R(v), so

    t(v) = ∫₀ᵛ m_eff dv' / (F(v') − R(v')),        x(v) = ∫₀ᵛ v'·m_eff dv' / (F(v') − R(v')).

m_eff is the translational mass (locomotive and trailing load: ``VehicleParameters.mass``) plus the rotating
inertias reflected to the rim: per axle, at rolling (ω_wheel = v/r̄, ω_motor = ω_wheel/χ, the pinion with the
motor), the kinetic energy ½·(I_kl + I_kr + I_g + (I_s + I_z)/χ²)·(v/r̄)², so

    m_eff = m + Σ_axles (I_kl + I_kr + I_g + (I_s + I_z)/χ²) / r̄².

Neglected: the creep's share in the wheel speed (ω_wheel = v·(1 + s)/r̄, a fraction s of the rotating term),
the trailing load's own rotating wheelsets (give them in the trailing mass: a rotating-mass allowance of a few
per cent), the torque ramp at the start. Both integrals are taken by the trapezoidal rule on a speed grid,
its error estimated from every second point (the curve has a kink at the base speed).

The comparison (:func:`compare`). The simulated time and distance to a speed are read where the simulated V
first reaches it (linear interpolation between rows). The simulated tractive effort, over the steady curve, is
what the train feels: m_eff·dV/dt + R(V), dV/dt by a central difference over a window of the rows; it is
compared with F(V) outside transients (after the ramp, below the speed where the speed controller takes over).
"""
from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .parameters import SOLVERS, ConfigError

#: the run-up test's tolerance on time and distance against the hand integration (issue 20)
RUNUP_RTOL = 0.02
#: the tolerance of the simulated tractive effort over the steady curve outside transients (issue 20)
EFFORT_RTOL = 0.03


def rotating_mass(vehicle) -> float:
    """Σ_axles (I_kl + I_kr + I_g + (I_s + I_z)/χ²)/r̄² [kg]: every axle's rotating inertias reflected to the rim
    (module docstring)."""
    total = 0.0
    for p in vehicle.axles:
        d = p.drivetrain
        r = 0.5 * (p.wheel_radius("l") + p.wheel_radius("r"))
        total += (d.I_kl + d.I_kr + d.I_g + (d.I_s + d.I_z) / d.chi ** 2) / r ** 2
    return total


def effective_mass(vehicle) -> float:
    """m_eff [kg]: the translational mass of the train plus :func:`rotating_mass`."""
    return float(vehicle.mass) + rotating_mass(vehicle)


def train_resistance(vehicle, v) -> np.ndarray:
    """R(v) [N] of the whole train (locomotive and trailing load) at the speeds ``v`` [m/s]."""
    return np.array([sum(vehicle.running_resistances(float(x))) for x in np.atleast_1d(v)])


@dataclass
class HandRunup:
    """The hand integration on its speed grid: t(v) [s], x(v) [m], F(v), R(v) [N], and m_eff [kg]."""

    v: np.ndarray
    t: np.ndarray
    x: np.ndarray
    F: np.ndarray
    R: np.ndarray
    m_eff: float
    curve: object = field(repr=False, default=None)   # the models.effort.EffortCurve of the last grid

    def at(self, v):
        """(t, x) at the speed ``v`` [m/s] (interpolated on the grid)."""
        return float(np.interp(v, self.v, self.t)), float(np.interp(v, self.v, self.x))


def _integrate(v, F, R, m_eff):
    a = F - R
    if np.any(a <= 0.0):
        k = int(np.argmax(a <= 0.0))
        raise ConfigError(f"the steady tractive effort {F[k] / 1e3:.1f} kN does not exceed the running resistance "
                          f"{R[k] / 1e3:.1f} kN at {v[k]:.3g} m/s ({3.6 * v[k]:.4g} km/h): the train does not reach "
                          f"{v[-1]:.4g} m/s; allowed: a speed below where F(v) = R(v)")
    g = m_eff / a
    t = np.concatenate(([0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(v))))
    x = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] * g[1:] + v[:-1] * g[:-1]) * np.diff(v))))
    return t, x


def hand_runup(vehicle, v_end, n=128, rtol=1e-3, effort=None) -> HandRunup:
    """The hand integration (module docstring) from standstill to ``v_end`` [m/s] on ``n`` equal speed
    intervals. ``effort``: a function of the speeds [m/s] giving F [N] (default: the steady curve
    ``models.effort.tractive_effort_curve``'s delivered effort, evaluated once per grid speed). The
    quadrature's error is estimated from the same values on every second point (the trapezoidal rule's error
    falls 4× per halving, so the difference is ≈ 3× the error): more than ``rtol`` of t or x is refused."""
    from .effort import tractive_effort_curve
    if not (isinstance(v_end, (int, float)) and math.isfinite(v_end) and v_end > 0):
        raise ConfigError(f"hand_runup(v_end={v_end!r}): must be a speed > 0 [m/s]")
    if not (isinstance(n, int) and n >= 4 and n % 2 == 0):
        raise ConfigError(f"hand_runup(n={n!r}): must be an even number of speed intervals >= 4")
    m_eff = effective_mass(vehicle)
    v = np.linspace(0.0, float(v_end), n + 1)
    curve = None
    if effort is None:
        curve = tractive_effort_curve(vehicle, v)
        F = np.asarray(curve.F, dtype=float)
    else:
        F = np.asarray(effort(v), dtype=float)
    R = train_resistance(vehicle, v)
    t, x = _integrate(v, F, R, m_eff)
    t2, x2 = _integrate(v[::2], F[::2], R[::2], m_eff)
    err = max(abs(t[-1] - t2[-1]) / t[-1], abs(x[-1] - x2[-1]) / x[-1]) / 3.0
    if err > rtol:
        raise ConfigError(f"hand_runup: the quadrature's estimated error {err:.2g} exceeds {rtol:g} with {n} speed "
                          f"intervals: give a larger n")
    return HandRunup(v, t, x, F, R, m_eff, curve)


def reached(ts, v):
    """(t, x) where the simulated speed first reaches ``v`` [m/s] (linear interpolation), or None."""
    V, t, x = ts["V"], ts.t, ts["x_vehicle"]
    above = np.nonzero(V >= v)[0]
    if above.size == 0 or above[0] == 0:
        return None
    k = int(above[0])
    w = (v - V[k - 1]) / (V[k] - V[k - 1])
    return float(t[k - 1] + w * (t[k] - t[k - 1])), float(x[k - 1] + w * (x[k] - x[k - 1]))


def simulated_effort(ts, vehicle, window=1.0):
    """(t, V, F_sim) of the simulated run: F_sim = m_eff·dV/dt + R(V) [N], dV/dt a central difference over
    ``window`` seconds of rows (the train's own tractive effort, rotating parts included)."""
    t, V = ts.t, ts["V"]
    dt = float(np.median(np.diff(t)))
    k = max(1, int(round(0.5 * window / dt)))
    if len(t) <= 2 * k:
        raise ConfigError(f"the run has {len(t)} rows: too short for a {window:g} s window of the acceleration")
    a = (V[2 * k:] - V[:-2 * k]) / (t[2 * k:] - t[:-2 * k])
    mid = slice(k, len(t) - k)
    return t[mid], V[mid], effective_mass(vehicle) * a + train_resistance(vehicle, V[mid])


@dataclass
class RunupComparison:
    """The simulated run-up against the hand integration: time and distance to ``v`` and the effort over the
    steady curve outside transients (``effort_error``: the largest |F_sim/F − 1| there)."""

    v: float
    t_sim: float
    x_sim: float
    t_hand: float
    x_hand: float
    effort_error: float
    effort_speeds: tuple        # (lowest, highest) speed [m/s] of the compared span

    @property
    def t_error(self):
        return self.t_sim / self.t_hand - 1.0

    @property
    def x_error(self):
        return self.x_sim / self.x_hand - 1.0

    def to_dict(self):
        return {"v_m_s": self.v, "v_km_h": 3.6 * self.v, "t_sim_s": self.t_sim, "t_hand_s": self.t_hand,
                "t_rel_error": self.t_error, "x_sim_m": self.x_sim, "x_hand_m": self.x_hand,
                "x_rel_error": self.x_error, "effort_max_rel_error": self.effort_error,
                "effort_span_m_s": list(self.effort_speeds)}


def compare(ts, vehicle, v, hand=None, t_transient=None, v_controlled=None, window=1.0) -> RunupComparison:
    """The simulated run ``ts`` (a vehicle time series) against the hand integration to the speed ``v`` [m/s].
    The effort is compared from ``t_transient`` (default: the torque ramp's duration T_max/ramp_rate plus the
    window) up to ``v_controlled`` (default: 0.98·v, or 0.95·v_ref with the speed controller, where it starts to
    take torque off)."""
    hand = hand or hand_runup(vehicle, v)
    got = reached(ts, v)
    if got is None:
        raise ConfigError(f"the simulated run does not reach {v:g} m/s (it ends at {ts['V'][-1]:.4g} m/s, "
                          f"t = {ts.t[-1]:g} s): give a longer simulation.t_end or a lower speed")
    c = vehicle.axles[0].control
    if t_transient is None:
        t_transient = c.T_max / c.ramp_rate + window
    if v_controlled is None:
        v_controlled = min(0.98 * v, 0.95 * c.v_ref) if c.speed_control else 0.98 * v
    t, V, F_sim = simulated_effort(ts, vehicle, window)
    keep = (t >= t_transient) & (V <= v_controlled)
    if not np.any(keep):
        raise ConfigError("no rows outside the transients to compare the effort on: run longer")
    F_hand = np.interp(V[keep], hand.v, hand.F)
    err = float(np.max(np.abs(F_sim[keep] / F_hand - 1.0)))
    t_h, x_h = hand.at(v)
    return RunupComparison(v=float(v), t_sim=got[0], x_sim=got[1], t_hand=t_h, x_hand=x_h, effort_error=err,
                           effort_speeds=(float(V[keep].min()), float(V[keep].max())))


def plot_runup(ts, vehicle, hand, path, title=""):
    """``runup.png``: (a) speed against time, simulated and t(v) of the hand integration; (b) the tractive
    effort against speed, simulated over the steady curve, the specified envelope and the adhesion limit;
    (c) each axle's axle torques; (d) each axle's creep; (e) each axle's wheel loads."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(5, 1, figsize=(9, 15), constrained_layout=True)
    ax = axes[0]
    ax.plot(ts.t, 3.6 * ts["V"], label="simulated")
    ax.plot(hand.t, 3.6 * hand.v, "--", label="hand integration t(v)")
    ax.set(xlabel="t [s]", ylabel="V [km/h]", title=title or "run-up")
    ax.legend()
    ax = axes[1]
    t, V, F_sim = simulated_effort(ts, vehicle)
    ax.plot(3.6 * V, F_sim / 1e3, lw=0.8, label="simulated m_eff·dV/dt + R(V)")
    ax.plot(3.6 * hand.v, hand.F / 1e3, "--", label="steady curve F(v)")
    if hand.curve is not None:
        ax.plot(3.6 * hand.v, hand.curve.F_spec / 1e3, ":", label="specified min(F_start, P/v)")
        ax.plot(3.6 * hand.v, hand.curve.F_adhesion / 1e3, "-.", lw=0.8, label="adhesion limit")
    ax.plot(3.6 * hand.v, hand.R / 1e3, label="running resistance R(v)")
    ax.set(xlabel="V [km/h]", ylabel="tractive effort [kN]", ylim=(0, None))
    ax.legend(fontsize=8)
    for ax, (what, unit, scale, cols) in zip(axes[2:], (
            ("axle torque", "kNm", 1e-3, ("T_axle_l", "T_axle_r")), ("creep", "–", 1.0, ("slip_l", "slip_r")),
            ("wheel load", "kN", 1e-3, ("N_l", "N_r")))):
        for name in ts.drive_names:
            for col, style in zip(cols, ("-", ":")):
                ax.plot(ts.t, scale * ts[f"{name}.{col}"], style, lw=0.8, label=f"{name}.{col}")
        ax.set(xlabel="t [s]", ylabel=f"{what} [{unit}]")
        ax.legend(fontsize=7, ncol=4)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_runup(config, out=None, speed_kmh=None, solver=None, overrides=(), progress=True):
    """Run the vehicle config ``config`` (with progress), then write into ``out`` (default
    out/<config name>-runup) the run's own files (timeseries.csv, config.toml, summary.json), hand_runup.csv,
    runup.json (simulated against the hand integration at ``speed_kmh``, default 0.95 × the speed controller's
    v_ref, or 0.95 × the run's end speed without one) and runup.png. Returns (RunupComparison, out folder,
    report dict). ``wheelset-drive runup`` and ``python -m models.runup`` call it."""
    import time

    from .output import write_run
    from .simulate import SimulationInterrupted, simulate
    from .vehicle import load_vehicle_config
    vehicle = load_vehicle_config(config, list(overrides))
    c = vehicle.axles[0].control
    if speed_kmh is not None and not (math.isfinite(speed_kmh) and speed_kmh > 0):
        raise ConfigError(f"--speed {speed_kmh!r}: must be a speed > 0 [km/h]")
    if speed_kmh is None and not c.speed_control:
        raise ConfigError("give --speed KM/H: without control.speed_control there is no v_ref to run up to")
    v = speed_kmh / 3.6 if speed_kmh else 0.95 * c.v_ref
    if c.speed_control and v > c.v_ref:
        raise ConfigError(f"--speed {3.6 * v:g} km/h: above control.v_ref = {c.v_ref:g} m/s ({3.6 * c.v_ref:.4g} km/h), "
                          f"where the speed controller holds the train; allowed: 0 < --speed <= {3.6 * c.v_ref:.4g}")
    if progress:  # the steady effort curve at each of its speeds, for every axle: tens of seconds for a Bo'Bo'
        print(f"runup: the hand integration to {3.6 * v:.4g} km/h (the steady tractive effort at 129 speeds, "
              f"{vehicle.n_axles} axles) before the run", file=sys.stderr, flush=True)
    t_hand = time.perf_counter()
    hand = hand_runup(vehicle, v)
    if progress:
        print(f"runup: hand integration done in {time.perf_counter() - t_hand:.1f} s: {3.6 * v:.4g} km/h after "
              f"{hand.t[-1]:.1f} s", file=sys.stderr, flush=True)
    _check_duration(vehicle, hand, v)
    out = Path(out or f"out/{Path(config).stem}-runup")
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        result = simulate(vehicle, solver, progress=progress)
    except SimulationInterrupted as exc:  # Ctrl-C: the rows so far, summary.json status "interrupted"
        write_run(out, exc.result)
        raise SimulationInterrupted(f"{exc}: written to {out}/ (summary.json status \"interrupted\"); runup does "
                                    f"not resume: rerun it with --force to replace this partial result",
                                    exc.result) from None
    wall = time.perf_counter() - t0
    write_run(out, result)
    cmp = compare(result.timeseries, vehicle, v, hand)
    np.savetxt(out / "hand_runup.csv", np.column_stack([hand.v, hand.t, hand.x, hand.F, hand.R]), delimiter=",",
               header="v [m/s],t [s],x [m],F [N],R [N]", comments="")
    report = {**cmp.to_dict(), "m_eff_kg": hand.m_eff, "wall_time_s": wall, "solver": result.solver,
              "simulated_s": float(result.timeseries.t[-1])}
    (out / "runup.json").write_text(json.dumps(report, indent=2) + "\n")
    plot_runup(result.timeseries, vehicle, hand, out / "runup.png", title=Path(config).stem)
    return cmp, out, report


def _check_duration(vehicle, hand, v):
    """Refuse, before the run, a simulation.t_end shorter than the hand integration's time to ``v``: the run
    could not reach the speed it is to be compared at."""
    t_end = vehicle.simulation.t_end
    if hand.t[-1] > t_end:
        raise ConfigError(f"simulation.t_end = {t_end:g} s: the hand integration reaches {3.6 * v:.4g} km/h only at "
                          f"t = {hand.t[-1]:.4g} s, so the run could not be compared there; allowed: a t_end above "
                          f"{hand.t[-1]:.4g} s (e.g. --set simulation.t_end={1.1 * hand.t[-1]:.0f}), or a lower --speed")


def report_line(cmp, out, report) -> str:
    return (f"to {3.6 * cmp.v:.1f} km/h: t = {cmp.t_sim:.2f} s simulated, {cmp.t_hand:.2f} s by hand "
            f"({100 * cmp.t_error:+.2f} %); x = {cmp.x_sim:.1f} m, {cmp.x_hand:.1f} m ({100 * cmp.x_error:+.2f} %); "
            f"effort within {100 * cmp.effort_error:.2f} % of the steady curve; wall {report['wall_time_s']:.1f} s; "
            f"written: {out}")


def main(argv=None) -> int:
    """``python -m models.runup CONFIG [--out DIR] [--speed KM/H] [--solver S] [--set key=value ...]``: the same
    as ``wheelset-drive runup`` (:func:`run_runup`)."""
    import argparse
    ap = argparse.ArgumentParser(prog="python -m models.runup", description=run_runup.__doc__)
    add_arguments(ap)
    args = ap.parse_args(argv)
    try:
        cmp, out, report = run_runup(args.config, args.out, args.speed, args.solver, args.set or ())
    except ConfigError as exc:
        print(f"runup: error: {exc}", file=sys.stderr)
        return 2
    print(report_line(cmp, out, report))
    return 0


def add_arguments(p) -> None:
    """The run-up command's arguments (``wheelset-drive runup``, ``python -m models.runup``)."""
    p.add_argument("config", help="TOML vehicle config (e.g. runs/traxx_runup_1000t.toml)")
    p.add_argument("--out", metavar="DIR", default=None, help="output folder (default: out/<config name>-runup)")
    p.add_argument("--speed", type=float, default=None, metavar="KM/H",
                   help="compare at this speed [km/h] (default: 0.95 × the speed controller's v_ref)")
    p.add_argument("--solver", default=None, choices=SOLVERS, help="solver (default: simulation.solver of the config)")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override one parameter (repeatable)")


if __name__ == "__main__":
    raise SystemExit(main())
