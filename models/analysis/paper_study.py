"""The paper's study (``models.analysis.paper``): Table 3's values, its seven variants, and what is read from
each run: the spectra, the figures of one variant, its saturation run from the operating point, its axle
mode's growth rate, and Table 3 itself."""
from __future__ import annotations

import math

import numpy as np

from ..timeseries import twist_amplitude
from .merit import SATURATION_WINDOW_S, axle_torques, creep_power, energy_until, hann_spectrum, peak, saturation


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
