"""The paper's numerical study as one command: Figs. 3–5, Table 3 and a report (``wheelset-drive paper``)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..adhesion import EQ4_DRY, EQ4_WET, POLACH_SETS, PolachLaw
from ..timeseries import twist_amplitude
from .merit import (SATURATION_TOLERANCE, SATURATION_WINDOW_S, axle_torques, creep_power,
                    limit_cycle_axle_torque, energy_until, envelope, hann_spectrum, peak, saturation)

#: Table 3 of the paper: energy consumed [kWs] per variant (the base case is in both rows).
PAPER_STIFFNESS = (1e7, 2e7, 3.5e7, 6.9e7)
PAPER_STIFFNESS_ENERGY = (62.35, 70.44, 76.65, 78.93)
PAPER_DAMPING = (50.0, 100.0, 150.0, 200.0)
PAPER_DAMPING_ENERGY = (78.93, 88.37, 88.59, 93.02)
BASE_K, BASE_C = 6.9e7, 50.0


def variant_name(kind, value):
    return f"k2=k3={value:g}" if kind == "stiffness" else f"c2=c3={value:g}"


def paper_variants():
    """The seven distinct runs of Table 3 as ``(name, overrides)``; the base case is shared."""
    out = []
    for k in PAPER_STIFFNESS:
        out.append((variant_name("stiffness", k), {"drivetrain": {"k2": k, "k3": k, "c2": BASE_C, "c3": BASE_C}}))
    for c in PAPER_DAMPING:
        if c == BASE_C:
            continue
        out.append((variant_name("damping", c), {"drivetrain": {"k2": BASE_K, "k3": BASE_K, "c2": c, "c3": c}}))
    return out


def row_names(kind):
    """Variant names of one row of Table 3, in the paper's order (the base case resolves to its run)."""
    if kind == "stiffness":
        return [variant_name("stiffness", k) for k in PAPER_STIFFNESS]
    return [variant_name("stiffness", BASE_K) if c == BASE_C else variant_name("damping", c) for c in PAPER_DAMPING]


# ----------------------------------------------------------------------------------------------
# Analysis
# ----------------------------------------------------------------------------------------------
def spectrum(ts, column, fraction=0.5):
    """Hann-windowed amplitude spectrum of ``column`` over the last ``fraction`` of the run
    (``models.analysis.merit.hann_spectrum``): what the figures plot and the claims read."""
    return hann_spectrum(ts.t, ts[column], fraction)


def current_magnitude(ts):
    """|i_s| = √(i_α² + i_β²) [A], the stator current vector's length: constant in the electrical
    steady state, so its oscillation shows the mechanical one directly."""
    return np.hypot(ts["i_s_alpha"], ts["i_s_beta"])


