"""runs/foc_active_damping.toml with and without the active damper, on the paper's symmetric wheelset and with
the gear off-centre, and one figure per wheelset (docs/foc.md, "Active damping").

    python runs/foc_active_damping.py [--out DIR] [--force] [--robustness]

Each run starts at the sampled drive's operating point with a 1e-4 rad twist seed. Writes each run's folder
and ``<wheelset>.png``: the axle twist φ_wheel_l − φ_wheel_r, the left axle half's torque, T_ref and the
motor torque, ‖i_s‖. Prints the twist's peak-to-peak over the last 0.1 s, the mean tractive effort (the two
creep torques over the wheel radius) and the axle mode's eigenvalue from the sampled map.

``growth.csv`` and ``growth.png``: the sampled map's growth rates (delay and zero-order hold exact; the loop's
filter in the map) of the axle mode and of the fastest other mode against the damper's gain and against s0,
on the off-centre wheelset, the other filter settings those of the .toml (:func:`growth_table`).

``robustness.csv`` (``--robustness``): the axle mode's growth rate over s0 × k2 × wheel inertias (±30 %) without
the damper, with the fixed filter and with the damper commissioned to each drive (:func:`robustness_table`).
"""
import argparse
from pathlib import Path

import numpy as np

from models import load_config, simulate
from models.analysis.damper_commissioning import commissioned, damped_modes
from models.analysis.stability import modes
from models.output import add_out_options, script_out, write_run

HERE = Path(__file__).resolve().parent
WHEELSETS = {"symmetric": ["drivetrain.k2=6.9e7", "drivetrain.k3=6.9e7"], "off_centre": []}
GAINS = (0.0, 1000.0, 2000.0, 4000.0, 6000.0, 8000.0)
S0S = (0.02, 0.05, 0.1, 0.2, 0.3)
FACTORS = (0.7, 1.0, 1.3)  # ±30 % in k2 and in the wheel inertias I_kl = I_kr


def robustness_table(params, s0s=S0S, factors=FACTORS):
    """Rows over s0 × k2 × wheel inertias (each ×0.7, 1, 1.3) of the sampled map: the axle mode's frequency and
    growth rate without the damper, with the .toml's fixed filter and with the damper commissioned to that
    drive (``models.analysis.damper_commissioning``: f0 at its axle mode, the phase of its fastest decay at
    the .toml's gain), and the fastest other mode in each case [Hz, 1/s] (:func:`point_row`)."""
    from models.analysis.damper_commissioning import commission_damper
    rows = []
    d = params.drivetrain
    for s0 in s0s:
        for fk in factors:
            for fi in factors:
                p = params.replace(track={"s0": s0}, drivetrain={"k2": fk * d.k2, "I_kl": fi * d.I_kl,
                                                                 "I_kr": fi * d.I_kr})
                rows.append([s0, fk, fi] + point_row(p, commission_damper(p)[0]))
    return rows


def point_row(p, tuned):
    """[axle frequency, its growth rate undamped, the fastest other's; with ``p``'s damper: the axle mode's, the
    fastest other's; with ``tuned``'s: the same; tuned's f0 and φ]. With a damper the axle mode's growth rate is
    the largest of the modes the damper moved within ±25 % of its frequency (the axle mode and a filter mode
    that can hybridise with it), the other modes' the largest of the rest."""
    from models.analysis.damper_commissioning import damped_modes
    off = modes(p.replace(control={"active_damping": False}))
    axle = next(m for m in off if m.name.startswith("axle"))
    row = [axle.frequency_Hz, axle.growth_rate, _fastest_other(off, [axle])]
    for q in (p, tuned):
        ms = modes(q)
        near = damped_modes(ms, off, axle)
        row += [max(m.growth_rate for m in near), _fastest_other(ms, near)]
    return row + [tuned.control.damping_frequency, tuned.control.damping_phase]


def _fastest_other(mode_list, taken):
    return max(m.growth_rate for m in mode_list if all(m is not t for t in taken))


def write_robustness(rows, out):
    head = ("s0,k2_factor,wheel_inertia_factor,axle_frequency_Hz,axle_growth_undamped,other_growth_undamped,"
            "axle_growth_fixed,other_growth_fixed,axle_growth_commissioned,other_growth_commissioned,"
            "commissioned_f0_Hz,commissioned_phase_deg")
    with open(out / "robustness.csv", "w") as f:
        f.write(head + "\n")
        for r in rows:
            f.write(",".join(f"{x:g}" if i < 3 else f"{x:.3f}" for i, x in enumerate(r)) + "\n")


def growth_table(params, gains=GAINS, s0s=S0S):
    """Rows (s0, gain, axle mode's frequency [Hz], its growth rate, the fastest other mode's name and growth
    rate [1/s]) of the sampled map of ``params`` (gain 0: the damper off)."""
    rows = []
    for s0 in s0s:
        for K in gains:
            p = params.replace(track={"s0": s0}, control={"active_damping": K > 0, "damping_gain": K or 1.0})
            ms = modes(p)
            axle = next(m for m in ms if m.name.startswith("axle"))
            other = max((m for m in ms if m is not axle), key=lambda m: m.growth_rate)
            rows.append((s0, K, axle.frequency_Hz, axle.growth_rate, other.name, other.growth_rate))
    return rows


