"""The paper's claims judged under each model variant the package has (``wheelset-drive paper --matrix``):
the paper-literal model, field-oriented control (without and with the active damper), an asymmetric wheelset, creep relaxation (a constant L,
and L following the law's slope) and the law regularized through zero creep, each a full run of the paper's study (``models.analysis.paper``) from the
same base config, in one table with the numbers.
"""
from __future__ import annotations

from pathlib import Path

from .paper import run_paper, short_t_k_note

#: The model variants: (name, what it changes, overrides applied on top of the base config).
MODEL_VARIANTS = (
    ("paper-literal", "the base config as given", {}),  # described from the config: base_description
    ("FOC", "inverter with field-oriented control, T_s = 0.5 ms; the speed PI holds the wheels at the base "
            "creep (rim speed (1 + s0)·V), anti-slip off (runs/foc.toml)",
     {"supply": {"kind": "foc", "T_s": 5e-4},
      "control": {"speed_control": True, "speed_feedback": "wheel", "antislip": False},
      "initial": {"state": "operating-point", "currents": "zero"}}),
    ("active damping", "FOC as above with the active damper on the motor speed, commissioned to each of the study's "
                       "drives (control.damping_commissioning: f0 at the mode it reaches, the phase of its fastest "
                       "decay at K_d = 4000 Nms/rad; docs/foc.md). With equal axle halves it cannot reach the axle "
                       "mode, so its verdicts are the FOC column's",
     {"supply": {"kind": "foc", "T_s": 5e-4},
      "control": {"speed_control": True, "speed_feedback": "wheel", "antislip": False, "active_damping": True,
                  "damping_commissioning": True},
      "initial": {"state": "operating-point", "currents": "zero"}}),
    ("asymmetric", "the right wheel's inertia 5 % above the left's, I_kr = 1.05·I_kl", {"drivetrain": {"I_kr": None}}),
    ("relaxation", "creep-force relaxation, L = 5 mm", {"track": {"relaxation_length": 0.005}}),
    ("relaxation-slope", "creep-force relaxation following the law's slope, L = 5 mm at zero creep, the floor "
                         "0.05·L beyond the peak (track.relaxation = \"slope\", docs/contact.md)",
     {"track": {"relaxation_length": 0.005, "relaxation": "slope"}}),
    ("regularized", "the laws linear through zero creep below s_r = 0.0025 (Polach's initial slope)",
     {"track": {"creep_regularization": 0.0025}}),
)


def base_description(params) -> str:
    """What the base config is, from the config itself (a FOC or asymmetric base is not "line supply, equal
    wheels"): the supply, the wheels, the creep law's lag."""
    supply = (f"inverter with field-oriented control, T_s = {params.supply.T_s * 1e3:g} ms" if params.foc
              else "line supply")
    d = params.drivetrain
    wheels = "equal wheels" if params.symmetric_wheels and d.I_kr in (None, d.I_kl) else "unequal wheels"
    t = params.track
    lag = ("instantaneous creep law" if t.relaxation_length == 0 else
           f"creep relaxation, L = {t.relaxation_length * 1e3:g} mm ({t.relaxation})")
    return f"the base config as given ({supply}, {wheels}, {lag})"


def _resolve(base, name, overrides):
    over = {s: dict(v) for s, v in overrides.items()}
    if name == "asymmetric":
        over["drivetrain"]["I_kr"] = 1.05 * base.drivetrain.I_kl
    if name in ("FOC", "active damping"):
        over["control"]["v_ref"] = base.V * (1.0 + base.s0)  # the wheels' rim speed at the base creep
    return base.replace(**over)


