"""What gear backlash changes in the paper's seven variants (issue 22 item 5; docs/drivetrain.md, "Gear
backlash"): each variant of Table 3 with the paper's rigid gear and with the compliant mesh of
runs/backlash.toml (a gap, a contact stiffness from ISO 6336's c_γ, contact damping), and with that mesh
without its gap (the same k_c and c_c, backlash 0: what the gap itself changes); reference solver.

    python runs/backlash_variants.py [--out DIR] [--force] [--backlash-mm 0.3]

Two runs per variant and gear: the paper's 1-s direct-on-line start (Table 3's energy, the twist at t_k = 1 s:
the paper's reading) and the saturated limit cycle, started at the operating point and run 6 s
(``models.analysis.paper.saturation_run``, the amplitude claims' quantity). Per run: the electric energy, the
twist amplitude and frequency, the mesh torque's range and how often it reverses (contact changes flank), the
share of time in the gap, the axle torque, and the axle mode's growth rate from the eigenvalues
(``models.analysis.paper.axle_growth_rate``: with the mesh in contact at the operating point, k_c in series) and
the drivetrain-symmetric mode's (the one the gear wheel takes part in).
Writes ``backlash_variants.csv``, ``backlash_variants.png`` and ``backlash_variants.md`` to ``--out`` (default
out/backlash, numbered -2, -3, ... where it holds a result).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from models import load_config, loads_config, simulate
from models.analysis.merit import peak
from models.analysis import stability
from models.analysis.paper import axle_growth_rate, hann_spectrum, paper_variants, saturation_run
from models.output import add_out_options, script_out
from models.timeseries import twist_amplitude

HERE = Path(__file__).resolve().parent
PITCH_RADIUS_M = 0.388  # the gear wheel's pitch radius of runs/backlash.toml (a = 0.45 m, ratio 6.25)


def reversals(T_mesh):
    """How often the mesh torque changes sign (zeros, the gap, skipped): each is a flank change."""
    s = np.sign(T_mesh[T_mesh != 0.0])
    return int(np.count_nonzero(s[1:] != s[:-1]))


def figures(ts, params):
    """The figures of one run ``ts`` (a TimeSeries) of ``params``."""
    d = params.drivetrain
    delta = d.chi * ts["phi_pinion"] - ts["phi_gear"]
    in_gap = float(np.mean(np.abs(delta) < 0.5 * d.backlash)) if d.mesh_stiffness is not None else 0.0
    f = peak(*hann_spectrum(ts.t, ts["twist"], 0.5), f_min=5.0)[0]
    return {"twist_amplitude_mrad": 1e3 * twist_amplitude(ts), "twist_frequency_Hz": f,
            "T_mesh_min_kNm": float(ts["T_mesh"].min()) / 1e3, "T_mesh_max_kNm": float(ts["T_mesh"].max()) / 1e3,
            "mesh_reversals": reversals(ts["T_mesh"]), "time_in_gap": in_gap,
            "T_axle_l_max_kNm": float(np.abs(ts["T_axle_l"]).max()) / 1e3}


def run_variant(name, params):
    """The rows (1-s start and saturated) of one variant's ``params``."""
    r = simulate(params, "reference", progress=False)
    d = params.drivetrain
    gear = "rigid" if d.mesh_stiffness is None else ("backlash" if d.backlash > 0 else "mesh, no gap")
    row = {"variant": name, "gear": gear, "E_el_kWs": r.E_el / 1e3}
    row.update({f"start_{k}": v for k, v in figures(r.timeseries, params).items()})
    ts_sat, merit = saturation_run(params, params.simulation.t_end)
    row.update({f"saturated_{k}": v for k, v in figures(ts_sat, params).items()})
    row["saturated_amplitude_mrad"] = 1e3 * merit["saturated_amplitude_rad"]
    row["saturated"] = merit["saturated"]
    row["axle_growth_rate_1_s"] = axle_growth_rate(params)
    sym = [m for m in stability.modes(params) if m.name == "drivetrain-symmetric"]
    row["symmetric_growth_rate_1_s"] = sym[0].growth_rate if sym else float("nan")
    row["symmetric_frequency_Hz"] = sym[0].frequency_Hz if sym else float("nan")
    return row, r.timeseries, ts_sat


def write_csv(path, rows):
    keys = list(rows[0])
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(keys) + "\n")
        for row in rows:
            fh.write(",".join(f"{row[k]:.6g}" if isinstance(row[k], float) else str(row[k]) for k in keys) + "\n")