def write_growth(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    with open(out / "growth.csv", "w") as f:
        f.write("s0,damping_gain_Nms_per_rad,axle_frequency_Hz,axle_growth_1_per_s,fastest_other_mode,"
                "fastest_other_growth_1_per_s\n")
        for r in rows:
            f.write(f"{r[0]:g},{r[1]:g},{r[2]:.3f},{r[3]:.4f},{r[4]},{r[5]:.4f}\n")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True, sharey=True)
    for k, s0 in enumerate(S0S):
        sel = [r for r in rows if r[0] == s0]
        ax[0].plot([r[1] for r in sel], [r[3] for r in sel], "o-", color=f"C{k}", label=f"s0 = {s0:g}")
        ax[1].plot([r[1] for r in sel], [r[5] for r in sel], "o-", color=f"C{k}", label=f"s0 = {s0:g}")
    ax[0].set_title("axle mode", fontsize=9)
    ax[1].set_title("fastest other mode", fontsize=9)
    for a in ax:
        a.axhline(0.0, color="k", lw=0.5)
        a.set_xlabel("damping_gain K_d [Nms/rad]")
        a.legend(fontsize=7)
    ax[0].set_ylabel("growth rate [1/s] (sampled map)")
    fig.savefig(out / "growth.png", dpi=120)
    plt.close(fig)


def figure(runs, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(4, 1, figsize=(7.5, 8.5), sharex=True, constrained_layout=True)
    for k, (label, ts) in enumerate(runs.items()):
        c = f"C{k}"
        ax[0].plot(ts.t, 1e3 * (ts["phi_wheel_l"] - ts["phi_wheel_r"]), color=c, lw=0.6, label=label)
        ax[1].plot(ts.t, 1e-3 * ts["T_axle_l"], color=c, lw=0.6, label=label)
        ax[2].plot(ts.t, 1e-3 * ts["T_ref"], color=c, lw=0.6, label=f"{label}: T_ref")
        ax[3].plot(ts.t, np.hypot(ts["i_s_alpha"], ts["i_s_beta"]), color=c, lw=0.6, label=label)
    for a, lab in zip(ax, ("axle twist [mrad]", "left axle torque [kNm]", "T_ref [kNm]", "‖i_s‖ [A]")):
        a.set_ylabel(lab)
        a.legend(loc="upper left", fontsize=7)
    ax[3].set_xlabel("time t [s]")
    ax[0].set_title(title, fontsize=9)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_out_options(ap, "out/foc_active_damping")
    ap.add_argument("--robustness", action="store_true", help="also the range study (robustness.csv, ≈ 35 min on "
                    "a loaded machine): s0 × k2 × wheel inertias, the fixed and the commissioned damper")
    args = ap.parse_args(argv)
    out = script_out(ap, args, inputs=[HERE / "foc_active_damping.toml"])
    for wheelset, extra in WHEELSETS.items():
        runs = {}
        for label, on in (("damper off", "false"), ("damper on", "true")):
            params = commissioned(load_config(HERE / "foc_active_damping.toml",
                                              extra + [f"control.active_damping={on}"]))
            off = modes(params.replace(control={"active_damping": False}))
            axle = next(m for m in off if m.name.startswith("axle"))
            c = params.control
            if c.active_damping and abs(c.damping_frequency / axle.frequency_Hz - 1) < 0.01:
                # commissioned on the axle mode: the slower of the damped modes (the filter's can hybridise)
                axle = max(damped_modes(modes(params), off, axle), key=lambda m: m.growth_rate)
            else:  # the axle mode as it is (with equal axle halves the damper does not reach it)
                axle = next(m for m in modes(params) if m.name.startswith("axle"))
            result = simulate(params, progress=False)
            write_run(out / f"{wheelset}_{label.replace(' ', '_')}", result)
            ts = result.timeseries
            runs[label] = ts
            last = ts.t > ts.t[-1] - 0.1
            twist = np.ptp((ts["phi_wheel_l"] - ts["phi_wheel_r"])[last])
            F = np.mean(ts["T_creep_l"] + ts["T_creep_r"]) / params.mean_wheel_radius
            print(f"{wheelset}, {label}: axle (slower damped) mode {axle.frequency_Hz:.2f} Hz, "
                  f"{axle.growth_rate:+.3f} 1/s; twist "
                  f"p-p over the last 0.1 s {1e3 * twist:.4g} mrad; mean tractive effort {F:.1f} N; "
                  f"‖i_s‖ mean {np.mean(np.hypot(ts['i_s_alpha'], ts['i_s_beta'])):.2f} A")
        figure(runs, out / f"{wheelset}.png", f"FOC base case, {wheelset.replace('_', '-')} wheelset: active "
               "damper on and off")
    rows = growth_table(load_config(HERE / "foc_active_damping.toml"))
    write_growth(rows, out)
    for r in rows:
        print(f"s0 = {r[0]:<5g} K_d = {r[1]:6.0f}: axle {r[2]:.1f} Hz {r[3]:+.2f} 1/s; fastest other {r[4]} "
              f"{r[5]:+.2f} 1/s")
    if args.robustness:
        rows = robustness_table(load_config(HERE / "foc_active_damping.toml"))
        write_robustness(rows, out)
        for r in rows:
            print(f"s0 = {r[0]:<5g} k2 x{r[1]:g} I x{r[2]:g}: axle {r[3]:.1f} Hz; undamped {r[4]:+.2f} (other "
                  f"{r[5]:+.2f}); fixed {r[6]:+.2f} ({r[7]:+.2f}); commissioned f0 {r[10]:.1f} Hz, {r[11]:.0f} deg: "
                  f"{r[8]:+.2f} ({r[9]:+.2f}) 1/s")
    print(f"written: {out}/growth.csv, growth.png, {out}/symmetric.png, {out}/off_centre.png and one folder per run")


if __name__ == "__main__":
    main()