def run_matrix(params, out_dir: Path, solver, jobs, progress=True, variants=None):
    """Run the paper's study under each model variant into ``out_dir/<variant>/`` and write the matrix
    (``claims_matrix.md``, ``claims_matrix.csv``). Returns {variant: claim list}."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results, failures = {}, {}
    chosen = [(name, base_description(params) if name == "paper-literal" else what, over)
              for name, what, over in MODEL_VARIANTS if variants is None or name in variants]
    for name, what, overrides in chosen:
        if progress:
            print(f"paper --matrix: {name}", flush=True)
        try:
            p = _resolve(params, name, overrides)
            _, _, fails, claim_list = run_paper(p, out_dir / name, solver, jobs, progress=progress)
            results[name] = claim_list
            if fails:
                failures[name] = [f"{n}: {e.splitlines()[0]}" for n, e in fails]
        except Exception as exc:  # one variant's failure is recorded; the others still run
            failures[name] = [f"{type(exc).__name__}: {exc}"]
            results[name] = []
    _write(out_dir, chosen, results, failures, short_t_k_note(params))
    return results, failures


def _write(out_dir, chosen, results, failures, note=None):
    claims = []
    for name, _, _ in chosen:
        for claim, _, _ in results.get(name, []):
            if claim not in claims:
                claims.append(claim)
    lines = ["# The paper's claims under each model variant", "",
             "Made by `wheelset-drive paper --matrix`: the paper's study (seven variants, Table 3, the claims) run once "
             "per model variant; each variant's full report is in its folder. Each cell gives the verdict and, in "
             "brackets, the quantity it was judged on: an amplitude claim on the saturated limit-cycle amplitude "
             "(the twist at t_k, a transient, is only the paper's reading, in the numbers below), a stability claim "
             "on the sign of the axle mode's eigenvalue.", ""] + ([f"**Note:** {note}.", ""] if note else []) + [
             "| model variant | what it changes |", "|---|---|"]
    lines += [f"| {name} | {what} |" for name, what, _ in chosen]
    lines += ["", "| claim | " + " | ".join(n for n, _, _ in chosen) + " |",
              "|---|" + "---|" * len(chosen)]
    csv_rows = [["claim"] + [n for n, _, _ in chosen]]
    for claim in claims:
        cells, csv_cells = [], []
        for name, _, _ in chosen:
            hit = next((c for c in results.get(name, []) if c[0] == claim), None)
            if hit is None:
                cells.append("–")
                csv_cells.append("")
            else:
                quantity = getattr(hit, "quantity", "")  # what the verdict was judged on
                cells.append(f"{'**yes**' if hit[1] else 'no'} ({quantity})" if quantity else
                             f"{'**yes**' if hit[1] else 'no'}")
                csv_cells.append(("yes" if hit[1] else "no") + (f"; {quantity}" if quantity else ""))
        lines.append(f"| {claim} | " + " | ".join(cells) + " |")
        csv_rows.append([claim] + csv_cells)
    lines += ["", "## When each claim holds", "",
              "Measured with the package (`docs/paper.md`, `docs/contact.md`, `docs/foc.md`); the matrix above is "
              "one base config, and these say which conditions turn a cell:", "",
              "- *Amplitude falls with damping, frequency stays*: not in the limit cycle. The saturated amplitude is set "
              "by the creep's swing (about 2·s0·V/(r·ω_axle)), not by damping: 5.384 → 5.345 mrad for c2 = 50 → 200 "
              "(−0.7 %, within the 2 % the limit cycle is resolved to). Damping lowers the growth rate, so the "
              "transient at t_k = 1 s (the paper's reading) falls 1.77 → 0.64 mrad: a growth-rate effect. The "
              "frequency is the axle mode's, √(k2/I_kl)/2π.",
              "- *Damping does not decide*: judged on the axle mode's eigenvalue: while the creep's negative damping "
              "r²·N/V·|dμ/ds| (714 Nms/rad at the paper's creep) exceeds c2 = 50–200, Re λ > 0 at every damping and "
              "the mode self-excites, however long a run takes to show it (a constant relaxation length lowers the "
              "growth rate, so a growth factor over a threshold within 1 s can miss it; one that follows the law's "
              "slope, nearly zero on the falling branch, barely lowers it).",
              "- *Amplitude falls, frequency rises with stiffness*: in the saturated limit cycle, where the twist "
              "amplitude is about 2·s0·V/(r·ω_axle) and so falls as 1/√k2; in 1-s runs after a direct-on-line start "
              "(the paper's reading) the amplitude is a growth that has not saturated.",
              "- *Energy rises with stiffness and damping*: not found in its strict form; with relaxation (L = 5 mm) in "
              "the limit cycle the energy rises with damping (+2.3 %) and almost with stiffness; with the lag that follows "
              "the law (relaxation-slope) it rises with damping (+2.7 %) and falls slightly with stiffness (−0.7 %); "
              "never the paper's +27 %.",
              "- *The stator current carries the torsional frequency*: only with unequal wheels (a 5 % inertia or "
              "stiffness difference, or the gear off-centre) in the limit cycle; with equal wheels the axle mode "
              "leaves the rotor at rest. Under FOC the current loop holds ‖i_s‖; the speed signal and the current "
              "vector's angle still carry it (`docs/detect.md`).",
              "- *More damping shortens the convergence time*: not found: the time to 90 % of the saturated amplitude "
              "lengthens with damping (less negative net damping, slower growth).", ""]
    lines += ["", "## The numbers behind each cell", ""]
    for name, _, _ in chosen:
        lines += [f"### {name}", ""]
        for c in results.get(name, []):
            quantity = getattr(c, "quantity", "")
            lines.append(f"- *{c[0]}*: {'yes' if c[1] else 'no'}" + (f" (judged on: {quantity})" if quantity else "")
                         + f". {c[2]}.")
        for f in failures.get(name, []):
            lines.append(f"- failed: {f}")
        lines.append("")
    (out_dir / "claims_matrix.md").write_text("\n".join(lines), encoding="utf-8")
    with open(out_dir / "claims_matrix.csv", "w", encoding="utf-8") as fh:
        for row in csv_rows:
            fh.write(",".join('"' + c.replace('"', "'") + '"' for c in row) + "\n")


__all__ = ["MODEL_VARIANTS", "run_matrix"]