def plot(path, runs, rows, label):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    for ax, name in zip(axes[0], ("k2=k3=6.9e+07", "k2=k3=3.5e+07")):
        for gear, color in (("rigid", "0.4"), ("mesh, no gap", "C0"), ("backlash", "C3")):
            ts = runs[name, gear]
            ax.plot(ts.t, ts["T_mesh"] / 1e3, color=color, lw=0.5, alpha=0.8, label=f"{gear}")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set(title=f"{name}: mesh torque, 1-s start", xlabel="$t$ [s]", ylabel=r"$T_\mathrm{mesh}$ [kNm]")
        ax.legend(loc="upper right", fontsize=8)
    names = [r["variant"] for r in rows if r["gear"] == "rigid"]
    x = np.arange(len(names))
    for ax, key, ylabel in ((axes[1, 0], "saturated_amplitude_mrad", "saturated twist amplitude [mrad]"),
                            (axes[1, 1], "E_el_kWs", r"$E_\mathrm{el}$ over the 1-s start [kWs]")):
        for j, (gear, color) in enumerate((("rigid", "0.5"), ("mesh, no gap", "C0"), ("backlash", "C3"))):
            vals = [next(r[key] for r in rows if r["variant"] == n and r["gear"] == gear) for n in names]
            ax.bar(x + (j - 1) * 0.27, vals, 0.27, color=color, label=gear)
        ax.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(ylabel)
        if key == "E_el_kWs":  # the differences are a few per cent: not from zero
            low = min(r[key] for r in rows)
            ax.set_ylim(0.98 * low, 1.01 * max(r[key] for r in rows))
        ax.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"The paper's seven variants, rigid gear and {label}")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def report(path, rows, label):
    cols = ("E_el_kWs", "start_twist_amplitude_mrad", "start_T_mesh_min_kNm", "start_T_mesh_max_kNm",
            "start_mesh_reversals", "start_time_in_gap", "saturated_amplitude_mrad", "saturated_twist_frequency_Hz",
            "saturated_T_mesh_min_kNm", "saturated_T_mesh_max_kNm", "saturated_mesh_reversals",
            "saturated_time_in_gap", "saturated_T_axle_l_max_kNm", "axle_growth_rate_1_s", "symmetric_frequency_Hz",
            "symmetric_growth_rate_1_s")
    lines = [f"# The paper's seven variants with gear backlash ({label})", "",
             "Made by `python runs/backlash_variants.py`; reference solver. `start_`: the paper's 1-s direct-on-line "
             "start (Table 3's run; the twist at t_k = 1 s is the paper's reading, a transient). `saturated_`: from "
             "the operating point to the limit cycle, 6 s (the amplitude's quantity). Reversals: sign changes of the "
             "mesh torque (the pinion changes flank). Growth rates: Re λ of the axle-antisymmetric and the drivetrain-symmetric "
             "modes at the operating point (the mesh in contact there: k_c in series).", "",
             "| variant | gear | " + " | ".join(cols) + " |", "|" + "---|" * (len(cols) + 2)]
    for r in rows:
        lines.append(f"| {r['variant']} | {r['gear']} | " + " | ".join(
            f"{r[c]:.4g}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_out_options(ap, "out/backlash")
    ap.add_argument("--backlash-mm", type=float, default=None,
                    help="circumferential backlash at the gear wheel's pitch circle [mm] (default: runs/backlash.toml)")
    args = ap.parse_args(argv)
    mesh = load_config(HERE / "backlash.toml")
    if args.backlash_mm is not None:  # refused here, before any run, if negative (drivetrain.backlash >= 0)
        mesh = mesh.replace(drivetrain=dict(backlash=args.backlash_mm * 1e-3 / PITCH_RADIUS_M))
    out = script_out(ap, args, inputs=[HERE / "backlash.toml"])
    d = mesh.drivetrain
    label = (f"k_c = {d.mesh_stiffness:.3g} Nm/rad, backlash {d.backlash * 1e3:.3g} mrad "
             f"({d.backlash * PITCH_RADIUS_M * 1e3:.3g} mm at r_2 = {PITCH_RADIUS_M} m), c_c = {d.mesh_damping:.3g} Nms/rad")
    rigid = loads_config("")
    rows, runs = [], {}
    for name, overrides in paper_variants():
        for gear, base in (("rigid", rigid), ("mesh, no gap", mesh.replace(drivetrain=dict(backlash=0.0))),
                           ("backlash", mesh)):
            row, ts, _ = run_variant(name, base.replace(**overrides))
            rows.append(row)
            runs[name, gear] = ts
            print(f"{name:16s} {gear:8s} E_el {row['E_el_kWs']:7.2f} kWs, T_mesh {row['start_T_mesh_min_kNm']:7.1f} .. "
                  f"{row['start_T_mesh_max_kNm']:6.1f} kNm ({row['start_mesh_reversals']} reversals), saturated "
                  f"{row['saturated_amplitude_mrad']:.4g} mrad at {row['saturated_twist_frequency_Hz']:.1f} Hz, "
                  f"growth {row['axle_growth_rate_1_s']:.3g} 1/s", flush=True)
    write_csv(out / "backlash_variants.csv", rows)
    plot(out / "backlash_variants.png", runs, rows, label)
    report(out / "backlash_variants.md", rows, label)
    print(f"written: {out}/backlash_variants.csv, .png, .md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
