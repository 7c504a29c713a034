"""The paper study's report, ``report.md`` (``models.analysis.paper``): its assumptions, claims, Table 3,
variants, figures and the eigenvalue section, and the CSV writer of its tables."""
from __future__ import annotations

import json
import math
from pathlib import Path

from .paper_study import BASE_C, BASE_K, PAPER_STIFFNESS, row_names, short_t_k_note, table3_residual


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
