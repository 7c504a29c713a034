"""The paper's numerical study as one command: Figs. 3–5, Table 3 and a report (``wheelset-drive paper``)."""
from __future__ import annotations

from pathlib import Path

from ..adhesion import EQ4_DRY, EQ4_WET, POLACH_SETS, PolachLaw
from ..timeseries import twist_amplitude
from .merit import (SATURATION_TOLERANCE, SATURATION_WINDOW_S, axle_torques, creep_power,
                    limit_cycle_axle_torque, energy_until, envelope, hann_spectrum, peak, saturation)
from .paper_claims import (AMPLITUDE_RESOLUTION, Claim, _amplitude_claim, _current_claim, _damping_decides_claim,
                           _frequency_spread, _monotonic, _mrad, _saturated, claims)
from .paper_figures import (CURRENT, PHASE_CURRENT, TWIST, _decades, _label_variant_axes, _plt, _small_multiples,
                            figure_adhesion, figure_axle_torque, figure_spectrogram, figure_variants, readable_log_axis)
from .paper_report import (_FIGURES_SECTION, _assumptions_section, _base_case_note, _fmt, _table3_section,
                           _variants_section, stability_section, write_csv, write_report)
from .paper_study import (BASE_C, BASE_K, PAPER_DAMPING, PAPER_DAMPING_ENERGY, PAPER_STIFFNESS, PAPER_STIFFNESS_ENERGY,
                          PAPER_T_K, SATURATION_T_END, analyse, axle_growth_rate, current_magnitude, paper_variants,
                          row_names, saturation_run, short_t_k_note, spectrum, table3, table3_residual, variant_name)

# The study's parts live in paper_study (variants, the readings of a run, Table 3), paper_claims, paper_figures and
# paper_report; every name this module defined, and those it imported, stays importable from here.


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
            ts_sat, merit = saturation_run(o.result.params, o.result.params.simulation.t_end, SATURATION_T_END)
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