def analyse(outcome, params):
    """Figures of one variant for the report: from its spectra over the second half of the run (Hann window,
    interpolated peaks: the spectra Figs. 4 and 5 plot)."""
    ts = outcome.result.timeseries
    s = outcome.result.summary()
    f_twist = peak(*spectrum(ts, "twist"), f_min=5.0)[0]
    mag = current_magnitude(ts)
    f_current, a_current = peak(*hann_spectrum(ts.t, mag, 0.5), f_min=5.0)
    twist0 = abs(params.initial.twist0)
    seed = max(0.5 * twist0, float(np.abs(ts["twist"][: max(2, len(ts) // 50)]).max()))
    return {
        "name": outcome.name,
        "k2": params.drivetrain.k2, "c2": params.drivetrain.c2,
        "E_el_kWs": s["E_el_kWs"], "P_el_kW": s["P_el_kW"],
        "twist_amplitude_rad": twist_amplitude(ts),
        "twist_frequency_Hz": f_twist,
        "axle_frequency_Hz": math.sqrt(params.drivetrain.k2 / params.drivetrain.I_kl) / (2 * math.pi),
        "growth_factor": twist_amplitude(ts) / seed if seed > 0 else math.inf,
        "current_magnitude_frequency_Hz": f_current,
        "current_magnitude_line_A": a_current,
        "current_magnitude_oscillation_A": 0.5 * float(np.ptp(mag[-max(2, len(ts) // 5):])),
        "slip_min": float(min(ts["slip_l"].min(), ts["slip_r"].min())),
        "wall_time_s": s["wall_time_s"],
    }


#: How long each variant runs from its operating point for its saturated limit cycle [s].
SATURATION_T_END = 6.0
PAPER_T_K = 1.0  # s, the paper's run length t_k (Figs. 4-5, Table 3)


def short_t_k_note(params):
    """The note a study run shorter than the paper's t_k carries (None at t_k >= 1 s): the claims judged over
    t_k (the energy, the paper's readings at t_k, the growth factor without eigenvalues) then speak of a shorter
    transient. The eigenvalue and limit-cycle claims do not depend on t_k (their runs are the package's own)."""
    t_k = params.simulation.t_end
    if t_k >= PAPER_T_K:
        return None
    return (f"t_k = simulation.t_end = {t_k:g} s is shorter than the paper's {PAPER_T_K:g} s: the claims judged over "
            f"t_k (the energy E_el over t_k, the twist and growth at t_k) speak of a shorter start transient and are "
            f"not comparable with the paper's; the eigenvalue and limit-cycle verdicts do not depend on t_k")


def saturation_run(params, t_k, t_end=SATURATION_T_END):
    """The variant started at its operating point (no start transient) and run to ``t_end`` with the
    reference solver: (time series, figures of merit). The twist seed is the config's."""
    from ..simulate import simulate
    p = params.replace(initial=dict(state="operating-point", currents="zero"),
                       simulation=dict(t_end=max(t_end, t_k), solver="reference"))
    ts = simulate(p, "reference", progress=False).timeseries
    f_axle = math.sqrt(params.drivetrain.k2 / params.drivetrain.I_kl) / (2 * math.pi)
    sat = saturation(ts, 1.0 / f_axle)
    torques = axle_torques(ts, params.wheelset.press_fit_slip_torque)
    tail = SATURATION_WINDOW_S / float(ts.t[-1])
    creep = creep_power(ts, params)
    return ts, {"saturated_amplitude_rad": sat.amplitude_rad, "saturated": sat.saturated,
                "saturated_frequency_Hz": peak(*hann_spectrum(ts.t, ts["twist"], tail), f_min=5.0)[0],
                "creep_power_kW": creep["P_wheelset_W"] / 1e3, "slip_speed_m_s": creep["slip_speed_m_s"],
                "creep_mean": creep["creep_mean"], "antislip_flag": creep["beyond_antislip"],
                "saturation_change": sat.change, "t90_s": sat.t90_s, "saturation_t_end_s": sat.t_end_s,
                "T_axle_l_amplitude_kNm": torques["l"]["amplitude_Nm"] / 1e3,
                "T_axle_l_max_kNm": torques["l"]["max_Nm"] / 1e3, "T_axle_r_amplitude_kNm": torques["r"]["amplitude_Nm"] / 1e3,
                "T_axle_r_max_kNm": torques["r"]["max_Nm"] / 1e3, "T_axle_l_mean_kNm": torques["l"]["mean_Nm"] / 1e3,
                "press_fit_ratio": max(torques["l"]["press_fit_ratio"], torques["r"]["press_fit_ratio"]),
                "E_el_without_start_kWs": energy_until(ts, t_k) / 1e3}


def axle_growth_rate(params):
    """The axle-antisymmetric mode's growth rate Re λ [1/s] at the variant's operating point, from the
    linearized coupled system (``models.analysis.stability``); NaN where there is no operating point or no
    such mode. The stability claims are judged on its sign."""
    from . import stability as st
    try:
        return float(st.axle_mode(st.modes(params)).growth_rate)
    except (st.NoOperatingPoint, LookupError, ArithmeticError, np.linalg.LinAlgError):
        return math.nan


def table3(rows):
    """Table 3 rows: (kind, value, name, paper kWs, model E kWs, model P kW, relative difference)."""
    by_name = {r["name"]: r for r in rows}
    out = []
    for kind, values, paper in (("stiffness", PAPER_STIFFNESS, PAPER_STIFFNESS_ENERGY),
                                ("damping", PAPER_DAMPING, PAPER_DAMPING_ENERGY)):
        for value, name, e_paper in zip(values, row_names(kind), paper):
            r = by_name.get(name)
            e = r["E_el_kWs"] if r else math.nan
            out.append({"row": kind, "value": value, "variant": name, "paper_kWs": e_paper,
                        "model_E_el_kWs": e, "model_P_el_kW": r["P_el_kW"] if r else math.nan,
                        "relative_difference": (e - e_paper) / e_paper})
    return out


def table3_residual(table):
    """RMS of the relative differences of Table 3's eight entries."""
    d = np.array([row["relative_difference"] for row in table], dtype=float)
    return float(np.sqrt(np.mean(d * d)))


def _monotonic(values, sign):
    d = np.diff(np.asarray(values, dtype=float))
    return bool(np.all(sign * d > 0))


class Claim(tuple):
    """One of the paper's claims judged: unpacks as ``(claim, reproduced, evidence)``; ``quantity`` names
    what the verdict was judged on (the matrix prints it in each cell)."""

    def __new__(cls, claim, reproduced, evidence, quantity):
        self = super().__new__(cls, (claim, bool(reproduced), evidence))
        self.quantity = quantity
        return self

    @property
    def claim(self):
        return self[0]

    @property
    def reproduced(self):
        return self[1]

    @property
    def evidence(self):
        return self[2]


#: A fall of the saturated amplitude counts only beyond the resolution to which the limit cycle is measured
#: (the saturation check's tolerance, ``models.analysis.merit.SATURATION_TOLERANCE``).
AMPLITUDE_RESOLUTION = SATURATION_TOLERANCE


def _mrad(values):
    return ", ".join(f"{1e3 * a:.4g}" for a in values)


def _saturated(rows):
    """The rows' saturated amplitudes and limit-cycle frequencies, or None where a row has no saturation
    run or did not saturate (then the claim is not decided by the limit cycle)."""
    if not all(math.isfinite(r.get("saturated_amplitude_rad", math.nan)) for r in rows):
        return None
    freqs = [r.get("saturated_frequency_Hz", r["twist_frequency_Hz"]) for r in rows]
    return [r["saturated_amplitude_rad"] for r in rows], freqs, all(r.get("saturated", False) for r in rows)


def _amplitude_claim(claim, rows, values, unit, symbol, freq_ok, freq_text):
    """An amplitude claim ("the amplitude falls with ...") judged on the saturated limit-cycle amplitude: it
    falls when it decreases monotonically and by more than AMPLITUDE_RESOLUTION over the row. The twist at
    t_k (a transient still growing after a 1-s run) is given as the paper's reading."""
    transient = [r["twist_amplitude_rad"] for r in rows]
    reading = (f"the paper's reading, the twist at t_k (a transient): {_mrad(transient)} mrad "
               f"({'falls' if _monotonic(transient, -1) else 'does not fall'})")
    over = f" for {symbol} = " + ", ".join(f"{v:g}" for v in values) + f" {unit}"
    sat = _saturated(rows)
    if sat is None:
        freqs = [r["twist_frequency_Hz"] for r in rows]
        return Claim(claim, _monotonic(transient, -1) and freq_ok(freqs),
                     f"no saturation runs: judged on {reading}{over}; frequency {freq_text(freqs)}",
                     "twist at t_k (paper's reading; no limit cycle)")
    amps, freqs, all_sat = sat
    fall = (amps[0] - amps[-1]) / amps[0]
    falls = _monotonic(amps, -1) and fall > AMPLITUDE_RESOLUTION
    ok = all_sat and falls and freq_ok(freqs)
    evidence = (f"saturated limit-cycle twist amplitude {_mrad(amps)} mrad{over} ({-100 * fall:+.2g} % over the row; "
                f"a fall counts beyond the {100 * AMPLITUDE_RESOLUTION:g} % the limit cycle is resolved to); "
                f"limit-cycle frequency {freq_text(freqs)}; {reading}")
    if not all_sat:
        evidence += "; not every run saturated, so the limit cycle does not decide"
    return Claim(claim, ok, evidence, "saturated limit-cycle amplitude")


def _frequency_spread(freqs):
    return (max(freqs) - min(freqs)) / np.mean(freqs)


def _damping_decides_claim(damp):
    """"Damping does not decide whether self-excitation occurs", judged on the sign of the axle mode's
    eigenvalue at each damping: reproduced when the mode is unstable (Re λ > 0) at every damping of the row.
    Without eigenvalues (no operating point), on the growth factor over t_k, labelled as such."""
    claim = "Damping does not decide whether self-excitation occurs"
    grow = [r["growth_factor"] for r in damp]
    reading = ("the paper's reading, the growth of the twist from its seed within t_k: a factor "
               + ", ".join(f"{g:.3g}" for g in grow))
    rates = [r.get("axle_growth_rate_1_s", math.nan) for r in damp]
    over = " for c2 = c3 = " + ", ".join(f"{c:g}" for c in PAPER_DAMPING) + " Nms/rad"
    if not all(math.isfinite(x) for x in rates):
        return Claim(claim, all(g > 3 for g in grow), f"no eigenvalues at the operating point: judged on {reading}"
                     f"{over} (self-excited: > 3)", "growth factor over t_k (no eigenvalues)")
    unstable = [x > 0 for x in rates]
    verdict = ("unstable at every damping" if all(unstable) else "stable at every damping: no self-excitation"
               if not any(unstable) else "the sign changes within the row: damping decides")
    return Claim(claim, all(unstable),
                 "axle-antisymmetric mode's growth rate Re λ = " + ", ".join(f"{x:.4g}" for x in rates) + f" 1/s{over} "
                 f"({verdict}); {reading}", "sign of the axle mode's eigenvalue")


def claims(rows, params=None):
    """Each of the paper's qualitative claims as a :class:`Claim` (claim, reproduced, evidence; quantity)."""
    by = {r["name"]: r for r in rows}
    damp = [by.get(n) for n in row_names("damping")]
    stiff = [by.get(n) for n in row_names("stiffness")]
    out = []
    if all(damp):
        out.append(_amplitude_claim(
            "The amplitude falls with damping while the dominant frequency stays", damp, PAPER_DAMPING, "Nms/rad",
            "c2 = c3", lambda f: _frequency_spread(f) < 0.02,
            lambda f: ", ".join(f"{x:.1f}" for x in f) + f" Hz (spread {100 * _frequency_spread(f):.2f} %)"))
        out.append(_damping_decides_claim(damp))
    if all(stiff):
        axle = ", ".join(f"{r['axle_frequency_Hz']:.1f}" for r in stiff)
        out.append(_amplitude_claim(
            "The amplitude falls with stiffness while the dominant frequency rises", stiff, PAPER_STIFFNESS, "Nm/rad",
            "k2 = k3", lambda f: _monotonic(f, +1),
            lambda f: ", ".join(f"{x:.1f}" for x in f) + f" Hz (axle mode √(k2/I_kl)/2π = {axle} Hz)"))
    if all(stiff) and all(damp):
        es = [r["E_el_kWs"] for r in stiff]
        ed = [r["E_el_kWs"] for r in damp]
        out.append(Claim("The energy rises with stiffness and with damping",
                         _monotonic(es, +1) and _monotonic(ed, +1),
                         "E_el over t_k (Table 3's quantity) = " + ", ".join(f"{e:.2f}" for e in es)
                         + " kWs over the stiffness row; " + ", ".join(f"{e:.2f}" for e in ed) + " kWs over the damping row",
                         "E_el over t_k (Table 3)"))
    base = by.get(row_names("damping")[0])
    if base:
        out.append(_current_claim(base, params))
    if all(damp) and all("t90_s" in r for r in damp):
        t90 = [r["t90_s"] for r in damp]
        sat = [r["saturated"] for r in damp]
        out.append(Claim("More damping shortens the convergence time of the vibration",
                         all(sat) and _monotonic(t90, -1),
                         "time to 90 % of the saturated twist amplitude, started at the operating point: "
                         + ", ".join(f"{t:.3f}" for t in t90) + " s for c2 = c3 = " + ", ".join(f"{c:g}" for c in PAPER_DAMPING)
                         + " Nms/rad" + ("" if all(sat) else " (not every run saturated within "
                                         f"{damp[0]['saturation_t_end_s']:g} s)"), "t90 of the limit cycle"))
    return out


def _current_claim(base, params):
    """The stator current carries the torsional frequency: the ‖i_s‖ line against the twist's frequency."""
    fc, ft = base["current_magnitude_frequency_Hz"], base["twist_frequency_Hz"]
    ok = any(abs(fc - m * ft) < 0.03 * m * ft for m in (1, 2)) and base["current_magnitude_oscillation_A"] > 0.1
    evidence = (f"base case: the stator current magnitude ‖i_s‖ oscillates by "
                f"±{base['current_magnitude_oscillation_A']:.3g} A at {fc:.1f} Hz; the twist's dominant "
                f"frequency is {ft:.1f} Hz")
    if params is not None:
        from ..checks import mechanical_modes
        modes = mechanical_modes(params.replace(drivetrain=dict(k2=BASE_K, k3=BASE_K, c2=BASE_C, c3=BASE_C)))
        evidence += ("; undamped drivetrain modes " + ", ".join(f"{m.frequency_Hz:.1f} Hz (pinion share "
                                                                f"{m.pinion_share:.2f})" for m in modes))
        if params.symmetric_wheels:
            evidence += (". With equal wheels the antisymmetric axle mode leaves pinion, gear and rotor at rest, "
                         "so the motor feels it only through the creep's nonlinearity; the current shows the "
                         "drivetrain modes that move the rotor")
    return Claim("The stator current carries the torsional frequency, so it can monitor the vibration",
                 ok, evidence, "‖i_s‖ spectrum line vs the twist frequency")


# ----------------------------------------------------------------------------------------------
# Figures
# ----------------------------------------------------------------------------------------------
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


# ----------------------------------------------------------------------------------------------
# Report
# ----------------------------------------------------------------------------------------------
def _fmt(x, spec=".4g"):
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def write_report(out_dir: Path, params, solver, rows, table, claim_list, failures, wall, extra_sections=()):
    """``report.md``: the assumptions, the claims, Table 3, the variants and the figures, section by section."""
    lines = _assumptions_section(params, solver, wall)
    if failures:
        lines += ["## Failed variants", ""]
        lines += [f"- **{name}**: {err.splitlines()[0]}" for name, err in failures]
        lines += [""]
    note = short_t_k_note(params)
    lines += ["## The paper's claims", ""] + ([f"**Note:** {note}.", ""] if note else []) + [
              "Each claim is judged on the quantity it speaks of: an amplitude claim on the saturated limit-cycle "
              "amplitude (the figures of merit below; the twist at t_k, a transient still growing, is given as the "
              "paper's reading), a stability claim on the sign of the axle mode's eigenvalue at the operating point "
              "(the linearization of the eigenvalue section), the energy claim on Table 3's E_el over t_k.", "",
              "| claim | reproduced | judged on | evidence |", "|---|---|---|---|"]
    for c in claim_list:
        claim, ok, evidence = c
        lines.append(f"| {claim} | {'yes' if ok else '**no**'} | {getattr(c, 'quantity', '–')} | {evidence} |")
    lines += _table3_section(table)
    lines += _base_case_note(params, rows)
    lines += _variants_section(rows)
    lines += list(_FIGURES_SECTION)
    for section in extra_sections:
        lines += list(section) + [""]
    (out_dir / "report.md").write_text("\n".join(lines), encoding="utf-8")


def _assumptions_section(params, solver, wall):
    sim, tr, w, ini = params.simulation, params.track, params.wheelset, params.initial
    adhesion = tr.adhesion if isinstance(tr.adhesion, str) else json.dumps(tr.adhesion)
    return [
        "# Reproduction of the paper's numerical study",
        "",
        "Produced by `wheelset-drive paper`. Paper: *An analysis of the self-excited torsional vibrations of the "
        "electromechanical drive system* (Sec. 3, Figs. 3–5, Table 3). Readings of the paper and defaults: "
        "`docs/parameters.md`.",
        "",
        "## Parameter set and assumptions",
        "",
        "| what | value | source |",
        "|---|---|---|",
        "| motor, drivetrain, Q, m | as the paper (Sec. 2–3, Table 2) | paper |",
        f"| wheel radius r | {w.r:g} m | assumed (not in the paper) |",
        f"| vehicle speed | V = {params.V:.4g} m/s (s0 = {params.s0:.4g}), constant | "
        f"{'given as V' if tr.V is not None else 'from s0'}; assumed |",
        f"| duration t_k | {sim.t_end:g} s | assumed |",
        f"| adhesion | {adhesion} | assumed: the paper does not say which curve Table 3 used |",
        f"| initial state | twist0 = {ini.twist0:g} rad, currents {ini.currents!r}, rotor and pinion at "
        f"ω_e/p, wheels at χ·ω_e/p | assumed |",
        f"| solver and step | {solver}, h = {sim.h:g} s, output every {sim.output_dt:g} s | RK4, the paper's method |",
        f"| normal force per wheel | N = Q + m/2·g = {params.normal_force:.1f} N | MODEL-NOTES 5 |",
        "",
        f"Wall time of the whole study: {wall:.1f} s.",
        "",
    ]


def _table3_section(table):
    lines = [
        "",
        "## Table 3",
        "",
        "Table 3 is labelled kWs, while Eq. (7) defines a mean power. The comparison uses the energy "
        "E_el = ∫ p_el dt over t_k [kWs]; the mean power P_el = E_el / t_k [kW] is given beside it.",
        "",
        "| row | value | paper [kWs] | model E_el [kWs] | model P_el [kW] | relative difference |",
        "|---|---|---|---|---|---|",
    ]
    for r in table:
        unit = "Nm/rad" if r["row"] == "stiffness" else "Nms/rad"
        lines.append(f"| {r['row']} | {r['value']:g} {unit} | {r['paper_kWs']:.2f} | {_fmt(r['model_E_el_kWs'], '.2f')} | "
                     f"{_fmt(r['model_P_el_kW'], '.1f')} | {_fmt(100 * r['relative_difference'], '+.1f')} % |")
    lines += ["", f"RMS of the relative differences: {100 * table3_residual(table):.1f} %.", ""]
    return lines


def _base_case_note(params, rows):
    sim, ini = params.simulation, params.initial
    try:
        from ..steady_state import operating_point
        op = operating_point(params.replace(drivetrain=dict(k2=BASE_K, k3=BASE_K, c2=BASE_C, c3=BASE_C)), scan=False)
        base_row = next((r for r in rows if r["name"] == row_names("damping")[0]), None)
        note = (f"At its operating point the base case takes P_el = {op.P_el / 1e3:.1f} kW, i.e. "
                f"{op.P_el / 1e3 * sim.t_end:.1f} kWs over t_k = {sim.t_end:g} s.")
        if base_row is not None:
            note += f" The run's {base_row['E_el_kWs']:.1f} kWs include the start"
            if ini.currents == "zero" and ini.state == "synchronous":
                note += (": with zero initial currents the motor is switched on to the line at t = 0, and the "
                         "direct-on-line transient (resistive losses, magnetising) dominates the difference")
            note += "."
        return [note, ""]
    except Exception as exc:  # the note is optional; the table stands
        return [f"(No operating point for the comparison: {exc})", ""]


def _variants_section(rows):
    lines = ["## Variants", "",
             "| variant | twist amplitude [rad] | dominant frequency [Hz] | axle mode [Hz] | growth factor | "
             "‖i_s‖ oscillation [A] at [Hz] | min creep | E_el [kWs] |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['name']} | {_fmt(r['twist_amplitude_rad'])} | {_fmt(r['twist_frequency_Hz'], '.1f')} | "
                     f"{_fmt(r['axle_frequency_Hz'], '.1f')} | {_fmt(r['growth_factor'], '.3g')} | "
                     f"±{_fmt(r['current_magnitude_oscillation_A'], '.3g')} at {_fmt(r['current_magnitude_frequency_Hz'], '.1f')} | "
                     f"{_fmt(r['slip_min'], '.3f')} | {_fmt(r['E_el_kWs'], '.2f')} |")
    lines += ["", "Twist amplitude: half the peak-to-peak twist over the last 20 % of the run. Growth factor: that "
              "amplitude over the initial twist. Dominant frequency: largest peak of the twist spectrum over the "
              "second half of the run.", ""]
    quiet = [r["name"] for r in rows if r["growth_factor"] < 3]
    if quiet:
        lines += [f"Variants whose twist did not grow within t_k: {', '.join(quiet)}. The eigenvalues below say "
                  "whether the axle mode is unstable at the operating point; where it is, the run had not settled "
                  "there (after a direct-on-line start the drive can swing through a large, slow creep oscillation, "
                  "and the symmetric drivetrain mode competes). Started at the operating point "
                  "(`--set initial.state=\"operating-point\"`), such a variant grows as its eigenvalue says.", ""]
    return lines


#: The figures' section of the report: each figure and what its panels show.
_FIGURES_SECTION = (
    "## Figures", "",
    "![Fig. 3](fig3_adhesion.png)", "",
    "Fig. 3: the traction coefficient μ(s) of Eq. (4) with Table 1's dry and wet sets, and Polach's law at "
    "the run's speed; the dotted line is the nominal creep. (a) s from 0 to 1; (b) zoomed on 0–0.05, where the "
    "dry laws peak (Eq. (4) near 0.02, Polach's dry near 0.04) and where an adhesion control would hold the "
    "wheel. Self-excitation needs the operating point on a falling branch, where dμ/ds < 0 acts as negative "
    "damping.", "",
    "![Fig. 4](fig4_damping.png)", "",
    "Fig. 4, the damping row: (a) the twist over the study's run, one small panel per variant so that none "
    "hides another; (b) ‖i_s‖ after the start, where the direct-on-line transient no longer hides the variants "
    "(one panel per variant too); (c, d) the Hann-windowed spectra of the twist and of ‖i_s‖ over the second half, the "
    "spectra the claims read (the peak frequencies in the tables are these, interpolated; (d) one panel per "
    "variant); (e) the α phase current on the last 30 ms; (f) the twist envelope of the saturation runs, from "
    "the seed at the operating point to the limit cycle, on a log scale: its slope is the growth rate, its "
    "plateau the saturated amplitude. Panel (f) is the evidence on the first claim: the four curves rise at "
    "different rates (damping lowers the growth rate, which is why the twist at t_k differs) and, in the paper's "
    "base case, end on nearly the same plateau (the saturated amplitudes of the figures of merit): damping "
    "changes how fast the limit cycle is reached, not its "
    "amplitude.", "",
    "![Fig. 5](fig5_stiffness.png)", "",
    "Fig. 5, the stiffness row, the same panels: the axle mode's frequency rises with √k2 (c), and (f) shows "
    "how the saturated amplitude depends on the stiffness: the curves rise at one rate (the growth rate does "
    "not depend on k2) and saturate on plateaus that fall as 1/√k2.", "",
    "![Fig. 6](fig6_spectrogram.png)", "",
    "Fig. 6: short-time spectra of the twist and of ‖i_s‖ for the base case from its operating point: the "
    "axle line appears and grows, then saturates; where ‖i_s‖ shows no line at that frequency, the motor "
    "does not feel the vibration (equal wheels).", "",
    "![Fig. 7](fig7_axle_torque.png)", "",
    "Fig. 7: the axle load against the press fit's slip torque (dashed, a lower bound): (a) the base case's "
    "axle-half torques in its limit cycle; (b) the limit cycle's torque amplitude and peak over the stiffness "
    "row beside the closed form s0·V/r·√(k2·I_kl) (the figures of merit below give the derivation and "
    "conditions; `wheelset-drive paper --axle-load` maps it over s0 too).", "",
    "Data: `table3.csv`, `variants.csv`, `fig4_damping.csv`, `fig5_stiffness.csv`, and each variant's "
    "`variants/<name>/timeseries.csv` with its `summary.json` and `config.toml`.", "")


def write_csv(path, rows):
    if not rows:
        return
    keys = list(rows[0])
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(keys) + "\n")
        for r in rows:
            fh.write(",".join(repr(r[k]) if isinstance(r[k], float) else str(r[k]) for k in keys) + "\n")


def stability_section(params):
    """The eigenvalue answer to the paper's question whether damping decides self-excitation."""
    from . import stability as st
    lines = ["## Does damping decide whether self-excitation occurs? The eigenvalue answer", "",
             "From the linearized coupled system at the operating point (`wheelset-drive stability`, "
             "`models/analysis/stability.py`): the axle-antisymmetric mode's growth rate, and the damping c2 = c3 at "
             "which it becomes stable, for each stiffness of Table 3.", "",
             "| k2 = k3 [Nm/rad] | axle mode [Hz] | growth rate at c2 = 50 [1/s] | of which from the creep slope [1/s] | "
             "critical c2 = c3 [Nms/rad] |", "|---|---|---|---|---|"]
    try:
        for k in PAPER_STIFFNESS:
            p = params.replace(drivetrain=dict(k2=k, k3=k, c2=BASE_C, c3=BASE_C))
            axle = st.axle_mode(st.modes(p))
            lines.append(f"| {k:g} | {axle.frequency_Hz:.2f} | {axle.growth_rate:.4g} | {_fmt(axle.creep_growth_rate)} | "
                         f"{st.critical_damping(p):.1f} |")
        base = params.replace(drivetrain=dict(k2=BASE_K, k3=BASE_K, c2=BASE_C, c3=BASE_C))
        if base.foc:
            op = st.drive_operating_point(base)
            w = base.drivetrain.chi * op.omega_motor
            c_l, c_r = st.creep_damping(base, w, "l"), st.creep_damping(base, w, "r")
            lines += ["", f"Under field-oriented control the eigenvalues are those of the sampled drive (motor, "
                          f"drivetrain, contact and controller over one sample period, `models/analysis/sampled.py`) "
                          f"at its operating point: creep {op.creep_l:.4g} / {op.creep_r:.4g}, where the creep's slope "
                          f"gives {c_l:.1f} / {c_r:.1f} Nms/rad of damping per wheel. "
                          + " ".join(n[0].upper() + n[1:] + "." for n in op.notes) + " The critical creep is not "
                          "scanned here: under FOC the creep follows the traction controller (its speed reference), not "
                          "s0; map it with `wheelset-drive stability CONFIG --map control.v_ref=...`."]
            return lines
        s_crit = st.critical_creep(base)
        op = st.operating_point(base)
        closed_form = base.symmetric_wheels and base.track.relaxation_length == 0
        c_l = st.creep_damping(base, op.x[5], "l")
        if closed_form:
            lines += ["", f"Base case: the creep's slope gives the axle mode r²·N/V·dμ/ds = {c_l:.1f} Nms/rad of damping "
                          f"per wheel at the operating creep {op.creep_l:.4g}. The critical damping does not depend on the "
                          f"stiffness: with equal wheels and an instantaneous creep law the axle mode is stable exactly "
                          f"when c2 exceeds minus that value, whatever k2. So within the paper's range (50–200 Nms/rad) "
                          f"damping does not decide; the operating point on the adhesion curve does.", "",
                      "Critical nominal creep s0 for the base case (c2 = c3 = 50): the axle mode is unstable for s0 "
                      "between " + " and ".join(f"{s:.4g}" for s in s_crit) + " (the falling branch of the adhesion "
                      "curve, where −r²·N/V·dμ/ds exceeds c2), stable outside."]
        else:
            why = ("the wheels are not alike (inertia, axle half, radius, load or law), so the axle mode is not "
                   "purely antisymmetric and moves the motor" if not base.symmetric_wheels else
                   f"the creep force lags the creep (relaxation length {base.track.relaxation_length:g} m)")
            lines += ["", f"Base case: the creep's slope gives {c_l:.1f} Nms/rad (left wheel) and "
                          f"{st.creep_damping(base, op.x[6], 'r'):.1f} Nms/rad (right wheel) of damping at the operating "
                          f"creeps {op.creep_l:.4g} / {op.creep_r:.4g}. Here {why}: the closed form 'stable when c2 > −c_creep, "
                          f"whatever k2' does not hold, and the critical damping above comes from the eigenvalues alone, "
                          f"for each stiffness.", "",
                      "Critical nominal creep s0 for the base case (c2 = c3 = 50), from the eigenvalues: the axle mode's "
                      "growth rate changes sign at s0 = " + (" and ".join(f"{s:.4g}" for s in s_crit) or "nowhere in [0.001, 1]")
                      + "."]
    except (st.NoOperatingPoint, LookupError) as exc:
        lines += ["", f"Not available for this parameter set: {exc}"]
    return lines


def run_paper(params, out_dir: Path, solver, jobs, progress=True, extra_sections=()):
    """Run the seven variants, write figures, tables and the report. Returns (rows, table, failures)."""
    import time
    from ..output import write_run
    from .study import Phases, StudyProgress, run_variants

    t0 = time.perf_counter()
    note = short_t_k_note(params)
    if note:
        import warnings
        from ..checks import DriveWarning
        warnings.warn(note, DriveWarning, stacklevel=2)
    phases = Phases("paper", enabled=progress)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "variants").mkdir(exist_ok=True)

    def save(outcome):  # each variant is on disk as soon as it finishes
        if outcome.result is not None:
            write_run(out_dir / "variants" / outcome.name, outcome.result)

    outcomes = run_variants(params, paper_variants(), solver, jobs=jobs, progress=progress, label="paper",
                            on_result=save)
    failures = [(o.name, o.error) for o in outcomes if not o.ok]
    good = [o for o in outcomes if o.ok]
    rows = [analyse(o, o.result.params) for o in good]
    # each variant again from its operating point to its limit cycle: saturation, convergence time, axle
    # torques, the energy without the start (reference solver; its own runs, so Table 3 stays the study's)
    sat_runs, sat_notes = {}, []
    phases.begin(f"the figures of merit: {len(good)} saturation runs from the operating points (reference solver)")
    sat_bar = StudyProgress("paper: saturation runs", max(1, len(good)), enabled=progress)
    for o, row in zip(good, rows):
        try:
            ts_sat, merit = saturation_run(o.result.params, o.result.params.simulation.t_end)
            sat_runs[o.name] = ts_sat
            row.update(merit)
        except Exception as exc:  # the variant has no operating point, or the run diverged: say so
            sat_notes.append(f"{o.name}: no saturation run ({type(exc).__name__}: {str(exc).splitlines()[0]})")
        sat_bar.step(o)
    phases.begin("the axle modes' growth rates")
    for o, row in zip(good, rows):
        row["axle_growth_rate_1_s"] = axle_growth_rate(o.result.params)
    table = table3(rows)
    claim_list = claims(rows, params)
    phases.begin("figure 3 of 7: fig3_adhesion.png")
    figure_adhesion(params, out_dir / "fig3_adhesion.png")
    phases.begin("figure 4 of 7: fig4_damping.png")
    figure_variants(good, "damping", out_dir / "fig4_damping.png", out_dir / "fig4_damping.csv", sat_runs)
    phases.begin("figure 5 of 7: fig5_stiffness.png")
    figure_variants(good, "stiffness", out_dir / "fig5_stiffness.png", out_dir / "fig5_stiffness.csv", sat_runs)
    base_name = row_names("damping")[0]
    phases.begin("figures 6 and 7 of 7: fig6_spectrogram.png, fig7_axle_torque.png")
    if base_name in sat_runs:
        figure_spectrogram(sat_runs[base_name], out_dir / "fig6_spectrogram.png",
                           f"Base case ({base_name}) from its operating point: onset and growth")
    figure_axle_torque(rows, sat_runs, params, out_dir / "fig7_axle_torque.png")
    write_csv(out_dir / "table3.csv", table)
    write_csv(out_dir / "variants.csv", rows)
    # the study's config with the solver its variants ran (each variant's own is in variants/<name>/)
    (out_dir / "config.toml").write_text(params.replace(simulation=dict(solver=solver)).to_toml(), encoding="utf-8")
    phases.begin("the report: the stability section")
    sections = [merit_section(rows, params, sat_notes), stability_section(params), *extra_sections]
    write_report(out_dir, params, solver, rows, table, claim_list, failures, time.perf_counter() - t0, sections)
    return rows, table, failures, claim_list


def merit_section(rows, params, notes=()):
    """The figures of merit per variant: twist at t_k and saturated, convergence time, axle torques against
    the press fit, energy with and without the start."""
    pf = params.wheelset.press_fit_slip_torque / 1e3
    lines = ["## Figures of merit per variant", "",
             "Each variant runs a second time from its operating point (no start transient, the same twist seed) "
             f"to {SATURATION_T_END:g} s with the reference solver (`models/analysis/merit.py`). Saturated: the twist "
             f"envelope's mean over the last second within {100 * 0.02:g} % of the second before. t90: the first time "
             "the envelope reaches 90 % of its saturated value. Axle torque: the torque each axle half carries from "
             f"the gear to its wheel, over the last second; its largest value against the press fit's slip torque "
             f"{pf:g} kNm (`wheelset.press_fit_slip_torque`, an assumed order of magnitude: set it from the wheelset's "
             "press-fit record). E_el at t_k: the study's run (with the start); without the start: the same interval "
             "from the operating point.", "",
             "| variant | twist at t_k [mrad] | saturated [mrad] | saturated? | t90 [s] | axle torque l: mean ± amplitude, "
             "max [kNm] | closed form [kNm] | axle torque r: max [kNm] | max / press fit | creep power [kW] | "
             "E_el at t_k [kWs] | without the start [kWs] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "saturated_amplitude_rad" not in r:
            lines.append(f"| {r['name']} | {_fmt(1e3 * r['twist_amplitude_rad'])} | – | – | – | – | – | – | – | – | "
                         f"{_fmt(r['E_el_kWs'], '.2f')} | – |")
            continue
        closed = limit_cycle_axle_torque(params.s0, params.V, params.wheel_radius("l"), r["k2"], params.drivetrain.I_kl,
                                         r["c2"]) / 1e3
        flag = " (beyond anti-slip)" if r["antislip_flag"] else ""
        lines.append(f"| {r['name']} | {_fmt(1e3 * r['twist_amplitude_rad'])} | {_fmt(1e3 * r['saturated_amplitude_rad'])} | "
                     f"{'yes' if r['saturated'] else 'no (' + _fmt(100 * r['saturation_change'], '.2g') + ' %)'} | "
                     f"{_fmt(r['t90_s'], '.3f')} | {_fmt(r['T_axle_l_mean_kNm'], '.3g')} ± {_fmt(r['T_axle_l_amplitude_kNm'], '.3g')}, "
                     f"{_fmt(r['T_axle_l_max_kNm'], '.3g')} | {_fmt(closed, '.3g')} | {_fmt(r['T_axle_r_max_kNm'], '.3g')} | "
                     f"{_fmt(r['press_fit_ratio'], '.2f')} | {_fmt(r['creep_power_kW'], '.3g')}{flag} | {_fmt(r['E_el_kWs'], '.2f')} | "
                     f"{_fmt(r['E_el_without_start_kWs'], '.2f')} |")
    lines += [""] + [f"- {n}" for n in notes]
    lines += _axle_load_notes(rows, params)
    return lines


def _axle_load_notes(rows, params):
    """What the limit cycle's axle torque depends on, the creep power and its anti-slip flag, and the
    press-fit statement with its conditions."""
    pf = params.wheelset.press_fit_slip_torque / 1e3
    slip = next((r for r in rows if "creep_power_kW" in r and r["name"] == row_names("damping")[0]),
                next((r for r in rows if "creep_power_kW" in r), None))
    lines = ["", "Closed form: in the dry limit cycle each wheel's creep swings from about 0 to 2·s0, so its rim speed "
             "by ±s0·V; the axle mode √(k2/I_kl) leaves the gear at rest, so the twist amplitude is 2·s0·V/(r·ω) and "
             "the axle half's torque amplitude s0·V/(r·ω)·√(k2² + (c2·ω)²) ≈ s0·V/r·√(k2·I_kl) "
             "(`models.analysis.merit.limit_cycle_axle_torque`). The axle load is therefore set by two inputs: "
             f"it is linear in the nominal creep (here s0 = {params.s0:.3g}) and grows as √k2; it holds while the "
             "creep swing reaches zero creep (a law with a jump or a steep rise there, equal wheels, the axle mode "
             "the one that self-excites). `wheelset-drive paper --axle-load` maps it over s0 and k2 with the press-fit "
             "line; `runs/consistent_shaft.toml` gives the paper's axle its own G·J/L."]
    if slip is not None:
        thr = params.control.creep_threshold
        lines += ["", f"Creep power: the creep force times the slip speed, summed over the wheelset's two wheels, in the "
                      f"limit cycle: {slip['creep_power_kW']:.3g} kW per wheelset for {slip['name']}, at a mean creep of "
                      f"{slip['creep_mean']:.3g} (slip speed {slip['slip_speed_m_s']:.3g} m/s), permanently. Marked "
                      f"*beyond anti-slip* where a wheel's mean creep exceeds the anti-slip's creep threshold "
                      f"{thr:g} (`control.creep_threshold`): a threshold anti-slip takes torque away above it, and an "
                      "adhesion control holds the creep near the adhesion peak, which for the dry laws lies below it "
                      "(Eq. (4) dry near 0.02, Polach's dry near 0.04; Polach's wet peaks at 0.11–0.15, where the threshold "
                      "anti-slip already acts). No anti-slip would let the drive hold such an operating point "
                      "permanently: it is a load case of the analysis, not of service."]
    risky = [r["name"] for r in rows if r.get("press_fit_ratio", 0) >= 1]
    lines += ["", f"Press fit: the slip torque {pf:g} kNm (`wheelset.press_fit_slip_torque`) is the final press-in force "
                  "times half the seat diameter, F·d/2: friction holding the wheel against turning, at the same contact "
                  "pressure and coefficient as the pressing (e.g. Appl. Sci. 11 (2021) 8862). It is a lower bound: the "
                  "static coefficient exceeds the sliding one of the pressing, and a fit's hold grows after pressing "
                  "as the lubricant goes. Set it from the wheelset's press-fit record."]
    if risky:
        lines += ["", f"In the limit cycle the axle torque's peak reaches that torque for {', '.join(risky)}. A wheel "
                      "could turn on its seat only under these conditions together: this nominal creep held "
                      "permanently (beyond anti-slip where marked), this axle stiffness, and a press fit at its lower "
                      "bound; it is not a general finding."]
    return lines


__all__ = ["paper_variants", "run_paper", "table3", "table3_residual", "claims", "analyse"]
